"""The ``optimize`` stage (Tables 1–2, Figures 5–7): run, tables."""
