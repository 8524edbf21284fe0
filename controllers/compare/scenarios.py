"""Scenarios and controller line-ups of the comparison.

A :class:`Scenario` is a nominal and the environment's make-kwargs: a re-entry profile
(possibly time-compressed) flown in ``hypergym/ReentryPitch-v0``, or a minor circle
``(r_bar, eps)`` flown in ``hypergym/MinorCircleLongitudinal-v0`` or
``hypergym/MinorCircleLateral-v0``. :func:`scenarios` lists those of a run. The designs of a
scenario (specifications, gain schedules, the specification check) live in
:mod:`controllers.compare.designs`, the built-in controllers and :func:`build_controllers` in
:mod:`controllers.compare.builtin`; this module re-exports them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

from controllers.compare.builtin import CONTROLLERS, POLICY_DIR, build_controllers
from controllers.compare.designs import (
    DEFAULT_SPEC,
    ENTRY_LATERAL,
    MC_SPEC,
    MC_SPEC_FLOOR,
    MC_SPEC_THRUST,
    entry_lateral_nominal,
    entry_lateral_schedule,
    hold_of,
    mc_schedule,
    schedule_of,
    spec_function,
    thrust_input_scale,
)
from hypergym.memo import SeededMemo
from hypergym.trajectories import EntryProfile

__all__ = [
    "CONTROLLERS",
    "DEFAULT_SPEC",
    "DISTURBED",
    "ENTRY_LATERAL",
    "MC_CIRCLES",
    "MC_DISTURBED",
    "MC_EPS_SWEEP",
    "MC_SPEC",
    "MC_SPEC_FLOOR",
    "MC_SPEC_THRUST",
    "MISMATCH_TWINS",
    "NONLINEAR",
    "POLICY_DIR",
    "Scenario",
    "build_controllers",
    "entry_lateral_nominal",
    "entry_lateral_schedule",
    "hold_of",
    "is_disturbed",
    "mc_schedule",
    "mismatch_scenarios",
    "profile_by_name",
    "scenarios",
    "schedule_of",
    "spec_function",
    "thrust_input_scale",
]

DISTURBED: dict[str, Any] = {"turbulence": "severe", "randomize": True,
                             "sensor_noise": (1.745e-4, 1.745e-4)}
"""Disturbed runs: severe Dryden turbulence, randomised aerodynamics, inertia and density,
and 0.01 deg / 0.01 deg/s sensor noise."""

MC_DISTURBED: dict[str, Any] = {"turbulence": "severe", "randomize": True,
                                "sensor_noise": 1.745e-4}
"""Disturbed minor-circle runs: severe Dryden turbulence (the only non-zero level at 33 km),
randomised density, aerodynamic coefficients, inertia and control effectiveness, and
0.01 deg (0.01 deg/s) sensor noise on the angles and rates (1.7e-4 m/s on the speed)."""


def is_disturbed(env_kwargs: dict[str, Any]) -> bool:
    """Whether make-kwargs ``env_kwargs`` turn turbulence, randomisation or sensor noise on."""
    return bool(env_kwargs.get("turbulence") or env_kwargs.get("randomize")
                or env_kwargs.get("sensor_noise"))


def profile_by_name(name: str) -> EntryProfile:
    """The nominal entry profiles of the comparison, computed once per process.

    Held by :data:`ENTRY_PROFILES`, keyed ``(name,)``.
    """
    if name not in _ENTRY_MAKERS:
        raise ValueError(f"unknown profile {name!r}; known: {sorted(_ENTRY_MAKERS)}")
    return ENTRY_PROFILES(name)


def _shuttle() -> EntryProfile:
    from hypergym.trajectories import shuttle_entry

    return shuttle_entry()


def _betts70() -> EntryProfile:
    from hypergym.trajectories import betts_max_crossrange

    return betts_max_crossrange(70.0)


_ENTRY_MAKERS: dict[str, Callable[[], EntryProfile]] = {"shuttle": _shuttle,
                                                        "betts70": _betts70}

ENTRY_PROFILES: SeededMemo[EntryProfile] = SeededMemo(lambda name: _ENTRY_MAKERS[name]())
"""The entry profiles of this process (:func:`profile_by_name`)."""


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
        They fly the env of ``mc-lat-*``, and so its PPO policy; their residual policy is
        the family ``minor_circle_lat_es``'s (:data:`controllers.rl.tasks.ES_FAMILY`).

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
