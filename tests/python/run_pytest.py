"""Runs pytest on one test file of tests/python, or exits 77 (CTest's SKIP_RETURN_CODE) when pytest or
NumPy is not installed, so that a machine without them skips the Python tests instead of failing."""
import sys

try:
    import numpy  # noqa: F401
    import pytest
except ImportError as e:
    print(f"skipped: {e.name} is not installed (Debian: python3-pytest, python3-numpy)")
    sys.exit(77)

# No cache directory in the source tree; -rs lists the reasons of skipped tests.
sys.exit(pytest.main(["-q", "-rs", "-p", "no:cacheprovider", *sys.argv[1:]]))
