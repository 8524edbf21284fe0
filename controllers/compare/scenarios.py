"""Scenarios and controller line-ups of the comparison.

A :class:`Scenario` is a nominal and the environment's make-kwargs: a re-entry profile
(possibly time-compressed) flown in ``hypergym/ReentryPitch-v0``, or a minor circle
``(r_bar, eps)`` flown in ``hypergym/MinorCircleLongitudinal-v0`` or
``hypergym/MinorCircleLateral-v0``. :func:`build_controllers` designs every controller on that
scenario's nominal, and :func:`spec_function` gives its specification check.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from functools import cache
from pathlib import Path
from typing import Any

from controllers.compare.metrics import (
    SPEC_BAND,
    EpisodeRecord,
    SpecCheck,
    SpecOutcome,
    pitch_spec_check,
)
from controllers.compare.registry import REGISTRY, BuildContext, Entry, Factory, register
from controllers.design.mode_spec import ModeSpec
from controllers.design.pitch import PitchSpec, frozen_schedule, gms_schedule
from controllers.policies import TVLQR, ScheduledFeedback, ZeroControl
from controllers.protocol import Controller, bound
from hypergym.models import reentry_pitch
from hypergym.trajectories import EntryProfile

__all__ = [
    "CONTROLLERS",
    "DEFAULT_SPEC",
    "DISTURBED",
    "MC_CIRCLES",
    "MC_DISTURBED",
    "MC_EPS_SWEEP",
    "MC_SPEC",
    "MC_SPEC_FLOOR",
    "MISMATCH_TWINS",
    "NONLINEAR",
    "POLICY_DIR",
    "Scenario",
    "build_controllers",
    "entry_lateral_nominal",
    "entry_lateral_schedule",
    "is_disturbed",
    "mc_schedule",
    "mismatch_scenarios",
    "profile_by_name",
    "scenarios",
    "spec_function",
]

DEFAULT_SPEC = PitchSpec(zeta=0.7, kappa=2.0, omega_min=1e-3)
"""The pitch-loop specification of the GMS and frozen designs: damping ratio 0.7, natural
frequency twice the open-loop short-period frequency, envelope decay ``0.7 omega_n``.
(Chosen as the cheapest of the pairs (kappa, zeta) = (1.5, 0.7), (2, 0.7), (3, 0.7), (2, 0.5),
(3, 0.5), (4, 0.6) tried on four clean Shuttle episodes: 1.008 x the LQR cost, against 1.08
to 1.72 for the others.)"""

DISTURBED: dict[str, Any] = {"turbulence": "severe", "randomize": True,
                             "sensor_noise": (1.745e-4, 1.745e-4)}
"""Disturbed runs: severe Dryden turbulence, randomised aerodynamics, inertia and density,
and 0.01 deg / 0.01 deg/s sensor noise."""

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

MC_DISTURBED: dict[str, Any] = {"turbulence": "severe", "randomize": True,
                                "sensor_noise": 1.745e-4}
"""Disturbed minor-circle runs: severe Dryden turbulence (the only non-zero level at 33 km),
randomised density, aerodynamic coefficients, inertia and control effectiveness, and
0.01 deg (0.01 deg/s) sensor noise on the angles and rates (1.7e-4 m/s on the speed)."""

POLICY_DIR = Path(__file__).resolve().parents[2] / "policies"
"""Where the committed learned policies live: ``<algo>_<family>/`` folders, seed 0 of the RL
protocol's sweep (:mod:`controllers.rl.protocol`, ``benchmarks/rl_protocol.py``)."""


def is_disturbed(env_kwargs: dict[str, Any]) -> bool:
    """Whether make-kwargs ``env_kwargs`` turn turbulence, randomisation or sensor noise on."""
    return bool(env_kwargs.get("turbulence") or env_kwargs.get("randomize")
                or env_kwargs.get("sensor_noise"))


@cache
def profile_by_name(name: str) -> EntryProfile:
    """The nominal profiles of the comparison, computed once per process."""
    from hypergym.trajectories import betts_max_crossrange, shuttle_entry

    makers: dict[str, Callable[[], EntryProfile]] = {
        "shuttle": shuttle_entry, "betts70": lambda: betts_max_crossrange(70.0)}
    if name not in makers:
        raise ValueError(f"unknown profile {name!r}; known: {sorted(makers)}")
    return makers[name]()


@dataclass(frozen=True)
class Scenario:
    """One comparison scenario.

    Attributes
    ----------
    name : str
        Label in reports.
    profile : str
        Key of :func:`profile_by_name`, ``"minor-circle"``, or :data:`ENTRY_LATERAL`.
    compression : float
        Time compression of the profile (1 = the real flight).
    env_kwargs : dict
        Make-kwargs of the environment.
    loop : {None, "long", "lat"}
        None for a re-entry pitch scenario; the minor-circle loop otherwise (``profile`` is then
        ``"minor-circle"``), or ``"lat"`` with ``profile`` :data:`ENTRY_LATERAL`: the generic
        vehicle's entry, lateral loop (``hypergym/ReentryLateral-v0``).
    r_bar, eps : float
        The minor circle and the speed of its speed program.
    twin : str or None
        For a model-mismatch scenario (``env_kwargs`` with ``fidelity="nonlinear"``): the
        scenario of the same task on the LTV model, on which its designs are made too.

    method : str or None
        Placement of the GMS and frozen designs (:data:`controllers.design.minor_circle.
        METHODS`); None: the loop's default (loop at a time; eigenstructure with thrust).
        ``mc-lat-es-*`` scenarios fly the lateral loop with the eigenstructure designs:
        against the aileron-first loop-at-a-time design they bring the cost from 3.09x to
        1.41x the TV-LQR's on r_bar = 0.5 (eps = 1e-3, 20 clean episodes, with the hold
        compensation); on the generic entry the same eigenvectors cost 219x (the sideslip
        overshoots to 15 deg, five episodes), so the entry's designs stay loop at a time.
        They fly the env of ``mc-lat-*``, and so its PPO policy; a residual policy would be
        ``minor_circle_lat_es`` (none is trained).

    vehicle : str
        The minor circle's vehicle (:data:`hypergym.vehicles.VEHICLE_NAMES`); the
        ``*-cone-*`` scenarios fly the winged cone (at 0.02 s steps: its short period
        diverges at up to 10 1/s past s = 0.5), whose RL families (``..._cone``) have no
        policies.

    A minor-circle longitudinal scenario with ``env_kwargs`` ``thrust=True`` (named
    ``mc-long-thrust-*``) flies thrust and elevon, and its designs use both
    (:data:`MC_SPEC_THRUST`); the other ``mc-long-*`` scenarios fly the elevon alone.
    """

    name: str
    profile: str
    compression: float = 1.0
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    loop: str | None = None
    r_bar: float = 0.5
    eps: float = 1e-3
    twin: str | None = None
    method: str | None = None
    vehicle: str = "generic-delta"

    @property
    def fidelity(self) -> str:
        """``"linear"`` (the LTV model) or ``"nonlinear"`` (the planar or 6-DoF model)."""
        return str(self.env_kwargs.get("fidelity", "linear"))

    @property
    def thrust(self) -> bool:
        """Whether the thrust is an input (a longitudinal minor circle with ``thrust=True``)."""
        return bool(self.env_kwargs.get("thrust", False))

    @property
    def env_id(self) -> str:
        """The registered environment the scenario flies."""
        if self.profile == ENTRY_LATERAL:
            return "hypergym/ReentryLateral-v0"
        if self.loop is None:
            return "hypergym/ReentryPitch-v0"
        return {"long": "hypergym/MinorCircleLongitudinal-v0",
                "lat": "hypergym/MinorCircleLateral-v0"}[self.loop]

    @property
    def disturbed(self) -> bool:
        """Whether turbulence, randomisation or sensor noise is on."""
        return is_disturbed(self.env_kwargs)

    def nominal(self) -> Any:
        """The scenario's nominal.

        A (compressed) EntryProfile, a MinorCircleProfile, or the generic entry's EntryNominal.
        """
        if self.profile == ENTRY_LATERAL:
            return entry_lateral_nominal(self.compression)
        if self.loop is not None:
            from hypergym.trajectories import cached_profile

            return cached_profile(float(self.r_bar), float(self.eps), None, self.vehicle)
        return profile_by_name(self.profile).time_compressed(self.compression)

    def make_env(self) -> Any:
        """The scenario's environment (no time limit wrapper: episodes end with the profile)."""
        import gymnasium as gym

        import hypergym  # noqa: F401

        env = gym.make(self.env_id, profile=self.nominal(), disable_env_checker=True,
                       **self.env_kwargs)
        # gym.make applies the registered limit (the Shuttle entry's 11,100 steps) even when
        # given max_episode_steps=None; a longer nominal (Betts' entry, 21,779 steps) would be
        # cut short, so the comparison takes the wrapper off
        return env.env if isinstance(env, gym.wrappers.TimeLimit) else env

    def make_vec_env(self, num_envs: int) -> Any:
        """The scenario's native vector environment of ``num_envs`` sub-environments.

        Sub-environment ``i`` of ``reset(seed=seeds)`` flies what :meth:`make_env` flies with
        ``reset(seed=seeds[i])``, bit for bit (:mod:`hypergym.envs.ltv_vector`).
        """
        import gymnasium as gym

        import hypergym  # noqa: F401

        return gym.make_vec(self.env_id, num_envs=num_envs,
                            vectorization_mode="vector_entry_point", profile=self.nominal(),
                            max_episode_steps=None,
                            **self.env_kwargs)


ENTRY_LATERAL = "generic-entry"
"""``Scenario.profile`` of the generic vehicle's entry, flown laterally."""
MC_CIRCLES = (1.0, 0.5, 0.1)
"""Normalised radii of the minor-circle scenarios."""
MC_EPS_SWEEP = (1e-4, 3e-4, 1e-3, 3e-3, 1e-2)
"""Speeds of the speed program in the full minor-circle sweep (the demo takes 1e-4, 1e-3,
1e-2)."""


CONE = "winged-cone"
"""The second vehicle of the minor-circle scenarios (``*-cone-*``)."""
CONE_DT = 0.02
"""Control step of the winged cone's scenarios (s)."""


def _mc(loop: str, r_bar: float, eps: float = 1e-3, disturbed: bool = False,
        thrust: bool = False, method: str | None = None,
        vehicle: str = "generic-delta") -> Scenario:
    cone = vehicle == CONE
    name = f"mc-{loop}" + ("-thrust" if thrust else "") + (
        "-es" if method == "eigenstructure" else "") + ("-cone" if cone else "") + (
        f"-r{r_bar:g}") + (f"-eps{eps:g}" if eps != 1e-3 else "") + (
        "-disturbed" if disturbed else "")
    kwargs = {**(MC_DISTURBED if disturbed else {}), **({"thrust": True} if thrust else {}),
              **({"dt": CONE_DT} if cone else {})}
    return Scenario(name, "minor-circle", env_kwargs=kwargs, loop=loop, r_bar=r_bar, eps=eps,
                    method=method, vehicle=vehicle)


def scenarios(*, full: bool) -> tuple[list[Scenario], list[Scenario]]:
    """The comparison scenarios and the variation-speed sweeps.

    Parameters
    ----------
    full : bool
        All scenarios and the whole sweeps (``hypergym compare --all``), or the
        representative subset of ``make demo``.

    Returns
    -------
    main, sweep : list of Scenario
        ``main``: re-entry (Shuttle, Betts' heat-limited optimum) clean and disturbed, and the
        minor circles ``r_bar`` in {1.0, 0.5, 0.1}, longitudinal and lateral, at
        ``eps = 1e-3`` clean and disturbed (the demo disturbs ``r_bar = 0.5`` only), and the
        generic vehicle's entry, lateral loop, clean (and disturbed with ``full``); with
        ``full``, one model-mismatch scenario per family (:func:`mismatch_scenarios`).
        ``sweep``: the Shuttle entry and the generic entry's lateral loop compressed in time,
        and the minor circles over ``eps`` (the demo sweeps ``r_bar = 0.5`` only).
    """
    main = [Scenario("shuttle", "shuttle"),
            Scenario("shuttle-disturbed", "shuttle", env_kwargs=DISTURBED),
            Scenario("betts70", "betts70")]
    if full:
        main.append(Scenario("betts70-disturbed", "betts70", env_kwargs=DISTURBED))
    for loop in ("long", "lat"):
        main += [_mc(loop, r) for r in MC_CIRCLES]
        main += [_mc(loop, r, disturbed=True) for r in (MC_CIRCLES if full else (0.5,))]
    circles = MC_CIRCLES if full else (0.5,)
    main += [_mc("long", r, thrust=True) for r in circles]
    main += [_mc("lat", r, method="eigenstructure") for r in circles]
    if full:
        main += [_mc("long", r, disturbed=True, thrust=True) for r in MC_CIRCLES]
        main.append(_mc("lat", 0.5, disturbed=True, method="eigenstructure"))
        # the second vehicle, clean: thrust and elevon, and the lateral loop both ways
        for r in MC_CIRCLES:
            main += [_mc("long", r, thrust=True, vehicle=CONE), _mc("lat", r, vehicle=CONE),
                     _mc("lat", r, method="eigenstructure", vehicle=CONE)]
    main.append(Scenario("entry-lat", ENTRY_LATERAL, loop="lat"))
    if full:
        main.append(Scenario("entry-lat-disturbed", ENTRY_LATERAL, loop="lat",
                             env_kwargs=MC_DISTURBED))
    if full:
        main += mismatch_scenarios(main)
    factors = (1.0, 3.0, 10.0, 30.0, 100.0) if full else (1.0, 10.0, 100.0)
    sweep = [Scenario(f"shuttle-x{f:g}", "shuttle", compression=f) for f in factors]
    eps_values = MC_EPS_SWEEP if full else (1e-4, 1e-3, 1e-2)
    for loop, thrust, method in (("long", False, None), ("lat", False, None),
                                 ("long", True, None), ("lat", False, "eigenstructure")):
        for r in (MC_CIRCLES if full else (0.5,)):
            # the eps = 1e-3 point is the main scenario of the same name (flown once)
            sweep += [_mc(loop, r, e, thrust=thrust, method=method) for e in eps_values]
    # the generic entry's lateral loop compressed in time; x1 is the main entry-lat
    sweep += [Scenario("entry-lat" if f == 1.0 else f"entry-lat-x{f:g}", ENTRY_LATERAL,
                       compression=f, loop="lat") for f in factors]
    return main, sweep


MISMATCH_TWINS = ("shuttle", "mc-long-r0.5", "mc-lat-r0.5", "entry-lat")
"""The scenarios that :func:`mismatch_scenarios` flies on the nonlinear model, one per family."""
NONLINEAR = {"fidelity": "nonlinear"}
"""Make-kwargs of the model-mismatch scenarios."""


def mismatch_scenarios(main: list[Scenario], twins: tuple[str, ...] = MISMATCH_TWINS
                       ) -> list[Scenario]:
    """The model-mismatch scenarios: the designs made on the LTV model, flown on the nonlinear.

    For each of ``twins`` (default :data:`MISMATCH_TWINS`) in ``main``, the same scenario with
    ``fidelity="nonlinear"``: the re-entry pitch loop on the planar equations
    (``<name>-nonlinear``) and the minor-circle and entry loops on the quaternion 6-DoF rigid
    body (``<name>-6dof``). Every controller is still designed on the LTV model (the TV-LQR
    on the env's discrete LTV model), so the change from the twin is what the model mismatch
    costs. Clean: the nonlinear models take no gusts or parameter draws.
    """
    out = []
    by_name = {s.name: s for s in main}
    for name in twins:
        if name in by_name:
            sc = by_name[name]
            suffix = "-nonlinear" if sc.loop is None else "-6dof"
            out.append(replace(sc, name=name + suffix, env_kwargs={**sc.env_kwargs, **NONLINEAR},
                               twin=name))
    return out


def build_controllers(scenario: Scenario, env: Any, names: tuple[str, ...] = (),
                      policy_dir: Path = POLICY_DIR) -> tuple[list[Controller], list[str]]:
    """Design the requested controllers (default: every registered one) on a nominal.

    Each is built on the scenario's nominal by its
    :data:`~controllers.compare.registry.REGISTRY` factory.

    Returns
    -------
    controllers : list of Controller
    skipped : list of str
        Human-readable reasons for controllers that could not be built: a learned policy
        whose files are missing or corrupt, a controller with no design for the family.

    Raises
    ------
    ValueError
        For a name the registry does not hold.
    """
    names = names or tuple(REGISTRY)
    unknown = sorted(set(names) - set(REGISTRY))
    if unknown:
        raise ValueError(f"unknown controller(s) {unknown}; known: {list(REGISTRY)}")
    from controllers.files import CorruptFileError

    ctx = BuildContext(scenario, env, Path(policy_dir))
    out: list[Controller] = []
    skipped: list[str] = []
    for name in names:
        entry = REGISTRY[name]
        factory = entry.factory(ctx)
        if factory is None:
            skipped.append(f"{name}: no design for the {ctx.family} scenarios")
            continue
        try:
            out.append(factory(ctx))
        except FileNotFoundError as exc:
            if not entry.learned:
                raise
            skipped.append(f"{name}: no committed policy ({exc.filename or exc} is missing); "
                           "only runs that pass the quality floor of "
                           "tests/test_rl_policies.py are published "
                           "(benchmarks/results/rl/results.md has every run)")
        except CorruptFileError as exc:
            if not entry.learned:
                raise
            skipped.append(f"{name}: {exc}")
    return out, skipped


def _learned(name: str, on_design: bool = False) -> Factory:
    """The factory of the policy ``<policy_dir>/<name>_<family>/``, bound to the scenario.

    A residual policy (``on_design``) is bound to the scenario's design and found by its
    :attr:`~controllers.compare.registry.BuildContext.family`; the others by the env's alone
    (:attr:`~controllers.compare.registry.BuildContext.env_family`).
    """

    def build(ctx: BuildContext) -> Controller:
        from controllers.rl.protocol import load_actor

        fam = ctx.family if on_design else ctx.env_family
        actor = load_actor(ctx.policy_dir / f"{name}_{fam}", name=name)
        return bound(actor, ctx.scenario, ctx.env)

    return build


def _pitch(name: str, make: Callable[[Any, tuple[float, float]], Any]) -> Factory:
    """A re-entry factory: the schedule ``make(model, t_range)`` flown with elevon limits."""

    def build(ctx: BuildContext) -> Controller:
        config = ctx.env.unwrapped.config
        t_range = (float(config.t0), float(ctx.pitch_model.t[-1]))
        return ScheduledFeedback(make(ctx.pitch_model, t_range), ctx.env, name=name)

    return build


def _circle(name: str) -> Factory:
    """A minor-circle or entry-lateral factory: the cached schedule of kind ``name``.

    On the surfaces only.
    """

    def build(ctx: BuildContext) -> Controller:
        return ScheduledFeedback(schedule_of(ctx.scenario, name), ctx.env, name=name)

    return build


@cache
def _mc_model(r_bar: float, eps: float, vehicle: str = "generic-delta") -> Any:
    from hypergym.models.minor_circle import minor_circle_ltv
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


@cache
def entry_lateral_nominal(compression: float = 1.0) -> Any:
    """The generic entry's 6-DoF nominal, time-compressed by ``compression`` (cached)."""
    from hypergym.models.entry_plant import generic_entry_nominal

    return generic_entry_nominal().time_compressed(float(compression))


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


def _register_builtin() -> None:
    """The comparison's own controllers (README, "Controller comparison")."""
    where = ("`controllers.design.pitch` for re-entry; `controllers.design.minor_circle`, "
             "vector route, for the minor circle")
    register("tv-lqr", Entry("backward Riccati recursion over the episode "
                             "(`controllers.design.lqr`); knows each episode's randomised "
                             "parameters (oracle)", lambda ctx: TVLQR(ctx.env),
                             lambda ctx: TVLQR(ctx.env)))
    register("gms", Entry(
        "GMS-scheduled state feedback, first-order design: the modal envelopes decay at the "
        f"specified rate ({where})",
        _pitch("gms", lambda m, _: gms_schedule(m, DEFAULT_SPEC, 1)), _circle("gms"),
        scheduled=True))
    register("gms-order0", Entry(
        "the same, zeroth order (frozen targets placed continuously)",
        _pitch("gms-order0", lambda m, _: gms_schedule(m, DEFAULT_SPEC, 0)),
        _circle("gms-order0"), scheduled=True))
    register("frozen-8", Entry(
        "frozen-point pole placement at 8 points, gains interpolated linearly",
        _pitch("frozen-8", lambda m, tr: frozen_schedule(m, DEFAULT_SPEC, 8, "linear", tr)),
        _circle("frozen-8"), scheduled=True))
    register("frozen-4-nearest", Entry(
        "frozen-point pole placement at 4 points, nearest-point gains",
        _pitch("frozen-4-nearest",
               lambda m, tr: frozen_schedule(m, DEFAULT_SPEC, 4, "nearest", tr)),
        _circle("frozen-4-nearest"), scheduled=True))
    for algo in ("ppo", "sac", "td3"):
        register(algo, Entry(
            f"stable-baselines3 {algo.upper()} policy of the RL benchmark (seed 0 of its "
            "sweep, `policies/<algo>_<family>/`)", _learned(algo), _learned(algo),
            learned=True))
    register("ppo-residual", Entry(
        "`gms` plus a learned zero-offset PPO correction of its command "
        "(`controllers.rl.residual`, seed 0 of the RL benchmark)",
        _learned("ppo-residual", on_design=True), _learned("ppo-residual", on_design=True),
        learned=True))
    register("open-loop", Entry(
        "zero deflection", lambda ctx: ZeroControl(),
        lambda ctx: ZeroControl(int(ctx.env.unwrapped.config.n_actions))))


_register_builtin()
CONTROLLERS: tuple[str, ...] = tuple(REGISTRY)
"""Every controller name :func:`build_controllers` knows (the registry's, at import)."""
