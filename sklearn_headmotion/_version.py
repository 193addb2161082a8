"""The package's version: decided here alone (pyproject.toml, the model files, the
reports and ``headmotion --version`` read it from this file)."""

__version__ = "0.1.0"
