"""Central LQR of the half car and LQ wheelbase preview.

Two designs on the half car's linear model (:func:`suspension_ctrl.vehicle.linearize`):

- :func:`central_lqr`: continuous-time LQR on all eight states, both axle forces at once,
  with weights on the heave and pitch accelerations, both travels, both tyre deflections
  and both forces (:func:`central_lqr_weights`); on the full car (14 states, four forces)
  the roll acceleration is weighed too. The accelerations depend on the forces,
  so they enter through the output equation, as the quarter car's
  :func:`~suspension_ctrl.sliding.lqr_weights` does: ``Q = C' W C``, ``N = C' W D``,
  ``R = D' W D + w_u I``.
- :func:`preview_lqr`: the discrete-time LQ wheelbase preview. The rear wheel meets the
  front's road ``L / v`` seconds (``n_d`` samples of ``ts``) later, so once the front has
  passed over it, the rear's road is known ``n_d`` samples ahead. The design augments the
  sampled car with the road: the front's height now ``zr_f`` and a chain of the rear's
  heights ``zr_r(k), zr_r(k + 1), ..., zr_r(k + m)`` (``m <= n_d`` the preview used). The
  road the design believes is ISO 8608's height as first-order filtered white noise (the
  usual shaping filter, pole at the band's lower edge: ``z(k + 1) = alpha z(k) + w``,
  ``alpha = exp(-2 pi n_min v ts)``); the chain shifts the known samples, and the newest
  one follows the same filter. The gain comes from the augmented system's discrete
  Riccati equation, solved by blocks: the car's own (``control.dlqr``), then a Stein
  equation for the car-road coupling, whose solution makes the preview gains (the classic
  ``K_r(j)`` built from ``(A_c')^j``: they fade as the closed loop's slowest mode).
  ``m = 0`` is the same LQ design without preview: it knows the road under each wheel now
  (the tyre deflections), nothing ahead.

The sampled car is exact for a force held over a sample and a road linear between samples
(the tyre damper sees the road's rate, ``(z(k + 1) - z(k)) / ts``). :func:`simulate_preview`
runs a design's closed loop on a real road (the rear's the front's delayed, by
:func:`~suspension_ctrl.wheel_roads.half_car_roads`) on a grid ``substeps`` times finer
than the controller's, the force held, so that the accelerations are resolved for ISO
2631's ``Wk`` weighting.

Modal skyhook (:func:`modal_skyhook`) damps the heave and the pitch modes against the sky
separately, a force ``-c_heave heave_vel`` and a moment ``-c_pitch pitch_vel`` shared
between the axles; :func:`axle_skyhook` is the quarter car's skyhook on each axle's body
velocity. On the decoupled car (``I = M a b``) with each axle's damping proportional to
its corner's mass the two are the same law.

Units: heights m, forces N, accelerations m/s^2 and rad/s^2, ``ts`` s, speed m/s.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import control as ct
import numpy as np
import scipy.linalg

from ._validation import ParameterError, ParameterTypeError, check_nonnegative, check_positive
from .metrics import weighted_rms
from .roads import ISO8608_BAND, Road
from .vehicle import FULL_CAR_CORNERS, FULL_CAR_STATES, HALF_CAR_STATES, linearize
from .vehicle_params import FullCarParams, HalfCarParams, _car_params
from .wheel_roads import half_car_roads

__all__ = [
    "CENTRAL_LQR_OUTPUTS",
    "FULL_CAR_OUTPUTS_WEIGHED",
    "central_lqr_weights",
    "central_lqr",
    "PreviewDesign",
    "preview_lqr",
    "PreviewRun",
    "simulate_preview",
    "modal_skyhook",
    "axle_skyhook",
]

#: The half car's outputs the central LQR weighs, in the order of its weights.
CENTRAL_LQR_OUTPUTS = (
    "heave_acc",
    "pitch_acc",
    "susp_travel_f",
    "susp_travel_r",
    "tyre_defl_f",
    "tyre_defl_r",
)
_FORCES = ["u_f", "u_r"]
#: The full car's outputs the central LQR weighs (with ``roll_acc``).
FULL_CAR_OUTPUTS_WEIGHED = (
    "heave_acc",
    "pitch_acc",
    "roll_acc",
    *(f"susp_travel_{c}" for c in FULL_CAR_CORNERS),
    *(f"tyre_defl_{c}" for c in FULL_CAR_CORNERS),
)


def _params(params: Any, who: str) -> HalfCarParams:
    return _car_params(params, who, (HalfCarParams,))


def _weights(
    heave_acc: float, pitch_acc: float, travel: float, tyre: float, force: float
) -> tuple[np.ndarray, float]:
    w = [
        check_nonnegative("heave_acc weight", heave_acc, unit="1/(m/s^2)^2"),
        check_nonnegative("pitch_acc weight", pitch_acc, unit="1/(rad/s^2)^2"),
        check_nonnegative("travel weight", travel, unit="1/m^2"),
        check_nonnegative("tyre weight", tyre, unit="1/m^2"),
    ]
    wu = check_positive(
        "force weight", force, unit="1/N^2", fix="R must be positive definite: pass > 0."
    )
    W = np.diag([w[0], w[1], w[2], w[2], w[3], w[3]])
    return W, wu


def _weighted_rows(
    lin: ct.StateSpace, names: Sequence[str] = CENTRAL_LQR_OUTPUTS
) -> tuple[np.ndarray, np.ndarray]:
    rows = [lin.output_labels.index(n) for n in names]
    return np.asarray(lin.C)[rows], np.asarray(lin.D)[rows]


def _static(
    K: np.ndarray,
    name: str,
    inputs: Sequence[str] = HALF_CAR_STATES,
    outputs: Sequence[str] = _FORCES,
    dt: float | None = None,
) -> ct.StateSpace:
    # the static gain u = -K x (no state) every law of this module returns; dt for a
    # sampled one (None: continuous)
    nu, nx = K.shape
    A, B, C = np.zeros((0, 0)), np.zeros((0, nx)), np.zeros((nu, 0))
    kw: dict[str, Any] = {} if dt is None else {"dt": dt}
    return ct.ss(A, B, C, -K, inputs=list(inputs), outputs=list(outputs), name=name, **kw)


def _car(params: Any, who: str) -> HalfCarParams | FullCarParams:
    return _car_params(params, who, (HalfCarParams, FullCarParams))


def _central(
    p: HalfCarParams | FullCarParams, w: tuple[float, float, float, float, float, float]
) -> tuple[ct.StateSpace, np.ndarray, np.ndarray, np.ndarray]:
    """The linear car and ``(Q, R, N)`` of the central cost (half or full car)."""
    heave_acc, pitch_acc, roll_acc, travel, tyre, force = w
    # checked on the half car too (ignored there), so a bad value is never silently taken
    check_nonnegative("roll_acc weight", roll_acc, unit="1/(rad/s^2)^2")
    lin = linearize(p)
    W, wu = _weights(heave_acc, pitch_acc, travel, tyre, force)  # checks every weight
    names: Sequence[str] = CENTRAL_LQR_OUTPUTS
    nu = 2
    if isinstance(p, FullCarParams):
        names, nu = FULL_CAR_OUTPUTS_WEIGHED, 4
        W = np.diag([heave_acc, pitch_acc, roll_acc, *[travel] * 4, *[tyre] * 4])
    C, D = _weighted_rows(lin, names)
    Du = D[:, :nu]
    Q = C.T @ W @ C
    R = Du.T @ W @ Du + wu * np.eye(nu)
    N = C.T @ W @ Du
    return lin, 0.5 * (Q + Q.T), 0.5 * (R + R.T), N  # exactly symmetric, as lqr checks


def central_lqr_weights(
    params: HalfCarParams | FullCarParams | None = None,
    *,
    heave_acc: float = 1.0,
    pitch_acc: float = 1.0,
    roll_acc: float = 1.0,
    travel: float = 1e4,
    tyre: float = 4e4,
    force: float = 1e-5,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(Q, R, N)`` of the central LQ cost of the half car (or the full car).

    ``J = int y' W y + w_u |u|^2 dt`` with ``y`` the outputs :data:`CENTRAL_LQR_OUTPUTS`
    of the half car (:data:`FULL_CAR_OUTPUTS_WEIGHED` of the full car, with roll) on a level
    road (``y = C x + D u``, ``tyre_defl = x3``) and ``W`` diagonal: the acceleration
    weights, ``travel`` on each travel, ``tyre`` on each tyre deflection. Hence
    ``Q = C' W C``, ``R = D' W D + w_u I``, ``N = C' W D`` (the accelerations depend on the
    forces).

    Parameters
    ----------
    params : HalfCarParams or FullCarParams, optional
        The car (default :func:`~suspension_ctrl.vehicle_params.mathworks_half_car`).
    heave_acc : float
        Weight on heave acceleration, 1/(m/s^2)^2 (>= 0).
    pitch_acc : float
        Weight on pitch acceleration, 1/(rad/s^2)^2 (>= 0).
    roll_acc : float
        Weight on roll acceleration, 1/(rad/s^2)^2 (>= 0; the full car only).
    travel : float
        Weight on each suspension travel, 1/m^2 (>= 0).
    tyre : float
        Weight on each tyre deflection, 1/m^2 (>= 0).
    force : float
        Weight on each corner's force, 1/N^2 (> 0). The defaults are the quarter car's
        :func:`~suspension_ctrl.sliding.lqr_weights`.

    Returns
    -------
    tuple of numpy.ndarray
        ``Q`` (n, n), ``R`` (m, m), ``N`` (n, m) on the states of
        :func:`~suspension_ctrl.vehicle.linearize` (8 half car, 14 full car) and its force
        inputs (``u_f, u_r`` or ``u_fl .. u_rr``).

    Raises
    ------
    ParameterTypeError
        ``params`` is neither car.
    ParameterError
        A negative weight, or a force weight that is not positive.

    Examples
    --------
    >>> from suspension_ctrl.vehicle_params import mathworks_full_car
    >>> Q, R, N = central_lqr_weights()
    >>> Q.shape, R.shape, N.shape
    ((8, 8), (2, 2), (8, 2))
    >>> central_lqr_weights(mathworks_full_car())[1].shape
    (4, 4)
    >>> bool(np.all(np.linalg.eigvalsh(R) > 0))
    True
    """
    p = _car(params, "central_lqr_weights")
    _, Q, R, N = _central(p, (heave_acc, pitch_acc, roll_acc, travel, tyre, force))
    return Q, R, N


def central_lqr(
    params: HalfCarParams | FullCarParams | None = None,
    *,
    heave_acc: float = 1.0,
    pitch_acc: float = 1.0,
    roll_acc: float = 1.0,
    travel: float = 1e4,
    tyre: float = 4e4,
    force: float = 1e-5,
    name: str = "central_lqr",
) -> ct.StateSpace:
    """Central LQR: every corner's force from all the car's states, ``u = -K x``.

    ``K`` is python-control's ``lqr`` on the linearised half car (or full car) and the
    weights of :func:`central_lqr_weights` (the same keywords).

    Parameters
    ----------
    params : HalfCarParams or FullCarParams, optional
        The plant the design believes (default: the MathWorks half car).
    heave_acc, pitch_acc, roll_acc, travel, tyre, force : float
        The weights of :func:`central_lqr_weights`.
    name : str
        System name.

    Returns
    -------
    control.StateSpace
        A static gain (no state): inputs the car's states
        (:data:`~suspension_ctrl.vehicle.HALF_CAR_STATES` or ``FULL_CAR_STATES``; m, m/s,
        rad, rad/s), outputs its forces ``u_f, u_r`` (``u_fl .. u_rr``), N; ``D = -K``. It
        plugs into :func:`~suspension_ctrl.vehicle.half_car` (``full_car``) by names.

    Raises
    ------
    ParameterTypeError
        ``params`` is neither car.
    ParameterError
        A bad weight (see :func:`central_lqr_weights`).

    Examples
    --------
    >>> from suspension_ctrl.vehicle import linearize
    >>> ctrl = central_lqr()
    >>> ctrl.input_labels[:2], ctrl.output_labels
    (['heave', 'heave_vel'], ['u_f', 'u_r'])
    >>> lin = linearize()
    >>> A_cl = lin.A + lin.B[:, :2] @ ctrl.D   # u = D x
    >>> bool(np.linalg.eigvals(A_cl).real.max() < 0)
    True
    """
    p = _car(params, "central_lqr")
    lin, Q, R, N = _central(p, (heave_acc, pitch_acc, roll_acc, travel, tyre, force))
    nu = R.shape[0]
    K, _, _ = ct.lqr(np.asarray(lin.A), np.asarray(lin.B)[:, :nu], Q, R, N)
    states = HALF_CAR_STATES if nu == 2 else FULL_CAR_STATES
    return _static(np.asarray(K), name, states, lin.input_labels[:nu])


def _sampled_car(
    lin: ct.StateSpace, ts: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``x(k+1) = Ad x + Bd u + Gz z(k) + Gs s(k)``: force held, road ``z`` linear over the
    sample with rate ``s`` (Van Loan's block exponential of ``(x, u, z, s)``)."""
    A, B = np.asarray(lin.A), np.asarray(lin.B)
    n = A.shape[0]
    M = np.zeros((n + 6, n + 6))
    M[:n, :n] = A
    M[:n, n : n + 4] = B[:, :4]  # u_f, u_r, zr_f, zr_r
    M[:n, n + 4 : n + 6] = B[:, 4:6]  # zrdot_f, zrdot_r = s
    M[n + 2 : n + 4, n + 4 : n + 6] = np.eye(2)  # z' = s
    E = scipy.linalg.expm(M * ts)[:n]
    return E[:, :n], E[:, n : n + 2], E[:, n + 2 : n + 4], E[:, n + 4 : n + 6]


def _structured_dare(
    A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray, N: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The augmented DARE by blocks: the road ``r`` is exogenous (``A`` upper block
    triangular, ``B`` zero on it), so ``P_xx`` is the car's own DARE, ``P_xr`` a Stein
    equation ``P_xr = A_c' P_xr A_r + (A_c' P_xx A_xr + Q_xr - K_x' N_r')`` and ``P_rr``
    a Lyapunov one. A full DARE would carry the road filter's pole (``alpha`` -> 1 at
    low speed) as an uncontrollable mode next to the unit circle, which the solver reports
    as inaccurate; the blocks never put it in the same problem as the car's."""
    Ax, Axr, Ar = A[:8, :8], A[:8, 8:], A[8:, 8:]
    Bx = B[:8]
    Kx, Pxx, _ = ct.dlqr(Ax, Bx, Q[:8, :8], R, N[:8])
    Kx, Pxx = np.asarray(Kx), np.asarray(Pxx)
    G = R + Bx.T @ Pxx @ Bx
    Ac = Ax - Bx @ Kx
    rhs = Ac.T @ Pxx @ Axr + Q[:8, 8:] - Kx.T @ N[8:].T
    # P_xr - A_c' P_xr A_r = rhs  <=>  A_c'^-1 P_xr - P_xr A_r = A_c'^-1 rhs (A_c invertible:
    # a sampled continuous loop has no pole at 0; A_r, a shift, is singular)
    AcTi = np.linalg.inv(Ac.T)
    Pxr = scipy.linalg.solve_sylvester(AcTi, -Ar, AcTi @ rhs)
    Kr = np.linalg.solve(G, Bx.T @ Pxx @ Axr + Bx.T @ Pxr @ Ar + N[8:].T)
    Crr = Axr.T @ Pxx @ Axr + Axr.T @ Pxr @ Ar + Ar.T @ Pxr.T @ Axr + Q[8:, 8:] - Kr.T @ G @ Kr
    Prr = scipy.linalg.solve_discrete_lyapunov(Ar.T, 0.5 * (Crr + Crr.T))
    K = np.hstack([Kx, Kr])
    P = np.block([[Pxx, Pxr], [Pxr.T, Prr]])
    return K, P


@dataclass(frozen=True, eq=False)
class PreviewDesign:
    """An LQ wheelbase-preview design of the half car (returned by :func:`preview_lqr`).

    The augmented state is ``xi = (x, zr_f, zr_r(k), ..., zr_r(k + m))``: the car's eight
    states (:data:`~suspension_ctrl.vehicle.HALF_CAR_STATES`), the front road now and the
    rear's chain, ``m + 1`` samples. The law is ``u = -K xi`` (N).

    Parameters
    ----------
    ts : float
        Sampling interval, s.
    speed : float
        Vehicle speed, m/s.
    delay : int
        ``n_d = L / (v ts)``: samples between the front and the rear meeting a point.
    preview : int
        ``m``: rear samples ahead the law uses (``0 <= m <= n_d``).
    alpha : float
        Pole of the road height's shaping filter in the design, per sample.
    A, B : numpy.ndarray
        Augmented model ``xi(k+1) = A xi + B u`` (the road's noise left out), the road's
        newest samples predicted by the filter.
    Q, R, N : numpy.ndarray
        The per-sample cost ``xi' Q xi + 2 xi' N u + u' R u``.
    K : numpy.ndarray
        The gain, ``(2, 10 + m)``: N per unit of each state of ``xi``.
    P : numpy.ndarray
        The discrete Riccati solution.
    state_names : tuple of str
        Names of ``xi``.

    Examples
    --------
    >>> d = preview_lqr(preview=3)
    >>> d.state_names[8:], d.K.shape
    (('zr_f', 'zr_r_0', 'zr_r_1', 'zr_r_2', 'zr_r_3'), (2, 13))
    """

    ts: float
    speed: float
    delay: int
    preview: int
    alpha: float
    A: np.ndarray
    B: np.ndarray
    Q: np.ndarray
    R: np.ndarray
    N: np.ndarray
    K: np.ndarray
    P: np.ndarray
    state_names: tuple[str, ...]

    @property
    def feedback(self) -> np.ndarray:
        """Feedback gain on the car's eight states, (2, 8).

        Examples
        --------
        >>> preview_lqr(preview=0).feedback.shape
        (2, 8)
        """
        return self.K[:, :8]

    @property
    def preview_gains(self) -> np.ndarray:
        """Preview gains on the rear road ``zr_r(k + j)``, ``j = 0..m``, (2, m + 1), N/m.

        Examples
        --------
        >>> preview_lqr(preview=4).preview_gains.shape
        (2, 5)
        """
        return self.K[:, 9:]

    @property
    def memory(self) -> float:
        """The loop's memory: the slowest time constant of the closed-loop car
        ``Ad - Bd K_x``, s (``-ts / ln max|eig|``).

        Examples
        --------
        >>> 0.0 < preview_lqr(preview=0).memory < 2.0
        True
        """
        Acl = self.A[:8, :8] - self.B[:8] @ self.feedback
        rho = float(np.max(np.abs(np.linalg.eigvals(Acl))))
        return -self.ts / float(np.log(rho))

    def controller(self, name: str = "preview_lqr") -> ct.StateSpace:
        """The law as a named discrete static gain (``dt = ts``).

        Returns
        -------
        control.StateSpace
            Inputs :attr:`state_names`, outputs ``u_f, u_r`` (N), ``D = -K``.

        Examples
        --------
        >>> c = preview_lqr(preview=1).controller()
        >>> c.dt, c.output_labels
        (0.005, ['u_f', 'u_r'])
        """
        return _static(self.K, name, self.state_names, _FORCES, dt=self.ts)


def preview_lqr(
    params: HalfCarParams | None = None,
    *,
    speed: float = 20.0,
    ts: float = 0.005,
    preview: int | None = None,
    n_min: float = ISO8608_BAND[0],
    heave_acc: float = 1.0,
    pitch_acc: float = 1.0,
    travel: float = 1e4,
    tyre: float = 4e4,
    force: float = 1e-5,
) -> PreviewDesign:
    """The discrete LQ wheelbase-preview design of the half car.

    Parameters
    ----------
    params : HalfCarParams, optional
        The plant the design believes (default: the MathWorks half car).
    speed : float
        Vehicle speed ``v``, m/s (> 0).
    ts : float
        Sampling interval, s (> 0); ``L / (v ts)`` must be an integer ``n_d >= 1``
        (within 1e-6), so that the rear's road is the front's, sample for sample.
    preview : int, optional
        ``m``, rear samples ahead used, ``0 .. n_d`` (default ``n_d``, all the wheelbase
        gives). 0 is the LQ design without preview.
    n_min : float
        Lower band edge of the road, cycles/m: the design's road filter pole
        ``alpha = exp(-2 pi n_min v ts)``.
    heave_acc, pitch_acc, travel, tyre, force : float
        The weights of :func:`central_lqr_weights`, here on each sample.

    Returns
    -------
    PreviewDesign

    Raises
    ------
    ParameterTypeError
        ``params`` is not a HalfCarParams.
    ParameterError
        A bad speed, ts, weight or preview, or ``L / (v ts)`` not an integer.

    Examples
    --------
    >>> d = preview_lqr()                  # 2.1 m at 20 m/s, 5 ms: 21 samples
    >>> d.delay, d.preview
    (21, 21)
    >>> bool(np.abs(np.linalg.eigvals(d.A - d.B @ d.K)).max() < 1)
    True
    """
    p = _params(params, "preview_lqr")
    v = check_positive("speed", speed, unit="m/s")
    dt = check_positive("ts", ts, unit="s")
    lo = check_positive("n_min", n_min, unit="cycles/m")
    W, wu = _weights(heave_acc, pitch_acc, travel, tyre, force)
    ratio = p.wheelbase / (v * dt)
    nd = int(round(ratio))
    if nd < 1 or abs(ratio - nd) > 1e-6:
        raise ParameterError(
            f"preview_lqr needs L / (v ts) to be an integer >= 1 so the rear's road is the "
            f"front's delayed by whole samples; received L = {p.wheelbase:g} m, v = {v:g} "
            f"m/s, ts = {dt:g} s (ratio {ratio:.6g}). Choose ts = L / (v n) for an integer n."
        )
    m = nd if preview is None else preview
    if isinstance(m, bool) or not isinstance(m, (int, np.integer)) or not 0 <= m <= nd:
        raise ParameterError(
            f"preview must be an integer in 0 .. {nd} (the samples the wheelbase gives at "
            f"{v:g} m/s); received {preview!r}."
        )
    m = int(m)
    alpha = float(np.exp(-2.0 * np.pi * lo * v * dt))
    lin = linearize(p)
    Ad, Bd, Gz, Gs = _sampled_car(lin, dt)
    n = 8 + 1 + m + 1
    i_f, i_r = 8, 9  # zr_f, zr_r(k) in xi
    Sz = np.zeros((2, n))  # road now
    Sz[0, i_f], Sz[1, i_r] = 1.0, 1.0
    Ar = np.zeros((n - 8, n))  # the road's rows: filter and chain shift
    Ar[0, i_f] = alpha
    for j in range(m):
        Ar[1 + j, i_r + j + 1] = 1.0
    Ar[1 + m, i_r + m] = alpha
    Sn = np.zeros((2, n))  # road one sample on
    Sn[0] = Ar[0]
    Sn[1] = Ar[1]
    S = (Sn - Sz) / dt  # the road's rate over the sample
    top = np.hstack([Ad, np.zeros((8, n - 8))]) + Gz @ Sz + Gs @ S
    A = np.vstack([top, Ar])
    B = np.vstack([Bd, np.zeros((n - 8, 2))])
    C, D = _weighted_rows(lin)
    Cz = np.hstack([C, np.zeros((6, n - 8))]) + D[:, 2:4] @ Sz + D[:, 4:6] @ S
    Du = D[:, :2]
    Q = Cz.T @ W @ Cz
    R = Du.T @ W @ Du + wu * np.eye(2)
    N = Cz.T @ W @ Du
    Q, R = 0.5 * (Q + Q.T), 0.5 * (R + R.T)
    K, P = _structured_dare(A, B, Q, R, N)
    names = (*HALF_CAR_STATES, "zr_f", *(f"zr_r_{j}" for j in range(m + 1)))
    return PreviewDesign(dt, v, nd, m, alpha, A, B, Q, R, N, np.asarray(K), np.asarray(P), names)


@dataclass(frozen=True)
class PreviewRun:
    """Measures of a :func:`simulate_preview` run (after the ``settle`` time).

    Parameters
    ----------
    cost : float
        Mean LQ running cost ``y' W y + w_u |u|^2`` (the design's weights), 1.
    rear_cost : float
        Its rear axle's part: rear travel, rear tyre deflection and rear force terms, 1.
    wk_heave : float
        ISO 2631 Wk-weighted RMS heave acceleration at the CG, m/s^2.
    wk_seat : float
        Wk-weighted RMS vertical acceleration at the seat (``params.seat_x``), m/s^2.
    wk_rear : float
        Wk-weighted RMS body acceleration over the rear axle, m/s^2.
    rms_heave_acc : float
        RMS heave acceleration (unweighted, as the LQ cost weighs it), m/s^2.
    rms_pitch_acc : float
        RMS pitch acceleration, rad/s^2.
    rms_force_r : float
        RMS rear force, N.

    Examples
    --------
    >>> PreviewRun(1.0, 0.5, 0.3, 0.3, 0.4, 1.0, 0.5, 100.0).rear_cost
    0.5
    """

    cost: float
    rear_cost: float
    wk_heave: float
    wk_seat: float
    wk_rear: float
    rms_heave_acc: float
    rms_pitch_acc: float
    rms_force_r: float


def simulate_preview(
    design: PreviewDesign,
    front: Road,
    duration: float,
    *,
    params: HalfCarParams | None = None,
    substeps: int = 5,
    settle: float = 2.0,
    heave_acc: float = 1.0,
    pitch_acc: float = 1.0,
    travel: float = 1e4,
    tyre: float = 4e4,
    force: float = 1e-5,
) -> PreviewRun:
    """Run a design's sampled closed loop on the linear half car and a real road.

    The rear's road is :func:`~suspension_ctrl.wheel_roads.half_car_roads`' (the front's
    delayed by ``L / v``). The controller samples at ``design.ts`` and holds its force; the
    car is stepped exactly on a grid ``substeps`` times finer, the road linear between
    its points. The law reads the front's road now and the rear's ``m`` samples ahead, which
    the front met ``n_d - j`` samples ago.

    Parameters
    ----------
    design : PreviewDesign
        The law.
    front : Road
        The front wheel's road (driven at ``design.speed``).
    duration : float
        Simulated time, s.
    params : HalfCarParams, optional
        The true linear car (default: the MathWorks half car).
    substeps : int
        Plant steps per control sample (>= 1); the fine grid is also the Wk filter's
        (``design.ts / substeps <= 1 ms`` resolves its band).
    settle : float
        Leading time left out of the measures, s.
    heave_acc, pitch_acc, travel, tyre, force : float
        The cost's weights (those of the design by default).

    Returns
    -------
    PreviewRun

    Raises
    ------
    ParameterTypeError
        ``design`` is not a PreviewDesign or ``params`` not a HalfCarParams.
    ParameterError
        A bad duration, settle or substeps.

    Examples
    --------
    >>> from suspension_ctrl import roads
    >>> d = preview_lqr(preview=0)
    >>> r = simulate_preview(d, roads.iso8608("C", 20.0, seed=1), 3.0, settle=1.0)
    >>> bool(0 < r.wk_heave < 5 and 0 < r.rear_cost < r.cost)
    True
    """
    if not isinstance(design, PreviewDesign):
        raise ParameterTypeError(
            f"simulate_preview needs a PreviewDesign (from preview_lqr); received "
            f"{type(design).__name__}."
        )
    p = _params(params, "simulate_preview")
    T = check_positive("duration", duration, unit="s")
    t0 = check_nonnegative("settle", settle, unit="s")
    if t0 >= T:
        raise ParameterError(f"settle ({t0:g} s) must be shorter than duration ({T:g} s).")
    if isinstance(substeps, bool) or not isinstance(substeps, (int, np.integer)) or substeps < 1:
        raise ParameterError(f"substeps must be an integer >= 1; received {substeps!r}.")
    W, wu = _weights(heave_acc, pitch_acc, travel, tyre, force)
    h = design.ts / int(substeps)
    lin = linearize(p)
    Ad, Bd, Gz, Gs = _sampled_car(lin, h)
    wr = half_car_roads(front, design.speed, p.wheelbase)
    nk = int(np.ceil(T / design.ts))
    # road heights on the fine grid, and (for the chain) up to n_d samples ahead at the rear
    t = np.arange((nk + design.preview) * substeps + 1) * h
    zf, zr = wr.z(t)
    m = design.preview
    C_all, D_all = np.asarray(lin.C), np.asarray(lin.D)
    C, D = _weighted_rows(lin)
    extra = [lin.output_labels.index(n) for n in ("seat_acc", "body_acc_r")]
    rows = np.vstack([C, C_all[extra]])
    drows = np.vstack([D, D_all[extra]])
    nf = nk * substeps
    road = np.column_stack([zf, zr])
    rate = np.diff(road, axis=0) / h  # linear between the grid's points
    # one product per fine step: [x(i+1); y(i)] = M [x(i); u; z(i); s(i)]
    Mx = np.vstack([np.hstack([Ad, Bd, Gz, Gs]), np.hstack([rows, drows])])
    ys = np.empty((nf, 8))
    us = np.empty((nf, 2))
    v = np.zeros(14)
    for k in range(nk):
        i0 = k * substeps
        # the rear's road ahead: the front met it n_d - j samples ago (exact samples)
        chain = zr[i0 : i0 + (m + 1) * substeps : substeps]
        u = -design.K @ np.concatenate([v[:8], [zf[i0]], chain])
        v[8:10] = u
        for i in range(i0, i0 + substeps):
            v[10:12] = road[i]
            v[12:14] = rate[i]
            out = Mx @ v
            ys[i] = out[8:]
            v[:8] = out[:8]
        us[i0 : i0 + substeps] = u
    tt = t[: nk * substeps]
    keep = tt >= t0
    y, uu = ys[keep], us[keep]
    terms = y[:, :6] ** 2 * np.diag(W) + 0.0
    cost = float(np.mean(terms.sum(axis=1) + wu * (uu**2).sum(axis=1)))
    rear = float(np.mean(terms[:, 3] + terms[:, 5] + wu * uu[:, 1] ** 2))
    tt = tt[keep]
    return PreviewRun(
        cost=cost,
        rear_cost=rear,
        wk_heave=weighted_rms(tt, y[:, 0]),
        wk_seat=weighted_rms(tt, y[:, 6]),
        wk_rear=weighted_rms(tt, y[:, 7]),
        rms_heave_acc=float(np.sqrt(np.mean(y[:, 0] ** 2))),
        rms_pitch_acc=float(np.sqrt(np.mean(y[:, 1] ** 2))),
        rms_force_r=float(np.sqrt(np.mean(uu[:, 1] ** 2))),
    )


def _skyhook(
    heave_vel: tuple[float, float], pitch_vel: tuple[float, float], name: str
) -> ct.StateSpace:
    # u = -K x on the body's velocities only: K's columns of heave_vel (N s/m) and
    # pitch_vel (N s/rad), rows u_f, u_r (the skyhooks' one gain layout)
    K = np.zeros((2, len(HALF_CAR_STATES)))
    K[:, HALF_CAR_STATES.index("heave_vel")] = heave_vel
    K[:, HALF_CAR_STATES.index("pitch_vel")] = pitch_vel
    return _static(K, name)


def modal_skyhook(
    params: HalfCarParams | None = None,
    *,
    c_heave: float = 6000.0,
    c_pitch: float = 10000.0,
    name: str = "modal_skyhook",
) -> ct.StateSpace:
    """Skyhook per body mode: a heave force and a pitch moment, mapped to the axle forces.

    ``F = -c_heave heave_vel`` (N) and ``T = -c_pitch pitch_vel`` (N m, the moment of
    :func:`~suspension_ctrl.equations.half_car_rhs`, ``I pitch'' = b f_r - a f_f``) are
    produced by ``u_f = (b F - T) / L``, ``u_r = (a F + T) / L``: the heave force makes no
    pitch moment and the moment no heave force.

    Parameters
    ----------
    params : HalfCarParams, optional
        The car (its ``a``, ``b``; default: the MathWorks half car).
    c_heave : float
        Heave skyhook damping, N s/m (>= 0).
    c_pitch : float
        Pitch skyhook damping, N m s/rad (>= 0).
    name : str
        System name.

    Returns
    -------
    control.StateSpace
        Static gain: inputs :data:`~suspension_ctrl.vehicle.HALF_CAR_STATES`, outputs
        ``u_f, u_r`` (N).

    Raises
    ------
    ParameterTypeError
        ``params`` is not a HalfCarParams.
    ParameterError
        A negative damping.

    Examples
    --------
    >>> sky = modal_skyhook(c_heave=1000.0, c_pitch=0.0)
    >>> np.round(sky.D[:, 1], 3).tolist()   # heave_vel: shared b/L, a/L
    [-571.429, -428.571]
    """
    p = _params(params, "modal_skyhook")
    ch = check_nonnegative("c_heave", c_heave, unit="N s/m")
    cp = check_nonnegative("c_pitch", c_pitch, unit="N m s/rad")
    a, b, L = p.a, p.b, p.wheelbase
    # u = -K x: F = -ch hv gives u_f = b F / L, u_r = a F / L; T = -cp pv gives -T/L, T/L
    return _skyhook((b * ch / L, a * ch / L), (-cp / L, cp / L), name)


def axle_skyhook(
    params: HalfCarParams | None = None,
    *,
    c_front: float = 3000.0,
    c_rear: float = 3000.0,
    name: str = "axle_skyhook",
) -> ct.StateSpace:
    """The quarter car's skyhook on each axle: ``u_c = -c_c x2_c``.

    ``x2_f = heave_vel - a pitch_vel`` and ``x2_r = heave_vel + b pitch_vel`` are the body's
    velocities over the axles (m/s).

    Parameters
    ----------
    params : HalfCarParams, optional
        The car (its ``a``, ``b``; default: the MathWorks half car).
    c_front, c_rear : float
        Skyhook damping of each axle, N s/m (>= 0).
    name : str
        System name.

    Returns
    -------
    control.StateSpace
        Static gain: inputs :data:`~suspension_ctrl.vehicle.HALF_CAR_STATES`, outputs
        ``u_f, u_r`` (N).

    Raises
    ------
    ParameterTypeError
        ``params`` is not a HalfCarParams.
    ParameterError
        A negative damping.

    Examples
    --------
    >>> sky = axle_skyhook(c_front=1000.0, c_rear=0.0)
    >>> np.round(sky.D[0, [1, 3]], 3).tolist()   # -c_f (heave_vel - a pitch_vel), a = 0.9
    [-1000.0, 900.0]
    """
    p = _params(params, "axle_skyhook")
    cf = check_nonnegative("c_front", c_front, unit="N s/m")
    cr = check_nonnegative("c_rear", c_rear, unit="N s/m")
    return _skyhook((cf, cr), (-cf * p.a, cr * p.b), name)
