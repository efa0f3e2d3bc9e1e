"""Write the notebooks (without outputs) from the cell sources below.

Run ``python tools/make_notebooks.py`` after editing; the notebooks hold no model logic,
only calls into the package.
"""

from pathlib import Path

import nbformat as nbf

HERE = Path(__file__).resolve().parent.parent / "notebooks"

FAST = """import os

FAST = os.environ.get("SUSPENSION_CTRL_FAST") == "1"  # set by the test suite
T = 1.5 if FAST else 5.0"""

NB1 = [
    (
        "md",
        """# 01 - Reproducing the paper, section by section

*Modeling, Analysis and Control of Active Suspension System using Sliding Mode Control and
Disturbance Observer* - with its errata fixed. Every number below comes from
`suspension_ctrl`; this notebook only calls it.""",
    ),
    ("code", FAST),
    (
        "code",
        """import numpy as np

import suspension_ctrl as sc
from suspension_ctrl import metrics, plots, roads""",
    ),
    (
        "md",
        """## II-III. The quarter car, eqs. (1)-(12)

Parameters are SI. The default is the Lin & Kanellakopoulos car with a cubic spring, tyre
damping and a time-varying damper (see `help(sc.lin_kanellakopoulos)`).""",
    ),
    (
        "code",
        """p = sc.lin_kanellakopoulos()
print(p)
print(f"static spring deflection delta0 = {p.delta0:.4f} m, x_ur = {p.x_ur:.5f} m, x_sr = {p.x_sr:.4f} m")""",
    ),
    (
        "md",
        """**Erratum, eq. (12).** The paper writes `+(ms/mu)(f + g_r)`; Newton's (2) gives the opposite
sign. With the printed sign `x = 0` is not an equilibrium - the wheel would accelerate at
`2 ms g / mu`:""",
    ),
    (
        "code",
        """plant = sc.quarter_car(p)
print("x' at x = 0 (Newton):", plant.dynamics(0.0, np.zeros(4), np.zeros(3)))
print("x4' at x = 0 with the paper's sign:", 2 * p.ms * p.g / p.mu, "m/s^2")""",
    ),
    ("md", "The linearised plant at the static equilibrium, via python-control:"),
    (
        "code",
        """lin = sc.linearize(p)
print(lin.A)
print("poles [rad/s]:", np.round(lin.poles(), 2))""",
    ),
    (
        "md",
        """## IV. Sliding surface and control

`sigma = S x1 + x2` (13); `u = u_eq + u_n + u_s` (26) with the `1/g_m` factor on `u_s` that (28)
needs. The controller reads only `x1`, `x2` and knows only `g_m = 1/ms_nominal`.""",
    ),
    (
        "code",
        """print(sc.DEFAULT_VALUES)
loop = sc.smc_dob_loop(p)
print(loop)""",
    ),
    (
        "md",
        """## V. Disturbance observer

`ehat = dhat + p(sigma)` (29) and `dhat' = -p'(sigma)(S x2 + ehat + g_m u)` with the force
actually applied (the paper's (32) predates `u_s`). Then `ehat' = p' e_tilde` (33).""",
    ),
    (
        "code",
        """r_step = sc.simulate(loop, roads.step(duration=T), **({"rtol": 1e-4, "atol": 1e-7} if FAST else {}))
fig = plots.plot_observer(r_step, title="observer on the step road")""",
    ),
    (
        "code",
        """late = r_step.time >= 0.6 * T
et = r_step.outputs[r_step.output_labels.index("e_tilde")]
print(f"max |e_tilde| after the transient: {np.abs(et[late]).max():.2e} m/s^2")""",
    ),
    ("md", "## VI. Results: Figs. 2-7 and the metrics table"),
    (
        "code",
        """res = sc.studies.experiments.reproduce(None, T=T, fast=FAST)
res.table[["peak_x1", "wk_rms_body_acc", "peak_susp_travel", "peak_tyre_load_ratio", "peak_u"]]""",
    ),
    (
        "code",
        """for road in ("step", "two_bump"):
    plots.plot_responses({c: res.responses[(road, c)] for c in ("passive", "smc", "smc-dob")},
                         ["x1", "u"], road=True, title=road)""",
    ),
    (
        "code",
        """tb = res.table.loc["two_bump"]
print(f"peak |x1| cut on two bumps: {1 - tb.loc['smc-dob', 'peak_x1'] / tb.loc['passive', 'peak_x1']:.1%}")""",
    ),
    ("md", """## Robustness: the controller's nominal mass 20 % off"""),
    (
        "code",
        """for scale in (0.8, 1.0, 1.2):
    r = sc.simulate(sc.smc_dob_loop(p, belief=p.replace(ms=scale * p.ms)), roads.two_bump(duration=T),
                    **({"rtol": 1e-4, "atol": 1e-7} if FAST else {}))
    m = metrics.evaluate(r)
    print(f"nominal ms = {scale:.1f} x truth: peak |x1| = {m.peak_x1 * 1000:.2f} mm, peak |u| = {m.peak_u:.0f} N")""",
    ),
]


NB2 = [
    (
        "md",
        r"""# 02 - Tuning that cannot return an unstable car

The paper proves the inequality (37) and picks its gains by hand. This notebook keeps (37) as
the paper's theory, shows what happens when its bound is made the objective of a tuner (the
car's wheel starts to hop), and then tunes the gains the way a suspension engineer would:
for ride comfort on an ISO 8608 road, with the **whole** loop certified and every design
checked on the nonlinear car for 30 s.""",
    ),
    (
        "code",
        FAST
        + "\nT_LONG = 6.0 if FAST else 30.0   # the evidence below is for 30 s; CI runs it shorter",
    ),
    (
        "code",
        """import numpy as np

import suspension_ctrl as sc
from suspension_ctrl import bound37, certificates, design, engine, linear, plots, roads, tuning

P = sc.lin_kanellakopoulos()""",
    ),
    (
        "md",
        r"""## 1. (37): the paper's theory, and what it assumes

With $V = (\sigma^2 + \tilde e^2)/2$ and the corrected error dynamics
$\dot\sigma = -K\sigma - k_{st}\,\mathrm{sat}(\sigma/\phi) + \tilde e$,
$\dot{\tilde e} = -p'(\sigma)\tilde e + \dot e$, inequality (37) reads
$$\dot V \le -(K - \tfrac12)\sigma^2 - (p' - 1)\tilde e^2 + \tfrac12 \mu^2 \le -2cV + \tfrac12\mu^2,
\qquad c = \min(K - \tfrac12,\ \min p' - 1),$$
so $|\sigma|, |\tilde e| \le \mu/\sqrt{2c}$ and $|x_1| \le \mu/(S\sqrt{2c})$ **provided**
$|\dot e| \le \mu$ (Assumption 1). But $e$ contains the spring, damper and tyre forces, i.e. the
wheel's states: if the wheel oscillates, $\dot e$ grows and the bound says nothing.""",
    ),
    (
        "code",
        """d0 = design.default_design()
cert0 = bound37.certify(d0, dedt_max=30.0, params=P)
print("holds:", cert0.holds, "| conditions of (37):", cert0.conditions)
print("whole loop: worst pole Re =", round(cert0.loop.margin, 3), "1/s,", cert0.loop.mode)
cert0.table()   # the conditional bounds: (37), (37) with switching, LMI ellipsoid""",
    ),
    (
        "md",
        r"""## 2. Make (37) the objective, and the wheel hops

`tune_bound37` maximises $(S^2 c)^{1/3}$, the inverse of the (37) bound on $|x_1|$. Every gain
only lowers that bound, so the optimum sits at the bandwidth limits ($S = 20$, $K = 50$,
$p = 200\sigma$). Inside the boundary layer the SMC + DOB law is a linear PID on the body's
absolute position whose gains are the elementary symmetric polynomials of the body poles
$-S, -K_{eff}, -L$ ($K_{eff} = K + k_{st}/\phi$); a body loop that fast pushes on a wheel whose
hop frequency is $\sqrt{k_t/m_u} \approx 57$ rad/s, and destabilises it.""",
    ),
    (
        "code",
        """old = bound37.tune_bound37(82.0, u_max=3000.0)
print(old.design)
print("certificate holds:", old.certificate.holds)
for v in old.certificate.violations:
    print("  -", v)
ctrl = linear.equivalent_controller(old.design, P)
print("equivalent linear controller (inputs x1, x2 -> u):", ctrl.nstates, "state; body poles",
      linear.body_poles(old.design))""",
    ),
    (
        "md",
        r"""## 3. Tune for comfort, certify the whole loop

`tune` minimises the ISO 2631-1 $W_k$-weighted RMS body acceleration on ISO 8608 class C at
20 m/s. For a road of waviness 2 the road velocity is band-limited white noise, so the RMS of
the linear(ised) loop is an exact integral of its frequency response over the ISO band (no
simulation). Constraints: every pole of every loop in the uncertainty box (controller's mass
belief $\pm 20\%$, damper range, the cubic spring's secant over 0.1 m, tyre damping 0..70 N s/m)
at $\mathrm{Re} \le -0.5$ 1/s, proved by one quadratic Lyapunov function (an LMI); RMS travel
$\le$ 25 mm; RMS dynamic tyre load $\le 1/3$ of the static load; RMS force $\le u_{max}/3$; and
the nonlinear car verified for 30 s on four roads at every belief, without growth and inside
$u_{max}$.""",
    ),
    (
        "code",
        """res = tuning.tune(road_class="C", speed=20.0, u_max=3000.0)
print(res.design)
print(f"tuned in {res.wall_time:.2f} s; whole loop: worst pole Re = {res.loop.margin:.3f} 1/s ({res.loop.mode})")
res.verification.groupby("road")[["peak_u", "wk_rms_body_acc", "growth"]].max()""",
    ),
    (
        "code",
        """table = tuning.iso_comparison({"passive": None, "paper default": d0, "tuned": res.design},
                               params=P, T=30.0 if FAST else 120.0)
table   # spectral (linear) next to the batch engine (nonlinear car); SI units""",
    ),
    ("md", "## 4. Pole maps of the whole loop, every corner of the box"),
    (
        "code",
        """box = {name: certificates.loop_stability(d, params=P, bisect=False)
       for name, d in (("(37) optimum", old.design), ("paper default", d0), ("tuned", res.design))}
fig = plots.plot_poles(box, alpha=0.5, title="whole-loop poles at the 16 corners of the box")""",
    ),
    ("md", "## 5. 30 s on the nonlinear car (batch engine), force limited to 3 kN"),
    (
        "code",
        """designs = {"(37) optimum": old.design.replace(u_max=3000.0), "paper default": d0.replace(u_max=3000.0),
           "tuned": res.design}
rds = [roads.iso8608("C", 20.0, duration=T_LONG), roads.sine(0.01, 1.5, duration=T_LONG)]
tab = engine.design_table(list(designs.values()) * 2, road=[0, 0, 0, 1, 1, 1])
run = engine.simulate_batch(tab, rds, T=T_LONG, keep=["x1", "susp_travel", "tyre_force", "u"])
run.metrics[["peak_u", "wk_rms_body_acc", "status"]].set_axis([f"{n} on {r.label}" for r in rds for n in designs])""",
    ),
    (
        "code",
        """for j, r in enumerate(rds):
    resp = {n: run.response(3 * j + i, name=n) for i, n in enumerate(designs)}
    fig = plots.plot_responses(resp, ["x1", "susp_travel", "tyre_force", "u"], title=f"{T_LONG:g} s on {r.label}")""",
    ),
    (
        "md",
        r"""## 6. A bound driven by the road, not by $\mu$

For roads with $|z| \le z_{max}$ and $|\dot z| \le v_{max}$ the smallest invariant ellipsoid of the
whole loop (common to all corners of the box) bounds the peaks of $x_1$, travel, tyre force, $u$
and $\sigma$ - valid while $|\sigma| < \phi$ along the bound, which it checks.""",
    ),
    (
        "code",
        """road = roads.sine(0.002, 1.0, duration=T_LONG)
rb = certificates.road_bound(res.design, params=P, road=road)
r = sc.simulate(res.closed_loop(), road, T_LONG, rtol=1e-6, atol=1e-9)
for name, bound in rb.peaks.items():
    peak = np.abs(r.outputs[r.output_labels.index(name)]).max()
    print(f"{name:12s} bound {bound:10.4g}   simulated peak {peak:10.4g}   ratio {bound / peak:6.1f}")
print("valid:", rb.valid, rb.reasons)""",
    ),
    (
        "md",
        r"""## 7. Tuning for the car you have: the surface and the hardware

`tune(..., hardware=..., surface=...)` searches on the chosen surface's own linear loop (a
travel surface $\sigma = S(x_1 - x_3) + x_2$ reads the wheel too), certifies the **sampled**
loop in discrete time (every pole at $|z| \le e^{-\alpha t_s}$ over the box) and verifies the
nonlinear car with the actuator, the sample time and the sensors' noise and bias. Here: a
60 rad/s actuator, 100 Hz, noisy state sensors (`benchmarks/tune_surfaces.py` writes the
table of docs/tuning.md from the same call).""",
    ),
    (
        "code",
        """from suspension_ctrl.hardware import Hardware, Sampling, Sensors, first_order

HW = Hardware(first_order(60.0), Sampling(0.01),
              Sensors("states", noise={"x1": 1e-4, "x2": 1e-3, "x3": 1e-4, "x4": 1e-3},
                      bias={"x1": 1e-4}))
for fam in ("linear", "travel"):
    r = tuning.tune("C", 20.0, hardware=HW, surface=fam)
    d = r.design
    z = max(np.max(np.abs(p)) for p in r.loop.poles)
    print(f"{fam:7s} S = {d.surface.slope_at_zero:.3g}, K_eff = {d.K + d.kst / d.phi:.3g}, "
          f"L = {d.gain.l1:.3g} 1/s; Wk RMS {r.spectral['wk_rms_body_acc']:.3f} m/s^2; "
          f"max |z| {z:.4f} <= {np.exp(-r.loop.alpha * r.loop.ts):.4f}; "
          f"verified {bool(r.verification['ok'].all())}; {r.wall_time:.1f} s")""",
    ),
    (
        "md",
        r"""The certificate is over the box, not the nominal car: with the paper's gains, ideal
actuator and the true states, a box corner loses the body mode at 20 Hz while the nominal
car's sampled loop still decays there (`benchmarks/sample_rate_certificate.py`, in
docs/hardware.md).""",
    ),
    (
        "code",
        """d0_3k = d0.replace(u_max=3000.0)
for f in (16.0, 20.0, 25.0):
    hw = Hardware(sampling=Sampling(1.0 / f))
    box_cert = certificates.loop_stability(d0_3k, hardware=hw, bisect=False, common_lyapunov=False)
    loop = certificates.sampled_loop(d0_3k, hw)
    live = [i for i, k in enumerate(loop.state_labels)
            if k not in ("p_body", "v_body", "p_wheel", "v_wheel")]   # idle estimator filters
    rho = np.max(np.abs(np.linalg.eigvals(loop.A[np.ix_(live, live)])))
    print(f"{f:4g} Hz: box certificate {'holds' if box_cert.holds else 'fails'}; "
          f"nominal max |z| = {rho:.3f} (bound {np.exp(-0.5 / f):.4f})")""",
    ),
]


NB3 = [
    (
        "md",
        """# 03 - How the sliding surface shapes performance

The paper says its non-linear surface changes the damping and that the choice of surface
matters, without numbers. Here the batch engine (a compiled RK4 kernel over designs that
calls the same equations as the python-control blocks) runs a study: three surface
families, a range of slopes `S`, boundary layers `phi`, and a true sprung mass +-20 %
off the controller's belief, on a step, the paper's two bumps and an ISO 8608 class C road.""",
    ),
    ("code", FAST),
    (
        "code",
        """import suspension_ctrl as sc
from suspension_ctrl import plots, sweep
from suspension_ctrl.studies import surface""",
    ),
    ("md", "## The batch engine agrees with python-control"),
    (
        "code",
        """import numpy as np

from suspension_ctrl import design, engine, roads

d = design.default_design()
ref = sc.simulate(d.closed_loop(), roads.two_bump(duration=T), rtol=1e-10, atol=1e-13)
one = engine.simulate_batch(engine.design_table(d), roads.two_bump(duration=T), T=T, keep=["x1"])
x1 = np.asarray(ref.outputs[0])
print("max|dx1| / max|x1| =", np.abs(one.signals["x1"][0] - x1).max() / np.abs(x1).max())""",
    ),
    ("md", "## The study"),
    (
        "code",
        """if FAST:
    kw = dict(S_values=[2.0, 5.0, 10.0], phi_values=[0.02, 0.05, 0.1], ms_scales=[0.8, 1.0, 1.2], T=2.0)
else:
    kw = dict(T=5.0)  # 12 slopes x 5 boundary layers x 3 masses x 3 families x 3 roads
df = surface.surface_study(progress=False, **kw)
print(len(df), "simulations in", round(df.attrs["wall_time"], 1), "s")
df.head()""",
    ),
    (
        "code",
        """fig = plots.plot_metric_vs_S(df, "wk_rms_body_acc")
fig = plots.plot_metric_vs_S(df, "peak_susp_travel")""",
    ),
    (
        "code",
        """fig = plots.plot_heatmap(df, "wk_rms_body_acc", family="linear", road="two_bump")""",
    ),
    ("code", """fig = plots.plot_pareto(df, "two_bump")"""),
    ("md", "## Finding"),
    (
        "code",
        """from suspension_ctrl.report import study_findings
print(study_findings(df))""",
    ),
    (
        "md",
        """## Surfaces on any state, designed: which one reaches the LQ front?

The paper's surfaces `s(x1) + x2` weigh body states only. `compare.pareto_study` also runs
surfaces on the suspension travel `s(x1 - x3) + x2` (a travel sensor and the body velocity:
no absolute height), on the travel rate, and state surfaces `c1 x1 + x2 + c3 x3 + c4 x4`
designed by pole placement, as the LQ-optimal hyperplane of the LQ knobs (the registry's
`smc-lq`) and by a spectral search (`compare.search_front`). `compare.front_summary` puts
each family's front against the LQ front: Wk RMS at the same RMS tyre load (median over
the front), and the least Wk RMS each family reaches. Here four of the ten families; the
full study is `python benchmarks/fronts.py` (docs/fronts.md).""",
    ),
    (
        "code",
        """from suspension_ctrl.studies import compare

families = ["LQR", "SMC + DOB", "SMC travel, searched", "SMC state, LQ"]
fronts = compare.pareto_study(T=5.0 if FAST else 20.0, n=3 if FAST else 8, families=families)
summary = compare.front_summary(fronts, objectives=["rms_tyre_load_ratio"])
summary[["family", "road", "median", "points", "lowest_wk", "against_lowest_wk", "signals"]]""",
    ),
    ("code", """fig = plots.plot_fronts(fronts, "isoC20")"""),
    (
        "md",
        """The finding of the full study (20 s on ISO C at 20 m/s and on the two bumps, no force
limit, `benchmarks/fronts.py`; its numbers are in docs/fronts.md):

* the searched travel surface is the family nearest the LQ front, and it needs only the
  suspension travel and the body velocity. It meets issue 21's targets: a median Wk ratio
  at equal tyre load of at most 1.05 on ISO C and 1.10 on the two bumps, and a front that
  reaches within 10 % of LQ's least Wk;
* the swept paper and travel surfaces end where their grids of `K` and `L` end. Inside the
  boundary layer the law is `g u = -(kappa + (K + L) sigma + K L int sigma)`. With more
  gain the loop nears its ideal sliding motion, which isolates the body and leaves the
  wheel undamped: comfort is bought with tyre load;
* the LQ-optimal (Utkin-Young) hyperplane is the worst family. Its criterion is the return
  from an initial state on a level road, and on a road its large `c3` ties the body to
  the wheel.""",
    ),
    (
        "md",
        """A robustness Monte Carlo is the same call with a random space, e.g.
`sweep.sweep(sweep.random_space(500, seed=1, ms_scale=(0.8, 1.2), k1s_scale=(0.9, 1.1)), surface.study_roads())`;
`checkpoint="folder"` makes a long sweep resumable and `executor=Client(...).get_executor()`
runs it on dask.""",
    ),
]


NB5 = [
    (
        "md",
        r"""# 05 - Frequency response: transmissibility, and what amplitude does to it

A suspension engineer judges a design first by its **transmissibility**: how much of the road's
height $z$ reaches the body (acceleration, ISO 2631-1 $W_k$-weighted), the suspension travel and
the tyre force, from 0.5 to 30 Hz. Two resonances matter: the body (about 1.3 Hz) and the wheel
hop (about 9.5 Hz). For a linear loop the transmissibility is exact,
$H(j\omega) = C (j\omega I - A)^{-1} (B_z + j\omega B_{\dot z}) + D_z + j\omega D_{\dot z}$.
The SMC + DOB is linear only inside its boundary layer $|\sigma| < \phi$, so its response
depends on how large the road is: we measure it with road sines of several amplitudes.""",
    ),
    ("code", FAST + "\nN_FREQ = 12 if FAST else 120\nT_ISO = 15.0 if FAST else 120.0"),
    (
        "code",
        """import numpy as np

from suspension_ctrl import controllers, frequency, plots

w = 2 * np.pi * np.geomspace(0.5, 30.0, N_FREQ)
print("natural frequencies of the passive car [Hz]:", frequency.mode_frequencies())""",
    ),
    (
        "md",
        """## Every controller, linearised (registry defaults)

Skyhook pulls the body resonance down; groundhook damps the wheel hop and worsens the body; the
SMC + DOB holds the body's absolute position (almost no body motion below 2 Hz) but raises the
wheel-hop peak in travel and tyre force.""",
    ),
    (
        "code",
        """lin = {c.label: frequency.road_response(n, w).response() for n, c in controllers.REGISTRY.items()}
colors = {c.label: plots.controller_color(n) for n, c in controllers.REGISTRY.items()}
fig = plots.plot_road_response(lin, colors=colors, wk=True)""",
    ),
    (
        "md",
        """## SMC + DOB by road amplitude

Every frequency and amplitude runs in one batch of the batch engine (the same equations as the
python-control blocks); after settling, a least-squares fit over whole periods gives the first
harmonic, and the harmonics 2-5 give the distortion.""",
    ),
    (
        "code",
        """amps = [0.001, 0.005, 0.01, 0.05]
fam = frequency.road_response("smc-dob", w, amplitude=amps)
curves = {"linear": lin["SMC + DOB"], **{f"{a * 1e3:g} mm": r for a, r in fam.items()}}
fig = plots.plot_road_response(curves, wk=True, title="SMC + DOB by road amplitude")
ref = np.abs(lin["SMC + DOB"].frdata[1, 0])
for a, r in fam.items():
    dev = np.abs(r.frdata[1, 0]) / ref - 1
    j = int(np.argmax(np.abs(dev)))
    print(f"{a * 1e3:5g} mm: body acceleration {100 * dev[j]:+.1f} % at {w[j] / 2 / np.pi:.2f} Hz, "
          f"distortion up to {100 * fam.distortion[a].max():.1f} %")""",
    ),
    (
        "md",
        """## The spectral route to road RMS, and where it misleads

`frequency.iso8608_rms` integrates the linear loop's response over the ISO 8608 spectrum (no
simulation). Against the batch engine on long roads: exact for the linear loops, optimistic
about the SMC + DOB's force and tyre load on rough roads, where it leaves its boundary layer.""",
    ),
    ("code", """frequency.spectral_vs_time("smc-dob", ["A", "C", "E"], T=T_ISO).round(3)"""),
]


NB4 = [
    (
        "md",
        r"""# 04 - Real hardware: actuator bandwidth, sample rate, sensor noise

Every other notebook applies the demanded force at once, computes the control continuously
and measures every state. Here the loop gets hardware (`suspension_ctrl.hardware`):

* an **actuator**: a force lag $F = u_d/(1 + s/w)$, or the electro-hydraulic actuator of
  Alleyne & Hedrick (1995), load pressure $P_L$ and spool $x_v$:
  $\dot P_L = -\beta P_L - \alpha A(\dot x_s - \dot x_u) + \gamma x_v\sqrt{P_s - \mathrm{sgn}(x_v)P_L}$,
  $\dot x_v = (K_v v - x_v)/\tau$, $F = A P_L$, driven by a **force loop**
  $v = k_p(u_d - F) + k_i\int(u_d - F) + k_{vel}(\dot x_s - \dot x_u)$;
* a **digital controller** every $T_s$ seconds with a zero-order hold;
* **sensors** with noise: a car measures accelerations and travel, not the body's height, so
  $x_1, x_2$ come from a body accelerometer integrated through a high-pass
  $s^2/(s^2 + \sqrt2\,w s + w^2)$.

Every run is in the batch engine; both engines agree to 1e-6 of the peak (tests).""",
    ),
    (
        "code",
        """import os

from suspension_ctrl import hardware, plots, roads, simulate
from suspension_ctrl.studies.hardware import failure_points, hardware_study, limit_cycle
from suspension_ctrl.controllers import controller_loop

T = 5.0 if os.environ.get("SUSPENSION_CTRL_FAST") else 30.0""",
    ),
    (
        "md",
        """## One loop, three kinds of hardware

The same SMC + DOB on two bumps: ideal, a 60 rad/s lag, the hydraulic actuator (spool 3 ms).""",
    ),
    (
        "code",
        """hws = {"ideal": hardware.Hardware(),
       "first order 60 rad/s": hardware.Hardware(hardware.first_order(60.0)),
       "hydraulic": hardware.Hardware(hardware.hydraulic())}
resp = {k: simulate(controller_loop("smc-dob", hardware=h), roads.two_bump(), T=3.0,
                    engine="compiled") for k, h in hws.items()}
fig = plots.plot_responses(resp, ["x1", "susp_travel", "u"], title="SMC + DOB on three actuators")""",
    ),
    (
        "md",
        """## (a) Actuator bandwidth

Each controller with the same gains on ISO 8608 class C at 20 m/s. Crosses mark runs that
diverge, grow, chatter or ride the 3 kN limit.""",
    ),
    (
        "code",
        """bw = hardware_study("bandwidth", T=T)
fig = plots.plot_hardware_study(bw)
failure_points(bw)""",
    ),
    (
        "md",
        """## (b) Sample rate

SMC + DOB with the paper's gains has an observer of rate $L = 50$ 1/s. Discretised exactly
over the hold and fed the force that acts over the coming interval (`equations.smc_sample`),
it holds down to 12.5 Hz; at 10 Hz the loop rides the force limit (before the fix, the
forward-Euler observer fed the previous demand failed below 100 Hz: `benchmarks/sample_rate.py`).""",
    ),
    (
        "code",
        """sr = hardware_study("sample_rate", T=T)
fig = plots.plot_hardware_study(sr)
failure_points(sr)""",
    ),
    (
        "code",
        """fig = plots.plot_responses(limit_cycle(T=T), ["x1", "susp_travel", "u"],
                           title="SMC + DOB at 10 Hz: the limit cycle")""",
    ),
    (
        "md",
        """## (c) Sensor noise

At 1 kHz with accelerometers: skyhook and LQR barely notice; the SMC + DOB, which regulates
the estimated absolute height with integral action, lets its travel wander.""",
    ),
    (
        "code",
        """nz = hardware_study("noise", T=T)
fig = plots.plot_hardware_study(nz)
failure_points(nz)""",
    ),
]


NB0 = [
    (
        "md",
        r"""# 00 - Classroom: an active suspension you can play with

A quarter car: the body (sprung mass $m_s$) sits on a spring and a damper on the wheel
(unsprung mass $m_u$), which sits on the tyre (a stiff spring $k_t$) on the road $z(t)$. An
actuator between body and wheel pushes with a force $u$: up on the body, down on the wheel.

The paper's controller makes the body follow a **sliding surface**
$\sigma = S x_1 + x_2 = 0$ ($x_1$ the body's height, $x_2$ its velocity): on it the body returns
to rest like $x_1(t) = x_1(0)\,e^{-St}$. The force

$$u = -\frac{1}{g_m}\Big(S x_2 + K\sigma + \hat e + k_{st}\,\mathrm{sat}(\sigma/\phi)\Big)$$

pulls $\sigma$ to zero at rate $K$; $\hat e$ is the **disturbance observer's** estimate of
everything the controller does not model (spring, damper, tyre forces), which it learns at
rate $L$.

The sliders are the chosen controller's own parameters, as the package declares them (name,
unit, range, default): pick another controller and they change. For the SMC + DOB:
* **S** - how fast the body returns to its height (large: stiff, small: soft).
* **K** - how hard the controller pushes towards the surface.
* **kst, phi** - the switching term and its boundary layer; inside $|\sigma| < \phi$ it
  adds the gain $k_{st}/\phi$.
* **L** - how fast the observer learns the disturbance.
* **surface family** - a straight surface, or a tanh or cubic one (with their own
  coefficients).

**Skyhook** has one slider, **c_sky**: a damper between the body and the sky,
$u = -c_{sky} x_2$. **LQR** minimises
$\int w_a \ddot x_1^2 + w_t (x_1 - x_3)^2 + w_y x_3^2 + w_u u^2\,dt$: its sliders are those
weights (**q_acc, q_travel, q_tyre, r_force**), and every change designs it again with
`control.lqr`. For every controller:
* **ms belief** - the controller's idea of the body's mass, relative to the truth (LQR and
  H-infinity are designed on it; the SMC scales its force by it).
* **road, speed** - the road profile (the speed matters on the ISO road).

Things to try: raise **S** and **K** together and watch the wheel (tyre force) start to
ring near 9 Hz; compare skyhook and LQR at the same road; set **ms belief** to 0.8.""",
    ),
    (
        "code",
        """from suspension_ctrl.studies import classroom

# sliders in JupyterLab; one static figure in a plain or headless run
classroom.interactive()""",
    ),
    (
        "md",
        """Which sliders each controller gets, from its declared parameters (a log scale where
the range spans decades; a number box where the declaration gives no range, such as the
force limit `u_max = inf`):""",
    ),
    (
        "code",
        """import pandas as pd

pd.DataFrame([{"controller": name, "slider": c.label, "scale": c.kind, "from": c.lo,
               "to": c.hi, "default": c.value}
              for name in ("skyhook", "lqr", "smc-dob") for c in classroom.controls_for(name)])""",
    ),
    (
        "md",
        """Without widgets, call the same function the sliders call: the SMC + DOB on the
two bumps, skyhook and LQR on the same ISO road, then that LQR designed for a body 20 %
heavier than the real one:""",
    ),
    ("code", """fig = classroom.demo_figure("smc-dob", S=12.0, K=40.0, L=50.0, road="two_bump")"""),
    ("code", """fig = classroom.demo_figure("skyhook", c_sky=3000.0, road="iso8608 C")"""),
    ("code", """fig = classroom.demo_figure("lqr", q_travel=3e4, road="iso8608 C")"""),
    ("code", """fig = classroom.demo_figure("lqr", q_travel=3e4, road="iso8608 C", belief=1.2)"""),
]


NB6 = [
    (
        "md",
        r"""# 06 - Robust control: MathWorks' active-suspension H-infinity designs

MathWorks' *Robust Control of an Active Suspension* (Robust Control Toolbox): the 300/60 kg
quarter car, a hydraulic actuator $1/(1 + s/60)$, road weight 0.07, actuator weight
$0.8 (s + 50)/(s + 500)$ (on kN), noise weights 0.01 m and 0.5 m/s$^2$, and the targets
$W_{sd} = \beta / \mathrm{Handling}$, $W_{ab} = (1 - \beta) / \mathrm{Comfort}$ for comfort
($\beta = 0.01$), balanced (0.5) and handling (0.99). `robust.mathworks_example(beta)` designs
each with `robust.hinf_synthesis`, whose gamma is checked against its closed loop's norm.""",
    ),
    ("code", FAST),
    (
        "code",
        """import matplotlib.pyplot as plt
import numpy as np

import suspension_ctrl as sc
from suspension_ctrl import controllers, plots, roads, robust

designs = {f"beta = {b:g}": robust.mathworks_example(b) for b in (0.01, 0.5, 0.99)}
for k, d in designs.items():
    print(f"{k:12s} gamma {d.gamma:.4f}  closed-loop norm {d.closed_loop_norm:.4f}  "
          f"optimum above {d.gamma_lower:.4f}")""",
    ),
    (
        "md",
        """## The 5 cm bump, beside the passive car

The controller reads the suspension travel and the body acceleration and drives the actuator
demand `u`; `robust.suspension_loop` closes it around the car (no weights, no noise).""",
    ),
    (
        "code",
        """car = sc.matlab_robust_toolbox()
bump = roads.bump(0.05, duration=T)
resp = {"passive": sc.simulate(controllers.controller_loop("passive", params=car), bump, T)}
resp.update({k: sc.simulate(robust.suspension_loop(d), bump, T) for k, d in designs.items()})
fig = plots.plot_responses(resp, ["body_acc", "susp_travel", "tyre_force"], road=True,
                           title="5 cm bump")
for k, r in resp.items():
    a = r.outputs[r.output_labels.index("body_acc")]
    print(f"{k:12s} peak body acceleration {np.max(np.abs(a)):.2f} m/s^2")""",
    ),
    ("md", """## Gain from the road height to body acceleration and travel"""),
    (
        "code",
        """w = np.geomspace(1.0, 1e3, 300)
lin = sc.linearize(car)
loops = {"passive": lin[[lin.output_labels.index(o) for o in ("body_acc", "susp_travel")],
                        lin.input_labels.index("z")]}
loops.update({k: robust.suspension_loop(d) for k, d in designs.items()})
fig, axs = plt.subplots(1, 2, figsize=(10, 4), sharex=True)
for k, sys in loops.items():
    for ax, out in zip(axs, ("body_acc", "susp_travel")):
        i = list(sys.output_labels).index(out)
        j = list(sys.input_labels).index("z")
        ax.loglog(w, np.abs(sys(1j * w)[i, j]), label=k)
for ax, t in zip(axs, ("body acceleration / road [1/s^2]", "travel / road [1]")):
    ax.set_xlabel("frequency [rad/s]"); ax.set_title(t); ax.grid(True, which="both")
axs[0].legend()""",
    ),
]


def write(name, cells, out=None):
    """Write notebook ``name`` from ``cells`` into ``out`` (default: notebooks/), without
    outputs and with cell ids numbered in order, so the same cells give the same bytes."""
    out = HERE if out is None else Path(out)
    nb = nbf.v4.new_notebook()
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nb.cells = [
        nbf.v4.new_markdown_cell(src) if kind == "md" else nbf.v4.new_code_cell(src)
        for kind, src in cells
    ]
    for i, cell in enumerate(nb.cells):  # nbformat draws random ids: number them instead
        cell["id"] = f"cell-{i:03d}"
    out.mkdir(exist_ok=True)
    nbf.write(nb, out / name)


#: every notebook and its cells (the one list, also read by tests/test_notebooks.py)
NOTEBOOKS = {
    "00_classroom.ipynb": NB0,
    "01_paper_reproduction.ipynb": NB1,
    "02_certified_tuning.ipynb": NB2,
    "03_surface_study.ipynb": NB3,
    "04_hardware.ipynb": NB4,
    "05_frequency_response.ipynb": NB5,
    "06_robust.ipynb": NB6,
}


if __name__ == "__main__":
    for name, cells in NOTEBOOKS.items():
        write(name, cells)
