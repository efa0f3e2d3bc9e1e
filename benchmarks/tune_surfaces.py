"""tune(surface=..., hardware=...) per surface family: gains, comfort, certificate, time.

Issue 21's tuned-with-hardware case, ``tune(road_class="C", speed=20, hardware=HW)`` with
``HW`` the first-order actuator (60 rad/s), 100 Hz and noisy state sensors (noise 0.1 mm /
1 mm/s on heights / velocities, 0.1 mm bias on x1), for the surface families ``linear``
(the paper's), ``travel`` and ``travel-rate``: each searched on its own equivalent linear
loop (``tuning._Judge``). Per family: the tuned gains, the spectral Wk RMS of the design's
own linear loop and the RMS tyre load (ISO 8608 C, 20 m/s), the discrete-time certificate
(largest |z| over the box against ``exp(-alpha ts)``), the verification and the wall time of
the call (warm: the numba kernels loaded once before).

Then the travel surface with issue 21's hydraulic hardware (the 3 ms hydraulic actuator
at 100 Hz, accelerometers with 0.05 m/s^2 noise and 0.02 m/s^2 bias, a 0.5 mm travel
sensor, high-pass at 0.5 Hz; timed warm, a second call). Also the design the search
returned for ``travel`` while it judged the paper surface's loop
(the gains of the ``linear`` family put on the travel surface: what every travel tune got
before), on the travel loop.

Usage::

    python benchmarks/tune_surfaces.py           # print the table
    python benchmarks/tune_surfaces.py --write   # also paste it between docs/tuning.md's
                                                 # tune_surfaces markers

About 45-70 s on 2 shared cores.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _markers import paste  # noqa: E402

from suspension_ctrl import frequency, linear  # noqa: E402
from suspension_ctrl.hardware import (  # noqa: E402
    Hardware,
    Sampling,
    Sensors,
    first_order,
    hydraulic,
)
from suspension_ctrl.params import lin_kanellakopoulos  # noqa: E402
from suspension_ctrl.surfaces import TravelSurface  # noqa: E402
from suspension_ctrl.tuning import TuningInfeasible, tune  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
HW = Hardware(
    first_order(60.0),
    Sampling(0.01),
    Sensors("states", noise={"x1": 1e-4, "x2": 1e-3, "x3": 1e-4, "x4": 1e-3}, bias={"x1": 1e-4}),
)
FAMILIES = ("linear", "travel", "travel-rate")
#: Issue 21's hydraulic hardware: the 3 ms hydraulic actuator at 100 Hz, accelerometers
#: (0.05 m/s^2 noise, 0.02 m/s^2 bias) and a travel sensor (0.5 mm), high-pass at 0.5 Hz.
HYD = Hardware(
    hydraulic(),
    Sampling(0.01),
    Sensors(
        "accelerometer+travel",
        noise={"body_acc": 0.05, "wheel_acc": 0.05, "susp_travel": 5e-4},
        bias={"body_acc": 0.02, "wheel_acc": 0.02},
        w_hp=2 * math.pi * 0.5,
        seed=3,
    ),
)


def _gains(d) -> tuple[float, float, float]:
    return d.surface.slope_at_zero, d.K + d.kst / d.phi, d.gain.l1


def rows() -> list[dict]:
    p = lin_kanellakopoulos()
    static = (p.ms + p.mu) * p.g
    tune("C", 20.0, n_search=16, hardware=HW)  # load the kernels once
    out, designs = [], {}
    for fam in FAMILIES:
        t0 = time.perf_counter()
        res = tune("C", 20.0, hardware=HW, surface=fam)
        wall = time.perf_counter() - t0
        designs[fam] = res.design
        lc = res.loop
        out.append(
            {
                "family": fam,
                "gains": _gains(res.design),
                "wk": float(res.spectral["wk_rms_body_acc"]),
                "tyre": float(res.spectral["rms_tyre_load_ratio"]),
                "z": max(float(np.max(np.abs(q))) for q in lc.poles),
                "bound": math.exp(-lc.alpha * lc.ts),
                "holds": bool(lc.holds),
                "verified": bool(res.verification["ok"].all()),
                "wall": wall,
            }
        )
    # issue 21's hydraulic case: the 3 ms hydraulic actuator, 100 Hz, accelerometers and
    # a travel sensor (warm: a first call loads its kernels, the second is timed)
    try:
        tune("C", 20.0, n_search=16, hardware=HYD, surface="travel")
    except TuningInfeasible:
        pass
    t0 = time.perf_counter()
    res = tune("C", 20.0, hardware=HYD, surface="travel")
    wall = time.perf_counter() - t0
    lc = res.loop
    out.append(
        {
            "family": "travel, hydraulic 3 ms + accelerometer and travel sensors",
            "gains": _gains(res.design),
            "wk": float(res.spectral["wk_rms_body_acc"]),
            "tyre": float(res.spectral["rms_tyre_load_ratio"]),
            "z": max(float(np.max(np.abs(q))) for q in lc.poles),
            "bound": math.exp(-lc.alpha * lc.ts),
            "holds": bool(lc.holds),
            "verified": bool(res.verification["ok"].all()),
            "wall": wall,
        }
    )
    # the paper loop's gains on the travel surface: what the search judged before
    lin = designs["linear"]
    old = lin.replace(surface=TravelSurface(lin.surface.slope_at_zero))
    spec = frequency.iso8608_rms(linear.linear_loop(old, p), "C", 20.0, static_load=static)
    out.append(
        {
            "family": "travel, the linear family's gains (the search before)",
            "gains": _gains(old),
            "wk": float(spec["wk_rms_body_acc"]),
            "tyre": float(spec["rms_tyre_load_ratio"]),
        }
    )
    return out


def report(rs: list[dict]) -> str:
    lines = [
        "| surface | S, K_eff, L [1/s] | Wk RMS, spectral [m/s^2] | RMS tyre load / static "
        "| certificate: max abs(z) / exp(-alpha ts) | verified | tune [s] |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rs:
        g = ", ".join(f"{v:.3g}" for v in r["gains"])
        if "z" in r:
            cert = f"{r['z']:.4f} / {r['bound']:.4f} ({'holds' if r['holds'] else 'fails'})"
            tail = f"{cert} | {'yes' if r['verified'] else 'no'} | {r['wall']:.1f}"
        else:
            tail = "- | - | -"
        lines.append(f"| {r['family']} | {g} | {r['wk']:.3f} | {r['tyre']:.3f} | {tail} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--write", action="store_true", help="paste the table into docs/tuning.md")
    args = ap.parse_args(argv)
    table = report(rows())
    print(table)
    if args.write:
        paste(ROOT / "docs" / "tuning.md", "tune_surfaces", "\n" + table + "\n")


if __name__ == "__main__":
    main()
