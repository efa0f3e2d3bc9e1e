"""Certified tuning with cvxpy: the Lyapunov bound (37), invariant-ellipsoid LMIs, convex gains.

Notation. ``e_tilde = e - ehat`` is the estimation error, ``mu`` an upper bound on
``|de/dt|`` (Assumption 1, m/s^3). With the corrected error dynamics

* ``x1' = -s(x1) + sigma``                      (definition of the surface)
* ``sigma' = -K sigma - kst sat(sigma/phi) + e_tilde``   (eq. 28)
* ``e_tilde' = -p'(sigma) e_tilde + de/dt``     (eq. 34, corrected)

and ``V = (sigma^2 + e_tilde^2)/2``, eq. (37) gives ``V' <= -2 c V + mu^2/2`` with
``c = min(K_eff - 1/2, min p' - 1)``, so ``V`` ends below ``mu^2/(4c)`` and ``|sigma|``,
``|e_tilde|`` below ``mu/sqrt(2c)``. Three bounds are reported:

``bound37``
    ``K_eff = K`` (the switching term only helps): valid whenever the conditions hold.
``bound37_switching``
    The switching term acts like an extra gain ``kst / max(phi, |sigma|)``; inside the
    ultimate set of ``bound37`` it is at least ``kst / max(phi, sigma_37)``, which gives
    a smaller set, and so on. We report the fixed point of that iteration (each step is
    a valid ultimate bound, so is the limit). This is the bound we report as "(37)".
``lmi``
    The smallest invariant ellipsoid of the linear(ised, sector-bounded) error dynamics
    with ``|de/dt| <= mu`` (S-procedure, line search over its scalar), polytopic over the
    sectors of ``s(x1)/x1``, ``kst sat(sigma/phi)/sigma`` and ``p'(sigma)``. It is never
    above the (37) one: the (37) ball is a feasible point of the same LMI.

All bounds are *ultimate*: they hold after the transient, for as long as ``|de/dt| <= mu``.
"""

from __future__ import annotations

import json
import math
import time
import warnings
from dataclasses import dataclass, field
from typing import Any

import cvxpy as cp
import numpy as np
import pandas as pd
from scipy.optimize import brentq, minimize_scalar

from ._validation import (
    ParameterError,
    ParameterTypeError,
    SuspensionCtrlError,
    check_nonnegative,
    check_positive,
)
from .design import Design, default_design
from .params import QuarterCarParams, lin_kanellakopoulos
from .roads import Road
from .surfaces import LinearSurface, PolynomialGain, Surface

__all__ = [
    "SOLVER",
    "TuningInfeasible",
    "Certificate",
    "TuningResult",
    "certify",
    "ellipsoid_bound",
    "estimate_mu",
    "tune",
    "tune_for_road",
]

#: The bundled solver pinned for every cvxpy problem here (SOCP and SDP capable).
SOLVER = "CLARABEL"


class TuningInfeasible(SuspensionCtrlError, ValueError):  # noqa: N818  (name from the spec)
    """The tuning problem has no solution under the given limits (the message says which)."""


# ---- the (37) certificate -----------------------------------------------------------------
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
    """Numbers certifying a design against ``|de/dt| <= mu`` (see the module docstring).

    Attributes
    ----------
    design : Design
        The certified design.
    mu : float
        Bound on ``|de/dt|``, m/s^3.
    conditions : dict
        ``{"K - 1/2": ..., "min p' - 1": ...}``, the margins of the conditions of (37), 1/s.
    violations : list of str
        Names of the violated conditions (empty when it holds).
    sigma_grid : numpy.ndarray
        Grid (m/s) on which ``p'(sigma)`` was checked.
    bound37, bound37_switching, lmi : dict
        Ultimate bounds on ``x1`` (m), ``sigma`` (m/s), ``e_tilde`` (m/s^2).
    lmi_alpha : float
        The S-procedure scalar of the ellipsoid that bounds ``sigma`` (1/s).
    solve_time : float
        Wall time of the LMI bound, s.

    Examples
    --------
    >>> cert = certify(default_design(), mu=5.0)
    >>> cert.holds, cert.lmi["x1"] <= cert.bound37_switching["x1"]
    (True, True)
    """

    design: Design
    mu: float
    conditions: dict[str, float]
    violations: list[str]
    sigma_grid: np.ndarray = field(repr=False)
    bound37: dict[str, float]
    bound37_switching: dict[str, float]
    lmi: dict[str, float]
    lmi_alpha: float
    solve_time: float

    @property
    def holds(self) -> bool:
        """True when the conditions of (37) hold on the grid."""
        return not self.violations

    def table(self) -> pd.DataFrame:
        """The three bounds side by side (rows x1 [m], sigma [m/s], e_tilde [m/s^2])."""
        return pd.DataFrame({"(37), K only": self.bound37,
                             "(37) with switching": self.bound37_switching,
                             "LMI ellipsoid": self.lmi})

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {"mu": self.mu, "conditions": self.conditions, "violations": self.violations,
                "bound37": self.bound37, "bound37_switching": self.bound37_switching,
                "lmi": self.lmi, "lmi_alpha": self.lmi_alpha,
                "sigma_grid": [float(self.sigma_grid.min()), float(self.sigma_grid.max()),
                               int(self.sigma_grid.size)]}


def certify(design: Design, mu: float, *, sigma_range: float | None = None, n_grid: int = 41,
            lmi: bool = True) -> Certificate:
    """Check the conditions of (37) for ``design`` and compute its ultimate bounds.

    Parameters
    ----------
    design : Design
        The design to certify.
    mu : float
        Bound on ``|de/dt|``, m/s^3 (> 0); see :func:`estimate_mu`.
    sigma_range : float, optional
        ``p'(sigma)`` is checked on ``|sigma| <= sigma_range`` (m/s); the certificate
        reports a violation if the bound on ``sigma`` leaves that range. Default: grown
        from 1 m/s until it contains the (37) bound on ``sigma``.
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
        Bad ``mu``, ``sigma_range`` or ``n_grid``.

    Examples
    --------
    >>> cert = certify(default_design().replace(K=0.4), mu=5.0, lmi=False)
    >>> cert.violations
    ['K - 1/2 > 0']
    """
    if not isinstance(design, Design):
        raise ParameterTypeError(f"design must be a Design; received {type(design).__name__}. "
                                 "Build one with Design(surface, K, kst, phi, gain).")
    mu = check_positive("certify mu", mu, unit="m/s^3")
    auto = sigma_range is None
    sigma_range = 1.0 if auto else check_positive("certify sigma_range", sigma_range,
                                                  unit="m/s")
    if not isinstance(n_grid, int) or n_grid < 3:
        raise ParameterError(f"n_grid must be an integer >= 3; received {n_grid!r}.")
    n_grid += (n_grid + 1) % 2

    def bounds(c: float) -> dict[str, float]:
        if c <= 0:
            return {"x1": math.inf, "sigma": math.inf, "e_tilde": math.inf}
        s = mu / math.sqrt(2.0 * c)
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
        lmi_b, alpha = ellipsoid_bound(design, mu, bsw)
    else:
        lmi_b, alpha = {"x1": math.nan, "sigma": math.nan, "e_tilde": math.nan}, math.nan
        if lmi:
            lmi_b = {k: math.inf for k in lmi_b}
    return Certificate(design, mu, conditions, violations, grid, b37, bsw, lmi_b, alpha,
                       time.perf_counter() - t0)


# ---- invariant-ellipsoid LMI -------------------------------------------------------------
class _EllipsoidLMI:
    """DPP problem: min Q[j, j] s.t. [Q A_i' + A_i Q + a Q, b; b', -a] <= 0, Q > 0."""

    def __init__(self, n: int, n_vertices: int) -> None:
        self.n = n
        self.Q = cp.Variable((n, n), symmetric=True)
        self.alpha = cp.Parameter(nonneg=True)
        self.A = [cp.Parameter((n, n)) for _ in range(n_vertices)]
        self.b = cp.Parameter((n, 1))
        self.sel = cp.Parameter(n, nonneg=True)
        cons = [self.Q >> 1e-12 * np.eye(n)]
        for A in self.A:
            M = cp.bmat([[self.Q @ A.T + A @ self.Q + self.alpha * self.Q, self.b],
                         [self.b.T, -self.alpha * np.ones((1, 1))]])
            cons.append(0.5 * (M + M.T) << 0)
        self.problem = cp.Problem(cp.Minimize(self.sel @ cp.diag(self.Q)), cons)

    def solve(self, alpha: float, j: int) -> float:
        self.alpha.value = alpha
        sel = np.zeros(self.n)
        sel[j] = 1.0
        self.sel.value = sel
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)
                self.problem.solve(solver=SOLVER)
        except cp.SolverError:
            return math.inf
        if self.problem.status != "optimal":  # an inaccurate ellipsoid certifies nothing
            return math.inf
        return math.sqrt(max(float(self.Q.value[j, j]), 0.0))


def _line_search(lmi: _EllipsoidLMI, j: int, a_hi: float, extra: tuple[float, ...]) -> tuple[
        float, float]:
    grid = list(np.geomspace(a_hi * 1e-3, a_hi * 0.999, 14)) + [a for a in extra if
                                                                0 < a < a_hi]
    vals = [lmi.solve(a, j) for a in grid]
    k = int(np.argmin(vals))
    best_a, best = grid[k], vals[k]
    if not math.isfinite(best):
        return math.inf, math.nan
    lo = grid[k - 1] if k > 0 else best_a * 0.5
    hi = min(a_hi * 0.999, best_a * 2.0)
    # infeasible alphas score a large finite value: Brent's parabola steps need numbers
    res = minimize_scalar(lambda a: min(lmi.solve(a, j), 1e30),
                          bounds=(min(lo, best_a), max(hi, best_a)), method="bounded",
                          options={"xatol": 1e-3 * best_a, "maxiter": 12})
    if res.fun < best:
        best, best_a = float(res.fun), float(res.x)
    return best, best_a


def ellipsoid_bound(design: Design, mu: float,
                    ultimate: dict[str, float] | None = None) -> tuple[dict[str, float], float]:
    """Peak bounds on ``x1, sigma, e_tilde`` from the smallest invariant ellipsoid (cvxpy).

    The error dynamics are written ``xi' = A xi + b w`` with ``|w| <= 1``,
    ``b = (0, .., mu)``. An ellipsoid ``xi' Q^-1 xi <= 1`` is invariant (and attracts
    what lies outside) when ``[Q A' + A Q + a Q, b; b', -a] <= 0`` for some ``a > 0``
    (S-procedure) at every vertex ``A`` of the sector polytope. The peak of coordinate
    ``j`` on the ellipsoid is ``sqrt(Q_jj)``, minimised over ``Q`` (SDP) and ``a``
    (line search). ``sigma`` and ``e_tilde`` come from the ``(sigma, e_tilde)``
    subsystem, ``x1`` from the full one and from ``s^-1(sigma bound)``, whichever is less.

    Parameters
    ----------
    design : Design
        The design.
    mu : float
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
    >>> b, a = ellipsoid_bound(default_design(), 5.0)
    >>> b["sigma"] < 5.0 / math.sqrt(2 * 14.5)
    True
    """
    mu = check_positive("ellipsoid_bound mu", mu, unit="m/s^3")
    if ultimate is None:
        ultimate = certify(design, mu, lmi=False).bound37_switching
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
    verts2 = [np.array([[-k, 1.0], [0.0, -p]]) for k in (k_lo, k_hi) for p in (p_lo, p_hi)]
    verts3 = [np.array([[-s, 1.0, 0.0], [0.0, -k, 1.0], [0.0, 0.0, -p]])
              for s in (s_lo, s_hi) for k in (k_lo, k_hi) for p in (p_lo, p_hi)]
    out: dict[str, float] = {}
    c37 = _c(k_lo, p_lo)
    lmi2 = _problem(2, len(verts2), verts2, mu)
    decay2 = 2.0 * min(k_lo, p_lo)
    out["sigma"], alpha = _line_search(lmi2, 0, decay2, (2.0 * c37,))
    out["e_tilde"], _ = _line_search(lmi2, 1, decay2, (2.0 * c37,))
    lmi3 = _problem(3, len(verts3), verts3, mu)
    decay3 = 2.0 * min(s_lo, k_lo, p_lo)
    x1_full, _ = _line_search(lmi3, 0, decay3, (2.0 * c37,))
    out["x1"] = min(x1_full, _x1_from_sigma(d.surface, out["sigma"]))
    return {"x1": out["x1"], "sigma": out["sigma"], "e_tilde": out["e_tilde"]}, alpha


_PROBLEMS: dict[tuple[int, int], _EllipsoidLMI] = {}


def _problem(n: int, nv: int, verts: list[np.ndarray], mu: float) -> _EllipsoidLMI:
    # built once per shape (DPP), re-solved with new parameter values
    key = (n, nv)
    if key not in _PROBLEMS:
        _PROBLEMS[key] = _EllipsoidLMI(n, nv)
    lmi = _PROBLEMS[key]
    for P, A in zip(lmi.A, verts, strict=True):
        P.value = A
    b = np.zeros((n, 1))
    b[-1, 0] = mu
    lmi.b.value = b
    return lmi


# ---- estimating mu ------------------------------------------------------------------------
def estimate_mu(params: QuarterCarParams | None, road: Road, design: Design | None = None, *,
                T: float | None = None, dt: float = 1e-3,
                nominal: QuarterCarParams | None = None) -> float:
    """Estimate ``mu = max |de/dt|`` (m/s^3) for a road by simulating the loop.

    Method: simulate the SMC + observer loop with ``design`` on ``road``
    (python-control path, rtol 1e-7), recover the true lumped uncertainty
    ``e = body_acc - gm u`` (eq. 17), differentiate it by central differences on the
    ``dt`` grid and take the largest magnitude. It is an *estimate*: ``e`` depends on the
    closed loop (so on the design), on the road realisation and on the sampling; check it
    again for the tuned design (:func:`tune` results do).

    Parameters
    ----------
    params : QuarterCarParams or None
        Plant truth (None: default preset).
    road : Road
        Road profile.
    design : Design, optional
        Design in the loop (default: :func:`~suspension_ctrl.design.default_design`).
    T : float, optional
        Horizon, s (default ``road.duration``).
    dt : float
        Sampling of the derivative, s.
    nominal : QuarterCarParams, optional
        The controller's belief.

    Examples
    --------
    >>> from suspension_ctrl import roads
    >>> mu = estimate_mu(None, roads.sine(0.01, 1.0), T=2.0)
    >>> 0.5 < mu < 20.0
    True
    """
    from .simulate import simulate

    params = lin_kanellakopoulos() if params is None else params
    design = default_design() if design is None else design
    r = simulate(design.closed_loop(params, nominal=nominal), road, T, dt=dt, rtol=1e-7,
                 atol=1e-10)
    e = np.asarray(r.outputs[r.output_labels.index("e")])
    return float(np.max(np.abs(np.gradient(e, r.time))))


# ---- convex tuning ------------------------------------------------------------------------
@dataclass
class TuningResult:
    """Tuned gains with their certificate.

    Attributes
    ----------
    design : Design
        Tuned design (linear surface, polynomial observer gain).
    certificate : Certificate
        Independent certificate of ``design`` (:func:`certify`).
    status : str
        cvxpy status.
    solve_time : float
        Wall time of the cvxpy solve, s.
    objective_bound : float
        The certified ultimate bound on ``|x1|`` the optimiser reached, m.
    force_bound : float
        Worst-case ``|u|`` over the declared box, N.
    nominal : QuarterCarParams
        Parameters the tuning assumed.
    settings : dict
        The limits and options of the solve (SI units), and for :func:`tune_for_road`
        the ``mu_history`` of estimates.

    Examples
    --------
    >>> res = tune(None, mu=5.0)
    >>> res.status, res.force_bound <= 3000.0 + 1e-6
    ('optimal', True)
    """

    design: Design
    certificate: Certificate
    status: str
    solve_time: float
    objective_bound: float
    force_bound: float
    nominal: QuarterCarParams
    settings: dict[str, float] = field(default_factory=dict)

    def closed_loop(self, params: QuarterCarParams | None = None, **kwargs: Any):
        """The tuned loop on plant ``params`` (default: the nominal), as python-control."""
        params = self.nominal if params is None else params
        return self.design.closed_loop(params, nominal=self.nominal, **kwargs)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready summary: gains, bounds, solver figures."""
        return {"design": self.design.as_dict(), "certificate": self.certificate.as_dict(),
                "status": self.status, "solve_time_s": self.solve_time,
                "objective_bound_x1_m": self.objective_bound,
                "force_bound_N": self.force_bound, "settings": self.settings}

    def to_json(self, path: Any) -> None:
        """Write :meth:`as_dict` to ``path``."""
        with open(path, "w") as fh:
            json.dump(self.as_dict(), fh, indent=2, default=float)


class _TuningProblem:
    """The DPP problem of :func:`tune`, built once and re-solved with new parameters."""

    GROUPS = ("conditions of (37)", "switching gain floor", "force limit", "bandwidth limits")

    def __init__(self, n_grid: int) -> None:
        self.S, self.K, self.kst = cp.Variable(), cp.Variable(), cp.Variable()
        self.l1, self.l3, self.c = cp.Variable(), cp.Variable(), cp.Variable()
        self.f = cp.Variable()  # epigraph of the worst-case force, keeps the penalty DPP
        P = {k: cp.Parameter(nonneg=True) for k in (
            "margin", "kappa", "x2_max", "sigma_max", "force_budget", "K_max",
            "S_max", "p_max", "S_min", "kst_min", "effort")}
        P["three_sig2"] = cp.Parameter(n_grid, nonneg=True)
        P["inv_p_max"] = cp.Parameter(nonneg=True)
        self.P = P
        p_slope = self.l1 + P["three_sig2"] * self.l3        # p'(sigma_j), linear in (l1, l3)
        force = P["x2_max"] * self.S + P["sigma_max"] * self.K + self.kst
        self.force_expr = force
        self.groups = {
            "conditions of (37)": [self.K - 0.5 >= P["margin"], p_slope - 1 >= P["margin"]],
            "switching gain floor": [self.kst >= P["kst_min"]],
            "force limit": [force <= P["force_budget"]],
            "bandwidth limits": [self.K <= P["K_max"], self.S <= P["S_max"],
                                 p_slope <= P["p_max"]],
        }
        self.base = [self.c <= self.K + P["kappa"] * self.kst - 0.5, self.c <= p_slope - 1,
                     self.S >= P["S_min"], self.kst >= 0, self.l3 >= 0, self.f >= force]
        # minimise mu / (S sqrt(2c)) <=> maximise (S^2 c)^(1/3); effort as a penalty. The
        # bound does not care how far p' exceeds c + 1; a 1e-3 reward breaks that tie
        # towards the fastest observer p_max allows (it tightens the LMI bound).
        self.objective = cp.Maximize(cp.geo_mean(cp.hstack([self.S, self.c]), [2, 1])
                                     - P["effort"] * self.f
                                     + 1e-3 * P["inv_p_max"] * self.l1)
        cons = self.base + [c for g in self.GROUPS for c in self.groups[g]]
        self.problem = cp.Problem(self.objective, cons)

    def without(self, group: str) -> cp.Problem:
        cons = self.base + [c for g in self.GROUPS if g != group for c in self.groups[g]]
        return cp.Problem(self.objective, cons)


_TUNERS: dict[int, _TuningProblem] = {}

_FIXES = {
    "conditions of (37)": "lower margin (K - 1/2 and p' - 1 must exceed it)",
    "switching gain floor": "lower kst_min",
    "force limit": "raise u_max or shrink the operating box (x2_max, sigma_max, e_max)",
    "bandwidth limits": "raise K_max, S_max or p_max",
}


def tune(nominal_params: QuarterCarParams | None, mu: float, *, u_max: float = 3000.0,
         x2_max: float = 0.1, sigma_max: float = 0.1, e_max: float = 2.0, K_max: float = 50.0,
         S_max: float = 20.0, S_min: float = 0.5, p_max: float = 200.0, margin: float = 0.5,
         phi: float = 0.05, kst_min: float = 0.0, sigma_range: float = 1.0,
         n_grid: int = 21, effort_weight: float = 0.0) -> TuningResult:
    """Tune ``K, S, kst`` and ``p(sigma) = l1 sigma + l3 sigma^3`` by convex optimisation.

    Maximises ``(S^2 c)^(1/3)``, i.e. minimises the certified ultimate bound
    ``mu / (S sqrt(2c))`` on ``|x1|``, where ``c <= K + kappa kst - 1/2`` and
    ``c <= p'(sigma_j) - 1`` on a grid. ``kappa = 1/max(phi, mu/sqrt(2 margin))``: the
    margin keeps the ultimate ``|sigma|`` of (37) below ``L = mu/sqrt(2 margin)``, where
    the switching term acts at least like a gain ``kst/max(phi, L)``, so the objective is
    a rigorous bound (:func:`certify`'s fixed point is never above it). Constraints:

    * conditions of (37) with a margin: ``K - 1/2 >= margin``, ``p'(sigma_j) - 1 >= margin``;
    * force limit over the declared box ``|x2| <= x2_max, |sigma| <= sigma_max,
      |ehat| <= e_max``: ``|u| <= (S x2_max + K sigma_max + e_max + kst)/gm <= u_max``,
      a worst case linear in the gains;
    * bandwidth: ``K <= K_max``, ``S_min <= S <= S_max``, ``p'(sigma_j) <= p_max``;
    * ``kst >= kst_min``.

    The problem is DCP and DPP (built once with ``cp.Parameter``) and solved with
    :data:`SOLVER`.

    Parameters
    ----------
    nominal_params : QuarterCarParams or None
        What the controller believes (only ``ms`` enters, ``gm = 1/ms``).
    mu : float
        Bound on ``|de/dt|``, m/s^3 (see :func:`estimate_mu`).
    u_max : float
        Actuator force limit, N.
    x2_max, sigma_max : float
        Operating box: body velocity (m/s) and sliding variable (m/s).
    e_max : float
        Largest lumped uncertainty the observer cancels, m/s^2.
    K_max, S_max, S_min, p_max : float
        Bandwidth limits, 1/s.
    margin : float
        Margin on the conditions of (37), 1/s.
    phi : float
        Boundary-layer width, m/s (fixed).
    kst_min : float
        Smallest switching gain, m/s^2.
    sigma_range : float
        Half-width of the ``sigma`` grid for ``p'``, m/s.
    n_grid : int
        Grid points for ``p'``.
    effort_weight : float
        Weight of the normalised worst-case force in the objective (0: none).

    Returns
    -------
    TuningResult

    Raises
    ------
    TuningInfeasible
        No gains meet the limits; the message names the binding constraint groups and
        what to relax. Gains from a failed solve are never returned.

    Examples
    --------
    >>> res = tune(None, mu=5.0, u_max=3000.0)
    >>> res.certificate.holds
    True
    """
    nominal = lin_kanellakopoulos() if nominal_params is None else nominal_params
    if not isinstance(nominal, QuarterCarParams):
        raise ParameterTypeError(f"nominal_params must be a QuarterCarParams; received "
                                 f"{type(nominal).__name__}.")
    mu = check_positive("tune mu", mu, unit="m/s^3")
    vals = {k: check_positive(f"tune {k}", v) for k, v in dict(
        u_max=u_max, x2_max=x2_max, sigma_max=sigma_max, K_max=K_max, S_max=S_max,
        S_min=S_min, p_max=p_max, phi=phi, sigma_range=sigma_range).items()}
    e_max = check_nonnegative("tune e_max", e_max, unit="m/s^2")
    margin = check_nonnegative("tune margin", margin, unit="1/s")
    effort_weight = check_nonnegative("tune effort_weight", effort_weight)
    kst_min = check_nonnegative("tune kst_min", kst_min, unit="m/s^2")
    gm = nominal.gm
    budget = vals["u_max"] * gm - e_max
    if budget <= 0:
        raise TuningInfeasible(
            f"cancelling e_max = {e_max} m/s^2 alone needs {e_max / gm:.0f} N, more than "
            f"u_max = {vals['u_max']:.0f} N. Raise u_max or lower e_max."
        )
    if not isinstance(n_grid, int) or n_grid < 3:
        raise ParameterError(f"n_grid must be an integer >= 3; received {n_grid!r}.")
    n_grid += (n_grid + 1) % 2
    grid = np.linspace(-vals["sigma_range"], vals["sigma_range"], n_grid)
    if n_grid not in _TUNERS:
        _TUNERS[n_grid] = _TuningProblem(n_grid)
    tp = _TUNERS[n_grid]
    P = tp.P
    P["margin"].value = margin
    # the ultimate |sigma| of (37) is below mu / sqrt(2 margin) = L, and on |sigma| <= L the
    # switching term acts at least like the gain kst / max(phi, L): a rigorous credit
    P["kappa"].value = 1.0 / max(vals["phi"], mu / math.sqrt(2.0 * margin)) if margin > 0 \
        else 0.0
    P["kst_min"].value = kst_min
    P["x2_max"].value = vals["x2_max"]
    P["sigma_max"].value = vals["sigma_max"]
    P["force_budget"].value = budget
    P["K_max"].value = vals["K_max"]
    P["S_max"].value = vals["S_max"]
    P["S_min"].value = vals["S_min"]
    P["p_max"].value = vals["p_max"]
    P["inv_p_max"].value = 1.0 / vals["p_max"]
    P["effort"].value = effort_weight / budget
    P["three_sig2"].value = 3.0 * grid**2
    t0 = time.perf_counter()
    try:
        tp.problem.solve(solver=SOLVER)
    except cp.SolverError as exc:
        raise TuningInfeasible(f"the solver {SOLVER} failed ({exc}); no gains returned.") \
            from None
    solve_time = time.perf_counter() - t0
    if tp.problem.status != "optimal":
        raise TuningInfeasible(_diagnose(tp, tp.problem.status, mu, vals))
    design = Design(LinearSurface(float(tp.S.value)), K=float(tp.K.value),
                    kst=max(float(tp.kst.value), 0.0), phi=vals["phi"],
                    gain=PolynomialGain(float(tp.l1.value), max(float(tp.l3.value), 0.0)))
    cert = certify(design, mu, n_grid=n_grid)
    settings = {**vals, "mu": mu, "e_max": e_max, "margin": margin, "kst_min": kst_min,
                "effort_weight": effort_weight, "n_grid": n_grid}
    force_bound = float(tp.force_expr.value) / gm + e_max / gm
    c = float(tp.c.value)
    return TuningResult(design, cert, tp.problem.status, solve_time,
                        mu / (float(tp.S.value) * math.sqrt(2.0 * c)), force_bound, nominal,
                        settings)


def tune_for_road(nominal_params: QuarterCarParams | None, road: Road, *,
                  safety: float = 1.25, max_iter: int = 6, T: float | None = None,
                  **tune_kwargs: Any) -> TuningResult:
    """Tune for a road: estimate ``mu``, tune, re-estimate ``mu`` for the tuned loop, repeat.

    ``e`` depends on the closed loop, so ``mu`` estimated with one design may be exceeded
    by the tuned one. Starting from :func:`estimate_mu` with the default design times
    ``safety``, this re-tunes with ``safety`` times the tuned loop's own estimate until
    that estimate is below the ``mu`` the design was tuned (and certified) for.

    Parameters
    ----------
    nominal_params : QuarterCarParams or None
        Plant (used as truth for the estimates and as the controller's belief).
    road : Road
        Road on which ``mu`` is estimated.
    safety : float
        Factor (>= 1) on each estimate.
    max_iter : int
        Largest number of tune / re-estimate rounds.
    T : float, optional
        Horizon of the estimates, s.
    **tune_kwargs
        Passed to :func:`tune`.

    Returns
    -------
    TuningResult
        ``settings["mu_history"]`` lists the estimates (m/s^3).

    Raises
    ------
    TuningInfeasible
        The estimates did not settle within ``max_iter`` rounds.

    Examples
    --------
    >>> from suspension_ctrl import roads
    >>> res = tune_for_road(None, roads.sine(0.01, 1.0), T=2.0)
    >>> res.settings["mu_history"][-1] <= res.settings["mu"]
    True
    """
    params = lin_kanellakopoulos() if nominal_params is None else nominal_params
    safety = check_positive("tune_for_road safety", safety)
    if safety < 1.0:
        raise ParameterError(f"safety must be >= 1; received {safety}.")
    history = [estimate_mu(params, road, T=T)]
    mu = safety * history[0]
    for _ in range(max_iter):
        res = tune(params, mu, **tune_kwargs)
        history.append(estimate_mu(params, road, res.design, T=T, nominal=params))
        if history[-1] <= mu:
            res.settings["mu_history"] = history
            return res
        mu = safety * history[-1]
    raise TuningInfeasible(
        f"the estimate of mu did not settle in {max_iter} rounds (estimates {history} "
        "m/s^3); the tuned loop keeps raising |de/dt|. Lower the bandwidth limits or raise "
        "max_iter."
    )


def _diagnose(tp: _TuningProblem, status: str, mu: float, vals: dict[str, float]) -> str:
    binding = []
    for g in tp.GROUPS:
        prob = tp.without(g)
        try:
            prob.solve(solver=SOLVER)
        except cp.SolverError:
            continue
        if prob.status == "optimal":
            binding.append(g)
    if not binding:
        detail = "no single constraint group is to blame; relax several of: " + "; ".join(
            f"{g}: {_FIXES[g]}" for g in tp.GROUPS)
    else:
        detail = "; ".join(f"'{g}' binds: {_FIXES[g]}" for g in binding)
    return (f"tuning is {status} for mu = {mu:g} m/s^3, u_max = {vals['u_max']:g} N, "
            f"phi = {vals['phi']:g} m/s. {detail}. No gains were returned.")
