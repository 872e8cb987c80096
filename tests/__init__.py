"""The bcaco test suite (a package so that ``from tests.helpers import ...`` works; see tests/helpers.py)."""
