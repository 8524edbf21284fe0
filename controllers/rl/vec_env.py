"""A stable-baselines3 ``VecEnv`` over hypergym's native vector env.

:class:`NativeVecEnv` drives one native vector env (``gym.make_vec(id,
vectorization_mode="vector_entry_point")``, batched numpy, no Python loop over the
sub-environments) behind SB3's :class:`~stable_baselines3.common.vec_env.VecEnv` interface, so
that SB3 trains on it as it trains on a :class:`~stable_baselines3.common.vec_env.DummyVecEnv`
of scalar envs, several times faster.

Autoreset. The native env resets a sub-environment on the step *after* it ends (Gymnasium's
NEXT_STEP); SB3 wants it reset on the *same* step. :meth:`NativeVecEnv.step_wait` therefore
resets the sub-environments that have just ended at once (the native env's
``reset_subenvs``) and returns, as ``DummyVecEnv`` does: the first observation of the next
episode in ``obs[i]``, ``dones[i] = True``, ``infos[i]["terminal_observation"]`` the last
observation of the ended episode, ``infos[i]["TimeLimit.truncated"] = truncated and not
terminated`` (every step, for every sub-environment), and the new episode's reset info in
``reset_infos[i]``.

Equality. With the same :meth:`~stable_baselines3.common.vec_env.VecEnv.seed` (and
:meth:`~stable_baselines3.common.vec_env.VecEnv.set_options`) and the same actions,
:class:`NativeVecEnv` returns bit for bit what ``DummyVecEnv([lambda: gym.make(id, **kw),
...])`` returns: observations (float32), rewards (float32, as DummyVecEnv stores them), dones,
and per sub-environment the step infos (``cost_state``, ``cost_control``, ``state``, ``t``,
``controls``, ``delta_e``, of the same Python types), ``terminal_observation``,
``TimeLimit.truncated`` and ``reset_infos``, over any number of autoresets, with turbulence,
sensor noise, randomisation and task windows on (``tests/test_rl_vec_env.py``). Truncation by a
time limit coincides: ``gym.make_vec`` passes the registered ``max_episode_steps`` to the native
env, which counts steps since each reset as ``gym.make``'s ``TimeLimit`` does.

Seeding is DummyVecEnv's: ``seed(s)`` makes the next :meth:`~NativeVecEnv.reset` reset
sub-environment ``i`` with seed ``s + i``; a ``reset()`` without a seed lets each
sub-environment's generator go on. Seeds and options are used once.

Examples
--------
>>> from controllers.rl import make_vec_env
>>> venv = make_vec_env("hypergym/ReentryPitch-v0", n_envs=4, seed=0,
...                     env_kwargs={"window": (0.0, 500.0, 5.0)})
>>> obs = venv.reset()
>>> obs.shape, obs.dtype
((4, 5), dtype('float32'))
>>> obs, rewards, dones, infos = venv.step(np.zeros((4, 1), dtype=np.float32))
>>> rewards.dtype, dones
(dtype('float32'), array([False, False, False, False]))
>>> sorted(infos[0])  # doctest: +NORMALIZE_WHITESPACE
['TimeLimit.truncated', 'controls', 'cost_control', 'cost_state', 'delta_e',
 'state', 't']
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable, Sequence
from typing import Any, Protocol

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from numpy.typing import NDArray
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

import hypergym  # noqa: F401  (registers the ids)

__all__ = ["NativeVecEnv", "make_vec_env"]

Indices = None | int | Iterable[int]
"""Which sub-environments: all (None), one, or several (negative ones count from the end)."""

_PER_SUBENV = ("scales",)
"""Attributes the native env holds as one row per sub-environment: :meth:`get_attr` gives
each sub-environment its row, as a tuple of floats (the scalar env's type)."""


class _NativeVectorEnv(Protocol):
    """What :class:`NativeVecEnv` needs of a native vector env."""

    num_envs: int
    single_observation_space: gym.Space[Any]
    single_action_space: gym.Space[Any]
    render_mode: str | None
    metadata: dict[str, Any]

    def step(self, actions: Any) -> tuple[Any, Any, Any, Any, dict[str, Any]]: ...

    def reset_subenvs(self, indices: Any, *, seeds: Any = None, options: Any = None
                      ) -> tuple[NDArray[np.float32], dict[str, Any]]: ...

    def render(self) -> Any: ...

    def close(self) -> None: ...


def _item(value: Any) -> Any:
    """One sub-environment's value as the scalar env gives it: a 0-d number as a Python one."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.item() if value.ndim == 0 else value.copy()
    return value


def _column(value: Any, n: int, masked: bool) -> list[Any]:
    """The ``n`` per-sub-environment values of one batched info entry."""
    if isinstance(value, dict):
        return _rows(value, n, masked)
    if isinstance(value, np.ndarray):
        if value.ndim == 1 and value.dtype.kind in "fiub":
            return value.tolist()  # Python numbers, as a scalar env gives them
        if value.ndim > 1:
            return list(value.copy())  # one row (a view) each, of one fresh array
    return [_item(value[i]) for i in range(n)]


def _rows(info: dict[str, Any], n: int, masked: bool,
          extra: Sequence[tuple[str, list[Any]]] = ()) -> list[dict[str, Any]]:
    """Split a batched info dict into ``n`` dicts, one per sub-environment.

    ``masked``: Gymnasium's vector-info layout, where ``info["_key"]`` says which
    sub-environments hold ``key``; otherwise every key is held by all. Nested dicts are
    split alike. ``extra`` are more ``(key, values)`` held by all.
    """
    keys: list[str] = []
    columns: list[list[Any]] = []
    partial: list[tuple[str, list[Any], NDArray[np.bool_]]] = []
    last_mask: Any = None
    last_full = True
    for key, value in info.items():
        if masked and key.startswith("_") and key[1:] in info:
            continue
        column = _column(value, n, masked)
        mask = info.get(f"_{key}") if masked else None
        if mask is not None and mask is not last_mask:  # (one mask usually serves every key)
            last_mask, last_full = mask, bool(np.all(mask))
        if mask is None or last_full:
            keys.append(key)
            columns.append(column)
        else:
            partial.append((key, column, np.asarray(mask)))
    for key, column in extra:
        keys.append(key)
        columns.append(column)
    # (every column holds n values by construction; strict checks cost a third of the time)
    out = [dict(zip(keys, values, strict=False)) for values in zip(*columns, strict=False)] \
        if keys else [{} for _ in range(n)]
    for key, column, mask in partial:
        for i in np.flatnonzero(mask).tolist():
            out[i][key] = column[i]
    return out


class NativeVecEnv(VecEnv):
    """A stable-baselines3 ``VecEnv`` over a hypergym native vector env (module notes).

    Parameters
    ----------
    vector_env : gymnasium.vector.VectorEnv
        A native vector env of hypergym (``gym.make_vec(id, num_envs=N,
        vectorization_mode="vector_entry_point", **kwargs)``), NEXT_STEP autoreset, with
        ``reset_subenvs``. :func:`make_vec_env` makes one.

    Attributes
    ----------
    vector_env : gymnasium.vector.VectorEnv
        The native env (its sub-environments share it: see :meth:`get_attr`).

    Raises
    ------
    TypeError
        If ``vector_env`` is not such an env.
    """

    def __init__(self, vector_env: Any) -> None:
        mode = getattr(vector_env, "metadata", {}).get("autoreset_mode")
        if not callable(getattr(vector_env, "reset_subenvs", None)) or \
                mode != AutoresetMode.NEXT_STEP:
            raise TypeError(
                "vector_env must be a native hypergym vector env (gym.make_vec(id, "
                "vectorization_mode='vector_entry_point')) with NEXT_STEP autoreset and "
                f"reset_subenvs(), got {type(vector_env).__name__} (autoreset_mode={mode!r})")
        self.vector_env: _NativeVectorEnv = vector_env
        super().__init__(vector_env.num_envs, vector_env.single_observation_space,
                         vector_env.single_action_space)
        # the native env's, but the autoreset is now SB3's, on the same step
        self.metadata: dict[str, Any] = {**vector_env.metadata,
                                         "autoreset_mode": AutoresetMode.SAME_STEP}
        shape = self.action_space.shape
        assert shape is not None and len(shape) == 1
        n, m = self.num_envs, shape[0]
        self._action_shapes = [(n, m), *([(n,)] if m == 1 else [])]
        self._actions: NDArray[Any] | None = None

    # ------------------------------------------------------------------------- stepping
    def reset(self) -> NDArray[np.float32]:
        """Reset every sub-environment; the seeds and options set before are used once.

        Returns
        -------
        ndarray of float32, shape (num_envs, n_obs)
            The first observations (``reset_infos`` holds the reset infos).
        """
        n = self.num_envs
        options = [opt or None for opt in self._options]
        obs, info = self.vector_env.reset_subenvs(np.arange(n), seeds=list(self._seeds),
                                                  options=options)
        self.reset_infos = _rows(info, n, masked=False)
        self._reset_seeds()
        self._reset_options()
        self._actions = None
        return obs

    def step_async(self, actions: NDArray[Any]) -> None:
        """Hold the actions of the next :meth:`step_wait`.

        Parameters
        ----------
        actions : array_like, shape (num_envs, m)
            Normalised commands (``(num_envs,)`` if ``m = 1``), clipped to ``[-1, 1]`` by the
            env.

        Raises
        ------
        ValueError
            For actions of another shape (the message names both shapes).
        """
        a = np.asarray(actions)
        if a.shape not in self._action_shapes:
            expected = " or ".join(str(s) for s in self._action_shapes)
            raise ValueError(f"actions must have shape {expected} (num_envs={self.num_envs}, "
                             f"action space {self.action_space}), got shape {a.shape}")
        self._actions = a

    def step_wait(self) -> tuple[NDArray[np.float32], NDArray[np.float32], NDArray[np.bool_],
                                 list[dict[str, Any]]]:
        """Step every sub-environment and reset those that end (same-step autoreset).

        Returns
        -------
        obs : ndarray of float32, shape (num_envs, n_obs)
            Observations; the next episode's first one for a sub-environment that ended.
        rewards : ndarray of float32, shape (num_envs,)
            Rewards (``-(x' Q x + u' R u) dt``, stored in float32 as DummyVecEnv stores them).
        dones : ndarray of bool, shape (num_envs,)
            ``terminated or truncated``.
        infos : list of dict
            The env's step info per sub-environment, with ``TimeLimit.truncated`` and, for
            those that ended, ``terminal_observation``.

        Raises
        ------
        RuntimeError
            Without a :meth:`step_async` before, or before the first :meth:`reset`.
        """
        if self._actions is None:
            raise RuntimeError("call step_async(actions) (or step) before step_wait()")
        actions, self._actions = self._actions, None
        obs, reward, terminated, truncated, info = self.vector_env.step(actions)
        dones = terminated | truncated
        infos = _rows(info, self.num_envs, masked=True,
                      extra=[("TimeLimit.truncated", (truncated & ~terminated).tolist())])
        ended = np.flatnonzero(dones)
        if ended.size:
            first, reset_info = self.vector_env.reset_subenvs(ended)
            for i, row in zip(ended.tolist(), _rows(reset_info, ended.size, masked=False),
                              strict=True):
                infos[i]["terminal_observation"] = obs[i].copy()
                self.reset_infos[i] = row
            obs[ended] = first
        return obs, reward.astype(np.float32), dones, infos

    # ---------------------------------------------------------------------- rendering
    def get_images(self) -> Sequence[NDArray[np.uint8] | None]:
        """One ``(H, W, 3)`` uint8 frame per sub-environment (``render_mode="rgb_array"``).

        Without that render mode, a warning and a None per sub-environment.
        """
        if self.render_mode != "rgb_array":
            warnings.warn(f"get_images() needs render_mode='rgb_array', the render mode is "
                          f"{self.render_mode!r}: no frames", stacklevel=2)
            return [None] * self.num_envs
        return list(self.vector_env.render())

    def close(self) -> None:
        """Close the native env (its renderer)."""
        self.vector_env.close()

    # ------------------------------------------------------------------- attributes
    def get_attr(self, attr_name: str, indices: Indices = None) -> list[Any]:
        """The attribute of each sub-environment ``indices``.

        The sub-environments share one native env, so an attribute is the native env's, the
        same object for each, except those it holds per sub-environment (``scales``), of which
        each gets its own row as a tuple of floats.

        Raises
        ------
        AttributeError
            If the native env has no such attribute.
        """
        value = getattr(self.vector_env, attr_name)
        idx = self._indices(indices)
        if attr_name in _PER_SUBENV:
            return [tuple(float(v) for v in value[i]) for i in idx]
        return [value for _ in idx]

    def set_attr(self, attr_name: str, value: Any, indices: Indices = None) -> None:
        """Set an attribute of the native env, which every sub-environment shares.

        Raises
        ------
        ValueError
            If ``indices`` are not every sub-environment (one native env cannot hold a value
            for some of them only).
        """
        self._all(indices, "set_attr")
        setattr(self.vector_env, attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: Indices = None,
                   **method_kwargs: Any) -> list[Any]:
        """Call a method of the sub-environments ``indices``; one result per index.

        ``render`` gives each its frame and ``reset(seed=None, options=None)`` resets each as a
        scalar env's ``reset`` does (an ``(obs, info)`` per index; the observations SB3 holds
        are not updated, as with DummyVecEnv). Any other method is the native env's, called
        once, its result given for each index: ``indices`` must then be every
        sub-environment.

        Raises
        ------
        ValueError
            For another method with ``indices`` that are not every sub-environment.
        """
        idx = self._indices(indices)
        if method_name == "render" and not method_args and not method_kwargs:
            frames = self.vector_env.render()
            return [None if frames is None else frames[i] for i in idx]
        if method_name == "reset" and not method_args and set(method_kwargs) <= {"seed",
                                                                                 "options"}:
            n = len(idx)
            seed, options = method_kwargs.get("seed"), method_kwargs.get("options")
            obs, info = self.vector_env.reset_subenvs(idx, seeds=[seed] * n,
                                                      options=[options] * n)
            return list(zip(obs, _rows(info, n, masked=False), strict=True))
        self._all(indices, f"env_method({method_name!r})")
        result = getattr(self.vector_env, method_name)(*method_args, **method_kwargs)
        return [result for _ in idx]

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper[Any, Any, Any, Any]],
                       indices: Indices = None) -> list[bool]:
        """False for each: the sub-environments are rows of one native env, not wrapped envs.

        (The native env applies the time limit itself; there is no ``Monitor``: wrap this
        ``VecEnv`` in :class:`~stable_baselines3.common.vec_env.VecMonitor` for episode
        statistics.)
        """
        return [False for _ in self._indices(indices)]

    # --------------------------------------------------------------------- internals
    def _indices(self, indices: Indices) -> list[int]:
        """``indices`` as a list of sub-environments in ``[0, num_envs)``.

        Raises
        ------
        IndexError
            For an index outside ``[-num_envs, num_envs)``; TypeError for a non-integer.
        """
        n = self.num_envs
        raw = list(range(n)) if indices is None else (
            [indices] if isinstance(indices, int | np.integer) else list(indices))
        out = []
        for i in raw:
            if isinstance(i, bool | np.bool_) or not isinstance(i, int | np.integer):
                raise TypeError(f"an index must be an integer, got {i!r}")
            if not -n <= i < n:
                raise IndexError(f"index {i} is out of range for {n} sub-environments")
            out.append(int(i) % n)
        return out

    def _all(self, indices: Indices, what: str) -> None:
        if sorted(set(self._indices(indices))) != list(range(self.num_envs)):
            raise ValueError(f"{what} acts on the native env, which every sub-environment "
                             f"shares: pass indices=None, not {indices!r}")


def make_vec_env(env_id: str, n_envs: int = 1, seed: int | None = None,
                 env_kwargs: dict[str, Any] | None = None, *,
                 max_episode_steps: int | None = None,
                 render_mode: str | None = None) -> NativeVecEnv:
    """A :class:`NativeVecEnv` of ``n_envs`` sub-environments of ``env_id``.

    The counterpart of SB3's :func:`~stable_baselines3.common.env_util.make_vec_env` over the
    native vector env (no ``Monitor``: wrap the result in
    :class:`~stable_baselines3.common.vec_env.VecMonitor` for episode statistics).

    Parameters
    ----------
    env_id : str
        A registered hypergym id (``hypergym.envs.ENV_IDS``).
    n_envs : int
        Number of sub-environments.
    seed : int, optional
        Seed of the first :meth:`~NativeVecEnv.reset` (sub-environment ``i`` gets ``seed +
        i``) and of the action space; None draws one (as SB3's ``VecEnv.seed(None)``).
    env_kwargs : dict, optional
        Make-kwargs of the scalar env (``turbulence``, ``randomize``, ``sensor_noise``,
        ``window`` in s, ...).
    max_episode_steps : int, optional
        Truncation after this many steps since a reset (default the registration's), as
        ``gym.make(env_id, max_episode_steps=...)``.
    render_mode : {None, "rgb_array"}
        ``"rgb_array"`` for :meth:`~NativeVecEnv.get_images` and ``render``.

    Returns
    -------
    NativeVecEnv
        Seeded; call ``reset()`` first.
    """
    kwargs = dict(env_kwargs or {})
    if max_episode_steps is not None:
        kwargs["max_episode_steps"] = max_episode_steps
    if render_mode is not None:
        kwargs["render_mode"] = render_mode
    vector_env = gym.make_vec(env_id, num_envs=n_envs,
                              vectorization_mode="vector_entry_point", **kwargs)
    venv = NativeVecEnv(vector_env)
    if seed is not None:
        venv.action_space.seed(seed)
    venv.seed(seed)
    return venv
