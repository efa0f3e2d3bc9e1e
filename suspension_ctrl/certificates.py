"""Certificates: the paper's Lyapunov bound (37), and what holds for the whole loop.

Two kinds of statement live here, and they are not of the same strength.

**Conditional on Assumption 1 (the paper's theory).** ``e_tilde = e - ehat`` is the
estimation error and ``dedt_max`` an assumed bound on ``|de/dt|`` (m/s^3). With the corrected
error dynamics

* ``x1' = -s(x1) + sigma``                               (definition of the surface)
* ``sigma' = -K sigma - kst sat(sigma/phi) + e_tilde``   (eq. 28)
* ``e_tilde' = -p'(sigma) e_tilde + de/dt``              (eq. 34, corrected)

and ``V = (sigma^2 + e_tilde^2)/2``, eq. (37) gives ``V' <= -2 c V + dedt_max^2/2`` with
``c = min(K_eff - 1/2, min p' - 1)``, so ``|sigma|, |e_tilde|`` end below ``dedt_max/sqrt(2c)``.
Three bounds are reported: ``bound37`` (``K_eff = K``), ``bound37_switching`` (the
fixed point of crediting the switching term as a gain ``kst/max(phi, |sigma|)``) and
``lmi`` (the smallest invariant ellipsoid of the sector-bounded error dynamics).
*All three assume* ``|de/dt| <= dedt_max``. But ``e`` contains the wheel's states (spring,
damper and tyre forces), so the assumption is circular: if the wheel oscillates,
``de/dt`` grows and none of these bounds says anything.

**For the whole loop (what ``holds`` means).** :func:`loop_stability` takes the loop
of plant *with its wheel*, observer and controller, linear inside the boundary layer
(:mod:`suspension_ctrl.linear`), at every corner of the declared
:class:`~suspension_ctrl.linear.Uncertainty` box, and looks for one quadratic
Lyapunov function ``V = x' P x`` with ``V' <= -2 alpha V`` at all corners (an LMI,
cvxpy). The loop matrices are affine in the uncertain parameters, so such a ``P``
proves decay at rate ``alpha`` for every loop in the box, also when ``cs(t)`` and the
spring's secant stiffness vary in time. :func:`road_bound` bounds the peaks of ``x1``,
travel, dynamic tyre force, ``u`` and ``sigma`` for roads with ``|z| <= z_max`` and
``|zdot| <= v_max``, and says whether the bound stays where the linear loop is exact
(``|sigma| < phi``, ``|u| < u_max``, travel inside the spring's sector).
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field
from typing import Any

import cvxpy as cp
import numpy as np
import pandas as pd
import scipy.linalg
from scipy.optimize import brentq, minimize_scalar

from ._validation import ParameterError, ParameterTypeError, check_positive
from .design import SMCDesign
from .linear import LOOP_OUTPUTS, Uncertainty, design_gains, loop_family
from .params import QuarterCarParams
from .roads import Road
from .surfaces import LinearSurface, Surface

__all__ = [
    "SOLVER",
    "DEFAULT_ALPHA",
    "ROAD_BOUND_OUTPUTS",
    "Certificate",
    "LoopCertificate",
    "RoadBound",
    "certify",
    "ellipsoid_bound",
    "loop_stability",
    "road_bound",
    "mode_name",
]

#: The bundled solver pinned for every cvxpy problem here (SOCP and SDP capable).
SOLVER = "CLARABEL"

#: Default required decay rate of every mode of the whole loop, 1/s: every pole at
#: ``Re <= -0.5`` (a time constant of at most 2 s, a visible margin from the axis).
DEFAULT_ALPHA = 0.5

_GROUPS = {"body": (0, 1), "wheel": (2, 3), "observer": (4,)}


# ---- whole-loop robust stability ---------------------------------------------------------
def mode_name(A: np.ndarray, index: int | None = None) -> tuple[str, complex]:
    """Name a mode of a loop matrix by where it lives: ``"wheel hop"``, ``"body"``, ...

    The participation factors ``|v_k w_k|`` (right and left eigenvectors) are summed
    over the body's states ``x1, x2``, the wheel's ``x3, x4`` and the observer's
    ``dhat``; the largest group names the mode, with its frequency.

    Parameters
    ----------
    A : numpy.ndarray
        A loop matrix with states ``x1..x4[, dhat]``.
    index : int, optional
        Which eigenvalue (default: the one with the largest real part).

    Returns
    -------
    (str, complex)
        The name (e.g. ``"wheel hop 8.86 Hz"``) and the eigenvalue (1/s).

    Examples
    --------
    >>> from suspension_ctrl.linear import linear_loop
    >>> name, lam = mode_name(linear_loop().A)
    >>> name.startswith("wheel hop")
    True
    """
    lam, W, V = scipy.linalg.eig(A, left=True, right=True)
    i = int(np.argmax(lam.real)) if index is None else int(index)
    part = np.abs(V[:, i] * W[:, i].conj())
    part = part / part.sum()
    share = {g: float(part[[k for k in idx if k < A.shape[0]]].sum())
             for g, idx in _GROUPS.items()}
    group = max(share, key=share.get)
    f = abs(lam[i].imag) / (2 * math.pi)
    label = {"wheel": "wheel hop", "body": "body", "observer": "observer"}[group]
    kind = f" {f:.3g} Hz" if f > 1e-9 else " (real)"
    return label + kind, complex(lam[i])


@dataclass(frozen=True)
class LoopCertificate:
    """Robust stability of the whole linearised loop over an uncertainty box.

    Attributes
    ----------
    holds : bool
        True when one quadratic Lyapunov function proves decay at rate ``alpha``
        at every corner of the box (then every pole of every loop in the box, frozen or
        time-varying, has ``Re <= -alpha``).
    alpha : float
        Required decay rate, 1/s.
    certified_alpha : float
        Largest decay rate the common Lyapunov function proves (bisection), 1/s;
        ``nan`` when not computed, ``-inf`` when none exists even at 0.
    margin : float
        Largest real part of any pole over the corners, 1/s (the frozen-parameter
        margin; ``holds`` needs ``margin <= -alpha`` and more).
    binding : dict
        The corner with that pole: ``nominal_ms`` (kg), ``cs`` (N s/m), ``k`` (N/m),
        ``ct`` (N s/m).
    mode : str
        Name of that pole's mode (:func:`mode_name`), e.g. ``"wheel hop 8.86 Hz"``.
    poles : list of numpy.ndarray
        Poles at every corner (1/s), in the order of ``vertices``.
    vertices : list of dict
        The corners.
    violations : list of str
        What failed, in words (empty when it holds).
    solve_time : float
        Wall time, s.

    Examples
    --------
    >>> from suspension_ctrl.design import default_design
    >>> lc = loop_stability(default_design())
    >>> lc.holds, lc.margin < -lc.alpha
    (True, True)
    """

    holds: bool
    alpha: float
    certified_alpha: float
    margin: float
    binding: dict[str, float]
    mode: str
    poles: list[np.ndarray] = field(repr=False)
    vertices: list[dict[str, float]] = field(repr=False)
    violations: list[str]
    solve_time: float

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready summary (rates in 1/s)."""
        return {"holds": self.holds, "alpha_1_per_s": self.alpha,
                "certified_alpha_1_per_s": self.certified_alpha,
                "margin_max_real_pole_1_per_s": self.margin, "binding_vertex": self.binding,
                "binding_mode": self.mode, "violations": self.violations}


class _CQLF:
    """DPP feasibility problem: P >= I, A_i' P + P A_i + 2 alpha P <= 0 at every corner."""

    def __init__(self, n: int, n_vertices: int) -> None:
        self.P = cp.Variable((n, n), symmetric=True)
        self.kappa = cp.Variable()
        self.alpha = cp.Parameter(nonneg=True)
        self.A = [cp.Parameter((n, n)) for _ in range(n_vertices)]
        cons = [self.P >> np.eye(n), self.P << self.kappa * np.eye(n)]
        for A in self.A:
            M = A.T @ self.P + self.P @ A + 2 * self.alpha * self.P
            cons.append(0.5 * (M + M.T) << 0)
        # the smallest condition number among the feasible P: a well-defined answer
        self.problem = cp.Problem(cp.Minimize(self.kappa), cons)

    def feasible(self, alpha: float) -> bool:
        self.alpha.value = alpha
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)
                self.problem.solve(solver=SOLVER)
        except cp.SolverError:
            return False
        if self.problem.status not in ("optimal", "optimal_inaccurate"):
            return False
        # judge the answer itself, not the solver's word (hence inaccurate is admitted)
        P = self.P.value
        for A in self.A:
            M = A.value.T @ P + P @ A.value + 2 * alpha * P
            if np.max(np.linalg.eigvalsh(0.5 * (M + M.T))) > 1e-7 * np.linalg.norm(P, 2) * (
                    1 + np.linalg.norm(A.value, 2)):
                return False
        return bool(np.min(np.linalg.eigvalsh(P)) > 0)


_CQLFS: dict[tuple[int, int], _CQLF] = {}


def _balanced(As: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    # diagonal similarity from the first corner: states in m, m/s and m/s^2 span orders
    # of magnitude, and LMIs (unchanged by a similarity) solve better balanced
    _, T = scipy.linalg.matrix_balance(As[0], permute=False, separate=True)
    t = T[0]
    return As * (1.0 / t)[:, None] * t[None, :], t


def loop_stability(design: SMCDesign, params: QuarterCarParams | None = None, *,
                   uncertainty: Uncertainty | None = None, alpha: float = DEFAULT_ALPHA,
                   bisect: bool = True) -> LoopCertificate:
    """Robust stability, with a margin, of the whole loop linearised in the boundary layer.

    Parameters
    ----------
    design : SMCDesign
        The design.
    params : QuarterCarParams, optional
        Plant truth (default: Lin & Kanellakopoulos).
    uncertainty : Uncertainty, optional
        The box (default ``Uncertainty()``: belief of ``ms`` +-20 %, the damper's
        range, the spring's secant over 0.1 m of travel, tyre damping 0 .. ct).
    alpha : float
        Required decay rate, 1/s (>= 0).
    bisect : bool
        Also find the largest rate the common Lyapunov function proves.

    Returns
    -------
    LoopCertificate

    Examples
    --------
    >>> from suspension_ctrl.surfaces import LinearSurface, LinearGain
    >>> bad = SMCDesign(LinearSurface(20.0), K=50.0, kst=1.34, phi=0.05, gain=LinearGain(200.0))
    >>> lc = loop_stability(bad, bisect=False)
    >>> lc.holds, lc.mode.startswith("wheel hop"), lc.margin > 0
    (False, True, True)
    """
    if not isinstance(design, SMCDesign):
        raise ParameterTypeError(f"design must be a SMCDesign; received {type(design).__name__}.")
    fam = loop_family(params, uncertainty)
    alpha = float(alpha)
    if not (math.isfinite(alpha) and alpha >= 0):
        raise ParameterError(f"alpha must be a finite rate >= 0 in 1/s; received {alpha!r}.")
    t0 = time.perf_counter()
    As = fam.closed(design_gains(design)[None])[0][0]
    poles = [np.linalg.eigvals(A) for A in As]
    worst = [float(np.max(p.real)) for p in poles]
    iv = int(np.argmax(worst))
    margin = worst[iv]
    mode, lam = mode_name(As[iv])
    binding = dict(fam.vertices[iv])
    violations: list[str] = []
    where = ", ".join(f"{k} = {v:.4g}" for k, v in binding.items())
    if margin > -alpha:
        violations.append(
            f"{mode} mode has Re = {margin:+.3g} 1/s > -{alpha:g} 1/s "
            f"({'unstable' if margin >= 0 else 'too little margin'}; corner {where})")
    key = As.shape[1:2] + (len(As),)
    if key not in _CQLFS:
        _CQLFS[key] = _CQLF(As.shape[1], len(As))
    lmi = _CQLFS[key]
    Ab, _ = _balanced(As)
    for P, A in zip(lmi.A, Ab, strict=True):
        P.value = A
    certified = math.nan
    ok = not violations and lmi.feasible(alpha)
    if not violations and not ok:
        violations.append(
            f"no common quadratic Lyapunov function proves decay at {alpha:g} 1/s over the "
            f"box although every corner's poles do (worst {margin:+.3g} 1/s): shrink the "
            "uncertainty or choose gains further from the limit")
    if bisect:
        hi = max(-margin, 0.0)
        if not lmi.feasible(0.0):
            certified = -math.inf
        else:
            lo = 0.0
            for _ in range(12):
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if lmi.feasible(mid) else (lo, mid)
            certified = lo
    return LoopCertificate(not violations, alpha, certified, margin, binding, mode, poles,
                           fam.vertices, violations, time.perf_counter() - t0)


# ---- peak bounds from invariant ellipsoids ----------------------------------------------
class _PeakLMI:
    """DPP problem for the peak of an output over an invariant ellipsoid ``x' P x <= 1``.

    ``x' = A_i x + B_i w`` with inputs ``|w_j| <= wmax_j`` and state constraints
    ``|x_k| <= smax_k`` (for states that the road bounds, such as ``z``). By the
    S-procedure the ellipsoid is invariant from rest when, for a fixed ``a > 0``,
    ``[A_i' P + P A_i + a P - sum_k n_k e_k e_k', P B_i; B_i' P, -diag(m)] <= 0`` at every
    corner and ``sum_j m_j wmax_j^2 + sum_k n_k smax_k^2 <= a`` (``m, n >= 0``). The
    peak of ``c_i x`` on it is ``sqrt(c_i P^-1 c_i')``; ``t >= c_i P^-1 c_i'`` is the
    Schur complement ``[P, c_i'; c_i, t] >= 0`` (which keeps the problem DPP).
    """

    def __init__(self, n: int, n_in: int, n_vertices: int, n_state: int = 0,
                 n_rows: int | None = None) -> None:
        self.n, self.n_in, self.n_state = n, n_in, n_state
        self.P = cp.Variable((n, n), symmetric=True)
        self.m = cp.Variable(n_in, nonneg=True)
        self.t = cp.Variable()
        self.a = cp.Parameter(nonneg=True)
        self.w2 = cp.Parameter(n_in, nonneg=True)
        self.A = [cp.Parameter((n, n)) for _ in range(n_vertices)]
        self.B = [cp.Parameter((n, n_in)) for _ in range(n_vertices)]
        # the output rows, one per distinct row over the corners (x1 is the same at all)
        self.c = [cp.Parameter((1, n)) for _ in range(n_vertices if n_rows is None else n_rows)]
        budget = self.w2 @ self.m
        pen = 0
        if n_state:
            self.nvar = cp.Variable(n_state, nonneg=True)
            self.s2 = cp.Parameter(n_state, nonneg=True)
            # the constrained states are the last n_state coordinates
            E = np.zeros((n_state, n))
            E[:, n - n_state:] = np.eye(n_state)
            pen = E.T @ cp.diag(self.nvar) @ E
            budget = budget + self.s2 @ self.nvar
        cons = [self.P >> 1e-9 * np.eye(n), budget <= self.a]
        for A, B in zip(self.A, self.B, strict=True):
            top = A.T @ self.P + self.P @ A + self.a * self.P - pen
            PB = self.P @ B
            cons.append(cp.bmat([[0.5 * (top + top.T), PB], [PB.T, -cp.diag(self.m)]]) << 0)
        t = cp.reshape(self.t, (1, 1), order="C")
        cons += [cp.bmat([[self.P, c.T], [c, t]]) >> 0 for c in self.c]
        self.problem = cp.Problem(cp.Minimize(self.t), cons)

    def set(self, As: np.ndarray, Bs: np.ndarray, wmax: np.ndarray,
            smax: np.ndarray | None = None) -> None:
        for P, A in zip(self.A, As, strict=True):
            P.value = A
        for P, B in zip(self.B, Bs, strict=True):
            P.value = B
        self.w2.value = np.asarray(wmax, dtype=float) ** 2
        if self.n_state:
            self.s2.value = np.asarray(smax, dtype=float) ** 2

    def solve(self, a: float, cs: np.ndarray) -> float:
        self.a.value = a
        # outputs in N next to states in m: solve for the normalised row, scale back
        scale = float(np.max(np.abs(cs))) or 1.0
        rows = np.unique(np.asarray(cs, dtype=float), axis=0)
        rows = np.vstack([rows, np.repeat(rows[-1:], len(self.c) - len(rows), axis=0)])
        for P, c in zip(self.c, rows, strict=True):
            P.value = c.reshape(1, -1) / scale
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)
                self.problem.solve(solver=SOLVER)
        except cp.SolverError:
            return math.inf
        if self.problem.status != "optimal":  # an inaccurate ellipsoid certifies nothing
            return math.inf
        return scale * math.sqrt(max(float(self.t.value), 0.0))


_PROBLEMS: dict[tuple[int, int, int, int, int], _PeakLMI] = {}


def _peak_problem(As: np.ndarray, Bs: np.ndarray, wmax: np.ndarray,
                  smax: np.ndarray | None = None, n_rows: int | None = None) -> _PeakLMI:
    # built once per shape (DPP), re-solved with new parameter values; n_rows: the most
    # distinct output rows any solve will pass (fewer are padded by repeats)
    n_state = 0 if smax is None else len(smax)
    key = (As.shape[1], Bs.shape[2], As.shape[0], n_state, n_rows or As.shape[0])
    if key not in _PROBLEMS:
        _PROBLEMS[key] = _PeakLMI(*key)
    lmi = _PROBLEMS[key]
    lmi.set(As, Bs, wmax, smax)
    return lmi


def _line_search(lmi: _PeakLMI, cs: np.ndarray, a_hi: float,
                 extra: tuple[float, ...] = ()) -> tuple[float, float]:
    """Smallest peak over the S-procedure scalar ``a`` in ``(0, a_hi)``: a grid, then Brent."""
    grid = list(np.geomspace(a_hi * 1e-3, a_hi * 0.999, 8)) + [a for a in extra
                                                                if 0 < a < a_hi]
    vals = [lmi.solve(a, cs) for a in grid]
    k = int(np.argmin(vals))
    best_a, best = grid[k], vals[k]
    if not math.isfinite(best):
        return math.inf, math.nan
    lo = grid[k - 1] if k > 0 else best_a * 0.5
    hi = min(a_hi * 0.999, best_a * 2.0)
    # infeasible a score a large finite value: Brent's parabola steps need numbers
    res = minimize_scalar(lambda a: min(lmi.solve(a, cs), 1e30),
                          bounds=(min(lo, best_a), max(hi, best_a)), method="bounded",
                          options={"xatol": 2e-2 * best_a, "maxiter": 6})
    if res.fun < best:
        best, best_a = float(res.fun), float(res.x)
    return best, best_a


# ---- the (37) certificate (conditional on |de/dt| <= dedt_max) ----------------------------------
def _x1_from_sigma(surface: Surface, sigma_b: float) -> float:
    """Ultimate |x1| implied by |sigma| <= sigma_b: the root of s(x1) = sigma_b."""
    if not math.isfinite(sigma_b):
        return math.inf
    if isinstance(surface, LinearSurface):
        return sigma_b / surface.S
    # s is odd for every family here and increasing, so |x1| <= s^-1(sigma_b)
    hi = sigma_b / max(surface.slope_at_zero, 1e-12) + 1.0
    while surface.value(hi) < sigma_b:
        hi *= 2.0
    return float(brentq(lambda x: surface.value(x) - sigma_b, 0.0, hi, xtol=1e-15))


def _c(K_eff: float, p_min: float) -> float:
    return min(K_eff - 0.5, p_min - 1.0)


@dataclass(frozen=True)
class Certificate:
    """A design's certificate: (37) under ``|de/dt| <= dedt_max``, and the whole loop's stability.

    Attributes
    ----------
    design : SMCDesign
        The certified design.
    dedt_max : float
        Assumed bound on ``|de/dt|``, m/s^3 (Assumption 1).
    conditions : dict
        ``{"K - 1/2": ..., "min p' - 1": ...}``, the margins of the conditions of (37), 1/s.
    violations : list of str
        Every failed condition, of (37) and of the whole loop (empty when it holds).
    sigma_grid : numpy.ndarray
        Grid (m/s) on which ``p'(sigma)`` was checked.
    bound37, bound37_switching, lmi : dict
        Ultimate bounds on ``x1`` (m), ``sigma`` (m/s), ``e_tilde`` (m/s^2), each valid
        only while ``|de/dt| <= dedt_max``.
    lmi_alpha : float
        The S-procedure scalar of the ellipsoid that bounds ``sigma`` (1/s).
    solve_time : float
        Wall time of the LMI bound, s.
    loop : LoopCertificate or None
        The whole loop's robust stability (None when not asked for).

    Examples
    --------
    >>> from suspension_ctrl.design import default_design
    >>> cert = certify(default_design(), dedt_max=5.0)
    >>> cert.holds, cert.lmi["x1"] <= cert.bound37_switching["x1"]
    (True, True)
    """

    design: SMCDesign
    dedt_max: float
    conditions: dict[str, float]
    violations: list[str]
    sigma_grid: np.ndarray = field(repr=False)
    bound37: dict[str, float]
    bound37_switching: dict[str, float]
    lmi: dict[str, float]
    lmi_alpha: float
    solve_time: float
    loop: LoopCertificate | None = None

    @property
    def holds(self) -> bool:
        """True when (37)'s conditions hold and the whole loop is robustly stable."""
        return not self.violations

    def table(self) -> pd.DataFrame:
        """The three conditional bounds side by side (rows x1 [m], sigma [m/s], e_tilde [m/s^2])."""
        return pd.DataFrame({"(37), K only": self.bound37,
                             "(37) with switching": self.bound37_switching,
                             "LMI ellipsoid": self.lmi})

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {"holds": self.holds, "dedt_max_m_per_s3": self.dedt_max,
                "conditions": self.conditions,
                "violations": self.violations,
                "conditional_on": f"|de/dt| <= dedt_max = {self.dedt_max:g} m/s^3",
                "bound37": self.bound37, "bound37_switching": self.bound37_switching,
                "lmi": self.lmi, "lmi_alpha": self.lmi_alpha,
                "sigma_grid": [float(self.sigma_grid.min()), float(self.sigma_grid.max()),
                               int(self.sigma_grid.size)],
                "whole_loop": None if self.loop is None else self.loop.as_dict()}


def certify(design: SMCDesign, dedt_max: float, *, params: QuarterCarParams | None = None,
            uncertainty: Uncertainty | None = None, alpha: float = DEFAULT_ALPHA,
            whole_loop: bool = True, sigma_range: float | None = None, n_grid: int = 41,
            lmi: bool = True) -> Certificate:
    """Certify a design: (37) under ``|de/dt| <= dedt_max``, and the whole loop's robust stability.

    ``holds`` is True only when the conditions of (37) hold *and* the whole loop
    (plant with its wheel, observer, controller) is robustly stable with decay rate
    ``alpha`` over ``uncertainty`` (:func:`loop_stability`). The (37) and ellipsoid
    bounds are reported as they are: valid while ``|de/dt| <= dedt_max``.

    Parameters
    ----------
    design : SMCDesign
        The design to certify.
    dedt_max : float
        Assumed bound on ``|de/dt|``, m/s^3 (> 0); see
        :func:`~suspension_ctrl.tuning.estimate_dedt_max`.
    params : QuarterCarParams, optional
        Plant truth for the whole-loop check (default: Lin & Kanellakopoulos).
    uncertainty : Uncertainty, optional
        The box of the whole-loop check (default ``Uncertainty()``).
    alpha : float
        Required decay rate of every mode, 1/s.
    whole_loop : bool
        False skips the whole-loop check (then ``holds`` speaks of (37) alone).
    sigma_range : float, optional
        ``p'(sigma)`` is checked on ``|sigma| <= sigma_range`` (m/s); a violation is
        reported if the bound on ``sigma`` leaves that range. Default: grown from
        1 m/s until it contains the (37) bound on ``sigma``.
    n_grid : int
        Number of grid points (odd, so that 0 is on it).
    lmi : bool
        Also compute the invariant-ellipsoid bound (cvxpy).

    Returns
    -------
    Certificate

    Raises
    ------
    ParameterError
        Bad ``dedt_max``, ``sigma_range`` or ``n_grid``.

    Examples
    --------
    >>> from suspension_ctrl.design import default_design
    >>> cert = certify(default_design().replace(K=0.4), dedt_max=5.0, lmi=False)
    >>> cert.violations
    ['K - 1/2 > 0']
    """
    if not isinstance(design, SMCDesign):
        raise ParameterTypeError(f"design must be a SMCDesign; received {type(design).__name__}. "
                                 "Build one with SMCDesign(surface, K, kst, phi, gain).")
    dedt_max = check_positive("certify dedt_max", dedt_max, unit="m/s^3")
    auto = sigma_range is None
    sigma_range = 1.0 if auto else check_positive("certify sigma_range", sigma_range,
                                                  unit="m/s")
    if not isinstance(n_grid, int) or n_grid < 3:
        raise ParameterError(f"n_grid must be an integer >= 3; received {n_grid!r}.")
    n_grid += (n_grid + 1) % 2

    def bounds(c: float) -> dict[str, float]:
        if c <= 0:
            return {"x1": math.inf, "sigma": math.inf, "e_tilde": math.inf}
        s = dedt_max / math.sqrt(2.0 * c)
        return {"x1": _x1_from_sigma(design.surface, s), "sigma": s, "e_tilde": s}

    for _ in range(20):
        grid = np.linspace(-sigma_range, sigma_range, n_grid)
        p_min = float(np.min(design.gain.slope(grid)))
        b37 = bounds(_c(design.K, p_min))
        if not auto or not math.isfinite(b37["sigma"]) or b37["sigma"] <= sigma_range:
            break
        sigma_range = 1.1 * b37["sigma"]
    conditions = {"K - 1/2": design.K - 0.5, "min p' - 1": p_min - 1.0}
    violations = [f"{k} > 0" for k, v in conditions.items() if v <= 0]
    # fixed point of the switching refinement (monotone decreasing sequence)
    sig = b37["sigma"]
    for _ in range(500):
        if not math.isfinite(sig):
            break
        k_eff = design.K + design.kst / max(design.phi, sig)
        new = bounds(_c(k_eff, p_min))["sigma"]
        if abs(new - sig) <= 1e-13 * sig:
            sig = new
            break
        sig = new
    bsw = bounds(_c(design.K + design.kst / max(design.phi, sig), p_min)) if math.isfinite(
        sig) else b37
    if math.isfinite(b37["sigma"]) and b37["sigma"] > sigma_range:
        violations.append(f"|sigma| bound {b37['sigma']:.3g} m/s within sigma_range "
                          f"{sigma_range:g} m/s")
    t0 = time.perf_counter()
    if lmi and not violations:
        lmi_b, lmi_a = ellipsoid_bound(design, dedt_max, bsw)
    else:
        lmi_b, lmi_a = {"x1": math.nan, "sigma": math.nan, "e_tilde": math.nan}, math.nan
        if lmi:
            lmi_b = {k: math.inf for k in lmi_b}
    solve_time = time.perf_counter() - t0
    loop = None
    if whole_loop:
        loop = loop_stability(design, params, uncertainty=uncertainty, alpha=alpha,
                              bisect=False)
        violations += [f"whole loop: {v}" for v in loop.violations]
    return Certificate(design, dedt_max, conditions, violations, grid, b37, bsw, lmi_b, lmi_a,
                       solve_time, loop)


def ellipsoid_bound(design: SMCDesign, dedt_max: float,
                    ultimate: dict[str, float] | None = None) -> tuple[dict[str, float], float]:
    """Peak bounds on ``x1, sigma, e_tilde`` from the smallest invariant ellipsoid (cvxpy).

    Conditional on ``|de/dt| <= dedt_max`` (see the module docstring). The error dynamics are
    written ``xi' = A xi + b w`` with ``|w| <= 1``, ``b = (0, .., dedt_max)``, at every vertex
    ``A`` of the sector polytope of the nonlinear terms, and the peak of each
    coordinate over the smallest invariant ellipsoid is found by the same LMI as
    :func:`road_bound` (SDP in ``Q``, line search in the S-procedure scalar).
    ``sigma`` and ``e_tilde`` come from the ``(sigma, e_tilde)`` subsystem, ``x1`` from
    the full one and from ``s^-1(sigma bound)``, whichever is less.

    Parameters
    ----------
    design : SMCDesign
        The design.
    dedt_max : float
        Bound on ``|de/dt|``, m/s^3.
    ultimate : dict, optional
        A valid ultimate bound (default: :func:`certify`'s ``bound37_switching``); it
        fixes the sectors of the nonlinear terms.

    Returns
    -------
    (dict, float)
        Bounds ``{"x1": m, "sigma": m/s, "e_tilde": m/s^2}`` and the scalar ``a`` (1/s)
        of the ``sigma`` ellipsoid.

    Examples
    --------
    >>> from suspension_ctrl.design import default_design
    >>> b, a = ellipsoid_bound(default_design(), 5.0)
    >>> b["sigma"] < 5.0 / math.sqrt(2 * 14.5)
    True
    """
    dedt_max = check_positive("ellipsoid_bound dedt_max", dedt_max, unit="m/s^3")
    if ultimate is None:
        ultimate = certify(design, dedt_max, lmi=False, whole_loop=False).bound37_switching
    sig_u, x1_u = ultimate["sigma"], ultimate["x1"]
    if not (math.isfinite(sig_u) and math.isfinite(x1_u)):
        raise ParameterError("ellipsoid_bound needs a finite ultimate bound; the conditions "
                             "of (37) fail for this design (see certify()).")
    d = design
    k_lo = d.K + d.kst / max(d.phi, sig_u)
    k_hi = d.K + d.kst / d.phi
    p_lo = float(d.gain.slope(0.0))
    p_hi = float(d.gain.slope(sig_u))
    s_vals = [float(d.surface.slope_at_zero)]
    if x1_u > 0:
        s_vals.append(float(d.surface.value(x1_u)) / x1_u)
    s_lo, s_hi = min(s_vals), max(s_vals)
    if isinstance(d.surface, LinearSurface):
        s_lo = s_hi = d.surface.S
    verts2 = np.array([[[-k, 1.0], [0.0, -p]] for k in (k_lo, k_hi) for p in (p_lo, p_hi)])
    verts3 = np.array([[[-s, 1.0, 0.0], [0.0, -k, 1.0], [0.0, 0.0, -p]]
                       for s in (s_lo, s_hi) for k in (k_lo, k_hi) for p in (p_lo, p_hi)])
    c37 = _c(k_lo, p_lo)

    def peak(verts: np.ndarray, j: int, decay: float) -> tuple[float, float]:
        n, nv = verts.shape[1], verts.shape[0]
        b = np.zeros((nv, n, 1))
        b[:, -1, 0] = dedt_max
        lmi = _peak_problem(verts, b, np.ones(1))
        return _line_search(lmi, np.tile(np.eye(n)[j], (nv, 1)), decay, (2.0 * c37,))

    decay2 = 2.0 * min(k_lo, p_lo)
    sigma_b, a_sigma = peak(verts2, 0, decay2)
    e_b, _ = peak(verts2, 1, decay2)
    x1_full, _ = peak(verts3, 0, 2.0 * min(s_lo, k_lo, p_lo))
    x1_b = min(x1_full, _x1_from_sigma(d.surface, sigma_b))
    return {"x1": x1_b, "sigma": sigma_b, "e_tilde": e_b}, a_sigma


# ---- road-driven peak bounds of the whole loop --------------------------------------------
#: Outputs bounded by :func:`road_bound` and their units.
ROAD_BOUND_OUTPUTS: dict[str, str] = {"x1": "m", "susp_travel": "m", "tyre_force": "N",
                                      "u": "N", "sigma": "m/s"}


@dataclass(frozen=True)
class RoadBound:
    """Peak bounds of the whole loop for roads with ``|z| <= z_max``, ``|zdot| <= v_max``.

    Attributes
    ----------
    peaks : dict
        Bound on the peak of each output of :data:`ROAD_BOUND_OUTPUTS` (SI units),
        from rest, over every loop of the uncertainty box.
    z_max, v_max : float
        The road's bounds, m and m/s.
    valid : bool
        True when the bound stays where the linear loop is the real one:
        ``|sigma| < phi`` (the boundary layer), ``|u| < u_max`` and travel inside the
        spring's sector. When False the numbers bound the *linearised* loop only.
    reasons : list of str
        Why it is not valid (empty when valid).
    solve_time : float
        Wall time, s.

    Examples
    --------
    >>> rb = RoadBound({"x1": 8.6e-4, "susp_travel": 0.011, "tyre_force": 1198.0,
    ...                 "u": 774.0, "sigma": 0.026}, 5e-4, 5e-3, True, [], 4.4)
    >>> rb.as_dict()["units"]["tyre_force"]    # see road_bound() for how one is computed
    'N'
    """

    peaks: dict[str, float]
    z_max: float
    v_max: float
    valid: bool
    reasons: list[str]
    solve_time: float

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready summary (units in :data:`ROAD_BOUND_OUTPUTS`)."""
        return {"peaks": self.peaks, "units": ROAD_BOUND_OUTPUTS, "z_max_m": self.z_max,
                "v_max_m_per_s": self.v_max, "valid": self.valid, "reasons": self.reasons}


def road_bound(design: SMCDesign, params: QuarterCarParams | None = None, *,
               z_max: float | None = None, v_max: float | None = None,
               road: Road | None = None, T: float | None = None,
               uncertainty: Uncertainty | None = None) -> RoadBound:
    """Peak bounds on ``x1``, travel, dynamic tyre force, ``u`` and ``sigma`` driven by the road.

    The whole loop inside the boundary layer (:class:`~suspension_ctrl.linear.LoopFamily`,
    inputs ``z, zdot``) at every corner of ``uncertainty``, and the smallest invariant
    ellipsoid for ``|z| <= z_max, |zdot| <= v_max`` (common to all corners, an LMI per
    output, line search over the S-procedure scalar). From rest, the state stays in it,
    so each output's peak is at most its peak on the ellipsoid plus its direct
    feedthrough. ``z`` is a state of the bound (``z' = zdot``) whose bound enters by the
    S-procedure, so a road of amplitude ``z_max`` cannot change faster than ``v_max``.
    The bound holds for *every* road within those bounds (a sine is seldom the worst
    one, so it is loose against any single road: 6-70x here). It is a bound on the
    linear loop; ``valid`` says whether it keeps the loop where that is exact
    (see :class:`RoadBound`).

    Parameters
    ----------
    design : SMCDesign
        The design.
    params : QuarterCarParams, optional
        Plant truth (default: Lin & Kanellakopoulos).
    z_max, v_max : float, optional
        Road bounds, m and m/s. Default: the peaks of ``road`` over ``[0, T]``.
    road : Road, optional
        A road to read the bounds from.
    T : float, optional
        Horizon for reading the bounds off ``road``, s (default ``road.duration``).
    uncertainty : Uncertainty, optional
        The box (default ``Uncertainty()``).

    Returns
    -------
    RoadBound

    Raises
    ------
    ParameterError
        Neither bounds nor a road, or the whole loop is not stable at every corner.

    Examples
    --------
    >>> from suspension_ctrl import roads
    >>> from suspension_ctrl.design import default_design
    >>> rb = road_bound(default_design(), road=roads.sine(0.0005, 1.0))
    >>> round(rb.v_max, 5), rb.valid, bool(rb.peaks["sigma"] < 0.05)
    (0.00314, True, True)
    """
    if not isinstance(design, SMCDesign):
        raise ParameterTypeError(f"design must be a SMCDesign; received {type(design).__name__}.")
    fam = loop_family(params, uncertainty)
    uncertainty = fam.uncertainty
    if road is not None:
        if not isinstance(road, Road):
            raise ParameterTypeError(f"road must be a Road; received {type(road).__name__}.")
        t = np.linspace(0.0, road.duration if T is None else T, 20001)
        zz, zd = road(t)
        z_max = float(np.max(np.abs(zz))) if z_max is None else z_max
        v_max = float(np.max(np.abs(zd))) if v_max is None else v_max
    if z_max is None or v_max is None:
        raise ParameterError("road_bound needs z_max (m) and v_max (m/s), or a road to read "
                             "them from; pass road=roads.two_bump() or z_max=..., v_max=....")
    z_max = check_positive("road_bound z_max", z_max, unit="m")
    v_max = check_positive("road_bound v_max", v_max, unit="m/s")
    t0 = time.perf_counter()
    A, B, C, D = (x[0] for x in fam.closed(design_gains(design)[None]))
    worst = max(float(np.max(np.linalg.eigvals(a).real)) for a in A)
    if worst >= 0:
        raise ParameterError(
            f"the whole loop is unstable at a corner of the box (a pole at Re = {worst:+.3g} "
            "1/s), so no road bound exists; see loop_stability(design) for the mode.")
    # z as a state (z' = zdot) bounded by the S-procedure, zdot the input: a road of
    # amplitude z_max cannot then change faster than v_max allows
    nv, n = A.shape[0], A.shape[1]
    Aa = np.zeros((nv, n + 1, n + 1))
    Aa[:, :n, :n], Aa[:, :n, n] = A, B[:, :, 0]
    Ba = np.zeros((nv, n + 1, 1))
    Ba[:, :n, 0], Ba[:, n, 0] = B[:, :, 1], 1.0
    Ab, tsc = _balanced(Aa)
    Bb = Ba / tsc[None, :, None]
    rows = {name: np.concatenate([C[:, LOOP_OUTPUTS.index(name), :],
                                  D[:, LOOP_OUTPUTS.index(name), :1]], axis=1) * tsc[None, :]
            for name in ROAD_BOUND_OUTPUTS}
    n_rows = max(len(np.unique(r, axis=0)) for r in rows.values())
    lmi = _peak_problem(Ab, Bb, np.array([v_max]), np.array([z_max / tsc[n]]), n_rows)
    peaks = {}
    for name, cs in rows.items():
        j = LOOP_OUTPUTS.index(name)
        feed = float(np.max(np.abs(D[:, j, 1]))) * v_max
        val, _ = _line_search(lmi, cs, -2.0 * worst)
        peaks[name] = val + feed
    reasons = []
    if peaks["sigma"] >= design.phi:
        reasons.append(f"|sigma| bound {peaks['sigma']:.3g} m/s leaves the boundary layer "
                       f"phi = {design.phi:g} m/s")
    for name, val in peaks.items():
        if not math.isfinite(val):
            reasons.append(f"no invariant ellipsoid bounds {name} (the LMI failed)")
    if math.isfinite(design.u_max) and peaks["u"] >= design.u_max:
        reasons.append(f"|u| bound {peaks['u']:.4g} N reaches u_max = {design.u_max:g} N")
    if peaks["susp_travel"] > uncertainty.travel:
        reasons.append(f"travel bound {peaks['susp_travel']:.3g} m leaves the spring's "
                       f"sector |travel| <= {uncertainty.travel:g} m")
    return RoadBound(peaks, z_max, v_max, not reasons, reasons, time.perf_counter() - t0)
