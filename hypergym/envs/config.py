"""Configuration of the re-entry pitch environments: make-kwargs, defaults, spaces, options.

One :class:`PitchEnvConfig` is built from the make-kwargs by :func:`make_config` and shared by
:class:`~hypergym.envs.reentry_pitch.ReentryPitchEnv` and
:class:`~hypergym.envs.vector.ReentryPitchVectorEnv`, so both validate alike.

Cost weights. :data:`DEFAULT_Q` and :data:`DEFAULT_R` follow Bryson's rule, each weight the
inverse square of the largest acceptable excursion: 1 deg of angle of attack (about the
tolerance to which an entry angle-of-attack schedule is flown), 1 deg/s of pitch rate, and
5 deg of elevon, a sixth of the +-30 deg authority, so that a quadratic-optimal design leaves
most of the range for trim and saturation margin. With them ``x'Qx`` is the squared state in
degrees and ``u'Ru`` the squared elevon in units of 5 deg. The time-varying LQR of the
controllers uses the same weights, so its cost and the environment's return are comparable.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache
from typing import Any, Literal

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from hypergym import units
from hypergym.envs.randomization import SCALE_KEYS, check_scale, default_ranges, parse_randomize
from hypergym.trajectories import EntryProfile

__all__ = [
    "DEFAULT_DT",
    "DEFAULT_INITIAL_BOUNDS",
    "DEFAULT_LIMITS",
    "DEFAULT_Q",
    "DEFAULT_R",
    "MACH_HIGH",
    "OBS_NAMES",
    "OPTION_KEYS",
    "PITCH_JETS_OFF_QBAR",
    "QBAR_HIGH_KPA",
    "Fidelity",
    "PitchEnvConfig",
    "default_profile",
    "make_config",
    "parse_options",
]

FloatArray = NDArray[np.float64]
Fidelity = Literal["linear", "nonlinear"]

DEG = math.pi / 180.0
DEFAULT_DT = 0.1
"""Default control step (s)."""
DEFAULT_Q = np.diag([1.0 / DEG**2, 1.0 / DEG**2])
"""Default state weight for ``x = [d_alpha (rad), d_q (rad/s)]``: ``diag(1/(1 deg)^2,
1/(1 deg/s)^2)`` (1/rad^2, s^2/rad^2)."""
DEFAULT_R = np.array([[1.0 / (5.0 * DEG) ** 2]])
"""Default control weight for ``u = d_delta_e`` (rad): ``1/(5 deg)^2`` (1/rad^2)."""
DEFAULT_LIMITS = (20.0 * DEG, 20.0 * DEG)
"""Divergence limits on ``|d_alpha|`` (rad) and ``|d_q|`` (rad/s): 20 deg, 20 deg/s."""
DEFAULT_INITIAL_BOUNDS = (1.0 * DEG, 0.5 * DEG)
"""Half-widths of the uniform initial ``d_alpha`` (rad) and ``d_q`` (rad/s): 1 deg, 0.5 deg/s."""
PITCH_JETS_OFF_QBAR = 20.0 * units.LBF / units.FT**2
"""Default episode start, dynamic pressure (Pa): 20 lbf/ft^2 (957.6 Pa), where the Shuttle's
entry autopilot switches its pitch jets off and pitch is held by the elevons alone."""
MACH_HIGH = 30.0
"""Upper observation bound of the Mach number (raised to a profile's maximum if higher)."""
QBAR_HIGH_KPA = 20.0
"""Upper observation bound of the dynamic pressure (kPa; raised likewise)."""
OBS_NAMES = ("d_alpha_deg", "d_q_deg_s", "progress", "mach", "dynamic_pressure_kPa")
"""Observation components, in order."""
_SEVERITIES = ("light", "moderate", "severe")


@cache
def default_profile() -> EntryProfile:
    """The default nominal, :func:`hypergym.trajectories.shuttle_entry` (computed once)."""
    from hypergym.trajectories import shuttle_entry

    return shuttle_entry()


def _positive_pair(name: str, value: Any, unit: str,
                   allow_zero: bool = False) -> tuple[float, float]:
    try:
        arr = np.broadcast_to(np.asarray(value, dtype=float), (2,))
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number or a pair, got {value!r}") from None
    ok = np.all(np.isfinite(arr)) and (np.all(arr >= 0) if allow_zero else np.all(arr > 0))
    if not ok:
        raise ValueError(f"{name} must be finite and {'>=' if allow_zero else '>'} 0, "
                         f"got {value!r} {unit}")
    return float(arr[0]), float(arr[1])


def _weight(name: str, value: Any, n: int) -> FloatArray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim < 2:
        arr = np.diag(np.broadcast_to(arr, (n,))) if n > 1 else arr.reshape(1, 1)
    if arr.shape != (n, n) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be a finite ({n}, {n}) matrix, got {value!r}")
    if not np.allclose(arr, arr.T) or np.min(np.linalg.eigvalsh(0.5 * (arr + arr.T))) < 0:
        raise ValueError(f"{name} must be symmetric positive semi-definite, got {value!r}")
    return 0.5 * (arr + arr.T)


@dataclass(frozen=True, eq=False)
class PitchEnvConfig:
    """Validated make-kwargs and derived quantities (see the env's ``## Arguments``)."""

    profile: EntryProfile
    dt: float
    t0: float
    n_steps: int
    turbulence: str | None
    draws: dict[str, tuple[float, float]]
    ranges: dict[str, tuple[float, float]]
    sensor_noise: tuple[float, float] | None
    fidelity: Fidelity
    initial_bounds: tuple[float, float]
    Q: FloatArray
    R: FloatArray
    limits: tuple[float, float]
    delta_e_max: float
    schedule: NDArray[np.float32]
    obs_low: NDArray[np.float32]
    obs_high: NDArray[np.float32]

    def observation_space(self) -> spaces.Box:
        """Single-environment observation space (float32, finite bounds)."""
        return spaces.Box(self.obs_low, self.obs_high, dtype=np.float32)

    @staticmethod
    def action_space() -> spaces.Box:
        """Single-environment action space: normalised elevon in ``[-1, 1]``."""
        return spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)

    def check_initial_state(self, value: Any) -> tuple[float, float]:
        """Validate ``options["initial_state"]`` (rad, rad/s) against the limits."""
        try:
            arr = np.asarray(value, dtype=float).reshape(2)
        except (TypeError, ValueError):
            raise ValueError(f"initial_state must be (d_alpha [rad], d_q [rad/s]), "
                             f"got {value!r}") from None
        if not (np.all(np.isfinite(arr)) and abs(arr[0]) <= self.limits[0]
                and abs(arr[1]) <= self.limits[1]):
            raise ValueError(f"initial_state={value!r} must be finite and within the divergence "
                             f"limits {self.limits} (rad, rad/s)")
        return float(arr[0]), float(arr[1])


def _start_time(profile: EntryProfile, qbar: float) -> float:
    q = profile.dynamic_pressure
    if qbar <= q[0]:
        return float(profile.t[0])
    above = np.nonzero(q >= qbar)[0]
    if above.size == 0:
        raise ValueError(f"start_dynamic_pressure={qbar!r} Pa is never reached on the profile "
                         f"(peak {q.max():.6g} Pa)")
    i = int(above[0])
    f = (qbar - q[i - 1]) / (q[i] - q[i - 1])
    return float(profile.t[i - 1] + f * (profile.t[i] - profile.t[i - 1]))


def make_config(
    *,
    profile: EntryProfile | None = None,
    dt: float = DEFAULT_DT,
    start_dynamic_pressure: float = PITCH_JETS_OFF_QBAR,
    turbulence: str | None = None,
    randomize: bool | Mapping[str, Any] = False,
    sensor_noise: float | tuple[float, float] | None = None,
    fidelity: str = "linear",
    initial_bounds: tuple[float, float] = DEFAULT_INITIAL_BOUNDS,
    Q: Any = None,
    R: Any = None,
    limits: tuple[float, float] = DEFAULT_LIMITS,
) -> PitchEnvConfig:
    """Validate the make-kwargs of the re-entry pitch environments.

    Raises
    ------
    ValueError
        For any out-of-range or malformed value (the message names it).
    """
    p = default_profile() if profile is None else profile
    if not isinstance(p, EntryProfile):
        raise ValueError(f"profile must be an EntryProfile, got {type(p).__name__}")
    dt = float(dt)
    if not (math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be positive and finite, got {dt!r} s")
    if not (math.isfinite(start_dynamic_pressure) and start_dynamic_pressure >= 0):
        raise ValueError(f"start_dynamic_pressure must be >= 0, got {start_dynamic_pressure!r}")
    t0 = _start_time(p, float(start_dynamic_pressure))
    n_steps = int(np.floor((p.t[-1] - t0) / dt + 1e-9))
    if n_steps < 1:
        raise ValueError(f"dt={dt!r} s is longer than the episode ({p.t[-1] - t0:.6g} s)")
    if turbulence is not None and turbulence not in _SEVERITIES:
        raise ValueError(f"turbulence must be None or one of {_SEVERITIES}, got {turbulence!r}")
    if fidelity not in ("linear", "nonlinear"):
        raise ValueError(f"fidelity must be 'linear' or 'nonlinear', got {fidelity!r}")
    ranges = default_ranges(p.vehicle)
    draws = parse_randomize(randomize, ranges)
    if draws and fidelity == "nonlinear":
        raise ValueError("randomize is not available with fidelity='nonlinear'")
    noise = None if sensor_noise is None else _positive_pair(
        "sensor_noise", sensor_noise, "(rad, rad/s)", allow_zero=True)
    lim = _positive_pair("limits", limits, "(rad, rad/s)")
    init = _positive_pair("initial_bounds", initial_bounds, "(rad, rad/s)", allow_zero=True)
    if init[0] > lim[0] or init[1] > lim[1]:
        raise ValueError(f"initial_bounds={initial_bounds!r} exceed the limits {lim}")
    t = t0 + dt * np.arange(n_steps + 1)
    mach = p.interpolate("mach", t=t)
    qbar = p.interpolate("dynamic_pressure", t=t) / 1e3
    schedule = np.stack([np.arange(n_steps + 1) / n_steps, mach, qbar], axis=1)
    high = np.array([lim[0] / DEG, lim[1] / DEG, 1.0, max(MACH_HIGH, math.ceil(mach.max())),
                     max(QBAR_HIGH_KPA, math.ceil(qbar.max()))], dtype=np.float32)
    low = np.array([-high[0], -high[1], 0.0, 0.0, 0.0], dtype=np.float32)
    sched32 = np.clip(schedule.astype(np.float32), low[2:], high[2:])
    return PitchEnvConfig(
        profile=p, dt=dt, t0=t0, n_steps=n_steps, turbulence=turbulence, draws=draws,
        ranges=ranges, sensor_noise=noise, fidelity=fidelity,  # type: ignore[arg-type]
        initial_bounds=init, Q=_weight("Q", DEFAULT_Q if Q is None else Q, 2),
        R=_weight("R", DEFAULT_R if R is None else R, 1), limits=lim,
        delta_e_max=float(p.vehicle.delta_e_max), schedule=sched32, obs_low=low, obs_high=high,
    )


OPTION_KEYS = ("initial_state", *SCALE_KEYS)
"""Keys accepted by ``reset(options=...)``."""


def parse_options(
    config: PitchEnvConfig, options: Mapping[str, Any] | None
) -> tuple[dict[str, float], tuple[float, float] | None]:
    """Validate ``reset(options=...)``: fixed scale factors and the initial state.

    Returns
    -------
    scales : dict
        Scale factors set explicitly (keys of :data:`OPTION_KEYS` ending in ``_scale``).
    initial_state : tuple or None
        ``(d_alpha [rad], d_q [rad/s])`` if given.

    Raises
    ------
    ValueError
        For an unknown key or an out-of-range value (named), or a scale factor in the
        nonlinear-fidelity mode.
    """
    if options is None:
        return {}, None
    if not isinstance(options, Mapping):
        raise ValueError(f"options must be a dict, got {type(options).__name__}")
    unknown = [k for k in options if k not in OPTION_KEYS]
    if unknown:
        raise ValueError(f"unknown reset option(s) {unknown}; known: {list(OPTION_KEYS)}")
    fixed = {k: check_scale(k, v, config.ranges) for k, v in options.items()
             if k != "initial_state"}
    if fixed and config.fidelity == "nonlinear":
        raise ValueError(f"scale factors {sorted(fixed)} are not available with "
                         "fidelity='nonlinear'")
    x0 = options.get("initial_state")
    return fixed, None if x0 is None else config.check_initial_state(x0)
