"""Environment specifications: what an env needs besides its plant's physics.

An :class:`EnvSpec` is built, validated, from a family's frozen parameter dataclass (its
make-kwargs with their defaults, written once:
:class:`~hypergym.envs.reentry_pitch.ReentryPitchParams`,
:class:`~hypergym.envs.minor_circle.MinorCircleParams`), and is shared by the scalar env
(:class:`~hypergym.envs.ltv_env.LTVEnv`), the native vector env and the registry.

To add an environment:

1. Write (or reuse) a plant (:mod:`hypergym.models.plant`).
2. Write a frozen dataclass of its make-kwargs with their defaults (subclass
   :class:`EnvParams`), and a ``spec()`` method that validates them and returns an
   :class:`EnvSpec`: the observation layout and bounds, the actions and their limits, ``Q`` and
   ``R``, the divergence limits, the initial dispersion, the randomisation ranges, the
   disturbances, the fidelity mode and the task window.
3. Subclass :class:`~hypergym.envs.ltv_env.LTVEnv` and
   :class:`~hypergym.envs.ltv_vector.LTVVectorEnv` with ``params_type`` set, and write the
   env's docstring in Gymnasium's layout.
4. Register the id in :mod:`hypergym.envs.registration` (scalar and vector entry points).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from hypergym.envs.randomization import check_scale
from hypergym.envs.validate import options_dict, real, real_vector, weight
from hypergym.models.plant import LTVPlant

__all__ = ["SEVERITIES", "EnvParams", "EnvSpec", "ResetOptions", "Window", "ceil_bound",
           "noise_vector", "parse_window", "positive_dt", "severity"]

FloatArray = NDArray[np.float64]
SEVERITIES = ("light", "moderate", "severe")
"""Turbulence severities of MIL-F-8785C."""


@dataclass(frozen=True)
class Window:
    """A task window of an environment's episodes.

    Episodes start at a time drawn uniformly in ``[start_min, start_max]`` (s after the start
    of the episode grid) and last ``duration`` s at most.
    """

    start_min: float
    start_max: float
    duration: float


def parse_window(value: Any, horizon: float) -> Window | None:
    """Validate the ``window`` make-kwarg, ``None`` or ``(start_min, start_max, duration)`` (s).

    Raises
    ------
    ValueError
        Naming the bad entry: not three real numbers, a negative or reversed start range, a
        start at or after the end of the grid (``horizon`` s), or a non-positive duration.
    """
    if value is None:
        return None
    if isinstance(value, Window):
        value = (value.start_min, value.start_max, value.duration)
    try:
        lo, hi, dur = value
    except (TypeError, ValueError):
        raise ValueError(f"window must be None or (start_min, start_max, duration) in s, got "
                         f"{value!r}") from None
    lo = real("window start_min", lo, low=0.0, strict=False, unit="s")
    hi = real("window start_max", hi, low=lo, strict=False, unit="s")
    dur = real("window duration", dur, low=0.0, unit="s")
    if hi >= horizon:
        raise ValueError(f"window start_max={hi!r} s must be before the end of the episode "
                         f"grid ({horizon:.6g} s)")
    return Window(lo, hi, dur)


@dataclass(frozen=True)
class EnvParams:
    """Base of the make-kwargs dataclasses: the make-kwargs every env has.

    Built from keywords by :meth:`from_kwargs`, which names an unknown one.

    Attributes
    ----------
    dt : float
        Control step (s).
    turbulence : {None, "light", "moderate", "severe"}
        Dryden severity.
    randomize : bool or mapping
        Scale factors drawn at every reset (``True``: all, over their documented ranges).
    sensor_noise : None, float or sequence
        Standard deviations of the measurement noise (SI).
    initial_bounds, limits : None or sequence
        Half-widths of the uniform initial state and divergence limits (SI); None: the
        family's defaults.
    Q, R : None or array_like
        Cost weights (or their diagonals); None: the family's Bryson weights.
    window : None or (start_min, start_max, duration)
        Task window (s).
    """

    family: ClassVar[str] = ""

    dt: float = 0.1
    turbulence: str | None = None
    randomize: bool | Mapping[str, Any] = False
    sensor_noise: Any = None
    initial_bounds: Any = None
    Q: Any = None
    R: Any = None
    limits: Any = None
    window: Any = None

    def common(self, *, n: int, m: int, horizon: float, limits: Any, initial_bounds: Any,
               Q: Any, R: Any, unit: str = "SI") -> dict[str, Any]:
        """Validate the make-kwargs every env has, with the family's defaults.

        Parameters
        ----------
        n, m : int
            States and inputs of the plant.
        horizon : float
            Duration of the episode grid (s), for the window.
        limits, initial_bounds, Q, R
            The family's defaults for the make-kwargs left at None.
        unit : str
            Units of the states, for messages.

        Returns
        -------
        dict
            ``turbulence``, ``sensor_noise``, ``limits``, ``initial_bounds``, ``Q``, ``R`` and
            ``window`` of :class:`EnvSpec`, validated.
        """
        lim = real_vector("limits", limits if self.limits is None else self.limits, n,
                          allow_zero=False, unit=unit)
        init = real_vector("initial_bounds", initial_bounds if self.initial_bounds is None
                           else self.initial_bounds, n, allow_zero=True, unit=unit)
        if np.any(init > lim):
            raise ValueError(f"initial_bounds={init.tolist()} exceed the limits {lim.tolist()}")
        return {"turbulence": severity(self.turbulence),
                "sensor_noise": noise_vector(self.sensor_noise, n),
                "limits": lim, "initial_bounds": init,
                "Q": weight("Q", Q if self.Q is None else self.Q, n),
                "R": weight("R", R if self.R is None else self.R, m),
                "window": parse_window(self.window, horizon)}

    @classmethod
    def from_kwargs(cls, **kwargs: Any) -> Any:
        """The parameters of these make-kwargs (the others keep their defaults).

        Raises
        ------
        TypeError
            For an unknown keyword, naming it and listing the known ones.
        """
        names = [f.name for f in dataclasses.fields(cls)]
        unknown = sorted(set(kwargs) - set(names))
        if unknown:
            raise TypeError(f"{cls.family or cls.__name__} got unexpected keyword argument(s) "
                            f"{unknown}; known: {names}")
        return cls(**kwargs)


@dataclass(frozen=True)
class ResetOptions:
    """Validated ``reset(options=...)`` of one environment."""

    scales: dict[str, float]
    initial_state: FloatArray | None
    start: float | None


@dataclass(frozen=True, eq=False)
class EnvSpec:
    """A validated environment specification over a plant.

    Attributes
    ----------
    name : str
        The environment's name (for messages).
    plant : LTVPlant
        The physics, on the episode grid.
    obs_names : tuple of str
        Observation rows: the measured states, then ``progress`` and the plant's scheduling
        variables.
    to_obs : ndarray, shape (n,)
        Factor from a state (SI) to its observation (deg, deg/s, m/s).
    obs_low, obs_high : ndarray of float32
        Observation bounds.
    u_max : ndarray, shape (m,)
        Input (SI) of a unit action, per action.
    Q, R : ndarray
        Cost weights of the states and inputs (SI).
    limits : ndarray, shape (n,)
        Divergence limits of the states (SI).
    initial_bounds : ndarray, shape (n,)
        Half-widths of the uniform initial state (SI).
    scale_ranges : dict
        Documented range of every scale factor of the plant.
    draws : dict
        Ranges of the scale factors drawn at every reset.
    sensor_noise : ndarray or None
        Standard deviations of the measurement noise (SI).
    turbulence : str or None
        Dryden severity.
    gust_update_interval : float
        Time between updates of the gusts' flight condition (s).
    fidelity : str
        ``"linear"`` (the plant's ZOH) or ``"nonlinear"`` (its nonlinear stepper).
    window : Window or None
        The task window.
    signals_end : bool
        Whether the env itself truncates at the end of the nominal (the minor-circle envs,
        whose length depends on their make-kwargs), or leaves it to the registration's
        ``max_episode_steps`` (the re-entry env). A started-late or windowed episode always
        truncates itself at its end.
    free_limits : ndarray or None
        In a 6-DoF nonlinear-fidelity mode, the divergence limits (SI) of the eight local
        states ``[du, d_alpha, dq, d_theta, d_beta, dp, dr, d_phi]``, of which those outside
        the loop (free there) also end an episode (:meth:`RigidBodyStepper.outside
        <hypergym.models.rigid_body_stepper.RigidBodyStepper.outside>`); None otherwise.
    """

    name: str
    plant: LTVPlant
    obs_names: tuple[str, ...]
    to_obs: FloatArray
    obs_low: NDArray[np.float32]
    obs_high: NDArray[np.float32]
    u_max: FloatArray
    Q: FloatArray
    R: FloatArray
    limits: FloatArray
    initial_bounds: FloatArray
    scale_ranges: dict[str, tuple[float, float]]
    draws: dict[str, tuple[float, float]]
    sensor_noise: FloatArray | None
    turbulence: str | None
    gust_update_interval: float
    fidelity: str
    window: Window | None
    signals_end: bool
    free_limits: FloatArray | None = None

    @property
    def n_states(self) -> int:
        """States of the plant."""
        return len(self.plant.states)

    @property
    def n_actions(self) -> int:
        """Actions (inputs of the plant)."""
        return len(self.u_max)

    @property
    def n_steps(self) -> int:
        """Steps of the episode grid."""
        return self.plant.grid.n_steps

    @property
    def dt(self) -> float:
        """Control step (s)."""
        return self.plant.grid.dt

    @property
    def t0(self) -> float:
        """Start of the episode grid (s)."""
        return self.plant.grid.t0

    @cached_property
    def schedule_rows(self) -> NDArray[np.float32]:
        """Observation rows at every step boundary with the states zero.

        Progress ``k / n_steps`` and the scheduling variables, clipped to their bounds.
        """
        n, g = self.n_states, self.plant.grid
        sched = np.concatenate([(np.arange(g.n_steps + 1) / g.n_steps)[:, None],
                                self.plant.schedule], axis=1)
        rows = np.zeros((g.n_steps + 1, len(self.obs_names)), dtype=np.float32)
        rows[:, n:] = np.clip(sched.astype(np.float32), self.obs_low[n:], self.obs_high[n:])
        return rows

    @cached_property
    def obs_high_states(self) -> FloatArray:
        """Observation bounds of the states as float64."""
        return self.obs_high[:self.n_states].astype(np.float64)

    def observation_space(self) -> spaces.Box:
        """Observation space of one environment (float32, finite bounds)."""
        return spaces.Box(self.obs_low, self.obs_high, dtype=np.float32)

    def action_space(self) -> spaces.Box:
        """Action space of one environment: every input normalised to ``[-1, 1]``."""
        return spaces.Box(-1.0, 1.0, shape=(self.n_actions,), dtype=np.float32)

    def option_keys(self) -> tuple[str, ...]:
        """Keys accepted by ``reset(options=...)``."""
        return ("initial_state", "start", *self.plant.scale_keys)

    def check_initial_state(self, value: Any) -> FloatArray:
        """Validate ``options["initial_state"]`` (SI) against the limits."""
        n = self.n_states
        names = tuple(s.name for s in self.plant.states)
        arr = np.asarray(value)
        if arr.dtype == object:  # one row of a vector env's per-env options
            arr = np.asarray(arr.tolist())
        if arr.dtype.kind not in "fiu" or arr.size != n:
            raise ValueError(f"initial_state must be {n} real numbers {names} (SI), got "
                             f"{value!r}")
        x = arr.astype(np.float64).reshape(n)
        if not (np.all(np.isfinite(x)) and np.all(np.abs(x) <= self.limits)):
            raise ValueError(f"initial_state={value!r} must be finite and within the divergence "
                             f"limits {self.limits.tolist()} (SI)")
        return x

    def parse_options(self, options: Mapping[str, Any] | None) -> ResetOptions:
        """Validate ``reset(options=...)``.

        Raises
        ------
        ValueError
            For an unknown key or an out-of-range value (named), or a scale factor in the
            nonlinear-fidelity mode.
        """
        opts = options_dict(options)
        keys = self.option_keys()
        unknown = [k for k in opts if k not in keys]
        if unknown:
            raise ValueError(f"unknown reset option(s) {unknown}; known: {list(keys)}")
        fixed = {k: check_scale(k, v, self.scale_ranges) for k, v in opts.items()
                 if k.endswith("_scale")}
        if fixed and self.fidelity == "nonlinear":
            raise ValueError(f"scale factors {sorted(fixed)} are not available with "
                             "fidelity='nonlinear'")
        x0 = opts.get("initial_state")
        start = opts.get("start")
        if start is not None:
            start = real("start", start, low=0.0, strict=False, unit="s")
            horizon = self.n_steps * self.dt
            if start >= horizon:
                raise ValueError(f"start={start!r} s must be before the end of the episode "
                                 f"grid ({horizon:.6g} s)")
        return ResetOptions(fixed, None if x0 is None else self.check_initial_state(x0), start)


def noise_vector(value: Any, n: int) -> FloatArray | None:
    """The ``sensor_noise`` make-kwarg: ``None`` or ``n`` standard deviations ``>= 0`` (SI)."""
    return None if value is None else real_vector("sensor_noise", value, n, allow_zero=True)


def severity(value: Any) -> str | None:
    """The ``turbulence`` make-kwarg: ``None`` or one of :data:`SEVERITIES`."""
    if value is not None and value not in SEVERITIES:
        raise ValueError(f"turbulence must be None or one of {SEVERITIES}, got {value!r}")
    return value


def positive_dt(value: Any) -> float:
    """The ``dt`` make-kwarg: a positive finite real (s)."""
    return real("dt", value, low=0.0, unit="s")


def ceil_bound(default: float, values: FloatArray) -> float:
    """``default``, raised to ``ceil(max(values))`` if that is higher."""
    return max(default, math.ceil(float(np.max(values))))
