"""The package version, in the one leaf module every other module may import it from."""

__version__ = "0.1.0"
