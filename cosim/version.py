"""The version of the cosim package, on its own so that any module can name it without importing
the package face `cosim/__init__.py` (whose lazy `cosim.run` imports the simulation)."""

__version__ = "0.1.0"
