"""Solve times of the convex tuning and of the LMI bound (targets: <= 1 s and <= 2 s).

Run: ``python benchmarks/tuning_times.py``. Prints medians of repeated runs side by side.
"""

import statistics
import time

from suspension_ctrl import tuning
from suspension_ctrl.design import default_design


def timed(fn, n):
    out = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return out


def main() -> None:
    mu = 82.0  # the default case: the estimate for the sine road (see README)
    first = timed(lambda: tuning.tune(None, mu), 1)[0]          # builds the DPP problem
    solve = []
    for u_max in (3000.0, 2500.0, 2000.0, 3500.0, 3000.0):
        res = tuning.tune(None, mu, u_max=u_max)
        solve.append(res.solve_time)
    wall = timed(lambda: tuning.tune(None, mu), 5)
    lmi = timed(lambda: tuning.ellipsoid_bound(default_design(), mu), 5)
    cert37 = timed(lambda: tuning.certify(default_design(), mu, lmi=False), 20)
    print(f"{'what':42s} {'median [s]':>12s} {'target [s]':>11s}")
    print(f"{'tune: first call (builds the DPP problem)':42s} {first:12.4f}")
    print(f"{'tune: cvxpy solve only (re-solve, DPP)':42s} {statistics.median(solve):12.4f} {1.0:11.1f}")
    print(f"{'tune: whole call incl. LMI certificate':42s} {statistics.median(wall):12.4f}")
    print(f"{'LMI ellipsoid bound (3 line searches)':42s} {statistics.median(lmi):12.4f} {2.0:11.1f}")
    print(f"{'(37) certificate only':42s} {statistics.median(cert37):12.6f}")
    print(f"ratio LMI / (37): {statistics.median(lmi) / statistics.median(cert37):.0f}x the time")


if __name__ == "__main__":
    main()
