"""Prototype for issue 11: designs in SIMD lanes, side by side with today's kernel.

    python benchmarks/lanes_prototype.py

Not the engine (no metrics, no kink substeps, linear-surface SMC + DOB rows of one road
and one damper shape only): a measurement of what the layout buys. It integrates the
package's own law, ``equations.loop_rhs_cs``, inlined at numba IR level
(``inline="always"``), over blocks of ``W`` designs held as one 1-D array per parameter and
state (structure of arrays), with the road and the damper's unit shape read once per step
for the whole block and scaled by each lane's mean damping. Measured here (N = 1024, two
bumps, 5 s): 0.044-0.050 ms per design against 0.45-0.50 ms for ``simulate_batch`` run
without kink substeps (9.7-11x; 476 packed AVX instructions in the loop), peak |x1| equal
to 2e-15; the same layout without the IR inlining stayed scalar (1.2-1.4x). Metrics, kink
substeps, LTI and hardware rows are what the engine still needs (issue 11).
"""

import re
import sys
import time
from pathlib import Path

import numba
import numpy as np

from suspension_ctrl import batch as bt
from suspension_ctrl import equations as eq
from suspension_ctrl import roads
from suspension_ctrl.params import DamperVariation

sys.path.insert(0, str(Path(__file__).resolve().parent))
from batch_speed import designs  # noqa: E402

_FAST = {"nsz", "arcp", "contract", "afn", "reassoc"}
W = 32
_law = numba.njit(inline="always", fastmath=_FAST)(eq.loop_rhs_cs)  # the one law, inlined


@numba.njit(inline="always", fastmath=_FAST)
def _rhs(x1, x2, x3, x4, x5, z, zd, cs, ms, mu, k1s, k2s, kt, ctr, g, d0, xr, a, K, kst, phi,
         gm, umax, l1):
    d1, d2, d3, d4, d5, _u = _law(x1, x2, x3, x4, x5, z, zd, cs, ms, mu, k1s, k2s, kt, ctr, g,
                                  d0, xr, 0, a, 0.0, 1.0, K, kst, phi, gm, umax, l1, 0.0, 1, 1)
    return d1, d2, d3, d4, d5


@numba.njit(parallel=True, fastmath=_FAST)
def lanes(P, nb, d0a, xra, rz, rzd, cs_unit, h, nsteps, out):
    for bi in numba.prange(nb):
        lo = bi * W
        ms, mu = P[lo:lo + W, 0].copy(), P[lo:lo + W, 1].copy()
        k1s, k2s = P[lo:lo + W, 2].copy(), P[lo:lo + W, 3].copy()
        kt, ctr, g = P[lo:lo + W, 4].copy(), P[lo:lo + W, 5].copy(), P[lo:lo + W, 6].copy()
        c0, gm, a = P[lo:lo + W, 7].copy(), P[lo:lo + W, 11].copy(), P[lo:lo + W, 13].copy()
        K, kst, phi = P[lo:lo + W, 16].copy(), P[lo:lo + W, 17].copy(), P[lo:lo + W, 18].copy()
        umax, l1 = P[lo:lo + W, 19].copy(), P[lo:lo + W, 20].copy()
        d0, xr = d0a[lo:lo + W].copy(), xra[lo:lo + W].copy()
        x1, x2, x3 = np.zeros(W), np.zeros(W), np.zeros(W)
        x4, x5, pk = np.zeros(W), np.zeros(W), np.zeros(W)
        hh, h6 = 0.5 * h, h / 6.0
        for step in range(nsteps):
            on_grid = (step + 1) % 2 == 0   # the engine's 1 ms output grid (h = 0.5 ms)
            j2 = 2 * step
            z0, zd0, cs0 = rz[0, j2], rzd[0, j2], cs_unit[j2]
            z1, zd1, cs1 = rz[0, j2 + 1], rzd[0, j2 + 1], cs_unit[j2 + 1]
            z2, zd2, cs2 = rz[0, j2 + 2], rzd[0, j2 + 2], cs_unit[j2 + 2]
            for q in range(W):   # the lane loop the compiler vectorises
                y1, y2, y3, y4, y5 = x1[q], x2[q], x3[q], x4[q], x5[q]
                a1, a2, a3, a4, a5 = _rhs(
                    y1, y2, y3, y4, y5, z0, zd0, c0[q] * cs0, ms[q], mu[q], k1s[q], k2s[q],
                    kt[q], ctr[q], g[q], d0[q], xr[q], a[q], K[q], kst[q], phi[q], gm[q],
                    umax[q], l1[q])
                b1, b2, b3, b4, b5 = _rhs(
                    y1 + hh * a1, y2 + hh * a2, y3 + hh * a3, y4 + hh * a4, y5 + hh * a5, z1,
                    zd1, c0[q] * cs1, ms[q], mu[q], k1s[q], k2s[q], kt[q], ctr[q], g[q], d0[q],
                    xr[q], a[q], K[q], kst[q], phi[q], gm[q], umax[q], l1[q])
                e1, e2, e3, e4, e5 = _rhs(
                    y1 + hh * b1, y2 + hh * b2, y3 + hh * b3, y4 + hh * b4, y5 + hh * b5, z1,
                    zd1, c0[q] * cs1, ms[q], mu[q], k1s[q], k2s[q], kt[q], ctr[q], g[q], d0[q],
                    xr[q], a[q], K[q], kst[q], phi[q], gm[q], umax[q], l1[q])
                f1, f2, f3, f4, f5 = _rhs(
                    y1 + h * e1, y2 + h * e2, y3 + h * e3, y4 + h * e4, y5 + h * e5, z2, zd2,
                    c0[q] * cs2, ms[q], mu[q], k1s[q], k2s[q], kt[q], ctr[q], g[q], d0[q],
                    xr[q], a[q], K[q], kst[q], phi[q], gm[q], umax[q], l1[q])
                x1[q] = y1 + h6 * (a1 + 2.0 * b1 + 2.0 * e1 + f1)
                x2[q] = y2 + h6 * (a2 + 2.0 * b2 + 2.0 * e2 + f2)
                x3[q] = y3 + h6 * (a3 + 2.0 * b3 + 2.0 * e3 + f3)
                x4[q] = y4 + h6 * (a4 + 2.0 * b4 + 2.0 * e4 + f4)
                x5[q] = y5 + h6 * (a5 + 2.0 * b5 + 2.0 * e5 + f5)
                if on_grid:
                    pk[q] = max(pk[q], abs(x1[q]))
        for q in range(W):
            out[lo + q] = pk[q]


def main() -> None:
    road = roads.two_bump()
    N, h, T = 1024, 5e-4, 5.0
    tab = bt.design_table(designs(N))
    arr = np.ascontiguousarray(bt._validate_table(tab, 1))
    nsteps = int(round(T / h))
    rz, rzd = bt._sample_roads((road,), T, h, nsteps)
    p = arr[0]
    cs_unit = DamperVariation(1.0, p[8], p[9], p[10])(np.arange(2 * nsteps + 1) * (h / 2))
    d0, xr = bt._statics(arr)
    out = np.empty(N)
    lanes(arr, 2, d0, xr, rz, rzd, cs_unit, h, 100, out)                    # compile
    bt.simulate_batch(tab.iloc[:4], road, T=T, substeps=1)
    asm = next(iter(lanes.inspect_asm().values()))
    packed = len(re.findall(r"v\w+pd\s+.*%ymm", asm))
    scalar = len(re.findall(r"v\w+sd\s", asm))
    print(f"packed AVX instructions: {packed}, scalar: {scalar}")
    for _ in range(3):
        t0 = time.perf_counter()
        lanes(arr, N // W, d0, xr, rz, rzd, cs_unit, h, nsteps, out)
        t_l = (time.perf_counter() - t0) / N
        t0 = time.perf_counter()
        ref = bt.simulate_batch(tab, road, T=T, substeps=1)
        t_k = (time.perf_counter() - t0) / N
        print(f"lanes (no metrics, no kink substeps) {1e3 * t_l:.3f} ms/design; "
              f"simulate_batch {1e3 * t_k:.3f} ms/design; ratio {t_k / t_l:.1f}x")
    rel = np.abs(out - ref.metrics["peak_x1"].to_numpy()) / ref.metrics["peak_x1"].to_numpy()
    print(f"peak |x1| vs simulate_batch (same law, same steps, no kink substeps in either): "
          f"max rel. diff {rel.max():.1e}")


if __name__ == "__main__":
    main()
