"""Sliding surfaces on any state: ``sigma = s(x1 + m3 x3) + x2 + c4 x4``.

Against independent results: ``sigma'`` by finite differences along Newton's quarter car
written here by hand; the equivalent linear law against a gain built by hand and against
``control.linearize`` of the nonlinear blocks; both engines against each other.
"""

import numpy as np
import pandas as pd
import pytest
from reference import REFERENCE

import suspension_ctrl as sc
from suspension_ctrl import engine, roads
from suspension_ctrl._validation import ParameterError
from suspension_ctrl.controllers import controller, controller_loop
from suspension_ctrl.design import SMCDesign
from suspension_ctrl.engine import table
from suspension_ctrl.hardware import Hardware, Sampling, first_order, hydraulic
from suspension_ctrl.linear import equivalent_controller, linear_loop
from suspension_ctrl.surfaces import (
    SURFACE_FAMILIES,
    CubicTravelRateSurface,
    CubicTravelSurface,
    LinearSurface,
    StateSurface,
    TanhTravelRateSurface,
    TanhTravelSurface,
    TravelRateSurface,
    TravelSurface,
    surface_from_code,
    surface_from_values,
)
from suspension_ctrl.sweep import sweep

NEW = [
    TravelSurface(6.0),
    TanhTravelSurface(4.0, 12.0, 0.01),
    CubicTravelSurface(4.0, 1e4),
    TravelRateSurface(6.0),
    StateSurface(5.0, -3.0, 0.05),
    TanhTravelRateSurface(4.0, 12.0, 0.01),
    CubicTravelRateSurface(4.0, 1e4),
]


def _newton(x, u, z, zdot, p):
    """Quarter car from Newton's laws, written here (not equations.plant_rhs): body and
    wheel masses, the cubic spring on the travel from its static deflection, the damper,
    the tyre spring and damper, gravity."""
    x1, x2, x3, x4 = x
    travel = x1 - x3 + p.delta0
    cs = p.damper.c0  # the damper at its mean (any value: sigma' is read at one instant)
    f_spring = p.k1s * travel + p.k2s * travel**3 + cs * (x2 - x4)  # pulls the body down
    f_tyre = p.kt * (x3 + p.x_ur - z) + p.ct * (x4 - zdot)
    body = (u - f_spring) / p.ms - p.g
    wheel = (f_spring - f_tyre - u) / p.mu - p.g
    return np.array([x2, body, x4, wheel]), f_spring, f_tyre


@pytest.mark.parametrize("surface", [LinearSurface(5.0), *NEW], ids=lambda s: s.family)
def test_sigma_rate_splits_into_kappa_g_u_and_e(surface):
    # sigma' by central differences along the true dynamics equals kappa + g u + e, with
    # kappa and g as the code computes them and e the rest, derived by hand:
    # e = (-Fs)/ms - grav + c4 (Fs - Ft)/mu - c4 grav  (Fs spring+damper, Ft tyre)
    p = sc.lin_kanellakopoulos()
    rng = np.random.default_rng(21)
    g_code = surface.input_gain(p.ms, p.mu)
    assert g_code == pytest.approx(1 / p.ms - surface.c4 / p.mu, rel=1e-15)
    for _ in range(20):
        x = rng.normal(scale=[0.02, 0.2, 0.01, 0.5])
        u, z, zdot = rng.normal(scale=[800.0, 0.02, 0.3])
        f, fs, ft = _newton(x, u, z, zdot, p)
        h = 1e-6  # central difference: error ~ h^2 |sigma'''| / 6, far below the tolerance
        rate = (surface.sigma(*(x + h * f)) - surface.sigma(*(x - h * f))) / (2 * h)
        e = -fs / p.ms - p.g + surface.c4 * ((fs - ft) / p.mu - p.g)
        split = surface.kappa(*x) + g_code * u + e
        assert rate == pytest.approx(split, rel=1e-6, abs=1e-6)


def test_named_surfaces_are_the_state_surface_by_hand():
    x = (0.011, -0.13, 0.004, 0.27)
    x1, x2, x3, x4 = x
    assert TravelSurface(6.0).sigma(*x) == pytest.approx(6.0 * (x1 - x3) + x2, rel=1e-14)
    assert TravelRateSurface(6.0).sigma(*x) == pytest.approx(6.0 * (x1 - x3) + x2 - x4)
    assert StateSurface(5.0, -3.0, 0.05).sigma(*x) == pytest.approx(
        5.0 * x1 + x2 - 3.0 * x3 + 0.05 * x4, rel=1e-14
    )
    assert StateSurface(5.0, -3.0, 0.05).kappa(*x) == pytest.approx(5.0 * x2 - 3.0 * x4)
    # the tanh shape on the travel: slope S0 at zero travel
    s = TanhTravelSurface(4.0, 12.0, 0.01)
    d = x1 - x3
    assert s.sigma(*x) == pytest.approx(4.0 * d + 8.0 * 0.01 * np.tanh(d / 0.01) + x2)
    # every family round-trips through its code and its registry values
    for surf in NEW:
        assert surface_from_code(*surf.code) == surf
        values = SMCDesign(surf).values()
        assert surface_from_values(values["family"], values) == surf
        assert controller("smc-dob").design(values).surface == surf


def test_tanh_and_cubic_shapes_on_the_travel_rate_surface_by_hand():
    # "the tanh and cubic shapes apply to the displacement term of either": on d = x1 - x3,
    # with the travel rate x2 - x4 as the velocity term (m3 = c4 = -1)
    rng = np.random.default_rng(7)
    S, S0, w, S3 = 4.0, 12.0, 0.01, 1e4
    tanh, cubic = TanhTravelRateSurface(S, S0, w), CubicTravelRateSurface(S, S3)
    for _ in range(10):
        x1, x2, x3, x4 = rng.normal(scale=[0.02, 0.2, 0.01, 0.5])
        d, v = x1 - x3, x2 - x4
        assert tanh.sigma(x1, x2, x3, x4) == pytest.approx(
            S * d + (S0 - S) * w * np.tanh(d / w) + v, rel=1e-13, abs=1e-15
        )
        assert tanh.kappa(x1, x2, x3, x4) == pytest.approx(
            (S + (S0 - S) / np.cosh(d / w) ** 2) * v, rel=1e-13, abs=1e-15
        )
        assert cubic.sigma(x1, x2, x3, x4) == pytest.approx(S * d + S3 * d**3 + v, rel=1e-13)
        assert cubic.kappa(x1, x2, x3, x4) == pytest.approx((S + 3 * S3 * d**2) * v, rel=1e-13)
    # the travel rate's input gain (c4 = -1) and the signals: the travel and its rate only
    p = sc.lin_kanellakopoulos()
    for s in (tanh, cubic):
        assert s.input_gain(p.ms, p.mu) == pytest.approx(1 / p.ms + 1 / p.mu, rel=1e-15)
        assert s.signals == ("susp_travel", "travel_rate")
        assert SURFACE_FAMILIES[s.family] is type(s)
    assert (tanh.family, cubic.family) == ("travel-rate-tanh", "travel-rate-cubic")
    # the equivalent linear loop reads the slope at zero, S0 for tanh and S for cubic
    from suspension_ctrl.linear import design_gains, design_weights

    assert design_gains(SMCDesign(tanh))[0] == S0 and design_gains(SMCDesign(cubic))[0] == S
    np.testing.assert_array_equal(design_weights(SMCDesign(tanh)), [-1.0, -1.0])


def test_signals_say_what_a_sensor_must_give():
    assert LinearSurface(5.0).signals == ("x1", "x2")
    assert TravelSurface(5.0).signals == ("susp_travel", "x2", "travel_rate")
    assert TravelRateSurface(5.0).signals == ("susp_travel", "travel_rate")
    assert set(StateSurface(5.0, -2.0, 0.1).signals) == {"x1", "x2", "x3", "x4"}
    assert "x1" not in TanhTravelSurface().signals  # no absolute body height


def test_paper_surface_is_the_state_surface_with_zero_weights_bit_for_bit():
    # StateSurface(S, 0, 0) is the state family's encoding of the paper's surface (c3/c1 =
    # 0); adding 0.0 * x changes no bit, so the python-control response is identical
    p = sc.lin_kanellakopoulos()
    road = roads.two_bump()
    a = sc.simulate(SMCDesign(LinearSurface(5.0)).closed_loop(p), road, 1.0, rtol=1e-8)
    b = sc.simulate(SMCDesign(StateSurface(5.0, 0.0, 0.0)).closed_loop(p), road, 1.0, rtol=1e-8)
    np.testing.assert_array_equal(np.asarray(a.outputs[0]), np.asarray(b.outputs[0]))


@pytest.mark.parametrize(
    "surface",
    # the travel surface in the default pass, the others (5-10 s each) in the slow one
    [NEW[0], *(pytest.param(s, marks=pytest.mark.slow) for s in NEW[1:])],
    ids=lambda s: s.family,
)
# python-control reference runs (CPU seconds): in the slow pass; the default pass keeps
# the compiled path's checks
@pytest.mark.slow
def test_engines_agree_for_every_new_family(surface):
    # python-control (tight tolerances) against the compiled engine, 5 s on the two bumps
    p = sc.lin_kanellakopoulos()
    belief = p.replace(ms=p.ms * 1.1)  # a wrong belief: gm and the surface gain differ
    road = roads.two_bump()
    d = SMCDesign(surface, K=15.0, kst=0.5, phi=0.05, gain=sc.LinearGain(50.0))
    ref = sc.simulate(d.closed_loop(p, belief=belief), road, 5.0, **REFERENCE)
    res = engine.simulate_batch(
        engine.design_table(d, params=p, belief=belief), road, T=5.0, keep=["x1"]
    )
    x1 = np.asarray(ref.outputs[0])
    err = np.max(np.abs(res.signals["x1"][0] - x1)) / np.max(np.abs(x1))
    assert err <= 1e-6


def test_equivalent_controller_of_travel_surface_is_the_hand_gain():
    # inside the boundary layer, by hand: sigma = S(x1 - x3) + x2, kappa = S(x2 - x4),
    # ms u = -(kappa + (K + kst/phi + L) sigma + dhat), dhat' = L (K + kst/phi) sigma
    p = sc.lin_kanellakopoulos()
    S, K, kst, phi, L = 6.0, 15.0, 0.5, 0.05, 50.0
    d = SMCDesign(TravelSurface(S), K=K, kst=kst, phi=phi, gain=sc.LinearGain(L))
    ke = K + kst / phi
    sig = np.array([S, 1.0, -S, 0.0])
    kap = np.array([0.0, S, 0.0, -S])
    ctrl = equivalent_controller(d, p)
    assert ctrl.input_labels == ["x1", "x2", "x3", "x4"]
    np.testing.assert_allclose(ctrl.D[0], -p.ms * (kap + (ke + L) * sig), rtol=1e-12)
    np.testing.assert_allclose(ctrl.D[1], sig, rtol=1e-12)
    np.testing.assert_allclose(ctrl.B[0], L * ke * sig, rtol=1e-12)
    assert ctrl.C[0, 0] == pytest.approx(-p.ms) and ctrl.A[0, 0] == 0.0
    # and the loop it closes is python-control's linearisation of the nonlinear blocks
    lin = sc.controllers.ct.linearize(d.closed_loop(p), np.zeros(5), np.zeros(2))
    np.testing.assert_allclose(
        np.sort_complex(linear_loop(d, p).poles()), np.sort_complex(lin.poles()), rtol=1e-6
    )


def test_travel_rate_surface_gain_reads_the_wheel_mass():
    # c4 = -1: g = 1/ms + 1/mu; the law's u row is -(1/g) (kappa + (K_eff + L) sigma)
    p = sc.lin_kanellakopoulos()
    d = SMCDesign(TravelRateSurface(6.0))
    g = 1 / p.ms + 1 / p.mu
    ke = d.K + d.kst / d.phi
    sig = np.array([6.0, 1.0, -6.0, -1.0])
    kap = np.array([0.0, 6.0, 0.0, -6.0])
    ctrl = equivalent_controller(d, p)
    np.testing.assert_allclose(ctrl.D[0], -(kap + (ke + d.gain.l1) * sig) / g, rtol=1e-12)


def test_refusals():
    p = sc.lin_kanellakopoulos()
    steep = StateSurface(5.0, 0.0, 0.5)  # 1/ms - 0.5/mu < 0 for ms = 290, mu = 59
    with pytest.raises(ParameterError, match=r"input gain 1/ms - c4/mu = .* expected > 0"):
        SMCDesign(steep).closed_loop(p)
    with pytest.raises(ParameterError, match=r"input gain gm - c4 gmu .* must be > 0"):
        engine.simulate_batch(engine.design_table(SMCDesign(steep)), roads.bump(), T=0.1)
    with pytest.raises(ParameterError, match="Use c4 < mu/ms"):
        equivalent_controller(SMCDesign(steep), p)
    with pytest.raises(ParameterError, match=r"c1 must be > 0"):
        StateSurface(0.0, 1.0, 0.0)
    with pytest.raises(ParameterError, match=r"family must be one of .*'travel-rate'"):
        controller("smc-dob").design({"family": "travel-speed"})
    with pytest.raises(ParameterError, match=r"unknown surface family 'bogus'"):
        surface_from_values("bogus", {})
    with pytest.raises(ParameterError, match="no surface family"):
        surface_from_code(1, 4.0, 12.0, 0.01, -0.5, 0.0)
    assert set(SURFACE_FAMILIES) >= {"travel", "travel-rate", "state"}
    from suspension_ctrl.studies.surface import surface_study

    with pytest.raises(ParameterError, match=r"families with a slope S.*received 'state'"):
        surface_study(families=["linear", "state"], progress=False)


@pytest.mark.parametrize(
    "values, hw",
    [
        pytest.param(  # python-control's 1 kHz run (4 s CPU) in the slow pass
            {"family": "travel-rate", "S": 6.0},
            Hardware(sampling=Sampling(1e-3)),
            marks=pytest.mark.slow,
        ),
        pytest.param({"family": "travel", "S": 6.0}, Hardware(hydraulic()), marks=pytest.mark.slow),
        pytest.param(  # a tanh shape with an actuator: the one-design hardware path
            {"family": "travel-tanh", "S": 4.0, "S0": 12.0, "width": 0.01},
            Hardware(first_order(60.0)),
            marks=pytest.mark.slow,
        ),
    ],
    ids=["travel-rate-1kHz", "travel-hydraulic", "travel-tanh-first-order"],
)
def test_engines_agree_with_hardware_on_travel_surfaces(values, hw):
    # the digital law (digital_step -> smc_sample on x1..x4) and the actuator loops read the
    # surface's weights in both engines; 1 s on the two bumps
    loop = controller_loop("smc-dob", values=values, hardware=hw)
    road = roads.two_bump()
    a = sc.simulate(loop, road, T=1.0, rtol=1e-10, atol=1e-12, max_step=1e-3)
    b = sc.simulate(loop, road, T=1.0, engine="compiled")
    assert b.params["engine"] == "compiled"
    xa, xb = np.asarray(a.outputs[0]), np.asarray(b.outputs[0])
    assert np.max(np.abs(xa - xb)) / np.max(np.abs(xa)) <= 1e-6


def test_a_sweep_takes_the_family_and_its_coefficients_as_columns():
    # one space naming the new families by their registry values; each row encodes as the
    # SMCDesign of its surface, and the sweep's metrics are those designs' runs
    space = pd.DataFrame(
        [
            {"family": "travel", "S": 6.0},
            {"family": "travel-rate", "S": 6.0},
            {"family": "state", "c1": 5.0, "c3": -3.0, "c4": 0.05},
            {"family": "travel-cubic", "S": 4.0, "S3": 1e4},
            {"family": "travel-rate-tanh", "S": 4.0, "S0": 12.0, "width": 0.01},
            {"family": "travel-rate-cubic", "S": 4.0, "S3": 1e4},
        ]
    )
    surfaces = [
        TravelSurface(6.0),
        TravelRateSurface(6.0),
        StateSurface(5.0, -3.0, 0.05),
        CubicTravelSurface(4.0, 1e4),
        TanhTravelRateSurface(4.0, 12.0, 0.01),
        CubicTravelRateSurface(4.0, 1e4),
    ]
    by_design = engine.design_table([SMCDesign(s) for s in surfaces])
    pd.testing.assert_frame_equal(table.space_to_table(space, 1), by_design)
    road = roads.two_bump()
    df = sweep(space, road, T=2.0, progress=False)
    ref = engine.simulate_batch(by_design, road, T=2.0).metrics
    np.testing.assert_array_equal(df["peak_x1"], ref["peak_x1"])
    assert list(df["family"]) == list(space["family"])


def test_surface_study_takes_the_travel_rate_shapes():
    # sweep --families reads surface_study: the new shapes get their coefficients from
    # the study's tanh_ratio, tanh_width, cubic_S3, and each row is that surface's run
    from suspension_ctrl.studies.surface import surface_study

    fams = ["travel-rate-tanh", "travel-rate-cubic"]
    df = surface_study(
        S_values=[5.0], phi_values=[0.05], ms_scales=[1.0], T=0.5, families=fams, progress=False
    )
    smc = df[df["controller"] == "smc-dob"]
    assert set(smc["family"]) == set(fams)
    tanh = smc[(smc["family"] == "travel-rate-tanh") & (smc["road"] == "isoC20")].iloc[0]
    assert tanh["S0"] == pytest.approx(15.0) and tanh["width"] == pytest.approx(0.002)
    road = sc.studies.surface.study_roads(0.5)[int(tanh["road_id"])]
    d = SMCDesign(TanhTravelRateSurface(5.0, 15.0, 0.002))
    ref = engine.simulate_batch(engine.design_table(d), road, T=0.5)
    assert tanh["peak_x1"] > 0 and tanh["peak_x1"] == pytest.approx(
        ref.metrics.loc[0, "peak_x1"], rel=1e-9
    )


def test_cli_simulate_picks_the_surface(tmp_path, capsys):
    from suspension_ctrl.cli import main

    argv = ["simulate", "--road", "bump:height=0.03", "--T", "1", "--value", "S=6"]
    assert main([*argv, "--surface", "travel-rate", "--out", str(tmp_path)]) == 0
    df = pd.read_csv(tmp_path / "response.csv")
    # the printed peak is the travel-rate surface's run (the compiled engine's)
    d = SMCDesign(TravelRateSurface(6.0))
    ref = engine.simulate_batch(engine.design_table(d), roads.bump(height=0.03), T=1.0)
    assert df["x1"].abs().max() == pytest.approx(ref.metrics.loc[0, "peak_x1"], rel=1e-6)
    # a shape on the travel rate, its coefficients in --value
    argv_t = [*argv[:-2], "--value", "S=4", "--value", "S0=12", "--value", "width=0.01"]
    assert main([*argv_t, "--surface", "travel-rate-tanh", "--out", str(tmp_path)]) == 0
    df = pd.read_csv(tmp_path / "response.csv")
    d = SMCDesign(TanhTravelRateSurface(4.0, 12.0, 0.01))
    ref = engine.simulate_batch(engine.design_table(d), roads.bump(height=0.03), T=1.0)
    assert df["x1"].abs().max() == pytest.approx(ref.metrics.loc[0, "peak_x1"], rel=1e-6)
    capsys.readouterr()
    assert main([*argv, "--surface", "travel-speed"]) == 2
    assert "family must be one of" in capsys.readouterr().err
    assert main(["simulate", "--controller", "lqr", "--surface", "travel", "--T", "1"]) == 2
    assert "--surface picks the sliding surface" in capsys.readouterr().err


@pytest.mark.parametrize("surface", [TravelSurface(6.0), StateSurface(5.0, -3.0, 0.05)])
def test_loop_family_closes_the_state_surface_law(surface):
    # the arrays the certificates and tuning read (LoopFamily.closed with the surface's
    # weights) against python-control's interconnect of the plant and the law on x1..x4
    from suspension_ctrl.linear import design_gains, design_weights, loop_family

    p = sc.lin_kanellakopoulos()
    d = SMCDesign(surface)
    fam = loop_family(p, nominal_only=True)
    A = fam.closed(design_gains(d)[None], weights=design_weights(d)[None])[0][0, 0]
    ref = linear_loop(d, p)
    # 1e-6: linear_loop's plant is control.linearize's numerical Jacobian, LoopFamily's
    # nominal spring its exact tangent stiffness
    np.testing.assert_allclose(
        np.sort_complex(np.linalg.eigvals(A)), np.sort_complex(ref.poles()), rtol=1e-6
    )
    # the paper's surface keeps its x1, x2 path: zero weights change nothing
    paper = SMCDesign(LinearSurface(5.0))
    g = design_gains(paper)[None]
    np.testing.assert_array_equal(fam.closed(g)[0], fam.closed(g, weights=np.zeros((1, 2)))[0])


@pytest.mark.parametrize(
    "engine_name", [pytest.param("python-control", marks=pytest.mark.slow), "compiled"]
)  # python-control's run (4 s CPU) in the slow pass
def test_lumped_uncertainty_diagnostic_of_a_state_surface_by_hand(engine_name):
    # simulate's e for sigma = c1 x1 + x2 + c3 x3 + c4 x4 (c3, c4 != 0) and a wrong belief of
    # both masses: e = sigma' - kappa - g u with g = 1/ms - c4/mu of the belief, sigma'
    # along Newton's quarter car written here (the true, time-varying damper), at every
    # output sample of the run
    p = sc.lin_kanellakopoulos()
    c1, c3, c4 = 5.0, -3.0, 0.05
    belief = p.replace(ms=1.1 * p.ms, mu=0.9 * p.mu)
    d = SMCDesign(StateSurface(c1, c3, c4), K=15.0, kst=0.5, phi=0.05, gain=sc.LinearGain(50.0))
    road = roads.two_bump()
    kw = {"rtol": 1e-9, "atol": 1e-12} if engine_name == "python-control" else {}
    r = sc.simulate(d.closed_loop(p, belief=belief), road, 2.0, engine=engine_name, **kw)
    assert r.params["engine"] == engine_name
    y = dict(zip(r.output_labels, np.asarray(r.outputs), strict=True))
    x1, x2, x3, x4, u = (y[k] for k in ("x1", "x2", "x3", "x4", "u"))
    z, zdot = np.asarray(r.inputs)
    cs = np.array([p.cs(t) for t in r.time])
    travel = x1 - x3 + p.delta0
    f_spring = p.k1s * travel + p.k2s * travel**3 + cs * (x2 - x4)
    f_tyre = p.kt * (x3 + p.x_ur - z) + p.ct * (x4 - zdot)
    body = (u - f_spring) / p.ms - p.g
    wheel = (f_spring - f_tyre - u) / p.mu - p.g
    sigma_rate = c1 * x2 + body + c3 * x4 + c4 * wheel
    kappa = c1 * x2 + c3 * x4
    e = sigma_rate - kappa - (1 / belief.ms - c4 / belief.mu) * u
    scale = np.max(np.abs(e))
    # the same samples on both sides: only rounding differs (1e-9 of the peak)
    np.testing.assert_allclose(y["e"], e, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(y["e_tilde"], e - y["ehat"], rtol=0, atol=1e-9 * scale)
    # the paper surface's formula body_acc - gm u is not this surface's e (the wheel term)
    assert np.max(np.abs(y["body_acc"] - u / belief.ms - e)) > 1e-3 * scale
