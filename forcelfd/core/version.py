"""The package's version (one place: the root package, model files and ``forcelfd --version`` read it here)."""

__version__ = "0.1.0"
