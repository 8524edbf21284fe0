"""Configuration of the minor-circle environments: loops, make-kwargs, defaults, spaces.

One :class:`MinorCircleEnvConfig` is built from the make-kwargs by :func:`make_config` and
shared by the longitudinal, lateral and coupled environments of
:mod:`hypergym.envs.minor_circle`.

Loops (:data:`LOOPS`). Each loop is a block of the local-coordinate LTV model of
:mod:`hypergym.models.minor_circle` with its own inputs and gust channels:

=============  ==========================================  ===========================
loop           states (SI)                                  actions (normalised)
=============  ==========================================  ===========================
``long``       ``du`` (m/s), ``d_alpha``, ``dq``, ``d_theta``  elevon (and thrust)
``lat``        ``d_beta``, ``dp``, ``dr``, ``d_phi``           aileron, rudder
``coupled``    the eight above, with their coupling             elevon, aileron, rudder
                                                                (and thrust)
=============  ==========================================  ===========================

Angles in rad and rates in rad/s inside; observations are in deg and deg/s.

Cost weights (Bryson's rule, each weight the inverse square of the largest acceptable
excursion, as for the re-entry env): 1 deg of angle of attack and sideslip, 1 deg/s of pitch
and yaw rate, 2 deg/s of roll rate, 2 deg of pitch and bank attitude, 20 m/s of speed (about
1 % of the speed at the start of the program, 0.2 % at its end: the program is a schedule of
speed, not a speed to hold to the metre per second); 5 deg of every surface (a sixth of the
elevon's +-30 deg, a third of the aileron's +-15 deg, a quarter of the rudder's +-20 deg) and
5 % of the weight of thrust. The speed and attitude weights are looser because the phugoid and
spiral modes they measure are slow and need not be held as tightly.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from hypergym.envs.randomization import check_scale, parse_randomize
from hypergym.trajectories.minor_circle import MinorCircleProfile, cached_profile

__all__ = [
    "DEFAULT_DT",
    "DEFAULT_EPS",
    "DEFAULT_R_BAR",
    "LOOPS",
    "MC_OPTION_KEYS",
    "MC_SCALE_KEYS",
    "MC_SCALE_RANGES",
    "THRUST_PER_ACTION",
    "Loop",
    "MinorCircleEnvConfig",
    "cached_profile",
    "make_config",
    "parse_options",
]

FloatArray = NDArray[np.float64]
DEG = math.pi / 180.0
DEFAULT_DT = 0.05
"""Default control step (s): 13 steps per period of the fastest mode (short period at
``s = 1.4``, 4.7 rad/s)."""
DEFAULT_R_BAR = 0.5
"""Default normalised circle radius (-)."""
DEFAULT_EPS = 1e-3
"""Default speed of the speed program (-): 56 s from ``s = 0.2`` to 1.4 at 33 km."""
_SEVERITIES = ("light", "moderate", "severe")
THRUST_PER_ACTION = 1.0
"""Thrust change of a unit thrust action, in weights (-): a tenth of the engine's 0-10 W."""


@dataclass(frozen=True)
class Loop:
    """One loop of the minor-circle model.

    Attributes
    ----------
    name : str
        ``"long"``, ``"lat"`` or ``"coupled"``.
    rows : tuple of int
        Indices of its states in the 12-state local model.
    states : tuple of str
        Observation names of the states.
    angle : tuple of bool
        Whether each state is an angle or rate (observed in deg, deg/s) or a speed (m/s).
    surfaces : tuple of int
        Columns of ``[T, delta_e, delta_a, delta_r]`` of the loop's control surfaces, in action
        order (the thrust, column 0, comes first when enabled).
    gusts : tuple of int
        Columns of ``[u_g, v_g, w_g, p_g, q_g, r_g]`` that act on the loop.
    q_scale : tuple of float
        Bryson excursions of the states (SI), ``Q = diag(1 / q_scale^2)``.
    init : tuple of float
        Half-widths of the uniform initial state (SI).
    limits : tuple of float
        Divergence limits of the states (SI).
    """

    name: str
    rows: tuple[int, ...]
    states: tuple[str, ...]
    angle: tuple[bool, ...]
    surfaces: tuple[int, ...]
    gusts: tuple[int, ...]
    q_scale: tuple[float, ...]
    init: tuple[float, ...]
    limits: tuple[float, ...]

    @property
    def n(self) -> int:
        """Number of states."""
        return len(self.rows)


_LONG = dict(rows=(0, 1, 2, 3), states=("du", "d_alpha", "dq", "d_theta"),
             angle=(False, True, True, True), surfaces=(1,), gusts=(0, 2, 4),
             q_scale=(20.0, DEG, DEG, 2 * DEG), init=(2.0, DEG, 0.5 * DEG, 0.5 * DEG),
             limits=(200.0, 20 * DEG, 20 * DEG, 30 * DEG))
_LAT = dict(rows=(4, 5, 6, 7), states=("d_beta", "dp", "dr", "d_phi"),
            angle=(True, True, True, True), surfaces=(2, 3), gusts=(1, 3, 5),
            q_scale=(DEG, 2 * DEG, DEG, 2 * DEG), init=(DEG, DEG, 0.5 * DEG, DEG),
            limits=(20 * DEG, 40 * DEG, 20 * DEG, 45 * DEG))


def _join(a: dict[str, Any], b: dict[str, Any], key: str) -> tuple[Any, ...]:
    return tuple(a[key]) + tuple(b[key])


LOOPS: dict[str, Loop] = {
    "long": Loop("long", **_LONG),  # type: ignore[arg-type]
    "lat": Loop("lat", **_LAT),  # type: ignore[arg-type]
    "coupled": Loop("coupled", _join(_LONG, _LAT, "rows"), _join(_LONG, _LAT, "states"),
                    _join(_LONG, _LAT, "angle"), (1, 2, 3), (0, 1, 2, 3, 4, 5),
                    _join(_LONG, _LAT, "q_scale"), _join(_LONG, _LAT, "init"),
                    _join(_LONG, _LAT, "limits")),
}
"""The loops, by name."""

MC_SCALE_KEYS = ("density_scale", "force_scale", "moment_scale", "inertia_scale",
                 "control_scale")
"""Randomised scale factors of the minor-circle envs, in the order of a scale vector."""
MC_SCALE_RANGES: dict[str, tuple[float, float]] = {
    "density_scale": (0.8, 1.2), "force_scale": (0.9, 1.1), "moment_scale": (0.8, 1.2),
    "inertia_scale": (0.9, 1.1), "control_scale": (0.8, 1.2)}
"""Documented ranges: density as for the re-entry env (day-to-day variability about the
standard); the aerodynamic force and moment coefficients +-10 % and +-20 % (assumed: the panel
method's Newtonian coefficients carry no stated uncertainty, and moments, differences of
forces, are the less certain); the inertia +-10 % (the uniform-pyramid estimate); control
effectiveness +-20 % (assumed, as for the Shuttle's ``C_m_delta_e``)."""
MC_OPTION_KEYS = ("initial_state", *MC_SCALE_KEYS)
"""Keys accepted by ``reset(options=...)``."""


@dataclass(frozen=True, eq=False)
class MinorCircleEnvConfig:
    """Validated make-kwargs and derived quantities (see the envs' ``## Arguments``)."""

    loop: Loop
    profile: MinorCircleProfile
    dt: float
    n_steps: int
    thrust: bool
    inputs: tuple[int, ...]
    u_max: FloatArray
    turbulence: str | None
    draws: dict[str, tuple[float, float]]
    sensor_noise: FloatArray | None
    initial_bounds: FloatArray
    Q: FloatArray
    R: FloatArray
    limits: FloatArray
    to_obs: FloatArray
    schedule: NDArray[np.float32]
    obs_low: NDArray[np.float32]
    obs_high: NDArray[np.float32]

    @cached_property
    def schedule_rows(self) -> NDArray[np.float32]:
        """Observation rows with the state part zero and the scheduling variables filled."""
        rows = np.zeros((self.n_steps + 1, self.loop.n + 4), dtype=np.float32)
        rows[:, self.loop.n:] = self.schedule
        return rows

    @cached_property
    def obs_high_states(self) -> FloatArray:
        """Observation bounds of the states (deg, deg/s, m/s) as float64."""
        return self.obs_high[:self.loop.n].astype(np.float64)

    def observation_space(self) -> spaces.Box:
        """Observation space (float32, finite bounds)."""
        return spaces.Box(self.obs_low, self.obs_high, dtype=np.float32)

    def action_space(self) -> spaces.Box:
        """Action space: every input normalised to ``[-1, 1]``."""
        return spaces.Box(-1.0, 1.0, shape=(len(self.inputs),), dtype=np.float32)

    def check_initial_state(self, value: Any) -> FloatArray:
        """Validate ``options["initial_state"]`` (SI) against the limits."""
        n = self.loop.n
        try:
            arr = np.asarray(value, dtype=float).reshape(n)
        except (TypeError, ValueError):
            raise ValueError(f"initial_state must be {n} numbers {self.loop.states} (SI), "
                             f"got {value!r}") from None
        if not (np.all(np.isfinite(arr)) and np.all(np.abs(arr) <= self.limits)):
            raise ValueError(f"initial_state={value!r} must be finite and within the divergence "
                             f"limits {self.limits.tolist()} (SI)")
        return arr


def _vector(name: str, value: Any, n: int, *, allow_zero: bool) -> FloatArray:
    try:
        arr = np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy()
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number or {n} numbers, got {value!r}") from None
    ok = np.all(np.isfinite(arr)) and (np.all(arr >= 0) if allow_zero else np.all(arr > 0))
    if not ok:
        raise ValueError(f"{name} must be finite and {'>= 0' if allow_zero else '> 0'}, "
                         f"got {value!r}")
    return arr


def _weight(name: str, value: Any, n: int) -> FloatArray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim < 2:
        try:
            arr = np.diag(np.broadcast_to(arr, (n,)))
        except ValueError:
            raise ValueError(f"{name} must be a ({n}, {n}) matrix or {n} diagonal entries, "
                             f"got {value!r}") from None
    if arr.shape != (n, n) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be a finite ({n}, {n}) matrix, got {value!r}")
    if not np.allclose(arr, arr.T) or np.min(np.linalg.eigvalsh(0.5 * (arr + arr.T))) < 0:
        raise ValueError(f"{name} must be symmetric positive semi-definite, got {value!r}")
    return 0.5 * (arr + arr.T)


def make_config(
    loop: str,
    *,
    r_bar: float = DEFAULT_R_BAR,
    eps: float = DEFAULT_EPS,
    altitude: float | None = None,
    profile: MinorCircleProfile | None = None,
    dt: float = DEFAULT_DT,
    thrust: bool = False,
    turbulence: str | None = None,
    randomize: bool | Mapping[str, Any] = False,
    sensor_noise: Any = None,
    initial_bounds: Any = None,
    Q: Any = None,
    R: Any = None,
    limits: Any = None,
) -> MinorCircleEnvConfig:
    """Validate the make-kwargs of a minor-circle environment.

    Raises
    ------
    ValueError
        For any out-of-range or malformed value (the message names it), including a circle
        and speed program that cannot be trimmed.
    """
    if loop not in LOOPS:
        raise ValueError(f"unknown loop {loop!r}; known: {sorted(LOOPS)}")
    lp = LOOPS[loop]
    if profile is None:
        for name, v in (("r_bar", r_bar), ("eps", eps)):
            if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a positive finite number, got {v!r}")
        if r_bar > 1.0:
            raise ValueError(f"r_bar={r_bar!r} must be in (0, 1] (1 is the great circle)")
        if altitude is not None and not (math.isfinite(altitude) and altitude > 0):
            raise ValueError(f"altitude must be positive and finite (m), got {altitude!r}")
        p = cached_profile(float(r_bar), float(eps), None if altitude is None
                           else float(altitude))
    elif isinstance(profile, MinorCircleProfile):
        p = profile
    else:
        raise ValueError(f"profile must be a MinorCircleProfile, got {type(profile).__name__}")
    dt = float(dt)
    if not (math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be positive and finite, got {dt!r} s")
    duration = float(p.t[-1] - p.t[0])
    n_steps = int(np.floor(duration / dt + 1e-9))
    if n_steps < 1:
        raise ValueError(f"dt={dt!r} s is longer than the speed program ({duration:.6g} s)")
    if not isinstance(thrust, bool):
        raise ValueError(f"thrust must be True or False, got {thrust!r}")
    if thrust and loop == "lat":
        raise ValueError("thrust=True needs the 'long' or 'coupled' loop: thrust does not act "
                         "on the lateral states")
    if turbulence is not None and turbulence not in _SEVERITIES:
        raise ValueError(f"turbulence must be None or one of {_SEVERITIES}, got {turbulence!r}")
    draws = parse_randomize(randomize, MC_SCALE_RANGES)
    n = lp.n
    noise = None if sensor_noise is None else _vector("sensor_noise", sensor_noise, n,
                                                      allow_zero=True)
    lim = _vector("limits", lp.limits if limits is None else limits, n, allow_zero=False)
    init = _vector("initial_bounds", lp.init if initial_bounds is None else initial_bounds, n,
                   allow_zero=True)
    if np.any(init > lim):
        raise ValueError(f"initial_bounds={init.tolist()} exceed the limits {lim.tolist()}")
    veh = p.vehicle
    lims = veh.limits
    surf_max = {i: float(np.max(np.abs(r))) for i, r in
                ((1, lims.delta_e), (2, lims.delta_a), (3, lims.delta_r))}
    inputs = ((0,) if thrust else ()) + lp.surfaces
    u_max = np.array([THRUST_PER_ACTION * veh.weight if i == 0 else surf_max[i]
                      for i in inputs])
    r_scale = np.array([0.05 * veh.weight if i == 0 else 5 * DEG for i in inputs])
    Qd = np.diag(1.0 / np.asarray(lp.q_scale) ** 2)
    to_obs = np.array([1.0 / DEG if a else 1.0 for a in lp.angle])
    # scheduling variables: progress, speed ratio, nominal bank (deg), dynamic pressure (kPa)
    t = p.t[0] + dt * np.arange(n_steps + 1)
    s = np.interp(t, p.t, p.s)
    bank = np.interp(t, p.t, p.bank) / DEG
    rho = float(np.asarray(p.atmosphere.density(p.altitude)))
    qbar = 0.5 * rho * np.interp(t, p.t, p.speed) ** 2 / 1e3
    schedule = np.stack([np.arange(n_steps + 1) / n_steps, s, bank, qbar], axis=1)
    # the bank passes 90 deg on banked circles at high speed (106 deg at the end on r_bar = 0.5)
    high = np.concatenate([lim * to_obs, [1.0, 2.0, 180.0, max(100.0, math.ceil(qbar.max()))]])
    low = np.concatenate([-lim * to_obs, [0.0, 0.0, -180.0, 0.0]])
    return MinorCircleEnvConfig(
        loop=lp, profile=p, dt=dt, n_steps=n_steps, thrust=thrust, inputs=inputs, u_max=u_max,
        turbulence=turbulence, draws=draws, sensor_noise=noise, initial_bounds=init,
        Q=_weight("Q", Qd if Q is None else Q, n),
        R=_weight("R", np.diag(1.0 / r_scale**2) if R is None else R, len(inputs)),
        limits=lim, to_obs=to_obs, schedule=schedule.astype(np.float32),
        obs_low=low.astype(np.float32), obs_high=high.astype(np.float32))


def parse_options(config: MinorCircleEnvConfig, options: Mapping[str, Any] | None
                  ) -> tuple[dict[str, float], FloatArray | None]:
    """Validate ``reset(options=...)``: fixed scale factors and the initial state (SI).

    Raises
    ------
    ValueError
        For an unknown key or an out-of-range value (named).
    """
    if options is None:
        return {}, None
    if not isinstance(options, Mapping):
        raise ValueError(f"options must be a dict, got {type(options).__name__}")
    unknown = [k for k in options if k not in MC_OPTION_KEYS]
    if unknown:
        raise ValueError(f"unknown reset option(s) {unknown}; known: {list(MC_OPTION_KEYS)}")
    fixed = {k: check_scale(k, v, MC_SCALE_RANGES) for k, v in options.items()
             if k != "initial_state"}
    x0 = options.get("initial_state")
    return fixed, None if x0 is None else config.check_initial_state(x0)
