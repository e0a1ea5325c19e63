"""The package version, importable by every stage without importing the package facade (dfc/__init__)."""

__version__ = "0.1.0"
