"""Write the notebooks (without outputs) from the cell sources below.

Run ``python tools/make_notebooks.py`` after editing; the notebooks hold no model logic,
only calls into the package.
"""

from pathlib import Path

import nbformat as nbf

HERE = Path(__file__).resolve().parent.parent / "notebooks"

FAST = '''import os

FAST = os.environ.get("SUSPENSION_CTRL_FAST") == "1"  # set by the test suite
T = 1.5 if FAST else 5.0'''

NB1 = [
    ("md", """# 01 - Reproducing the paper, section by section

*Modeling, Analysis and Control of Active Suspension System using Sliding Mode Control and
Disturbance Observer* - with its errata fixed. Every number below comes from
`suspension_ctrl`; this notebook only calls it."""),
    ("code", FAST),
    ("code", """import numpy as np

import suspension_ctrl as sc
from suspension_ctrl import metrics, plots, roads"""),
    ("md", """## II-III. The quarter car, eqs. (1)-(12)

Parameters are SI. The default is the Lin & Kanellakopoulos car with a cubic spring, tyre
damping and a time-varying damper (see `help(sc.lin_kanellakopoulos)`)."""),
    ("code", """p = sc.lin_kanellakopoulos()
print(p)
print(f"static spring deflection delta0 = {p.delta0:.4f} m, x_ur = {p.x_ur:.5f} m, x_sr = {p.x_sr:.4f} m")"""),
    ("md", """**Erratum, eq. (12).** The paper writes `+(ms/mu)(f + g_r)`; Newton's (2) gives the opposite
sign. With the printed sign `x = 0` is not an equilibrium - the wheel would accelerate at
`2 ms g / mu`:"""),
    ("code", """plant = sc.quarter_car(p)
print("x' at x = 0 (Newton):", plant.dynamics(0.0, np.zeros(4), np.zeros(3)))
print("x4' at x = 0 with the paper's sign:", 2 * p.ms * p.g / p.mu, "m/s^2")"""),
    ("md", "The linearised plant at the static equilibrium, via python-control:"),
    ("code", """lin = sc.linearize(p)
print(lin.A)
print("poles [rad/s]:", np.round(lin.poles(), 2))"""),
    ("md", """## IV. Sliding surface and control

`sigma = S x1 + x2` (13); `u = u_eq + u_n + u_s` (26) with the `1/g_m` factor on `u_s` that (28)
needs. The controller reads only `x1`, `x2` and knows only `g_m = 1/ms_nominal`."""),
    ("code", """print(sc.DEFAULT_GAINS)
loop = sc.smc_dob_loop(p)
print(loop)"""),
    ("md", """## V. Disturbance observer

`ehat = dhat + p(sigma)` (29) and `dhat' = -p'(sigma)(S x2 + ehat + g_m u)` with the force
actually applied (the paper's (32) predates `u_s`). Then `ehat' = p' e_tilde` (33)."""),
    ("code", """r_step = sc.simulate(loop, roads.step(duration=T), **({"rtol": 1e-4, "atol": 1e-7} if FAST else {}))
fig = plots.plot_observer(r_step, title="observer on the step road")"""),
    ("code", """late = r_step.time >= 0.6 * T
et = r_step.outputs[r_step.output_labels.index("e_tilde")]
print(f"max |e_tilde| after the transient: {np.abs(et[late]).max():.2e} m/s^2")"""),
    ("md", "## VI. Results: Figs. 2-7 and the metrics table"),
    ("code", """res = sc.experiments.reproduce(None, T=T, fast=FAST)
res.table[["peak_x1", "wk_rms_body_acc", "peak_susp_travel", "peak_tyre_load_ratio", "peak_u"]]"""),
    ("code", """for road in ("step", "two_bump"):
    plots.plot_responses({c: res.responses[(road, c)] for c in ("passive", "smc", "smc-dob")},
                         ["x1", "u"], road=True, title=road)"""),
    ("code", """tb = res.table.loc["two_bump"]
print(f"peak |x1| cut on two bumps: {1 - tb.loc['smc-dob', 'peak_x1'] / tb.loc['passive', 'peak_x1']:.1%}")"""),
    ("md", """## Robustness: the controller's nominal mass 20 % off"""),
    ("code", """for scale in (0.8, 1.0, 1.2):
    r = sc.simulate(sc.smc_dob_loop(p, nominal=p.replace(ms=scale * p.ms)), roads.two_bump(duration=T),
                    **({"rtol": 1e-4, "atol": 1e-7} if FAST else {}))
    m = metrics.evaluate(r)
    print(f"nominal ms = {scale:.1f} x truth: peak |x1| = {m.peak_x1 * 1000:.2f} mm, peak |u| = {m.peak_u:.0f} N")"""),
]


def write(name, cells):
    nb = nbf.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}
    nb.cells = [nbf.v4.new_markdown_cell(src) if kind == "md" else nbf.v4.new_code_cell(src)
                for kind, src in cells]
    HERE.mkdir(exist_ok=True)
    nbf.write(nb, HERE / name)


if __name__ == "__main__":
    write("01_paper_reproduction.ipynb", NB1)
