"""Learned policies: stable-baselines3 PPO and SAC on the hypergym environments.

:func:`train` trains with a fixed seed and a progress bar and saves three files next to each
other: ``NAME.zip`` (the SB3 model), ``NAME.vecnormalize.pkl`` (the observation
normalisation statistics) and ``NAME.json`` (algorithm, budget, wall time, environment
arguments, library versions). :class:`LearnedPolicy` loads them and acts through the
:class:`~controllers.protocol.Controller` interface. Nothing is downloaded: policies are
trained here (``scripts/train.py``) or loaded from files the repository ships.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

__all__ = ["ALGORITHMS", "TRAINING_ENV", "LearnedPolicy", "train"]

Algorithm = Literal["ppo", "sac"]
ALGORITHMS: tuple[Algorithm, ...] = ("ppo", "sac")

TRAINING_ENV: dict[str, Any] = {"turbulence": "severe", "randomize": True}
"""Make-kwargs of the training environment: disturbances on, so the policy is robust."""

_HYPER: dict[str, dict[str, Any]] = {
    "ppo": {"n_steps": 1024, "batch_size": 256, "gamma": 0.995, "gae_lambda": 0.95,
            "n_epochs": 10, "learning_rate": 3e-4, "clip_range": 0.2, "ent_coef": 0.0,
            "policy_kwargs": {"log_std_init": -1.0, "net_arch": {"pi": [64, 64],
                                                                "vf": [64, 64]}}},
    "sac": {"learning_rate": 3e-4, "buffer_size": 200_000, "batch_size": 256, "gamma": 0.995,
            "tau": 0.005, "learning_starts": 5_000, "train_freq": 1, "gradient_steps": 1,
            "policy_kwargs": {"net_arch": [128, 128]}},
}


def _paths(path: str | Path) -> tuple[Path, Path, Path]:
    p = Path(path)
    stem = p.with_suffix("") if p.suffix == ".zip" else p
    return (stem.with_suffix(".zip"), stem.parent / (stem.name + ".vecnormalize.pkl"),
            stem.with_suffix(".json"))


def train(algo: Algorithm, path: str | Path, *, timesteps: int, seed: int = 0,
          env_id: str = "hypergym/ReentryPitch-v0",
          env_kwargs: dict[str, Any] | list[dict[str, Any]] | None = None,
          n_envs: int = 4, progress_bar: bool = True,
          log_std_init: float | None = None) -> dict[str, Any]:
    """Train a PPO or SAC policy and save it.

    Parameters
    ----------
    algo : {"ppo", "sac"}
        Algorithm.
    path : str or Path
        Output stem (``.zip``, ``.vecnormalize.pkl`` and ``.json`` are written).
    timesteps : int
        Training budget (environment steps).
    seed : int
        Seed of the algorithm and of the environments.
    env_id : str
        Registered environment id.
    env_kwargs : dict or list of dict, optional
        Make-kwargs (default :data:`TRAINING_ENV`); a list gives each parallel environment its
        own (e.g. one circle each), cycled over the ``n_envs`` environments.
    n_envs : int
        Parallel environments for PPO (SAC uses one, or one per entry of a list of
        make-kwargs).
    progress_bar : bool
        Show SB3's progress bar.
    log_std_init : float, optional
        PPO's initial log standard deviation of the action noise (normalised actions), in
        place of the default -1 (a smaller one explores less violently on unstable plants).

    Returns
    -------
    dict
        The metadata written to the ``.json`` file.
    """
    import gymnasium as gym
    import stable_baselines3 as sb3
    import torch
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    import hypergym  # noqa: F401  (registers the environments)

    if algo not in ALGORITHMS:
        raise ValueError(f"algo={algo!r}: use one of {ALGORITHMS}")
    if int(timesteps) != timesteps or timesteps < 1:
        raise ValueError(f"timesteps={timesteps!r} must be a positive integer")
    torch.set_num_threads(1)
    if isinstance(env_kwargs, list):
        from stable_baselines3.common.monitor import Monitor
        from stable_baselines3.common.vec_env import DummyVecEnv

        n_envs = max(n_envs, len(env_kwargs)) if algo == "ppo" else len(env_kwargs)
        per_env = [dict(env_kwargs[i % len(env_kwargs)]) for i in range(n_envs)]

        def maker(kw: dict[str, Any]) -> Any:
            return lambda: Monitor(gym.make(env_id, **kw))

        venv: Any = DummyVecEnv([maker(kw) for kw in per_env])
        venv.seed(seed)
        kwargs: Any = per_env
    else:
        kwargs = dict(TRAINING_ENV if env_kwargs is None else env_kwargs)
        n_envs = n_envs if algo == "ppo" else 1
        venv = make_vec_env(env_id, n_envs=n_envs, seed=seed, env_kwargs=kwargs)
    hyper = {**_HYPER[algo]}
    if log_std_init is not None:
        if algo != "ppo":
            raise ValueError("log_std_init applies to PPO only")
        hyper["policy_kwargs"] = {**hyper["policy_kwargs"], "log_std_init": float(log_std_init)}
    venv = VecNormalize(venv, norm_obs=True, norm_reward=True, gamma=hyper["gamma"])
    cls = sb3.PPO if algo == "ppo" else sb3.SAC
    model = cls("MlpPolicy", venv, seed=seed, verbose=0, device="cpu", **hyper)
    t0 = time.perf_counter()
    model.learn(total_timesteps=int(timesteps), progress_bar=progress_bar)
    wall = time.perf_counter() - t0
    zip_path, norm_path, meta_path = _paths(path)
    zip_path.parent.mkdir(parents=True, exist_ok=True)
    model.save(zip_path)
    venv.save(str(norm_path))
    meta = {"algo": algo, "env_id": env_id, "env_kwargs": kwargs, "timesteps": int(timesteps),
            "seed": seed, "n_envs": n_envs, "wall_time_s": wall,
            "hyperparameters": hyper, "versions": {
                "stable_baselines3": sb3.__version__, "torch": torch.__version__,
                "gymnasium": gym.__version__}}
    meta_path.write_text(json.dumps(meta, indent=2, default=str))
    return meta


class LearnedPolicy:
    """A saved SB3 policy acting deterministically through the Controller interface.

    Parameters
    ----------
    path : str or Path
        Stem or ``.zip`` path written by :func:`train`.
    """

    def __init__(self, path: str | Path) -> None:
        import pickle

        import stable_baselines3 as sb3

        zip_path, norm_path, meta_path = _paths(path)
        for p in (zip_path, norm_path, meta_path):
            if not p.exists():
                raise FileNotFoundError(
                    f"{p} is missing: train the policy with scripts/train.py first")
        self.meta = json.loads(meta_path.read_text())
        cls = sb3.PPO if self.meta["algo"] == "ppo" else sb3.SAC
        self.model = cls.load(zip_path, device="cpu")
        with norm_path.open("rb") as fh:
            norm = pickle.load(fh)
        self._mean = np.asarray(norm.obs_rms.mean, dtype=np.float64)
        self._std = np.sqrt(np.asarray(norm.obs_rms.var, dtype=np.float64) + norm.epsilon)
        self._clip = float(norm.clip_obs)
        self.name = self.meta["algo"]
        self._layers = _numpy_actor(self.model)

    def reset(self, profile: Any = None, seed: int | None = None) -> None:
        """Nothing to reset: the policy is deterministic and memoryless."""

    def act(self, obs: NDArray[Any], t: float) -> NDArray[np.float32]:
        """Normalised elevon command (the policy's deterministic action)."""
        z = np.clip((np.asarray(obs, dtype=np.float64) - self._mean) / self._std,
                    -self._clip, self._clip)
        for W, b, f in self._layers:
            z = W @ z + b
            if f is not None:
                z = f(z)
        return np.clip(z.astype(np.float32).reshape(-1), -1.0, 1.0)

    def predict_sb3(self, obs: NDArray[Any]) -> NDArray[np.float32]:
        """The same action through SB3's own ``predict`` (slower; for checks)."""
        z = np.clip((np.asarray(obs, dtype=np.float64) - self._mean) / self._std,
                    -self._clip, self._clip)
        action, _ = self.model.predict(z.astype(np.float32), deterministic=True)
        return np.clip(np.asarray(action, dtype=np.float32).reshape(-1), -1.0, 1.0)


def _numpy_actor(model: Any) -> list[tuple[NDArray[np.float64], NDArray[np.float64], Any]]:
    """The deterministic actor of an SB3 PPO or SAC MLP policy as numpy layers.

    PPO: ``action_net(policy_net(obs))`` (the Gaussian's mean); SAC: ``tanh(mu(latent_pi(
    obs)))``. Evaluated in float64, so it agrees with SB3's float32 ``predict`` to ~1e-6;
    about 50x faster per call than going through torch for one observation.
    """
    import torch.nn as nn

    acts = {nn.Tanh: np.tanh, nn.ReLU: lambda v: np.maximum(v, 0.0)}

    def layers(seq: Any) -> list[Any]:
        out: list[Any] = []
        for mod in seq:
            if isinstance(mod, nn.Linear):
                out.append([mod.weight.detach().double().numpy(),
                            mod.bias.detach().double().numpy(), None])
            elif type(mod) in acts and out:
                out[-1][2] = acts[type(mod)]
            else:
                raise ValueError(f"unsupported layer {mod!r} in the policy network")
        return out

    pol = model.policy
    if hasattr(pol, "actor"):  # SAC
        net = layers(pol.actor.latent_pi) + layers([pol.actor.mu])
        net[-1][2] = np.tanh
    else:  # PPO
        net = layers(pol.mlp_extractor.policy_net) + layers([pol.action_net])
    return [(W, b, f) for W, b, f in net]
