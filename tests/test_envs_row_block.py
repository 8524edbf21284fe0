"""hypergym.envs.row_block: a block of a vector env's rows shows what a vector env of that
many rows would, read from the rows it names."""

import gymnasium as gym
import numpy as np
import pytest

import hypergym  # noqa: F401
from hypergym.envs.row_block import RowBlock

KW = {"r_bar": 0.5, "eps": 1e-2, "randomize": True}


@pytest.fixture(scope="module")
def venv():
    v = gym.make_vec("hypergym/MinorCircleLateral-v0", num_envs=6,
                     vectorization_mode="vector_entry_point", **KW)
    v.reset(seed=[10, 11, 12, 13, 14, 15])
    yield v
    v.close()


def test_a_block_reads_its_rows(venv):
    block = RowBlock(venv, 2, 3)
    base = venv.unwrapped
    assert block.num_envs == 3 and block.unwrapped is block
    assert block.config is base.config and block.n_steps == base.n_steps
    assert block.single_action_space == base.single_action_space
    assert block.action_space.shape == (3, *base.single_action_space.shape)
    np.testing.assert_array_equal(block.scales, base.scales[2:5])
    assert len({tuple(r) for r in block.scales.tolist()}) == 3  # randomised: rows differ
    for i in range(3):
        for a, b in zip(block.transitions(i), base.transitions(2 + i), strict=True):
            np.testing.assert_array_equal(a, b)


def test_a_block_of_a_freshly_reset_env_equals_a_vector_env_of_its_seeds(venv):
    alone = gym.make_vec("hypergym/MinorCircleLateral-v0", num_envs=3,
                         vectorization_mode="vector_entry_point", **KW)
    alone.reset(seed=[12, 13, 14])
    np.testing.assert_array_equal(RowBlock(venv, 2, 3).scales, alone.unwrapped.scales)
    np.testing.assert_array_equal(RowBlock(venv, 2, 3).transitions(1)[0],
                                  alone.unwrapped.transitions(1)[0])
    alone.close()


@pytest.mark.parametrize(("start", "n"), [(-1, 2), (5, 2), (0, 0), (0, 7), (1.0, 2), ("0", 2),
                                          (np.int64(4), np.int32(3))])
def test_a_block_outside_the_rows_is_refused(venv, start, n):
    with pytest.raises(ValueError, match="must lie inside the vector env's 6 rows"):
        RowBlock(venv, start, n)


def test_numpy_integers_are_accepted_and_bad_indices_named(venv):
    block = RowBlock(venv, np.int64(1), np.int32(2))
    assert (block.start, block.num_envs) == (1, 2)
    with pytest.raises(ValueError, match=r"index=2 must be an integer in 0..1"):
        block.transitions(2)


def test_a_block_cannot_be_stepped_or_reset(venv):
    block = RowBlock(venv, 0, 2)
    with pytest.raises(RuntimeError, match="reset that env"):
        block.reset(seed=0)
    with pytest.raises(RuntimeError, match="step that env"):
        block.step(np.zeros((2, 2), dtype=np.float32))
