"""Tuning: gains an engineer would use (comfort on an ISO 8608 road, whole-loop certified).

:func:`tune` chooses the SMC + DOB gains for the smallest ISO 2631 Wk-weighted RMS body
acceleration on a declared ISO 8608 road, under limits on RMS travel, RMS dynamic tyre
load, RMS force, bandwidth, whole-loop robust stability and the peak force of the
nonlinear loop. What is exact and what is a search is said in its docstring.

:func:`tune_bound37` keeps the paper's objective (the smallest Lyapunov bound (37)) as
theory: its optimum destabilises the wheel hop, and its certificate now says so.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import cvxpy as cp
import numpy as np
import pandas as pd
from scipy.optimize import minimize
from scipy.stats import qmc

from . import roads as roads_mod
from ._validation import (
    ParameterError,
    ParameterTypeError,
    SuspensionCtrlError,
    check_nonnegative,
    check_positive,
)
from .certificates import (
    DEFAULT_ALPHA,
    SOLVER,
    Certificate,
    LoopCertificate,
    certify,
    loop_stability,
)
from .design import DEFAULT_GAINS, SMCDesign, default_design
from .frequency import band_rms, iso8608_rms, road_velocity_psd
from .linear import LOOP_OUTPUTS, Uncertainty, linear_loop, loop_family
from .params import QuarterCarParams, lin_kanellakopoulos
from .roads import ISO8608_BAND, Road
from .surfaces import LinearGain, LinearSurface, PolynomialGain

__all__ = [
    "TuningInfeasible",
    "COMFORT_LIMITS",
    "ComfortTuning",
    "TuningResult",
    "estimate_dedt_max",
    "tune",
    "iso_comparison",
    "verify",
    "tune_bound37",
    "tune_bound37_for_road",
]


class TuningInfeasible(SuspensionCtrlError, ValueError):  # noqa: N818  (name from the spec)
    """The tuning problem has no solution under the given limits (the message says which)."""


# ---- estimating dedt_max --------------------------------------------------------------------
def estimate_dedt_max(params: QuarterCarParams | None, road: Road,
                      design: SMCDesign | None = None, *, T: float | None = None,
                      dt: float = 1e-3, nominal: QuarterCarParams | None = None) -> float:
    """Estimate ``dedt_max = max |de/dt|`` (m/s^3) for a road by simulating the loop.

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
    design : SMCDesign, optional
        SMCDesign in the loop (default: :func:`~suspension_ctrl.design.default_design`).
    T : float, optional
        Horizon, s (default ``road.duration``).
    dt : float
        Sampling of the derivative, s.
    nominal : QuarterCarParams, optional
        The controller's belief.

    Examples
    --------
    >>> from suspension_ctrl import roads
    >>> dedt_max = estimate_dedt_max(None, roads.sine(0.01, 1.0), T=2.0)
    >>> 0.5 < dedt_max < 20.0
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
    design : SMCDesign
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
        the ``dedt_max_history`` of estimates.

    Examples
    --------
    >>> res = tune_bound37(None, dedt_max=5.0)
    >>> res.status, res.force_bound <= 3000.0 + 1e-6
    ('optimal', True)
    """

    design: SMCDesign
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
        """Write :meth:`as_dict` to ``path`` as standard JSON (infinities as null)."""
        with open(path, "w") as fh:
            json.dump(_jsonable(self.as_dict()), fh, indent=2, allow_nan=False)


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
        # minimise dedt_max / (S sqrt(2c)) <=> maximise (S^2 c)^(1/3); effort as a penalty. The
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


def tune_bound37(nominal_params: QuarterCarParams | None, dedt_max: float, *,
                 u_max: float = 3000.0,
         x2_max: float = 0.1, sigma_max: float = 0.1, e_max: float = 2.0, K_max: float = 50.0,
         S_max: float = 20.0, S_min: float = 0.5, p_max: float = 200.0, margin: float = 0.5,
         phi: float = 0.05, kst_min: float = 0.0, sigma_range: float = 1.0,
         n_grid: int = 21, effort_weight: float = 0.0) -> TuningResult:
    """The paper's objective: tune ``K, S, kst, p(sigma)`` for the smallest (37) bound.

    **Kept as the paper's theory, not as a tuning to use.** The objective falls
    monotonically in every gain, so the optimum sits at the bandwidth limits, where the
    wheel-hop mode of the whole loop goes unstable (default case: ``S = 20, K = 50,
    p = 200 sigma``, a pole at ``Re = +1.1 1/s``); its bound assumes ``|de/dt| <= dedt_max``,
    which an oscillating wheel breaks. The returned certificate says so
    (``result.certificate.holds`` is False there). Use :func:`tune`.

    Maximises ``(S^2 c)^(1/3)``, i.e. minimises the certified ultimate bound
    ``dedt_max / (S sqrt(2c))`` on ``|x1|``, where ``c <= K + kappa kst - 1/2`` and
    ``c <= p'(sigma_j) - 1`` on a grid. ``kappa = 1/max(phi, dedt_max/sqrt(2 margin))``: the
    margin keeps the ultimate ``|sigma|`` of (37) below ``L = dedt_max/sqrt(2 margin)``, where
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
    dedt_max : float
        Bound on ``|de/dt|``, m/s^3 (see :func:`estimate_dedt_max`).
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
    >>> res = tune_bound37(None, dedt_max=5.0, u_max=3000.0)
    >>> res.certificate.violations[0].startswith("whole loop: wheel hop")
    True
    """
    nominal = lin_kanellakopoulos() if nominal_params is None else nominal_params
    if not isinstance(nominal, QuarterCarParams):
        raise ParameterTypeError(f"nominal_params must be a QuarterCarParams; received "
                                 f"{type(nominal).__name__}.")
    dedt_max = check_positive("tune dedt_max", dedt_max, unit="m/s^3")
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
    # the ultimate |sigma| of (37) is below dedt_max / sqrt(2 margin) = L, and on |sigma| <= L the
    # switching term acts at least like the gain kst / max(phi, L): a rigorous credit
    P["kappa"].value = 1.0 / max(vals["phi"], dedt_max / math.sqrt(2.0 * margin)) if margin > 0 \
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
        raise TuningInfeasible(_diagnose(tp, tp.problem.status, dedt_max, vals))
    design = SMCDesign(LinearSurface(float(tp.S.value)), K=float(tp.K.value),
                    kst=max(float(tp.kst.value), 0.0), phi=vals["phi"],
                    gain=PolynomialGain(float(tp.l1.value), max(float(tp.l3.value), 0.0)))
    cert = certify(design, dedt_max, n_grid=n_grid)
    settings = {**vals, "dedt_max": dedt_max, "e_max": e_max, "margin": margin, "kst_min": kst_min,
                "effort_weight": effort_weight, "n_grid": n_grid}
    force_bound = float(tp.force_expr.value) / gm + e_max / gm
    c = float(tp.c.value)
    return TuningResult(design, cert, tp.problem.status, solve_time,
                        dedt_max / (float(tp.S.value) * math.sqrt(2.0 * c)), force_bound, nominal,
                        settings)


def tune_bound37_for_road(nominal_params: QuarterCarParams | None, road: Road, *,
                  safety: float = 1.25, max_iter: int = 6, T: float | None = None,
                  **tune_kwargs: Any) -> TuningResult:
    """:func:`tune_bound37` for a road: estimate ``dedt_max``, tune, re-estimate, repeat.

    ``e`` depends on the closed loop, so ``dedt_max`` estimated with one design may be exceeded
    by the tuned one. Starting from :func:`estimate_dedt_max` with the default design times
    ``safety``, this re-tunes with ``safety`` times the tuned loop's own estimate until
    that estimate is below the ``dedt_max`` the design was tuned (and certified) for.

    Parameters
    ----------
    nominal_params : QuarterCarParams or None
        Plant (used as truth for the estimates and as the controller's belief).
    road : Road
        Road on which ``dedt_max`` is estimated.
    safety : float
        Factor (>= 1) on each estimate.
    max_iter : int
        Largest number of tune / re-estimate rounds.
    T : float, optional
        Horizon of the estimates, s.
    **tune_kwargs
        Passed to :func:`tune_bound37`.

    Returns
    -------
    TuningResult
        ``settings["dedt_max_history"]`` lists the estimates (m/s^3).

    Raises
    ------
    TuningInfeasible
        The estimates did not settle within ``max_iter`` rounds.

    Examples
    --------
    >>> from suspension_ctrl import roads
    >>> res = tune_bound37_for_road(None, roads.sine(0.01, 1.0), T=2.0)
    >>> res.settings["dedt_max_history"][-1] <= res.settings["dedt_max"]
    True
    """
    params = lin_kanellakopoulos() if nominal_params is None else nominal_params
    safety = check_positive("tune_for_road safety", safety)
    if safety < 1.0:
        raise ParameterError(f"safety must be >= 1; received {safety}.")
    history = [estimate_dedt_max(params, road, T=T)]
    dedt_max = safety * history[0]
    for _ in range(max_iter):
        res = tune_bound37(params, dedt_max, **tune_kwargs)
        history.append(estimate_dedt_max(params, road, res.design, T=T, nominal=params))
        if history[-1] <= dedt_max:
            res.settings["dedt_max_history"] = history
            return res
        dedt_max = safety * history[-1]
    raise TuningInfeasible(
        f"the estimate of dedt_max did not settle in {max_iter} rounds (estimates {history} "
        "m/s^3); the tuned loop keeps raising |de/dt|. Lower the bandwidth limits or raise "
        "max_iter."
    )


def _diagnose(tp: _TuningProblem, status: str, dedt_max: float, vals: dict[str, float]) -> str:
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
    return (f"tuning is {status} for dedt_max = {dedt_max:g} m/s^3, u_max = {vals['u_max']:g} N, "
            f"phi = {vals['phi']:g} m/s. {detail}. No gains were returned.")


# ---- comfort tuning on an ISO 8608 road --------------------------------------------------
#: The comfort tuning's default limits, declared once (the CLI and the comparison read them):
#: RMS travel (m), RMS dynamic tyre load over the static load (1; the 3-sigma rule against
#: lift-off) and the required decay rate of every mode of the whole loop (1/s).
COMFORT_LIMITS: dict[str, float] = {"rms_travel_max": 0.025, "rms_tyre_load_max": 1.0 / 3.0,
                                    "alpha": DEFAULT_ALPHA}

#: Outputs of the linear loop that the comfort tuning reads, in this order.
_ROWS = [LOOP_OUTPUTS.index(k) for k in ("body_acc", "susp_travel", "tyre_force", "u",
                                          "sigma")]
_WEIGHTED = np.array([True, False, False, False, False])
_SPECTRAL_COLUMNS = ["wk_rms_body_acc", "rms_susp_travel", "rms_tyre_force", "rms_u",
                     "rms_sigma"]


@dataclass
class ComfortTuning:
    """The result of :func:`tune`.

    Attributes
    ----------
    design : SMCDesign
        The tuned design (linear surface and observer gain, ``u_max`` set).
    loop : LoopCertificate
        Whole-loop robust stability over the declared uncertainty (it holds).
    spectral : pandas.Series
        RMS responses of the nominal linear loop on the ISO road
        (:func:`~suspension_ctrl.frequency.iso8608_rms`; SI units, plus
        ``rms_tyre_load_ratio``).
    verification : pandas.DataFrame
        One row per nonlinear run of the verification (road, controller belief ``ms``
        in kg, tyre damping ``ct`` in N s/m, peak and RMS force in N, Wk RMS in
        m/s^2, ``growth`` of the force from window to window, ``ok``).
    search : pandas.DataFrame
        Every candidate the search judged (gains in 1/s, margin in 1/s, spectral RMS).
    nominal : QuarterCarParams
        The controller's belief.
    settings : dict
        The limits of the call (SI units).
    wall_time : float
        Duration of the call, s.

    Examples
    --------
    >>> res = tune(n_search=64)
    >>> res.loop.holds, bool(res.verification["ok"].all())
    (True, True)
    """

    design: SMCDesign
    loop: LoopCertificate
    spectral: pd.Series
    verification: pd.DataFrame
    search: pd.DataFrame = field(repr=False)
    nominal: QuarterCarParams
    settings: dict[str, Any]
    wall_time: float

    def closed_loop(self, params: QuarterCarParams | None = None, **kwargs: Any):
        """The tuned nonlinear loop on plant ``params`` (default: the nominal), python-control."""
        params = self.nominal if params is None else params
        return self.design.closed_loop(params, nominal=self.nominal, **kwargs)

    def linear_loop(self, params: QuarterCarParams | None = None, **kwargs: Any):
        """The tuned loop linearised in the boundary layer (see :mod:`suspension_ctrl.linear`)."""
        params = self.nominal if params is None else params
        return linear_loop(self.design, params, nominal=self.nominal, **kwargs)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready summary (SI units; infinities written as null)."""
        return _jsonable({
            "design": self.design.as_dict(),
            "units": {"S": "1/s", "K": "1/s", "L": "1/s", "kst": "m/s^2", "phi": "m/s",
                      "u_max": "N (null: no limit)"},
            "whole_loop": self.loop.as_dict(),
            "spectral_iso8608": {k: float(v) for k, v in self.spectral.items()},
            "verification": self.verification.to_dict(orient="records"),
            "settings": self.settings, "wall_time_s": self.wall_time})

    def to_json(self, path: Any) -> None:
        """Write :meth:`as_dict` to ``path`` as standard JSON (no NaN or Infinity)."""
        with open(path, "w") as fh:
            json.dump(self.as_dict(), fh, indent=2, allow_nan=False)


def _jsonable(obj: Any) -> Any:
    # standard JSON has no Infinity/NaN: write null (the unit notes say what null means)
    if isinstance(obj, Mapping):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def _pair(name: str, value: Any, unit: str) -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ParameterTypeError(f"{name} must be a pair (low, high) in {unit}; received "
                                 f"{value!r}.") from None
    lo, hi = check_positive(f"{name}[0]", lo, unit=unit), check_positive(f"{name}[1]", hi,
                                                                          unit=unit)
    if hi < lo:
        raise ParameterError(f"{name} must be (low, high) with low <= high; received "
                             f"({lo}, {hi}).")
    return lo, hi


_COLUMNS = ["S", "K_eff", "L", "margin", *_SPECTRAL_COLUMNS, "rms_tyre_load_ratio"]
_COL = {k: i for i, k in enumerate(_COLUMNS)}


class _Judge:
    """Spectral RMS at the nominal corner and frozen margins over the box, for many gains.

    Returns arrays with the columns :data:`_COLUMNS` (the inner loop of the search
    stays in numpy).
    """

    def __init__(self, params: QuarterCarParams, nominal: QuarterCarParams,
                 uncertainty: Uncertainty, road_class: str, speed: float) -> None:
        self.box = loop_family(params, uncertainty)
        self.nom = loop_family(params, nominal_only=True)
        self.ms_nom = np.array([nominal.ms])
        self.psd = road_velocity_psd(road_class, speed)
        self.band = (ISO8608_BAND[0] * speed, ISO8608_BAND[1] * speed)
        self.static = (params.ms + params.mu) * params.g

    def __call__(self, g: np.ndarray, n_points: int | None = 601) -> np.ndarray:
        g = np.atleast_2d(g)
        margin = np.max(np.linalg.eigvals(self.box.closed(g)[0]).real, axis=(-1, -2))
        rms = np.full((g.shape[0], len(_ROWS)), np.inf)
        A, B, C, D = (x[:, 0] for x in self.nom.closed(g, ms_nom=self.ms_nom))
        # the nominal corner is judged only where it is stable (else its RMS is inf)
        ok = (margin < 0) & (np.max(np.linalg.eigvals(A).real, axis=-1) < 0)
        if np.any(ok):
            rms[ok] = band_rms(A[ok], B[ok], C[ok][:, _ROWS], D[ok][:, _ROWS], self.psd,
                               *self.band, weighted=_WEIGHTED, n_points=n_points)
        return np.column_stack([g, margin, rms, rms[:, 2] / self.static])


def _violations(arr: np.ndarray, lim: dict[str, float]) -> np.ndarray:
    """Each limit's excess as a fraction of the limit (0 where met), columns of _LIMITS."""
    # the search asks 20 % more than alpha of the frozen corners: with less, a common
    # Lyapunov function (what the certificate needs) seldom exists
    need = 1.2 * lim["alpha"]
    v = [np.maximum(0.0, (arr[:, _COL["margin"]] + need) / max(need, 0.1))]
    for col, key in _LIMITS[1:]:
        v.append(np.maximum(0.0, arr[:, _COL[col]] / lim[key] - 1.0))
    out = np.column_stack(v)
    return np.where(np.isfinite(out), out, np.inf)


_LIMITS = [("margin", "alpha"), ("rms_susp_travel", "rms_travel_max"),
           ("rms_tyre_load_ratio", "rms_tyre_load_max"), ("rms_u", "rms_force_max")]


def tune(nominal_params: QuarterCarParams | None = None, *, road_class: str = "C",
         speed: float = 20.0, u_max: float = 3000.0, params: QuarterCarParams | None = None,
         uncertainty: Uncertainty | None = None, alpha: float = COMFORT_LIMITS["alpha"],
         rms_travel_max: float = COMFORT_LIMITS["rms_travel_max"],
         rms_tyre_load_max: float = COMFORT_LIMITS["rms_tyre_load_max"],
         rms_force_max: float | None = None, S_range: tuple[float, float] = (0.5, 20.0),
         K_range: tuple[float, float] = (0.5, 100.0), L_range: tuple[float, float] = (1.0, 200.0),
         phi: float = DEFAULT_GAINS["phi"], kst_shares: Sequence[float] = (0.0, 0.5),
         n_search: int = 256, seed: int = 0, verify_T: float = 30.0,
         verify_roads: Sequence[Road] | None = None, iso_seed: int = 0) -> ComfortTuning:
    """Tune the SMC + DOB for ride comfort on an ISO 8608 road, whole loop certified.

    Minimises the ISO 2631-1 Wk-weighted RMS body acceleration of the nominal loop on
    the ISO 8608 road ``road_class`` at ``speed``, subject to

    * whole-loop robust stability: every pole of every loop in ``uncertainty`` at
      ``Re <= -alpha``, proved by a common quadratic Lyapunov function
      (:func:`~suspension_ctrl.certificates.loop_stability`; the search asks
      ``1.2 alpha`` of the frozen corners, the certificate ``alpha`` of the box);
    * RMS suspension travel ``<= rms_travel_max``, RMS dynamic tyre load
      ``<= rms_tyre_load_max`` of the static load, RMS force ``<= rms_force_max``
      (default ``u_max / 3``: a Gaussian response then stays inside ``u_max`` 99.7 %
      of the time);
    * bandwidth limits ``S_range, K_range, L_range`` on the body poles ``S``,
      ``K_eff = K + kst/phi`` and ``L`` (1/s);
    * verification: the *nonlinear* loop (cubic spring, ``cs(t)``, boundary layer),
      simulated by the batch engine for ``verify_T >= 30`` s on every road of
      ``verify_roads`` (default: the ISO road, two bumps, the 5 cm step and the 1 cm
      sine at 1.5 Hz) at every
      belief of ``ms`` in the box and tyre damping ``0`` and ``ct``, must stay bounded,
      keep its peak force ``<= u_max`` (simulated without clipping) and show no growth
      of the force from one 5 s window to the last (``growth <= 1.5``).

    What is exact and what is a search: inside the boundary layer the loop is linear in
    the states and depends on the gains only through ``(S, K_eff, L)``
    (:mod:`suspension_ctrl.linear`). For given gains the RMS values are exact for that
    linear loop on ISO 8608's band-limited spectrum
    (:func:`~suspension_ctrl.frequency.band_rms`), and the stability certificate is a
    convex problem (an LMI). The gains themselves are found by a search: a seeded Latin
    hypercube of ``n_search`` points in log-gain space, then Nelder-Mead from the three
    best feasible points on a penalised objective. The split of ``K_eff`` into ``K``
    and the switching gain ``kst = share K_eff phi`` does not change the linear loop;
    the share in ``kst_shares`` with the lowest verified nonlinear Wk RMS is kept.
    ``phi`` is fixed and ``l3 = 0``: inside the boundary layer neither changes the loop
    (only ``K_eff`` and ``p'(0) = l1`` do), so the spectral objective cannot rank them;
    they shape the response outside the layer, which only the verification sees.

    Parameters
    ----------
    nominal_params : QuarterCarParams, optional
        The controller's belief (default: Lin & Kanellakopoulos); ``gm = 1/ms``.
    road_class : str
        ISO 8608 class "A" .. "H".
    speed : float
        Speed, m/s.
    u_max : float
        Actuator force limit, N.
    params : QuarterCarParams, optional
        Plant truth for the certificate and the verification (default: the belief).
    uncertainty : Uncertainty, optional
        The box of the certificate and of the verification's beliefs.
    alpha : float
        Required decay rate of every mode, 1/s.
    rms_travel_max : float
        RMS travel limit, m.
    rms_tyre_load_max : float
        RMS dynamic tyre load limit as a fraction of the static load, 1.
    rms_force_max : float, optional
        RMS force limit, N (default ``u_max / 3``).
    S_range, K_range, L_range : tuple of float
        Bandwidth limits on ``S``, ``K_eff`` and ``L``, 1/s.
    phi : float
        Boundary layer, m/s.
    kst_shares : sequence of float
        Shares of ``K_eff`` given to the switching term, each in [0, 1).
    n_search : int
        Points of the Latin hypercube.
    seed : int
        Seed of the Latin hypercube.
    verify_T : float
        Horizon of every verification run, s (>= 30).
    verify_roads : sequence of Road, optional
        Roads of the verification.
    iso_seed : int
        Seed of the ISO road of the verification.

    Returns
    -------
    ComfortTuning

    Raises
    ------
    TuningInfeasible
        No gains meet the limits, none is certified, or the verification fails; the
        message names what failed and by how much. No unverified gains come out.

    Examples
    --------
    >>> res = tune(road_class="C", speed=20.0, n_search=64)
    >>> bool(res.spectral["wk_rms_body_acc"] < 1.0), res.loop.margin <= -0.5
    (True, True)
    """
    t0 = time.perf_counter()
    nominal = lin_kanellakopoulos() if nominal_params is None else nominal_params
    truth = nominal if params is None else params
    if not isinstance(nominal, QuarterCarParams):
        raise ParameterTypeError(f"nominal_params must be a QuarterCarParams; received "
                                 f"{type(nominal).__name__}.")
    box = loop_family(truth, uncertainty)          # validates both
    uncertainty = box.uncertainty
    u_max = check_positive("tune u_max", u_max, unit="N")
    alpha = check_nonnegative("tune alpha", alpha, unit="1/s")
    lim = {"alpha": alpha,
           "rms_travel_max": check_positive("tune rms_travel_max", rms_travel_max, unit="m"),
           "rms_tyre_load_max": check_positive("tune rms_tyre_load_max", rms_tyre_load_max),
           "rms_force_max": check_positive("tune rms_force_max", u_max / 3.0
                                           if rms_force_max is None else rms_force_max,
                                           unit="N")}
    ranges = np.log([_pair("S_range", S_range, "1/s"), _pair("K_range", K_range, "1/s"),
                     _pair("L_range", L_range, "1/s")])
    phi = check_positive("tune phi", phi, unit="m/s")
    shares = [float(s) for s in kst_shares]
    if not shares or any(not (0.0 <= s < 1.0) for s in shares):
        raise ParameterError(f"kst_shares must be values in [0, 1); received {kst_shares!r}.")
    if not isinstance(n_search, int) or n_search < 8:
        raise ParameterError(f"n_search must be an integer >= 8; received {n_search!r}.")
    verify_T = check_positive("tune verify_T", verify_T, unit="s")
    if verify_T < 30.0:
        raise ParameterError(f"verify_T must be >= 30 s so that a slowly growing mode shows; "
                             f"received {verify_T}. Pass verify_T=30.0 or more.")
    if verify_roads is None:
        verify_roads = [roads_mod.iso8608(road_class, speed, duration=verify_T, seed=iso_seed),
                        roads_mod.two_bump(duration=verify_T), roads_mod.step(),
                        roads_mod.sine(duration=verify_T)]
    verify_roads = list(verify_roads)
    judge = _Judge(truth, nominal, uncertainty, road_class, speed)

    # 1. a seeded Latin hypercube in log-gain space
    x = qmc.scale(qmc.LatinHypercube(d=3, seed=seed).random(n_search), ranges[:, 0],
                  ranges[:, 1])
    arr = judge(np.exp(x))
    feas = _violations(arr, lim).sum(axis=1) == 0
    if not np.any(feas):
        raise TuningInfeasible(_no_feasible(arr, _violations(arr, lim), lim))
    order = np.flatnonzero(feas)[np.argsort(arr[feas, _COL["wk_rms_body_acc"]])]

    # 2. Nelder-Mead from the best three on a penalised objective (log gains, clipped)
    def objective(z: np.ndarray) -> float:
        if np.any(z < ranges[:, 0]) or np.any(z > ranges[:, 1]):
            return math.inf
        row = judge(np.exp(z)[None])
        pen = float(_violations(row, lim).sum())
        return float(row[0, _COL["wk_rms_body_acc"]]) * (1.0 + 100.0 * pen)

    refined = [np.exp(minimize(objective, np.log(arr[i, :3]), method="Nelder-Mead",
                               options={"maxfev": 80, "xatol": 1e-3, "fatol": 1e-5}).x)
               for i in order[:3]]
    cand = judge(np.vstack(refined + [arr[order[:6], :3]]), n_points=None)
    cand = cand[_violations(cand, lim).sum(axis=1) == 0]
    cand = cand[np.argsort(cand[:, _COL["wk_rms_body_acc"]])]
    _, first = np.unique(np.round(cand[:, :3], 9), axis=0, return_index=True)
    cand = cand[np.sort(first)][:8]
    search = pd.DataFrame(np.vstack([arr, cand]), columns=_COLUMNS)
    search["feasible"] = np.concatenate([feas, np.ones(len(cand), dtype=bool)])
    search["refined"] = np.arange(len(search)) >= len(arr)
    finals = pd.DataFrame(cand, columns=_COLUMNS)

    # 3. certificate (LMI) and nonlinear verification, best first
    failures = []
    for _, row in finals.iterrows():
        S, K_eff, L = (float(row[k]) for k in ("S", "K_eff", "L"))
        designs = [SMCDesign(LinearSurface(S), K=(1.0 - s) * K_eff, kst=s * K_eff * phi, phi=phi,
                          gain=LinearGain(L), u_max=u_max) for s in shares]
        lc = loop_stability(designs[0], truth, uncertainty=uncertainty, alpha=alpha,
                            bisect=False)
        if not lc.holds:
            failures.append(f"S={S:.3g}, K_eff={K_eff:.3g}, L={L:.3g}: " + "; ".join(
                lc.violations))
            continue
        table = verify(designs, truth, roads=verify_roads, T=verify_T, u_max=u_max,
                       uncertainty=uncertainty, nominal=nominal)
        passed = table.groupby("design")["ok"].all()
        if not passed.any():
            bad = table[~table["ok"]].sort_values("peak_u", ascending=False).iloc[0]
            failures.append(f"S={S:.3g}, K_eff={K_eff:.3g}, L={L:.3g}: {bad['why']} on "
                            f"{bad['road']} (belief ms = {bad['nominal_ms']:.4g} kg, ct = "
                            f"{bad['ct']:.4g} N s/m)")
            continue
        nom_rows = table[np.isclose(table["nominal_ms"], nominal.ms)
                         & np.isclose(table["ct"], truth.ct) & (table["road"]
                                                                == verify_roads[0].label)]
        wk = nom_rows.groupby("design")["wk_rms_body_acc"].mean()
        best = int(wk[passed[passed].index].idxmin())
        design = designs[best]
        spectral = iso8608_rms(linear_loop(design, truth, nominal=nominal), road_class, speed,
                               static_load=judge.static)
        settings = _jsonable({"road_class": road_class, "speed_m_per_s": speed,
                              "u_max_N": u_max, "alpha_1_per_s": alpha, **{
                                  k: v for k, v in lim.items() if k != "alpha"},
                              "S_range": S_range, "K_range": K_range, "L_range": L_range,
                              "phi": phi, "kst_shares": shares, "n_search": n_search,
                              "seed": seed, "verify_T_s": verify_T,
                              "verify_roads": [r.label for r in verify_roads],
                              "uncertainty": {k: list(v) for k, v in
                                              uncertainty.ranges(truth).items()},
                              "travel_sector_m": uncertainty.travel})
        return ComfortTuning(design, lc, spectral, table[table["design"] == best].drop(
            columns="design").reset_index(drop=True), search, nominal, settings,
            time.perf_counter() - t0)
    raise TuningInfeasible(
        "no candidate passed the whole-loop certificate and the nonlinear verification ("
        + " | ".join(failures) + "). Raise u_max, lower alpha, narrow the uncertainty or "
        "widen the RMS limits; no gains were returned.")


def _no_feasible(arr: np.ndarray, viol: np.ndarray, lim: dict[str, float]) -> str:
    text = {"margin": f"robust margin Re <= -{1.2 * lim['alpha']:g} 1/s at every corner",
            "rms_susp_travel": f"RMS travel <= {lim['rms_travel_max']:g} m",
            "rms_tyre_load_ratio": f"RMS tyre load <= {lim['rms_tyre_load_max']:.3g} of static",
            "rms_u": f"RMS force <= {lim['rms_force_max']:g} N"}
    parts = [f"{text[col]} fails for {100 * float(np.mean(viol[:, j] > 0)):.0f} % of "
             f"candidates (best {float(np.min(arr[:, _COL[col]])):.3g})"
             for j, (col, _) in enumerate(_LIMITS)]
    return ("no searched gains meet the limits: " + "; ".join(parts)
            + ". Relax the limit that fails for all, widen the gain ranges or lower alpha; "
            "no gains were returned.")


def verify(designs: SMCDesign | Sequence[SMCDesign], params: QuarterCarParams | None = None, *,
           roads: Sequence[Road] | None = None, T: float = 30.0, u_max: float | None = None,
           uncertainty: Uncertainty | None = None, nominal: QuarterCarParams | None = None,
           window: float = 5.0, max_growth: float = 1.5) -> pd.DataFrame:
    """Verify designs on the nonlinear loop: bounded, inside ``u_max``, no growth, for ``T`` s.

    Runs the batch engine (the same equations as the python-control blocks) for every
    design x road x belief of ``ms`` at the ends and middle of the box x tyre damping
    ``0`` and ``ct``, with the force *not* clipped, so that a demand over ``u_max``
    shows. ``growth`` is the standard deviation of ``u`` in the last ``window`` s over
    its largest value in the windows before (from the second on): a decaying response
    gives less than 1, a stationary one about 1, a growing mode more.

    Parameters
    ----------
    designs : SMCDesign or sequence of SMCDesign
        The designs.
    params : QuarterCarParams, optional
        Plant truth (default: Lin & Kanellakopoulos).
    roads : sequence of Road, optional
        Default: ISO 8608 C at 20 m/s, two bumps, the 5 cm step.
    T : float
        Horizon, s (>= 30 is what :func:`tune` uses).
    u_max : float, optional
        Force limit, N (default: each design's ``u_max``).
    uncertainty : Uncertainty, optional
        Its ``nominal_ms`` range gives the beliefs (default ``Uncertainty()``).
    nominal : QuarterCarParams, optional
        The controller's belief at the middle of the range (default: the truth).
    window : float
        Window of the growth measure, s.
    max_growth : float
        Largest accepted growth.

    Returns
    -------
    pandas.DataFrame
        Columns ``design`` (index into ``designs``), ``road``, ``nominal_ms`` (kg),
        ``ct`` (N s/m), ``peak_u`` (N), ``rms_u`` (N), ``wk_rms_body_acc`` (m/s^2),
        ``peak_susp_travel`` (m), ``growth``, ``status``, ``ok``, ``why``.

    Examples
    --------
    >>> tab = verify(default_design(), roads=[roads_mod.two_bump()], T=30.0)
    >>> bool(tab["ok"].all()), len(tab)
    (True, 6)
    """
    from .batch import design_table, simulate_batch

    designs = [designs] if isinstance(designs, SMCDesign) else list(designs)
    params = lin_kanellakopoulos() if params is None else params
    nominal = params if nominal is None else nominal
    uncertainty = Uncertainty() if uncertainty is None else uncertainty
    if roads is None:
        roads = [roads_mod.iso8608("C", 20.0, duration=T), roads_mod.two_bump(duration=T),
                 roads_mod.step()]
    roads = list(roads)
    lo, hi = uncertainty.nominal_ms
    beliefs = sorted({lo, 1.0, hi})
    cts = sorted({0.0, params.ct})
    rows, ds, ps, noms, rids = [], [], [], [], []
    for i, d in enumerate(designs):
        for r in range(len(roads)):
            for b in beliefs:
                for c in cts:
                    rows.append((i, roads[r].label, b * nominal.ms, c))
                    ds.append(d.replace(u_max=math.inf))
                    ps.append(params.replace(ct=c))
                    noms.append(nominal.replace(ms=b * nominal.ms))
                    rids.append(r)
    tab = design_table(ds, params=ps, nominal=noms, road=rids)
    res = simulate_batch(tab, roads, T=T, keep=["u"])
    u = res.signals["u"]
    dt = res.time[1] - res.time[0]
    w = int(round(window / dt))
    nwin = u.shape[1] // w
    stds = np.stack([np.std(u[:, k * w:(k + 1) * w], axis=1) for k in range(nwin)], axis=1)
    earlier = np.max(stds[:, 1:-1], axis=1) if nwin > 2 else stds[:, 0]
    growth = np.where(stds[:, -1] < 1.0, 0.0, stds[:, -1] / np.maximum(earlier, 1e-12))
    out = pd.DataFrame(rows, columns=["design", "road", "nominal_ms", "ct"])
    m = res.metrics
    for k in ("peak_u", "rms_u", "wk_rms_body_acc", "peak_susp_travel"):
        out[k] = m[k].to_numpy()
    out["growth"] = growth
    out["status"] = m["status"].to_numpy()
    limits = np.array([designs[i].u_max if u_max is None else u_max for i in out["design"]])
    why = []
    for st, pk, g, lim in zip(out["status"], out["peak_u"], out["growth"], limits,
                              strict=True):
        if st != "ok":
            why.append(st)
        elif pk > lim:
            why.append(f"peak force {pk:.0f} N > u_max {lim:.0f} N")
        elif g > max_growth:
            why.append(f"force grows x{g:.2f} per {window:g} s window")
        else:
            why.append("")
    out["why"] = why
    out["ok"] = out["why"] == ""
    return out


def iso_comparison(designs: Mapping[str, SMCDesign | None],
                   params: QuarterCarParams | None = None, *, road_class: str = "C",
                   speed: float = 20.0, T: float = 60.0, seed: int = 0) -> pd.DataFrame:
    """Comfort on an ISO 8608 road from the spectrum (linear) and from the batch engine.

    A table over :func:`~suspension_ctrl.frequency.spectral_vs_time` for named designs.

    Parameters
    ----------
    designs : mapping of str to SMCDesign or None
        Named SMC + DOB designs; None is the passive car.
    params : QuarterCarParams, optional
        Plant truth, also the controllers' belief (default: Lin & Kanellakopoulos).
    road_class : str
        ISO 8608 class.
    speed : float
        Speed, m/s.
    T : float
        Horizon of the nonlinear runs, s.
    seed : int
        Seed of the ISO road of the nonlinear runs.

    Returns
    -------
    pandas.DataFrame
        One row per design: spectral ``wk_rms_body_acc`` (m/s^2), ``rms_susp_travel``
        (m), ``rms_tyre_load_ratio`` (1), ``rms_u`` (N) of the linear loop; the batch
        engine's ``wk_rms_body_acc_batch``, ``rms_tyre_load_ratio_batch``, ``rms_u_batch``
        of the nonlinear loop over ``T``; and ``wk_ratio`` (batch / spectral).

    Examples
    --------
    >>> tab = iso_comparison({"passive": None}, T=60.0)
    >>> bool(abs(tab.loc["passive", "wk_ratio"] - 1) < 0.05)
    True
    """
    from .frequency import spectral_vs_time

    rows = {}
    for name, d in designs.items():
        loop = ("passive", {}) if d is None else ("smc-dob", d.values())
        r = spectral_vs_time(loop, [road_class], speed=speed, T=T, seed=seed,
                             params=params).iloc[0]
        rows[name] = {"wk_rms_body_acc": r["wk_rms_body_acc_spectral"],
                      "rms_susp_travel": r["rms_susp_travel_spectral"],
                      "rms_tyre_load_ratio": r["rms_tyre_load_ratio_spectral"],
                      "rms_u": r["rms_u_spectral"],
                      "wk_rms_body_acc_batch": r["wk_rms_body_acc_batch"],
                      "rms_tyre_load_ratio_batch": r["rms_tyre_load_ratio_batch"],
                      "rms_u_batch": r["rms_u_batch"],
                      "wk_ratio": r["wk_rms_body_acc_ratio"]}
    return pd.DataFrame(rows).T
