"""The comparison: LQR is the lower bound, the results schema, resuming, the report."""

import json
import re

import numpy as np
import pytest

import controllers.compare.batch as flights
from controllers.compare import Scenario, run_comparison, write_report
from controllers.compare.metrics import EpisodeRecord, episode_metrics, pitch_spec_check
from controllers.compare.scenarios import (
    ENTRY_LATERAL,
    MC_DISTURBED,
    MISMATCH_TWINS,
    mismatch_scenarios,
    scenarios,
)

# 100x compression: 111 steps per episode, quick; eps = 1e-2 minor circles: 112 steps
FAST = [Scenario("shuttle-x100", "shuttle", compression=100.0),
        Scenario("shuttle-x100-disturbed", "shuttle", compression=100.0,
                 env_kwargs={"turbulence": "severe", "randomize": True}),
        Scenario("mc-long-fast", "minor-circle", loop="long", r_bar=0.5, eps=1e-2),
        Scenario("mc-lat-fast", "minor-circle", loop="lat", r_bar=0.5, eps=1e-2),
        Scenario("mc-long-thrust-fast", "minor-circle", loop="long", r_bar=0.5, eps=1e-2,
                 env_kwargs={"thrust": True}),
        Scenario("mc-lat-es-fast", "minor-circle", loop="lat", r_bar=0.5, eps=1e-2,
                 method="eigenstructure"),
        Scenario("mc-lat-fast-disturbed", "minor-circle", loop="lat", r_bar=0.5, eps=1e-2,
                 env_kwargs=MC_DISTURBED),
        # the generic entry's lateral loop at 1 s steps: 1,437 steps
        Scenario("entry-lat-fast", ENTRY_LATERAL, loop="lat", env_kwargs={"dt": 1.0})]
CTRLS = ("tv-lqr", "gms", "gms-order0", "frozen-8", "frozen-4-nearest", "open-loop")


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    out = tmp_path_factory.mktemp("cmp")
    return out, run_comparison(FAST, out, episodes=3, controllers=CTRLS, progress=False)


@pytest.mark.parametrize("scenario", ["shuttle-x100", "mc-long-fast", "mc-lat-fast",
                                      "mc-long-thrust-fast", "mc-lat-es-fast",
                                      "entry-lat-fast"])
def test_no_design_beats_lqr_on_the_clean_linear_model(results, scenario):
    _, r = results
    clean = r["scenarios"][scenario]["controllers"]
    assert clean["tv-lqr"]["saturation_s"]["mean"] == 0.0  # unsaturated: the exact optimum
    for name, a in clean.items():
        # per-episode ratios; 1e-9 allows for rounding in the summed costs
        assert a["cost_ratio_to_lqr"]["mean"] >= 1.0 - 1e-9, name
    assert clean["open-loop"]["cost_ratio_to_lqr"]["mean"] > 1.1


def test_scenario_lists_cover_every_circle_loop_and_eps():
    main, sweep = scenarios(full=True)
    names = {s.name for s in main}
    for loop in ("long", "lat"):
        for r in ("1", "0.5", "0.1"):
            assert f"mc-{loop}-r{r}" in names and f"mc-{loop}-r{r}-disturbed" in names
    # the longitudinal loop also with thrust, named apart from the elevon-only scenarios
    for r in ("1", "0.5", "0.1"):
        sc = next(s for s in main if s.name == f"mc-long-thrust-r{r}")
        assert sc.thrust and sc.env_kwargs == {"thrust": True}
        assert not next(s for s in main if s.name == f"mc-long-r{r}").thrust
        assert {f"mc-long-thrust-r{r}-eps{e:g}" for e in (1e-4, 3e-4, 3e-3, 1e-2)} <= {
            s.name for s in sweep}
    assert "mc-long-thrust-r0.5-disturbed" in names
    # the lateral loop also with the eigenstructure designs, in its own family (no policy)
    es = next(s for s in main if s.name == "mc-lat-es-r0.5")
    assert es.method == "eigenstructure" and es.env_id == "hypergym/MinorCircleLateral-v0"
    assert "mc-lat-es-r0.1-eps0.0001" in {s.name for s in sweep}
    # the second vehicle: its own nominal, 0.02 s steps, its own (policy-less) RL family
    cone = {s.name: s for s in main if s.vehicle == "winged-cone"}
    assert set(cone) == {f"mc-{k}-cone-r{r}" for k in ("long-thrust", "lat", "lat-es")
                         for r in ("1", "0.5", "0.1")}
    sc = cone["mc-lat-es-cone-r0.5"]
    assert sc.env_kwargs == {"dt": 0.02} and sc.nominal().vehicle.name != (
        next(s for s in main if s.name == "mc-lat-r0.5").nominal().vehicle.name)
    eps = sorted({s.eps for s in sweep if s.loop is not None})
    assert eps[0] == 1e-4 and eps[-1] == 1e-2
    demo_main, demo_sweep = scenarios(full=False)
    assert len(demo_main) < len(main) and len(demo_sweep) < len(sweep)
    assert {"entry-lat", "entry-lat-disturbed"} <= names and "entry-lat" in {
        s.name for s in demo_main}
    # the sweep point at the default eps is the main scenario itself (flown once)
    assert "mc-lat-r0.5" in {s.name for s in demo_sweep} & {s.name for s in demo_main}
    # the generic entry's lateral loop is swept in time compression, x1 its main scenario
    entry = [s for s in sweep if s.profile == ENTRY_LATERAL]
    assert [s.compression for s in entry] == [1.0, 3.0, 10.0, 30.0, 100.0]
    assert entry[0].name == "entry-lat" and entry[2].name == "entry-lat-x10"
    fast = entry[2].make_env().unwrapped
    assert fast.config.plant.profile.time_compression == 10.0 and fast.n_steps == 1437


def test_results_schema(results):
    out, _ = results
    on_disk = json.loads((out / "results.json").read_text())
    assert on_disk["meta"]["episodes"] == 3
    for sc in [s.name for s in FAST]:
        d = on_disk["scenarios"][sc]
        assert set(d["controllers"]) == set(CTRLS)
        for a in d["controllers"].values():
            for key in ("cost_ratio_to_lqr", "ise_deg2s", "peak_error_deg", "effort_deg2s",
                        "saturation_s", "spec_deviation"):
                assert set(a[key]) == {"mean", "p95"}
            assert isinstance(a["divergences"], int)
            for key in ("hq_share", "hq_damping_share"):  # every loop here is covered
                assert set(a[key]) == {"mean", "min"}
                assert 0.0 <= a[key]["min"] <= a[key]["mean"] <= 1.0
                assert a["hq_share"]["mean"] <= a["hq_damping_share"]["mean"]
    assert on_disk["scenarios"]["shuttle-x100-disturbed"]["disturbed"] is True
    # specification compliance is judged on clean runs only
    assert on_disk["scenarios"]["shuttle-x100-disturbed"]["controllers"]["gms"][
        "spec_violations"] is None
    assert isinstance(on_disk["scenarios"]["shuttle-x100"]["controllers"]["gms"][
        "spec_violations"], int)


def test_resume_flies_nothing_again(results, monkeypatch):
    out, r = results

    def fail(*args, **kwargs):
        raise AssertionError("an episode was flown again")

    monkeypatch.setattr(flights, "fly_episode", fail)
    monkeypatch.setattr(flights, "fly_batch", fail)
    monkeypatch.setattr(flights, "fly_group", fail)
    again = run_comparison(FAST, out, episodes=3, controllers=CTRLS, progress=False)
    # (compared as JSON text: the NaN of "no spec on disturbed runs" is not equal to itself)
    dump = json.dumps
    assert dump(again["scenarios"], sort_keys=True) == dump(r["scenarios"], sort_keys=True)


def _assert_same_run(out, results, expected_out, expected):
    """Two runs' results (as JSON text: a NaN is not equal to itself) and episode files."""
    dump = json.dumps
    assert dump(results["scenarios"], sort_keys=True) == dump(expected["scenarios"],
                                                              sort_keys=True)
    for f in (out / "episodes").rglob("*.json"):  # and so is every cached episode
        assert f.read_text() == (expected_out / f.relative_to(out)).read_text()


def test_the_batched_runner_equals_the_per_episode_runner_bit_for_bit(results, tmp_path):
    """Every scenario kind (re-entry and both loops, clean and disturbed), every designed
    controller: the per-episode runner's results, as JSON text, are the batched runner's."""
    serial = run_comparison(FAST, tmp_path, episodes=3, controllers=CTRLS, progress=False,
                            batch=False)
    _assert_same_run(tmp_path, serial, *results)


def test_one_unit_per_job_gives_the_grouped_results(results, tmp_path):
    """``group=False`` (each controller through its own vector env) against the default (every
    controller of a scenario through one): the same results and episode files."""
    alone = run_comparison(FAST, tmp_path, episodes=3, controllers=CTRLS, progress=False,
                           group=False)
    _assert_same_run(tmp_path, alone, *results)


def test_a_controller_added_later_flies_alone_with_the_same_results(results, tmp_path,
                                                                     monkeypatch):
    """A run of two controllers, then of three into the same folder: only the new one flies
    (its group is rebuilt without the cached ones), and the results are a fresh run's."""
    out, full = results
    sc = [s for s in FAST if s.name == "shuttle-x100-disturbed"]
    run_comparison(sc, tmp_path, episodes=3, controllers=("gms", "tv-lqr"), progress=False)
    flown: list[tuple[str, ...]] = []
    real = flights.fly_group

    def counted(env, ctrls, seeds):
        flown.append(tuple(c.name for c in ctrls))
        assert env.num_envs == len(ctrls) * len(seeds)
        return real(env, ctrls, seeds)

    monkeypatch.setattr(flights, "fly_group", counted)
    again = run_comparison(sc, tmp_path, episodes=3, controllers=("gms", "tv-lqr", "open-loop"),
                           progress=False)
    assert flown == [("open-loop",)]
    for name in ("gms", "tv-lqr", "open-loop"):
        assert json.dumps(again["scenarios"][sc[0].name]["controllers"][name]) == json.dumps(
            full["scenarios"][sc[0].name]["controllers"][name])
    for f in (tmp_path / "episodes").rglob("*.json"):
        assert f.read_text() == (out / f.relative_to(tmp_path)).read_text()


def test_report(results):
    out, r = results
    path = write_report(r, out, ["shuttle-x100-disturbed", "mc-lat-fast-disturbed"],
                        ["shuttle-x100", "mc-long-fast", "mc-lat-fast", "entry-lat-fast"])
    text = path.read_text()
    # the generic entry's lateral loop: a compression sweep of its own, not a minor circle
    assert "## Variation-speed sweep: generic entry, lateral loop, time-compressed" in text
    assert text.count("## Variation-speed sweep: minor circle r_bar = 0.5, lateral") == 1
    assert "| shuttle-x100-disturbed | gms |" in text
    assert "| mc-lat-fast-disturbed | gms |" in text
    assert "Variation-speed sweep: minor circle r_bar = 0.5, lateral" in text
    # at eps = 1e-2 the lateral design says it is outside its validity
    assert "- mc-lat-fast / gms (warning):" in text
    assert (out / "cost_ratio.png").exists() and (out / "eps_sweep.png").exists()
    assert "## Designer-neutral criteria" in text
    assert "| shuttle-x100-disturbed | gms | " in text.split("## Designer-neutral")[1]
    favours = text.split("Which scheduled design each criterion ranks first")[1]
    assert "| scenario | cost / LQR | envelope specification (violations) |" in favours
    assert "HQ band share |" in favours
    criteria = text.split("## Designer-neutral")[1].split("Which scheduled design")[0]
    assert "in the HQ band, mean (worst)" in criteria
    # the LQR on the clean lateral circle: a share in per cent, mean and worst episode
    row = next(line for line in criteria.splitlines()
               if line.startswith("| mc-lat-fast-disturbed | tv-lqr |"))
    assert re.search(r"\| [\d.]+ % \([\d.]+ %\) \| [\d.]+ % \([\d.]+ %\) \|$", row), row


def test_model_mismatch_scenarios_fly_the_nonlinear_models_and_are_reported(tmp_path):
    """One mismatch scenario per family in --all, each its twin on the nonlinear model; flown
    (a fast circle and entry), the costs move off the twin's but not far for the closed loops
    (upsets of about 1 deg, where the models agree to first order), and the report pairs
    them row by row."""
    main, _ = scenarios(full=True)
    by_name = {s.name: s for s in main}
    for twin in MISMATCH_TWINS:
        sc = by_name[twin + ("-nonlinear" if by_name[twin].loop is None else "-6dof")]
        assert sc.twin == twin and sc.fidelity == "nonlinear" and not sc.disturbed
        assert by_name[twin].fidelity == "linear"
    assert not any(s.twin for s in scenarios(full=False)[0])
    # the planar equations need the real (uncompressed) entry
    fast = [Scenario("shuttle", "shuttle"), FAST[3]]
    pairs = fast + mismatch_scenarios(fast, twins=("shuttle", "mc-lat-fast"))
    assert [s.name for s in pairs[2:]] == ["shuttle-nonlinear", "mc-lat-fast-6dof"]
    r = run_comparison(pairs, tmp_path, episodes=2, controllers=("tv-lqr", "gms", "open-loop"),
                       progress=False)
    for name in ("shuttle", "mc-lat-fast"):
        lin = r["scenarios"][name]["controllers"]
        nl = r["scenarios"][pairs[2 if name.startswith("shuttle") else 3].name]["controllers"]
        for c in ("tv-lqr", "gms"):
            change = nl[c]["cost"]["mean"] / lin[c]["cost"]["mean"]
            assert change != 1.0 and abs(change - 1.0) < 0.05, (name, c, change)
    text = write_report(r, tmp_path, [s.name for s in pairs], []).read_text()
    table = text.split("## Model mismatch")[1].split("\n## ")[0]
    assert table.count("| mc-lat-fast-6dof (mc-lat-fast) |") == 3
    assert table.count("| shuttle-nonlinear (shuttle) |") == 3


def test_spec_deviation_is_zero_for_the_specified_envelope():
    """An exact damped oscillation at the specified sigma, omega_d has deviation ~0."""
    from controllers.compare.scenarios import DEFAULT_SPEC
    from hypergym.models import PitchModel

    t = np.linspace(0.0, 60.0, 6001)
    nan = np.full(t.size, np.nan)
    Z = np.full(t.size, 0.05)
    m = PitchModel(profile=None, xi=t, t=t, omega1=nan, omega0=nan, f=nan, b=nan,  # type: ignore[arg-type]
                   delta=nan, sigma=1.0, nu=0.0, Z=Z, M_alpha=np.full(t.size, -0.2),
                   M_q=np.full(t.size, -0.02), M_delta=np.full(t.size, -0.3))
    sig = DEFAULT_SPEC.sigma(m, t)
    wd = DEFAULT_SPEC.omega_n(m, t) * np.sqrt(1 - DEFAULT_SPEC.zeta**2)
    a = np.exp(-sig * t) * np.cos(wd * t)
    adot = -sig * a - wd * np.exp(-sig * t) * np.sin(wd * t)
    rec = EpisodeRecord(t, np.stack([a, adot + Z * a], axis=1), np.zeros(t.size - 1),
                        np.zeros(t.size - 1), 0.0, False, 0.01)
    check = pitch_spec_check(m, DEFAULT_SPEC)
    met = episode_metrics(rec, check)
    assert met["spec_deviation"] < 1e-3 and met["spec_violation"] is False
    rec.x[:, 0] *= np.exp(0.05 * t)  # decays too slowly
    assert episode_metrics(rec, check)["spec_violation"] is True


def test_bad_controller_name():
    with pytest.raises(ValueError, match="unknown controller"):
        run_comparison(FAST[:1], "/tmp/unused", episodes=1, controllers=("pid",),
                       progress=False)


def test_a_truncated_or_missing_policy_is_skipped_and_named(tmp_path):
    """A damaged policy file skips that controller with its reason, not the comparison."""
    from controllers.compare.scenarios import POLICY_DIR, Scenario, build_controllers

    good = POLICY_DIR / "ppo_reentry_pitch"
    bad = tmp_path / "ppo_reentry_pitch"
    bad.mkdir()
    (bad / "run.json").write_bytes((good / "run.json").read_bytes())
    (bad / "policy.zip").write_bytes((good / "policy.zip").read_bytes()[:300])
    sc = Scenario("shuttle", "shuttle")
    env = sc.make_env()
    ctrls, skipped = build_controllers(sc, env, ("tv-lqr", "ppo", "sac"), policy_dir=tmp_path)
    env.close()
    assert [c.name for c in ctrls] == ["tv-lqr"]
    assert any("ppo" in s and "policy.zip is corrupt" in s for s in skipped)
    assert any(s.startswith("sac: no committed policy") for s in skipped)


@pytest.mark.parametrize("loop", [None, "lat"])
def test_the_committed_policies_are_built_and_act_as_their_files(loop):
    """The learned branch of build_controllers: each committed policy is loaded, bound to the
    scenario (the residual to its design) and acts as the file loaded directly does."""
    from controllers.compare.scenarios import POLICY_DIR, build_controllers
    from controllers.rl.protocol import load_actor

    sc = (Scenario("shuttle-x100", "shuttle", compression=100.0) if loop is None else
          Scenario("mc-lat-fast", "minor-circle", loop="lat", r_bar=0.5, eps=1e-2))
    env = sc.make_env()
    ctrls, skipped = build_controllers(sc, env, ("ppo", "ppo-residual"))
    assert skipped == [] and [c.name for c in ctrls] == ["ppo", "ppo-residual"]
    family = "reentry_pitch" if loop is None else "minor_circle_lat"
    obs, info = env.reset(seed=3)
    for c in ctrls:
        direct = load_actor(POLICY_DIR / f"{c.name}_{family}", name=c.name)
        direct = direct.bind(sc, env) if hasattr(direct, "bind") else direct
        for ctrl in (c, direct):
            ctrl.reset(seed=3)
        a = c.act(obs, info["t"])
        assert a.shape == env.action_space.shape and np.all(np.isfinite(a))
        np.testing.assert_array_equal(a, direct.act(obs, info["t"]))
    env.close()


def test_a_republished_policy_is_flown_again_not_read_from_the_cache(tmp_path, monkeypatch):
    import dataclasses

    from controllers.compare.registry import REGISTRY

    sc = [Scenario("mc-lat-fast", "minor-circle", loop="lat", r_bar=0.5, eps=1e-2)]
    real = REGISTRY["ppo"]
    marks = iter(["policy-a", "policy-a", "policy-b"])

    def build(ctx):  # the committed PPO, relabelled
        ctrl = real.minor_circle(ctx)
        ctrl.fingerprint = next(marks)
        return ctrl

    monkeypatch.setitem(REGISTRY, "ppo", dataclasses.replace(real, minor_circle=build))
    flown: list[int] = []
    real_fly = flights.fly_group

    def counting(env, ctrls, seeds):
        flown.extend(list(seeds) * len(ctrls))
        return real_fly(env, ctrls, seeds)

    monkeypatch.setattr(flights, "fly_group", counting)
    run_comparison(sc, tmp_path, episodes=1, controllers=("ppo",), progress=False)
    run_comparison(sc, tmp_path, episodes=1, controllers=("ppo",), progress=False)
    assert flown == [0]  # the same file: read back
    run_comparison(sc, tmp_path, episodes=1, controllers=("ppo",), progress=False)
    assert flown == [0, 0]  # another file under the same name: flown again
    cached = json.loads((tmp_path / "episodes" / "mc-lat-fast" / "ppo" / "0.json").read_text())
    assert cached["fingerprint"] == "policy-b"


def test_the_entry_lateral_scenario_flies_its_own_env_and_skips_missing_policies(results):
    """The generic entry's lateral loop flies hypergym/ReentryLateral-v0 with the designs
    made on its own LTV model; its learned controllers are the reentry_lateral family's own
    policies (PPO is committed), and one without a committed policy (SAC) is skipped, by
    name, not borrowed from the circle."""
    _, r = results
    sc = next(s for s in FAST if s.name == "entry-lat-fast")
    assert sc.env_id == "hypergym/ReentryLateral-v0"
    flown = r["scenarios"]["entry-lat-fast"]["controllers"]
    assert set(flown) == set(CTRLS)
    from controllers.compare.scenarios import build_controllers

    built, skipped = build_controllers(sc, sc.make_env(), ("ppo", "sac", "gms"))
    assert [c.name for c in built] == ["ppo", "gms"]
    import hashlib

    from controllers.compare.scenarios import POLICY_DIR
    from controllers.rl.actor import NUMERICS

    own = (POLICY_DIR / "ppo_reentry_lateral" / "policy.zip").read_bytes()
    assert built[0].fingerprint == hashlib.sha256(own + NUMERICS.encode()).hexdigest()[:16]
    assert len(skipped) == 1 and "sac_reentry_lateral" in skipped[0]


def test_a_thrust_design_must_be_two_input():
    from controllers.compare.scenarios import mc_schedule

    with pytest.raises(ValueError, match="method='loop_at_a_time'.*two-input"):
        mc_schedule("long", 0.5, 1e-2, "gms", thrust=True, method="loop_at_a_time")
