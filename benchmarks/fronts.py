"""Which sliding surface reaches the LQ front? Every surface family's trade-off front.

``studies.compare.pareto_study`` at full size (``n = 8`` points per axis, 20 s on ISO 8608
class C at 20 m/s and on the two bumps, no force limit for anyone): LQR weightings,
sky/ground hybrids and SMC + DOB on the paper's surfaces, on the travel and the travel
rate (swept), and on state surfaces by pole placement, as the LQ-optimal hyperplane of the
LQ knobs (the ``smc-lq`` entry) and by a spectral search (``compare.search_front``); then
``compare.front_summary``: each family's Wk RMS against the LQ front's at equal RMS tyre
load and at equal RMS travel, the least Wk RMS each family reaches, and the signals each
family's law measures (issue 21's fronts must-show).

Usage::

    python benchmarks/fronts.py                  # print the table and the finding
    python benchmarks/fronts.py --write          # also write docs/fronts.md, the fronts
                                                 # figures and the finding between the
                                                 # fronts markers of README.md and
                                                 # docs/studies.md
    python benchmarks/fronts.py --out DIR        # the figures into DIR (make_figures)
    python benchmarks/fronts.py --n 3 --T 5      # a small, quick version (not written)

About 3-4 minutes on 2 cores once the batch kernels are compiled (the searches and the
LQ hyperplanes are most of it).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import scipy.optimize

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _markers import paste  # noqa: E402

from suspension_ctrl.controllers import resolve_controller  # noqa: E402
from suspension_ctrl.frequency import band_rms, road_velocity_psd  # noqa: E402
from suspension_ctrl.hardware import variable_damper  # noqa: E402
from suspension_ctrl.linear import LOOP_OUTPUTS, loop_family  # noqa: E402
from suspension_ctrl.params import lin_kanellakopoulos  # noqa: E402
from suspension_ctrl.plots import plot_fronts, save_figure  # noqa: E402
from suspension_ctrl.roads import ISO8608_BAND  # noqa: E402
from suspension_ctrl.studies.compare import (  # noqa: E402
    FRONT_FAMILIES,
    FRONT_OBJECTIVES,
    front_summary,
    pareto_study,
    search_front,
    semi_active_front,
)

ROOT = Path(__file__).resolve().parents[1]
FIGURES = ROOT / "docs" / "_static" / "figures"
#: the issue's targets: median Wk ratio at equal RMS tyre load, and the lowest Wk reached
TARGETS = {"isoC20": 1.05, "two_bump": 1.10, "lowest": 1.10}
_ROAD = {"isoC20": "ISO C 20 m/s", "two_bump": "two bumps"}
#: mean positive actuator power budgets of the comfort-against-power table, W
POWER_BUDGETS = (25.0, 50.0, 100.0, 200.0, 500.0)
#: the semi-active dampers the LQR and sky/ground designs run clipped on: the default lag
#: and the 5 ms one with which clipped skyhook beats passive (docs/semiactive.md)
SEMI_DAMPERS = {"15 ms": variable_damper(), "5 ms": variable_damper(tau_c=0.005)}


def semi_active_designs(n: int, T: float) -> pd.DataFrame:
    """The LQR and sky/ground designs clipped on each of :data:`SEMI_DAMPERS`, on ISO C,
    with ``mean_positive_power`` set to the damper's own (``damper_power``: 0 W, it only
    dissipates) so that the power table and finding read them on the same axis, and the
    family names saying the damper."""
    parts = []
    for lag, act in SEMI_DAMPERS.items():
        f = semi_active_front(T=T, n=n, actuator=act)
        f["family_name"] = f["family_name"].str.replace("semi-active", f"clipped, {lag}")
        parts.append(f)
    semi = pd.concat(parts, ignore_index=True)
    semi["mean_positive_power_u"] = semi["mean_positive_power"]  # the metric, of u v
    semi["mean_positive_power"] = semi["damper_power"]  # the device's own power, W
    return semi


def power_table(df, road: str = "isoC20", budgets=POWER_BUDGETS) -> str:
    """Comfort against mean power: for each family on ``road``, the least Wk RMS of its
    designs whose mean positive mechanical power ``u (x2 - x4)`` is within each budget, its
    front's points, the power of its least-Wk design, and the least power at which it is
    within 10 % of its own least Wk (Markdown)."""
    ok = df[(df["road"] == road) & (df["status"] == "ok")]
    head = (
        "| family | front points | "
        + " | ".join(f"least Wk at <= {b:g} W" for b in budgets)
        + " | least Wk (its power, W) | least power within 1.1x of the least Wk, W |\n|"
        + "---|" * (len(budgets) + 4)
        + "\n"
    )
    lines = []
    for fam in dict.fromkeys(ok["family_name"]):
        f = ok[ok["family_name"] == fam]
        cells = []
        for b in budgets:
            w = f.loc[f["mean_positive_power"] <= b, "wk_rms_body_acc"]
            cells.append(f"{w.min():.3f}" if len(w) else "-")
        low = f.loc[f["wk_rms_body_acc"].idxmin()]
        near = f.loc[f["wk_rms_body_acc"] <= 1.1 * low["wk_rms_body_acc"], "mean_positive_power"]
        lines.append(
            f"| {fam} | {int(f[FRONT_OBJECTIVES['mean_positive_power']].sum())} | "
            + " | ".join(cells)
            + f" | {low['wk_rms_body_acc']:.3f} ({low['mean_positive_power']:.0f}) | "
            f"{near.min():.0f} |"
        )
    return head + "\n".join(lines) + "\n"


#: What the table above shows about why (the numbers are the run's; the reasons are read
#: from them and from the loop's structure, docs/studies.md "The trade-off fronts").
WHY = """
Why the fronts end where they do:

- Inside its boundary layer (``kst = 0`` here) the SMC + DOB is a linear law,
  ``g u = -(kappa + (K + L) sigma + K L int sigma)``: a state feedback on the surface
  with integral action on ``sigma``. The more ``K`` and ``L``, the nearer the loop to
  the ideal sliding motion. For the paper's surface that motion isolates the body
  completely (Wk RMS 0 on a linear road) and leaves the wheel on its tyre alone, undamped,
  so the tyre load grows. The swept grids stop at ``K = 60`` and ``L = 50 1/s`` (and
  ``S = 0.5 1/s``), and so do their fronts: their least-Wk designs sit on that edge of
  the grid (table above). The searched families may take ``K`` up to 1000 and ``L`` up
  to 300 1/s: their least-Wk designs on the travel and the paper's surface have
  ``K + L``, the law's gain on ``sigma``, of several hundred 1/s, and their fronts run on
  towards that ideal, to a lower Wk than the LQ grid's least. The ends of the swept
  fronts are the grid's, not the surfaces'.
- The state surface contains the travel surface (``c3 = -c1``, ``c4 = 0``), so the
  searched state family's weaker front than the searched travel family's is the local
  search's (five coefficients, a few hundred evaluations per bound), not the family's
  limit.
- The LQ-optimal hyperplane of the LQ knobs (Utkin & Young, ``smc-lq``) minimises the
  cost of the level-road return from an initial state, not the response to a road. Its
  ``c3`` (tens of 1/s) ties the body velocity to the wheel height on the surface, so every
  wheel motion the road excites goes to the body. The knobs then cannot trade comfort
  against road holding the way they do for LQR.
- The LQ front is a grid of 72 weightings (``r_force`` x ``q_travel`` x ``q_tyre``), not
  the best linear state feedback for these metrics: LQR minimises the unweighted body
  acceleration on a level-road model, and the fronts measure ISO 2631 Wk RMS over 20 s on
  the nonlinear car. A family whose front lies below it (ratio < 1) beats that grid, not
  state feedback in general. The SMC + DOB is also not a static state feedback: the
  observer adds a state.
"""


POWER_HEAD = """
## Comfort against mean power

What each family's comfort costs the actuator on ISO C at 20 m/s: the mean of the positive
part of the mechanical power ``u (x2 - x4)`` (W; `metrics` `mean_positive_power`, the
power an actuator that cannot recover energy draws; an ideal actuator here, so no supply
losses), over the same 20 s runs. Each budget's cell is the least Wk RMS (m/s^2) of the
family's designs within it; the figure draws every design and each family's Pareto front
of Wk RMS against mean power (`pareto_study`'s ``front_power``):

![comfort against mean power on ISO C](_static/figures/fronts_power_isoC20.png)

"""


def power_finding(df, road: str = "isoC20", budgets=POWER_BUDGETS) -> str:
    """Which family is most comfortable within each mean-power budget on ``road``, and
    where the least Wk RMS of all lies (words from the numbers)."""
    ok = df[(df["road"] == road) & (df["status"] == "ok")]
    parts = []
    for b in budgets:
        f = ok[ok["mean_positive_power"] <= b]
        if len(f):
            r = f.loc[f["wk_rms_body_acc"].idxmin()]
            parts.append(f"<= {b:g} W: {r['family_name']} ({r['wk_rms_body_acc']:.3f})")
    r = ok.loc[ok["wk_rms_body_acc"].idxmin()]
    return (
        "\nThe most comfortable family within each budget (least Wk RMS, m/s^2): "
        + "; ".join(parts)
        + f". The least Wk RMS of all designs, {r['wk_rms_body_acc']:.3f} m/s^2 "
        f"({r['family_name']}), costs {r['mean_positive_power']:.0f} W. A budget buys "
        "comfort as far as the family's front reaches: the figure's fronts are the designs "
        "no other design of the family beats on both Wk RMS and mean power.\n"
    )


def semi_note(semi, seconds: float) -> str:
    """The clipped designs' dissipation check, cost and best design per damper (Markdown)."""
    ok = semi[semi["status"] == "ok"]
    best = ok.loc[ok["wk_rms_body_acc"].idxmin()]
    knobs = ", ".join(
        f"{k}={best[k]:.3g}"
        for k in ("c", "alpha", "q_travel", "q_tyre", "r_force")
        if k in best and not (isinstance(best[k], float) and math.isnan(best[k]))
    )
    return (
        f"\nThe clipped rows: {len(ok)} of {len(semi)} runs ok "
        f"({seconds:.0f} s); the worst ``max(F v) / max |F v|`` of any of them is "
        f"{float(ok['dissipation'].max()):.3g} (<= 0: the damper dissipates at every "
        f"sample), their mean positive ``F v`` at most {float(ok['damper_power'].max()):.3g} "
        f"W. The most comfortable clipped design is {best['family_name']} ({knobs}): Wk RMS "
        f"{best['wk_rms_body_acc']:.3f} m/s^2, RMS tyre load "
        f"{best['rms_tyre_load_ratio']:.3f}, RMS travel {1e3 * best['rms_susp_travel']:.1f} "
        f"mm. Its ``mean_positive_power`` metric, the power of the loop's ``u = F + cs v`` (what "
        f"an actuator beside the passive damper would spend to give the damper's force), is "
        f"{best['mean_positive_power_u']:.0f} W.\n"
    )


def _f(v: float, fmt: str = ".3f") -> str:
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, fmt)


def searched_state_feedback(targets: list[float]) -> list[tuple[float, float, float]]:
    """For each RMS tyre-load bound, the least spectral Wk RMS on ISO C at 20 m/s of a
    static state feedback ``u = -k x``, searched as ``search_front`` searches the SMC:
    from the best of the LQR grid's gains (``lqr`` over the fronts' weights), Nelder-Mead
    on the same penalised cost. Returns ``(bound, LQR grid's Wk, searched Wk)``: how far
    the LQ grid is from the best linear state feedback on the fronts' own metric."""
    p = lin_kanellakopoulos()
    fam = loop_family(p, nominal_only=True)
    Ap, Bu, Bw, Cp, Du, Dw = (x[0] for x in (fam.Ap, fam.Bu, fam.Bw, fam.Cp, fam.Du, fam.Dw))
    rows = [LOOP_OUTPUTS.index(k) for k in ("body_acc", "susp_travel", "tyre_force")]
    psd = road_velocity_psd("C", 20.0)
    band = (ISO8608_BAND[0] * 20.0, ISO8608_BAND[1] * 20.0)
    static = (p.ms + p.mu) * p.g

    def judge(k: np.ndarray) -> np.ndarray:
        k = np.atleast_2d(k)
        A = Ap[None] - Bu[None] @ k[:, None, :]
        C = (Cp[None] - Du[None] @ k[:, None, :])[:, rows]
        out = np.full((len(k), 3), np.inf)
        ok = np.max(np.linalg.eigvals(A).real, axis=-1) <= -0.5
        if ok.any():
            m = int(ok.sum())
            r = band_rms(
                A[ok],
                np.broadcast_to(Bw, (m, 4, 2)),
                C[ok],
                np.broadcast_to(Dw[rows], (m, 3, 2)),
                psd,
                *band,
                weighted=np.array([True, False, False]),
                n_points=401,
            )
            out[ok] = np.c_[r[:, 0], r[:, 1], r[:, 2] / static]
        return out

    grid = [
        -resolve_controller("lqr", values={"q_travel": a, "q_tyre": b, "r_force": r}).law.D.ravel()
        for a in (0.0, 1e3, 1e4, 1e5)
        for b in (0.0, 4e3, 4e4, 4e5)
        for r in np.geomspace(1e-8, 1e-4, 9)
    ]
    K0 = np.array(grid)
    R0 = judge(K0)
    found = []
    for t in targets:
        feas = np.flatnonzero(R0[:, 2] <= t)
        if not feas.size:
            continue
        k0, w0 = K0[feas[np.argmin(R0[feas, 0])]], float(R0[feas, 0].min())
        step = np.maximum(np.abs(k0), 50.0)

        def cost(
            z: np.ndarray, k0: np.ndarray = k0, w0: float = w0, t: float = t, step=step
        ) -> float:
            r = judge(k0 + z * step)[0]
            return math.inf if not np.isfinite(r[0]) else r[0] / w0 + 100 * max(0, r[2] / t - 1)

        res = scipy.optimize.minimize(
            cost,
            np.zeros(4),
            method="Nelder-Mead",
            options={"maxfev": 1500, "initial_simplex": np.vstack([np.zeros(4), 0.2 * np.eye(4)])},
        )
        r = judge(k0 + res.x * step)[0]
        best = float(r[0]) if np.isfinite(r[0]) and r[2] <= t * (1 + 1e-9) and r[0] < w0 else w0
        found.append((float(t), w0, best))
    return found


def report(n: int = 8, T: float = 20.0, out: Path | None = None) -> tuple[str, str, dict]:
    """The page, the README finding and the numbers, from one run of the study."""
    t0 = time.perf_counter()
    df = pareto_study(T=T, n=n, progress=False)
    seconds = time.perf_counter() - t0
    t1 = time.perf_counter()
    semi = semi_active_designs(n, T)
    semi_seconds = time.perf_counter() - t1
    s = front_summary(df)
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        for road in ("isoC20", "two_bump"):
            save_figure(plot_fronts(df, road), out / f"fronts_{road}.png")
        power = {"mean_positive_power": FRONT_OBJECTIVES["mean_positive_power"]}
        fig = plot_fronts(
            df, "isoC20", objectives=power, title="comfort against mean power on ISO C at 20 m/s"
        )
        ax = fig.axes[0]
        ax.set_xscale("symlog", linthresh=10.0)  # 10 W .. kW: decades past 10 W
        front = df[(df["road"] == "isoC20") & df[power["mean_positive_power"]]]
        ax.set_xlim(0.0, 1.5 * float(front["mean_positive_power"].max()))
        # the view of the fronts' comfortable end; far-off ones (passive-like) above it
        ax.set_ylim(0.0, 1.3 * float(front["wk_rms_body_acc"].quantile(0.75)))
        # the clipped designs at their 0 W (on the axis: drawn unclipped, those in the
        # view), and each family's least Wk across the figure
        top = ax.get_ylim()[1]
        style = {"LQR": "black", "sky/ground": "darkred"}
        for fam, f in semi[semi["status"] == "ok"].groupby("family_name", sort=False):
            color = style[fam.split(",")[0]]
            ls = "--" if "15 ms" in fam else ":"
            shown = f[f["wk_rms_body_acc"] <= top]
            ax.scatter(
                shown["mean_positive_power"],
                shown["wk_rms_body_acc"],
                marker="D" if "15 ms" in fam else "s",
                s=14,
                facecolors="none",
                edgecolors=color,
                clip_on=False,
                zorder=3,
            )
            low = float(f["wk_rms_body_acc"].min())
            ax.axhline(low, ls=ls, lw=1.2, color=color, label=f"{fam}: least {low:.3f} at 0 W")
        ax.legend(fontsize=7, ncol=2, loc="lower left")  # the empty corner: cheap, weak
        save_figure(fig, out / "fronts_power_isoC20.png")
    tyre = s[s["objective"] == "rms_tyre_load_ratio"].set_index(["family", "road"])
    trav = s[s["objective"] == "rms_susp_travel"].set_index(["family", "road"])
    fams = [f for f in dict.fromkeys(s["family"])]
    designs = df[df["road"] == "isoC20"].groupby("family_name").size()
    head = (
        "| family | designs | signals | ISO C: tyre load, median (min .. max) | ISO C: travel "
        "| two bumps: tyre load | two bumps: travel | lowest Wk on ISO C (LQ: "
        f"{tyre['against_lowest_wk'].iloc[0]:.3f}) |\n|" + "---|" * 8 + "\n"
    )

    def cell(tab, fam: str, road: str) -> str:
        r = tab.loc[(fam, road)]
        if not r["points"]:
            return "no common range"
        return f"{r['median']:.3f} ({r['min']:.3f} .. {r['max']:.3f}; {r['points']} pts)"

    body = ""
    for fam in fams:
        low = tyre.loc[(fam, "isoC20"), "lowest_wk"]
        ref = tyre.loc[(fam, "isoC20"), "against_lowest_wk"]
        body += (
            f"| {fam} | {designs.get(fam, 0)} | {tyre.loc[(fam, 'isoC20'), 'signals']} | "
            f"{cell(tyre, fam, 'isoC20')} | {cell(trav, fam, 'isoC20')} | "
            f"{cell(tyre, fam, 'two_bump')} | {cell(trav, fam, 'two_bump')} | "
            f"{low:.3f} ({low / ref:.2f}x) |\n"
        )
    # the best new family: the least worst of its two medians at equal tyre load
    new = [f for f in fams if f not in ("sky/ground", "SMC + DOB")]

    def score(f: str) -> float:
        a, b = tyre.loc[(f, "isoC20"), "median"], tyre.loc[(f, "two_bump"), "median"]
        if math.isnan(a) or math.isnan(b):
            return math.inf
        return max(a / TARGETS["isoC20"], b / TARGETS["two_bump"])

    best = min(new, key=score)
    iso, bump = tyre.loc[(best, "isoC20")], tyre.loc[(best, "two_bump")]
    paper_iso, paper_bump = tyre.loc[("SMC + DOB", "isoC20")], tyre.loc[("SMC + DOB", "two_bump")]
    low_ratio = iso["lowest_wk"] / iso["against_lowest_wk"]
    met = {
        "isoC20": iso["median"] <= TARGETS["isoC20"],
        "two_bump": bump["median"] <= TARGETS["two_bump"],
        "lowest": low_ratio <= TARGETS["lowest"],
    }
    nums = {
        "best": best,
        "iso_median": float(iso["median"]),
        "bump_median": float(bump["median"]),
        "lowest": float(iso["lowest_wk"]),
        "lq_lowest": float(iso["against_lowest_wk"]),
        "low_ratio": float(low_ratio),
        "met": met,
        "seconds": seconds,
        "designs": int(len(df) // 2),
    }
    finding = (
        f"over {nums['designs']} designs of {len(fams) + 1} families ({T:g} s on ISO C at "
        f"20 m/s and on the two bumps; no force limit), the best new surface family, "
        f"**{best}** (signals {iso['signals']}), needs {iso['median']:.3f}x the LQ "
        f"front's Wk RMS at equal RMS tyre load on ISO C and {bump['median']:.3f}x on the "
        f"two bumps (median; the paper's surfaces: {paper_iso['median']:.3f}x and "
        f"{paper_bump['median']:.3f}x), and its ISO C front reaches Wk "
        f"{iso['lowest_wk']:.3f} m/s^2 against LQ's {iso['against_lowest_wk']:.3f} "
        f"({low_ratio:.2f}x; the paper's surfaces {paper_iso['lowest_wk']:.3f}). The "
        f"LQ-optimal (Utkin-Young) hyperplane of the LQ knobs is the worst family: its "
        f"criterion is the level-road return from an initial state, and on a road it "
        f"ties the body to the wheel ([fronts](docs/fronts.md), `benchmarks/fronts.py`)."
    )
    page_finding = finding.replace("](docs/fronts.md)", "](fronts.md)")
    verdict = "\n".join(
        f"- {what}: {'met' if met[k] else 'NOT met'}"
        for k, what in (
            ("isoC20", f"median Wk ratio at equal tyre load on ISO C <= {TARGETS['isoC20']}"),
            (
                "two_bump",
                f"median Wk ratio at equal tyre load on two bumps <= {TARGETS['two_bump']}",
            ),
            ("lowest", "the ISO C front reaches within 10 % of the LQ front's lowest Wk"),
        )
    )
    # why the fronts end where they do: the gains of each family's least-Wk design on ISO C
    iso_ok = df[(df["road"] == "isoC20") & (df["status"] == "ok")]
    why_rows = []
    for fam in ["LQR", *fams]:
        f = iso_ok[iso_ok["family_name"] == fam]
        if not len(f):
            continue
        r = f.loc[f["wk_rms_body_acc"].idxmin()]
        knobs = [
            f"{k}={r[k]:.3g}"
            for k in (
                "S",
                "c1",
                "c3",
                "c4",
                "K",
                "L",
                "q_travel",
                "q_tyre",
                "r_force",
                "c",
                "alpha",
            )
            if k in r and not (isinstance(r[k], float) and math.isnan(r[k]))
        ]
        why_rows.append(
            f"| {fam} | {r['wk_rms_body_acc']:.3f} | {r['rms_tyre_load_ratio']:.3f} | "
            f"{1e3 * r['rms_susp_travel']:.1f} | {r['rms_u']:.0f} | "
            f"{r['mean_positive_power']:.0f} | {', '.join(knobs)} |"
        )
    why = (
        "| family | least Wk on ISO C | its RMS tyre load | RMS travel, mm | RMS force, N "
        "| mean positive power, W | its values |\n|---|---|---|---|---|---|---|\n"
        + "\n".join(why_rows)
        + "\n"
    )
    how = "\n".join(f"- **{k}**: {v['how']}" for k, v in FRONT_FAMILIES.items())
    # how fair is the LQ grid? the best family's searched designs against a searched
    # static state feedback, on the spectral objective both searches use
    structure = {"SMC travel, searched": "travel", "SMC + DOB, searched": "linear"}.get(
        best, "state"
    )
    if best in ("SMC travel, searched", "SMC + DOB, searched", "SMC state, searched"):
        bounds = list(np.geomspace(0.22, 1.0, max(2, n)))
        smc = search_front(tyre_targets=bounds, structure=structure, n_random=500 * n)
        lq = {t: (g, b) for t, g, b in searched_state_feedback(bounds)}
        fair_rows = []
        ratios = []
        for _, r in smc.iterrows():
            if r["tyre_target"] not in lq:
                continue
            g, b = lq[r["tyre_target"]]
            ratios.append(r["wk_rms_body_acc"] / b)
            fair_rows.append(
                f"| {r['tyre_target']:.3f} | {g:.3f} | {b:.3f} | {r['wk_rms_body_acc']:.3f} | "
                f"{r['wk_rms_body_acc'] / g:.3f} | {r['wk_rms_body_acc'] / b:.3f} |"
            )
        nums["fair_median"] = float(np.median(ratios)) if ratios else math.nan
        fair = (
            f"\n## How fair is the LQ front?\n\nThe searched families are designed on the "
            f"fronts' own metric (spectral Wk RMS on ISO C under a tyre-load bound); the LQ "
            f"front is a grid of weightings. On that spectral metric (linear loops, no "
            f"simulation), {best}'s designs against the LQR grid's best and against a static "
            f"state feedback ``u = -k x`` searched the same way from the grid's gains "
            f"(`searched_state_feedback` in this script):\n\n| RMS tyre-load bound | LQR "
            f"grid Wk | searched state feedback Wk | {best} Wk | ratio to the grid | ratio to "
            f"the searched |\n|---|---|---|---|---|---|\n" + "\n".join(fair_rows) + "\n\n"
            f"Against the searched state feedback the median ratio is "
            f"{nums['fair_median']:.3f} (the issue's targets are judged against the LQ front "
            f"of the grid, above). Where a ratio is large the SMC's local search stopped "
            f"short of the high-tyre-load end: a local minimum of a non-convex cost, not a "
            f"proven limit of the family.\n"
        )
    else:
        fair = ""
    page_equilibrium = _equilibrium()
    page = (
        "# The trade-off fronts of every surface family\n\n"
        f"Written by `python benchmarks/fronts.py --write` (`studies.compare.pareto_study(n={n}, "
        f"T={T:g})` and `front_summary`; {seconds:.0f} s). Each cell: the family's Wk RMS "
        "over the LQ front's at the same RMS tyre load (or RMS travel), over the family's "
        "front points inside the LQ front's range: median (min .. max; points). The last "
        "column: the least Wk RMS the family reaches on ISO C, and its ratio to LQ's "
        "least. Same roads, metrics, plant and (no) force limit for every family.\n\n"
        + head
        + body
        + "\n"
        + page_finding[0].upper()
        + page_finding[1:]
        + "\n\nIssue 21's targets for the best new family:\n\n"
        + verdict
        + "\n\n## Where each front ends\n\n"
        + "The least-Wk design of each family on ISO C, and what it pays for it:\n\n"
        + why
        + WHY
        + POWER_HEAD
        + power_table(pd.concat([df, semi], ignore_index=True))
        + semi_note(semi, semi_seconds)
        + power_finding(pd.concat([df, semi], ignore_index=True))
        + page_equilibrium
        + fair
        + "\n## The families\n\n"
        + how
        + "\n"
    )
    return page, finding, nums


def _equilibrium() -> str:
    """Where the ``smc-lq`` registry default holds the body on a constant road height."""
    import control as ct

    from suspension_ctrl.controllers import REGISTRY
    from suspension_ctrl.linear import linear_loop
    from suspension_ctrl.surfaces import TravelSurface

    p = lin_kanellakopoulos()
    rows = []
    paper = REGISTRY["smc-dob"].design({}, p)
    designs = {
        "`smc-lq` (defaults)": REGISTRY["smc-lq"].design({}, p),
        "`smc-dob` (defaults, the paper's surface)": paper,
        "`smc-dob`, `TravelSurface(5)`": paper.replace(surface=TravelSurface(5.0)),
    }
    for name, design in designs.items():
        c = design.surface
        c1, c3 = (
            (c.c1, c.c3) if hasattr(c, "c3") else (c.slope_at_zero, c.code.m3 * c.slope_at_zero)
        )
        sys_ = linear_loop(design, p)
        dc = float(np.real(ct.dcgain(sys_[sys_.output_labels.index("x1"), 0])))
        rows.append(f"| {name} | {c1:.3g} | {c3 + 0.0:.3g} | {-c3 / c1 + 0.0:.3g} | {dc:.3g} |")
    return (
        "\n## The LQ hyperplane on a constant road\n\nAt rest on a road of constant height "
        "``z`` the observer's integral action drives ``sigma`` to 0 with ``x3 = z``, so a "
        "surface ``c1 x1 + x2 + c3 x3 + c4 x4`` holds the body at ``x1 = -(c3/c1) z``: the "
        "road's height reaches the body with the gain ``-c3/c1`` (1 for a surface on the "
        "travel, ``c3 = -c1``; 0 for the paper's, which holds the body at 0). The linear "
        "loop's DC gain from ``z`` to ``x1`` (python-control, `linear.linear_loop`) checks "
        "it:\n\n| design | c1, 1/s | c3, 1/s | -c3/c1 | DC gain z -> x1 |\n"
        "|---|---|---|---|---|\n" + "\n".join(rows) + "\n\nThe Utkin-Young hyperplane "
        "weighs the wheel's absolute height as a tyre deflection of a level road, so it "
        "lifts the body by that gain on every slow road input: on the 5 cm step the body "
        "settles far above the road, and on ISO C the road's long waves reach the body "
        "amplified. A surface a road can carry has ``c3 = -c1`` (the travel families).\n"
    )


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--write", action="store_true", help="write docs/fronts.md, figures, README")
    ap.add_argument("--out", type=Path, help="write the two fronts figures into this folder")
    ap.add_argument("--n", type=int, default=8, help="points per axis (8: the documented run)")
    ap.add_argument("--T", type=float, default=20.0, help="horizon, s (20: the documented run)")
    args = ap.parse_args(argv)
    if args.write and (args.n != 8 or args.T != 20.0):
        raise SystemExit("--write writes the documented run only (n = 8, T = 20 s).")
    out = FIGURES if args.write else args.out
    page, finding, nums = report(args.n, args.T, out)
    print(page)
    if args.write:
        (ROOT / "docs" / "fronts.md").write_text(page)
        paste(ROOT / "README.md", "fronts", finding)
        paste(ROOT / "docs" / "studies.md", "fronts", finding.replace("](docs/", "]("))


if __name__ == "__main__":
    main()
