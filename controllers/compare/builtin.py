"""The comparison's own controllers, registered at import, and the factory that builds them.

:func:`build_controllers` designs the registered controllers on a scenario's nominal
(:mod:`controllers.compare.registry`); :data:`CONTROLLERS` lists the names registered here.
:mod:`controllers.compare.scenarios` re-exports every name.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from controllers.compare.designs import DEFAULT_SPEC, schedule_of
from controllers.compare.registry import REGISTRY, BuildContext, Entry, Factory, register
from controllers.design.pitch import frozen_schedule, gms_schedule
from controllers.policies import TVLQR, ScheduledFeedback, ZeroControl
from controllers.protocol import Controller, bound

if TYPE_CHECKING:
    from controllers.compare.scenarios import Scenario

__all__ = ["CONTROLLERS", "POLICY_DIR", "build_controllers"]

POLICY_DIR = Path(__file__).resolve().parents[2] / "policies"
"""Where the committed learned policies live: ``<algo>_<family>/`` folders, seed 0 of the RL
protocol's sweep (:mod:`controllers.rl.protocol`, ``benchmarks/rl_protocol.py``)."""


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
