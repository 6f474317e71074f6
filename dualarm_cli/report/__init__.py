"""What the results say: figures, the paper-versus-project report, verdicts, readings,
console tables. Reads stage outputs (arrays or files) and imports no stage."""
