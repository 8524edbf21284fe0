"""The minor-circle plants: one loop of the local-coordinate LTV model on an episode grid.

Loops (:data:`LOOPS`). Each loop is a block of the 12-state local-coordinate model of
:mod:`hypergym.models.minor_circle_parts` with its own inputs and gust channels:

=============  ==========================================  ===========================
loop           states (SI)                                  inputs (SI)
=============  ==========================================  ===========================
``long``       ``du`` (m/s), ``d_alpha``, ``dq``, ``d_theta``  elevon (and thrust)
``lat``        ``d_beta``, ``dp``, ``dr``, ``d_phi``           aileron, rudder
``coupled``    the eight above, with their coupling             (thrust,) elevon, aileron,
                                                                rudder
=============  ==========================================  ===========================

Angles in rad, rates in rad/s, thrust in N. :class:`MinorCirclePlant` implements
:class:`~hypergym.models.plant.LTVPlant`; its scale factors are those of
:meth:`~hypergym.models.minor_circle_parts.LTVParts.system` (density, aerodynamic force and
moment, inertia, control effectiveness), exact for the model linearised about the held nominal.
Gusts: the Dryden field is simulated in all six channels ``u, v, w, p, q, r`` (one field for
every loop) and each loop takes its own channels, used as they are (m/s, rad/s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property, lru_cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hypergym.models.discretize import EpisodeGrid
from hypergym.models.minor_circle_parts import LTVParts, combine_parts, minor_circle_parts
from hypergym.models.plant import Signal
from hypergym.models.rigid_body_stepper import RigidBodyStepper, substeps_for
from hypergym.trajectories.minor_circle import MinorCircleProfile

__all__ = ["LOOPS", "MC_SCALE_KEYS", "Loop", "MinorCirclePlant", "minor_circle_plant"]

FloatArray = NDArray[np.float64]
_DEG = math.pi / 180.0

MC_SCALE_KEYS = ("density_scale", "force_scale", "moment_scale", "inertia_scale",
                 "control_scale")
"""Scale factors of the minor-circle plants, in the order of a scale vector."""
_INPUTS = (Signal("d_thrust", "N"), Signal("d_delta_e", "rad"), Signal("d_delta_a", "rad"),
           Signal("d_delta_r", "rad"))
_CHANNELS = ("u", "v", "w", "p", "q", "r")
_CHANNEL_UNITS = ("m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s")


@dataclass(frozen=True)
class Loop:
    """One loop of the minor-circle model.

    Attributes
    ----------
    name : str
        ``"long"``, ``"lat"`` or ``"coupled"``.
    rows : tuple of int
        Indices of its states in the 12-state local model.
    states : tuple of Signal
        Its states (SI).
    surfaces : tuple of int
        Columns of ``[T, delta_e, delta_a, delta_r]`` of its control surfaces, in input
        order (the thrust, column 0, comes first when enabled).
    gusts : tuple of int
        Columns of ``[u_g, v_g, w_g, p_g, q_g, r_g]`` that act on it.
    """

    name: str
    rows: tuple[int, ...]
    states: tuple[Signal, ...]
    surfaces: tuple[int, ...]
    gusts: tuple[int, ...]

    @property
    def n(self) -> int:
        """Number of states."""
        return len(self.rows)


_LONG_STATES = (Signal("du", "m/s"), Signal("d_alpha", "rad"), Signal("dq", "rad/s"),
                Signal("d_theta", "rad"))
_LAT_STATES = (Signal("d_beta", "rad"), Signal("dp", "rad/s"), Signal("dr", "rad/s"),
               Signal("d_phi", "rad"))
LOOPS: dict[str, Loop] = {
    "long": Loop("long", (0, 1, 2, 3), _LONG_STATES, (1,), (0, 2, 4)),
    "lat": Loop("lat", (4, 5, 6, 7), _LAT_STATES, (2, 3), (1, 3, 5)),
    "coupled": Loop("coupled", (0, 1, 2, 3, 4, 5, 6, 7), _LONG_STATES + _LAT_STATES,
                    (1, 2, 3), (0, 1, 2, 3, 4, 5)),
}
"""The loops, by name."""


class MinorCirclePlant:
    """One loop of the minor-circle LTV model on an episode grid (module notes).

    Parameters
    ----------
    profile : MinorCircleProfile
        The trimmed nominal, held.
    loop : {"long", "lat", "coupled"}
        The loop.
    thrust : bool
        Whether the thrust is an input (first), for the ``long`` and ``coupled`` loops.
    grid : EpisodeGrid
        The episode grid, within the speed program.
    """

    schedule_names: tuple[Signal, ...] = (Signal("speed_ratio", "-"), Signal("bank", "deg"),
                                          Signal("dynamic_pressure", "kPa"))
    scale_keys: tuple[str, ...] = MC_SCALE_KEYS
    nominal_scales: tuple[float, ...] = (1.0,) * len(MC_SCALE_KEYS)
    dryden_channels: tuple[str, ...] = _CHANNELS

    def __init__(self, profile: MinorCircleProfile, loop: str, thrust: bool,
                 grid: EpisodeGrid) -> None:
        if loop not in LOOPS:
            raise ValueError(f"unknown loop {loop!r}; known: {sorted(LOOPS)}")
        if thrust and loop == "lat":
            raise ValueError("thrust=True needs the 'long' or 'coupled' loop: thrust does not "
                             "act on the lateral states")
        self.profile = profile
        self.loop = LOOPS[loop]
        self.thrust = bool(thrust)
        self.grid = grid
        self.input_columns: tuple[int, ...] = ((0,) if thrust else ()) + self.loop.surfaces
        self.states: tuple[Signal, ...] = self.loop.states
        self.inputs: tuple[Signal, ...] = tuple(_INPUTS[i] for i in self.input_columns)
        self.gusts: tuple[Signal, ...] = tuple(Signal(f"{_CHANNELS[j]}_g", _CHANNEL_UNITS[j])
                                               for j in self.loop.gusts)
        self.gust_channels: tuple[str, ...] = tuple(_CHANNELS[j] for j in self.loop.gusts)
        self.span = float(profile.vehicle.reference_span)

    @cached_property
    def parts(self) -> LTVParts:
        """The parameter-free parts of the 12-state model along the profile."""
        return _parts(self.profile)

    @cached_property
    def schedule(self) -> FloatArray:
        """Speed ratio, nominal bank (deg) and dynamic pressure (kPa) at the boundaries."""
        p, t = self.profile, self.grid.boundaries
        s = np.interp(t, p.t, p.s)
        bank = np.interp(t, p.t, p.bank) / _DEG
        rho = float(np.asarray(p.atmosphere.density(p.altitude)))
        qbar = 0.5 * rho * np.interp(t, p.t, p.speed) ** 2 / 1e3
        return np.stack([s, bank, qbar], axis=1)

    @cached_property
    def gust_divisors(self) -> FloatArray:
        """Ones: the loop's Dryden channels are its gust inputs as they are."""
        return np.ones((self.grid.n_steps + 1, len(self.gusts)))

    @cached_property
    def midpoint_parts(self) -> tuple[FloatArray, ...]:
        """The loop's parts at every step midpoint of the grid (:meth:`LTVParts.parts_at`).

        Evaluated once (the splines of the parts, point by point), so that :meth:`system` is
        a gather and the affine combination.
        """
        parts = self.parts.parts_at(self.grid.midpoints(np.arange(self.grid.n_steps)),
                                    np.asarray(self.loop.rows), list(self.input_columns),
                                    list(self.loop.gusts))
        return tuple(np.ascontiguousarray(p) for p in parts)

    def system(self, k: NDArray[np.intp], scales: Any, with_gusts: bool
               ) -> tuple[FloatArray, FloatArray, FloatArray | None]:
        """``A``, ``B`` (inputs in order) and ``E`` (the loop's gusts, or None) at steps ``k``."""
        factors = {key.removesuffix("_scale"): v for key, v in zip(MC_SCALE_KEYS, scales,
                                                                    strict=True)}
        parts = tuple(np.take(p, k, axis=0) for p in self.midpoint_parts)
        A, B, E = combine_parts(parts, self.input_columns, **factors)
        return A, B, (E if with_gusts else None)

    def flight_condition(self, t: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Airspeed ``v_c s(t)`` (m/s) and the constant altitude (m) at times ``t`` (s)."""
        p = self.profile
        V = p.circular_speed * p.s_of_t(np.minimum(t, p.t[-1]))  # held after the end
        return V, np.full_like(V, float(p.altitude))

    def nonlinear_stepper(self) -> RigidBodyStepper:
        """The 6-DoF rigid body with RK4 on the grid (:mod:`~.rigid_body_stepper`).

        Its sub-steps follow the largest eigenvalue modulus of the nominal 8-state model at
        200 step midpoints spread over the grid (or every one on a shorter grid).
        """
        g = self.grid
        k = np.unique(np.rint(np.linspace(0, g.n_steps - 1, min(g.n_steps, 200))).astype(
            np.intp))
        parts = self.parts.parts_at(g.midpoints(k), np.arange(8), [0, 1, 2, 3], list(range(6)))
        A, _, _ = combine_parts(parts, [0, 1, 2, 3])
        rho = float(np.abs(np.linalg.eigvals(A)).max())
        # an entry plant's profile is its 6-DoF EntryNominal
        return RigidBodyStepper(self.profile, g, self.loop.rows, self.input_columns,
                                substeps_for(g.dt, rho))


@lru_cache(maxsize=8)
def _parts(profile: MinorCircleProfile) -> LTVParts:
    return minor_circle_parts(profile)


@lru_cache(maxsize=32)
def minor_circle_plant(profile: MinorCircleProfile, loop: str, thrust: bool,
                       grid: EpisodeGrid) -> MinorCirclePlant:
    """The :class:`MinorCirclePlant` of these arguments (built once per process)."""
    return MinorCirclePlant(profile, loop, thrust, grid)
