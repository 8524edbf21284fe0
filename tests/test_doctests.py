"""The examples in the docstrings run and print what they claim."""

import doctest
import importlib

import pytest

MODULES = [
    "hypergym.vehicles.shuttle",
    "hypergym.envs.reentry_pitch",
    "hypergym.envs.minor_circle",
    "hypergym.models.discretize",
    "controllers.gms",
    "controllers.gms.transfer",
    "controllers.rl.vec_env",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0, f"{name} has no examples"
    assert result.failed == 0
