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


NB2 = [
    ("md", """# 02 - Certified tuning with cvxpy

The paper proves only the inequality (37) and picks gains by hand. Here we (1) turn (37) into
numbers, (2) compute a much tighter bound with an invariant-ellipsoid LMI, (3) choose the
gains by convex optimisation under a force limit, and (4) check all of it in simulation."""),
    ("code", FAST),
    ("code", """import numpy as np

import suspension_ctrl as sc
from suspension_ctrl import design, plots, roads, tuning"""),
    ("md", """## (37) as an ultimate bound

With `V = (sigma^2 + e_tilde^2)/2` and the corrected (34), (37) reads
`V' <= -(K - 1/2) sigma^2 - (p' - 1) e_tilde^2 + mu^2/2 <= -2 c V + mu^2/2`,
`c = min(K - 1/2, min p' - 1)`. So `V` ends below `mu^2/(4c)`: `|sigma|, |e_tilde| <= mu/sqrt(2c)`
and, on the linear surface, `|x1| <= mu/(S sqrt(2c))`. The switching term adds at least
`kst/max(phi, |sigma|)` to `K`; `certify` iterates that refinement to its fixed point."""),
    ("code", """d0 = design.default_design()
cert0 = tuning.certify(d0, mu=30.0)
print(cert0.conditions, cert0.violations)
cert0.table()"""),
    ("md", """## The LMI bound

The error dynamics `(x1, sigma, e_tilde)` are linear up to sector-bounded terms, driven by
`|de/dt| <= mu`. The smallest invariant ellipsoid (S-procedure, line search over its scalar)
bounds each coordinate; the (37) ball is one feasible ellipsoid, so the LMI bound is never
larger - here it is two to three orders of magnitude smaller."""),
    ("md", "## Estimate mu for a road, tune, re-estimate (the loop changes e)"),
    ("code", """road = roads.sine(0.01, 1.5, duration=T)
res = tuning.tune_for_road(None, road, T=T)
print("mu estimates [m/s^3]:", np.round(res.settings["mu_history"], 2), "tuned for", round(res.settings["mu"], 2))
print(res.design)
print(f"solve {res.solve_time * 1e3:.1f} ms, worst-case force over the box {res.force_bound:.0f} N")
res.certificate.table()"""),
    ("md", "## Verification in simulation"),
    ("code", """r = sc.simulate(res.closed_loop(), road)
fig = plots.plot_certificate(r, res.certificate, title="tuned loop against its bounds")
for name in ("sigma", "e_tilde", "x1"):
    peak = np.abs(r.outputs[r.output_labels.index(name)]).max()
    print(f"{name:8s} simulated peak {peak:.3g}  LMI {res.certificate.lmi[name]:.3g}  "
          f"(37) {res.certificate.bound37_switching[name]:.3g}")
print("peak |u| =", round(float(np.abs(r.outputs[r.output_labels.index('u')]).max())), "N")"""),
    ("code", """print("certified |x1| bound: default gains",
      tuning.certify(d0, res.settings["mu"], lmi=False).bound37_switching["x1"],
      "-> tuned", res.certificate.bound37_switching["x1"])"""),
]


NB3 = [
    ("md", """# 03 - How the sliding surface shapes performance

The paper says its non-linear surface changes the damping and that the choice of surface
matters, without numbers. Here the batch engine (a compiled RK4 kernel over designs that
calls the same equations as the python-control blocks) runs a study: three surface
families, a range of slopes `S`, boundary layers `phi`, and a true sprung mass +-20 %
off the controller's belief, on a step, the paper's two bumps and an ISO 8608 class C road."""),
    ("code", FAST),
    ("code", """import suspension_ctrl as sc
from suspension_ctrl import plots, sweep"""),
    ("md", "## The batch engine agrees with python-control"),
    ("code", """import numpy as np

from suspension_ctrl import batch, design, roads

d = design.default_design()
ref = sc.simulate(d.closed_loop(), roads.two_bump(duration=T), rtol=1e-10, atol=1e-13)
one = batch.simulate_batch(batch.design_table(d), roads.two_bump(duration=T), T=T, keep=["x1"])
x1 = np.asarray(ref.outputs[0])
print("max|dx1| / max|x1| =", np.abs(one.signals["x1"][0] - x1).max() / np.abs(x1).max())"""),
    ("md", "## The study"),
    ("code", """if FAST:
    kw = dict(S_values=[2.0, 5.0, 10.0], phi_values=[0.02, 0.05, 0.1], ms_scales=[0.8, 1.0, 1.2], T=2.0)
else:
    kw = dict(T=5.0)  # 12 slopes x 5 boundary layers x 3 masses x 3 families x 3 roads
df = sweep.surface_study(progress=False, **kw)
print(len(df), "simulations in", round(df.attrs["wall_time"], 1), "s")
df.head()"""),
    ("code", """fig = plots.plot_metric_vs_S(df, "wk_rms_body_acc")
fig = plots.plot_metric_vs_S(df, "peak_susp_travel")"""),
    ("code", """fig = plots.plot_heatmap(df, "wk_rms_body_acc", family="linear", road="two_bump")"""),
    ("code", """fig = plots.plot_pareto(df, "two_bump")"""),
    ("md", "## Finding"),
    ("code", """print(sweep.study_findings(df))"""),
    ("md", """A robustness Monte Carlo is the same call with a random space, e.g.
`sweep.sweep(sweep.random_space(500, seed=1, ms_scale=(0.8, 1.2), k1s_scale=(0.9, 1.1)), roads)`;
`checkpoint="folder"` makes a long sweep resumable and `executor=Client(...).get_executor()`
runs it on dask."""),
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
    write("02_certified_tuning.ipynb", NB2)
    write("03_surface_study.ipynb", NB3)
