"""lcfilm: shape changes of heated liquid-crystal polymer thin films (FEniCSx)."""

__version__ = "0.1.0"
