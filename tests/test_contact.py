"""The plant's contact options (issue 22, item 1): a tyre that leaves the road, bump and
rebound stops; their metrics; both engines across lift-off and landing.

References are independent of the code under test: the contact force and the stop force
written here from their definitions, python-control's adaptive solver at tight tolerances
for the compiled engine, and eq. (2)'s plant itself where the contact never changes.
"""

import math

import numpy as np
import pandas as pd
import pytest
from reference import REFERENCE

import suspension_ctrl as sc
from suspension_ctrl import controllers, engine, roads
from suspension_ctrl import equations as eq
from suspension_ctrl.design import default_design
from suspension_ctrl.engine.layout import SIGNALS
from suspension_ctrl.hardware import Hardware, Sampling, first_order, hydraulic
from suspension_ctrl.params import CONTACT_PARAMS, STOP_TRAVEL, realistic

P = sc.lin_kanellakopoulos()
R = realistic()
STATIC = (P.ms + P.mu) * P.g


def pothole():
    """A 10 cm deep, 0.1 s long pothole (a cosine dip) at 0.5 s."""
    return roads.bump(height=-0.10, t0=0.5, length=0.1, duration=2.0)


# ---- the equations by hand -------------------------------------------------------------------
@pytest.mark.parametrize(
    "x3, x4, z, zd",
    [(0.0, 0.0, 0.0, 0.0), (0.01, 0.3, 0.0, 0.0), (0.05, -0.2, 0.0, 0.1), (-0.01, 0.0, 0.0, 0.0)],
)
def test_tyre_force_is_the_contact_force_that_only_pushes(x3, x4, z, zd):
    # N = max(0, kt (z - xu) + ct (z' - xu') + (ms + mu) g) with xu = x3 + x_ur (eq. 5),
    # written from the definition; the function returns minus N (the force on the wheel,
    # positive down)
    xu = x3 + R.x_ur
    contact = max(0.0, R.kt * (z - xu) + R.ct * (zd - x4))
    got = eq.tyre_force(x3, x4, z, zd, R.kt, R.ct, R.x_ur, 1.0)
    # rounding of kt x_ur against (ms + mu) g: 1e-12 of the static load
    assert -got == pytest.approx(contact, abs=1e-12 * STATIC)
    assert -got >= 0.0
    # eq. (2)'s tyre (lift = 0) also pulls: the same sum, unclipped
    lin = eq.tyre_force(x3, x4, z, zd, R.kt, R.ct, R.x_ur, 0.0)
    assert -lin == pytest.approx(R.kt * (z - xu) + R.ct * (zd - x4), abs=1e-12 * STATIC)


def test_stop_force_is_the_progressive_spring_on_the_excess_travel():
    k, k3, tmax = R.k_stop, R.k3_stop, R.travel_max
    for d in (0.0, 0.05, tmax, -tmax, 0.5 * tmax):
        assert eq.stop_force(d, tmax, k, k3) == 0.0  # inside the stops: nothing
    for d in (0.085, 0.1, 0.13):
        e = d - tmax
        assert eq.stop_force(d, tmax, k, k3) == pytest.approx(k * e + k3 * e**3, rel=1e-12)
        # odd: the bump stop pushes the body up as the rebound stop pulls it down
        assert eq.stop_force(-d, tmax, k, k3) == pytest.approx(-(k * e + k3 * e**3), rel=1e-12)
    # the preset's reasoning: 4 kN and a tangent rate of 10 k_stop at 20 mm past contact
    assert eq.stop_force(tmax + 0.02, tmax, k, k3) == pytest.approx(4000.0, rel=1e-9)
    assert k + 3 * k3 * 0.02**2 == pytest.approx(10 * k, rel=1e-12)
    # no stops (inf): exactly 0 however far
    assert eq.stop_force(0.7, math.inf, k, k3) == 0.0


def test_plant_rhs_adds_the_stop_to_the_spring_and_clips_the_tyre():
    # Newton's laws written here: body ms xs'' = u - Fs - Fd - F_stop - ms g, wheel
    # mu xu'' = Fs + Fd + F_stop - u + N - mu g, with N >= 0
    x = (0.125, 0.1, 0.03, 0.4)  # travel 95 mm: on the rebound stop; wheel off the road
    u, z, zd, cs = 150.0, 0.0, 0.0, 1000.0
    d = x[0] - x[2]
    fs = P.k1s * (d + P.delta0) + P.k2s * (d + P.delta0) ** 3
    fd = cs * (x[1] - x[3])
    e = d - R.travel_max
    fstop = R.k_stop * e + R.k3_stop * e**3
    n_contact = max(0.0, R.kt * (z - x[2] - R.x_ur) + R.ct * (zd - x[3]))
    assert n_contact == 0.0  # the case is a flight phase
    want_s = (u - fs - fd - fstop) / P.ms - P.g
    want_u = (fs + fd + fstop - u + n_contact) / P.mu - P.g
    got = eq.plant_rhs(*x, u, z, zd, cs, P.ms, P.mu, P.k1s, P.k2s, P.kt, P.ct, P.g,
                       P.delta0, P.x_ur, *R.contact)  # fmt: skip
    assert got[1] == pytest.approx(want_s, rel=1e-12)
    assert got[3] == pytest.approx(want_u, rel=1e-12)
    # eq. (2)'s plant: the default options are the old arguments, bit for bit
    old = eq.plant_rhs(*x, u, z, zd, cs, P.ms, P.mu, P.k1s, P.k2s, P.kt, P.ct, P.g,
                       P.delta0, P.x_ur)  # fmt: skip
    new = eq.plant_rhs(*x, u, z, zd, cs, P.ms, P.mu, P.k1s, P.k2s, P.kt, P.ct, P.g,
                       P.delta0, P.x_ur, *eq.NO_CONTACT)  # fmt: skip
    assert old == new


def test_contact_state_codes_flight_and_each_stop():
    args = (R.kt, R.ct, R.x_ur, 1.0, R.travel_max)
    assert eq.contact_state(0.0, 0.0, 0.0, 0.0, 0.0, *args) == 0
    assert eq.contact_state(0.0, 0.05, 0.0, 0.0, 0.0, *args) == 1  # wheel 5 cm up: flight
    assert eq.contact_state(0.09, 0.0, 0.0, 0.0, 0.0, *args) == 2  # rebound stop
    assert eq.contact_state(0.0, 0.09, 0.0, 0.0, 0.0, *args) == 1 + 4  # bump stop, flying


# ---- the engines -------------------------------------------------------------------------------
@pytest.mark.parametrize("road", [roads.step(duration=2.0), pothole()], ids=["step", "pothole"])
def test_passive_flies_on_step_and_pothole_and_engines_agree(road):
    T = 2.0
    ref = sc.simulate(sc.passive_loop(R), road, T, **REFERENCE)
    lab = list(ref.output_labels)
    x1 = np.asarray(ref.outputs[lab.index("x1")])
    contact = np.asarray(ref.outputs[lab.index("tyre_force")]) + STATIC
    assert contact.min() >= 0.0  # the tyre never pulls
    assert (contact == 0.0).sum() > 10  # a flight phase of more than 10 samples (10 ms)
    res = engine.simulate_batch(
        engine.design_table(controller="passive", params=R), road, T=T, keep=["x1", "tyre_force"]
    )
    # RK4 at h = 0.5 ms with substeps across the contact's kinks, against the adaptive
    # reference: 1e-6 of the peak (the engines' contract, as for SMC + DOB)
    assert np.max(np.abs(res.signals["x1"][0] - x1)) <= 1e-6 * np.max(np.abs(x1))
    assert (res.signals["tyre_force"][0] + STATIC).min() >= 0.0
    m = res.metrics.iloc[0]
    assert m["time_in_flight"] > 0.01 and m["lift_off_time"] == 0.0
    # the reducer of evaluate() gives the python-control run the same flight time within
    # the samples the engines may differ by at the phase's ends
    assert sc.metrics.evaluate(ref)["time_in_flight"] == pytest.approx(
        m["time_in_flight"], abs=2.5e-3
    )
    # eq. (2)'s tyre pulls there instead: the reason for the option
    old = engine.simulate_batch(engine.design_table(controller="passive", params=P), road, T=T)
    assert old.metrics["lift_off_time"].iloc[0] > 0.0


@pytest.mark.slow
@pytest.mark.parametrize("road", [roads.step(duration=2.0), pothole()], ids=["step", "pothole"])
@pytest.mark.parametrize("name", ["smc-dob", "skyhook", "lqr"])
def test_controllers_fly_and_engines_agree(name, road):
    T = 2.0
    c = controllers.controller(name)
    ref = sc.simulate(c.loop(params=R, values={}), road, T, **REFERENCE)
    lab = list(ref.output_labels)
    x1 = np.asarray(ref.outputs[lab.index("x1")])
    contact = np.asarray(ref.outputs[lab.index("tyre_force")]) + STATIC
    assert contact.min() >= 0.0 and (contact == 0.0).any()
    res = engine.simulate_batch(engine.controller_table(name, {}, R), road, T=T, keep=["x1"])
    assert np.max(np.abs(res.signals["x1"][0] - x1)) <= 1e-6 * np.max(np.abs(x1))
    assert res.metrics["time_in_flight"].iloc[0] > 0.0


def test_where_the_contact_never_changes_the_plant_is_today_bit_for_bit():
    # 1 cm bumps: the tyre never leaves the road and the travel stays far inside +-80 mm,
    # so min(f, 0) = f and the stop force is 0.0 at every evaluation
    road = roads.two_bump(height=0.01)
    d = default_design()
    a = engine.simulate_batch(engine.design_table(d, params=P), road, T=5.0, keep=SIGNALS)
    b = engine.simulate_batch(engine.design_table(d, params=R), road, T=5.0, keep=SIGNALS)
    assert b.metrics["time_in_flight"].iloc[0] == 0.0 and b.metrics["stop_impacts"].iloc[0] == 0
    for k in SIGNALS:
        np.testing.assert_array_equal(a.signals[k], b.signals[k], err_msg=k)
    cols = [c for c in a.metrics.columns if c != "status"]
    np.testing.assert_array_equal(a.metrics[cols].to_numpy(), b.metrics[cols].to_numpy())
    # and python-control's blocks, the same
    ra = sc.simulate(d.closed_loop(P), road, 1.0, rtol=1e-8)
    rb = sc.simulate(d.closed_loop(R), road, 1.0, rtol=1e-8)
    np.testing.assert_array_equal(np.asarray(ra.outputs), np.asarray(rb.outputs))


def test_stop_metrics_against_the_hand_formula_on_the_kept_travel():
    # the passive car over a 10 cm bump hits its bump stop: the peak stop force is the
    # hand formula's largest value over the kept travel, and each onset is counted
    road = roads.bump(height=0.10, duration=2.0)
    res = engine.simulate_batch(
        engine.design_table(controller="passive", params=R), road, T=2.0, keep=["susp_travel"]
    )
    d = res.signals["susp_travel"][0]
    e = np.maximum(d - R.travel_max, 0.0) + np.minimum(d + R.travel_max, 0.0)
    f = R.k_stop * e + R.k3_stop * e**3
    m = res.metrics.iloc[0]
    assert m["peak_stop_force"] == pytest.approx(np.max(np.abs(f)), rel=1e-12)
    on = f != 0.0
    assert m["stop_impacts"] == int(on[0]) + int(np.sum(on[1:] & ~on[:-1]))
    assert m["stop_impacts"] >= 1 and m["peak_stop_force"] > 100.0
    # on eq. (2)'s plant nothing stops the travel
    old = engine.simulate_batch(engine.design_table(controller="passive", params=P), road, T=2.0)
    assert old.metrics["stop_impacts"].iloc[0] == 0 and old.metrics["peak_stop_force"].iloc[0] == 0


# ---- the declarations and their errors -------------------------------------------------------
def test_realistic_preset_and_declarations():
    assert R.unilateral_tyre is True and R.travel_max == STOP_TRAVEL == 0.08
    assert sc.preset("lin-kanellakopoulos-realistic") == R
    assert P.contact[:2] == eq.NO_CONTACT[:2]  # the default is today's plant: no lift, no stops
    assert CONTACT_PARAMS["travel_max"].unit == "m" and CONTACT_PARAMS["k3_stop"].unit == "N/m^3"


@pytest.mark.parametrize(
    "kw, exc, match",
    [
        (
            {"travel_max": -0.01},
            sc.ParameterError,
            r"QuarterCarParams.travel_max must be > 0 \(in m\); received -0.01",
        ),
        (
            {"travel_max": 0.0},
            sc.ParameterError,
            r"QuarterCarParams.travel_max must be > 0 \(in m\); received 0",
        ),
        (
            {"k_stop": -5.0},
            sc.ParameterError,
            r"QuarterCarParams.k_stop must be >= 0 \(in N/m\); received -5",
        ),
        (
            {"k3_stop": math.nan},
            sc.ParameterError,
            r"QuarterCarParams.k3_stop must be finite",
        ),
        (
            {"unilateral_tyre": "yes"},
            sc.ParameterTypeError,
            r"unilateral_tyre must be a bool; received 'yes'\. Pass True",
        ),
    ],
)
def test_bad_contact_parameters_raise(kw, exc, match):
    with pytest.raises(exc, match=match):
        sc.QuarterCarParams(**kw)


def test_bad_contact_columns_and_preset_argument_raise():
    tab = engine.design_table(params=R)
    tab["unilateral_tyre"] = 0.5
    with pytest.raises(
        sc.ParameterError, match=r"row 0: unilateral_tyre must be 0 or 1; received 0.5"
    ):
        engine.simulate_batch(tab, roads.step(), T=0.1)
    tab = engine.design_table(params=R)
    tab["travel_max"] = -1.0
    with pytest.raises(
        sc.ParameterError, match=r"column 'travel_max' row 0: travel_max must be > 0"
    ):
        engine.simulate_batch(tab, roads.step(), T=0.1)
    with pytest.raises(
        sc.ParameterTypeError, match=r"realistic\(params\) needs a QuarterCarParams"
    ):
        realistic("lin-kanellakopoulos")


@pytest.mark.slow
@pytest.mark.parametrize(
    "name, hw",
    [
        ("smc-dob", Hardware(first_order(60.0))),
        ("skyhook", Hardware(hydraulic())),
        ("smc-dob", Hardware(sampling=Sampling(1e-3))),
    ],
    ids=["first-order", "hydraulic", "sampled"],
)
def test_hardware_paths_fly_and_engines_agree(name, hw):
    # the actuator paths of the compiled engine (lanes and one-design) run the same plant
    loop = controllers.controller_loop(name, params=R, hardware=hw)
    road = roads.step(duration=1.5)
    a = sc.simulate(loop, road, T=1.5, rtol=1e-10, atol=1e-12, max_step=1e-3)
    b = sc.simulate(loop, road, T=1.5, engine="compiled")
    assert b.params["engine"] == "compiled"
    x1a = np.asarray(a.outputs[a.output_labels.index("x1")])
    x1b = np.asarray(b.outputs[b.output_labels.index("x1")])
    assert np.max(np.abs(x1a - x1b)) <= 1e-6 * np.max(np.abs(x1a))
    contact = np.asarray(b.outputs[b.output_labels.index("tyre_force")]) + STATIC
    assert contact.min() >= 0.0 and (contact == 0.0).any()


@pytest.mark.parametrize(
    "hardware",
    [None, Hardware(hydraulic()), Hardware(sampling=Sampling(0.02))],
    ids=["lanes", "hydraulic", "sampled"],
)
def test_rows_of_different_contact_options_run_as_they_run_alone(hardware):
    # the kernels read the contact options as scalars of a block: the engine groups rows
    # by them, so a table mixing the two plants gives each row what it gives alone
    road = roads.step(duration=2.0)
    rows = [
        engine.controller_table(name, None, params, hardware=hardware)
        for name in ("skyhook", "lqr")
        for params in (P, R)
    ]
    mixed = engine.simulate_batch(pd.concat(rows, ignore_index=True), road, T=2.0)
    for i, row in enumerate(rows):
        alone = engine.simulate_batch(row, road, T=2.0).metrics
        pd.testing.assert_frame_equal(
            mixed.metrics.iloc[[i]].reset_index(drop=True), alone.reset_index(drop=True)
        )
