"""The package version (also ``dualarm_cli.__version__``; the result cache keys on it)."""

__version__ = "0.1.0"
