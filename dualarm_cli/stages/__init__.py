"""The stages of the paper (plan, optimize, sweep, control, transport) and ``reproduce``,
which runs them all and writes the report; each stage is config → library → outputs."""
