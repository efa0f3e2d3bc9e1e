"""The one encoder: designs, controller tables and sweep spaces give the same table rows."""

import control as ct
import numpy as np
import pandas as pd
import pytest

import suspension_ctrl as sc
from suspension_ctrl import controllers, roads, sweep
from suspension_ctrl.components import SMC_PARAMS
from suspension_ctrl.design import SMCDesign, default_design
from suspension_ctrl.engine import table
from suspension_ctrl.hardware import Hardware, Sampling, first_order

P = sc.lin_kanellakopoulos()


def _designs():
    d = default_design()
    return [
        d.replace(surface=sc.LinearSurface(8.0), K=20.0, gain=sc.PolynomialGain(80.0, 3.0)),
        d.replace(surface=sc.TanhSurface(3.0, 12.0, 0.02), phi=0.1, u_max=3000.0),
        d.replace(surface=sc.CubicSurface(4.0, 3e4), kst=1.2),
    ]


def test_designs_and_their_space_give_one_table():
    # the same designs named two ways: SMCDesign objects (row by row) and space columns
    ds = _designs()
    by_design = table.design_table([d for d in ds for _ in range(2)], road=[0, 1] * 3)
    space = pd.DataFrame([{k: v for k, v in d.values().items()} for d in ds])
    pd.testing.assert_frame_equal(table.space_to_table(space, 2), by_design)
    # the surface columns are the surface objects' own encoding (Surface.code)
    codes = by_design[["kind", "S", "b", "c", "m3", "c4"]].to_numpy()[::2]
    np.testing.assert_array_equal(codes, [d.surface.code for d in ds])


@pytest.mark.parametrize(
    "name, values, hardware, row",
    [
        ("skyhook", {"c_sky": 3000.0}, None, {"c_sky": 3000.0}),
        ("lqr", {"q_travel": 2e4}, None, {"q_travel": 2e4}),
        ("smc", {"family": "tanh", "S0": 20.0}, None, {"family": "tanh", "S0": 20.0}),
        ("passive", None, None, {}),
        ("skyhook", None, Hardware(first_order(60.0)), {"actuator": "first-order", "w": 60.0}),
        ("hinf", None, Hardware(sampling=Sampling(2e-3)), {"ts": 2e-3}),
    ],
)
def test_controller_table_is_the_one_row_space(name, values, hardware, row):
    one = table.controller_table(name, values, P, u_max=2500.0, hardware=hardware)
    space = pd.DataFrame([{"controller": name, "u_max": 2500.0, **row}])
    pd.testing.assert_frame_equal(table.space_to_table(space, 1, params=P), one)
    # and design_table with the controller named as a (name, values) pair (a sliding-mode
    # pair carries its own design, u_max with it)
    own = {"u_max": 2500.0} if controllers.controller(name).kind == "smc" else {}
    pair = table.design_table(
        default_design().replace(u_max=2500.0),
        params=P,
        controller=(name, {**(values or {}), **own}),
        hardware=hardware or Hardware(),
    )
    pd.testing.assert_frame_equal(pair, one)


def test_the_belief_scale_is_the_belief_of_design_table():
    belief = P.replace(ms=1.1 * P.ms)
    names = ["smc-dob", "lqr", "passive"]
    by_objects = table.design_table(params=P, belief=belief, controller=names)
    space = pd.DataFrame({"controller": names, "belief_ms_scale": 1.1})
    pd.testing.assert_frame_equal(table.space_to_table(space, 1, params=P), by_objects)
    # gm is the belief's 1/ms (eq. 7), by hand; the LQR law is designed on the belief
    np.testing.assert_allclose(by_objects["gm"], 1.0 / (1.1 * P.ms), rtol=1e-15)
    on_truth = table.controller_table("lqr", params=P)
    assert not np.array_equal(
        on_truth.filter(like="lti").to_numpy()[0], by_objects.filter(like="lti").to_numpy()[1]
    )


def test_empty_cells_take_the_declared_defaults():
    # no S0 / width / S3: the declarations' defaults (SMC_PARAMS), not numbers of their own
    used = table.resolve_space(
        pd.DataFrame(
            {"family": ["tanh", "cubic", "linear"], "S0": np.nan, "width": np.nan, "S3": np.nan}
        )
    )
    assert used.loc[0, "S0"] == SMC_PARAMS["S0"].default == 15.0
    assert used.loc[0, "width"] == SMC_PARAMS["width"].default == 0.002
    assert used.loc[1, "S3"] == SMC_PARAMS["S3"].default
    assert np.isnan(used.loc[2, "S0"]) and np.isnan(used.loc[0, "S3"])
    # the same values the registry's reading of the controller fills in
    tab = table.space_to_table(pd.DataFrame({"family": ["tanh"]}), 1)
    d = controllers.controller("smc-dob").design({"family": "tanh"})
    assert tuple(tab[["kind", "S", "b", "c", "m3", "c4"]].iloc[0]) == d.surface.code


@pytest.mark.parametrize(
    "rows, match",
    [
        (
            [{"family": "tanh", "S0": 20.0}, {"family": "linear", "S0": 20.0}],
            r"column 'S0' row\(s\) \[1\]: the 'linear' surface family has no parameter 'S0' \(its "
            r"parameters: \['S'\]; S0 belongs to \['tanh', 'travel-tanh', 'travel-rate-tanh'\]\)"
            r"\. Leave those cells empty",
        ),
        (
            [{"family": "cubic", "width": 0.01}],
            r"column 'width' row\(s\) \[0\]: the 'cubic' surface family has no parameter 'width'",
        ),
        (
            [{"family": "tanh", "S3": 1e4}],
            r"column 'S3' row\(s\) \[0\]: the 'tanh' surface family has no parameter 'S3'",
        ),
        ([{"S0": 20.0}], r"row\(s\) \[0\]: the 'linear' surface family"),  # the design's family
        (
            [{"controller": "lqr", "S0": 20.0}],
            r"column 'S0' row\(s\) \[0\]: controller 'lqr' has no parameter 'S0'",
        ),
    ],
)
def test_a_parameter_of_another_family_is_refused(rows, match):
    # before: silently ignored (the row ran without it)
    with pytest.raises(sc.ParameterError, match=match):
        table.space_to_table(pd.DataFrame(rows), 1)


def test_one_rule_for_an_lti_law_on_the_plant_states():
    # before: controller_loop(system=k) took a susp_travel input, design_table refused it
    k = ct.ss(
        [[-2.0]],
        [[1.0, 0.0]],
        [[-4000.0]],
        [[-800.0, -1500.0]],
        inputs=["susp_travel", "x2"],
        outputs=["u"],
    )
    tab = table.design_table(controller=k)
    pd.testing.assert_frame_equal(tab, table.design_table(controller=controllers.lti_controller(k)))
    # the block is the law on x1..x4 by hand: travel x1 - x3, so D = [-800, -1500, 800, 0]
    D = tab[[f"lti{j}" for j in range(table.LTI_SIZE - 4, table.LTI_SIZE)]].to_numpy()[0]
    np.testing.assert_array_equal(D, [-800.0, -1500.0, 800.0, 0.0])
    bad = ct.ss([], [], [], [[1.0]], inputs=["body_acc"], outputs=["u"])
    for call in (
        lambda: table.design_table(controller=bad),
        lambda: controllers.controller_loop(bad),
    ):
        with pytest.raises(
            sc.ParameterError,
            match=r"inputs must be among \['x1', 'x2', "
            r"'x3', 'x4', 'susp_travel'\]",
        ):
            call()


@pytest.mark.slow  # 4 s of python-control; test_batch's agreement runs this encoder by default
def test_a_space_row_runs_as_python_control_runs_its_loop():
    # independent check of the encoding: a tanh row with its defaults filled in, on a
    # heavier truth, against the python-control loop of the same design
    space = pd.DataFrame([{"family": "tanh", "S": 4.0, "K": 25.0, "ms_scale": 1.15}])
    road = roads.bump()
    df = sweep.sweep(space, [road], T=0.6, progress=False)
    d = SMCDesign(
        sc.TanhSurface(4.0, SMC_PARAMS["S0"].default, SMC_PARAMS["width"].default), K=25.0
    )
    truth = P.replace(ms=1.15 * P.ms)
    ref = sc.simulate(
        d.closed_loop(truth, belief=P), road, 0.6, rtol=1e-10, atol=1e-13, engine="python-control"
    )
    peak = float(np.max(np.abs(ref.outputs[0])))
    # 1e-6: the batch engine's accuracy bar against tight python-control runs
    assert df.loc[0, "peak_x1"] == pytest.approx(peak, rel=1e-6)


@pytest.mark.parametrize(
    "call, exc, match",
    [
        (
            lambda: table.design_table([default_design()] * 2, road=[0, 1, 0]),
            sc.ParameterError,
            r"design_table sequences differ in length: \{'designs': 2, 'road': 3\}",
        ),
        (
            lambda: table.design_table("smc"),
            sc.ParameterTypeError,
            r"designs must be an SMCDesign; received 'smc'",
        ),
        (
            lambda: table.design_table(params=[P, 3.0]),
            sc.ParameterTypeError,
            r"params must be QuarterCarParams \(e\.g\. preset\(\)\); received 3\.0",
        ),
        (
            lambda: table.space_to_table(pd.DataFrame({"S": [2.0]}), 0),
            sc.ParameterError,
            r"n_roads must be a positive integer; received 0",
        ),
        (
            lambda: table.space_to_table({"S": [2.0]}, 1),
            sc.ParameterTypeError,
            r"space must be a pandas DataFrame",
        ),
    ],
)
def test_entry_point_errors(call, exc, match):
    with pytest.raises(exc, match=match):
        call()
