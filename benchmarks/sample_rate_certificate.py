"""The sampled-loop certificate of the paper's gains against the sample-rate study (issue 21).

``tune(..., hardware=Hardware(sampling=Sampling(ts)))`` certifies the sampled loop over
the uncertainty box: every pole of :func:`~suspension_ctrl.certificates.sampled_loop` at
``|z| <= exp(-alpha ts)`` at every point of the box
(:func:`~suspension_ctrl.certificates.loop_stability`). The sample-rate study
(``benchmarks/sample_rate.py``, docs/sample_rate.md) runs the nonlinear nominal car. This
script puts the two side by side for the paper's SMC + DOB gains (S = 5, K = 15, L = 50
1/s, kst = 0.5 m/s^2, phi = 0.05 m/s, u_max 3 kN, ideal actuator, the true states) at
the study's rates (:data:`sample_rate.RATES`):

* the box certificate (holds or not, and the point and mode that fail);
* the nominal car's sampled loop alone: its largest ``|z|`` over the states that move
  (the accelerometer estimator's filters are idle when the law reads the states), and the
  frequency of that mode;
* with ``--study``, the sample-rate study's verdict for the nominal car (its "after"
  run, 30 s on ISO C at 20 m/s and the two bumps; a few minutes).

Usage::

    python benchmarks/sample_rate_certificate.py           # print the table and finding
    python benchmarks/sample_rate_certificate.py --write   # also paste the finding between
                                                           # docs/hardware.md's
                                                           # sample_rate_certificate markers

The certificate part takes some 10 s.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _markers import paste  # noqa: E402
from sample_rate import RATES, ROADS, lowest_holding, run  # noqa: E402

from suspension_ctrl.certificates import DEFAULT_ALPHA, loop_stability, sampled_loop  # noqa: E402
from suspension_ctrl.design import default_design  # noqa: E402
from suspension_ctrl.hardware import Hardware, Sampling  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
#: The estimator's filter states: idle (constant) when the law reads the true states.
IDLE = ("p_body", "v_body", "p_wheel", "v_wheel")


def certificate_rows(rates: tuple[float, ...] = RATES) -> list[dict]:
    """Per rate: the box certificate and the nominal sampled loop's largest live |z|."""
    d = default_design().replace(u_max=3000.0)
    rows = []
    for f in rates:
        hw = Hardware(sampling=Sampling(1.0 / f))
        sys_ = sampled_loop(d, hw)
        live = [i for i, k in enumerate(sys_.state_labels) if k not in IDLE]
        ev = np.linalg.eigvals(sys_.A[np.ix_(live, live)])
        i = int(np.argmax(np.abs(ev)))
        lc = loop_stability(d, hardware=hw, bisect=False, common_lyapunov=False)
        rows.append(
            {
                "rate": f,
                "bound": math.exp(-DEFAULT_ALPHA / f),
                "nominal_z": float(abs(ev[i])),
                "nominal_hz": float(abs(np.angle(ev[i])) * f / (2 * math.pi)),
                "box_holds": bool(lc.holds),
                "box_z": float(math.exp(lc.margin / f)),
                "box_why": lc.violations[0] if lc.violations else "",
            }
        )
    return rows


def _lowest(rows: list[dict], ok) -> float | None:
    """The lowest rate from which every faster rate is ``ok``."""
    low = None
    for r in sorted(rows, key=lambda r: -r["rate"]):
        if not ok(r):
            break
        low = r["rate"]
    return low


def _hz(f: float | None) -> str:
    return "none" if f is None else f"{f:g} Hz"


def report(rows: list[dict], study: list[dict] | None) -> tuple[str, str]:
    """The markdown table and the finding's paragraph."""
    lines = [
        "| rate | box certificate | nominal sampled loop: largest live abs(z) (mode) "
        "| exp(-alpha ts) |",
        "|---|---|---|---|",
    ]
    for r in sorted(rows, key=lambda r: r["rate"]):
        box = "holds" if r["box_holds"] else f"fails, abs(z) = {r['box_z']:.3f}"
        lines.append(
            f"| {r['rate']:g} Hz | {box} | {r['nominal_z']:.3f} ({r['nominal_hz']:.2f} Hz) "
            f"| {r['bound']:.4f} |"
        )
    box_low = _lowest(rows, lambda r: r["box_holds"])
    nom_low = _lowest(rows, lambda r: r["nominal_z"] <= r["bound"])
    first_box_fail = max((r for r in rows if not r["box_holds"]), key=lambda r: r["rate"])
    # the point of the box that fails, as the certificate names it
    where = first_box_fail["box_why"].rsplit("(", 1)[-1].rstrip(")")
    below = [r for r in rows if r["rate"] < (box_low or math.inf)]
    meets = sorted(r["rate"] for r in below if r["nominal_z"] <= r["bound"])
    unstable = [r for r in sorted(rows, key=lambda r: r["rate"]) if r["nominal_z"] >= 1.0]
    finding = (
        f"the sampled-loop certificate `tune(..., hardware=...)` asks for (every pole at "
        f"|z| <= exp(-alpha ts), alpha = {DEFAULT_ALPHA:g} 1/s, over the uncertainty box) "
        f"holds for the paper's gains from {_hz(box_low)} up; it first fails at "
        f"{first_box_fail['rate']:g} Hz, |z| = {first_box_fail['box_z']:.3f} at a box corner "
        f"({where.replace('point ', '')}). The nominal car's sampled loop alone meets the "
        f"same bound from {_hz(nom_low)} up and also at "
        f"{', '.join(f'{f:g}' for f in meets if f < (nom_low or 0)) or 'no rate'} Hz below "
        "that; it is unstable at "
        + ", ".join(f"{r['rate']:g} Hz (|z| = {r['nominal_z']:.3f})" for r in unstable)
    )
    if study is not None:
        lows = {rd: lowest_holding(study, rd)[0] for rd in ROADS}
        finding += (
            "; the sample-rate study's nonlinear runs of the nominal car hold down to "
            + " and ".join(f"{_hz(lo)} on {rd}" for rd, lo in lows.items())
            + ", including rates whose linear loop is unstable (the boundary layer and the "
            "3 kN limit bound the oscillation; the study's criteria accept it)"
        )
    finding += (
        ". So a design tuned with a sample time is certified over the box of beliefs, "
        "spring, damper and tyre damping, not for the nominal car only: at "
        f"{first_box_fail['rate']:g} Hz the paper's gains are refused where the nominal car's "
        "loop is stable (`python benchmarks/sample_rate_certificate.py`)."
    )
    return "\n".join(lines), finding


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--write", action="store_true", help="paste the finding into docs/hardware.md")
    ap.add_argument("--study", action="store_true", help="also run the nonlinear study (minutes)")
    args = ap.parse_args(argv)
    rows = certificate_rows()
    study = run(ROOT) if args.study else None
    table, finding = report(rows, study)
    print(table)
    print()
    print(finding[0].upper() + finding[1:])
    if args.write:
        paste(
            ROOT / "docs" / "hardware.md",
            "sample_rate_certificate",
            "\n" + finding[0].upper() + finding[1:] + "\n\n" + table + "\n",
        )


if __name__ == "__main__":
    main()
