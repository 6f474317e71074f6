"""The ``transport`` stage (§6, Figures 9–10): run, simulate, types, tables, trials,
verdicts, outputs."""
