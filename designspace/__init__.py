"""designspace: active car-seat suspension design, evaluation and identification."""

__version__ = "0.1.0"
