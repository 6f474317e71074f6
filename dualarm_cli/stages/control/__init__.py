"""The ``control`` stage (§4, §6, Figure 8): run, types, tables, outputs."""
