"""How much of each specification violation the other pair's first-order forcing explains.

    MPLBACKEND=Agg python benchmarks/spec_leakage.py [--scenarios NAME,...] [--episodes 20]

For each scenario (clean), the GMS design flies the comparison's episodes (seeds 0 to
``--episodes - 1``, the comparison's own seeds), and the comparison's specification check
(:func:`controllers.compare.scenarios.spec_function`'s meter) gives, per specified pair, the
deviation from the envelope and the leakage
(:attr:`controllers.design.spec_deviation.SpecDeviation.leakage`: the largest first-order
forcing by the other pair over the compared window, relative to the specified amplitude).
A violation whose leakage is below about a tenth is the pair's own; one within the
interference the leakage allows (:func:`controllers.design.spec_deviation.interference_bound`:
``ln(1 + leakage)`` above the envelope, ``-ln(1 - leakage)`` below it) can be the other
pair's, which no design of the pair removes (the comparison reports those as
"interference"). Writes ``benchmarks/results/spec_leakage.json``.
"""

from __future__ import annotations

import argparse
import importlib
import math
import time
from pathlib import Path
from typing import Any

from _timing import write_results
from tqdm import tqdm

from controllers.compare.metrics import SPEC_BAND as BAND

DEFAULT = ("mc-lat-es-r0.5", "mc-lat-es-r1", "mc-long-thrust-r1", "mc-long-thrust-r0.5",
           "mc-long-r0.5", "entry-lat")
"""The scenarios measured by default: two-input designs that hold or break their
specification, the elevon-only longitudinal loop, and the generic entry's lateral loop."""



def measure(name: str, episodes: int) -> dict[str, Any]:
    """Deviation and leakage per pair and episode of the GMS design on scenario ``name``."""
    from controllers.compare.batch import fly_episode
    from controllers.design.spec_deviation import SpecMeter, interference_bound

    S = importlib.import_module("controllers.compare.scenarios")
    main, sweep = S.scenarios(full=True)
    known = {s.name: s for s in main + sweep}
    if name not in known:
        raise SystemExit(f"unknown scenario {name!r}; the comparison's: {sorted(known)}")
    sc = known[name]
    env = sc.make_env()
    (gms,), _ = S.build_controllers(sc, env, ("gms",))
    meter = SpecMeter(S.schedule_of(sc, "gms-order0"), floor=S.MC_SPEC_FLOOR)
    rows = []
    for seed in tqdm(range(episodes), desc=name, leave=False):
        rec = fly_episode(env, gms, seed)
        d = meter(rec.t, rec.x)
        rows.append({"seed": seed, "deviation": d.per_pair, "signed": d.signed,
                     "leakage": d.leakage, "interference": d.interference(BAND)})
    pairs: dict[str, Any] = {}
    for pair in rows[0]["deviation"]:
        bad = [r for r in rows if r["deviation"][pair] > BAND]
        good = [r for r in rows if r["deviation"][pair] <= BAND]
        pairs[pair] = {
            "violations": len(bad),
            "leakage_of_violations": _span([r["leakage"][pair] for r in bad]),
            "leakage_of_the_rest": _span([r["leakage"][pair] for r in good]),
            "violations_with_leakage_below_0.1": sum(r["leakage"][pair] < 0.1 for r in bad),
            "violations_within_interference": sum(
                r["deviation"][pair] <= interference_bound(r["leakage"][pair],
                                                           r["signed"][pair]) for r in bad),
            "dips": sum(r["signed"][pair] < 0 for r in bad)}
    return {"pairs": pairs, "episodes": rows,
            "episodes_violating": sum(r["interference"] is not None for r in rows),
            "explained_by_interference": sum(r["interference"] is True for r in rows)}


def _span(values: list[float]) -> list[float] | None:
    """[min, max] of the finite values, None if there are none."""
    finite = [v for v in values if math.isfinite(v)]
    return [min(finite), max(finite)] if finite else None


def main() -> None:
    """Measure each scenario, print the summary per pair and write the results."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenarios", default=",".join(DEFAULT))
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--out", type=Path,
                        default=Path(__file__).parent / "results" / "spec_leakage.json")
    args = parser.parse_args()
    if args.episodes < 1:
        parser.error(f"--episodes={args.episodes} must be at least 1")
    t0 = time.perf_counter()
    results: dict[str, Any] = {"episodes": args.episodes, "band": BAND, "scenarios": {}}
    for name in args.scenarios.split(","):
        res = measure(name, args.episodes)
        results["scenarios"][name] = res
        for pair, p in res["pairs"].items():
            print(f"{name:20s} {pair:13s} violations {p['violations']:2d}/{args.episodes}"
                  f" ({p['violations_within_interference']} within interference,"
                  f" {p['dips']} dips)  leakage: violations {p['leakage_of_violations']},"
                  f" rest {p['leakage_of_the_rest']}")
        print(f"{name:20s} episodes violating {res['episodes_violating']}, explained by "
              f"interference {res['explained_by_interference']}")
    results["wall_s"] = time.perf_counter() - t0
    write_results(args.out, results)


if __name__ == "__main__":
    main()
