"""Build time of the minor-circle gain schedules against pointwise pole placement.

Run from the repository root (``MPLBACKEND=Agg .venv/bin/python benchmarks/design_speed.py``).
For both loops at r_bar = 0.5 and eps = 1e-4 (the slowest program, 563 s), it times

* ``controllers.design.minor_circle.gms_schedule(order=1)``: tracked modal families, the
  vector slow correction and the fixed point of the first-order design, on the design grid;
* ``frozen_schedule(n_points=8)``;
* the baseline, in the same process: python-control's ``place`` called at every point of the
  same design grid on the order-0 targets (what a user would write for a pointwise design).

Each figure is the median of several runs (:func:`benchmarks._timing.time_call`); the ratio is
the schedule's time over the baseline's. Results go to
``benchmarks/results/design_speed.json``. (This replaces a wall-clock assertion the design
tests used to hold.)
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import control
import numpy as np
from _timing import time_call, write_results

from controllers.design.minor_circle import frozen_schedule, gms_schedule
from controllers.design.mode_spec import Loop
from hypergym.models.minor_circle import minor_circle_ltv
from hypergym.trajectories import cached_profile

RESULTS = Path(__file__).resolve().parent / "results" / "design_speed.json"
INPUTS = {"long": [1], "lat": [0, 1]}
"""Input columns each loop's design uses (elevon; aileron and rudder)."""


def pointwise_place(ltv: Any, loop: str, t: np.ndarray, poles: np.ndarray) -> np.ndarray:
    """python-control's ``place`` at each time of ``t`` (the baseline)."""
    A, B = ltv.matrices(t, loop)
    B = np.asarray(B)[:, :, INPUTS[loop]]
    return np.array([control.place(A[i], B[i], poles[i]) for i in range(t.size)])


def main() -> dict[str, Any]:
    """Time every build, print the table and write the JSON results."""
    ltv = minor_circle_ltv(cached_profile(0.5, 1e-4, None))
    results: dict[str, Any] = {"r_bar": 0.5, "eps": 1e-4, "control": control.__version__}
    loops: tuple[Loop, ...] = ("long", "lat")
    for loop in loops:
        s0 = gms_schedule(ltv, loop, order=0)
        t = np.asarray(s0.t)
        poles = s0.design.targets(t)

        def place(loop: Loop = loop, t: Any = t, poles: Any = poles) -> Any:
            return pointwise_place(ltv, loop, t, poles)

        def gms(loop: Loop = loop) -> Any:
            return gms_schedule(ltv, loop, order=1)

        def frozen(loop: Loop = loop) -> Any:
            return frozen_schedule(ltv, loop, n_points=8)

        base, gms_t, frozen_t = time_call(place), time_call(gms), time_call(frozen)
        results[loop] = {"grid_points": int(t.size), "pointwise_place_s": base.median,
                         "gms_order1_s": gms_t.median, "frozen8_s": frozen_t.median,
                         "gms_over_place": gms_t.median / base.median,
                         "frozen_over_place": frozen_t.median / base.median}
        r = results[loop]
        print(f"{loop}: {t.size} grid points; GMS order 1 {r['gms_order1_s'] * 1e3:.0f} ms "
              f"({r['gms_over_place']:.2f}x pointwise place), frozen-8 "
              f"{r['frozen8_s'] * 1e3:.0f} ms ({r['frozen_over_place']:.2f}x), pointwise "
              f"python-control place {r['pointwise_place_s'] * 1e3:.0f} ms")
    return write_results(RESULTS, results)


if __name__ == "__main__":
    main()
