"""The controller registry: each controller in both engines, LQR and H-infinity by hand."""

import control as ct
import numpy as np
import pytest
from reference import REFERENCE

import suspension_ctrl as sc
from suspension_ctrl import controllers, engine, roads

P = sc.lin_kanellakopoulos()
ROADS = {"two_bump": roads.two_bump(), "isoC20": roads.iso8608("C", 20.0, seed=3)}


@pytest.mark.parametrize("road", ["two_bump", pytest.param("isoC20", marks=pytest.mark.slow)])
@pytest.mark.parametrize(
    "name, values",
    [
        # skyhook in the default pass; the other laws (1.3-2.1 s each) slow, and smc-dob
        # (6 s of CPU): SMC + DOB against python-control runs by default in
        # test_batch.test_agrees_with_python_control and test_simulate's
        # test_default_simulate_is_compiled_and_equals_python_control[smc_dob_loop]
        ("skyhook", {"c_sky": 3000.0}),
        *(
            pytest.param(n, v, marks=pytest.mark.slow)
            for n, v in (("groundhook", {}), ("hybrid", {"alpha": 0.6}), ("lqr", {"q_travel": 3e4}))
        ),
        pytest.param("hinf", {}, marks=pytest.mark.slow),  # 560 Hz poles: python-control is slow
        pytest.param("smc-dob", {}, marks=pytest.mark.slow),
        pytest.param("passive", {}, marks=pytest.mark.slow),
    ],
)
def test_batch_engine_equals_python_control(name, values, road):
    # the same law in both engines; python-control at tight tolerances is the reference
    c = controllers.controller(name)
    T = 3.0
    r = sc.simulate(c.loop(params=P, values=values), ROADS[road], T, **REFERENCE)
    res = engine.simulate_batch(
        engine.controller_table(name, values, P), ROADS[road], T=T, keep=["x1", "u"]
    )
    x1 = r.outputs[r.output_labels.index("x1")]
    # RK4 at h = 0.5 ms against the adaptive reference: 1e-6 of the peak (as SMC + DOB)
    assert np.max(np.abs(res.signals["x1"][0] - x1)) <= 1e-6 * np.max(np.abs(x1))
    assert res.metrics["status"].iloc[0] == "ok"


def test_lqr_gain_is_control_lqr_on_the_linearised_plant():
    Q, R, N = controllers.lqr_weights(P, body_acc=2.0, travel=5e3, tyre=1e4, force=1e-5)
    lin = sc.linearize(P)
    K, _, _ = ct.lqr(lin.A, lin.B[:, :1], Q, R, N)
    got = controllers.lqr(P, Q, R, N)
    np.testing.assert_allclose(got.D, -K, rtol=1e-12)
    # and the loop is stable (the whole loop, wheel included)
    loop = ct.feedback(ct.ss(lin.A, lin.B[:, :1], np.eye(4), 0), ct.ss([], [], [], K), sign=-1)
    assert np.max(loop.poles().real) < 0


def test_lqr_weights_by_hand():
    # body acceleration a = C_a x + D_a u: J's integrand w a^2 = x'(w C'C)x + 2 x'(w C'D)u + ...
    Q, R, N = controllers.lqr_weights(P, body_acc=1.0, travel=0.0, tyre=0.0, force=1e-6)
    lin = sc.linearize(P)
    Ca, Da = lin.C[4:5], lin.D[4:5, :1]
    np.testing.assert_allclose(Q, Ca.T @ Ca)
    np.testing.assert_allclose(R, Da**2 + 1e-6)
    np.testing.assert_allclose(N, Ca.T * Da[0, 0])
    assert Da[0, 0] == pytest.approx(1 / P.ms)


def test_hinf_is_stabilising_and_reports_gamma():
    d = controllers.hinf(P)
    K = d.controller
    assert K.input_labels == ["x1", "x2", "x3", "x4"] and d.gamma > 0
    loop = controllers.controller_loop(K)
    lin = ct.linearize(loop, np.zeros(loop.nstates), [0.0, 0.0])
    assert np.max(lin.poles().real) < 0


def test_skyhook_law_by_hand():
    # skyhook pushes against the body's absolute velocity: u = -c x2
    loop = controllers.controller_loop("skyhook", values={"c_sky": 2000.0})
    y = loop.output(0.0, np.array([0.0, 0.3, 0.0, 0.1]), [0.0, 0.0])
    assert y[loop.output_labels.index("u")] == pytest.approx(-600.0)


# python-control reference runs (CPU seconds): in the slow pass; the default pass keeps
# the compiled path's checks
@pytest.mark.slow
def test_a_generic_lti_controller_runs_in_both_engines():
    k = ct.ss(
        [[-2.0]],
        [[1.0, 0.0]],
        [[-4000.0]],
        [[-800.0, -1500.0]],
        inputs=["susp_travel", "x2"],
        outputs=["u"],
    )
    road = roads.two_bump()
    r = sc.simulate(controllers.controller_loop(k), road, 3.0, rtol=1e-10, atol=1e-12)
    tab = engine.design_table(controller=controllers.lti_controller(k))
    res = engine.simulate_batch(tab, road, T=3.0, keep=["x1"])
    x1 = r.outputs[0]
    assert np.max(np.abs(res.signals["x1"][0] - x1)) <= 1e-6 * np.max(np.abs(x1))


@pytest.mark.parametrize(
    "call, exc, match",
    [
        (
            lambda: controllers.controller("sky"),
            sc.ParameterError,
            r"unknown controller 'sky'; expected one of \['passive', 'skyhook'",
        ),
        (
            lambda: controllers.controller("skyhook").validate({"c_sky": -1.0}),
            sc.ParameterError,
            r"skyhook c_sky must be >= 0 \(in N s/m\); received -1",
        ),
        (
            lambda: controllers.controller("skyhook").validate({"k": 1.0}),
            sc.ParameterError,
            r"unknown parameter\(s\) \['k'\] for skyhook; expected some of \['c_sky'\]",
        ),
        (
            lambda: controllers.controller("hybrid").validate({"alpha": 1.5}),
            sc.ParameterError,
            r"hybrid alpha must be in \[0, 1\]",
        ),
        (
            lambda: controllers.controller("smc-dob").validate({"family": "sine"}),
            sc.ParameterError,
            r"smc-dob family must be one of",
        ),
        (
            lambda: controllers.lti_controller(
                ct.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]], inputs=["body_acc"], outputs=["u"])
            ),
            sc.ParameterError,
            r"inputs must be among \['x1', 'x2', 'x3', 'x4', 'susp_travel'\]",
        ),
        (
            lambda: controllers.lti_controller(ct.rss(11, 1, 1)),
            sc.ParameterError,
            r"inputs must be among",
        ),
        (lambda: controllers.lqr(P, Q=np.eye(4)), sc.ParameterError, r"needs both Q .* and R"),
    ],
)
def test_rejections(call, exc, match):
    with pytest.raises(exc, match=match):
        call()


def test_too_many_states_is_refused():
    big = ct.rss(11, 1, 1)
    big = ct.ss(big.A, big.B, big.C, big.D, inputs=["x1"], outputs=["u"])
    with pytest.raises(
        sc.ParameterError,
        match=r"has 11 states; the batch engine takes at "
        r"most 10",
    ):
        controllers.lti_controller(big)


def test_registry_is_the_only_list_of_names():
    # the CLI's choices and the batch encoder come from the registry
    from suspension_ctrl.cli import build_parser

    sim = build_parser(lazy=False)._subparsers._group_actions[0].choices["simulate"]
    choices = next(a.choices for a in sim._actions if a.dest == "controller")
    assert list(choices) == list(controllers.REGISTRY)


# ---- issue 20: one controller spec, read by resolve_controller everywhere -----------------
from spec_forms import ALL_FORMS, C_SKY  # noqa: E402  (the shared fixture of spec forms)


@pytest.mark.parametrize("reference, form", ALL_FORMS)
def test_resolve_controller_reads_every_form_as_the_same_law(reference, form):
    got = controllers.resolve_controller(form())
    if reference == "skyhook":  # by hand: u = -c_sky x2 on the plant states
        assert got.kind == "lti"
        np.testing.assert_array_equal(got.law.D, [[0.0, -C_SKY, 0.0, 0.0]])
        assert got.law.input_labels == ["x1", "x2", "x3", "x4"] and got.law.nstates == 0
    else:  # the registry's default SMC + DOB
        assert (got.kind, got.observer) == ("smc", True)
        assert got.design == sc.design.default_design()


@pytest.mark.parametrize("reference, form", ALL_FORMS)
def test_controller_table_takes_every_form(reference, form):
    # the engine's table (helper "encoder" owns it) reads the same spec: the same row
    got = engine.controller_table(form(), params=P)
    ref = engine.controller_table(reference, params=P)
    np.testing.assert_array_equal(got.to_numpy(), ref.to_numpy())


@pytest.mark.parametrize("reference, form", ALL_FORMS)
def test_controller_loop_takes_every_form(reference, form):
    from suspension_ctrl.loops import loop_spec

    got = loop_spec(controllers.controller_loop(form(), params=P)).table()
    np.testing.assert_array_equal(
        got.to_numpy(), engine.controller_table(reference, params=P).to_numpy()
    )


@pytest.mark.parametrize(
    "spec, kwargs, exc, match",
    [
        (3.0, {}, sc.ParameterTypeError, r"a controller must be a registry name .* received float"),
        ("sky", {}, sc.ParameterError, r"unknown controller 'sky'; expected one of"),
        (("skyhook", 5.0), {}, sc.ParameterTypeError, r"a controller pair is \(name, values\)"),
        ("skyhook", {"values": {"c_sky": -1.0}}, sc.ParameterError, r"c_sky must be >= 0"),
        (
            "skyhook",
            {"belief": "preset"},
            sc.ParameterTypeError,
            r"belief must be a QuarterCarParams",
        ),
        (
            ct.ss([], [], [], [[1.0]], inputs=["x2"], outputs=["u"]),
            {"values": {"c_sky": 1.0}},
            sc.ParameterError,
            r"values \['c_sky'\] were given with an LTI system",
        ),
        (
            ct.ss([], [], [], [[1.0]], inputs=["body_acc"], outputs=["u"]),
            {},
            sc.ParameterError,
            r"an LTI controller's inputs must be among",
        ),
    ],
)
def test_resolve_controller_rejects(spec, kwargs, exc, match):
    with pytest.raises(exc, match=match):
        controllers.resolve_controller(spec, **kwargs)


def test_resolve_controller_values_and_belief():
    heavy = P.replace(ms=1.3 * P.ms)
    s = controllers.resolve_controller(("lqr", {"q_travel": 3e4}), belief=heavy)
    np.testing.assert_allclose(
        s.law.D, controllers.lqr(heavy, *controllers.lqr_weights(heavy, travel=3e4)).D, rtol=1e-12
    )
    again = controllers.resolve_controller(s, values={"q_acc": 2.0})  # merged over its own
    assert again.values["q_travel"] == 3e4 and again.values["q_acc"] == 2.0
    assert again.belief == heavy
    assert controllers.resolve_controller(s) is s
