"""Linear sliding surfaces designed on the quarter car's linear model.

A linear state surface ``sigma = c1 x1 + x2 + c3 x3 + c4 x4`` (x1 body height, x2 body
velocity, x3 wheel height, x4 wheel velocity; m and m/s) is normalised by its body-velocity
coefficient 1. With ``B`` the force column of :func:`~suspension_ctrl.blocks.linearize`
(``B = (0, 1/ms, 0, -1/mu)``), ``sigma' = ... + g u`` with ``g = C B = 1/ms - c4/mu``
(1/kg), which must be > 0 for the law ``u = -(...)/g`` to push ``sigma`` towards zero.

**Sliding motion.** On ``sigma = 0`` the equivalent control ``u_eq = -(C A x)/(C B)``
keeps ``sigma' = 0``, and the car moves on the three-dimensional manifold with
``x' = (I - B (CB)^-1 C) A x`` (level road). Both designs work in Utkin's *regular form*:
the coordinates ::

    r = (x1, x3, x4 - (b4/b2) x2) = (x1, x3, x4 + (ms/mu) x2),   v = x2

(``r3`` is the total vertical momentum over ``mu``, which the force does not change) make
``T B = (0, 0, 0, b2)``, so ``r' = A11 r + A12 v`` and the surface ``v = -M r`` acts as a
state feedback on the reduced third-order system. The sliding motion is
``r' = (A11 - A12 M) r`` and ``M`` maps back to ``c`` by
``(c1, 1, c3, c4) = (M, 1) T / (1 - M3 b4/b2)`` (the normalisation; ``g > 0`` exactly when
``1 - M3 b4/b2 > 0``).

* :func:`place_surface`: the three poles of the sliding motion are given (Ackermann's
  formula on ``(A11, A12)``).
* :func:`evaluate_surface`: the sliding motion and cost of given coefficients.
* :func:`search_surface`: the hyperplane of least true cost (a numerical search; see
  below why the Riccati hyperplane is not it).
* :func:`lq_surface`: the LQ-optimal sliding hyperplane of Utkin & Young (1978):
  ``M`` minimises ``int x'Qx dt`` over the sliding motion, by the Riccati equation of
  ``(A11, A12)`` with the cross-weighted cost ``(Q11, Q12, Q22)`` of ``Q`` in ``(r, v)``.

**When g > 0: the placement in closed form.** The sliding motion's poles are the zeros
of ``C (sI - A)^-1 B``; with ``x1/u = (mu s^2 + ct s + kt)/D(s)`` and
``x3/u = -ms s^2/D(s)`` its numerator is ::

    (mu - ms c4) s^3 + (c1 mu + ct - ms c3) s^2 + (c1 ct + kt) s + c1 kt,

and ``mu - ms c4 = ms mu g``. Poles with ``prod(s - p_i) = s^3 + a2 s^2 + a1 s + a0``
fix it up to a factor ``lam``: ``c1 kt = lam a0``, ``c1 ct + kt = lam a1`` give
``lam = kt / (a1 - a0 ct/kt)``, then ``c1 = lam a0/kt``, ``c4 = (mu - lam)/ms``,
``c3 = (c1 mu + ct - lam a2)/ms``. So ``g > 0`` exactly when ``a1/a0 = sum 1/(-p_i)``
exceeds ``ct/kt`` (0.37 ms for the Lin & Kanellakopoulos tyre): only poles faster than
some 8000 rad/s violate it, and :func:`place_surface` refuses them. For given
coefficients, a stable motion with ``g < 0`` needs ``c1 < -kt/ct``.

**The weight and the body acceleration (a documented choice).**
:func:`lqr_weights` gives ``(Q, R, N)`` of
``w_a a^2 + w_t (x1 - x3)^2 + w_y x3^2 + w_u u^2`` with the body acceleration
``a = C_a x + D_a u``, which depends on the force. On the sliding manifold the force is
the equivalent control ``u = K_eq x``, ``K_eq = -(C A)/(C B)``; substituting it gives the
*state* weight ::

    Q_eq(c) = [I; K_eq]' [[Q, N], [N', R]] [I; K_eq]

whose integral is the exact cost (acceleration, travel, tyre deflection and force) of the
sliding motion of the surface ``c``. ``Q_eq`` depends on the surface itself, so
:func:`lq_surface` solves the *self-consistent* problem: it finds the ``c`` that is the
Utkin-Young hyperplane of its own weight ``Q_eq(c)`` (a fixed point, found by
:func:`scipy.optimize.root` from the hyperplane of the state part ``Q``, then checked).
At that surface the Riccati value ``r0' P r0`` *is* the true cost of its sliding motion,
and no other hyperplane does better under that (frozen) weight. It is **not** claimed to
minimise the true cost over all hyperplanes (even the placed poles -5, -10, -40 cost less,
2.41 against 2.64 on the scale below): under ``Q_eq(c)`` with ``c`` varying the
problem is not an LQ problem (the acceleration on the manifold depends on ``c``), and a
numerical search finds hyperplanes of much lower true cost (:func:`search_surface`; on the
Lin & Kanellakopoulos car with the default weights 0.47 against 2.64 for the mean over
initial states of scales 1 cm, 1 cm, 0.1 m/s: the searched surface leaves the wheel hop
alone, ``c3`` near 0, where the self-consistent one couples the wheel into the body).
``weight="state"`` gives the classical hyperplane of the state part ``Q`` alone (the
acceleration without the force's share ``D_a u``).

The road is level in both designs (``z = zdot = 0``): the road enters the wheel, which the
force cannot cancel, so it is not a design input.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import control as ct
import numpy as np
import scipy.linalg
import scipy.optimize

from . import surfaces
from ._deprecation import renamed_keyword
from ._validation import ParameterError, ParameterTypeError
from .blocks import PLANT_OUTPUTS, linearize
from .components import Param, check_values, declare
from .params import QuarterCarParams, lin_kanellakopoulos

__all__ = [
    "LQR_PARAMS",
    "lqr_weights",
    "SlidingSurfaceDesign",
    "place_surface",
    "lq_surface",
    "evaluate_surface",
    "search_surface",
    "regular_form",
]

#: The LQ cost's weights (the ``lqr`` registry entry's parameters and the LQ surface's):
#: body acceleration, travel, tyre deflection and force.
LQR_PARAMS: dict[str, Param] = declare(
    Param("q_acc", "1/(m/s^2)^2", 1.0, lo=0.0, doc="LQR weight on body acceleration"),
    Param("q_travel", "1/m^2", 1e4, lo=0.0, doc="LQR weight on suspension travel"),
    Param("q_tyre", "1/m^2", 4e4, lo=0.0, doc="LQR weight on tyre deflection"),
    Param("r_force", "1/N^2", 1e-5, lo=0.0, lo_open=True, doc="LQR weight on the force"),
)


def lqr_weights(
    belief: QuarterCarParams | None = None,
    *,
    body_acc: float = 1.0,
    travel: float = 1e4,
    tyre: float = 4e4,
    force: float = 1e-5,
    params: QuarterCarParams | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(Q, R, N)`` of ``J = int w_a a^2 + w_t (x1 - x3)^2 + w_y x3^2 + w_u u^2 dt``.

    The body acceleration ``a = C_a x + D_a u`` depends on ``u``, hence the cross term:
    ``Q = w_a C_a' C_a + w_t c_t' c_t + w_y c_y' c_y``, ``R = w_a D_a^2 + w_u``,
    ``N = w_a C_a' D_a``, on the states and input ``u`` of :func:`linearize`. ``x3`` is
    the tyre deflection for a level road (``z = 0``).

    Parameters
    ----------
    belief : QuarterCarParams, optional
        The plant the design believes (default: Lin & Kanellakopoulos).
    body_acc : float
        Weight on body acceleration, 1/(m/s^2)^2.
    travel : float
        Weight on suspension travel, 1/m^2.
    tyre : float
        Weight on tyre deflection, 1/m^2.
    force : float
        Weight on the force, 1/N^2 (> 0).
    params : QuarterCarParams, optional
        Deprecated name of ``belief`` (until 0.2; warns with ``DeprecationWarning``).

    Examples
    --------
    >>> Q, R, N = lqr_weights()
    >>> Q.shape, R.shape, N.shape
    ((4, 4), (1, 1), (4, 1))
    """
    belief = renamed_keyword("lqr_weights", "params", params, "belief", belief)
    belief = lin_kanellakopoulos() if belief is None else belief
    w = check_values(
        {"q_acc": body_acc, "q_travel": travel, "q_tyre": tyre, "r_force": force},
        LQR_PARAMS,
        "lqr_weights",
    )
    lin = linearize(belief)
    ia, it = PLANT_OUTPUTS.index("body_acc"), PLANT_OUTPUTS.index("susp_travel")
    Ca, Da = lin.C[ia : ia + 1], lin.D[ia : ia + 1, :1]
    ctr, cty = lin.C[it : it + 1], np.array([[0.0, 0.0, 1.0, 0.0]])
    Q = w["q_acc"] * Ca.T @ Ca + w["q_travel"] * ctr.T @ ctr + w["q_tyre"] * cty.T @ cty
    R = w["q_acc"] * Da.T @ Da + w["r_force"] * np.eye(1)
    N = w["q_acc"] * Ca.T @ Da
    return 0.5 * (Q + Q.T), R, N  # exactly symmetric, as control.lqr checks


#: relative tolerance of the independent checks of a design (poles, fixed point, Riccati)
_CHECK_RTOL = 1e-6


@dataclass(frozen=True, eq=False)
class SlidingSurfaceDesign:
    """A designed linear surface ``sigma = c1 x1 + x2 + c3 x3 + c4 x4`` and its sliding motion.

    Returned by :func:`place_surface`, :func:`lq_surface`, :func:`evaluate_surface` and
    :func:`search_surface`; independent of the
    :mod:`~suspension_ctrl.surfaces` classes (:meth:`surface` builds one).

    Parameters
    ----------
    c1 : float
        Coefficient of the body height x1, 1/s.
    c3 : float
        Coefficient of the wheel height x3, 1/s.
    c4 : float
        Coefficient of the wheel velocity x4, dimensionless.
    poles : numpy.ndarray
        The three poles of the sliding motion, 1/s (complex, sorted by real part).
    P : numpy.ndarray
        3 x 3 cost matrix in the reduced coordinates ``r = (x1, x3, x4 + (ms/mu) x2)``:
        the cost of the sliding motion from ``r0`` is ``r0' P r0``. The Riccati solution
        for :func:`lq_surface`; for :func:`place_surface` the Lyapunov solution of the
        placed motion under the same kind of weight (so the two can be compared).
    cost_matrix : numpy.ndarray
        4 x 4 ``T1' P T1`` on the plant states: the cost from a state ``x0`` on
        ``sigma = 0`` is ``x0' cost_matrix x0`` (``T1`` maps ``x`` to ``r``).
    Q : numpy.ndarray
        4 x 4 state weight on ``x`` whose integral the cost is (``Q_eq`` of the surface
        with the equivalent control, or the state part of ``lqr_weights``; see the module
        docstring).
    weights : dict
        The :func:`lqr_weights` knobs used (``body_acc``,
        ``travel``, ``tyre``, ``force``), ``weight`` (``"equivalent"`` or ``"state"``)
        and, for a search, ``x0_scale``.
    method : str
        ``"place"``, ``"lq"``, ``"given"`` or ``"search"``.
    g : float
        ``C B = 1/ms - c4/mu`` of the believed plant, 1/kg (> 0).
    transform : numpy.ndarray
        4 x 4 ``T`` with ``(r, v) = T x`` (the regular form's coordinates).
    belief : QuarterCarParams, optional
        The plant the design believes (None: Lin & Kanellakopoulos).

    Examples
    --------
    >>> d = place_surface([-5.0, -10.0, -40.0])
    >>> bool(d.g > 0), d.row.shape
    (True, (4,))
    >>> np.allclose(sorted(d.poles.real), [-40.0, -10.0, -5.0])
    True
    """

    c1: float
    c3: float
    c4: float
    poles: np.ndarray
    P: np.ndarray
    cost_matrix: np.ndarray
    Q: np.ndarray
    weights: dict[str, Any] = field(default_factory=dict)
    method: str = "place"
    g: float = float("nan")
    transform: np.ndarray = field(default_factory=lambda: np.eye(4))
    belief: QuarterCarParams | None = None

    @property
    def row(self) -> np.ndarray:
        """``C = (c1, 1, c3, c4)``: ``sigma = C x`` in m/s."""
        return np.array([self.c1, 1.0, self.c3, self.c4])

    def cost(self, x0: Any) -> float:
        """Cost ``int x'Qx dt`` of the sliding motion from ``x0`` (on ``sigma = 0``).

        Parameters
        ----------
        x0 : array_like
            Initial plant state ``(x1, x2, x3, x4)``, m and m/s, with ``C x0 = 0``.

        Returns
        -------
        float
            ``x0' cost_matrix x0`` (units of the weights times s).

        Examples
        --------
        >>> d = lq_surface()
        >>> x0 = np.array([0.01, -d.c1 * 0.01, 0.0, 0.0])  # sigma(x0) = 0
        >>> bool(d.cost(x0) > 0)
        True
        """
        x = np.asarray(x0, dtype=float).reshape(-1)
        if x.shape != (4,) or not np.all(np.isfinite(x)):
            raise ParameterError(
                f"x0 must be 4 finite plant states (x1, x2, x3, x4) in m and m/s; received {x0!r}."
            )
        scale = np.abs(self.row) @ np.abs(x)
        if abs(self.row @ x) > 1e-9 * max(scale, 1e-300):
            raise ParameterError(
                f"x0 is not on the surface: sigma(x0) = {self.row @ x:.3g} m/s; the cost is "
                "that of the sliding motion, which starts on sigma = 0. Set "
                "x2 = -(c1 x1 + c3 x3 + c4 x4)."
            )
        return float(x @ self.cost_matrix @ x)

    def motion(self, *, name: str = "sliding_motion") -> ct.StateSpace:
        """The ideal sliding motion on the road, as a python-control ``StateSpace``.

        On ``sigma = 0`` the equivalent control ``u = -(C A x + C E w)/(C B)`` (``E`` the
        road columns of :func:`~suspension_ctrl.blocks.linearize`, ``w = (z, zdot)``)
        holds the car on the surface. States are the reduced ``r = (x1, x3, x4 + (ms/mu)
        x2)`` (``x`` is recovered from ``T1 x = r, C x = 0``); inputs ``z`` (m), ``zdot``
        (m/s); outputs the plant's (``x1 .. x4``, ``body_acc``, ``susp_travel``,
        ``tyre_force``) and the force ``u`` (N). The limit of a sliding-mode controller
        with perfect states, no boundary layer and no force limit, on the believed plant.

        Parameters
        ----------
        name : str
            System name.

        Returns
        -------
        control.StateSpace
            Three states, inputs ``['z', 'zdot']``.

        Examples
        --------
        >>> m = place_surface([-5.0, -10.0, -40.0]).motion()
        >>> m.nstates, m.input_labels
        (3, ['z', 'zdot'])
        >>> np.allclose(sorted(np.linalg.eigvals(m.A).real), [-40.0, -10.0, -5.0])
        True
        """
        lin = linearize(lin_kanellakopoulos() if self.belief is None else self.belief)
        A = np.asarray(lin.A, dtype=float)
        B = np.asarray(lin.B, dtype=float)[:, :1]
        E = np.asarray(lin.B, dtype=float)[:, 1:]
        C = self.row
        L = np.linalg.inv(np.vstack([self.transform[:3], C]))[:, :3]  # x = L r on sigma = 0
        cb = float(C @ B[:, 0])
        Ku, Kw = -(C @ A) / cb, -(C @ E) / cb  # u = Ku x + Kw w
        Ar = self.transform[:3] @ (A + B @ Ku[None, :]) @ L
        Br = self.transform[:3] @ (E + B @ Kw[None, :])
        # y = C x + D (u, w) with u = Ku x + Kw w; the force itself is the last output
        Cl, Dl = np.asarray(lin.C, dtype=float), np.asarray(lin.D, dtype=float)
        Cx = np.vstack([Cl + Dl[:, :1] @ Ku[None, :], Ku[None, :]])
        Dw = np.vstack([Dl[:, 1:] + Dl[:, :1] @ Kw[None, :], Kw[None, :]])
        return ct.ss(
            Ar,
            Br,
            Cx @ L,
            Dw,
            inputs=["z", "zdot"],
            outputs=[*lin.output_labels, "u"],
            states=["r1", "r2", "r3"],
            name=name,
        )

    def surface(self) -> Any:
        """The surface as a :mod:`~suspension_ctrl.surfaces` object, ``StateSurface(c1, c3, c4)``.

        Returns
        -------
        surfaces.StateSurface
            For SMC designs, loops and sweeps.

        Raises
        ------
        ParameterError
            If this version of :mod:`~suspension_ctrl.surfaces` has no ``StateSurface``.

        Examples
        --------
        >>> d = place_surface([-5.0, -10.0, -40.0])
        >>> try:
        ...     s = d.surface()
        ... except ParameterError:
        ...     s = None  # surfaces.StateSurface not in this version
        """
        cls = getattr(surfaces, "StateSurface", None)
        if cls is None:
            raise ParameterError(
                "suspension_ctrl.surfaces has no StateSurface in this version, so the design "
                f"cannot be turned into a surface object; use its coefficients c1={self.c1:g}, "
                f"c3={self.c3:g}, c4={self.c4:g} (sigma = c1 x1 + x2 + c3 x3 + c4 x4)."
            )
        return cls(self.c1, self.c3, self.c4)


def regular_form(
    belief: QuarterCarParams | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The quarter car's linear model in Utkin's regular form.

    Parameters
    ----------
    belief : QuarterCarParams, optional
        The plant the design believes (default: Lin & Kanellakopoulos).

    Returns
    -------
    A : numpy.ndarray
        4 x 4 state matrix of :func:`~suspension_ctrl.blocks.linearize` (states x1..x4).
    B : numpy.ndarray
        4 x 1 force column (input ``u``, N).
    T : numpy.ndarray
        4 x 4 with ``(r1, r2, r3, v) = T x = (x1, x3, x4 - (b4/b2) x2, x2)``.
    TB : numpy.ndarray
        ``T B = (0, 0, 0, b2)``, exactly zero in its first three entries.

    Examples
    --------
    >>> A, B, T, TB = regular_form()
    >>> TB.ravel()[:3].tolist(), bool(TB[3, 0] > 0)
    ([0.0, 0.0, 0.0], True)
    """
    belief = lin_kanellakopoulos() if belief is None else belief
    if not isinstance(belief, QuarterCarParams):
        raise ParameterTypeError(
            f"belief must be a QuarterCarParams (the plant the design believes); received "
            f"{type(belief).__name__}. Use suspension_ctrl.params.lin_kanellakopoulos()."
        )
    lin = linearize(belief)
    A = np.asarray(lin.A, dtype=float)
    B = np.asarray(lin.B, dtype=float)[:, :1]
    b2, b4 = B[1, 0], B[3, 0]
    T = np.array(
        [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, -b4 / b2, 0.0, 1.0],
            [0.0, 1.0, 0.0, 0.0],
        ]
    )
    TB = T @ B
    TB[:3] = 0.0  # b4 - (b4/b2) b2: zero but for rounding
    return A, B, T, TB


def _parts(
    belief: QuarterCarParams | None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    A, B, T, _ = regular_form(belief)
    Az = T @ A @ np.linalg.inv(T)
    return A, B, T, Az[:3, :3], Az[:3, 3:]


def _unnormalised(M: np.ndarray, T: np.ndarray) -> np.ndarray:
    # sigma ~ M r + v = (M, 1) T x; its x2 coefficient is 1 - M3 b4/b2
    return np.asarray(np.concatenate([np.asarray(M, dtype=float).ravel(), [1.0]]) @ T)


def _normalise(
    M: np.ndarray, T: np.ndarray, B: np.ndarray, what: str, fix: str = ""
) -> tuple[np.ndarray, float]:
    row = _unnormalised(M, T)
    lead = row[1]  # the body-velocity coefficient before normalisation
    g = float(row @ B[:, 0]) / lead if lead != 0 else float("inf")
    if not (lead > 0 and np.isfinite(g) and g > 0):
        c4 = row[3] / lead if lead != 0 else float("inf")
        raise ParameterError(
            f"{what}: the surface has no admissible normalisation sigma = c1 x1 + x2 + c3 x3 "
            f"+ c4 x4 with g = C B = 1/ms - c4/mu > 0: its body-velocity coefficient before "
            f"normalisation is {lead:.4g} (must be > 0), giving c4 = {c4:.4g} and g = {g:.4g} "
            "1/kg <= 0. The sliding-mode law u = -(...)/g would push sigma away from zero. "
            + (fix or "Choose other weights: the wheel-velocity coefficient must stay below mu/ms.")
        )
    return row / lead, g


def _equivalent_weight(row: np.ndarray, A: np.ndarray, B: np.ndarray, W: np.ndarray) -> np.ndarray:
    # u_eq = K x, K = -(C A)/(C B), invariant to the scale of C; then [I; K]' W [I; K]
    K = -(row @ A) / float(row @ B[:, 0])
    IK = np.vstack([np.eye(4), K[None, :]])
    Qx = IK.T @ W @ IK
    return np.asarray(0.5 * (Qx + Qx.T))


def _reduced_weight(Qx: np.ndarray, T: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    Ti = np.linalg.inv(T)
    Qz = Ti.T @ Qx @ Ti
    Qz = 0.5 * (Qz + Qz.T)
    return Qz[:3, :3], Qz[:3, 3:], Qz[3:, 3:]


def _motion_cost(M: np.ndarray, Qx: np.ndarray, T: np.ndarray, A11: Any, A12: Any) -> np.ndarray:
    """Lyapunov cost matrix of the motion ``r' = (A11 - A12 M) r`` under ``Qx`` with v = -M r."""
    Q11, Q12, Q22 = _reduced_weight(Qx, T)
    IM = np.vstack([np.eye(3), -M])
    Qr = IM.T @ np.block([[Q11, Q12], [Q12.T, Q22]]) @ IM
    P = scipy.linalg.solve_continuous_lyapunov((A11 - A12 @ M).T, -Qr)
    return np.asarray(0.5 * (P + P.T))


def _check_poles(poles: Any) -> np.ndarray:
    try:
        p = np.asarray(poles, dtype=complex).reshape(-1)
    except (TypeError, ValueError):
        raise ParameterTypeError(
            f"poles must be three numbers (1/s, real or complex); received {poles!r}."
        ) from None
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise ParameterError(
            f"poles must be three finite poles of the sliding motion (1/s); received "
            f"{poles!r}. The motion on sigma = 0 is third order."
        )
    if np.any(p.real >= 0):
        raise ParameterError(
            f"every pole of the sliding motion must have a negative real part (1/s); "
            f"received {p.tolist()}. A pole at or right of the imaginary axis makes the car "
            "drift or grow on the surface."
        )
    cplx = p[np.abs(p.imag) > 0]
    if not np.allclose(np.sort_complex(cplx), np.sort_complex(cplx.conj()), rtol=1e-12, atol=0):
        raise ParameterError(
            f"complex poles must come in conjugate pairs (the surface is real); received "
            f"{p.tolist()}. Add the conjugate of each complex pole."
        )
    return p


def _sorted(p: np.ndarray) -> np.ndarray:
    return np.asarray(sorted(np.asarray(p, dtype=complex), key=lambda z: (z.real, z.imag)))


def _weights(
    belief: QuarterCarParams | None, body_acc: float, travel: float, tyre: float, force: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    Q, R, N = lqr_weights(belief, body_acc=body_acc, travel=travel, tyre=tyre, force=force)
    W = np.block([[Q, N], [N.T, R]])
    return Q, W, R


def place_surface(
    poles: Sequence[complex] | np.ndarray,
    belief: QuarterCarParams | None = None,
    *,
    body_acc: float = 1.0,
    travel: float = 1e4,
    tyre: float = 4e4,
    force: float = 1e-5,
) -> SlidingSurfaceDesign:
    """The surface whose sliding motion has the three given poles.

    The surface ``v = -M r`` of the regular form (module docstring) is a state feedback
    of the reduced system ``(A11, A12)``; ``M`` comes from Ackermann's formula
    (:func:`control.acker`, which accepts repeated poles) and is mapped back to
    ``(c1, c3, c4)``. The placed poles are checked against the eigenvalues of
    ``A11 - A12 M``.

    Parameters
    ----------
    poles : sequence of complex
        Three poles of the sliding motion, 1/s: negative real parts, complex ones in
        conjugate pairs.
    belief : QuarterCarParams, optional
        The plant the design believes (default: Lin & Kanellakopoulos).
    body_acc, travel, tyre, force : float
        :func:`lqr_weights` knobs for the reported cost
        ``P`` (with the equivalent control, as :func:`lq_surface`); they do not change
        the surface.

    Returns
    -------
    SlidingSurfaceDesign
        ``method="place"``; ``P`` is the Lyapunov cost of the placed motion.

    Raises
    ------
    ParameterError
        Poles not three, not in the open left half-plane or not in conjugate pairs; or a
        surface with ``g = 1/ms - c4/mu <= 0``.

    Examples
    --------
    With ``c3 = c4 = 0`` the paper's surface ``sigma = S x1 + x2`` has the pole ``-S`` and
    the wheel on its tyre, ``mu s^2 + ct s + kt = 0``; placing those poles returns it:

    >>> p = lin_kanellakopoulos()
    >>> wheel = np.roots([p.mu, p.ct, p.kt])
    >>> d = place_surface([-5.0, *wheel])
    >>> round(d.c1, 4), round(d.c3, 4) + 0.0, round(d.c4, 4) + 0.0
    (5.0, 0.0, 0.0)

    (to the accuracy of :func:`~suspension_ctrl.blocks.linearize`'s finite differences).
    """
    p = _check_poles(poles)
    A, B, T, A11, A12 = _parts(belief)
    M = np.real(np.asarray(ct.acker(A11, A12, p), dtype=float)).reshape(1, 3)
    got = _sorted(np.linalg.eigvals(A11 - A12 @ M))
    want = _sorted(p)
    # checked on the characteristic polynomial: well conditioned also for repeated poles,
    # whose eigenvalues split as the cube root of rounding
    scale = np.abs(p).max() ** np.arange(4)
    gap = np.abs(np.poly(A11 - A12 @ M) - np.real(np.poly(p))) / scale
    if not np.all(gap <= _CHECK_RTOL):
        raise ParameterError(
            f"place_surface: the placed sliding motion has poles {got.tolist()}, not the "
            f"requested {want.tolist()} (Ackermann's formula is ill-conditioned for them). "
            "Spread the poles or bring them nearer the car's own (1 .. 100 rad/s)."
        )
    row, g = _normalise(
        M,
        T,
        B,
        "place_surface",
        f"Choose slower poles: sum(1/(-p)) = {float(np.real(np.sum(-1.0 / p))):.4g} s must "
        "exceed ct/kt (module docstring).",
    )
    knobs = {"body_acc": body_acc, "travel": travel, "tyre": tyre, "force": force}
    return _equivalent(belief, row, g, M, got, "place", knobs, (A, B, T, A11, A12))


def _design(
    row: np.ndarray,
    g: float,
    P: np.ndarray,
    Q: np.ndarray,
    poles: np.ndarray,
    weights: dict[str, Any],
    method: str,
    T: np.ndarray,
    belief: QuarterCarParams | None,
) -> SlidingSurfaceDesign:
    # the one constructor of a design from a normalised row (c1, 1, c3, c4) and the cost
    # P of its sliding motion in the regular form's first three coordinates
    T1 = T[:3]
    return SlidingSurfaceDesign(
        c1=float(row[0]),
        c3=float(row[2]),
        c4=float(row[3]),
        poles=poles,
        P=P,
        cost_matrix=T1.T @ P @ T1,
        Q=Q,
        weights=weights,
        method=method,
        g=g,
        transform=T,
        belief=belief,
    )


def _equivalent(
    belief: QuarterCarParams | None,
    row: np.ndarray,
    g: float,
    M: np.ndarray,
    poles: np.ndarray,
    method: str,
    knobs: dict[str, float],
    parts: tuple[np.ndarray, ...],
    extra: dict[str, Any] | None = None,
) -> SlidingSurfaceDesign:
    # a design costed with the equivalent weight of its own row (place, given, search)
    A, B, T, A11, A12 = parts
    _, W, _ = _weights(belief, *(knobs[k] for k in ("body_acc", "travel", "tyre", "force")))
    Qx = _equivalent_weight(row, A, B, W)
    P = _motion_cost(M, Qx, T, A11, A12)
    weights = {**knobs, "weight": "equivalent", **(extra or {})}
    return _design(row, g, P, Qx, poles, weights, method, T, belief)


def _utkin_young(
    Qx: np.ndarray, T: np.ndarray, A11: np.ndarray, A12: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``(M, P)`` of ``min int x'Qx dt`` with ``r' = A11 r + A12 v`` (cross-weighted Riccati)."""
    Q11, Q12, Q22 = _reduced_weight(Qx, T)
    if not Q22[0, 0] > 1e-12 * max(np.abs(Q11).max(), 1e-300):
        raise ParameterError(
            "lq_surface: the weight does not penalise the body velocity x2 at fixed reduced "
            f"state (Q22 = {Q22[0, 0]:.3g}), so the reduced LQ problem is singular. Give "
            "body_acc a positive weight (with weight='state' only the body acceleration's "
            "state part weighs x2)."
        )
    try:
        P = scipy.linalg.solve_continuous_are(A11, A12, Q11, Q22, s=Q12)
    except (ValueError, np.linalg.LinAlgError) as exc:
        raise ParameterError(
            f"lq_surface: the reduced Riccati equation has no stabilising solution for these "
            f"weights ({' '.join(str(exc).split())[:120]}). Give travel and tyre positive "
            "weights (the defaults of lqr_weights)."
        ) from None
    P = 0.5 * (P + P.T)
    M = np.linalg.solve(Q22, A12.T @ P + Q12.T)
    return M, P


def lq_surface(
    belief: QuarterCarParams | None = None,
    *,
    body_acc: float = 1.0,
    travel: float = 1e4,
    tyre: float = 4e4,
    force: float = 1e-5,
    weight: str = "equivalent",
) -> SlidingSurfaceDesign:
    """The LQ-optimal sliding hyperplane (Utkin & Young 1978) for the LQ controller's weights.

    In the regular form (module docstring) the surface ``v = -M r`` minimises
    ``int x'Qx dt = int (r, v)' [[Q11, Q12], [Q12', Q22]] (r, v) dt`` subject to
    ``r' = A11 r + A12 v``: an LQ problem with a cross term, solved by
    :func:`scipy.linalg.solve_continuous_are` (``P``) and ``M = Q22^-1 (A12' P + Q12')``.

    ``Q`` comes from :func:`lqr_weights` with the same knobs.
    ``weight="equivalent"`` (default) expresses the body acceleration and the force by
    the equivalent control of the surface itself and returns the self-consistent
    hyperplane (see the module docstring: the Riccati value is then the exact cost of the
    sliding motion, acceleration and force included); ``weight="state"`` uses the state
    part ``Q`` of :func:`lqr_weights` only.

    Parameters
    ----------
    belief : QuarterCarParams, optional
        The plant the design believes (default: Lin & Kanellakopoulos).
    body_acc : float
        Weight on body acceleration, 1/(m/s^2)^2.
    travel : float
        Weight on suspension travel, 1/m^2.
    tyre : float
        Weight on tyre deflection, 1/m^2.
    force : float
        Weight on the force, 1/N^2 (> 0).
    weight : {"equivalent", "state"}
        How the force-dependent terms enter (above).

    Returns
    -------
    SlidingSurfaceDesign
        ``method="lq"``; ``P`` the reduced Riccati solution, ``poles`` the eigenvalues of
        ``A11 - A12 M``, ``cost_matrix`` the optimal cost on ``x``.

    Raises
    ------
    ParameterError
        Weights outside their bounds, a Riccati equation without stabilising solution, a
        self-consistent surface not found, or a surface with ``g <= 0``.

    Examples
    --------
    >>> d = lq_surface()
    >>> bool(np.all(d.poles.real < 0)), bool(d.g > 0)
    (True, True)
    >>> round(d.c1, 2), round(d.c3, 2), round(d.c4, 3)
    (8.4, -65.18, -0.845)
    """
    if weight not in ("equivalent", "state"):
        raise ParameterError(
            f"lq_surface weight must be 'equivalent' or 'state'; received {weight!r}."
        )
    A, B, T, A11, A12 = _parts(belief)
    Q, W, _ = _weights(belief, body_acc, travel, tyre, force)
    if weight == "state":
        M, P = _utkin_young(Q, T, A11, A12)
    else:
        try:  # start from the hyperplane of the state part, else from the paper's 5 x1 + x2
            M = _utkin_young(Q, T, A11, A12)[0]
        except ParameterError:
            m = np.linalg.solve(T.T, np.array([5.0, 1.0, 0.0, 0.0]))
            M = (m[:3] / m[3]).reshape(1, 3)
    Qx = Q
    if weight == "equivalent":

        def residual(m: np.ndarray) -> np.ndarray:
            Mk = m.reshape(1, 3)
            Mn = _utkin_young(_equivalent_weight(_unnormalised(Mk, T), A, B, W), T, A11, A12)[0]
            return np.asarray((Mn - Mk).ravel())

        sol = scipy.optimize.root(residual, M.ravel(), method="hybr", options={"xtol": 1e-13})
        M = sol.x.reshape(1, 3)
        Qx = _equivalent_weight(_unnormalised(M, T), A, B, W)
        M_next, P = _utkin_young(Qx, T, A11, A12)
        # trust the fixed point only after checking it: the hyperplane of Q_eq(c) is c
        if not np.allclose(M_next, M, rtol=_CHECK_RTOL, atol=_CHECK_RTOL * np.abs(M).max()):
            raise ParameterError(
                f"lq_surface: no self-consistent hyperplane found for these weights "
                f"(body_acc={body_acc:g}, travel={travel:g}, tyre={tyre:g}, force={force:g}; "
                f"root finder: {' '.join(str(sol.message).split())}). Bring the weights nearer "
                "the defaults of lqr_weights (body_acc > 0), or use weight='state'."
            )
        M = M_next
    poles = _sorted(np.linalg.eigvals(A11 - A12 @ M))
    if not np.all(poles.real < 0):
        raise ParameterError(
            f"lq_surface: the Riccati solution does not stabilise the sliding motion (poles "
            f"{poles.tolist()}); the weights leave a mode undetectable. Give travel and tyre "
            "positive weights."
        )
    # the Riccati solution must be the cost of its own closed loop (an independent check)
    P_lyap = _motion_cost(M, Qx, T, A11, A12)
    if not np.allclose(P_lyap, P, rtol=_CHECK_RTOL, atol=_CHECK_RTOL * np.abs(P).max()):
        raise ParameterError(
            "lq_surface: the Riccati solution disagrees with the cost of its closed loop "
            f"(max difference {np.abs(P_lyap - P).max():.3g}); the weights are too badly "
            "scaled for this plant. Bring them nearer the defaults of lqr_weights."
        )
    row, g = _normalise(M, T, B, "lq_surface")
    knobs = {"body_acc": body_acc, "travel": travel, "tyre": tyre, "force": force}
    return _design(row, g, P, Qx, poles, {**knobs, "weight": weight}, "lq", T, belief)


def evaluate_surface(
    c1: float,
    c3: float = 0.0,
    c4: float = 0.0,
    belief: QuarterCarParams | None = None,
    *,
    body_acc: float = 1.0,
    travel: float = 1e4,
    tyre: float = 4e4,
    force: float = 1e-5,
) -> SlidingSurfaceDesign:
    """The sliding motion and cost of the given surface ``sigma = c1 x1 + x2 + c3 x3 + c4 x4``.

    The cost uses the equivalent control, as :func:`place_surface` (module docstring), so
    given, placed and LQ-optimal surfaces compare on one scale.

    Parameters
    ----------
    c1 : float
        Coefficient of the body height x1, 1/s (> 0 for a stable sliding motion).
    c3 : float
        Coefficient of the wheel height x3, 1/s.
    c4 : float
        Coefficient of the wheel velocity x4, dimensionless; ``g = 1/ms - c4/mu`` must be
        > 0.
    belief : QuarterCarParams, optional
        The plant the design believes (default: Lin & Kanellakopoulos).
    body_acc, travel, tyre, force : float
        :func:`lqr_weights` knobs of the cost.

    Returns
    -------
    SlidingSurfaceDesign
        ``method="given"``.

    Raises
    ------
    ParameterError
        ``g <= 0``, or a sliding motion that is not asymptotically stable (its cost is
        infinite).

    Examples
    --------
    The paper's surface ``sigma = 5 x1 + x2``: the pole -5 and the wheel on its tyre.

    >>> d = evaluate_surface(5.0)
    >>> d.poles.round(1).tolist()
    [(-5+0j), (-0.6-56.7j), (-0.6+56.7j)]
    """
    A, B, T, A11, A12 = _parts(belief)
    vals = []
    for name, v in (("c1", c1), ("c3", c3), ("c4", c4)):
        try:
            vals.append(float(v))
        except (TypeError, ValueError):
            raise ParameterTypeError(
                f"evaluate_surface {name} must be a real number; received {v!r}."
            ) from None
    if not np.all(np.isfinite(vals)):
        raise ParameterError(f"evaluate_surface coefficients must be finite; received {vals}.")
    row = np.array([vals[0], 1.0, vals[1], vals[2]])
    b2, b4 = B[1, 0], B[3, 0]
    g = float(row @ B[:, 0])
    if not g > 0:
        raise ParameterError(
            f"evaluate_surface: g = C B = 1/ms - c4/mu = {g:.4g} 1/kg <= 0 for c4 = {vals[2]:g}"
            " (must be below mu/ms): the law u = -(...)/g would push sigma away from zero, "
            "and the sliding motion is unstable (see the module docstring). Choose c4 < "
            f"{-b2 / b4:.4g}."
        )
    # the regular form's surface: row = lead (M, 1) T for some lead > 0
    Mrow = np.linalg.solve(T.T, row)  # row = Mrow T, Mrow = lead (M, 1)
    M = (Mrow[:3] / Mrow[3]).reshape(1, 3)
    poles = _sorted(np.linalg.eigvals(A11 - A12 @ M))
    if not np.all(poles.real < 0):
        raise ParameterError(
            f"evaluate_surface: the sliding motion of c1={vals[0]:g}, c3={vals[1]:g}, "
            f"c4={vals[2]:g} has poles {np.round(poles, 4).tolist()}, not all with negative "
            "real part, so its cost is infinite. With g > 0 a stable motion needs c1 > 0 and "
            "the other coefficients of the module docstring's polynomial positive."
        )
    knobs = {"body_acc": body_acc, "travel": travel, "tyre": tyre, "force": force}
    return _equivalent(belief, row, g, M, poles, "given", knobs, (A, B, T, A11, A12))


def search_surface(
    belief: QuarterCarParams | None = None,
    *,
    x0_scale: Sequence[float] = (0.01, 0.01, 0.1),
    body_acc: float = 1.0,
    travel: float = 1e4,
    tyre: float = 4e4,
    force: float = 1e-5,
) -> SlidingSurfaceDesign:
    """The hyperplane of least *true* cost, found by a numerical search.

    With the force-dependent body acceleration the cost of a surface ``c`` is
    ``r0' P(c) r0`` with ``P(c)`` the Lyapunov cost of its sliding motion under its own
    equivalent-control weight ``Q_eq(c)`` (module docstring). That is not an LQ problem:
    the best ``c`` depends on the initial states. This minimises the mean cost over
    initial reduced states ``r0 = (x1, x3, x4 + (ms/mu) x2)`` with independent components
    of the given scales, ``trace(P(c) diag(x0_scale)^2)``, by Nelder-Mead from the
    Utkin-Young hyperplanes of :func:`lq_surface` (both weights) and the paper's
    ``5 x1 + x2``, and keeps the best. It is a local search on a non-convex cost.

    Parameters
    ----------
    belief : QuarterCarParams, optional
        The plant the design believes (default: Lin & Kanellakopoulos).
    x0_scale : sequence of 3 float
        Scales of ``r0``: body height (m), wheel height (m), momentum over ``mu`` (m/s).
    body_acc, travel, tyre, force : float
        :func:`lqr_weights` knobs of the cost.

    Returns
    -------
    SlidingSurfaceDesign
        ``method="search"``; ``P`` the Lyapunov (true) cost matrix.

    Raises
    ------
    ParameterError
        A scale that is not three positive numbers, or no stable feasible surface found.

    Examples
    --------
    >>> d = search_surface()
    >>> X0 = np.diag([0.01, 0.01, 0.1]) ** 2
    >>> bool(np.trace(d.P @ X0) < np.trace(lq_surface().P @ X0))
    True
    """
    try:
        scale = np.asarray(x0_scale, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ParameterTypeError(
            f"x0_scale must be three numbers (m, m, m/s); received {x0_scale!r}."
        ) from None
    if scale.shape != (3,) or not np.all(np.isfinite(scale) & (scale > 0)):
        raise ParameterError(
            f"x0_scale must be three finite scales > 0 (body height m, wheel height m, "
            f"momentum over mu m/s); received {x0_scale!r}."
        )
    X0 = np.diag(scale**2)
    A, B, T, A11, A12 = _parts(belief)
    _, W, _ = _weights(belief, body_acc, travel, tyre, force)

    def objective(m: np.ndarray) -> float:
        M = m.reshape(1, 3)
        row = _unnormalised(M, T)
        if not (row[1] > 0 and float(row @ B[:, 0]) > 0):
            return math.inf
        if np.max(np.linalg.eigvals(A11 - A12 @ M).real) >= 0:
            return math.inf
        P = _motion_cost(M, _equivalent_weight(row, A, B, W), T, A11, A12)
        val = float(np.trace(P @ X0))
        return val if np.isfinite(val) else math.inf

    knobs = {"body_acc": body_acc, "travel": travel, "tyre": tyre, "force": force}
    starts = []
    for wt in ("equivalent", "state"):
        try:
            d = lq_surface(belief, weight=wt, **knobs)
        except ParameterError:
            continue
        starts.append(np.linalg.solve(T.T, d.row))
    starts.append(np.linalg.solve(T.T, np.array([5.0, 1.0, 0.0, 0.0])))  # the paper's
    best: tuple[float, np.ndarray] | None = None
    for s0 in starts:
        m0 = s0[:3] / s0[3]
        f0 = objective(m0)
        if not np.isfinite(f0):
            continue
        # M = m0 + z sc: in units of the start's entries (they differ by 10^2; a zero one
        # gets 1 % of the largest) and of its cost, so the tolerances are relative
        sc = np.maximum(np.abs(m0), 1e-2 * np.abs(m0).max())
        res = scipy.optimize.minimize(
            lambda z, m0=m0, f0=f0, sc=sc: objective(m0 + z * sc) / f0,
            np.zeros(3),
            method="Nelder-Mead",
            options={
                "maxfev": 5000,
                "xatol": 1e-9,
                "fatol": 1e-13,
                "initial_simplex": np.vstack([np.zeros(3), 0.05 * np.eye(3)]),
            },
        )
        if np.isfinite(res.fun) and (best is None or res.fun * f0 < best[0]):
            best = (float(res.fun * f0), m0 + res.x * sc)
    if best is None:
        raise ParameterError(
            "search_surface: no stable surface with g > 0 to start from for these weights; "
            "bring them nearer the defaults of lqr_weights."
        )
    M = best[1].reshape(1, 3)
    row, g = _normalise(M, T, B, "search_surface")
    poles = _sorted(np.linalg.eigvals(A11 - A12 @ M))
    extra = {"x0_scale": tuple(scale.tolist())}
    return _equivalent(belief, row, g, M, poles, "search", knobs, (A, B, T, A11, A12), extra)
