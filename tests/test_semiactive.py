"""The semi-active variable damper and clipped control (issue 22, item 2), in both engines."""

import numpy as np
import pandas as pd
import pytest
from reference import HARDWARE_REFERENCE

import suspension_ctrl as sc
from suspension_ctrl import ParameterError, roads
from suspension_ctrl import equations as eq
from suspension_ctrl.controllers import controller_loop
from suspension_ctrl.engine import controller_table, design_table, simulate_batch
from suspension_ctrl.hardware import Hardware, actuator_blocks, parse_actuator, variable_damper

C_MIN, C_MAX = 300.0, 4000.0


# ---- clipped control against its definition, checked independently ----------------------
@pytest.mark.parametrize(
    "u_d,v,want",
    [
        (-200.0, 0.1, 2000.0),  # dissipative, inside the range: -u_d/v
        (-1000.0, 0.1, C_MAX),  # dissipative, past c_max: clipped
        (-10.0, 0.1, C_MIN),  # dissipative, below c_min: clipped
        (200.0, 0.1, C_MIN),  # the demand pushes with the motion: c_min
        (200.0, -0.1, 2000.0),  # dissipative the other way
        (-200.0, 0.0, C_MIN),  # no motion: c_min
        (-200.0, 5e-5, C_MIN),  # within the deadband (1e-4 m/s)
    ],
)
def test_clipped_damping_cases(u_d, v, want):
    assert eq.clipped_damping(u_d, v, C_MIN, C_MAX, 1e-4) == pytest.approx(want, rel=1e-15)


def test_clipped_force_is_the_nearest_force_the_damper_can_give():
    # brute force over the damper's forces -c v, c on a fine grid of [c_min, c_max]: the
    # nearest to the demand is within one grid step of the clipped force (seeded)
    rng = np.random.default_rng(7)
    cgrid = np.linspace(C_MIN, C_MAX, 200001)
    for u_d, v in zip(rng.normal(0, 800, 300), rng.normal(0, 0.3, 300), strict=True):
        forces = -cgrid * v
        best = forces[np.argmin(np.abs(forces - u_d))]
        step = (cgrid[1] - cgrid[0]) * abs(v)
        assert abs(eq.clipped_force(u_d, v, C_MIN, C_MAX) - best) <= step + 1e-12
        assert eq.clipped_force(u_d, v, C_MIN, C_MAX) * v <= 0.0


def test_damper_force_is_dissipative_and_replaces_the_passive_damper():
    # u = F + cs v with F = -c v clipped to u_max: F v <= 0 even where the clip binds
    for c, v, u_max in [(2000.0, 0.3, np.inf), (4000.0, -2.0, 3000.0), (300.0, 1e-3, 1.0)]:
        u = eq.damper_force(c, v, u_max, 1000.0)
        F = u - 1000.0 * v
        assert F * v <= 0.0
        assert abs(F) == pytest.approx(min(c * abs(v), u_max), rel=1e-12)


# ---- declarations and errors ------------------------------------------------------------
def test_variable_damper_declaration_and_parse():
    a = parse_actuator("variable-damper:c_min=200,c_max=3500,tau_c=0.01")
    assert a == variable_damper(200.0, 3500.0, tau_c=0.01)
    assert Hardware(variable_damper()).columns()["act_kind"] == 3.0


def test_variable_damper_errors():
    with pytest.raises(ParameterError, match="c_min must be <= c_max; received c_min = 5000"):
        variable_damper(5000.0, 4000.0)
    with pytest.raises(ParameterError, match=r"c_min must be <= c_max \(row 0\)"):
        tab = design_table(hardware=Hardware(variable_damper()))
        tab["c_min"] = 5000.0
        simulate_batch(tab, roads.step(), T=0.01)
    with pytest.raises(ParameterError, match="pass its cs"):
        actuator_blocks(variable_damper())
    with pytest.raises(ParameterError, match="tau_c must be > 0"):
        variable_damper(tau_c=0.0)


# ---- the whole loop on ISO 8608 C: dissipative, within the range, the textbook ordering ---
def _iso_run(rows, T=30.0):
    road = roads.iso8608("C", 20.0, duration=T, seed=0)
    tab = pd.concat(rows, ignore_index=True)
    return simulate_batch(tab, [road], T=T, keep=["u", "x2", "x4"])


@pytest.mark.slow  # 30 s of ISO C for five loops (and the damper lanes' compile, once)
def test_clipped_controllers_dissipate_stay_in_range_and_order_as_the_textbook():
    cs_of = sc.lin_kanellakopoulos().cs  # the preset's cs(t), a DamperVariation
    sa = Hardware(variable_damper(tau_c=0.005))
    rows = [
        controller_table("passive", road=0),
        controller_table("skyhook", road=0),
        controller_table("skyhook", road=0, hardware=sa),
        controller_table("smc-dob", road=0, hardware=sa),
        controller_table("lqr", road=0, hardware=sa),
    ]
    r = _iso_run(rows)
    assert r.metrics["status"].tolist() == ["ok"] * 5
    wk = r.metrics["wk_rms_body_acc"].to_numpy()
    # active skyhook < clipped skyhook < passive (Karnopp 1974; Savaresi et al. 2010)
    assert wk[1] < wk[2] < wk[0], wk
    cs = cs_of(r.time) if callable(cs_of) else cs_of
    for k in (2, 3, 4):
        v = r.signals["x2"][k] - r.signals["x4"][k]
        F = r.signals["u"][k] - cs * v  # the damper's own force (it replaces cs v)
        # dissipative at every sample: F v = -c v^2 <= 0; 1e-9 of the largest |F v| is
        # the rounding of u - cs v (u carries cs v, some 1e3 N at 1 m/s)
        assert np.max(F * v) <= 1e-9 * np.max(np.abs(F * v))
        # c = -F/v stays in [c_min, c_max] (where v is well away from 0: 1e-6 of c is
        # rounding of F = u - cs v over v)
        moving = np.abs(v) > 1e-3
        c = -F[moving] / v[moving]
        assert c.min() >= C_MIN * (1 - 1e-6) and c.max() <= C_MAX * (1 + 1e-6)


@pytest.mark.slow  # the 15 ms damper's measured finding (docs/semiactive.md)
def test_a_slow_damper_loses_the_ordering():
    # with tau_c = 15 ms (the default) clipped skyhook is worse than passive in Wk RMS on
    # this car: the lag puts damping where the sign of the travel rate has already turned
    rows = [
        controller_table("passive", road=0),
        controller_table("skyhook", road=0, hardware=Hardware(variable_damper())),
    ]
    wk = _iso_run(rows).metrics["wk_rms_body_acc"].to_numpy()
    assert wk[1] > wk[0]


# ---- both engines -----------------------------------------------------------------------
def _peak_err(a, b, name="x1"):
    xa = a.outputs[a.output_labels.index(name)]
    xb = b.outputs[b.output_labels.index(name)]
    return float(np.max(np.abs(xa - xb)) / np.max(np.abs(xa)))


@pytest.mark.slow  # python-control at rtol 1e-10 over 0.5 s of a step, three loops
@pytest.mark.parametrize("name", ["skyhook", "smc-dob", "hinf"])
def test_engines_agree_on_the_variable_damper(name):
    # the 1e-6 of peak x1: the clipped command jumps between c_max and c_min where
    # the travel rate turns and bends sharply beside it (-u_d/v meets the clip); the
    # compiled engine redoes such steps in substeps halved where it does (engine.kernels
    # DAMPER_KINK). Measured here: 7.0e-8 (skyhook), 4.6e-7 (SMC + DOB), 2.3e-7
    # (H-infinity, a dynamic law: the one-design path); 2.1e-4 and 9.6e-4 without it (the
    # 5 cm step at 0.5 s, T = 1 s). The step rises at 0.05 s here so that the reference
    # integrates only the response
    loop = controller_loop(name, hardware=Hardware(variable_damper()))
    road = roads.step(t0=0.05)
    a = sc.simulate(loop, road, T=0.55, **HARDWARE_REFERENCE)
    b = sc.simulate(loop, road, T=0.55, engine="compiled")
    assert b.params["engine"] == "compiled"
    assert _peak_err(a, b) <= 1e-6
