"""The package version: one place, read by the build (pyproject.toml) and by every layer
that records it (a sweep's manifest) without importing the top package."""

__version__ = "0.2.0"
