"""Two per-episode metrics of the comparison, before and after their batching, in one process.

    MPLBACKEND=Agg python benchmarks/compare_metrics_speed.py

* The minor-circle specification check of 20 episodes of ``mc-lat-r0.5`` (the GMS design,
  flown batched): :func:`~controllers.design.spec_deviation.spec_deviation` per episode (a
  fresh modal basis each time) against the scenario's
  :func:`~controllers.compare.scenarios.spec_function` (one ``SpecMeter``, the basis kept
  per time grid). The values must be equal.
* The lateral root grouping of the handling-qualities band on 4,000 random 4x4 loops: the
  root-by-root rule (``_lateral_groups``) against the batched ``_lateral_pairs``.

Writes ``benchmarks/results/compare_metrics_speed.json``.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from _timing import write_results


def main() -> None:
    """Time both pairs; print and write the results."""
    from controllers.compare import handling as hq
    from controllers.compare.batch import fly_batch
    from controllers.compare.scenarios import (
        MC_SPEC_FLOOR,
        build_controllers,
        mc_schedule,
        scenarios,
        spec_function,
    )
    from controllers.design.spec_deviation import spec_deviation

    main_sc, sweep = scenarios(full=True)
    sc = {s.name: s for s in main_sc + sweep}["mc-lat-r0.5"]
    venv = sc.make_vec_env(20)
    (ctrl,), _ = build_controllers(sc, venv, ("gms",))
    records = fly_batch(venv, ctrl, list(range(20)))
    sched = mc_schedule(sc.loop, sc.r_bar, sc.eps, "gms-order0")
    check = spec_function(sc)
    t0 = time.perf_counter()
    fresh = [spec_deviation(sched, r.t, r.x, floor=MC_SPEC_FLOOR).deviation for r in records]
    t1 = time.perf_counter()
    kept = [check(r).deviation for r in records]
    t2 = time.perf_counter()
    spec = {"episodes": len(records), "fresh_s": t1 - t0, "meter_s": t2 - t1,
            "speedup": (t1 - t0) / (t2 - t1), "equal": fresh == kept}

    rng = np.random.default_rng(0)
    eig, vec = (np.asarray(a, dtype=np.complex128)
                for a in np.linalg.eig(rng.normal(size=(4000, 4, 4))))
    share = np.abs(vec[:, 0, :]) / (np.abs(vec[:, 0, :]) + np.abs(vec[:, 3, :]) + 1e-300)
    t0 = time.perf_counter()
    for k in range(len(eig)):
        hq._lateral_groups(eig[k], share[k])
    t1 = time.perf_counter()
    hq._lateral_pairs(eig, vec)
    t2 = time.perf_counter()
    group = {"loops": len(eig), "root_by_root_s": t1 - t0, "batched_s": t2 - t1,
             "speedup": (t1 - t0) / (t2 - t1)}
    print(f"specification check, {spec['episodes']} episodes: fresh {spec['fresh_s']:.3f} s, "
          f"kept basis {spec['meter_s']:.3f} s, {spec['speedup']:.1f}x, equal {spec['equal']}")
    print(f"lateral grouping, {group['loops']} loops: root by root "
          f"{group['root_by_root_s']:.3f} s, batched {group['batched_s']:.4f} s, "
          f"{group['speedup']:.0f}x")
    write_results(Path(__file__).parent / "results" / "compare_metrics_speed.json",
                  {"spec_check": spec, "lateral_grouping": group})


if __name__ == "__main__":
    main()
