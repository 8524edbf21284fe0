"""hypergym: flight dynamics and control of hypersonic vehicles in varying flight conditions."""

from hypergym.envs.registration import register_envs as _register_envs

__version__ = "0.1.0"
__all__ = ["__version__"]

_register_envs()
