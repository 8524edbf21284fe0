"""The designs of a comparison scenario: its specifications, cached gain schedules and check.

:data:`DEFAULT_SPEC` for the re-entry pitch loop and :data:`MC_SPEC` / :data:`MC_SPEC_THRUST`
for the minor circles and the generic entry's lateral loop; :func:`schedule_of` gives a
scenario's gain schedule of one kind (cached per nominal), and :func:`spec_function` its
specification check. :mod:`controllers.compare.scenarios` re-exports every name.
"""

from __future__ import annotations

from functools import cache
from typing import TYPE_CHECKING, Any

from controllers.compare.metrics import (
    SPEC_BAND,
    EpisodeRecord,
    SpecCheck,
    SpecOutcome,
    pitch_spec_check,
)
from controllers.design.mode_spec import ModeSpec
from controllers.design.pitch import PitchSpec
from hypergym.memo import SeededMemo
from hypergym.models import reentry_pitch

if TYPE_CHECKING:
    from controllers.compare.scenarios import Scenario

__all__ = [
    "DEFAULT_SPEC",
    "ENTRY_LATERAL",
    "MC_SPEC",
    "MC_SPEC_FLOOR",
    "MC_SPEC_THRUST",
    "entry_lateral_nominal",
    "entry_lateral_schedule",
    "hold_of",
    "mc_schedule",
    "schedule_of",
    "spec_function",
    "thrust_input_scale",
]

DEFAULT_SPEC = PitchSpec(zeta=0.7, kappa=2.0, omega_min=1e-3)
"""The pitch-loop specification of the GMS and frozen designs: damping ratio 0.7, natural
frequency twice the open-loop short-period frequency, envelope decay ``0.7 omega_n``.
(Chosen as the cheapest of the pairs (kappa, zeta) = (1.5, 0.7), (2, 0.7), (3, 0.7), (2, 0.5),
(3, 0.5), (4, 0.6) tried on four clean Shuttle episodes: 1.008 x the LQR cost, against 1.08
to 1.72 for the others.)"""

MC_SPEC = ModeSpec(zeta=0.7, kappa=2.0, slow_floor=1.0)
"""The minor-circle specification of the GMS and frozen designs: the fast pair (short period,
Dutch roll) at damping 0.7 and twice its open-loop frequency. The longitudinal phugoid is left
open loop (``slow="auto"``: the elevon cannot move the pitch attitude where the bank passes
90 deg). The lateral roll/spiral pair is placed at damping 0.7 and about the open-loop
Dutch-roll frequency (``slow_floor=1.0``): a roll-mode time constant ``1/(0.7 omega)`` of
1.8 s at the start of the program and 0.4 s at its end, inside the usual handling-quality limit
of 1.4 s for most of it. The default floor of the design module, a quarter of that frequency,
lets the bank drift to 7 deg from a 1 deg/s roll-rate upset (1 deg with the LQR) and costs 62x
the LQR at eps = 1e-3 and 21x at 1e-4, against 4.3x and 2.9x here (four clean episodes,
r_bar = 0.5)."""

MC_SPEC_THRUST = ModeSpec(zeta=0.95, kappa=2.0, slow_floor=0.0, slow_kappa=0.0,
                          slow_omega=0.025, slow_taper=True)
"""The specification of the longitudinal designs with thrust (``mc-long-thrust-*``): both pairs
placed by thrust and elevon together (eigenstructure assignment), at damping 0.95, the short
period at twice its open-loop frequency and the phugoid at a constant 0.025 rad/s, tapered
toward its open-loop frequency where moving it needs more gain than the rest of the placement
(``slow_taper``: the pitch attitude where the bank passes 90 deg), and its share of the gain
capped at the rest where even that does not suffice (just past the open-loop phugoid's
turning point on r_bar = 0.1, :mod:`controllers.design.slow_taper`).

Why: the frozen LQR of the env's cost has an overdamped short period (damping 1.2 to 7) and its
phugoid at a nearly constant frequency with damping 1.0 (0.023 to 0.039 rad/s along r_bar = 1,
0.028 on r_bar = 0.5 but 0.010 where the bank passes 90 deg), while the open-loop phugoid slows
six-fold (0.008 to 0.0013 rad/s on r_bar = 1). The first thrust specification (damping 0.7,
phugoid at five times its open-loop frequency) cost 5.0x the LQR in the frozen loop at the start
of r_bar = 1 (steady-state cost over the initial-state distribution), which at eps = 1e-4, whose
cost is spent in the first tenth of a 564 s episode, flew as 4.45x (2.28x at 3e-4); this one
costs 1.16x there. Without the taper the faster phugoid made r_bar = 0.5 cost 177x (five clean
episodes, eps = 1e-3): the gain moving the phugoid peaked at 3.5e3 (input units per SI state)
at t = 45.2 s against 18 for the rest of the placement."""

MC_SPEC_FLOOR = 1e-2
"""Decay over which the minor-circle specification is checked (two decades of each pair).
Both pairs are excited at once, and each pair's modal amplitude is fed by the other through
the first-order cross-coupling ``w_i^T v_j'``, a fraction of order ``eps`` of the other pair's
amplitude that no design of the pair removes; past about two decades of decay of the fast pair
the measured amplitude is this leakage, not the pair's own envelope (the re-entry check, one
mode, uses three decades)."""

ENTRY_LATERAL = "generic-entry"
"""``Scenario.profile`` of the generic vehicle's entry, flown laterally."""

@cache
def _mc_model(r_bar: float, eps: float, vehicle: str = "generic-delta") -> Any:
    from hypergym.models.minor_circle_model import minor_circle_ltv
    from hypergym.trajectories import cached_profile

    return minor_circle_ltv(cached_profile(r_bar, eps, None, vehicle))


@cache
def mc_schedule(loop: str, r_bar: float, eps: float, kind: str, thrust: bool = False,
                method: str | None = None, vehicle: str = "generic-delta",
                hold: float | None = None) -> Any:
    """A minor-circle gain schedule of :mod:`controllers.design.minor_circle` (cached).

    ``kind``: ``"gms"``, ``"gms-order0"``, ``"frozen-8"`` or ``"frozen-4-nearest"``, all with
    the specification :data:`MC_SPEC`, placed by ``method`` (default loop at a time); with
    ``thrust`` (``"long"`` only) on thrust and elevon by eigenstructure assignment, with
    :data:`MC_SPEC_THRUST`; on ``vehicle``'s circle; with ``hold`` (s) the gains compensated
    for the env's zero-order hold of that step (:func:`controllers.design.hold.
    hold_compensation`).
    """
    how = method or ("eigenstructure" if thrust else "loop_at_a_time")
    return _vector_schedule(_mc_model(r_bar, eps, vehicle), loop, kind, thrust, how, hold)


def entry_lateral_nominal(compression: float = 1.0) -> Any:
    """The generic entry's 6-DoF nominal, time-compressed by ``compression`` (cached).

    Held by :data:`ENTRY_LATERAL_NOMINALS`, keyed ``(compression,)``.
    """
    return ENTRY_LATERAL_NOMINALS(float(compression))


def _build_entry_lateral(compression: float) -> Any:
    from hypergym.models.entry_plant import generic_entry_nominal

    return generic_entry_nominal().time_compressed(compression)


ENTRY_LATERAL_NOMINALS: SeededMemo[Any] = SeededMemo(_build_entry_lateral, maxsize=8)
"""The generic entry's lateral nominals of this process (:func:`entry_lateral_nominal`)."""


@cache
def entry_lateral_schedule(kind: str, compression: float = 1.0) -> Any:
    """The generic entry's lateral gain schedule of kind ``kind`` (cached).

    As :func:`mc_schedule`, on :func:`hypergym.models.entry_6dof.entry_ltv` of the env's
    nominal (:func:`entry_lateral_nominal`).
    """
    from hypergym.models.entry_6dof import entry_ltv

    return _vector_schedule(entry_ltv(entry_lateral_nominal(compression)), "lat", kind)


def schedule_of(scenario: Scenario, kind: str) -> Any:
    """The gain schedule of kind ``kind`` for a minor-circle or entry-lateral scenario.

    The two-input (eigenstructure) designs of the minor circle are compensated for the env's
    zero-order hold (:func:`hold_of`); the one-input designs fly their continuous gains.
    """
    if scenario.profile == ENTRY_LATERAL:
        return entry_lateral_schedule(kind, float(scenario.compression))
    return mc_schedule(str(scenario.loop), scenario.r_bar, scenario.eps, kind, scenario.thrust,
                       scenario.method, scenario.vehicle, hold_of(scenario))


def hold_of(scenario: Scenario) -> float | None:
    """The control step (s) a minor-circle scenario's designs are compensated for, or None.

    The env's ``dt`` for the two-input designs (``mc-long-thrust-*`` and ``mc-lat-es-*``): the
    50 ms hold, uncompensated, broke the lateral specification in 4 of 20 episodes at
    eps = 1e-3 (:mod:`controllers.design.minor_circle`, notes on ``hold``). None for the
    one-input designs, whose published tables were measured with their continuous gains.
    """
    if scenario.loop is None or scenario.profile == ENTRY_LATERAL:
        return None
    if not (scenario.thrust or scenario.method == "eigenstructure"):
        return None
    from hypergym.envs.minor_circle import DEFAULT_DT

    return float(scenario.env_kwargs.get("dt", DEFAULT_DT))


def _vector_schedule(ltv: Any, loop: str, kind: str, thrust: bool = False,
                     method: str = "loop_at_a_time", hold: float | None = None) -> Any:
    from controllers.design import minor_circle as mc

    if thrust and method != "eigenstructure":
        # a one-input gain on a two-action env would land on the thrust action
        raise ValueError(f"method={method!r}: a design with thrust is two-input, use "
                         "'eigenstructure'")
    spec = MC_SPEC_THRUST if thrust else MC_SPEC
    scale = thrust_input_scale(ltv) if thrust else None
    if kind in ("gms", "gms-order0"):
        return mc.gms_schedule(ltv, loop, spec, 1 if kind == "gms" else 0,  # type: ignore[arg-type]
                               method=method, input_scale=scale,  # type: ignore[arg-type]
                               hold=hold)
    n, interp = {"frozen-8": (8, "linear"), "frozen-4-nearest": (4, "nearest")}[kind]
    return mc.frozen_schedule(ltv, loop, spec, n, interp,  # type: ignore[arg-type]
                              method=method, input_scale=scale,  # type: ignore[arg-type]
                              hold=hold)


def thrust_input_scale(ltv: Any) -> tuple[float, float]:
    """The thrust design's input units: the env's cost scales of thrust (N) and elevon (rad).

    5 % of the vehicle's weight and 5 deg (:mod:`hypergym.envs.minor_circle`), so that the
    least-input eigenvectors are the ones cheapest in the env's cost.
    """
    from hypergym.envs.minor_circle import INPUT_SCALES

    weight = float(ltv.profile.vehicle.weight)
    return INPUT_SCALES["thrust_weights"] * weight, INPUT_SCALES["surface"]


def spec_function(scenario: Scenario) -> SpecCheck:
    """The scenario's specification check (for its clean runs).

    Re-entry: the angle-of-attack envelope of :data:`DEFAULT_SPEC`
    (:func:`~controllers.compare.metrics.pitch_spec_check`). Minor circle: the modal envelopes
    of the specified pairs of :data:`MC_SPEC`, in the basis of the specified (order-0) closed
    loop (:func:`controllers.design.spec_deviation.spec_deviation`), with the most deviating
    pair's leakage and whether the other pair's forcing can cause the violation.
    """
    if scenario.loop is None:
        return pitch_spec_check(reentry_pitch(scenario.nominal()), DEFAULT_SPEC)
    from controllers.design.spec_deviation import SpecMeter

    meter = SpecMeter(schedule_of(scenario, "gms-order0"),
                      floor=MC_SPEC_FLOOR)

    def check(rec: EpisodeRecord) -> SpecOutcome:
        found = meter(rec.t, rec.x)
        worst = [n for n, v in found.per_pair.items() if v == found.deviation]
        return SpecOutcome(float(found.deviation),
                           float(found.leakage[worst[0]]) if worst else None,
                           found.interference(SPEC_BAND))

    return check
