"""The generic vehicle's entry and its lateral-directional LTV model: a figure and a summary.

    MPLBACKEND=Agg python scripts/generic_entry_lateral.py [--out reports/generic_entry]

Flies :func:`hypergym.trajectories.generic_entry`, lifts it to the 6-DoF model
(:func:`hypergym.models.entry_6dof.entry_nominal`), linearises it
(:func:`~hypergym.models.entry_6dof.entry_ltv`) and writes into ``--out``:

* ``lateral.png``: altitude and speed, bank and roll attitude, the controls that fly the
  nominal, and the frozen lateral modes along the entry (Dutch roll frequency and damping,
  roll/spiral roots);
* ``summary.json``: the entry's figures, the frozen modes, the linearisation check (two
  perturbation sizes at two start times: the relative error and its slope), and the GMS
  analysis of the lateral modes (:func:`controllers.gms.solve_linear` on the lateral block):
  its turning points along the whole entry, and on three segments a Dutch roll upset (1 deg of
  sideslip in the frozen Dutch roll mode) against ``solve_ivp`` on the splined model, for
  GMS-fast (frozen amplitude) and GMS-total (with the slow factor).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np

matplotlib.use("Agg")

import gymnasium as gym
import matplotlib.pyplot as plt
from scipy.integrate import solve_ivp

from controllers.gms import modal_growth, solve_linear
from hypergym.models.entry_6dof import EntryLTV, EntryNominal, entry_ltv, entry_nominal
from hypergym.models.minor_circle import linearisation_check
from hypergym.trajectories import generic_entry

CHECK_TIMES = (520.0, 910.0)
"""Start times (s) of the linearisation checks: the glide before and after the first
reversal."""
SEGMENTS = ((260.0, 540.0), (700.0, 1040.0), (1300.0, 1594.0))
"""Intervals (s) of the GMS accuracy table: after the roll-in, between the reversals, and the
last one to Mach 5."""


def dutch_roll_upset(ltv: EntryLTV, t0: float, t1: float) -> dict[str, Any]:
    """GMS of a Dutch roll upset on ``[t0, t1]`` against ``solve_ivp`` (max errors over the
    interval, relative to each state's largest value)."""
    sel = (ltv.t >= t0) & (ltv.t <= t1)
    tg, A = ltv.t[sel], ltv.A_lat[sel]
    w, V = np.linalg.eig(A[0])
    j = int(np.argmax(np.abs(w.imag)))
    x0 = 2.0 * (V[:, j] / V[0, j] * np.deg2rad(1.0)).real  # 1 deg of sideslip
    sol = solve_linear(tg, A=A, x0=x0, system="lateral")
    ref = solve_ivp(lambda tt, x: ltv.matrices(tt, "lat")[0] @ x, (tg[0], tg[-1]), x0,
                    t_eval=tg, rtol=1e-11, atol=1e-15, method="DOP853")
    dr = [i for i, label in enumerate(sol.labels) if label == "dutch roll"]
    scale = np.abs(ref.y.T).max(axis=0)
    out: dict[str, Any] = {"t0_s": float(tg[0]), "t1_s": float(tg[-1]),
                           "cycles": float(abs(w[j].imag) * (tg[-1] - tg[0]) / (2 * np.pi)),
                           "dutch_roll_valid": bool(sol.valid_clocks[:, dr].all()),
                           "slowness_max": float(np.nanmax(sol.slowness[:, dr]))}
    for name, part in (("fast", sol.fast_contributions), ("total", sol.contributions)):
        x = np.nansum(part[:, dr], axis=1).real
        err = np.abs(x - ref.y.T).max(axis=0) / scale
        out[f"{name}_error"] = dict(zip(("beta", "p", "r", "phi"), err.tolist(), strict=True))
    return out


def directional_stability(nominal: EntryNominal) -> tuple[list[float], list[float]]:
    """Ranges of ``C_n,beta`` and ``C_n,beta,dyn = C_n,beta cos(alpha) - (I_z / I_x) C_l,beta
    sin(alpha)`` (per rad) along the nominal, at its deflections (central differences in beta;
    the table is linear in it)."""
    gv, y = nominal.vehicle, nominal.local
    mach = np.asarray(nominal.profile.interpolate("mach", t=nominal.t))
    rates = np.zeros((len(y), 3))
    h = 1e-6
    d = (gv.aero.coefficients(y[:, 1], h, mach, rates, nominal.control[:, 1:])
         - gv.aero.coefficients(y[:, 1], -h, mach, rates, nominal.control[:, 1:])) / (2 * h)
    cnb, clb = d[:, 5], d[:, 3]
    dyn = cnb * np.cos(y[:, 1]) - gv.Izz / gv.Ixx * clb * np.sin(y[:, 1])
    return [float(cnb.min()), float(cnb.max())], [float(dyn.min()), float(dyn.max())]


def spec_window() -> dict[str, Any]:
    """The comparison's specification check on the GMS design, clean entry, seed 0: the
    deviation per pair and the interval over which each pair is measured (while the specified
    envelope is above the check's floor)."""
    from controllers.compare.batch import fly_episode
    from controllers.compare.scenarios import (
        ENTRY_LATERAL,
        MC_SPEC_FLOOR,
        Scenario,
        build_controllers,
        schedule_of,
    )
    from controllers.design.spec_deviation import SpecMeter

    sc = Scenario("entry-lat", ENTRY_LATERAL, loop="lat")
    env = sc.make_env()
    (gms,), _ = build_controllers(sc, env, ("gms",))
    rec = fly_episode(env, gms, 0)
    dev = SpecMeter(schedule_of(sc, "gms-order0"), floor=MC_SPEC_FLOOR)(rec.t, rec.x)
    window = {}
    for j, name in enumerate(dev.per_pair):
        on = np.nonzero(dev.specified[:, j] > MC_SPEC_FLOOR)[0]
        window[name] = [float(rec.t[on[0]]), float(rec.t[on[-1]])]
    return {"per_pair": dev.per_pair, "measured_s": window}


def main() -> None:
    """Compute, plot and write the summary."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="reports/generic_entry")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    env = gym.make("hypergym/ReentryLateral-v0")  # builds the entry and its nominal
    make_s = time.perf_counter() - t0
    env.reset(seed=0)
    open_loop_steps, done = 0, False
    while not done:
        _, _, term, trunc, _ = env.step(np.zeros(2, dtype=np.float32))
        open_loop_steps += 1
        done = term or trunc
    entry = generic_entry()
    nominal = entry_nominal(entry, n_points=1601)
    ltv = entry_ltv(nominal)
    t = nominal.t
    raw = np.linalg.eigvals(ltv.A_lat)
    order = np.argsort(-np.abs(raw.imag), axis=1, kind="stable")
    ev = np.take_along_axis(raw, order, axis=1)  # the Dutch roll pair first
    dutch = ev[:, 0]
    w_n = np.abs(dutch)
    zeta = -dutch.real / w_n
    rest = ev[:, 2:]
    checks = []
    for tc in CHECK_TIMES:
        k = int(np.argmin(np.abs(t - tc)))
        chk = linearisation_check(nominal, start_index=k, duration=2.0, dt=0.005,
                                  sizes=(1e-3, 1e-4), ltv=ltv)
        checks.append({"t0_s": float(t[k]), "sizes": chk.sizes.tolist(),
                       "relative_error": chk.relative_error.tolist(),
                       "relative_error_lat": chk.relative_error_lat.tolist(),
                       "slope": chk.order})
    mach = np.asarray(entry.interpolate("mach", t=t))
    q = np.asarray(entry.interpolate("dynamic_pressure", t=t))
    summary = {
        "time_of_flight_s": float(entry.t[-1]), "downrange_km":
            float(entry.longitude[-1] * entry.planet.radius / 1e3),
        "nominal_start_s": float(t[0]), "nominal_start_mach": float(mach[0]),
        "dynamic_pressure_pa": [float(q.min()), float(q.max())],
        "peak_heat_rate_w_cm2": float(np.max(entry.heat_rate) / 1e4),
        "peak_load_factor_g": float(np.max(entry.load_factor)),
        "deflections_deg": {n: [float(np.rad2deg(nominal.control[:, i].min())),
                                float(np.rad2deg(nominal.control[:, i].max()))]
                            for i, n in ((1, "elevon"), (2, "aileron"), (3, "rudder"))},
        "dutch_roll_rad_s": [float(w_n.min()), float(w_n.max())],
        "dutch_roll_damping": [float(zeta.min()), float(zeta.max())],
        "largest_real_part_1_s": float(ev.real.max()),
        "linearisation_checks": checks}
    whole = solve_linear(t, A=ltv.A_lat, x0=np.array([np.deg2rad(1.0), 0.0, 0.0, 0.0]),
                         system="lateral")
    summary["turning_points"] = [{"t_s": tp.time, "kind": tp.kind, "modes": list(tp.modes)}
                                 for tp in whole.turning_points]
    dr = [i for i, label in enumerate(whole.labels) if label == "dutch roll"]
    growth = modal_growth(t, whole.contributions, output=0)[1:-1, dr[0]]
    frozen = whole.clocks[1:-1, dr[0]].real
    summary["dutch_roll_sideslip_growth_1_s"] = [float(np.nanmin(growth)),
                                                 float(np.nanmax(growth))]
    summary["frozen_dutch_roll_unstable_s"] = (
        [float(t[1:-1][frozen > 0].min()), float(t[1:-1][frozen > 0].max())]
        if np.any(frozen > 0) else None)
    summary["dutch_roll_upsets"] = [dutch_roll_upset(ltv, a, b) for a, b in SEGMENTS]
    summary["cn_beta"], summary["cn_beta_dynamic"] = directional_stability(nominal)
    summary["env_make_s"], summary["open_loop_steps_seed0"] = make_s, open_loop_steps
    summary["gms_spec_check_seed0"] = spec_window()
    summary["wall_time_s"] = time.perf_counter() - t0
    fig, ax = plt.subplots(4, 1, figsize=(8, 10), sharex=True)
    ax[0].plot(entry.t, entry.altitude / 1e3, label="altitude (km)")
    ax[0].plot(entry.t, entry.velocity / 1e2, label="speed (100 m/s)")
    ax[0].axvline(t[0], color="k", lw=0.8, ls=":", label="nominal starts (10 lb/ft^2)")
    ax[1].plot(entry.t, np.rad2deg(entry.bank), label="bank (deg)")
    ax[1].plot(t, np.rad2deg(nominal.local[:, 7]), "--", label="roll attitude phi (deg)")
    for i, name in ((1, "elevon"), (2, "aileron"), (3, "rudder")):
        ax[2].plot(t, np.rad2deg(nominal.control[:, i]), label=f"{name} (deg)")
    ax[3].plot(t, w_n, label="Dutch roll frequency (rad/s)")
    ax[3].plot(t, 10 * zeta, label="10 x Dutch roll damping ratio")
    ax[3].plot(t, rest.real.max(axis=1), label="largest roll/spiral real part (1/s)")
    for a in ax:
        a.legend(fontsize=8)
        a.grid(alpha=0.3)
    ax[-1].set_xlabel("time (s)")
    fig.suptitle("Generic vehicle entry: lateral-directional LTV model")
    fig.tight_layout()
    fig.savefig(out / "lateral.png", dpi=120)
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    print(json.dumps(summary, indent=2))


if __name__ == "__main__":
    main()
