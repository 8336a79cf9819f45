"""dsfem: finite-element drill-string vibration (Khulief, Al-Sulaiman & Bashmal 2007 and beyond).

The heavy modules (numba kernels, assembly) are imported lazily so that ``import dsfem`` and the
config validation stay fast.
"""

__version__ = "0.1.0"

__all__ = ["load", "ConfigError", "__version__"]


def __getattr__(name):
    if name == "load":
        from .model import load

        return load
    if name == "ConfigError":
        from .config import ConfigError

        return ConfigError
    raise AttributeError(f"module 'dsfem' has no attribute {name!r}")
