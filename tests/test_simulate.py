import control as ct
import numpy as np
import pytest

import suspension_ctrl as sc


def test_response_type_labels_params():
    loop = sc.smc_dob_loop()
    r = sc.simulate(loop, sc.roads.bump(), T=1.0)
    assert isinstance(r, ct.TimeResponseData)
    assert r.outputs.shape == (len(r.output_labels), r.time.size)  # signals x time
    assert r.state_labels == ["x1", "x2", "x3", "x4", "dhat"]
    assert r.input_labels == ["z", "zdot"]
    assert {"e", "e_tilde"} <= set(r.output_labels)
    assert r.params["gm"] == pytest.approx(1 / 290) and r.params["ms"] == 290.0
    np.testing.assert_allclose(r.inputs[0], sc.roads.bump().z(r.time))


def test_params_override_does_not_mutate_system():
    loop = sc.smc_dob_loop()
    before = dict(loop.params)
    r1 = sc.simulate(loop, sc.roads.bump(), T=1.0)
    r2 = sc.simulate(loop, sc.roads.bump(), T=1.0, params={"K": 40.0})
    assert loop.params == before
    assert r2.params["K"] == 40.0
    assert not np.allclose(r1.outputs[0], r2.outputs[0])


def test_nested_user_system_gives_same_answer():
    # a loop wrapped in a user's interconnect (no flattening) must give the same response
    inner = sc.smc_dob_loop()
    outer = ct.interconnect([inner], inputs=["z", "zdot"], outputs=list(inner.output_labels),
                            name="wrapped")
    a = sc.simulate(inner, sc.roads.bump(), T=1.0)
    b = sc.simulate(outer, sc.roads.bump(), T=1.0)
    np.testing.assert_allclose(a.outputs[0], b.outputs[0], atol=1e-9)
    assert b.state_labels[-1].endswith("dhat")


@pytest.mark.parametrize("kwargs, exc, match", [
    ({"road": "bump"}, sc.ParameterTypeError, r"road must be a suspension_ctrl.roads.Road"),
    ({"T": -1.0}, sc.ParameterError, r"T must be > 0"),
    ({"dt": 0.0}, sc.ParameterError, r"dt must be > 0"),
])
def test_simulate_rejects(kwargs, exc, match):
    args = {"road": sc.roads.bump(), **kwargs}
    with pytest.raises(exc, match=match):
        sc.simulate(sc.passive_loop(), **args)


def test_simulate_rejects_wrong_system():
    with pytest.raises(sc.ParameterError, match=r"inputs must be \['z', 'zdot'\]"):
        sc.simulate(sc.quarter_car(), sc.roads.bump())
    with pytest.raises(sc.ParameterTypeError, match="python-control system"):
        sc.simulate("loop", sc.roads.bump())


def test_divergence_is_reported_not_nan():
    # x' = x^2 from x(0) = 1 blows up at t = 1: the error must say so, not return NaN
    blow = ct.nlsys(lambda t, x, u, params: x**2, lambda t, x, u, params: x,
                    inputs=["z", "zdot"], outputs=["x1"], states=["x"], name="blow")
    with pytest.raises(sc.SimulationError, match="diverged"):
        sc.simulate(blow, sc.roads.bump(), T=2.0, X0=[1.0])


@pytest.mark.parametrize("params, exc, match", [
    ({"k": 30.0}, sc.ParameterError, r"unknown parameter\(s\) \['k'\] for smc_dob; it takes "
                                     r"\['K', 'cs'"),
    ({"kst": -5.0}, sc.ParameterError, r"params kst must be >= 0 \(in m/s\^2\); received -5"),
    ({"ms": -1.0}, sc.ParameterError, r"QuarterCarParams.ms must be > 0"),
    ({"gm": 0.0}, sc.ParameterError, r"params gm must be > 0"),
    ({"surface": 5.0}, sc.ParameterTypeError, r"params surface must be a Surface"),
])
def test_params_overrides_are_validated(params, exc, match):
    # before: a typo was ignored and kst = -5 ran unvalidated
    with pytest.raises(exc, match=match):
        sc.simulate(sc.smc_dob_loop(), sc.roads.bump(), T=0.1, params=params)


def test_valid_override_takes_effect():
    a = sc.simulate(sc.smc_dob_loop(), sc.roads.bump(), T=1.0)   # the bump starts at 0.5 s
    b = sc.simulate(sc.smc_dob_loop(), sc.roads.bump(), T=1.0, params={"K": 30.0})
    assert b.params["K"] == 30.0 and not np.allclose(a.outputs[0], b.outputs[0])


@pytest.mark.parametrize("name", ["skyhook", "lqr", "smc-dob"])
def test_compiled_engine_equals_python_control(name):
    loop = sc.controllers.controller_loop(name)
    road = sc.roads.two_bump()
    a = sc.simulate(loop, road, 4.0, engine="compiled")
    b = sc.simulate(loop, road, 4.0, rtol=1e-10, atol=1e-12)
    assert a.output_labels == b.output_labels and a.state_labels == b.state_labels
    np.testing.assert_allclose(a.time, b.time)
    peak = np.max(np.abs(b.outputs), axis=1, keepdims=True)
    assert np.all(np.abs(a.outputs - b.outputs) <= 1e-6 * np.maximum(peak, 1e-12))
    assert a.params["engine"] == "compiled" and b.params["engine"] == "python-control"


def test_auto_engine_says_which_ran():
    loop = sc.controllers.controller_loop("skyhook")
    assert sc.simulate(loop, sc.roads.bump(), 1.0, engine="auto").params["engine"] == "compiled"
    # params overrides and loops not built by the registry take the python-control path
    r = sc.simulate(loop, sc.roads.bump(), 0.2, engine="auto", params={"ms": 300.0})
    assert r.params["engine"] == "python-control"
    r = sc.simulate(sc.passive_loop(), sc.roads.bump(), 0.2, engine="auto")
    assert r.params["engine"] == "python-control"


@pytest.mark.parametrize("kwargs, match", [
    ({"engine": "fast"}, r"engine must be 'python-control', 'compiled' or 'auto'"),
    ({"engine": "compiled", "params": {"ms": 300.0}}, r"params overrides need the "
                                                      r"python-control path"),
    ({"engine": "compiled", "X0": 0.01}, r"non-zero X0"),
])
def test_engine_rejections(kwargs, match):
    with pytest.raises(sc.ParameterError, match=match):
        sc.simulate(sc.controllers.controller_loop("skyhook"), sc.roads.bump(), 0.2, **kwargs)
