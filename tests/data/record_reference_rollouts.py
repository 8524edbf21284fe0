"""Record the reference rollouts of every registered env (``tests/data/reference_rollouts*.npz``).

Run from the repository root: ``.venv/bin/python tests/data/record_reference_rollouts.py``.
It writes the file of this machine's kind (:func:`machine_key`, :func:`reference_path`).

The file pins the behaviour of the environments as they were before the env core was unified
(commit dcc6cce): for every registered id, and for every combination of turbulence,
randomisation and sensor noise listed in :data:`CASES`, a scalar env and a native vector env
of :data:`NUM_ENVS` sub-environments are reset with fixed seeds and driven by fixed actions
through terminations, truncations and (vector) autoresets. ``tests/test_envs_reference.py``
replays the same runs and compares every observation, reward, flag and true state bit for
bit. Do not re-record unless a change of behaviour is intended; say so in the README's
version notes when you do.

The rollouts are bit-exact on one kind of machine only. The nominal profiles come from
adaptive integrations, and numpy's float64 maths (``exp``, ``sin``, ...) dispatches to
AVX-512 code on CPUs that have it, which rounds some results differently from the AVX2 and
baseline code; a last-bit difference moves the integrator's steps, and so every later digit
the integrator does not control. Hence one file per kind of machine:

* ``reference_rollouts.npz``: recorded at dcc6cce, before the unification, on the machines of
  the first sessions (numpy found AVX512_SKX);
* ``reference_rollouts-avx2.npz``: recorded at b486c9c (which replays the first file bit for
  bit on those machines) on an AVX2 machine without AVX-512 (an AMD EPYC).

On a kind of machine with no file, the test compares with the first file to a stated
tolerance instead.

Since 2026-12-18 the minor-circle nominal's Newton solve runs on one BLAS thread (its
rounding depended on the thread count, so a machine with other cores, or a Dask worker with
one thread, flew other last bits). A file recorded since carries the key
:data:`ONE_THREAD_KEY`; in a file without it the minor-circle runs are compared to
:data:`TOLERANCE` (they moved by 1e-10 typically, 8e-8 at most relative, in the held full
deflections), the re-entry runs still bit for bit.
The AVX2 file was re-recorded then; the first file was not (no AVX-512 machine was at hand).
The generic entry's envs (:data:`ADDED_SINCE_FIRST`) were added to the AVX2 file later the same
day, and the 6-DoF nonlinear mode (:data:`SIXDOF_EXTRA`) on 2026-12-22 with ``--add-missing``
(which records only the runs a file lacks); the first file has neither.

Since 2026-12-22 the general zero-order hold (:func:`hypergym.models.discretize.expm_stack`)
runs on one BLAS thread as well: scipy's Pade step rounds some 14 x 14 and 18 x 18 matrices
differently on two threads, so the transitions depended on the machine's cores. Of the AVX2
file's runs one moved, the vector ``Reentry-v0`` run of the case ``all`` (one reward of 750
and three of its 6,024 true-state values, each by one or two units in the last place); it was
re-recorded with ``--replace`` (which drops the runs
named and records them again), every other run replaying bit for bit. The first file's runs
on that path are the minor-circle ones, already compared to :data:`TOLERANCE`.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import hypergym  # noqa: F401

DATA = Path(__file__).resolve().parent


def machine_key() -> str:
    """The kind of machine, as far as the references' rounding goes: ``"avx512"`` where numpy
    dispatches AVX-512 (Skylake-X level) code, ``"avx2"`` where it has AVX2 and FMA3 only,
    else ``"baseline"``."""
    from numpy._core._multiarray_umath import __cpu_features__ as features

    if features.get("AVX512_SKX"):
        return "avx512"
    if features.get("AVX2") and features.get("FMA3"):
        return "avx2"
    return "baseline"


TOLERANCE = 1e-4
"""On another kind of machine, the largest difference allowed, relative to the larger of each
value and a thousandth of its series' largest magnitude. Between the AVX-512 and the AVX2
machines the rollouts differ by up to 2.4e-5 of that (the randomised re-entry vector run, where
the re-entry profile's last-bit differences grow through the diverging part of the run); a
change of behaviour moves them by far more."""


def assert_matches(value: np.ndarray, ref: np.ndarray, name: str, exact: bool) -> None:
    """``value`` equals ``ref``: bit for bit if ``exact``, else to :data:`TOLERANCE` (flags
    and shapes exactly)."""
    value, ref = np.asarray(value), np.asarray(ref)
    assert value.shape == ref.shape, f"{name}: shape {value.shape} against {ref.shape}"
    assert value.dtype == ref.dtype, f"{name}: dtype {value.dtype} against {ref.dtype}"
    if exact or ref.dtype == bool:
        np.testing.assert_array_equal(value, ref, err_msg=f"{name} differs", strict=True)
        # and bit for bit, so that a -0.0 for 0.0 or a different NaN would fail as well
        assert not exact or value.tobytes() == ref.tobytes(), f"{name} differs in its bits"
        return
    v, r = value.astype(np.complex128), ref.astype(np.complex128)
    floor = 1e-3 * np.abs(r).max() if r.size else 0.0
    relative = np.abs(v - r) / np.maximum(np.abs(r), floor) if floor > 0 else np.abs(v - r)
    worst = float(np.nanmax(relative)) if relative.size else 0.0
    assert worst <= TOLERANCE, f"{name} differs by {worst:.3g} (relative)"
    np.testing.assert_array_equal(np.isnan(v), np.isnan(r), err_msg=f"{name}: NaNs differ")


ONE_THREAD_KEY = "meta|minor_circle_nominal_one_blas_thread"
"""Marks a file recorded since the minor-circle nominal was pinned to one BLAS thread."""


def exact_for(reference: Any, env_id: str, exact: bool) -> bool:
    """Whether run ``env_id`` of ``reference`` (a file of this kind of machine if ``exact``)
    is compared bit for bit: not a minor-circle run of a file older than the pin."""
    return exact and ("MinorCircle" not in env_id or ONE_THREAD_KEY in reference.files)


def reference_path(key: str) -> Path:
    """The reference file of machines of kind ``key`` (it may not exist)."""
    return DATA / ("reference_rollouts.npz" if key == "avx512" else
                   f"reference_rollouts-{key}.npz")


NUM_ENVS = 3
SEED = 1234
STEPS = {"hypergym/ReentryPitch-v0": 400}
DEFAULT_STEPS = 250
# short programs, so that truncations and autoresets happen within the run
BASE: dict[str, dict[str, Any]] = {
    "hypergym/ReentryPitch-v0": {},
    "hypergym/MinorCircleLongitudinal-v0": {"eps": 1e-2},
    "hypergym/MinorCircleLateral-v0": {"eps": 1e-2},
    "hypergym/MinorCircle-v0": {"eps": 1e-2, "thrust": True},
    # the generic entry's envs at 0.5 s steps (2,875 steps: the held full deflections end
    # the episodes, and the vector env autoresets)
    "hypergym/ReentryLateral-v0": {"dt": 0.5},
    "hypergym/Reentry-v0": {"dt": 0.5},
}
ADDED_SINCE_FIRST = ("hypergym/ReentryLateral-v0", "hypergym/Reentry-v0")
"""Ids registered after the first file was recorded (2026-12-18, on the AVX2 machine): they
are pinned in the AVX2 file only."""
VECTOR_KW: dict[str, dict[str, Any]] = {"hypergym/ReentryPitch-v0": {"max_episode_steps": 150}}
CASES: dict[str, dict[str, Any]] = {
    "clean": {},
    "turbulence": {"turbulence": "severe"},
    "randomize": {"randomize": True},
    "noise": {"sensor_noise": 1e-3},
    "all": {"turbulence": "severe", "randomize": True, "sensor_noise": 1e-3},
}
PITCH_EXTRA: dict[str, dict[str, Any]] = {
    "nonlinear": {"fidelity": "nonlinear"},
    "nonlinear_turbulence": {"fidelity": "nonlinear", "turbulence": "severe",
                             "sensor_noise": 1e-3},
}
SIXDOF_EXTRA: dict[str, dict[str, Any]] = {"nonlinear": {"fidelity": "nonlinear",
                                                         "sensor_noise": 1e-3}}
"""The 6-DoF nonlinear mode (added 2026-12-22, in the AVX2 file only), on two of its envs."""
SIXDOF_IDS = ("hypergym/MinorCircleLateral-v0", "hypergym/ReentryLateral-v0")


def added_since_first(env_id: str, case: str) -> bool:
    """Whether the run was added after the first (AVX-512) file was recorded."""
    return env_id in ADDED_SINCE_FIRST or (env_id in SIXDOF_IDS and case in SIXDOF_EXTRA)


def cases() -> list[tuple[str, str, dict[str, Any]]]:
    """``(env_id, case name, make-kwargs)`` of every recorded run."""
    out = []
    for env_id, base in BASE.items():
        extra = PITCH_EXTRA if env_id == "hypergym/ReentryPitch-v0" else (
            SIXDOF_EXTRA if env_id in SIXDOF_IDS else {})
        for name, kw in {**CASES, **extra}.items():
            out.append((env_id, name, {**base, **kw}))
    return out


def actions(env_id: str, m: int, n_envs: int) -> np.ndarray:
    """Fixed actions: gentle noise (episodes run to truncation), then a held full deflection
    of random sign (they diverge), then gentle noise again."""
    steps = STEPS.get(env_id, DEFAULT_STEPS)
    rng = np.random.default_rng(7)
    a = 0.02 * rng.uniform(-1, 1, size=(steps, n_envs, m))
    sign = rng.choice([-1.0, 1.0], size=(n_envs, m))
    a[130:260] = sign
    return a.astype(np.float32)


def _record(obs: Any, info: dict[str, Any]) -> dict[str, list[Any]]:
    return {"obs": [obs], "reward": [], "terminated": [], "truncated": [],
            "state": [info["state"]]}


def _append(rec: dict[str, list[Any]], step: tuple[Any, ...]) -> None:
    obs, r, te, tr, info = step
    for key, value in (("obs", obs), ("reward", r), ("terminated", te), ("truncated", tr),
                       ("state", info["state"])):
        rec[key].append(value)


def scalar_run(env_id: str, kw: dict[str, Any]) -> dict[str, np.ndarray]:
    """One scalar env, reset with SEED and re-reset without a seed after every episode end."""
    env = gym.make(env_id, max_episode_steps=None, **kw)
    rec = _record(*env.reset(seed=SEED))
    for a in actions(env_id, env.action_space.shape[0], 1)[:, 0]:
        step = env.step(a)
        _append(rec, step)
        if step[2] or step[3]:
            obs, info = env.reset()
            rec["obs"].append(obs)
            rec["state"].append(info["state"])
    return {k: np.asarray(v) for k, v in rec.items()}


def vector_run(env_id: str, kw: dict[str, Any]) -> dict[str, np.ndarray]:
    """A native vector env of NUM_ENVS sub-environments, reset with SEED."""
    envs = gym.make_vec(env_id, num_envs=NUM_ENVS, vectorization_mode="vector_entry_point",
                        **VECTOR_KW.get(env_id, {}), **kw)
    rec = _record(*envs.reset(seed=SEED))
    for a in actions(env_id, envs.single_action_space.shape[0], NUM_ENVS):
        _append(rec, envs.step(a))
    return {k: np.asarray(v) for k, v in rec.items()}


def record() -> dict[str, np.ndarray]:
    """Every run, flattened to ``"{env_id}|{case}|{scalar,vector}|{field}"`` arrays."""
    out: dict[str, np.ndarray] = {}
    for env_id, name, kw in cases():
        for kind, run in (("scalar", scalar_run), ("vector", vector_run)):
            for field, arr in run(env_id, kw).items():
                out[f"{env_id}|{name}|{kind}|{field}"] = arr
    out[ONE_THREAD_KEY] = np.array(True)
    return out


def add_missing(path: Path) -> list[str]:
    """Record into ``path`` only the runs it does not hold (the others are left as they are:
    the test replays them bit for bit), and return their keys."""
    have = dict(np.load(path))
    added = []
    for env_id, name, kw in cases():
        for kind, run in (("scalar", scalar_run), ("vector", vector_run)):
            if f"{env_id}|{name}|{kind}|obs" in have:
                continue
            for field, arr in run(env_id, kw).items():
                have[f"{env_id}|{name}|{kind}|{field}"] = arr
                added.append(f"{env_id}|{name}|{kind}|{field}")
    np.savez_compressed(path, **have)
    return added


def replace(path: Path, runs: list[str]) -> list[str]:
    """Drop the runs ``"{env_id}|{case}|{kind}"`` from ``path`` and record them again (with
    :func:`add_missing`); return the keys written."""
    have = dict(np.load(path))
    for run in runs:
        if f"{run}|obs" not in have:
            raise KeyError(f"{path.name} has no run {run!r}")
        for key in [k for k in have if k.startswith(f"{run}|")]:
            del have[key]
    np.savez_compressed(path, **have)
    return add_missing(path)


if __name__ == "__main__":
    if "--replace" in sys.argv:  # --replace "env_id|case|kind" ...
        keys = replace(reference_path(machine_key()), sys.argv[sys.argv.index("--replace") + 1:])
        print(f"re-recorded {len(keys)} arrays", file=sys.stderr)
        sys.exit(0)
    if "--add-missing" in sys.argv:
        keys = add_missing(reference_path(machine_key()))
        print(f"added {len(keys)} arrays", file=sys.stderr)
        sys.exit(0)
    data = record()
    out = reference_path(machine_key())
    np.savez_compressed(out, **data)
    print(f"wrote {len(data)} arrays to {out}", file=sys.stderr)
