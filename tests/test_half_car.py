"""The half car (4 DOF): its corner is the quarter car's, it decouples into two quarter cars
when ``I = M a b``, and its linear model shows the wheelbase filter's zeros.

Independent references: the quarter car's own block and equations
(:func:`suspension_ctrl.blocks.quarter_car`, :func:`~suspension_ctrl.equations.plant_rhs`),
matrices derived by hand from Newton's laws, and the wheelbase filter's closed form
``1 +- exp(-j w L/v)``.
"""

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import suspension_ctrl as sc
from suspension_ctrl import equations as eq
from suspension_ctrl import vehicle as v
from suspension_ctrl.blocks import quarter_car
from suspension_ctrl.params import DamperVariation, QuarterCarParams
from suspension_ctrl.vehicle_params import Axle, HalfCarParams, mathworks_half_car


def cosine_bump(t, height=0.05, t0=0.2, length=0.1):
    """A raised-cosine bump and its exact rate (m, m/s): scalar and cheap for the solver."""
    s = (t - t0) / length
    if s <= 0.0 or s >= 1.0:
        return 0.0, 0.0
    w = 2.0 * math.pi / length
    return 0.5 * height * (1.0 - math.cos(w * (t - t0))), 0.5 * height * w * math.sin(w * (t - t0))


def nonlinear_half_car(**extra):
    """The MathWorks half car with every corner option of the quarter car switched on:
    cubic springs, a drifting front damper, tyre damping (and whatever ``extra`` adds)."""
    p = mathworks_half_car()
    front = dataclasses.replace(p.front, k2s=3e5, cs=DamperVariation(5000.0, 0.15, 0.5), **extra)
    rear = dataclasses.replace(p.rear, k2s=2e5, **extra)
    return p.replace(front=front, rear=rear)


def run_against_quarter_cars(p, T, road=cosine_bump, speed=10.0, rtol=1e-7):
    """Integrate the half car and the quarter cars of its corners as ONE ODE.

    One ODE, so one sequence of steps: an explicit Runge-Kutta method commutes with the
    linear map (heave, pitch) -> corner heights, so with the same steps the two solutions
    agree to rounding whatever the solver's tolerance, and the comparison sees the
    models' difference, not the integrator's error. Returns (t, half car states, front
    quarter car, rear quarter car, their outputs).
    """
    hc, qf, qr = v.half_car(p), quarter_car(p.corner("f")), quarter_car(p.corner("r"))
    tau = p.wheelbase / speed

    def inputs(t):
        zf, zdf = road(t)
        zr, zdr = road(t - tau)
        return [0.0, 0.0, zf, zr, zdf, zdr], [0.0, zf, zdf], [0.0, zr, zdr]

    def rhs(t, X):
        uh, uf, ur = inputs(t)
        return np.concatenate(
            [hc.dynamics(t, X[:8], uh), qf.dynamics(t, X[8:12], uf), qr.dynamics(t, X[12:], ur)]
        )

    sol = solve_ivp(rhs, (0.0, T), np.zeros(16), rtol=rtol, atol=1e-12, max_step=0.01)
    assert sol.status == 0, sol.message
    X = sol.y
    yh, yf, yr = [], [], []
    for k, t in enumerate(sol.t):
        uh, uf, ur = inputs(t)
        yh.append(hc.output(t, X[:8, k], uh))
        yf.append(qf.output(t, X[8:12, k], uf))
        yr.append(qr.output(t, X[12:, k], ur))
    return sol.t, X[:8], X[8:12], X[12:], np.array(yh).T, np.array(yf).T, np.array(yr).T


def _out(name):
    return v.HALF_CAR_OUTPUTS.index(name)


def assert_decoupled(p, T, **kw):
    t, xh, xf, xr, yh, yf, yr = run_against_quarter_cars(p, T, **kw)
    peak = np.abs(xf[0]).max()
    assert peak > 1e-3  # the road moved the car: the comparison is not of zeros
    # corner heights: front = heave - a pitch, rear = heave + b pitch (ISO 8855 pitch)
    pairs = [
        (xh[0] - p.a * xh[2], xf[0]),
        (xh[1] - p.a * xh[3], xf[1]),
        (xh[4], xf[2]),
        (xh[5], xf[3]),
        (xh[0] + p.b * xh[2], xr[0]),
        (xh[1] + p.b * xh[3], xr[1]),
        (xh[6], xr[2]),
        (xh[7], xr[3]),
    ]
    for k, (a, b) in enumerate(pairs):
        # 1e-9 of the peak: the bound; rounding alone leaves ~1e-14
        assert np.abs(a - b).max() <= 1e-9 * max(peak, np.abs(b).max()), k
    q_out = sc.blocks.PLANT_OUTPUTS
    for c, yq in (("f", yf), ("r", yr)):
        for name in ("body_acc", "susp_travel", "tyre_force"):
            ref = yq[q_out.index(name)]
            got = yh[_out(f"{name}_{c}")]
            assert np.abs(got - ref).max() <= 1e-9 * np.abs(ref).max(), (c, name)
    return t, xh, yh


def test_the_corner_is_the_quarter_cars_corner_bit_for_bit():
    # corner_rhs against plant_rhs (the quarter car's equation) on random states, with
    # every contact option: the corner forces are the same expressions
    q = dataclasses.replace(
        sc.params.realistic(), k2s=6e4, ct=70.0
    )  # unilateral tyre, stops, cubic spring
    corner = (q.mu, q.k1s, q.k2s, q.kt, q.ct, q.delta0, q.x_ur, *q.contact)
    rng = np.random.default_rng(23)
    for _ in range(200):
        x1, x2, x3, x4, u, z, zd = rng.normal(scale=[0.06, 0.5, 0.02, 1.0, 2000.0, 0.03, 0.5])
        cs = 1000.0 * (1 + 0.1 * rng.normal())
        ref = eq.plant_rhs(
            x1,
            x2,
            x3,
            x4,
            u,
            z,
            zd,
            cs,
            q.ms,
            q.mu,
            q.k1s,
            q.k2s,
            q.kt,
            q.ct,
            q.g,
            q.delta0,
            q.x_ur,
            *q.contact,
        )
        f_body, a_wheel = eq.corner_rhs(x1, x2, x3, x4, u, z, zd, cs, 0.0, corner, q.g)
        assert f_body / q.ms - q.g == ref[1]
        assert a_wheel == ref[3]
        _, tyre_ref = eq.plant_outputs(
            x1,
            x2,
            x3,
            x4,
            u,
            z,
            zd,
            cs,
            q.ms,
            q.mu,
            q.k1s,
            q.k2s,
            q.kt,
            q.ct,
            q.g,
            q.delta0,
            q.x_ur,
            *q.contact,
        )[1:]
        travel, tyre, defl = eq.corner_outputs(x1, x3, x4, z, zd, corner)
        assert travel == x1 - x3 and defl == x3 - z
        # in flight the quarter car writes -(ms + mu) g, the corner -kt xur: equal to rounding
        assert tyre == pytest.approx(tyre_ref, rel=1e-12, abs=1e-9)


def test_the_mathworks_preset_sags_as_its_data_file_says():
    # sldemo_suspdat.m's initial state x0 is the body's static equilibrium, -0.1201224... m:
    # both corners' static spring deflections are that sag (M g / (2 kf + 2 kr) with the
    # lever rule), a published number the preset must reproduce
    p = mathworks_half_car()
    for c in "fr":
        assert p.corner(c).delta0 == pytest.approx(-1.201224489795918e-001, rel=1e-13)


def test_rest_is_the_static_equilibrium_with_every_option():
    p = nonlinear_half_car(unilateral_tyre=True, travel_max=0.08)
    xdot = v.half_car(p).dynamics(0.0, np.zeros(8), np.zeros(6))
    # accelerations of ~10 m/s^2 terms cancelling: rounding of a few 1e-15
    assert np.abs(xdot).max() < 1e-12
    # and the static loads are the body's weight shared by the lever rule
    f, r = p.corner("f"), p.corner("r")
    assert f.ms + r.ms == pytest.approx(p.M, rel=1e-15)
    assert f.ms * p.a == pytest.approx(r.ms * p.b, rel=1e-15)


def test_decoupled_half_car_is_two_quarter_cars():
    # I = M a b: cubic springs, a drifting damper, tyre damping; the rear meets the bump
    # L/v later (10 m/s)
    assert_decoupled(nonlinear_half_car().decoupled(), T=2.0)


@pytest.mark.slow  # 30 s of three plants in Python: about 10 s
def test_decoupled_half_car_is_two_quarter_cars_over_30_s_with_contact():
    # a 12 cm bump: lift-off of the unilateral tyre and the stops; 30 s (the drift of
    # cs(t) runs 15 periods)
    p = nonlinear_half_car(unilateral_tyre=True, travel_max=0.03).decoupled()
    t, xh, yh = assert_decoupled(p, T=30.0, road=lambda t: cosine_bump(t, 0.12, 0.2, 0.08))
    static = (p.corner("f").ms + p.front.mu) * p.g
    assert yh[_out("tyre_force_f")].min() == pytest.approx(-static, rel=1e-9)  # flight
    assert np.abs(yh[_out("susp_travel_f")]).max() > 0.03  # the stop was reached


def test_without_the_condition_the_half_car_is_not_two_quarter_cars():
    # the negative control: the preset's own inertia (2100 != M a b = 1296 kg m^2)
    p = nonlinear_half_car()
    t, xh, xf, xr, *_ = run_against_quarter_cars(p, T=1.0)
    assert np.abs(xh[0] - p.a * xh[2] - xf[0]).max() > 1e-2 * np.abs(xf[0]).max()
    assert np.abs(xh[0] + p.b * xh[2] - xr[0]).max() > 1e-2 * np.abs(xr[0]).max()


def test_linear_model_is_the_hand_derived_one():
    # linear springs: Newton's laws by hand in (heave z, pitch th, wheels w_f, w_r)
    p = mathworks_half_car()
    sys = v.linearize(p)
    M, inertia, a, b = p.M, p.I_pitch, p.a, p.b
    kf, kr, cf, cr = p.front.k1s, p.rear.k1s, p.front.cs, p.rear.cs
    mf, mr, tf, tr, ctf, ctr = p.front.mu, p.rear.mu, p.front.kt, p.rear.kt, p.front.ct, p.rear.ct
    A = np.zeros((8, 8))
    # heave: M z'' = -kf (z - a th - wf) - kr (z + b th - wr) - c.. (velocities)
    A[0, 1] = A[2, 3] = A[4, 5] = A[6, 7] = 1.0
    A[1] = np.array([-(kf + kr), -(cf + cr), a * kf - b * kr, a * cf - b * cr, kf, cf, kr, cr]) / M
    A[3] = (
        np.array(
            [
                a * kf - b * kr,
                a * cf - b * cr,
                -(a * a * kf + b * b * kr),
                -(a * a * cf + b * b * cr),
                -a * kf,
                -a * cf,
                b * kr,
                b * cr,
            ]
        )
        / inertia
    )
    A[5] = np.array([kf, cf, -a * kf, -a * cf, -(kf + tf), -(cf + ctf), 0, 0]) / mf
    A[7] = np.array([kr, cr, b * kr, b * cr, 0, 0, -(kr + tr), -(cr + ctr)]) / mr
    # central differences of linear forces: exact but for rounding (~1e-10 relative)
    assert np.allclose(sys.A, A, rtol=1e-8, atol=1e-8 * np.abs(A).max())
    B = sys.B
    col = v.HALF_CAR_INPUTS.index
    assert B[1, col("u_f")] == pytest.approx(1 / M, rel=1e-8)
    assert B[3, col("u_f")] == pytest.approx(-a / inertia, rel=1e-8)
    assert B[5, col("u_f")] == pytest.approx(-1 / mf, rel=1e-8)
    assert B[7, col("zr_r")] == pytest.approx(tr / mr, rel=1e-8)
    assert B[5, col("zrdot_f")] == pytest.approx(ctf / mf, rel=1e-8)


def test_seat_acceleration_is_the_rigid_body_point():
    p = mathworks_half_car().replace(seat_x=0.4)
    sys = v.half_car(p)
    rng = np.random.default_rng(5)
    x, u = rng.normal(scale=0.01, size=8), rng.normal(scale=[500, 500, 0.01, 0.01, 0.1, 0.1])
    y = sys.output(0.0, x, u)
    assert y[_out("seat_acc")] == pytest.approx(
        y[_out("heave_acc")] - 0.4 * y[_out("pitch_acc")], rel=1e-12
    )
    # the corner's body acceleration is d/dt of its velocity output
    xdot = sys.dynamics(0.0, x, u)
    assert y[_out("body_acc_f")] == pytest.approx(xdot[1] - p.a * xdot[3], rel=1e-12)


# ---- the wheelbase filter ------------------------------------------------------------


def symmetric_half_car():
    """a = b and identical axles: heave sees only (zr_f + zr_r)/2, pitch only the difference."""
    p = mathworks_half_car()
    return p.replace(a=1.05, b=1.05, rear=p.front, I_pitch=2100.0)


def road_response(sys, output, f, tau):
    """Frequency response from one road profile to ``output``: the front sees it now, the
    rear ``tau`` s later (the delay as the factor exp(-j w tau)); z and zdot = j w z."""
    j = sys.output_labels.index(output)
    col = sys.input_labels.index
    out = []
    for fk in np.atleast_1d(f):
        s = 2j * np.pi * fk
        G = np.asarray(sys(s))
        hf = G[j, col("zr_f")] + s * G[j, col("zrdot_f")]
        hr = G[j, col("zr_r")] + s * G[j, col("zrdot_r")]
        out.append((hf, hr, hf + np.exp(-s * tau) * hr))
    return np.array(out).T


@pytest.mark.parametrize("output", ["heave_acc", "heave"])
def test_heave_has_the_wheelbase_filters_zeros(output):
    p, speed = symmetric_half_car(), 10.0
    L = p.wheelbase
    tau = L / speed
    sys = v.linearize(p)
    f_grid = np.linspace(0.2, 30.0, 400)
    hf, hr, h = road_response(sys, output, f_grid, tau)
    # the symmetric car: the axles' paths are equal, so H = Hf (1 + exp(-j w tau)),
    # |H| = |Hf + Hr| |cos(pi f tau)| at every frequency
    assert np.allclose(hf, hr, rtol=1e-8)
    pred = np.abs(hf + hr) * np.abs(np.cos(np.pi * f_grid * tau))
    assert np.allclose(np.abs(h), pred, rtol=1e-7, atol=1e-9 * np.abs(h).max())
    # the zeros at f = (2k + 1) v / (2 L)
    zeros = (2 * np.arange(4) + 1) * speed / (2 * L)
    *_, hz = road_response(sys, output, zeros, tau)
    # 1e-8 of the peak: the linear model's rounding (central differences, ~1e-10)
    assert np.abs(hz).max() <= 1e-8 * np.abs(h).max()
    # and between them the response is not small (the zeros are the filter's)
    *_, hm = road_response(sys, output, np.arange(1, 4) * speed / L, tau)
    assert np.abs(hm).min() > 1e-3 * np.abs(h).max()


@pytest.mark.parametrize("output", ["pitch_acc", "pitch"])
def test_pitch_has_the_wheelbase_filters_zeros(output):
    p, speed = symmetric_half_car(), 10.0
    L = p.wheelbase
    tau = L / speed
    sys = v.linearize(p)
    f_grid = np.linspace(0.2, 30.0, 400)
    hf, hr, h = road_response(sys, output, f_grid, tau)
    assert np.allclose(hf, -hr, rtol=1e-8)  # the axles pitch the body in opposite senses
    pred = np.abs(hf - hr) * np.abs(np.sin(np.pi * f_grid * tau))
    assert np.allclose(np.abs(h), pred, rtol=1e-7, atol=1e-9 * np.abs(h).max())
    zeros = np.arange(1, 5) * speed / L  # f = k v / L
    *_, hz = road_response(sys, output, zeros, tau)
    assert np.abs(hz).max() <= 1e-8 * np.abs(h).max()
    *_, hm = road_response(sys, output, (2 * np.arange(3) + 1) * speed / (2 * L), tau)
    assert np.abs(hm).min() > 1e-3 * np.abs(h).max()


def test_a_road_sine_at_the_heave_zero_leaves_the_body_still_in_heave():
    # time domain: the linear model driven by a sine with the rear input delayed by L/v
    p, speed = symmetric_half_car(), 10.0
    tau = p.wheelbase / speed
    sys = v.linearize(p)
    t = np.arange(0.0, 8.0, 2e-3)

    def heave_amplitude(f):
        w = 2 * np.pi * f
        zf, zr = np.sin(w * t), np.sin(w * (t - tau)) * (t >= tau)
        dzf, dzr = w * np.cos(w * t), w * np.cos(w * (t - tau)) * (t >= tau)
        U = np.vstack([0 * t, 0 * t, zf, zr, dzf, dzr]) * 0.01
        y = np.asarray(sys_forced(sys, t, U).outputs)[v.HALF_CAR_OUTPUTS.index("heave")]
        return np.abs(y[t > 6.0]).max()  # after the transient (slowest mode ~0.3 s)

    f0 = speed / (2 * p.wheelbase)
    # the steady state is 0: what is left is the decayed transient, < 1e-3 of the in-phase
    assert heave_amplitude(f0) < 1e-3 * heave_amplitude(2 * f0)


def sys_forced(sys, t, U):
    import control as ct

    return ct.forced_response(sys, t, U)


# ---- errors ---------------------------------------------------------------------------


def test_errors_say_what_was_received():
    with pytest.raises(sc.ParameterTypeError, match="needs a HalfCarParams; received str"):
        v.half_car("mathworks")
    with pytest.raises(sc.ParameterError, match="HalfCarParams.M must be > 0"):
        HalfCarParams(M=-1.0)
    with pytest.raises(sc.ParameterError, match="HalfCarParams.a must be > 0"):
        mathworks_half_car().replace(a=0.0)
    with pytest.raises(sc.ParameterTypeError, match="front must be an Axle; received"):
        HalfCarParams(front=QuarterCarParams())
    with pytest.raises(sc.ParameterError, match="corner must be one of 'f', 'r'; received 'x'"):
        mathworks_half_car().corner("x")
    with pytest.raises(sc.ParameterError, match="unknown HalfCarParams field"):
        mathworks_half_car().replace(mass=3.0)
    with pytest.raises(sc.ParameterError, match="Axle: QuarterCarParams.kt must be > 0"):
        Axle(kt=0.0)
    with pytest.raises(sc.ParameterError, match="wheels must be an int >= 1; received 0"):
        Axle.from_quarter_car(sc.params.lin_kanellakopoulos(), wheels=0)
    with pytest.raises(sc.ParameterTypeError, match="needs a QuarterCarParams; received"):
        Axle.from_quarter_car(mathworks_half_car())
    with pytest.raises(sc.ParameterTypeError, match="general cs.t. .* cannot be scaled"):
        Axle.from_quarter_car(sc.params.lin_kanellakopoulos().replace(cs=lambda t: 900.0), 2)
    with pytest.raises(sc.ParameterError, match="eps must be a positive finite number"):
        v.linearize(mathworks_half_car(), eps=0.0)
    with pytest.raises(sc.ParameterTypeError, match="HalfCarParams or FullCarParams; received"):
        v.linearize(sc.params.lin_kanellakopoulos())
    with pytest.raises(sc.ParameterTypeError, match="float or DamperVariation damper"):
        v.linearize(mathworks_half_car().replace(front=Axle(cs=lambda t: 1000.0)))


def test_axle_from_the_quarter_car_lumps_two_wheels():
    q = sc.params.lin_kanellakopoulos()
    ax = Axle.from_quarter_car(q, wheels=2)
    assert (ax.mu, ax.k1s, ax.k2s, ax.kt, ax.ct) == (118.0, 2 * q.k1s, 2 * q.k2s, 2 * q.kt, 140.0)
    assert ax.cs == DamperVariation(2000.0, 0.15, 0.5)
    # two wheels under twice the load sag as one under one: the same static deflections
    assert ax.quarter_car(2 * q.ms).delta0 == pytest.approx(q.delta0, rel=1e-12)
    assert ax.quarter_car(2 * q.ms).x_ur == pytest.approx(q.x_ur, rel=1e-12)


@pytest.mark.slow  # numba compiles four functions: about 10 s
def test_the_equations_compile_and_agree_with_the_blocks_bit_for_bit():
    # engine-ready: the half- and full-car equations compile with numba (as the batch
    # engine's kernels would call them) and give the python-control blocks' numbers
    import numba

    from suspension_ctrl.vehicle_params import mathworks_full_car

    @numba.njit
    def half(x, u, cs, body, front, rear):
        d = eq.half_car_rhs(x, u[0], u[1], u[2], u[3], u[4], u[5], cs[0], cs[1], body, front, rear)
        y = eq.half_car_outputs(
            x, u[0], u[1], u[2], u[3], u[4], u[5], cs[0], cs[1], body, front, rear, 0.0
        )
        return d, y

    @numba.njit
    def full(x, u, cs, body, front, rear):
        d = eq.full_car_rhs(x, u[0:4], u[4:8], u[8:12], cs, body, front, rear)
        y = eq.full_car_outputs(x, u[0:4], u[4:8], u[8:12], cs, body, front, rear, 0.0, 0.0)
        return d, y

    rng = np.random.default_rng(11)
    p = nonlinear_half_car(unilateral_tyre=True, travel_max=0.02)
    x, u = rng.normal(scale=0.02, size=8), rng.normal(scale=[500] * 2 + [0.02] * 2 + [0.3] * 2)
    d, y = half(x, u, np.array([p.front.cs(0.0), p.rear.cs]), p.body, *p.corner_tuples())
    blk = v.half_car(p)
    assert np.array_equal(np.array(d), blk.dynamics(0.0, x, u))
    assert np.array_equal(np.array(y), blk.output(0.0, x, u)[8:])
    q = mathworks_full_car().replace(k_arb_f=2e4, k_arb_r=1e4)
    x, u = rng.normal(scale=0.02, size=14), rng.normal(scale=[500] * 4 + [0.02] * 4 + [0.3] * 4)
    cs = np.array([2500.0, 2500.0, 2000.0, 2000.0])
    d, y = full(x, u, cs, q.body, *q.corner_tuples())
    blk = v.full_car(q)
    assert np.array_equal(np.array(d), blk.dynamics(0.0, x, u))
    assert np.array_equal(np.array(y), blk.output(0.0, x, u)[14:])


# ---- a quarter-car controller per corner ----------------------------------------------


def per_corner_smc_dob(p, S=5.0, K=15.0, L=50.0):
    """The half car with the quarter car's SMC + DOB blocks on each corner, connected by
    name (corner ``c``'s ``x1_c, x2_c`` into the blocks' ``x1, x2``, their ``u`` into
    ``u_c``), each designed on its corner's quarter car (``gm = 1/ms_c``)."""
    import control as ct

    from suspension_ctrl.blocks import disturbance_observer, smc_controller

    blocks, conns = [v.half_car(p)], []
    for c in v.HALF_CAR_CORNERS:
        gm = p.corner(c).gm
        blocks += [
            smc_controller(S, K=K, gm=gm, name=f"smc_{c}"),
            disturbance_observer(S, L, gm=gm, name=f"dob_{c}"),
        ]
        for blk in ("smc", "dob"):
            conns += [[f"{blk}_{c}.x1", f"half_car.x1_{c}"], [f"{blk}_{c}.x2", f"half_car.x2_{c}"]]
        conns += [
            [f"smc_{c}.ehat", f"dob_{c}.ehat"],
            [f"dob_{c}.u", f"smc_{c}.u"],
            [f"half_car.u_{c}", f"smc_{c}.u"],
        ]
    roads = [f"half_car.{k}_{c}" for k in ("zr", "zrdot") for c in v.HALF_CAR_CORNERS]
    # params={}: python-control merges the blocks' params into one namespace (the last
    # block's gm would win for both corners); an empty global dict keeps each block's own
    return ct.interconnect(
        blocks,
        connections=conns,
        inplist=roads,
        inputs=[r.split(".")[1] for r in roads],
        outlist=["smc_f.u", "smc_r.u"],
        outputs=["u_f", "u_r"],
        params={},
        warn_duplicate=False,
    )


def _loop_states(loop, p, X):
    """The two quarter-car loops' states (x1..x4, dhat) from the half-car loop's."""
    i = loop.state_labels.index
    h = {n: X[i(f"half_car_{n}")] for n in v.HALF_CAR_STATES}
    f = [
        h["heave"] - p.a * h["pitch"],
        h["heave_vel"] - p.a * h["pitch_vel"],
        h["x3_f"],
        h["x4_f"],
        X[i("dob_f_dhat")],
    ]
    r = [
        h["heave"] + p.b * h["pitch"],
        h["heave_vel"] + p.b * h["pitch_vel"],
        h["x3_r"],
        h["x4_r"],
        X[i("dob_r_dhat")],
    ]
    return np.array(f), np.array(r)


def test_per_corner_smc_dob_on_the_decoupled_half_car_is_the_quarter_cars_loop():
    # the vector fields agree at random states: the half-car loop's corner rates are the
    # quarter-car loops' (smc_dob_loop, the paper's loop on each corner's quarter car)
    import warnings

    p = nonlinear_half_car().decoupled()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # the plant's outputs left unused
        loop = per_corner_smc_dob(p)
    qf, qr = (sc.blocks.smc_dob_loop(p.corner(c), S=5.0, K=15.0, L=50.0) for c in "fr")
    rng = np.random.default_rng(3)
    for _ in range(20):
        X = rng.normal(scale=[0.02, 0.2, 0.01, 0.1, 0.01, 0.5, 0.01, 0.5, 5.0, 5.0])
        z = rng.normal(scale=[0.02, 0.02, 0.3, 0.3])  # zr_f, zr_r, zrdot_f, zrdot_r
        t = float(rng.uniform(0, 2))
        d = loop.dynamics(t, X, z)
        xf, xr = _loop_states(loop, p, X)
        df, dr = qf.dynamics(t, xf, [z[0], z[2]]), qr.dynamics(t, xr, [z[1], z[3]])
        gf, gr = _loop_states(loop, p, d)  # the same linear map takes rates to rates
        assert np.allclose(gf, df, rtol=1e-10, atol=1e-10 * np.abs(df).max())
        assert np.allclose(gr, dr, rtol=1e-10, atol=1e-10 * np.abs(dr).max())
        u = loop.output(t, X, z)
        assert u[0] == pytest.approx(qf.output(t, xf, [z[0], z[2]])[qf.output_labels.index("u")])


@pytest.mark.slow  # the interconnected loops in Python: about 6 s
def test_per_corner_smc_dob_run_equals_the_quarter_cars_loops():
    import warnings

    p = nonlinear_half_car().decoupled()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        loop = per_corner_smc_dob(p)
    qf, qr = (sc.blocks.smc_dob_loop(p.corner(c), S=5.0, K=15.0, L=50.0) for c in "fr")
    tau = p.wheelbase / 10.0

    def rhs(t, X):
        (zf, zdf), (zr, zdr) = cosine_bump(t), cosine_bump(t - tau)
        return np.concatenate(
            [
                loop.dynamics(t, X[:10], [zf, zr, zdf, zdr]),
                qf.dynamics(t, X[10:15], [zf, zdf]),
                qr.dynamics(t, X[15:], [zr, zdr]),
            ]
        )

    sol = solve_ivp(rhs, (0.0, 1.0), np.zeros(20), rtol=1e-7, atol=1e-12, max_step=0.01)
    assert sol.status == 0
    xf, xr = _loop_states(loop, p, sol.y[:10])
    for mine, ref in ((xf, sol.y[10:15]), (xr, sol.y[15:])):
        peak = np.abs(ref[0]).max()
        assert peak > 1e-3
        assert np.abs(mine - ref).max(axis=1)[0] <= 1e-9 * peak  # body height
        assert np.abs(mine[4] - ref[4]).max() <= 1e-9 * np.abs(ref[4]).max()  # dhat
