"""The MR damper (Spencer, Dyke, Sain & Carlson 1997) and its clipped-optimal voltage law.

Independent references: the modified Bouc-Wen ODE written here again, in the source's own
units (cm, N, V), integrated by scipy's Radau; the voltage filter's closed form; the
clipped-optimal law's truth table by hand.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from suspension_ctrl import equations as eq
from suspension_ctrl._validation import ParameterError
from suspension_ctrl.hardware import (
    ACTUATORS,
    Hardware,
    Sampling,
    actuator_blocks,
    actuator_of,
    mr_damper,
    parse_actuator,
)

# Spencer et al. 1997, Table 1, in the paper's units (N, cm, s, V): written here again so
# that the SI conversion of hardware.MR_DAMPER_PARAMS is checked, not reused.
SOURCE_CM = {
    "c0a": 21.0,  # N s/cm
    "c0b": 3.50,  # N s/(cm V)
    "k0": 46.9,  # N/cm
    "c1a": 283.0,  # N s/cm
    "c1b": 2.95,  # N s/(cm V)
    "k1": 5.00,  # N/cm
    "x0": 14.3,  # cm
    "alpha_a": 140.0,  # N/cm
    "alpha_b": 695.0,  # N/(cm V)
    "gamma": 363.0,  # cm^-2
    "beta": 363.0,  # cm^-2
    "A": 301.0,
    "n": 2.0,
    "eta": 190.0,  # 1/s
}
X_CM = 1.5  # the source's test amplitude, cm


def _source_rhs(t, s, freq, volt_cmd):
    """The source's eqs. (9)-(14) in cm: states y (cm), z (cm), u (V)."""
    p = SOURCE_CM
    w = 2 * math.pi * freq
    x, xd = X_CM * math.sin(w * t), X_CM * w * math.cos(w * t)
    y, z, u = s
    alpha = p["alpha_a"] + p["alpha_b"] * u
    c0 = p["c0a"] + p["c0b"] * u
    c1 = p["c1a"] + p["c1b"] * u
    yd = (alpha * z + c0 * xd + p["k0"] * (x - y)) / (c0 + c1)
    v = xd - yd
    zd = -p["gamma"] * abs(v) * z * abs(z) ** (p["n"] - 1) - p["beta"] * v * abs(z) ** p["n"]
    zd += p["A"] * v
    return [yd, zd, -p["eta"] * (u - volt_cmd)]


def _source_force(t, s, freq):
    p = SOURCE_CM
    w = 2 * math.pi * freq
    x = X_CM * math.sin(w * t)
    yd = _source_rhs(t, s, freq, 0.0)[0]
    c1 = p["c1a"] + p["c1b"] * s[2]
    return c1 * yd + p["k1"] * (x - p["x0"])  # N


def _block_cycle(freq, volt, t, actuator=None, X0=None):
    """The toolbox's block (its update and output functions) driven by x = 1.5 cm
    sin(2 pi f t): damper force F (N, the source's sign) and the states at ``t``.

    scipy's LSODA on the block's own rhs with the displacement given exactly (python-control's
    input_output_response would interpolate a sampled input linearly between samples)."""
    act = actuator or mr_damper(mr_mode=1.0, mr_v_max=volt)
    (blk,) = actuator_blocks(act)
    w = 2 * math.pi * freq
    X = X_CM / 100.0

    def u(tt):  # u_demand, susp_travel, x2, x4
        return np.array([0.0, X * math.sin(w * tt), X * w * math.cos(w * tt), 0.0])

    sol = solve_ivp(
        lambda tt, x: blk.updfcn(tt, x, u(tt), blk.params),
        (0.0, float(t[-1])),
        [0.0, 0.0, volt] if X0 is None else X0,
        method="LSODA",
        rtol=1e-8,
        atol=1e-11,
        dense_output=True,
    )
    assert sol.success
    S = sol.sol(t)
    F = np.array([-blk.outfcn(tt, S[:, k], u(tt), blk.params)[0] for k, tt in enumerate(t)])
    return F, S


def test_block_matches_an_independent_bouc_wen_integration():
    # 2.5 Hz at 2.25 V, one cycle from rest: the stiffest case of the source's test.
    # Two integrations at rtol 1e-8: they agree to ~1e-8 of the peak force
    t = np.linspace(0.0, 0.4, 801)
    F, _ = _block_cycle(2.5, 2.25, t)
    ref = solve_ivp(
        _source_rhs,
        (0.0, 0.4),
        [0.0, 0.0, 2.25],
        args=(2.5, 2.25),
        method="LSODA",
        rtol=1e-8,
        atol=1e-11,
        dense_output=True,
    )
    assert ref.success
    Fr = np.array([_source_force(tt, ref.sol(tt), 2.5) for tt in t])
    assert np.max(np.abs(F - Fr)) <= 1e-6 * np.max(np.abs(Fr))  # both solvers' rtol: 1e-8


def test_voltage_filter_settles_at_rate_eta():
    # u' = -eta (u - v) from u = 0 under a constant command: u = v (1 - exp(-eta t)),
    # whatever the mechanics do (rtol 1e-8 on 2.25 V: 1e-6 V is ample)
    t = np.linspace(0.0, 0.05, 201)
    _, X = _block_cycle(2.5, 2.25, t, X0=[0.0, 0.0, 0.0])
    exact = 2.25 * (1.0 - np.exp(-190.0 * t))
    assert np.max(np.abs(X[2] - exact)) <= 1e-6
    # five time constants 1/eta = 5.3 ms: within 1 % of the command
    assert abs(X[2][np.searchsorted(t, 5 / 190.0)] - 2.25) <= 0.01 * 2.25


@pytest.mark.parametrize("freq", [1.0, 2.5])
def test_loops_dissipate_and_grow_with_voltage(freq):
    # passivity: over a steady cycle the damper dissipates, the loop's area  ∮ F dx > 0,
    # at every voltage, and more at a higher voltage (the yield force alpha z rises)
    t = np.linspace(0.0, 2.0 / freq, 2001)
    last = t >= 1.0 / freq - 1e-12
    w = 2 * math.pi * freq
    x = X_CM / 100 * np.sin(w * t[last])
    energies = []
    for v in (0.0, 0.75, 1.5, 2.25):
        F, _ = _block_cycle(freq, v, t)
        energies.append(np.trapezoid(F[last], x))
    assert all(e > 0 for e in energies)
    assert np.all(np.diff(energies) > 0)


def test_peak_forces_of_the_source_test():
    # the source's identification test (2.5 Hz, 1.5 cm, constant voltages): the model's peak
    # forces rise with the voltage in near-equal steps (alpha, c0, c1 are affine in u) to
    # about 1.5 kN at 2.25 V (the source's Fig. 7 scale, ~1.5 kN); tolerance 15 %: the
    # figure is read by eye. The 0 V loop's yield is alpha_a z_s = 140 N/cm x 0.644 cm
    # = 90 N above its viscous part: its peak stays below a third of 2.25 V's.
    t = np.linspace(0.0, 0.8, 1601)
    last = t >= 0.4 - 1e-12
    peaks = []
    for v in (0.0, 0.75, 1.5, 2.25):
        F, _ = _block_cycle(2.5, v, t)
        peaks.append(0.5 * (F[last].max() - F[last].min()))  # half the range: no x0 offset
    assert abs(peaks[-1] - 1500.0) <= 0.15 * 1500.0
    steps = np.diff(peaks)
    assert np.all(steps > 0) and (steps.max() - steps.min()) <= 0.05 * steps.mean()
    assert peaks[0] < peaks[-1] / 2.5


def test_scale_multiplies_the_force_exactly():
    t = np.linspace(0.0, 0.2, 201)
    F1, _ = _block_cycle(2.5, 1.5, t)
    F2, _ = _block_cycle(2.5, 1.5, t, actuator=mr_damper(scale=2.0, mr_mode=1.0, mr_v_max=1.5))
    assert np.allclose(F2, 2.0 * F1, rtol=1e-6, atol=1e-6 * np.abs(F1).max())


def test_clipped_optimal_law_truth_table():
    # v = V_max H((f_c - f) f): on where the damper's force must grow towards the demand
    v = eq.clipped_optimal_voltage
    assert v(500.0, 200.0, 2.25) == 2.25  # same sign, demand larger: on
    assert v(100.0, 200.0, 2.25) == 0.0  # same sign, demand smaller: off
    assert v(-500.0, 200.0, 2.25) == 0.0  # opposite sign: off (it cannot push)
    assert v(-500.0, -200.0, 2.25) == 2.25
    assert v(500.0, 0.0, 2.25) == 0.0  # H(0) = 0


def test_mr_damper_step_uses_the_clipped_command():
    # at rest with x = 0 the accumulator gives F = -k1 x0 (the damper pushes out: u = +71.5
    # N on the body); a larger upward demand turns the voltage on, a downward one off
    a = mr_damper()
    mr = tuple(a.values[k] for k in ACTUATORS["mr-damper"].params)
    u, _, _, du = eq.mr_damper_step(0.0, 0.0, 0.0, 0.0, 0.0, 1000.0, mr)
    assert math.isclose(u, 500.0 * 0.143)
    assert math.isclose(du, 190.0 * 2.25)
    assert eq.mr_damper_step(0.0, 0.0, 0.0, 0.0, 0.0, -1000.0, mr)[3] == 0.0


def test_declarations_are_the_source_in_si():
    p = ACTUATORS["mr-damper"].params
    si = {"c0a": 100, "c0b": 100, "k0": 100, "c1a": 100, "c1b": 100, "k1": 100, "x0": 0.01}
    si.update(alpha_a=100, alpha_b=100, gamma=1e4, beta=1e4, A=1, n=1, eta=1)
    for k, f in si.items():
        assert math.isclose(p[f"mr_{k}"].default, SOURCE_CM[k] * f), k


# Two public copies of Table 1, independent of this project (docs/mr_damper.md,
# "Provenance"): MATLAB scripts of the public code index that set the model's parameters in
# the source's cm/V units, as they write them. A: the script that plots the loops at 0-3 V
# (1.5 cm, 3 pi rad/s; index file 46089594667); B: a script of a base-isolated mass on the
# damper (m_s = 98.3 kg). Their names are theirs.
PUBLIC_COPY_A = dict(c0a=21, c0b=3.5, k0=46.9, c1a=283, c1b=2.95, k1=5, x0=14.3, alph_a=140)
PUBLIC_COPY_A.update(alph_b=695, gam=363, bta=363, A=301, n=2, eta=190)
PUBLIC_COPY_B = dict(x0=14.3, c_1a=283, c_1b=2.95, k1=5, c_0a=21, c_0b=3.5, alpha_a=140)
PUBLIC_COPY_B.update(alpha_b=695, k0=46.9, gamma1=363, n=2, beta1=363, A=301, eta1=190)
_NAMES_A = {"alph_a": "alpha_a", "alph_b": "alpha_b", "gam": "gamma", "bta": "beta"}
_NAMES_B = {"c_0a": "c0a", "c_0b": "c0b", "c_1a": "c1a", "c_1b": "c1b", "gamma1": "gamma"}
_NAMES_B.update(beta1="beta", eta1="eta")


@pytest.mark.parametrize("copy, names", [(PUBLIC_COPY_A, _NAMES_A), (PUBLIC_COPY_B, _NAMES_B)])
def test_table_1_agrees_with_public_copies(copy, names):
    # every one of the 14 values, exactly as printed (3 significant digits)
    theirs = {names.get(k, k): float(v) for k, v in copy.items()}
    assert theirs == SOURCE_CM


def test_actuator_round_trip_and_parse():
    a = parse_actuator("mr-damper:mr_v_max=1.5,mr_mode=1")
    assert a.values["mr_v_max"] == 1.5 and a.label == "MR damper (constant 1.5 V)"
    act, u_max = actuator_of(actuator_blocks(a, u_max=2000.0))
    assert act == a and u_max == 2000.0
    assert Hardware(a).columns()["act_kind"] == float(eq.ACT_MR)


def test_refusals():
    with pytest.raises(ParameterError, match="mr_gamma \\+ mr_beta > 0"):
        mr_damper(mr_gamma=-4e6)
    with pytest.raises(ParameterError, match="mr_mode must be 0"):
        mr_damper(mr_mode=0.5)
    with pytest.raises(ParameterError, match="scale"):
        mr_damper(scale=0.0)
    with pytest.raises(ParameterError, match="mr_eta"):
        mr_damper(mr_eta=0.0)


def test_compiled_engine_refuses_sampled_mr():
    from suspension_ctrl.controllers import controller_loop
    from suspension_ctrl.roads import two_bump
    from suspension_ctrl.simulate import simulate

    loop = controller_loop("skyhook", hardware=Hardware(mr_damper(), sampling=Sampling(1e-3)))
    with pytest.raises(
        ParameterError,
        match="actuator mr-damper with continuous control only; received a sample time of",
    ):
        simulate(loop, two_bump(), 0.1, engine="compiled")


@pytest.mark.slow  # compiled engine (hardware path, h = 3.2 us) and python-control (LSODA)
@pytest.mark.parametrize("volt", [2.25, 0.0])
def test_both_engines_agree(volt):
    # the first 5 cm bump of two_bump (at 0.5 s), the damper at a constant voltage (passive
    # on, passive off): the compiled RK4 against python-control's LSODA at rtol 1e-9, within
    # 1e-6 of the peak body height (the engines' contract). The clipped-optimal command is
    # bang-bang: python-control's adaptive solvers crawl through its switching (LSODA ran
    # over 15 min for this second), so the law is checked by its own tests above
    from suspension_ctrl.controllers import controller_loop
    from suspension_ctrl.roads import two_bump
    from suspension_ctrl.simulate import simulate

    loop = controller_loop("passive", hardware=Hardware(mr_damper(mr_mode=1.0, mr_v_max=volt)))
    rc = simulate(loop, two_bump(), 1.0, engine="compiled")
    rp = simulate(
        loop, two_bump(), 1.0, engine="python-control", method="LSODA", rtol=1e-9, atol=1e-12
    )
    assert rc.params["engine"] == "compiled"
    x1c, x1p = (np.asarray(r.outputs[r.output_labels.index("x1")]) for r in (rc, rp))
    assert np.max(np.abs(x1c - x1p)) <= 1e-6 * np.max(np.abs(x1p))
    # the damper dissipates over the run: the work the car does on it is positive
    # (u (x2 - x4) < 0 on balance: the springs k0, k1 and the hysteresis store little)
    u = np.asarray(rp.outputs[rp.output_labels.index("u")])
    v = np.asarray(rp.outputs[rp.output_labels.index("x2")]) - np.asarray(
        rp.outputs[rp.output_labels.index("x4")]
    )
    assert np.trapezoid(u * v, rp.time) < 0.0
