"""Training one run of the RL protocol: a family, an algorithm, a seed.

:func:`train_run` trains PPO, SAC or TD3 with the zero-offset policies of
:mod:`controllers.rl.zero_offset` on the family's task windows (:mod:`controllers.rl.tasks`),
with the fixed normalisation, the hyperparameters of ``hyperparams/<algo>.yml``, a progress
bar and TensorBoard logs, and records a learning curve: at regular steps, the current actor
flies full clean episodes (the family's clean scenarios, :data:`CURVE_SEEDS`) and its cost
over the TV-LQR's is stored. A run writes, atomically, into ``DIR/<family>/<algo>/seed<k>/``:

* ``policy.zip``: the SB3 model;
* ``run.json``: the algorithm, family, seed, budget, wall time, hyperparameters,
  normaliser, training make-kwargs, library versions and the learning curve.

``run.json`` is written last, so its presence marks a finished run (a resumed sweep skips it).
"""

from __future__ import annotations

import platform
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from controllers.files import atomic_write_bytes, atomic_write_json
from controllers.rl.actor import NumpyActor
from controllers.rl.evaluate import evaluate
from controllers.rl.tasks import Family, Normalizer, family

__all__ = ["ALGORITHMS", "CURVE_SEEDS", "HYPERPARAMS", "RESIDUAL", "hyperparameters",
           "sb3_algorithm", "train_run", "training_env"]

RESIDUAL = "ppo-residual"
"""The residual algorithm: PPO learning a correction added to the GMS-scheduled design's
command (:mod:`controllers.rl.residual`)."""
ALGORITHMS = ("ppo", "sac", "td3", RESIDUAL)
"""The algorithms of the benchmark."""
HYPERPARAMS = Path(__file__).resolve().parents[2] / "hyperparams"
"""The folder of the hyperparameter files (one per algorithm, one block per family)."""
CURVE_SEEDS: tuple[int, ...] = (100, 101)
"""Episode seeds of the learning curves (not the evaluation seeds)."""


def hyperparameters(algo: str, family_name: str, folder: Path = HYPERPARAMS) -> dict[str, Any]:
    """The block of ``family_name`` in ``folder/<algo>.yml``.

    Keys: ``n_envs``, ``n_timesteps`` (the budget, env steps), ``eval_points`` (points of
    the learning curve) and the algorithm's keyword arguments (``policy_kwargs`` a mapping).
    """
    if algo not in ALGORITHMS:
        raise ValueError(f"unknown algorithm {algo!r}; known: {list(ALGORITHMS)}")
    path = folder / f"{algo}.yml"
    data = yaml.safe_load(path.read_text())
    if not isinstance(data, dict) or family_name not in data:
        raise ValueError(f"{path} has no block for family {family_name!r}")
    return dict(data[family_name])


def sb3_algorithm(algo: str) -> str:
    """The SB3 algorithm (``"ppo"``, ``"sac"`` or ``"td3"``) that trains ``algo``."""
    if algo not in ALGORITHMS:
        raise ValueError(f"unknown algorithm {algo!r}; known: {list(ALGORITHMS)}")
    return "ppo" if algo == RESIDUAL else algo


def _policy_class(algo: str) -> Any:
    from controllers.rl import zero_offset as zo

    return {"ppo": zo.ZeroOffsetPPOPolicy, "sac": zo.ZeroOffsetSACPolicy,
            "td3": zo.ZeroOffsetTD3Policy}[sb3_algorithm(algo)]


def training_env(fam: Family | str, n_envs: int, seed: int,
                 normalizer: Normalizer | None = None, residual: bool = False,
                 tasks: Sequence[dict[str, Any]] | None = None,
                 terminal_penalty: float = 0.0) -> Any:
    """The training environments of a family as an SB3 ``VecEnv``, normalised.

    ``n_envs`` scalar envs on the family's training make-kwargs (cycled), each in a
    ``Monitor``, seeded ``seed + i``, under :class:`~controllers.rl.normalize.VecFixedNormalize`
    with the family's normaliser (or ``normalizer``). With ``residual``, each env adds the
    GMS-scheduled design's command to the learner's action
    (:class:`~controllers.rl.residual.ResidualWrapper`). ``tasks`` replaces the family's
    make-kwargs (a curriculum stage's). ``terminal_penalty`` (scaled reward units) prices a
    divergence (:class:`~controllers.rl.normalize.VecFixedNormalize`).
    """
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv

    from controllers.rl.normalize import VecFixedNormalize

    def maker(i: int) -> Any:
        assert isinstance(fam, Family)
        if residual:
            from controllers.rl.residual import residual_train_env

            return lambda: Monitor(residual_train_env(fam, i, tasks))
        return lambda: Monitor(fam.make_train_env(i, tasks=tasks))

    if isinstance(fam, str):
        fam = family(fam)
    venv = DummyVecEnv([maker(i) for i in range(n_envs)])
    venv.seed(seed)
    return VecFixedNormalize(venv, fam.normalizer() if normalizer is None else normalizer,
                             terminal_penalty=terminal_penalty)


def train_run(family_name: str, algo: str, seed: int, out: str | Path, *,
              timesteps: int | None = None, progress_bar: bool = True,
              tensorboard: bool = True, hyper: dict[str, Any] | None = None,
              on_curve: Callable[[int, float], None] | None = None,
              curriculum: bool = False) -> dict[str, Any]:
    """Train one run and write it (module notes); returns the contents of ``run.json``.

    Parameters
    ----------
    family_name : str
        One of :data:`~controllers.rl.tasks.FAMILIES`.
    algo : {"ppo", "sac", "td3", "ppo-residual"}
        Algorithm (:data:`ALGORITHMS`).
    seed : int
        Seed of the algorithm and of the training environments (env ``i`` is seeded
        ``seed + i``).
    out : str or Path
        Root folder of the sweep.
    timesteps : int, optional
        Budget (env steps) in place of the hyperparameter file's ``n_timesteps`` (tests).
    progress_bar : bool
        Show SB3's progress bar.
    tensorboard : bool
        Write TensorBoard logs to ``out/tensorboard``.
    hyper : dict, optional
        Hyperparameters in place of the file's block (a search's trial,
        :mod:`controllers.rl.tune`); recorded in ``run.json``.
    on_curve : callable, optional
        Called as ``on_curve(steps, median_ratio)`` at each point of the learning curve; it
        may raise to stop the run (a pruned trial).
    curriculum : bool
        Train in the family's curriculum stages (:meth:`~controllers.rl.tasks.Family.curriculum`:
        clean windows first, then every task), the same budget in all; each stage's envs are
        seeded ``seed + 10_000 k + i``.
    """
    import gymnasium as gym
    import stable_baselines3 as sb3
    import torch
    from stable_baselines3.common.callbacks import BaseCallback

    if int(seed) != seed or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    fam = family(family_name)
    chosen = hyperparameters(algo, family_name) if hyper is None else dict(hyper)
    hyper = dict(chosen)
    n_envs = int(hyper.pop("n_envs"))
    budget = int(hyper.pop("n_timesteps") if timesteps is None else timesteps)
    hyper.pop("n_timesteps", None)
    eval_points = int(hyper.pop("eval_points", 5))
    penalty = hyper.pop("terminal_penalty", 0.0)  # validated, by name, by the wrapper
    if budget < 1:
        raise ValueError(f"timesteps must be a positive integer, got {budget!r}")
    norm = fam.normalizer()
    run_dir = Path(out) / family_name / algo / f"seed{int(seed)}"
    torch.set_num_threads(1)
    stages = fam.curriculum() if curriculum else ((1.0, fam.train_kwargs),)
    venv = training_env(fam, n_envs, int(seed), norm, residual=algo == RESIDUAL,
                        tasks=stages[0][1], terminal_penalty=penalty)
    kwargs = dict(hyper)
    kwargs["policy_kwargs"] = {**kwargs.get("policy_kwargs", {}), "n_states": norm.n_states}
    if algo == "td3" and "action_noise_sigma" in kwargs:
        from stable_baselines3.common.noise import NormalActionNoise

        m = venv.action_space.shape[0]
        sigma = float(kwargs.pop("action_noise_sigma"))
        kwargs["action_noise"] = NormalActionNoise(np.zeros(m), sigma * np.ones(m))
    cls = {"ppo": sb3.PPO, "sac": sb3.SAC, "td3": sb3.TD3}[sb3_algorithm(algo)]
    model = cls(_policy_class(algo), venv, seed=int(seed), verbose=0, device="cpu",
                tensorboard_log=str(Path(out) / "tensorboard") if tensorboard else None,
                **kwargs)
    clean = fam.scenarios("clean")
    curve: list[dict[str, Any]] = []
    every = max(1, budget // eval_points)

    class Curve(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.next_at = every

        def _on_step(self) -> bool:
            if self.num_timesteps >= self.next_at:
                self.next_at += every
                _record(self.num_timesteps)
            return True

    def _record(steps: int) -> None:
        actor: Any = NumpyActor(model, norm, name=algo)
        if algo == RESIDUAL:
            from controllers.rl.residual import ResidualActor

            actor = ResidualActor(actor)
        ev = evaluate(actor, clean, CURVE_SEEDS, cache=Path(out) / "cache")
        r = ev.ratio
        curve.append({"steps": int(steps), "median_ratio": float(np.median(r)),
                      "ratios": r.tolist(), "diverged": int(ev.diverged.sum())})
        if on_curve is not None:
            on_curve(int(steps), curve[-1]["median_ratio"])

    t0 = time.perf_counter()
    callback = Curve()
    for k, (end, tasks) in enumerate(stages):
        if k:
            venv.close()
            venv = training_env(fam, n_envs, int(seed) + 10_000 * k, norm,
                                residual=algo == RESIDUAL, tasks=tasks,
                                terminal_penalty=penalty)
            model.set_env(venv)
        steps = round(end * budget) - model.num_timesteps
        if steps > 0:
            model.learn(total_timesteps=steps, progress_bar=progress_bar, callback=callback,
                        tb_log_name=f"{family_name}-{algo}-seed{int(seed)}",
                        reset_num_timesteps=k == 0)
    wall = time.perf_counter() - t0
    if not curve or curve[-1]["steps"] < model.num_timesteps:
        _record(model.num_timesteps)
    run_dir.mkdir(parents=True, exist_ok=True)
    tmp = run_dir / "policy.partial.zip"
    model.save(tmp)
    atomic_write_bytes(run_dir / "policy.zip", tmp.read_bytes())
    tmp.unlink()
    hyper_saved = dict(chosen)
    hyper_saved["n_timesteps"] = budget  # what the run was trained with (an override too)
    meta = {"family": family_name, "algo": algo, "seed": int(seed), "env_id": fam.env_id,
            "timesteps": int(model.num_timesteps), "budget": budget, "n_envs": n_envs,
            "wall_time_s": wall, "hyperparameters": hyper_saved,
            "normalizer": norm.to_json(), "train_kwargs": list(fam.train_kwargs),
            "curriculum": [{"end": e, "train_kwargs": list(t)} for e, t in stages]
            if curriculum else None,
            "curve_seeds": list(CURVE_SEEDS), "curve": curve,
            "task": "training on task windows (train_kwargs); curve on full clean episodes",
            "base": "gms" if algo == RESIDUAL else None,
            "versions": {"stable_baselines3": sb3.__version__, "torch": torch.__version__,
                         "gymnasium": gym.__version__, "numpy": np.__version__,
                         "python": platform.python_version()}}
    atomic_write_json(run_dir / "run.json", meta)
    venv.close()
    return meta
