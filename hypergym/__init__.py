"""hypergym: flight dynamics and control of hypersonic vehicles in varying flight conditions."""

__version__ = "0.1.0"
__all__ = ["__version__"]
