"""Scenarios and controller line-ups of the comparison.

A :class:`Scenario` is a nominal profile (possibly time-compressed) and the environment's
make-kwargs; :func:`build_controllers` designs every controller on that scenario's nominal.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any

from controllers.design.pitch import PitchSpec, frozen_schedule, gms_schedule
from controllers.policies import TVLQR, ScheduledFeedback, ZeroControl
from controllers.protocol import Controller
from hypergym.models import reentry_pitch
from hypergym.trajectories import EntryProfile

__all__ = [
    "CONTROLLERS",
    "DEFAULT_SPEC",
    "DISTURBED",
    "POLICY_DIR",
    "Scenario",
    "build_controllers",
    "profile_by_name",
    "scenarios",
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

CONTROLLERS = ("tv-lqr", "gms", "gms-order0", "frozen-8", "frozen-4-nearest", "ppo", "sac",
               "open-loop")
"""Every controller name :func:`build_controllers` knows."""

POLICY_DIR = Path(__file__).resolve().parents[2] / "policies"
"""Where the committed learned policies live (``scripts/train.py`` writes them)."""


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
        Key of :func:`profile_by_name`.
    compression : float
        Time compression of the profile (1 = the real flight).
    env_kwargs : dict
        Make-kwargs of ``hypergym/ReentryPitch-v0``.
    """

    name: str
    profile: str
    compression: float = 1.0
    env_kwargs: dict[str, Any] = field(default_factory=dict)

    @property
    def disturbed(self) -> bool:
        """Whether turbulence, randomisation or sensor noise is on."""
        return bool(self.env_kwargs.get("turbulence") or self.env_kwargs.get("randomize")
                    or self.env_kwargs.get("sensor_noise"))

    def nominal(self) -> EntryProfile:
        """The scenario's (compressed) nominal."""
        return profile_by_name(self.profile).time_compressed(self.compression)

    def make_env(self) -> Any:
        """The scenario's environment (no time limit wrapper: episodes end with the profile)."""
        import gymnasium as gym

        import hypergym  # noqa: F401

        return gym.make("hypergym/ReentryPitch-v0", profile=self.nominal(),
                        max_episode_steps=None, disable_env_checker=True, **self.env_kwargs)


def scenarios(*, full: bool) -> tuple[list[Scenario], list[Scenario]]:
    """The comparison scenarios and the variation-speed sweep.

    Parameters
    ----------
    full : bool
        All scenarios and the whole sweep (``hypergym compare --all``), or the
        representative subset of ``make demo``.

    Returns
    -------
    main, sweep : list of Scenario
    """
    main = [Scenario("shuttle", "shuttle"),
            Scenario("shuttle-disturbed", "shuttle", env_kwargs=DISTURBED),
            Scenario("betts70", "betts70")]
    if full:
        main.append(Scenario("betts70-disturbed", "betts70", env_kwargs=DISTURBED))
    factors = (1.0, 3.0, 10.0, 30.0, 100.0) if full else (1.0, 10.0, 100.0)
    sweep = [Scenario(f"shuttle-x{f:g}", "shuttle", compression=f) for f in factors]
    return main, sweep


def build_controllers(scenario: Scenario, env: Any, names: tuple[str, ...] = CONTROLLERS,
                      policy_dir: Path = POLICY_DIR) -> tuple[list[Controller], list[str]]:
    """Design the requested controllers on the scenario's nominal.

    Returns
    -------
    controllers : list of Controller
    skipped : list of str
        Human-readable reasons for controllers that could not be built (a learned policy
        whose files are missing).
    """
    unknown = sorted(set(names) - set(CONTROLLERS))
    if unknown:
        raise ValueError(f"unknown controller(s) {unknown}; known: {list(CONTROLLERS)}")
    model = reentry_pitch(scenario.nominal())
    dmax = float(env.unwrapped.config.delta_e_max)
    t_range = (float(env.unwrapped.config.t0), float(model.t[-1]))
    out: list[Controller] = []
    skipped: list[str] = []
    for name in names:
        if name == "tv-lqr":
            out.append(TVLQR(env))
        elif name == "gms":
            out.append(ScheduledFeedback(gms_schedule(model, DEFAULT_SPEC, 1), dmax, name="gms"))
        elif name == "gms-order0":
            out.append(ScheduledFeedback(gms_schedule(model, DEFAULT_SPEC, 0), dmax,
                                         name="gms-order0"))
        elif name == "frozen-8":
            out.append(ScheduledFeedback(frozen_schedule(model, DEFAULT_SPEC, 8, "linear",
                                                         t_range), dmax, name="frozen-8"))
        elif name == "frozen-4-nearest":
            out.append(ScheduledFeedback(frozen_schedule(model, DEFAULT_SPEC, 4, "nearest",
                                                         t_range), dmax,
                                         name="frozen-4-nearest"))
        elif name == "open-loop":
            out.append(ZeroControl())
        else:
            from controllers.learned import LearnedPolicy

            path = policy_dir / f"{name}_reentry_pitch"
            try:
                out.append(LearnedPolicy(path))
            except FileNotFoundError as exc:
                skipped.append(f"{name}: {exc}")
    return out, skipped
