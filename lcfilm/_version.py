"""lcfilm's version: a leaf module, so what writes it into results need not import the package face."""

__version__ = "0.1.0"
