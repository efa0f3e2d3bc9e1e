"""The batch engine's compiled kernels (numba): RK4 over blocks of :data:`LANES` designs
held as structure-of-arrays lanes, and the one-design hardware path.

They integrate :func:`suspension_ctrl.equations.loop_rhs_cs` (with an actuator
:func:`~suspension_ctrl.equations.hardware_loop_rhs`), the same scalar functions the
python-control blocks call, and fold the metrics of :mod:`suspension_ctrl.metrics` into
the same pass.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba.extending import register_jitable

from .. import components, hardware, metrics, params, surfaces
from .. import equations as eq
from ..components import LTI_MAX_STATES, LTI_SIZE
from ..metrics import (
    N_RECORDS,
    N_SUMS,
    SETTLE_BAND,
    WK_ORDER,
    finish_metrics,
    mtvv_window,
    record_lanes,
)
from . import layout
from .compile import cache_on_sources
from .layout import (
    ACT_FIRST_ORDER,
    ACT_HYDRAULIC,
    ACT_IDEAL,
    ACT_VARIABLE_DAMPER,
    CTRL_LTI,
    CTRL_SMC,
    DS_DHAT,
    HW_ALPHA,
    HW_AREA,
    HW_F_MAX,
    HW_GAMMA,
    HW_IDX,
    HW_K_AW,
    HW_K_I,
    HW_K_P,
    HW_K_VEL,
    HW_P_RELIEF,
    HW_P_S,
    HW_V_MAX,
    HW_W,
    HW_X0,
    HWR,
    HWX,
    LANE_IDX,
    LANES,
    LTI_A,
    LTI_B,
    LTI_C,
    LTI_D,
    MODE_CUBIC,
    MODE_FIRST_ORDER,
    MODE_HYDRAULIC,
    MODE_IDEAL_SAMPLED,
    MODE_LINEAR,
    MODE_LTI,
    MODE_TANH,
    MODE_VARIABLE_DAMPER,
    N_DIGITAL,
    N_LANE_ROWS,
    N_SENSORS,
    ROW,
    SMC,
    SMC_SIZE,
    SMC_SUMS,
    SMC_WK,
    C,
)

__all__: list[str] = []

_FAST = {"nsz", "arcp", "contract", "afn", "reassoc"}  # no nnan/ninf: NaN checks stay


@register_jitable
def _rk4(
    y1,
    y2,
    y3,
    y4,
    y5,
    a1,
    a2,
    a3,
    a4,
    a5,
    h,
    zb,
    zdb,
    csb,
    zc,
    zdc,
    csc,
    ms,
    mu,
    k1s,
    k2s,
    kt,
    ctr,
    g,
    d0,
    xr,
    kind,
    S,
    b,
    c,
    K,
    kst,
    phi,
    gm,
    umax,
    l1,
    l3,
    use_ctrl,
    use_obs,
    m3,
    c4,
    gmu,
    contact,
):  # pragma: no cover  (compiled)
    """One classical RK4 step of equations.loop_rhs_cs; ``a*`` is the slope at the start
    (already evaluated for the outputs), the inputs are given at t + h/2 and t + h;
    ``contact`` the plant's contact options (``equations.NO_CONTACT``'s order)."""
    hh = 0.5 * h
    b1, b2, b3, b4, b5, _u = eq.loop_rhs_cs(
        y1 + hh * a1,
        y2 + hh * a2,
        y3 + hh * a3,
        y4 + hh * a4,
        y5 + hh * a5,
        zb,
        zdb,
        csb,
        ms,
        mu,
        k1s,
        k2s,
        kt,
        ctr,
        g,
        d0,
        xr,
        kind,
        (S, b, c, m3, c4),
        K,
        kst,
        phi,
        gm,
        gmu,
        umax,
        l1,
        l3,
        use_ctrl,
        use_obs,
        contact,
    )
    p1, p2, p3, p4, p5, _u = eq.loop_rhs_cs(
        y1 + hh * b1,
        y2 + hh * b2,
        y3 + hh * b3,
        y4 + hh * b4,
        y5 + hh * b5,
        zb,
        zdb,
        csb,
        ms,
        mu,
        k1s,
        k2s,
        kt,
        ctr,
        g,
        d0,
        xr,
        kind,
        (S, b, c, m3, c4),
        K,
        kst,
        phi,
        gm,
        gmu,
        umax,
        l1,
        l3,
        use_ctrl,
        use_obs,
        contact,
    )
    e1, e2, e3, e4, e5, _u = eq.loop_rhs_cs(
        y1 + h * p1,
        y2 + h * p2,
        y3 + h * p3,
        y4 + h * p4,
        y5 + h * p5,
        zc,
        zdc,
        csc,
        ms,
        mu,
        k1s,
        k2s,
        kt,
        ctr,
        g,
        d0,
        xr,
        kind,
        (S, b, c, m3, c4),
        K,
        kst,
        phi,
        gm,
        gmu,
        umax,
        l1,
        l3,
        use_ctrl,
        use_obs,
        contact,
    )
    h6 = h / 6.0
    return (
        y1 + h6 * (a1 + 2.0 * b1 + 2.0 * p1 + e1),
        y2 + h6 * (a2 + 2.0 * b2 + 2.0 * p2 + e2),
        y3 + h6 * (a3 + 2.0 * b3 + 2.0 * p3 + e3),
        y4 + h6 * (a4 + 2.0 * b4 + 2.0 * p4 + e4),
        y5 + h6 * (a5 + 2.0 * b5 + 2.0 * p5 + e5),
    )


@register_jitable
def _road_at(road_z, road_zd, cs_tab, r, di, j2, tau, h, c0):  # pragma: no cover  (compiled)
    """Road (cubic Hermite from z and its exact slope) and damper (linear) at t_j + tau."""
    dlt = 0.5 * h
    j = j2 + min(int(tau / dlt), 1)
    s = (tau - (j - j2) * dlt) / dlt
    z0, z1 = road_z[r, j], road_z[r, j + 1]
    m0, m1 = road_zd[r, j] * dlt, road_zd[r, j + 1] * dlt
    s2 = s * s
    s3 = s2 * s
    z = (
        (2 * s3 - 3 * s2 + 1) * z0
        + (s3 - 2 * s2 + s) * m0
        + (-2 * s3 + 3 * s2) * z1
        + (s3 - s2) * m1
    )
    zd = (
        (6 * s2 - 6 * s) * z0
        + (3 * s2 - 4 * s + 1) * m0
        + (-6 * s2 + 6 * s) * z1
        + (3 * s2 - 2 * s) * m1
    ) / dlt
    cs = c0 * (cs_tab[di, j] + s * (cs_tab[di, j + 1] - cs_tab[di, j]))
    return z, zd, cs


#: The variable damper's kink test: a (sub)step over which its command's second
#: difference across the RK4 stages (``tau_c d(dc)/dt + dc`` at ``t``, ``t + h/2`` twice
#: and ``t + h``: ``|c_a + c_d - c_b - c_c|``) exceeds this fraction of ``c_max - c_min``
#: is redone, its substeps halved until it does not. The clipped command jumps where the
#: travel rate turns (``|x2 - x4| = v_dead``) and bends sharply beside it (``-u_d/v``
#: meets the clip); RK4 across either drops to first or second order, while a command
#: that changes linearly (the lag) leaves the difference at 0. Measured with python RK4 of
#: the python-control blocks on the 5 cm step (peak x1 error against python-control at
#: rtol 1e-10; clipped skyhook / SMC + DOB / H-infinity): 0.02 leaves 1.4e-6 / 1.9e-6 /
#: 2.5e-7, 0.005 1.0e-7 / 4.6e-7 / 1.5e-7, 0.002 7.1e-8 / 4.6e-7 / 2.3e-7 with 6-15 steps
#: redone of 1650; the command's spread instead (its range over the stages) needed 10x
#: as many steps redone for the same.
DAMPER_KINK = 0.002
#: The shortest substep of a halving, as a fraction of the step: a jump of the command is
#: bracketed to it, and its first-order error scales with it (2^-20 of 0.33 ms: a dc error
#: of some 1e-4 N s/m per jump; the errors above are the same at 2^-30, and at 2^-14
#: skyhook's is 1.6x; a jump costs two trial substeps per halving).
MIN_SUBSTEP = 2.0**-20
_HW_C_MIN, _HW_C_MAX, _HW_TAU_C = (layout.ACT_PARAMS.index(k) for k in ("c_min", "c_max", "tau_c"))


@register_jitable
def _damper_kink(act, HW):  # pragma: no cover  (compiled)
    """The variable damper's ``(tau_c, largest second difference of its command a (sub)step
    keeps)``, :data:`DAMPER_KINK` of its range; ``(0, inf)`` for the other actuators."""
    if act != ACT_VARIABLE_DAMPER:
        return 0.0, math.inf
    return HW[_HW_TAU_C], DAMPER_KINK * (HW[_HW_C_MAX] - HW[_HW_C_MIN])


@register_jitable
def _command_bend(tau, hs, ka, kb, kc, kd):  # pragma: no cover  (compiled)
    """The second difference of the variable damper's command over an RK4 (sub)step of
    ``hs`` s from its four stages' ``d(dc)/dt`` (``ka .. kd``): the command at a stage is
    ``c_min + dc + tau d(dc)/dt``, the stages' ``dc`` are ``dc0``, ``dc0 + hs/2 ka``,
    ``dc0 + hs/2 kb`` and ``dc0 + hs kc``; N s/m."""
    return abs(tau * (ka + kd - kb - kc) + hs * kc - 0.5 * hs * (ka + kb))


# the package's own laws, inlined at numba IR level into the lane loops: only inlined
# code is vectorised across the loop over designs (called, it stays scalar)
_law = numba.njit(inline="always", fastmath=_FAST, error_model="numpy")(eq.loop_rhs_cs)
_plant = numba.njit(inline="always", fastmath=_FAST, error_model="numpy")(eq.plant_rhs)
_outputs = numba.njit(inline="always", fastmath=_FAST, error_model="numpy")(eq.plant_outputs)
_sigma = numba.njit(inline="always", fastmath=_FAST, error_model="numpy")(eq.sliding_variable)
_contact = numba.njit(inline="always", fastmath=_FAST, error_model="numpy")(eq.contact_state)
_record = numba.njit(inline="always", fastmath=_FAST, error_model="numpy")(record_lanes)
_hwlaw = numba.njit(inline="always", fastmath=_FAST, error_model="numpy")(eq.hardware_loop_rhs)


def _make_actuator_tuple():  # one entry per actuator parameter (layout.ACT_PARAMS)
    src = ", ".join(f"p[i[{k}]]" for k in range(len(layout.ACT_PARAMS)))
    code = f"def _actuator_tuple(p):\n    i = HW_IDX\n    return ({src},)\n"
    ns: dict[str, object] = {"HW_IDX": HW_IDX}
    exec(code, ns)  # a tuple's length is a type in numba: written out, from the layout
    fn = ns["_actuator_tuple"]
    assert callable(fn)
    fn.__doc__ = "A table row's actuator parameters as ``equations.hardware_loop_rhs``'s ``hw``."
    return register_jitable(fn)


_actuator_tuple = _make_actuator_tuple()


@register_jitable
def _gather_into(Pb, P, rows, delta0, xur):  # pragma: no cover  (compiled)
    """Write the block's parameters as lanes: row j of ``Pb`` is column ``_LANE_COLS[j]``,
    then delta0, x_ur and the static tyre load."""
    for q in range(rows.size):
        i = rows[q]
        for j in range(LANE_IDX.size):
            Pb[j, q] = P[i, LANE_IDX[j]]
        Pb[ROW.delta0, q] = delta0[i]
        Pb[ROW.xur, q] = xur[i]
        Pb[ROW.static, q] = (P[i, C.ms] + P[i, C.mu]) * P[i, C.g]  # static tyre load


@register_jitable
def _gather(P, rows, delta0, xur):  # pragma: no cover  (compiled)
    """The block's parameters as lanes (:func:`_gather_into`), in a new array."""
    Pb = np.empty((N_LANE_ROWS, rows.size))
    _gather_into(Pb, P, rows, delta0, xur)
    return Pb


@numba.njit(inline="always")
def _row(B, j):  # pragma: no cover  (compiled)
    """Row ``j`` of a block's workspace: :data:`LANES` values at a constant offset."""
    return B[j * LANES : (j + 1) * LANES]


@numba.njit(inline="always")
def _rows(B, j, n):  # pragma: no cover  (compiled)
    """Rows ``j .. j + n - 1`` of a block's workspace as an (n, :data:`LANES`) array."""
    return B[j * LANES : (j + n) * LANES].reshape((n, LANES))


@numba.njit(inline="always")
def _contact_options(contact, Pb):  # pragma: no cover  (compiled)
    """The block's contact options in ``equations.NO_CONTACT``'s order, scalars of the
    block (``engine.run._blocks`` groups rows by them) from its lanes ``Pb``; with
    ``contact`` false (a constant of the compiled kernel), ``NO_CONTACT`` itself: the
    compiler then folds the contact's terms and tests away."""
    if contact:
        return (
            Pb[ROW.unilateral_tyre, 0],
            Pb[ROW.travel_max, 0],
            Pb[ROW.k_stop, 0],
            Pb[ROW.k3_stop, 0],
        )
    return eq.NO_CONTACT


@register_jitable
def _finish_block(rows, st, SUMS, rec, nout, dt, metrics, status):  # pragma: no cover
    for q in range(rows.size):
        i = rows[q]
        status[i] = st[q]
        if st[q] != 0:
            for j in range(metrics.shape[1]):
                metrics[i, j] = np.nan
        else:
            finish_metrics(SUMS[:, q], rec[:, :, q], nout, dt, SETTLE_BAND, metrics[i])


@numba.njit(inline="always", fastmath=_FAST, error_model="numpy")
def _smc_block(
    kind,
    contact,
    P,
    rows,
    delta0,
    xur,
    road_z,
    road_zd,
    cs_tab,
    r,
    di,
    h,
    nsteps,
    decim,
    nsub,
    Ad,
    Bd,
    Cd,
    Dd,
    xbound,
    metrics,
    status,
    traj,
    keep_idx,
):  # pragma: no cover  (compiled)
    """RK4 of the SMC (+ DOB) or passive loop, ``equations.loop_rhs_cs``, over a block of
    designs in lanes, with the metrics folded in the same pass.

    Each step is one vectorised loop over the lanes (four RK4 stages, the kink and the
    divergence tests) that writes the state before and after the step and the force at
    its start (the first stage's, which the sample records). The rare lanes whose step crossed a
    kink of ``sat(sigma/phi)`` are then redone one by one in ``nsub`` substeps, exactly as
    a single design would be; whether ``|sigma| > phi`` is a function of the state, so
    nothing else is carried between steps.

    ``contact`` (a constant of the compiled kernel) is whether the block's plant has any
    contact option (the unilateral tyre, end stops); without, the kernel is compiled
    with today's plant (``equations.NO_CONTACT``) and none of the contact's tests.
    """
    w = LANES  # every block is full (padded), so the lane loops have a constant count
    assert rows.size == LANES
    nout = nsteps // decim + 1
    # every lane array is a row of one workspace at a constant offset: the compiler then
    # proves them disjoint, and the lane loops need no runtime aliasing checks
    B = np.zeros(SMC_SIZE * LANES)
    Pb = _rows(B, 0, N_LANE_ROWS)
    _gather_into(Pb, P, rows, delta0, xur)
    ms, mu, k1s, k2s = _row(B, ROW.ms), _row(B, ROW.mu), _row(B, ROW.k1s), _row(B, ROW.k2s)
    kt, ctr, g, c0 = _row(B, ROW.kt), _row(B, ROW.ct), _row(B, ROW.g), _row(B, ROW.c0)
    gm, S, b, c = _row(B, ROW.gm), _row(B, ROW.S), _row(B, ROW.b), _row(B, ROW.c)
    m3, c4, gmu = _row(B, ROW.m3), _row(B, ROW.c4), _row(B, ROW.gmu)
    K, kst, phi, umax = _row(B, ROW.K), _row(B, ROW.kst), _row(B, ROW.phi), _row(B, ROW.u_max)
    l1, l3 = _row(B, ROW.l1), _row(B, ROW.l3)
    uc, uo = _row(B, ROW.use_ctrl), _row(B, ROW.use_obs)
    d0, xr, static = _row(B, ROW.delta0), _row(B, ROW.xur), _row(B, ROW.static)
    # the plant's contact options (equations.NO_CONTACT's order), scalars of the block
    # (engine.run._blocks groups by them: four more arrays read in the lane loops cost
    # their vectorisation); a block without them skips the test of a contact change
    lt, tm, ks, k3s = _contact_options(contact, Pb)
    # the samples' outputs read them at run time in either kernel: folded, the compiler
    # regroups the body's acceleration differently (a last bit, measured), and they must
    # be the same bits with and without the options where these do nothing
    olt, otm, oks, ok3s = _contact_options(True, Pb)
    touch = (lt != 0.0) | (tm < math.inf)
    stops = tm < math.inf  # the reducer's stop sums (0 without stops)
    x1, x2, x3, x4, x5 = (
        _row(B, SMC.x1),
        _row(B, SMC.x2),
        _row(B, SMC.x3),
        _row(B, SMC.x4),
        _row(B, SMC.dhat),
    )
    o1, o2, o3, o4, o5 = (
        _row(B, SMC.x1_start),
        _row(B, SMC.x2_start),
        _row(B, SMC.x3_start),
        _row(B, SMC.x4_start),
        _row(B, SMC.dhat_start),
    )
    # outputs of a sample
    U, AC = _row(B, SMC.u), _row(B, SMC.body_acc)
    TR, TY = _row(B, SMC.susp_travel), _row(B, SMC.tyre_force)
    RT, NH = _row(B, SMC.travel_rate), _row(B, SMC.no_hydraulic)
    NH[:] = np.nan  # no hydraulic actuator: its supply power and saturation are NaN
    SF = _row(B, SMC.stop_force)
    SUMS, wk = _rows(B, SMC_SUMS, N_SUMS), _rows(B, SMC_WK, WK_ORDER)
    st = np.zeros(w, dtype=np.int64)
    rec = np.empty((N_RECORDS, nout, w))
    nw = mtvv_window(h * decim)  # the MTVV's window, samples
    nkeep = keep_idx.shape[0]
    hh, h6 = 0.5 * h, h / 6.0
    xb1, xb2, xb3, xb4 = xbound[0], xbound[1], xbound[2], xbound[3]
    k, nflag = 0, 0.0
    for step in range(nsteps + 1):
        j2 = 2 * step
        z, zd, cu = road_z[r, j2], road_zd[r, j2], cs_tab[di, j2]
        if step < nsteps:
            z1, zd1, cu1 = road_z[r, j2 + 1], road_zd[r, j2 + 1], cs_tab[di, j2 + 1]
            z2, zd2, cu2 = road_z[r, j2 + 2], road_zd[r, j2 + 2], cs_tab[di, j2 + 2]
            nflag = 0.0
            for q in range(w):  # the lane loop the compiler vectorises
                y1, y2, y3, y4, y5 = x1[q], x2[q], x3[q], x4[q], x5[q]
                # the state before the step: for the sample and for lanes redone
                o1[q], o2[q], o3[q], o4[q], o5[q] = y1, y2, y3, y4, y5
                cs0, cs1, cs2 = c0[q] * cu, c0[q] * cu1, c0[q] * cu2
                a1, a2, a3, a4, a5, u1 = _law(
                    y1,
                    y2,
                    y3,
                    y4,
                    y5,
                    z,
                    zd,
                    cs0,
                    ms[q],
                    mu[q],
                    k1s[q],
                    k2s[q],
                    kt[q],
                    ctr[q],
                    g[q],
                    d0[q],
                    xr[q],
                    kind,
                    (S[q], b[q], c[q], m3[q], c4[q]),
                    K[q],
                    kst[q],
                    phi[q],
                    gm[q],
                    gmu[q],
                    umax[q],
                    l1[q],
                    l3[q],
                    uc[q],
                    uo[q],
                    (lt, tm, ks, k3s),
                )
                b1, b2, b3, b4, b5, _u = _law(
                    y1 + hh * a1,
                    y2 + hh * a2,
                    y3 + hh * a3,
                    y4 + hh * a4,
                    y5 + hh * a5,
                    z1,
                    zd1,
                    cs1,
                    ms[q],
                    mu[q],
                    k1s[q],
                    k2s[q],
                    kt[q],
                    ctr[q],
                    g[q],
                    d0[q],
                    xr[q],
                    kind,
                    (S[q], b[q], c[q], m3[q], c4[q]),
                    K[q],
                    kst[q],
                    phi[q],
                    gm[q],
                    gmu[q],
                    umax[q],
                    l1[q],
                    l3[q],
                    uc[q],
                    uo[q],
                    (lt, tm, ks, k3s),
                )
                e1, e2, e3, e4, e5, _u = _law(
                    y1 + hh * b1,
                    y2 + hh * b2,
                    y3 + hh * b3,
                    y4 + hh * b4,
                    y5 + hh * b5,
                    z1,
                    zd1,
                    cs1,
                    ms[q],
                    mu[q],
                    k1s[q],
                    k2s[q],
                    kt[q],
                    ctr[q],
                    g[q],
                    d0[q],
                    xr[q],
                    kind,
                    (S[q], b[q], c[q], m3[q], c4[q]),
                    K[q],
                    kst[q],
                    phi[q],
                    gm[q],
                    gmu[q],
                    umax[q],
                    l1[q],
                    l3[q],
                    uc[q],
                    uo[q],
                    (lt, tm, ks, k3s),
                )
                f1, f2, f3, f4, f5, _u = _law(
                    y1 + h * e1,
                    y2 + h * e2,
                    y3 + h * e3,
                    y4 + h * e4,
                    y5 + h * e5,
                    z2,
                    zd2,
                    cs2,
                    ms[q],
                    mu[q],
                    k1s[q],
                    k2s[q],
                    kt[q],
                    ctr[q],
                    g[q],
                    d0[q],
                    xr[q],
                    kind,
                    (S[q], b[q], c[q], m3[q], c4[q]),
                    K[q],
                    kst[q],
                    phi[q],
                    gm[q],
                    gmu[q],
                    umax[q],
                    l1[q],
                    l3[q],
                    uc[q],
                    uo[q],
                    (lt, tm, ks, k3s),
                )
                v1 = y1 + h6 * (a1 + 2.0 * b1 + 2.0 * e1 + f1)
                v2 = y2 + h6 * (a2 + 2.0 * b2 + 2.0 * e2 + f2)
                v3 = y3 + h6 * (a3 + 2.0 * b3 + 2.0 * e3 + f3)
                v4 = y4 + h6 * (a4 + 2.0 * b4 + 2.0 * e4 + f4)
                v5 = y5 + h6 * (a5 + 2.0 * b5 + 2.0 * e5 + f5)
                x1[q], x2[q], x3[q], x4[q], x5[q] = v1, v2, v3, v4, v5
                U[q] = u1  # the force at the step's start: the sample's
                was = abs(_sigma(kind, S[q], b[q], c[q], m3[q], c4[q], y1, y2, y3, y4)[0]) > phi[q]
                now = abs(_sigma(kind, S[q], b[q], c[q], m3[q], c4[q], v1, v2, v3, v4)[0]) > phi[q]
                cross = (uc[q] != 0.0) & (kst[q] > 0.0) & (was != now)
                # NaN fails every comparison, so this also catches non-finite states
                ok = (
                    (abs(v1) <= xb1)
                    & (abs(v2) <= xb2)
                    & (abs(v3) <= xb3)
                    & (abs(v4) <= xb4)
                    & (abs(v5) < math.inf)
                )
                nflag += (1.0 if cross else 0.0) + (0.0 if ok else 1.0)
            if touch:
                # a step across which the plant's contact changed (tyre lift-off or landing,
                # a stop's onset or release): the forces' kinks, redone in substeps below
                for q in range(w):
                    was_c = _contact(o1[q], o3[q], o4[q], z, zd, kt[q], ctr[q], xr[q], lt, tm)
                    now_c = _contact(x1[q], x3[q], x4[q], z2, zd2, kt[q], ctr[q], xr[q], lt, tm)
                    nflag += 1.0 if was_c != now_c else 0.0
        else:
            o1[:], o2[:], o3[:], o4[:], o5[:] = x1, x2, x3, x4, x5
            for q in range(w):
                # the last sample (no step follows): the law called, not inlined again
                U[q] = eq.loop_rhs_cs(
                    o1[q],
                    o2[q],
                    o3[q],
                    o4[q],
                    o5[q],
                    z,
                    zd,
                    c0[q] * cu,
                    ms[q],
                    mu[q],
                    k1s[q],
                    k2s[q],
                    kt[q],
                    ctr[q],
                    g[q],
                    d0[q],
                    xr[q],
                    kind,
                    (S[q], b[q], c[q], m3[q], c4[q]),
                    K[q],
                    kst[q],
                    phi[q],
                    gm[q],
                    gmu[q],
                    umax[q],
                    l1[q],
                    l3[q],
                    uc[q],
                    uo[q],
                    (lt, tm, ks, k3s),
                )[5]
        if step % decim == 0:
            for q in range(w):
                cs0 = c0[q] * cu
                AC[q], TR[q], TY[q] = _outputs(
                    o1[q],
                    o2[q],
                    o3[q],
                    o4[q],
                    U[q],
                    z,
                    zd,
                    cs0,
                    ms[q],
                    mu[q],
                    k1s[q],
                    k2s[q],
                    kt[q],
                    ctr[q],
                    g[q],
                    d0[q],
                    xr[q],
                    olt,
                    otm,
                    oks,
                    ok3s,
                )
                RT[q] = o2[q] - o4[q]
            if stops:
                for q in range(w):
                    SF[q] = eq.stop_force(o1[q] - o3[q], tm, ks, k3s)
            _record(
                SUMS,
                wk,
                rec,
                k,
                nw,
                o1,
                AC,
                TR,
                TY,
                U,
                RT,
                NH,
                NH,
                static,
                Ad,
                Bd,
                Cd,
                Dd,
                SF,
                False,
                stops,
            )
            if nkeep > 0:
                for q in range(w):
                    # no actuator states in these lanes: layout.SIGNALS' act_s1..act_s3 are 0
                    s10 = (o1[q], o2[q], o3[q], o4[q], o5[q], U[q], AC[q], TR[q], TY[q], U[q])
                    sg = s10 + (0.0, 0.0, 0.0)
                    for jj in range(nkeep):
                        traj[rows[q], jj, k] = sg[keep_idx[jj]] if st[q] == 0 else np.nan
            k += 1
        if step == nsteps:
            break
        if nflag > 0.0:
            for q in range(w):
                was = (
                    abs(
                        eq.sliding_variable(
                            kind, S[q], b[q], c[q], m3[q], c4[q], o1[q], o2[q], o3[q], o4[q]
                        )[0]
                    )
                    > phi[q]
                )
                now = (
                    abs(
                        eq.sliding_variable(
                            kind, S[q], b[q], c[q], m3[q], c4[q], x1[q], x2[q], x3[q], x4[q]
                        )[0]
                    )
                    > phi[q]
                )
                cc = eq.contact_state(
                    o1[q], o3[q], o4[q], z, zd, kt[q], ctr[q], xr[q], lt, tm
                ) != eq.contact_state(x1[q], x3[q], x4[q], z2, zd2, kt[q], ctr[q], xr[q], lt, tm)
                if (uc[q] != 0.0 and kst[q] > 0.0 and was != now) or cc:
                    x1[q], x2[q], x3[q], x4[q], x5[q] = _redo_across_kink(
                        o1[q],
                        o2[q],
                        o3[q],
                        o4[q],
                        o5[q],
                        q,
                        kind,
                        Pb,
                        road_z,
                        road_zd,
                        cs_tab,
                        r,
                        di,
                        j2,
                        h,
                        nsub,
                    )
                bad = 0
                if not (
                    math.isfinite(x1[q])
                    and math.isfinite(x2[q])
                    and math.isfinite(x3[q])
                    and math.isfinite(x4[q])
                    and math.isfinite(x5[q])
                ):
                    bad = 1
                elif (
                    abs(x1[q]) > xbound[0]
                    or abs(x2[q]) > xbound[1]
                    or abs(x3[q]) > xbound[2]
                    or abs(x4[q]) > xbound[3]
                ):
                    bad = 2
                if bad != 0:
                    # the design is over; its lane idles at rest so it costs no NaN work
                    if st[q] == 0:
                        st[q] = bad
                    x1[q], x2[q], x3[q], x4[q], x5[q] = 0.0, 0.0, 0.0, 0.0, 0.0
    _finish_block(rows, st, SUMS, rec, nout, h * decim, metrics, status)


@register_jitable
def _redo_across_kink(
    y1, y2, y3, y4, y5, q, kind, Pb, road_z, road_zd, cs_tab, r, di, j2, h, nsub
):  # pragma: no cover  (compiled)
    """Lane ``q``'s step from ``y`` redone in ``nsub`` RK4 substeps; returns the new state.

    ``sat(sigma/phi)`` has kinks at ``|sigma| = phi``, and the plant's contact forces
    where the tyre lifts off or lands and a stop engages or releases
    (``equations.contact_state``), where RK4 drops to about second order; the road and
    damper between grid points come from cubic Hermite / linear interpolants
    (:func:`_road_at`).
    """
    ms, mu, k1s, k2s = Pb[ROW.ms, q], Pb[ROW.mu, q], Pb[ROW.k1s, q], Pb[ROW.k2s, q]
    kt, ctr, g, c0 = Pb[ROW.kt, q], Pb[ROW.ct, q], Pb[ROW.g, q], Pb[ROW.c0, q]
    gm, S, b, c = Pb[ROW.gm, q], Pb[ROW.S, q], Pb[ROW.b, q], Pb[ROW.c, q]
    m3, c4, gmu = Pb[ROW.m3, q], Pb[ROW.c4, q], Pb[ROW.gmu, q]
    K, kst, phi, umax = Pb[ROW.K, q], Pb[ROW.kst, q], Pb[ROW.phi, q], Pb[ROW.u_max, q]
    l1, l3, uc, uo = Pb[ROW.l1, q], Pb[ROW.l3, q], Pb[ROW.use_ctrl, q], Pb[ROW.use_obs, q]
    d0, xr = Pb[ROW.delta0, q], Pb[ROW.xur, q]
    lt, tm = Pb[ROW.unilateral_tyre, q], Pb[ROW.travel_max, q]
    contact = (lt, tm, Pb[ROW.k_stop, q], Pb[ROW.k3_stop, q])  # the plant's contact options
    hs = h / nsub
    for m in range(nsub):
        ta = m * hs
        za_, zda_, csa_ = _road_at(road_z, road_zd, cs_tab, r, di, j2, ta, h, c0)
        zb_, zdb_, csb_ = _road_at(road_z, road_zd, cs_tab, r, di, j2, ta + 0.5 * hs, h, c0)
        zc_, zdc_, csc_ = _road_at(road_z, road_zd, cs_tab, r, di, j2, ta + hs, h, c0)
        s1, s2, s3, s4, s5, _u = eq.loop_rhs_cs(
            y1,
            y2,
            y3,
            y4,
            y5,
            za_,
            zda_,
            csa_,
            ms,
            mu,
            k1s,
            k2s,
            kt,
            ctr,
            g,
            d0,
            xr,
            kind,
            (S, b, c, m3, c4),
            K,
            kst,
            phi,
            gm,
            gmu,
            umax,
            l1,
            l3,
            uc,
            uo,
            contact,
        )
        y1, y2, y3, y4, y5 = _rk4(
            y1,
            y2,
            y3,
            y4,
            y5,
            s1,
            s2,
            s3,
            s4,
            s5,
            hs,
            zb_,
            zdb_,
            csb_,
            zc_,
            zdc_,
            csc_,
            ms,
            mu,
            k1s,
            k2s,
            kt,
            ctr,
            g,
            d0,
            xr,
            kind,
            S,
            b,
            c,
            K,
            kst,
            phi,
            gm,
            umax,
            l1,
            l3,
            uc,
            uo,
            m3,
            c4,
            gmu,
            contact,
        )
    return y1, y2, y3, y4, y5


@numba.njit(inline="always", fastmath=_FAST, error_model="numpy")
def _hw_block(
    act,
    contact,
    P,
    rows,
    delta0,
    xur,
    road_z,
    road_zd,
    cs_tab,
    r,
    di,
    h,
    nsteps,
    decim,
    nsub,
    Ad,
    Bd,
    Cd,
    Dd,
    xbound,
    metrics,
    status,
    traj,
    keep_idx,
    est,
):  # pragma: no cover  (compiled)
    """RK4 of the loop with the actuator ``act`` (``equations.hardware_loop_rhs``) over a
    block of designs in lanes: driven by SMC + DOB, SMC, passive, a static LTI law
    ``u = clip(D x)``, or a sampled-data controller (one sample time per block).

    As the one-design path (``_run_hw``): no kink substeps for the law (the step already
    follows the actuator's fastest mode, :data:`STEP_PER_RATE`), eight states per lane; a
    hydraulic lane whose relief valves open or close within a step (``|P_L|`` reaches or
    leaves its bound), or a variable damper lane whose command jumps or bends within it
    (:func:`_command_bend`, :data:`DAMPER_KINK`), has that step redone in ``nsub``
    substeps, halved where the command bends (:func:`_redo_hw_step`),
    which needs the state before the step (``O0..O3``). A sampled-data
    block holds each lane's demand between samples; at a sample every lane's sensors are
    read and :func:`~suspension_ctrl.equations.digital_step` (called, lane by lane) gives
    its next demand. ``est`` holds each row's estimator matrices. ``contact`` as in
    :func:`_smc_block`.
    """
    w = rows.size
    nout = nsteps // decim + 1
    Pb = _gather(P, rows, delta0, xur)
    ms, mu = Pb[ROW.ms].copy(), Pb[ROW.mu].copy()
    k1s, k2s = Pb[ROW.k1s].copy(), Pb[ROW.k2s].copy()
    kt, ctr, g, c0 = Pb[ROW.kt].copy(), Pb[ROW.ct].copy(), Pb[ROW.g].copy(), Pb[ROW.c0].copy()
    gm, S, b, c = Pb[ROW.gm].copy(), Pb[ROW.S].copy(), Pb[ROW.b].copy(), Pb[ROW.c].copy()
    m3, c4, gmu = Pb[ROW.m3].copy(), Pb[ROW.c4].copy(), Pb[ROW.gmu].copy()
    K, kst, phi = Pb[ROW.K].copy(), Pb[ROW.kst].copy(), Pb[ROW.phi].copy()
    umax, l1, l3 = Pb[ROW.u_max].copy(), Pb[ROW.l1].copy(), Pb[ROW.l3].copy()
    uc, uo = Pb[ROW.use_ctrl].copy(), Pb[ROW.use_obs].copy()
    d0, xr, static = Pb[ROW.delta0].copy(), Pb[ROW.xur].copy(), Pb[ROW.static].copy()
    # the plant's contact options (equations.NO_CONTACT's order)
    # are scalars of the block (engine.run._blocks groups by them): four more arrays read
    # in the lane loop left it scalar, 2.5x slower for every plant (measured)
    lt, tm, ks, k3s = _contact_options(contact, Pb)
    # the samples' outputs read them at run time in either kernel: folded, the compiler
    # regroups the body's acceleration differently (a last bit, measured), and they must
    # be the same bits with and without the options where these do nothing
    olt, otm, oks, ok3s = _contact_options(True, Pb)
    stops = tm < math.inf  # the reducer's stop sums (0 without stops)
    # a block with contact options has its steps across a contact kink redone, from the
    # state before the step (as across the relief)
    touch = (lt != 0.0) | (tm < math.inf)
    # a static LTI law u = clip(D x) (skyhook, LQR, ...): its D; zero for SMC and passive
    # rows, whose demand comes from the SMC law or is none
    od = C.lti0 + LTI_D
    D1, D2, D3, D4 = np.zeros(w), np.zeros(w), np.zeros(w), np.zeros(w)
    # a sampled-data controller: one sample time per block (see _blocks); its demand
    # UH is held between samples, its digital states are DS (hardware.DIGITAL_STATES)
    ts = P[rows[0], C.ts]
    sampled = ts > 0.0
    msamp = max(1, int(round(ts / h))) if sampled else 1
    UH = np.zeros(w)
    DS = np.zeros((w, N_DIGITAL))
    meas = np.empty(N_SENSORS)
    # what a sample reads, as tables of the block's lanes (digital_step takes a row index:
    # a row view would count references at every sample)
    NZ, BI = np.zeros((w, N_SENSORS)), np.zeros((w, N_SENSORS))
    EM = np.zeros((w, est.shape[1]))
    LL = np.zeros((w, LTI_SIZE))
    IDX = np.zeros((w, 5), dtype=np.int64)  # delay, estimator, seed, surface kind, nc
    HB = np.zeros(w)  # the observer's hold factor, a constant of the design (hold_factor)
    if sampled:
        for q in range(w):
            HB[q] = eq.hold_factor(l1[q], ts)
            pr = P[rows[q]]
            for jj in range(N_SENSORS):
                NZ[q, jj], BI[q, jj] = pr[C.noise_x1 + jj], pr[C.bias_x1 + jj]
            for jj in range(est.shape[1]):
                EM[q, jj] = est[rows[q], jj]
            for jj in range(LTI_SIZE):
                LL[q, jj] = pr[C.lti0 + jj]
            IDX[q, 0], IDX[q, 1], IDX[q, 2] = int(pr[C.delay]), int(pr[C.est]), int(pr[C.seed])
            IDX[q, 3], IDX[q, 4] = int(pr[C.kind]), int(pr[C.lti_nc])
    # the continuous SMC law runs in the loop (not for LTI or sampled rows)
    smc = np.where(uc == CTRL_SMC, 0.0 if sampled else 1.0, 0.0)
    if not sampled:
        for q in range(w):
            D1[q], D2[q] = P[rows[q], od], P[rows[q], od + 1]
            D3[q], D4[q] = P[rows[q], od + 2], P[rows[q], od + 3]
    # the actuator is one per block (see _blocks): its parameters are scalars of the loop
    HW = _actuator_tuple(P[rows[0]])
    # the digital observer's force over a hold from the measured one (equations.smc_sample)
    lag, f_lim = eq.force_average_coefficients(act, HW[HW_W], HW[HW_F_MAX], ts if sampled else 1.0)
    # the hydraulic load pressure's bound per lane (its u_max): the relief valves pass the
    # excess flow, so a step that overshoots it ends on it (equations.hydraulic_rates)
    plim = np.full(w, math.inf)
    if act == ACT_HYDRAULIC:
        for q in range(w):
            plim[q] = eq.relief_pressure(HW[HW_P_RELIEF], umax[q], HW[HW_AREA])
    # the variable damper's kink test: each lane's second difference of its command over
    # the step's stages, and the most a step keeps (inf for the other actuators)
    tau_c, kink = _damper_kink(act, HW)
    KS = np.zeros(w)
    # the eight states in pairs, (x1, x2), (x3, x4), (s1, s2), (s3, dhat), interleaved per
    # lane: a lane loop that stores to more than five arrays is left scalar by LLVM (its
    # aliasing checks), one that stores to four interleaved ones is vectorised (measured)
    A0, A1, A2, A3 = np.zeros(2 * w), np.zeros(2 * w), np.zeros(2 * w), np.zeros(2 * w)
    O0, O1, O2, O3 = np.zeros(2 * w), np.zeros(2 * w), np.zeros(2 * w), np.zeros(2 * w)
    U, AC, TR, TY, UD = np.zeros(w), np.zeros(w), np.zeros(w), np.zeros(w), np.zeros(w)
    SF = np.zeros(w)
    st = np.zeros(w, dtype=np.int64)
    SUMS = np.zeros((N_SUMS, w))
    wk = np.zeros((WK_ORDER, w))
    rec = np.empty((N_RECORDS, nout, w))
    nw = mtvv_window(h * decim)  # the MTVV's window, samples
    # the reducer's travel rate, hydraulic supply power and valve saturation (NaN for the
    # other actuators, which have neither)
    RT, SP, VS = np.zeros(w), np.full(w, np.nan), np.full(w, np.nan)
    nkeep = keep_idx.shape[0]
    hh, h6 = 0.5 * h, h / 6.0
    xb0, xb1, xb2, xb3 = xbound[0], xbound[1], xbound[2], xbound[3]
    k = 0
    for step in range(nsteps + 1):
        j2 = 2 * step
        z, zd, cu = road_z[r, j2], road_zd[r, j2], cs_tab[di, j2]
        if sampled and step % msamp == 0:
            # the sensors see the state and the force held over the last interval; lane
            # by lane, the loop's law called (inlined it costs compile time, not run time)
            for q in range(w):
                i, j = 2 * q, 2 * q + 1
                cs0 = c0[q] * cu
                PL = (ms[q], mu[q], k1s[q], k2s[q], kt[q], ctr[q], g[q], d0[q], xr[q])
                LW = (
                    0,
                    S[q],
                    b[q],
                    c[q],
                    K[q],
                    kst[q],
                    phi[q],
                    gm[q],
                    umax[q],
                    l1[q],
                    l3[q],
                    uo[q],
                )
                _r = eq.hardware_loop_rhs(
                    A0[i],
                    A0[j],
                    A1[i],
                    A1[j],
                    A2[i],
                    A2[j],
                    A3[i],
                    A3[j],
                    z,
                    zd,
                    cs0,
                    UH[q],
                    0.0,
                    PL,
                    LW,
                    act,
                    HW,
                    m3[q],
                    c4[q],
                    gmu[q],
                    (lt, tm, ks, k3s),
                )
                F = _r[HWR.force]
                acc = eq.plant_outputs(
                    A0[i],
                    A0[j],
                    A1[i],
                    A1[j],
                    F,
                    z,
                    zd,
                    cs0,
                    ms[q],
                    mu[q],
                    k1s[q],
                    k2s[q],
                    kt[q],
                    ctr[q],
                    g[q],
                    d0[q],
                    xr[q],
                    olt,
                    otm,
                    oks,
                    ok3s,
                )[0]
                meas[0], meas[1], meas[2], meas[3], meas[4], meas[5], meas[6] = (
                    A0[i],
                    A0[j],
                    A1[i],
                    A1[j],
                    acc,
                    _r[HWR.x4],
                    A0[i] - A1[i],
                )
                UH[q] = eq.digital_step(
                    DS,
                    meas,
                    F,
                    lag,
                    f_lim,
                    step // msamp,
                    ts,
                    IDX[q, 0],
                    IDX[q, 1],
                    EM,
                    NZ,
                    BI,
                    IDX[q, 2],
                    int(uc[q]),
                    IDX[q, 3],
                    S[q],
                    b[q],
                    c[q],
                    K[q],
                    kst[q],
                    phi[q],
                    gm[q],
                    umax[q],
                    l1[q],
                    l3[q],
                    int(uo[q]),
                    LL,
                    IDX[q, 4],
                    LTI_MAX_STATES,
                    q,
                    m3[q],
                    c4[q],
                    gmu[q],
                    HB[q],
                )
        if step % decim == 0:
            for q in range(w):
                i, j = 2 * q, 2 * q + 1
                cs0 = c0[q] * cu
                PL = (ms[q], mu[q], k1s[q], k2s[q], kt[q], ctr[q], g[q], d0[q], xr[q])
                LW = (
                    0,
                    S[q],
                    b[q],
                    c[q],
                    K[q],
                    kst[q],
                    phi[q],
                    gm[q],
                    umax[q],
                    l1[q],
                    l3[q],
                    uo[q],
                )
                u_in = (
                    eq.clip(D1[q] * A0[i] + D2[q] * A0[j] + D3[q] * A1[i] + D4[q] * A1[j], umax[q])
                    + UH[q]
                )
                # called, not inlined: the sample's loop is cheap, and compiling is not
                _r = eq.hardware_loop_rhs(
                    A0[i],
                    A0[j],
                    A1[i],
                    A1[j],
                    A2[i],
                    A2[j],
                    A3[i],
                    A3[j],
                    z,
                    zd,
                    cs0,
                    u_in,
                    smc[q],
                    PL,
                    LW,
                    act,
                    HW,
                    m3[q],
                    c4[q],
                    gmu[q],
                    (lt, tm, ks, k3s),
                )
                force = _r[HWR.force]
                acc, tr, ty = _outputs(
                    A0[i],
                    A0[j],
                    A1[i],
                    A1[j],
                    force,
                    z,
                    zd,
                    cs0,
                    ms[q],
                    mu[q],
                    k1s[q],
                    k2s[q],
                    kt[q],
                    ctr[q],
                    g[q],
                    d0[q],
                    xr[q],
                    olt,
                    otm,
                    oks,
                    ok3s,
                )
                U[q], AC[q], TR[q], TY[q], UD[q] = force, acc, tr, ty, _r[HWR.u_demand]
                RT[q] = A0[j] - A1[j]
                SF[q] = eq.stop_force(tr, tm, ks, k3s) if stops else 0.0
            if act == ACT_HYDRAULIC:
                for q in range(w):
                    i = 2 * q
                    SP[q] = eq.supply_power(
                        A2[i], A2[i + 1], HW[HW_ALPHA], HW[HW_GAMMA], HW[HW_P_S], plim[q]
                    )
                    VS[q] = eq.valve_saturated(
                        UD[q],
                        U[q],
                        A3[i],
                        RT[q],
                        HW[HW_K_P],
                        HW[HW_K_I],
                        HW[HW_K_AW],
                        HW[HW_K_VEL],
                        HW[HW_V_MAX],
                    )
            _record(
                SUMS,
                wk,
                rec,
                k,
                nw,
                A0[0::2],
                AC,
                TR,
                TY,
                U,
                RT,
                SP,
                VS,
                static,
                Ad,
                Bd,
                Cd,
                Dd,
                SF,
                act == ACT_HYDRAULIC,
                stops,
            )
            if nkeep > 0:
                for q in range(w):
                    i, j = 2 * q, 2 * q + 1
                    dh = DS[q, DS_DHAT] if sampled else A3[j]
                    s10 = (A0[i], A0[j], A1[i], A1[j], dh, U[q], AC[q], TR[q], TY[q], UD[q])
                    sg = s10 + (A2[i], A2[j], A3[i])  # the actuator's slots s1, s2, s3
                    for jj in range(nkeep):
                        traj[rows[q], jj, k] = sg[keep_idx[jj]] if st[q] == 0 else np.nan
            k += 1
        if step == nsteps:
            break
        z1, zd1, cu1 = road_z[r, j2 + 1], road_zd[r, j2 + 1], cs_tab[di, j2 + 1]
        z2, zd2, cu2 = road_z[r, j2 + 2], road_zd[r, j2 + 2], cs_tab[di, j2 + 2]
        nflag = 0.0
        nrel = 0.0
        if act == ACT_HYDRAULIC or act == ACT_VARIABLE_DAMPER or touch:  # for a step redone
            O0[:], O1[:], O2[:], O3[:] = A0, A1, A2, A3
        for q in range(w):  # the lane loop the compiler vectorises
            i, j = 2 * q, 2 * q + 1
            y1, y2, y3, y4, y5, y6, y7, y8 = A0[i], A0[j], A1[i], A1[j], A2[i], A2[j], A3[i], A3[j]
            cs0, cs1, cs2 = c0[q] * cu, c0[q] * cu1, c0[q] * cu2
            PL = (ms[q], mu[q], k1s[q], k2s[q], kt[q], ctr[q], g[q], d0[q], xr[q])
            LW = (0, S[q], b[q], c[q], K[q], kst[q], phi[q], gm[q], umax[q], l1[q], l3[q], uo[q])
            # the demand: a static LTI law (D zero otherwise) plus the held sample (zero
            # without one)
            da, db, dc, dd, um, uh = D1[q], D2[q], D3[q], D4[q], umax[q], UH[q]
            ka = _hwlaw(
                y1,
                y2,
                y3,
                y4,
                y5,
                y6,
                y7,
                y8,
                z,
                zd,
                cs0,
                eq.clip(da * y1 + db * y2 + dc * y3 + dd * y4, um) + uh,
                smc[q],
                PL,
                LW,
                act,
                HW,
                m3[q],
                c4[q],
                gmu[q],
                (lt, tm, ks, k3s),
            )
            q1, q2, q3, q4 = y1 + hh * ka[0], y2 + hh * ka[1], y3 + hh * ka[2], y4 + hh * ka[3]
            kb = _hwlaw(
                q1,
                q2,
                q3,
                q4,
                y5 + hh * ka[4],
                y6 + hh * ka[5],
                y7 + hh * ka[6],
                y8 + hh * ka[7],
                z1,
                zd1,
                cs1,
                eq.clip(da * q1 + db * q2 + dc * q3 + dd * q4, um) + uh,
                smc[q],
                PL,
                LW,
                act,
                HW,
                m3[q],
                c4[q],
                gmu[q],
                (lt, tm, ks, k3s),
            )
            q1, q2, q3, q4 = y1 + hh * kb[0], y2 + hh * kb[1], y3 + hh * kb[2], y4 + hh * kb[3]
            kc = _hwlaw(
                q1,
                q2,
                q3,
                q4,
                y5 + hh * kb[4],
                y6 + hh * kb[5],
                y7 + hh * kb[6],
                y8 + hh * kb[7],
                z1,
                zd1,
                cs1,
                eq.clip(da * q1 + db * q2 + dc * q3 + dd * q4, um) + uh,
                smc[q],
                PL,
                LW,
                act,
                HW,
                m3[q],
                c4[q],
                gmu[q],
                (lt, tm, ks, k3s),
            )
            q1, q2, q3, q4 = y1 + h * kc[0], y2 + h * kc[1], y3 + h * kc[2], y4 + h * kc[3]
            kd = _hwlaw(
                q1,
                q2,
                q3,
                q4,
                y5 + h * kc[4],
                y6 + h * kc[5],
                y7 + h * kc[6],
                y8 + h * kc[7],
                z2,
                zd2,
                cs2,
                eq.clip(da * q1 + db * q2 + dc * q3 + dd * q4, um) + uh,
                smc[q],
                PL,
                LW,
                act,
                HW,
                m3[q],
                c4[q],
                gmu[q],
                (lt, tm, ks, k3s),
            )
            v1 = y1 + h6 * (ka[0] + 2.0 * kb[0] + 2.0 * kc[0] + kd[0])
            v2 = y2 + h6 * (ka[1] + 2.0 * kb[1] + 2.0 * kc[1] + kd[1])
            v3 = y3 + h6 * (ka[2] + 2.0 * kb[2] + 2.0 * kc[2] + kd[2])
            v4 = y4 + h6 * (ka[3] + 2.0 * kb[3] + 2.0 * kc[3] + kd[3])
            v5 = eq.clip(y5 + h6 * (ka[4] + 2.0 * kb[4] + 2.0 * kc[4] + kd[4]), plim[q])
            v6 = y6 + h6 * (ka[5] + 2.0 * kb[5] + 2.0 * kc[5] + kd[5])
            v7 = y7 + h6 * (ka[6] + 2.0 * kb[6] + 2.0 * kc[6] + kd[6])
            v8 = y8 + h6 * (ka[7] + 2.0 * kb[7] + 2.0 * kc[7] + kd[7])
            A0[i], A0[j], A1[i], A1[j], A2[i], A2[j], A3[i], A3[j] = v1, v2, v3, v4, v5, v6, v7, v8
            if act == ACT_VARIABLE_DAMPER:  # a constant of the kernel (pruned for the others)
                KS[q] = _command_bend(tau_c, h, ka[4], kb[4], kc[4], kd[4])
                nrel += 1.0 if KS[q] > kink else 0.0
            # NaN fails every comparison, so this also catches non-finite states
            ok = (
                (abs(v1) <= xb0)
                & (abs(v2) <= xb1)
                & (abs(v3) <= xb2)
                & (abs(v4) <= xb3)
                & (abs(v5) < math.inf)
                & (abs(v6) < math.inf)
                & (abs(v7) < math.inf)
                & (abs(v8) < math.inf)
            )
            nflag += 0.0 if ok else 1.0
            # the relief valves opened or closed within the step (inf bound: never)
            nrel += 1.0 if (abs(y5) >= plim[q]) != (abs(v5) >= plim[q]) else 0.0
        if touch:
            # ... or the plant's contact changed (lift-off, landing, a stop's onset or
            # release): a loop of its own, since inside the lane loop above the contact's
            # branches kept it scalar, 2-3x slower for every plant (measured)
            for q in range(w):
                i, j = 2 * q, 2 * q + 1
                nrel += (
                    1.0
                    if _contact(O0[i], O1[i], O1[j], z, zd, kt[q], ctr[q], xr[q], lt, tm)
                    != _contact(A0[i], A1[i], A1[j], z2, zd2, kt[q], ctr[q], xr[q], lt, tm)
                    else 0.0
                )
        if nrel > 0.0:
            for q in range(w):
                i, j = 2 * q, 2 * q + 1
                # the relief or the contact: nsub substeps; the damper's command alone:
                # from half steps, halved where it bends (_redo_hw_step)
                ns = 2 if KS[q] > kink else 0
                if (abs(O2[i]) >= plim[q]) != (abs(A2[i]) >= plim[q]) or eq.contact_state(
                    O0[i], O1[i], O1[j], z, zd, kt[q], ctr[q], xr[q], lt, tm
                ) != eq.contact_state(A0[i], A1[i], A1[j], z2, zd2, kt[q], ctr[q], xr[q], lt, tm):
                    ns = nsub
                if ns > 0:
                    Y = np.array([O0[i], O0[j], O1[i], O1[j], O2[i], O2[j], O3[i], O3[j]])
                    PL = (ms[q], mu[q], k1s[q], k2s[q], kt[q], ctr[q], g[q], d0[q], xr[q])
                    LW = (
                        0,
                        S[q],
                        b[q],
                        c[q],
                        K[q],
                        kst[q],
                        phi[q],
                        gm[q],
                        umax[q],
                        l1[q],
                        l3[q],
                        uo[q],
                    )
                    _redo_hw_step(
                        Y,
                        act,
                        HW,
                        PL,
                        LW,
                        smc[q],
                        D1[q],
                        D2[q],
                        D3[q],
                        D4[q],
                        umax[q],
                        UH[q],
                        plim[q],
                        road_z,
                        road_zd,
                        cs_tab,
                        r,
                        di,
                        j2,
                        h,
                        ns,
                        c0[q],
                        m3[q],
                        c4[q],
                        gmu[q],
                        (lt, tm, ks, k3s),
                        tau_c,
                        kink,
                    )
                    A0[i], A0[j], A1[i], A1[j], A2[i], A2[j], A3[i], A3[j] = (
                        Y[0],
                        Y[1],
                        Y[2],
                        Y[3],
                        Y[4],
                        Y[5],
                        Y[6],
                        Y[7],
                    )
                    nflag += 1.0  # its divergence test is redone below
        if nflag > 0.0:
            for q in range(w):
                i, j = 2 * q, 2 * q + 1
                bad = 0
                if not (
                    math.isfinite(A0[i])
                    and math.isfinite(A0[j])
                    and math.isfinite(A1[i])
                    and math.isfinite(A1[j])
                    and math.isfinite(A2[i])
                    and math.isfinite(A2[j])
                    and math.isfinite(A3[i])
                    and math.isfinite(A3[j])
                ):
                    bad = 1
                elif abs(A0[i]) > xb0 or abs(A0[j]) > xb1 or abs(A1[i]) > xb2 or abs(A1[j]) > xb3:
                    bad = 2
                if bad != 0:
                    if st[q] == 0:
                        st[q] = bad
                    A0[i], A0[j], A1[i], A1[j], A2[i], A2[j], A3[i], A3[j] = (0.0,) * 8
    _finish_block(rows, st, SUMS, rec, nout, h * decim, metrics, status)


@register_jitable
def _redo_hw_step(
    Y,
    act,
    HW,
    PL,
    LW,
    smc,
    da,
    db,
    dc,
    dd,
    um,
    uh,
    plim,
    road_z,
    road_zd,
    cs_tab,
    r,
    di,
    j2,
    h,
    nsub,
    c0,
    m3,
    c4,
    gmu,
    contact,
    tau_c,
    kink,
):  # pragma: no cover  (compiled)
    """A lane's step from ``Y`` (its eight states, updated in place) redone in ``nsub`` RK4
    substeps, each ending within the relief bound ``plim`` as the step does; a substep
    over which the variable damper's command (lag ``tau_c``) bends more than ``kink``
    (:func:`_command_bend`, :data:`DAMPER_KINK`: it jumps or meets its clip) is halved
    until it does not (at most down to :data:`MIN_SUBSTEP` of ``h``), and the next one
    tried twice as long.

    Where the relief valves open or close (``|P_L|`` reaches or leaves ``plim``) the rate
    of ``P_L`` jumps (:func:`~suspension_ctrl.equations.hydraulic_rates`) and RK4 drops to
    first order; the plant's contact forces have kinks where the tyre lifts off or lands
    and a stop engages or releases (``contact`` its options). The demand as in
    :func:`_hw_block` (static LTI ``clip(D x)`` plus the held sample ``uh``); road and
    damper between grid points as in :func:`_redo_across_kink`.
    """
    hs = h / nsub
    Kr = np.empty((4, 8))
    Z = np.empty(8)
    ta, hm = 0.0, hs
    while ta < h * (1.0 - 1e-12):  # the substeps' rounding (a real remainder is longer)
        hm = min(hm, h - ta)
        for sg in range(4):
            f = 0.0 if sg == 0 else (hm if sg == 3 else 0.5 * hm)
            z, zd, cs = _road_at(road_z, road_zd, cs_tab, r, di, j2, ta + f, h, c0)
            for i in range(8):
                Z[i] = Y[i] + (f * Kr[sg - 1, i] if sg > 0 else 0.0)
            u_in = eq.clip(da * Z[0] + db * Z[1] + dc * Z[2] + dd * Z[3], um) + uh
            out = eq.hardware_loop_rhs(
                Z[0],
                Z[1],
                Z[2],
                Z[3],
                Z[4],
                Z[5],
                Z[6],
                Z[7],
                z,
                zd,
                cs,
                u_in,
                smc,
                PL,
                LW,
                act,
                HW,
                m3,
                c4,
                gmu,
                contact,
            )
            Kr[sg, 0], Kr[sg, 1], Kr[sg, 2], Kr[sg, 3] = out[0], out[1], out[2], out[3]
            Kr[sg, 4], Kr[sg, 5], Kr[sg, 6], Kr[sg, 7] = out[4], out[5], out[6], out[7]
        bend = _command_bend(tau_c, hm, Kr[0, 4], Kr[1, 4], Kr[2, 4], Kr[3, 4])
        if bend > kink and hm > MIN_SUBSTEP * h:
            hm *= 0.5
            continue
        for i in range(8):
            Y[i] += hm / 6.0 * (Kr[0, i] + 2.0 * Kr[1, i] + 2.0 * Kr[2, i] + Kr[3, i])
        Y[4] = eq.clip(Y[4], plim)
        ta += hm
        hm = min(2.0 * hm, hs)


@numba.njit(inline="always", fastmath=_FAST, error_model="numpy")
def _lti_stage(Y, dY, U, Lb, Pb, nc, z, zd, cu, contact):  # pragma: no cover  (compiled)
    """Plant (``equations.plant_rhs``) with the LTI controllers ``xc' = A xc + B x``,
    ``u = C xc + D x`` of every lane (``Lb``: the rows' ``lti*`` blocks as lanes);
    ``contact`` as in :func:`_smc_block`."""
    w = U.size
    m = LTI_MAX_STATES
    ob, oc, od = LTI_B, LTI_C, LTI_D
    for q in range(w):
        U[q] = (
            Lb[od, q] * Y[0, q]
            + Lb[od + 1, q] * Y[1, q]
            + Lb[od + 2, q] * Y[2, q]
            + Lb[od + 3, q] * Y[3, q]
        )
    for j in range(nc):
        for q in range(w):
            U[q] += Lb[oc + j, q] * Y[4 + j, q]
    for j in range(nc):
        for q in range(w):
            dY[4 + j, q] = (
                Lb[ob + 4 * j, q] * Y[0, q]
                + Lb[ob + 4 * j + 1, q] * Y[1, q]
                + Lb[ob + 4 * j + 2, q] * Y[2, q]
                + Lb[ob + 4 * j + 3, q] * Y[3, q]
            )
        for rr in range(nc):
            for q in range(w):
                dY[4 + j, q] += Lb[m * j + rr, q] * Y[4 + rr, q]
    # the contact options are scalars of the block (engine.run._blocks groups by them):
    # read per lane, four more arrays in this loop cost its vectorisation
    lt, tm, ks, k3s = _contact_options(contact, Pb)
    for q in range(w):
        u = eq.clip(U[q], Pb[ROW.u_max, q])
        U[q] = u
        d1, d2, d3, d4 = _plant(
            Y[0, q],
            Y[1, q],
            Y[2, q],
            Y[3, q],
            u,
            z,
            zd,
            Pb[ROW.c0, q] * cu,
            Pb[ROW.ms, q],
            Pb[ROW.mu, q],
            Pb[ROW.k1s, q],
            Pb[ROW.k2s, q],
            Pb[ROW.kt, q],
            Pb[ROW.ct, q],
            Pb[ROW.g, q],
            Pb[ROW.delta0, q],
            Pb[ROW.xur, q],
            lt,
            tm,
            ks,
            k3s,
        )
        dY[0, q], dY[1, q], dY[2, q], dY[3, q] = d1, d2, d3, d4


@register_jitable
def _redo_lti_step(
    X, XO, q, Lb, Pb, nc, road_z, road_zd, cs_tab, r, di, j2, h, nsub
):  # pragma: no cover  (compiled)
    """Lane ``q``'s LTI step from ``XO[:, q]`` redone in ``nsub`` RK4 substeps into
    ``X[:, q]``: the plant's contact forces have kinks where the tyre lifts off or lands
    and a stop engages or releases, where RK4 drops to about second order. The lane's
    parameters as a block of one (:func:`_lti_stage`); road and damper between grid points
    as in :func:`_redo_across_kink`."""
    nx = X.shape[0]
    Pq = Pb[:, q : q + 1].copy()
    Lq = Lb[:, q : q + 1].copy()
    Y0 = XO[:, q : q + 1].copy()
    Y = np.empty((nx, 1))
    K = np.empty((4, nx, 1))
    U = np.empty(1)
    hs = h / nsub
    for m in range(nsub):
        for sg in range(4):
            f = 0.0 if sg == 0 else (hs if sg == 3 else 0.5 * hs)
            z, zd, cu = _road_at(road_z, road_zd, cs_tab, r, di, j2, m * hs + f, h, 1.0)
            for j in range(nx):
                Y[j, 0] = Y0[j, 0] + (f * K[sg - 1, j, 0] if sg > 0 else 0.0)
            _lti_stage(Y, K[sg], U, Lq, Pq, nc, z, zd, cu, True)
        for j in range(nx):
            Y0[j, 0] += hs / 6.0 * (K[0, j, 0] + 2.0 * K[1, j, 0] + 2.0 * K[2, j, 0] + K[3, j, 0])
    for j in range(nx):
        X[j, q] = Y0[j, 0]


@numba.njit(inline="always", fastmath=_FAST, error_model="numpy")
def _lti_block(
    contact,
    P,
    rows,
    delta0,
    xur,
    road_z,
    road_zd,
    cs_tab,
    r,
    di,
    h,
    nsteps,
    decim,
    nsub,
    Ad,
    Bd,
    Cd,
    Dd,
    xbound,
    metrics,
    status,
    traj,
    keep_idx,
):  # pragma: no cover
    """RK4 of the plant with LTI controllers over a block of designs in lanes (one ``nc``
    per block; a linear law has no kinks, ``u_max`` clips). A lane's step across which
    the plant's contact changes (lift-off, landing, a stop's onset or release:
    ``equations.contact_state``) is redone in ``nsub`` substeps (:func:`_redo_lti_step`),
    as the SMC lanes' steps across a kink of the law. ``contact`` as in
    :func:`_smc_block`."""
    w = rows.size
    nout = nsteps // decim + 1
    Pb = _gather(P, rows, delta0, xur)
    nc = int(P[rows[0], C.lti_nc])
    Lb = np.empty((LTI_SIZE, w))
    for q in range(w):
        for j in range(LTI_SIZE):
            Lb[j, q] = P[rows[q], C.lti0 + j]
    nx = 4 + nc
    X = np.zeros((nx, w))
    Y = np.empty((nx, w))
    K1 = np.empty((nx, w))
    K2 = np.empty((nx, w))
    K3 = np.empty((nx, w))
    K4 = np.empty((nx, w))
    U = np.empty(w)
    AC, TR, TY, SF = np.zeros(w), np.zeros(w), np.zeros(w), np.zeros(w)
    static = Pb[ROW.static].copy()
    # a block with contact options keeps the state before each step, for a step redone
    lt, tm, ks, k3s = _contact_options(contact, Pb)
    # the samples' outputs read them at run time in either kernel: folded, the compiler
    # regroups the body's acceleration differently (a last bit, measured), and they must
    # be the same bits with and without the options where these do nothing
    olt, otm, oks, ok3s = _contact_options(True, Pb)
    touch = (lt != 0.0) | (tm < math.inf)
    stops = tm < math.inf  # the reducer's stop sums (0 without stops)
    XO = np.zeros((nx, w))
    CH = np.zeros(w)  # lanes whose step changed the contact
    st = np.zeros(w, dtype=np.int64)
    flag = np.zeros(w)
    SUMS = np.zeros((N_SUMS, w))
    wk = np.zeros((WK_ORDER, w))
    rec = np.empty((N_RECORDS, nout, w))
    nw = mtvv_window(h * decim)  # the MTVV's window, samples
    RT, NH = np.zeros(w), np.full(w, np.nan)  # travel rate; no hydraulic actuator: NaN
    nkeep = keep_idx.shape[0]
    hh, h6 = 0.5 * h, h / 6.0
    k = 0
    for step in range(nsteps + 1):
        j2 = 2 * step
        z, zd, cu = road_z[r, j2], road_zd[r, j2], cs_tab[di, j2]
        _lti_stage(X, K1, U, Lb, Pb, nc, z, zd, cu, contact)
        if step % decim == 0:
            for q in range(w):
                AC[q], TR[q], TY[q] = _outputs(
                    X[0, q],
                    X[1, q],
                    X[2, q],
                    X[3, q],
                    U[q],
                    z,
                    zd,
                    Pb[ROW.c0, q] * cu,
                    Pb[ROW.ms, q],
                    Pb[ROW.mu, q],
                    Pb[ROW.k1s, q],
                    Pb[ROW.k2s, q],
                    Pb[ROW.kt, q],
                    Pb[ROW.ct, q],
                    Pb[ROW.g, q],
                    Pb[ROW.delta0, q],
                    Pb[ROW.xur, q],
                    olt,
                    otm,
                    oks,
                    ok3s,
                )
                RT[q] = X[1, q] - X[3, q]
            if stops:
                for q in range(w):
                    SF[q] = eq.stop_force(X[0, q] - X[2, q], tm, ks, k3s)
            _record(
                SUMS,
                wk,
                rec,
                k,
                nw,
                X[0],
                AC,
                TR,
                TY,
                U,
                RT,
                NH,
                NH,
                static,
                Ad,
                Bd,
                Cd,
                Dd,
                SF,
                False,
                stops,
            )
            if nkeep > 0:
                for q in range(w):
                    s10 = (X[0, q], X[1, q], X[2, q], X[3, q], 0.0, U[q], AC[q], TR[q], TY[q], U[q])
                    sg = s10 + (0.0, 0.0, 0.0)  # no actuator states (layout.SIGNALS)
                    for jj in range(nkeep):
                        traj[rows[q], jj, k] = sg[keep_idx[jj]] if st[q] == 0 else np.nan
            k += 1
        if step == nsteps:
            break
        z1, zd1, cu1 = road_z[r, j2 + 1], road_zd[r, j2 + 1], cs_tab[di, j2 + 1]
        if touch:
            XO[:] = X
        for j in range(nx):
            for q in range(w):
                Y[j, q] = X[j, q] + hh * K1[j, q]
        _lti_stage(Y, K2, U, Lb, Pb, nc, z1, zd1, cu1, contact)
        for j in range(nx):
            for q in range(w):
                Y[j, q] = X[j, q] + hh * K2[j, q]
        _lti_stage(Y, K3, U, Lb, Pb, nc, z1, zd1, cu1, contact)
        for j in range(nx):
            for q in range(w):
                Y[j, q] = X[j, q] + h * K3[j, q]
        _lti_stage(
            Y, K4, U, Lb, Pb, nc, road_z[r, j2 + 2], road_zd[r, j2 + 2], cs_tab[di, j2 + 2], contact
        )
        for q in range(w):
            flag[q] = 0.0
        for j in range(nx):
            bnd = xbound[j] if j < 4 else math.inf
            for q in range(w):
                v = X[j, q] + h6 * (K1[j, q] + 2.0 * K2[j, q] + 2.0 * K3[j, q] + K4[j, q])
                X[j, q] = v
                flag[q] += 0.0 if abs(v) <= bnd else 1.0
        if touch:
            z2, zd2 = road_z[r, j2 + 2], road_zd[r, j2 + 2]
            nch = 0.0
            for q in range(w):  # vectorised: the test; the rare redo below, lane by lane
                kt, ctr, xr = Pb[ROW.kt, q], Pb[ROW.ct, q], Pb[ROW.xur, q]
                was = _contact(XO[0, q], XO[2, q], XO[3, q], z, zd, kt, ctr, xr, lt, tm)
                now = _contact(X[0, q], X[2, q], X[3, q], z2, zd2, kt, ctr, xr, lt, tm)
                CH[q] = 1.0 if was != now else 0.0
                nch += CH[q]
            for q in range(w if nch > 0.0 else 0):
                if CH[q] != 0.0:
                    _redo_lti_step(
                        X, XO, q, Lb, Pb, nc, road_z, road_zd, cs_tab, r, di, j2, h, nsub
                    )
                    bnd_ok = True
                    for j in range(nx):
                        bnd = xbound[j] if j < 4 else math.inf
                        bnd_ok &= abs(X[j, q]) <= bnd
                    flag[q] = 0.0 if bnd_ok else 1.0
        nflag = 0.0
        for q in range(w):
            nflag += flag[q]
        if nflag > 0.0:
            for q in range(w):
                if flag[q] == 0.0:
                    continue
                bad = 2
                for j in range(nx):
                    if not math.isfinite(X[j, q]):
                        bad = 1
                if st[q] == 0:
                    st[q] = bad
                for j in range(nx):
                    X[j, q] = 0.0
    _finish_block(rows, st, SUMS, rec, nout, h * decim, metrics, status)


#: The block functions a lanes kernel runs (a constant of each compiled kernel).
_FAMILY_SMC, _FAMILY_LTI, _FAMILY_HW = range(3)


def _make_blocks(name: str, family: int, const: int, contact: bool) -> object:
    """The compiled, cached kernel that runs blocks ``b0 .. b1 - 1`` of a mode.

    One kernel per mode and contact variant: ``family`` picks the block function
    (:func:`_smc_block`, :func:`_lti_block`, :func:`_hw_block`), ``const`` is its surface
    family or actuator kind and ``contact`` whether the blocks' plant has contact options
    (all compile-time constants of the closure: the linear and cubic lane loops then
    vectorise, and a plant without contact options runs without the contact's terms and
    tests). A kernel compiles when first used. Threads are Python's over these GIL-free
    calls: a numba prange kernel calling them would re-optimise their code in every
    process (4 s). numba keys a closure's cache on its cell contents (here three numbers),
    and the name given here names its cache file and compile lock.
    """

    def blocks(
        P,
        delta0,
        xur,
        road_z,
        road_zd,
        cs_tab,
        damp_idx,
        order,
        starts,
        h,
        nsteps,
        decim,
        nsub,
        Ad,
        Bd,
        Cd,
        Dd,
        xbound,
        metrics,
        status,
        traj,
        keep_idx,
        est,
        b0,
        b1,
    ):  # pragma: no cover  (compiled)
        for bi in range(b0, b1):
            rows = order[starts[bi] : starts[bi + 1]]
            r, di = int(P[rows[0], C.road]), damp_idx[rows[0]]
            # a branch on constants: numba prunes the two not taken before inlining
            if family == _FAMILY_SMC:
                _smc_block(
                    const,
                    contact,
                    P,
                    rows,
                    delta0,
                    xur,
                    road_z,
                    road_zd,
                    cs_tab,
                    r,
                    di,
                    h,
                    nsteps,
                    decim,
                    nsub,
                    Ad,
                    Bd,
                    Cd,
                    Dd,
                    xbound,
                    metrics,
                    status,
                    traj,
                    keep_idx,
                )
            elif family == _FAMILY_LTI:
                _lti_block(
                    contact,
                    P,
                    rows,
                    delta0,
                    xur,
                    road_z,
                    road_zd,
                    cs_tab,
                    r,
                    di,
                    h,
                    nsteps,
                    decim,
                    nsub,
                    Ad,
                    Bd,
                    Cd,
                    Dd,
                    xbound,
                    metrics,
                    status,
                    traj,
                    keep_idx,
                )
            else:
                _hw_block(
                    const,
                    contact,
                    P,
                    rows,
                    delta0,
                    xur,
                    road_z,
                    road_zd,
                    cs_tab,
                    r,
                    di,
                    h,
                    nsteps,
                    decim,
                    nsub,
                    Ad,
                    Bd,
                    Cd,
                    Dd,
                    xbound,
                    metrics,
                    status,
                    traj,
                    keep_idx,
                    est,
                )

    blocks.__name__ = blocks.__qualname__ = name
    fn = numba.njit(cache=True, nogil=True, fastmath=_FAST, error_model="numpy")(blocks)
    return cache_on_sources(fn, _SOURCES)


#: What the kernels compile in besides their own file: the layout's positions and codes
#: (and the declarations it derives them from), the laws and the lane reducer. A change
#: to any of them makes the cached kernels stale (:func:`~.compile.cache_on_sources`).
_SOURCES = (layout, eq, metrics, components, hardware, surfaces, params)

# mode -> (its name, block function, surface family or actuator kind)
_MODES = {
    MODE_LINEAR: ("linear", _FAMILY_SMC, eq.SURF_LINEAR),
    MODE_TANH: ("tanh", _FAMILY_SMC, eq.SURF_TANH),
    MODE_CUBIC: ("cubic", _FAMILY_SMC, eq.SURF_CUBIC),
    MODE_LTI: ("lti", _FAMILY_LTI, 0),
    MODE_FIRST_ORDER: ("first_order", _FAMILY_HW, ACT_FIRST_ORDER),
    MODE_HYDRAULIC: ("hydraulic", _FAMILY_HW, ACT_HYDRAULIC),
    MODE_IDEAL_SAMPLED: ("ideal_sampled", _FAMILY_HW, ACT_IDEAL),
    MODE_VARIABLE_DAMPER: ("variable_damper", _FAMILY_HW, ACT_VARIABLE_DAMPER),
}
#: The lanes kernels: mode -> its kernel, compiled with the plant's contact options (the
#: unilateral tyre, end stops; equations.NO_CONTACT leaves them inert). The factory can
#: also fold them out (``contact=False``), but such a kernel is not built: it rounded the
#: continuous SMC law on an actuator a last bit differently, ran the SMC lanes slower
#: (0.114 against 0.092 ms per design, SMC + DOB) and gained only 2-7 % for the LTI and
#: sampled-data blocks, while each kernel costs a first compile of 20-40 s.
_BLOCKS = {
    mode: _make_blocks(f"_blocks_{name}_contact", family, const, True)
    for mode, (name, family, const) in _MODES.items()
}
_blocks_linear = _BLOCKS[MODE_LINEAR]  # the doctest of compile.cache_on_sources reads it


@register_jitable
def _hw_rhs(
    X, dX, p, z, zd, cs, ms, mu, k1s, k2s, kt, ctr, g, d0, xr
):  # pragma: no cover  (compiled)
    """The continuous loop with hardware: plant, actuator and controller; writes ``dX``,
    returns ``(F applied, u demanded)``.

    ``X`` = plant ``x1..x4``, actuator (3 slots), controller (``dhat`` or the LTI states).
    """
    use_ctrl = int(p[C.use_ctrl])
    o = HW_X0
    smc = 1 if use_ctrl == CTRL_SMC else 0
    ud = 0.0
    if use_ctrl == CTRL_LTI:
        m = LTI_MAX_STATES
        nc = int(p[C.lti_nc])
        L0 = C.lti0 + LTI_A
        ob, oc, od = C.lti0 + LTI_B, C.lti0 + LTI_C, C.lti0 + LTI_D
        ud = (
            p[od] * X[HWX.x1]
            + p[od + 1] * X[HWX.x2]
            + p[od + 2] * X[HWX.x3]
            + p[od + 3] * X[HWX.x4]
        )
        for q in range(nc):
            ud += p[oc + q] * X[o + q]
        for q in range(nc):
            v = (
                p[ob + 4 * q] * X[HWX.x1]
                + p[ob + 4 * q + 1] * X[HWX.x2]
                + p[ob + 4 * q + 2] * X[HWX.x3]
                + p[ob + 4 * q + 3] * X[HWX.x4]
            )
            for r in range(nc):
                v += p[L0 + m * q + r] * X[o + r]
            dX[o + q] = v
        ud = eq.clip(ud, p[C.u_max])
    dh = X[o] if smc else 0.0
    plant = (ms, mu, k1s, k2s, kt, ctr, g, d0, xr)
    law = (
        int(p[C.kind]),
        p[C.S],
        p[C.b],
        p[C.c],
        p[C.K],
        p[C.kst],
        p[C.phi],
        p[C.gm],
        p[C.u_max],
        p[C.l1],
        p[C.l3],
        int(p[C.use_obs]),
    )
    hw = _actuator_tuple(p)
    contact = (p[C.unilateral_tyre], p[C.travel_max], p[C.k_stop], p[C.k3_stop])
    d1, d2, d3, d4, dX[HWX.s1], dX[HWX.s2], dX[HWX.s3], ddh, F, ud = eq.hardware_loop_rhs(
        X[HWX.x1],
        X[HWX.x2],
        X[HWX.x3],
        X[HWX.x4],
        X[HWX.s1],
        X[HWX.s2],
        X[HWX.s3],
        dh,
        z,
        zd,
        cs,
        ud,
        smc,
        plant,
        law,
        int(p[C.act_kind]),
        hw,
        p[C.m3],
        p[C.c4],
        p[C.gmu],
        contact,
    )
    if smc:
        dX[o] = ddh
    dX[HWX.x1], dX[HWX.x2], dX[HWX.x3], dX[HWX.x4] = d1, d2, d3, d4
    return F, ud


@register_jitable
def _run_hw(
    p,
    ms,
    mu,
    k1s,
    k2s,
    kt,
    ctr,
    g,
    d0,
    xr,
    r,
    di,
    road_z,
    road_zd,
    cs_tab,
    h,
    nsteps,
    decim,
    nsub,
    xbound,
    SUMS,
    wk,
    rec,
    static,
    Ad,
    Bd,
    Cd,
    Dd,
    traj,
    keep_idx,
    i,
):  # pragma: no cover  (compiled)
    """RK4 of a loop with an actuator driven by a continuous law that has no lanes (a
    dynamic LTI controller, SMC on a nonlinear surface), one design (status code out).

    A step across which the hydraulic relief valves open or close, the plant's contact
    changes or the variable damper's command jumps or bends (:data:`DAMPER_KINK`) is redone
    in ``nsub`` substeps, halved where the command bends (as in :func:`_hw_block`,
    :func:`_redo_hw_step`). Sampled-data controllers run in lanes
    (:func:`_hw_block`).
    """
    use_ctrl = int(p[C.use_ctrl])
    c0 = p[C.c0]
    nc = int(p[C.lti_nc])
    nx = HW_X0 + (1 if use_ctrl == CTRL_SMC else (nc if use_ctrl == CTRL_LTI else 0))
    X = np.zeros(nx)
    Y = np.empty(nx)
    k1 = np.empty(nx)
    k2 = np.empty(nx)
    k3 = np.empty(nx)
    k4 = np.empty(nx)
    X0 = np.empty(nx)
    nkeep = keep_idx.shape[0]
    # one sample for the reducer: x1, acc, travel, tyre, F, static, travel rate, supply
    # power and valve saturation (NaN without the hydraulic actuator), the stops' force
    V = np.empty((10, 1))
    nw = mtvv_window(h * decim)  # the MTVV's window, samples
    V[5, 0] = static
    hydraulic = int(p[C.act_kind]) == ACT_HYDRAULIC
    V[7, 0], V[8, 0] = np.nan, np.nan
    lt, tm = p[C.unilateral_tyre], p[C.travel_max]  # the plant's tyre and stops
    # the hydraulic load pressure's bound (equations.relief_pressure; inf otherwise)
    plim = (
        eq.relief_pressure(p[HW_IDX[HW_P_RELIEF]], p[C.u_max], p[HW_IDX[HW_AREA]])
        if int(p[C.act_kind]) == ACT_HYDRAULIC
        else math.inf
    )
    # the variable damper's kink test (as in _hw_block; inf for the other actuators)
    tau_c, kink = _damper_kink(int(p[C.act_kind]), _actuator_tuple(p))
    s1 = HWX.s1
    k = 0
    for step in range(nsteps + 1):
        j2 = 2 * step
        z, zd, cs = road_z[r, j2], road_zd[r, j2], c0 * cs_tab[di, j2]
        F, ud = _hw_rhs(X, k1, p, z, zd, cs, ms, mu, k1s, k2s, kt, ctr, g, d0, xr)
        if step % decim == 0:
            acc, travel, tyre = eq.plant_outputs(
                X[HWX.x1],
                X[HWX.x2],
                X[HWX.x3],
                X[HWX.x4],
                F,
                z,
                zd,
                cs,
                ms,
                mu,
                k1s,
                k2s,
                kt,
                ctr,
                g,
                d0,
                xr,
                lt,
                tm,
                p[C.k_stop],
                p[C.k3_stop],
            )
            V[0, 0], V[1, 0], V[2, 0], V[3, 0], V[4, 0] = X[HWX.x1], acc, travel, tyre, F
            V[6, 0] = X[HWX.x2] - X[HWX.x4]
            if hydraulic:
                hi = HW_IDX
                V[7, 0] = eq.supply_power(
                    X[HWX.s1], X[HWX.s2], p[hi[HW_ALPHA]], p[hi[HW_GAMMA]], p[hi[HW_P_S]], plim
                )
                V[8, 0] = eq.valve_saturated(
                    ud,
                    F,
                    X[HWX.s3],
                    V[6, 0],
                    p[hi[HW_K_P]],
                    p[hi[HW_K_I]],
                    p[hi[HW_K_AW]],
                    p[hi[HW_K_VEL]],
                    p[hi[HW_V_MAX]],
                )
            V[9, 0] = eq.stop_force(travel, tm, p[C.k_stop], p[C.k3_stop])
            record_lanes(
                SUMS,
                wk,
                rec,
                k,
                nw,
                V[0],
                V[1],
                V[2],
                V[3],
                V[4],
                V[6],
                V[7],
                V[8],
                V[5],
                Ad,
                Bd,
                Cd,
                Dd,
                V[9],
            )
            if nkeep > 0:
                dh = X[HW_X0] if use_ctrl == CTRL_SMC else 0.0
                s10 = (X[HWX.x1], X[HWX.x2], X[HWX.x3], X[HWX.x4], dh, F, acc, travel, tyre, ud)
                sig = s10 + (X[HWX.s1], X[HWX.s2], X[HWX.s3])  # the actuator's slots
                for q in range(nkeep):
                    traj[i, q, k] = sig[keep_idx[q]]
            k += 1
        if step == nsteps:
            break
        hh = 0.5 * h
        zb, zdb, csb = road_z[r, j2 + 1], road_zd[r, j2 + 1], c0 * cs_tab[di, j2 + 1]
        for q in range(nx):
            Y[q] = X[q] + hh * k1[q]
        _hw_rhs(Y, k2, p, zb, zdb, csb, ms, mu, k1s, k2s, kt, ctr, g, d0, xr)
        for q in range(nx):
            Y[q] = X[q] + hh * k2[q]
        _hw_rhs(Y, k3, p, zb, zdb, csb, ms, mu, k1s, k2s, kt, ctr, g, d0, xr)
        for q in range(nx):
            Y[q] = X[q] + h * k3[q]
        _hw_rhs(
            Y,
            k4,
            p,
            road_z[r, j2 + 2],
            road_zd[r, j2 + 2],
            c0 * cs_tab[di, j2 + 2],
            ms,
            mu,
            k1s,
            k2s,
            kt,
            ctr,
            g,
            d0,
            xr,
        )
        X0[:] = X
        for q in range(nx):
            X[q] += h / 6.0 * (k1[q] + 2.0 * k2[q] + 2.0 * k3[q] + k4[q])
        # the relief valves pass the excess flow: a step past their bound ends on it
        X[HWX.s1] = eq.clip(X[HWX.s1], plim)
        # the valves opened or closed, or the plant's contact changed, within the step: it
        # is redone
        z2, zd2 = road_z[r, j2 + 2], road_zd[r, j2 + 2]
        # the relief or the contact: nsub substeps; the damper's command alone: from half
        # steps, halved where it bends
        ns = 2 if _command_bend(tau_c, h, k1[s1], k2[s1], k3[s1], k4[s1]) > kink else 0
        if (abs(X0[HWX.s1]) >= plim) != (abs(X[HWX.s1]) >= plim) or eq.contact_state(
            X0[HWX.x1], X0[HWX.x3], X0[HWX.x4], z, zd, kt, ctr, xr, lt, tm
        ) != eq.contact_state(X[HWX.x1], X[HWX.x3], X[HWX.x4], z2, zd2, kt, ctr, xr, lt, tm):
            ns = nsub
        if ns > 0:
            X[:] = X0
            hs = h / ns
            ta, hm = 0.0, hs  # a substep the damper's command bends over is halved
            while ta < h * (1.0 - 1e-12):  # the substeps' rounding (a remainder is longer)
                hm = min(hm, h - ta)
                za, zda, csa = _road_at(road_z, road_zd, cs_tab, r, di, j2, ta, h, c0)
                zb_, zdb_, csb_ = _road_at(road_z, road_zd, cs_tab, r, di, j2, ta + 0.5 * hm, h, c0)
                zc, zdc, csc = _road_at(road_z, road_zd, cs_tab, r, di, j2, ta + hm, h, c0)
                _hw_rhs(X, k1, p, za, zda, csa, ms, mu, k1s, k2s, kt, ctr, g, d0, xr)
                for q in range(nx):
                    Y[q] = X[q] + 0.5 * hm * k1[q]
                _hw_rhs(Y, k2, p, zb_, zdb_, csb_, ms, mu, k1s, k2s, kt, ctr, g, d0, xr)
                for q in range(nx):
                    Y[q] = X[q] + 0.5 * hm * k2[q]
                _hw_rhs(Y, k3, p, zb_, zdb_, csb_, ms, mu, k1s, k2s, kt, ctr, g, d0, xr)
                for q in range(nx):
                    Y[q] = X[q] + hm * k3[q]
                _hw_rhs(Y, k4, p, zc, zdc, csc, ms, mu, k1s, k2s, kt, ctr, g, d0, xr)
                bend = _command_bend(tau_c, hm, k1[s1], k2[s1], k3[s1], k4[s1])
                if bend > kink and hm > MIN_SUBSTEP * h:
                    hm *= 0.5
                    continue
                for q in range(nx):
                    X[q] += hm / 6.0 * (k1[q] + 2.0 * k2[q] + 2.0 * k3[q] + k4[q])
                X[HWX.s1] = eq.clip(X[HWX.s1], plim)
                ta += hm
                hm = min(2.0 * hm, hs)
        bad = False
        for q in range(nx):
            if not math.isfinite(X[q]):
                bad = True
        if bad:
            return 1
        if (
            abs(X[HWX.x1]) > xbound[0]
            or abs(X[HWX.x2]) > xbound[1]
            or abs(X[HWX.x3]) > xbound[2]
            or abs(X[HWX.x4]) > xbound[3]
        ):
            return 2
    return 0


@numba.njit(parallel=True, cache=True, fastmath=_FAST, error_model="numpy")
def _hw_kernel(
    P,
    delta0,
    xur,
    road_z,
    road_zd,
    cs_tab,
    damp_idx,
    h,
    nsteps,
    decim,
    nsub,
    Ad,
    Bd,
    Cd,
    Dd,
    xbound,
    metrics,
    status,
    traj,
    keep_idx,
):  # pragma: no cover  (compiled)
    """The rows with an actuator that have no lanes, one design per thread (see
    :func:`_run_hw`)."""
    n = P.shape[0]
    nout = nsteps // decim + 1
    for i in numba.prange(n):
        p = P[i]
        ms, mu, k1s, k2s = p[C.ms], p[C.mu], p[C.k1s], p[C.k2s]
        kt, ctr, g = p[C.kt], p[C.ct], p[C.g]
        wk = np.zeros((WK_ORDER, 1))
        rec = np.empty((N_RECORDS, nout, 1))
        SUMS = np.zeros((N_SUMS, 1))
        st = _run_hw(
            p,
            ms,
            mu,
            k1s,
            k2s,
            kt,
            ctr,
            g,
            delta0[i],
            xur[i],
            int(p[C.road]),
            damp_idx[i],
            road_z,
            road_zd,
            cs_tab,
            h,
            nsteps,
            decim,
            nsub,
            xbound,
            SUMS,
            wk,
            rec,
            (ms + mu) * g,
            Ad,
            Bd,
            Cd,
            Dd,
            traj,
            keep_idx,
            i,
        )
        status[i] = st
        if st != 0:
            for q in range(metrics.shape[1]):
                metrics[i, q] = np.nan
        else:
            finish_metrics(SUMS[:, 0], rec[:, :, 0], nout, h * decim, SETTLE_BAND, metrics[i])


cache_on_sources(_hw_kernel, _SOURCES)
