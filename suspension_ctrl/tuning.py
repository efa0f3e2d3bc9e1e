"""The comfort tuner: gains an engineer would use (ISO 8608 road, whole loop certified).

:func:`tune` chooses the SMC + DOB gains for the smallest ISO 2631 Wk-weighted RMS body
acceleration on a declared ISO 8608 road, under limits on RMS travel, RMS dynamic tyre
load, RMS force, bandwidth, whole-loop robust stability and the peak force of the
nonlinear loop. What is exact and what is a search is said in its docstring.
:func:`verify` runs the nonlinear check, :func:`iso_comparison` compares designs.

The paper's objective (the smallest Lyapunov bound (37)) is kept as theory in
:mod:`suspension_ctrl.bound37` (:func:`~suspension_ctrl.bound37.tune_bound37`): its
optimum destabilises the wheel hop.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, cast

import numpy as np
import pandas as pd
from scipy.optimize import minimize
from scipy.stats import qmc

from . import _progress
from . import roads as roads_mod
from ._validation import (
    ParameterError,
    ParameterTypeError,
    SuspensionCtrlError,
    check_nonnegative,
    check_positive,
)
from .certificates import DEFAULT_ALPHA, LoopCertificate, loop_stability
from .design import DEFAULT_VALUES, SMCDesign
from .frequency import band_rms, iso8608_rms, road_velocity_psd
from .hardware import Hardware
from .linear import LOOP_OUTPUTS, Uncertainty, linear_loop, loop_family, passive_linear_loop
from .params import QuarterCarParams, lin_kanellakopoulos
from .roads import ISO8608_BAND, Road
from .surfaces import LinearGain

__all__ = [
    "TuningInfeasible",
    "COMFORT_LIMITS",
    "ComfortTuning",
    "ON_INFEASIBLE",
    "search_ranges",
    "tune",
    "iso_comparison",
    "verify",
]


class TuningInfeasible(SuspensionCtrlError, ValueError):  # noqa: N818  (name from the spec)
    """The tuning problem has no solution under the given limits (the message says which).

    Attributes
    ----------
    summary : str
        The conflict in a few words, for tables (the message in full otherwise).
    """

    def __init__(self, message: str, *, summary: str | None = None) -> None:
        super().__init__(message)
        self.summary = message if summary is None else summary


# ---- comfort tuning on an ISO 8608 road --------------------------------------------------
#: The comfort tuning's default limits, declared once (the CLI and the comparison read them):
#: RMS travel (m), RMS dynamic tyre load over the static load (1; the 3-sigma rule against
#: lift-off) and the required decay rate of every mode of the whole loop (1/s).
COMFORT_LIMITS: dict[str, float] = {
    "rms_travel_max": 0.025,
    "rms_tyre_load_max": 1.0 / 3.0,
    "alpha": DEFAULT_ALPHA,
}

#: Outputs of the linear loop that the comfort tuning reads, in this order.
_ROWS = [LOOP_OUTPUTS.index(k) for k in ("body_acc", "susp_travel", "tyre_force", "u", "sigma")]
_WEIGHTED = np.array([True, False, False, False, False])
_SPECTRAL_COLUMNS = ["wk_rms_body_acc", "rms_susp_travel", "rms_tyre_force", "rms_u", "rms_sigma"]


@dataclass
class ComfortTuning:
    """The result of :func:`tune`.

    Attributes
    ----------
    design : SMCDesign
        The tuned design (linear surface and observer gain, ``u_max`` set).
    loop : LoopCertificate
        Whole-loop robust stability over the declared uncertainty (it holds); with
        ``hardware`` the loop with it (with a sample time in discrete time: ``loop.ts``).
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
    belief : QuarterCarParams
        The controller's belief.
    settings : dict
        The limits of the call (SI units), as requested.
    wall_time : float
        Duration of the call, s.
    relaxed_limits : dict
        The limits ``on_infeasible="relax"`` raised, name to the value the design was
        tuned and verified under (``rms_travel_max`` in m, ``rms_tyre_load_max`` of the
        static load, ``rms_force_max`` in N); empty when every requested limit is met.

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
    belief: QuarterCarParams
    settings: dict[str, Any]
    wall_time: float
    relaxed_limits: dict[str, float] = field(default_factory=dict)

    def closed_loop(self, params: QuarterCarParams | None = None, **kwargs: Any) -> Any:
        """The tuned nonlinear loop on plant ``params`` (default: the belief), python-control."""
        params = self.belief if params is None else params
        return self.design.closed_loop(params, belief=self.belief, **kwargs)

    def linear_loop(self, params: QuarterCarParams | None = None, **kwargs: Any) -> Any:
        """The tuned loop linearised in the boundary layer (see :mod:`suspension_ctrl.linear`)."""
        params = self.belief if params is None else params
        return linear_loop(self.design, params, belief=self.belief, **kwargs)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready summary (SI units; infinities written as null)."""
        out: dict[str, Any] = _jsonable(
            {
                "design": self.design.as_dict(),
                "units": {
                    "S": "1/s",
                    "K": "1/s",
                    "L": "1/s",
                    "kst": "m/s^2",
                    "phi": "m/s",
                    "u_max": "N (null: no limit)",
                },
                "whole_loop": self.loop.as_dict(),
                "spectral_iso8608": {k: float(v) for k, v in self.spectral.items()},
                "verification": self.verification.to_dict(orient="records"),
                "settings": self.settings,
                "relaxed_limits": self.relaxed_limits,
                "wall_time_s": self.wall_time,
            }
        )
        return out

    def to_json(self, path: Any) -> None:
        """Write :meth:`as_dict` to ``path`` as standard JSON (no NaN or Infinity)."""
        with open(path, "w") as fh:
            json.dump(self.as_dict(), fh, indent=2, allow_nan=False)


def _truth_and_belief(
    params: Any, belief: Any, who: str
) -> tuple[QuarterCarParams, QuarterCarParams]:
    """``(truth, belief)``: each defaults to the other, both to Lin & Kanellakopoulos."""
    truth = (lin_kanellakopoulos() if belief is None else belief) if params is None else params
    belief = truth if belief is None else belief
    for name, value in (("params", truth), ("belief", belief)):
        if not isinstance(value, QuarterCarParams):
            raise ParameterTypeError(
                f"{who} {name} must be a QuarterCarParams; received "
                f"{type(value).__name__}. Build one with "
                "QuarterCarParams(...) or suspension_ctrl.preset(name)."
            )
    return truth, belief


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
        raise ParameterTypeError(
            f"{name} must be a pair (low, high) in {unit}; received {value!r}."
        ) from None
    lo, hi = (
        check_positive(f"{name}[0]", lo, unit=unit),
        check_positive(f"{name}[1]", hi, unit=unit),
    )
    if hi < lo:
        raise ParameterError(f"{name} must be (low, high) with low <= high; received ({lo}, {hi}).")
    return lo, hi


_COLUMNS = ["S", "K_eff", "L", "margin", *_SPECTRAL_COLUMNS, "rms_tyre_load_ratio"]
_COL = {k: i for i, k in enumerate(_COLUMNS)}


class _Judge:
    """Spectral RMS at the nominal corner and frozen margins over the box, for many gains.

    Rows are ``(S, K_eff, L)``; the loop judged is that of the design :func:`tune`
    builds from them, the surface ``family(S)`` with its own slope at zero and weights
    ``(m3, c4)`` (:func:`~suspension_ctrl.linear.design_weights`), so a travel surface is
    judged on its own equivalent linear loop. Returns arrays with the columns
    :data:`_COLUMNS` (the inner loop of the search stays in numpy).
    """

    def __init__(
        self,
        params: QuarterCarParams,
        nominal: QuarterCarParams,
        uncertainty: Uncertainty,
        road_class: str,
        speed: float,
        family: Any = None,
    ) -> None:
        self.box = loop_family(params, uncertainty)
        self.nom = loop_family(params, nominal_only=True)
        self.ms_nom = np.array([nominal.ms])
        self.psd = road_velocity_psd(road_class, speed)
        self.band = (ISO8608_BAND[0] * speed, ISO8608_BAND[1] * speed)
        self.static = (params.ms + params.mu) * params.g
        self.family = family

    def linear_rows(self, g: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """The gains ``(s'(0), K_eff, L)`` and weights ``(m3, c4)`` (None: all the
        paper's zeros) of the loops of the designs the rows ``(S, K_eff, L)`` give."""
        if self.family is None:
            return g, None
        surfs = [self.family(float(S)) for S in g[:, 0]]
        lin = g.copy()
        lin[:, 0] = [sf.slope_at_zero for sf in surfs]
        w = np.array([[sf.m3, sf.c4] for sf in surfs], dtype=float).reshape(-1, 2)
        return lin, (w if np.any(w) else None)

    def __call__(self, g: np.ndarray, n_points: int | None = 601) -> np.ndarray:
        g = np.atleast_2d(g)
        lin, w = self.linear_rows(g)
        margin = np.max(np.linalg.eigvals(self.box.closed(lin, weights=w)[0]).real, axis=(-1, -2))
        rms = np.full((g.shape[0], len(_ROWS)), np.inf)
        A, B, C, D = (x[:, 0] for x in self.nom.closed(lin, ms_nom=self.ms_nom, weights=w))
        # the nominal corner is judged only where it is stable (else its RMS is inf)
        ok = (margin < 0) & (np.max(np.linalg.eigvals(A).real, axis=-1) < 0)
        if np.any(ok):
            rms[ok] = band_rms(
                A[ok],
                B[ok],
                C[ok][:, _ROWS],
                D[ok][:, _ROWS],
                self.psd,
                *self.band,
                weighted=_WEIGHTED,
                n_points=n_points,
            )
        return np.column_stack([g, margin, rms, rms[:, 2] / self.static])


def _surface_family(surface: Any) -> Any:
    """``S -> Surface`` for :func:`tune`'s ``surface`` (a family name or a callable)."""
    from . import surfaces as surfaces_mod

    # every family of the one map whose only parameter is the slope S (linear, travel,
    # travel-rate, ...), and the paper's nonlinear shapes with slope S at zero: tanh
    # falling to S/4 far out (the paper's 16 and 4 1/s), cubic with its default S3
    names: dict[str, Any] = {
        f: surfaces_mod.SURFACE_FAMILIES[f]
        for f, ps in surfaces_mod.family_params().items()
        if ps == ("S",)
    }
    names["tanh"] = lambda S: surfaces_mod.TanhSurface(S=S / 4.0, S0=S)
    names["cubic"] = lambda S: surfaces_mod.CubicSurface(S=S)
    if isinstance(surface, str):
        if surface not in names:
            raise ParameterError(
                f"tune surface must be one of {list(names)} or a callable S -> Surface; "
                f"received {surface!r}."
            )
        return names[surface]
    if callable(surface):
        return surface
    raise ParameterTypeError(
        f"tune surface must be a family name or a callable S -> Surface; received {surface!r}."
    )


#: What :func:`tune` may do when no searched gains meet every limit: ``"raise"``
#: :class:`TuningInfeasible` naming the conflict, or ``"relax"`` the RMS limits as little
#: as needed and return the best design under them (``ComfortTuning.relaxed_limits``).
ON_INFEASIBLE = ("raise", "relax")

#: The search asks this multiple of ``alpha`` of the frozen corners, in turn: right at
#: ``alpha`` a common quadratic Lyapunov function (what the certificate needs) seldom exists
#: (the comfort optimum of a smooth road sits on that edge), so when none of a round's best
#: candidates is certified, the next round asks more margin of the frozen corners.
_NEED_STEPS = (1.2, 1.5, 2.0, 3.0)

#: Candidates certified per round, and designs verified per round (the costly step).
_N_CERTIFY, _N_VERIFY = 12, 4

#: Extra room on the relaxed limits, tried in turn (1.02: 2 % above the least relaxation,
#: so that the comfort search has room and the certificate a choice of candidates).
_RELAX_ROOM = (1.02, 1.10, 1.25)

_LIMITS = [
    ("margin", "alpha"),
    ("rms_susp_travel", "rms_travel_max"),
    ("rms_tyre_load_ratio", "rms_tyre_load_max"),
    ("rms_u", "rms_force_max"),
]
#: The RMS limits (the ones ``on_infeasible="relax"`` may relax; stability is never relaxed).
_RMS_LIMITS = _LIMITS[1:]
_NAMES = {
    "rms_travel_max": "RMS travel",
    "rms_tyre_load_max": "RMS tyre load",
    "rms_force_max": "RMS force",
}


def _fmt(key: str, value: float) -> str:
    """A limit's value with its unit, for messages."""
    return {
        "rms_travel_max": f"{value:.3g} m",
        "rms_tyre_load_max": f"{value:.3g} of static",
        "rms_force_max": f"{value:.4g} N",
    }[key]


def _violations(arr: np.ndarray, lim: dict[str, float]) -> np.ndarray:
    """Each limit's excess as a fraction of the limit (0 where met), columns of _LIMITS.

    The margin column asks ``lim["need"] * alpha`` (default 1.2 alpha) of the frozen
    corners (see :data:`_NEED_STEPS`).
    """
    need = lim.get("need", _NEED_STEPS[0]) * lim["alpha"]
    v = [np.maximum(0.0, (arr[:, _COL["margin"]] + need) / max(need, 0.1))]
    for col, key in _RMS_LIMITS:
        v.append(np.maximum(0.0, arr[:, _COL[col]] / lim[key] - 1.0))
    out = np.column_stack(v)
    return np.where(np.isfinite(out), out, np.inf)


def search_ranges(
    road_class: str = "C",
    speed: float = 20.0,
    *,
    alpha: float = DEFAULT_ALPHA,
    rms_travel_max: float = COMFORT_LIMITS["rms_travel_max"],
) -> dict[str, tuple[float, float]]:
    """The gain ranges :func:`tune` searches by default, scaled to the road and the speed.

    The ISO 8608 band ``n`` in ``[0.011, 2.83]`` cycles/m reaches the car at
    ``w = 2 pi n v`` (rad/s). A loop pole far below the band's lowest frequency or above
    its highest no longer shapes the response on that road; the RMS travel limit sets a
    second scale, ``w_travel = G_zdot / (2 pi rms_travel_max^2)`` (rad/s, ``G_zdot`` the
    road velocity PSD per Hz of :func:`~suspension_ctrl.frequency.road_velocity_psd`):
    a car that ignores the road above ``w_travel`` has exactly ``rms_travel_max`` of RMS
    travel, so the loop must follow the road up to about there. Each of ``S``,
    ``K_eff`` and ``L`` is searched from ``max(alpha, min(w_lo, w_travel) / 2)`` (a
    body pole slower than ``alpha`` fails the decay rate) to ``max(w_hi, 4 w_travel)``.

    Parameters
    ----------
    road_class : str
        ISO 8608 class "A" .. "H".
    speed : float
        Speed, m/s.
    alpha : float
        Required decay rate, 1/s.
    rms_travel_max : float
        RMS travel limit, m.

    Returns
    -------
    dict
        ``S_range``, ``K_range``, ``L_range``: (low, high) in 1/s.

    Examples
    --------
    >>> r = search_ranges("C", 20.0)
    >>> [round(v, 3) for v in r["S_range"]]
    [0.5, 355.628]
    """
    psd = road_velocity_psd(road_class, speed)  # validates both
    alpha = check_nonnegative("search_ranges alpha", alpha, unit="1/s")
    travel = check_positive("search_ranges rms_travel_max", rms_travel_max, unit="m")
    w_lo, w_hi = (2.0 * math.pi * n * speed for n in ISO8608_BAND)
    # RMS of the road displacement above f0 is sqrt(G_zdot / (4 pi^2 f0)): = travel at f0
    w_travel = 2.0 * math.pi * psd / (4.0 * math.pi**2 * travel**2)
    lo = max(alpha, 0.5 * min(w_lo, w_travel))
    hi = max(w_hi, 4.0 * w_travel, 2.0 * lo)
    return {"S_range": (lo, hi), "K_range": (lo, hi), "L_range": (lo, hi)}


class _Recorder:
    """The judge, keeping every row it judged (the conflict analysis reads them all).

    With ``fold = 3``, ``(S, K_eff, L)`` is judged sorted: for a surface ``sigma = (s +
    S) d`` on one coordinate ``d = x1 + m3 x3`` (``c4 = m3``: the paper's on ``x1``, the
    travel-rate ones on the travel) the linear loop, so every spectral RMS and the
    certificate, is the same for every order of the three (``d`` obeys ``(s + S)(s +
    K_eff)(s + L) d = s e``; tested), so the search covers a sixth of the space, six
    times as densely. With ``fold = 2`` (any other surface, e.g. ``travel``: ``S (x1 -
    x3) + x2`` is no such ``(s + S) d``) only ``K_eff, L`` are sorted: the law reads
    them through ``K_eff + L`` and ``K_eff L`` alone, whatever the surface (``sigma' =
    -(K_eff + L) sigma - dhat + e``, ``dhat' = K_eff L sigma``; tested). The columns
    then hold the sorted gains.
    """

    def __init__(self, judge: _Judge, fold: int) -> None:
        self.judge, self.fold = judge, fold
        self.rows: list[np.ndarray] = []

    def __call__(self, g: np.ndarray, n_points: int | None = 601) -> np.ndarray:
        g = np.array(g, dtype=float, ndmin=2)
        if self.fold:
            g[:, 3 - self.fold : 3] = np.sort(g[:, 3 - self.fold : 3], axis=1)
        out = self.judge(g, n_points=n_points)
        self.rows.append(out)
        return out

    def all(self) -> np.ndarray:
        return np.vstack(self.rows)


def _lhs(n: int, box: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    # qmc.scale needs low < high: a range given as one value (low == high) gets a sliver
    hi = np.maximum(box[:, 1], box[:, 0] + 1e-12)
    unit = qmc.LatinHypercube(d=3, seed=rng).random(n)
    return np.asarray(np.exp(qmc.scale(unit, box[:, 0], hi)), dtype=float)


def _nelder_mead(
    judge: Any, box: np.ndarray, fun: Any, starts: np.ndarray, maxfev: int = 80
) -> list[np.ndarray]:
    """Nelder-Mead in log-gain space from each start (gains), on ``fun(row)``."""

    def f(z: np.ndarray) -> float:
        if np.any(z < box[:, 0]) or np.any(z > box[:, 1]):
            return math.inf
        return float(fun(judge(np.exp(z)[None])[0]))

    return [
        np.exp(
            minimize(
                f,
                np.log(s),
                method="Nelder-Mead",
                options={"maxfev": maxfev, "xatol": 1e-3, "fatol": 1e-5},
            ).x
        )
        for s in np.atleast_2d(starts)
    ]


def _explore(
    judge: Any, box: np.ndarray, lim: dict[str, float], n: int, rng: np.random.Generator
) -> np.ndarray:
    """A Latin hypercube over ``box``, then a second one zoomed on its best points.

    "Best": fewest violations first, then lowest Wk RMS. The zoom box spans those points
    widened by a factor 2 each side, so a small feasible pocket (rough roads) that the
    first pass only grazes gets ``n`` points of its own.
    """
    arr = judge(_lhs(n, box, rng))
    viol = _violations(arr, lim).sum(axis=1)
    top = np.log(arr[np.lexsort((arr[:, _COL["wk_rms_body_acc"]], viol))[: max(8, n // 16)], :3])
    zoom = np.column_stack(
        [
            np.maximum(top.min(axis=0) - math.log(2.0), box[:, 0]),
            np.minimum(top.max(axis=0) + math.log(2.0), box[:, 1]),
        ]
    )
    return np.vstack([arr, judge(_lhs(n, zoom, rng))])


def _comfort_objective(lim: dict[str, float]) -> Any:
    def fun(row: np.ndarray) -> float:
        pen = float(_violations(row[None], lim).sum())
        return float(row[_COL["wk_rms_body_acc"]]) * (1.0 + 100.0 * pen)

    return fun


@dataclass
class _Conflict:
    """What the conflict analysis found (see :func:`_analyse_conflict`)."""

    message: str
    summary: str
    # the RMS limits that must be raised, to their values at the least-relaxation gains
    relaxed: dict[str, float] = field(default_factory=dict)


def _analyse_conflict(
    judge: _Recorder, box: np.ndarray, lim: dict[str, float], passive: pd.Series, where: str
) -> _Conflict:
    """Which limits conflict and by how much, from every judged row plus targeted searches.

    For each RMS limit: its best value with every other limit met (the conflict), its best
    value with only the stability margin met, and the passive car's own value. The least
    relaxation is at the stable row with the smallest largest relative excess (minimax);
    the limits it exceeds are raised to its values.
    """
    need = lim.get("need", _NEED_STEPS[0]) * lim["alpha"]
    stab_txt = (
        f"every frozen corner at Re <= -{need:g} 1/s (the search's "
        f"{lim.get('need', _NEED_STEPS[0]):g} x alpha = {lim['alpha']:g} 1/s)"
    )
    rows = judge.all()
    viol = _violations(rows, lim)
    stable = viol[:, 0] == 0
    if not stable.any():
        best = float(np.min(rows[:, _COL["margin"]]))
        return _Conflict(
            f"{where}: no searched gains bring {stab_txt}; the best found is Re = {best:+.3g} "
            f"1/s. Lower alpha, narrow the uncertainty or widen the gain ranges; stability "
            "is not relaxed (also not by on_infeasible='relax'); no gains were returned.",
            f"stability: best frozen margin Re = {best:+.3g} 1/s vs -{need:g} 1/s needed",
        )

    def worst_rms(row: np.ndarray) -> float:
        v = _violations(row[None], lim)[0]
        return math.inf if v[0] > 0 else float(np.max(v[1:]))

    def starts(score: np.ndarray, k: int = 3) -> np.ndarray:
        return rows[np.argsort(score)[:k], :3]

    # the least relaxation (minimax of the RMS excesses, stability kept)
    _nelder_mead(
        judge, box, worst_rms, starts(np.where(stable, viol[:, 1:].max(axis=1), np.inf)), maxfev=120
    )
    # each limit's best with every other limit met (penalised searches)
    for j, (col, key) in enumerate(_RMS_LIMITS, start=1):
        others = [i for i in range(len(_LIMITS)) if i != j]

        def fun(
            row: np.ndarray, j: int = j, col: str = col, key: str = key, others: list[int] = others
        ) -> float:
            v = _violations(row[None], lim)[0]
            return float(row[_COL[col]]) / lim[key] * (1.0 + 100.0 * float(v[others].sum()))

        _nelder_mead(
            judge,
            box,
            fun,
            starts(viol[:, others].sum(axis=1) + rows[:, _COL[col]] / lim[key] * 1e-3, 2),
        )
    rows = judge.all()
    viol = _violations(rows, lim)
    stable = viol[:, 0] == 0
    parts, short = [], []
    for j, (col, key) in enumerate(_RMS_LIMITS, start=1):
        others = [i for i in range(len(_LIMITS)) if i != j]
        met = np.all(viol[:, others] == 0, axis=1)
        alone = float(np.min(rows[stable, _COL[col]]))
        # the passive car's own value says whether the limit is reachable at all on this
        # road (it has no force, so none for the force limit)
        own = "" if col == "rms_u" else f"; the passive car's own {_fmt(key, passive[col])}"
        own_short = "" if col == "rms_u" else f"; passive {_fmt(key, passive[col])}"
        if met.any():
            best = float(np.min(rows[met, _COL[col]]))
            if best <= lim[key]:
                continue
            plus = f"+{100 * (best / lim[key] - 1):.0f} %"
            parts.append(
                f"{_NAMES[key]} at best {_fmt(key, best)} with every other limit "
                f"met, limit {_fmt(key, lim[key])} ({plus}); at best "
                f"{_fmt(key, alone)} alone{own}"
            )
            short.append(
                f"{_NAMES[key]} >= {_fmt(key, best)} vs limit {_fmt(key, lim[key])} "
                f"({plus}{own_short})"
            )
        elif alone > lim[key]:  # unreachable even with only the stability margin asked
            plus = f"+{100 * (alone / lim[key] - 1):.0f} %"
            parts.append(
                f"{_NAMES[key]} at best {_fmt(key, alone)} even alone, limit "
                f"{_fmt(key, lim[key])} ({plus}){own}"
            )
            short.append(
                f"{_NAMES[key]} >= {_fmt(key, alone)} even alone vs limit "
                f"{_fmt(key, lim[key])} ({plus}{own_short})"
            )
    mm = np.where(stable, viol[:, 1:].max(axis=1), np.inf)
    i = int(np.argmin(mm))
    r = float(mm[i])
    relaxed = {
        key: float(rows[i, _COL[col]])
        for j, (col, key) in enumerate(_RMS_LIMITS, start=1)
        if viol[i, j] > 0
    }
    if not parts:  # only in combination: no single limit is to blame
        parts.append("each limit alone can be met, not all together")
        short.append("each limit alone can be met, not all together")
    text = ", ".join(
        f"{k} -> {_fmt(k, v)} (+{100 * (v / lim[k] - 1):.0f} %)" for k, v in relaxed.items()
    )
    return _Conflict(
        f"{where}: the limits conflict with {stab_txt}: "
        + "; ".join(parts)
        + f". Raising {text} is the least relaxation (the minimax of the relative excesses); "
        "tune(..., on_infeasible='relax') (CLI --on-infeasible relax) returns that best "
        f"compromise. ({len(rows)} gain sets judged; no gains were returned.)",
        "; ".join(short) + f"; least relaxation +{100 * r:.0f} %",
        relaxed,
    )


def _worst(failures: list[str]) -> str:
    """The failure a table shows: the last verification failure, else the last one."""
    verified = [f for f in failures if any(w in f for w in ("peak force", "grows", "diverged"))]
    pick = (verified or failures or ["S=, no candidate"])[-1]
    return pick.split(": ", 1)[-1] if pick.startswith("S=") else pick


def _relief(hardware: Hardware | None) -> float:
    """The force a hardware's actuator cannot exceed whatever the demand, N (a hydraulic
    actuator's relief valves, ``A P_relief``; inf for the others)."""
    if hardware is None or hardware.actuator.kind != "hydraulic":
        return math.inf
    v = hardware.actuator.values
    return float(v["area"] * v["p_relief"])


def _certified(
    judge: Any,
    pool: np.ndarray,
    lim: dict[str, float],
    box: np.ndarray,
    check: Any,
    pb: Any,
    u_max: float,
    hardware: bool = False,
    rng: np.random.Generator | None = None,
    n_explore: int = 64,
    relief: float = math.inf,
) -> tuple[Any, list[str]]:
    """Certify and verify the best feasible candidates, round by round.

    ``check(row) -> (result or None, failure text, kind, runs)`` certifies and verifies
    the designs of one gain set (kind: ``"certificate"``, ``"hardware"`` (the
    certificate of the loop with the hardware), ``"force"`` or ``"verification"``; runs:
    how many verifications it ran).

    A round refines the three best feasible points (Nelder-Mead), then certifies its best
    :data:`_N_CERTIFY` candidates and verifies the certified ones, best first. A round
    in which no candidate is certified asks the frozen corners for more margin next
    (:data:`_NEED_STEPS`); a peak force over ``u_max`` lowers the largest gain the next
    round may use to 0.7 of the failing candidate's, or to ``(u_max / peak)^2`` of it when
    that is less (the comfort optimum of a smooth road
    runs one gain to the top of its range, and the 5 cm step then needs too much force).
    With hardware, :data:`_N_VERIFY` candidates whose loop with the hardware is not
    certified end the round, and the next may use ``K_eff`` and ``L`` up to half the
    smallest of theirs: the search's ideal loop cannot see the actuator's lag and the
    sampling, which bound the reaching and observer rates a car can carry (more frozen
    margin of the ideal loop does not help there); ``S`` stays free. With hardware a
    peak force over ``u_max`` lowers ``K_eff`` and ``L`` the same way (the sliding
    motion's ``S`` is not what the actuator must follow fast).
    A peak force at the actuator's own limit ``relief`` (N: a hydraulic actuator's relief
    valves, ``A P_relief``) is the opposite case: the valves clipped a force the actuator
    could not follow, and slower gains only make it worse (with zero demand the hydraulic
    actuator's force loop resists the 5 cm step's stroke up to its 3465 N relief). Then the
    next round asks for a sliding motion at least twice as fast (``S`` of the failing
    candidate's, the median gain on a folded search): a faster surface lets the cylinder
    stroke with the wheel.
    When the hardware's caps (or that floor) leave no judged point feasible, the capped box
    is searched anew once (:func:`_explore`, ``n_explore`` points from ``rng``).
    Returns the first result (or None) and the failures in words.
    """
    failures: list[str] = []
    rng = np.random.default_rng(0) if rng is None else rng
    # cap: the largest gain; kcap: the largest of K_eff and L (the hardware's bound)
    i_need, cap, kcap = 0, math.inf, math.inf
    # sfloor: the slowest sliding motion the next round may use (the relief's bound); on
    # a folded search (all three gains one set) it bounds the median, the S tried first
    sfloor, fold3 = 0.0, getattr(judge, "fold", 0) == 3

    def speed(rows: np.ndarray) -> np.ndarray:
        return np.asarray(np.median(rows[:, :3], axis=1) if fold3 else rows[:, 0])

    def capped(rows: np.ndarray) -> np.ndarray:
        return np.asarray(
            (rows[:, :3].max(axis=1) <= cap)
            & (rows[:, 1:3].max(axis=1) <= kcap)
            & (speed(rows) >= sfloor)
        )

    explored: set[tuple[float, float, float]] = set()
    # rounds: with a relief-limited actuator the floor on S takes rounds of its own
    for _ in range((3 if math.isfinite(relief) else 2) * len(_NEED_STEPS)):
        need = _NEED_STEPS[i_need]
        L = {**lim, "need": need}
        rbox = box.copy()
        rbox[:, 1] = np.minimum(box[:, 1], math.log(cap))
        rbox[1:, 1] = np.minimum(rbox[1:, 1], math.log(kcap))
        rbox[:, 1] = np.maximum(rbox[:, 1], box[:, 0])
        if sfloor > 0.0:
            rows_ = slice(None) if fold3 else slice(0, 1)
            rbox[rows_, 0] = np.minimum(np.maximum(box[rows_, 0], math.log(sfloor)), rbox[rows_, 1])
        pool = judge.all()
        feas = (_violations(pool, L).sum(axis=1) == 0) & capped(pool)
        key = (cap, kcap, sfloor)
        if not np.any(feas) and (math.isfinite(kcap) or sfloor > 0) and key not in explored:
            # the hardware's caps left the first search's points behind: search the capped
            # box anew (the ideal loop's caps keep their rule: no gains left, no design)
            explored.add(key)
            _explore(judge, rbox, L, n_explore, rng)
            pool = judge.all()
            feas = (_violations(pool, L).sum(axis=1) == 0) & capped(pool)
        if not np.any(feas):
            failures.append(
                f"no searched gains <= {cap:.3g} 1/s (K_eff, L <= {kcap:.3g} 1/s) give every "
                f"frozen corner Re <= -{need * lim['alpha']:g} 1/s with the RMS limits met"
            )
            break
        order = np.flatnonzero(feas)[np.argsort(pool[feas, _COL["wk_rms_body_acc"]])]
        pb.total = (pb.total or 0) + 3
        pb.set_postfix_str(f"refine (margin {need:g} alpha, gains <= {cap:.3g} 1/s)")
        refined = []
        for s in pool[order[:3], :3]:
            refined += _nelder_mead(judge, rbox, _comfort_objective(L), s)
            pb.update()
        cand = judge(np.vstack(refined + [pool[order[:_N_CERTIFY], :3]]), n_points=None)
        cand = cand[(_violations(cand, L).sum(axis=1) == 0) & capped(cand)]
        cand = cand[np.argsort(cand[:, _COL["wk_rms_body_acc"]], kind="stable")]
        _, first = np.unique(np.round(cand[:, :3], 9), axis=0, return_index=True)
        cand = cand[np.sort(first)][:_N_CERTIFY]
        pb.total += len(cand)
        pb.set_postfix_str(f"certify and verify (margin {need:g} alpha)")
        n_verified, kinds, hw_gains = 0, set(), []
        for row in cand:
            result, why, kind, runs = check(row)
            pb.update()
            if result is not None:
                return result, failures
            failures.append(why)
            kinds.add(kind)
            if kind == "hardware":
                hw_gains.append(float(np.max(row[1:3])))
                if len(hw_gains) >= _N_VERIFY or len(hw_gains) == len(cand):
                    kcap = 0.5 * min(hw_gains)
                    break
            if kind == "force":
                # force grows less than in proportion to the gains: 0.7 at least, less when
                # the demand is far over u_max
                peak = float(why.split("peak force ")[1].split(" N")[0])
                if hardware and peak >= 0.999 * relief:
                    # the valves clipped it: a faster sliding motion, not slower gains (the
                    # caps the certificate set on slower sliding motions are lifted)
                    sfloor = 2.0 * float(speed(row[None, :])[0])
                elif hardware and sfloor > 0.0:
                    # under the relief on a sliding motion the relief made faster: the
                    # force loop is steered too weakly, the caps on K_eff, L are lifted
                    kcap = math.inf
                elif hardware:  # K_eff and L, as the hardware's own bound (above)
                    kcap = float(np.max(row[1:3])) * min(0.7, (u_max / peak) ** 2)
                else:
                    cap = float(np.max(row[:3])) * min(0.7, (u_max / peak) ** 2)
                break
            n_verified += runs
            if n_verified >= _N_VERIFY:
                break
        if kinds == {"certificate"} or not len(cand):
            if i_need + 1 < len(_NEED_STEPS):
                i_need += 1
            else:  # no margin helped: slower gains, from the first margin again
                cap, i_need = 0.7 * float(np.max(cand[0, :3])) if len(cand) else cap, 0
    return None, failures


def tune(
    road_class: str = "C",
    speed: float = 20.0,
    *,
    params: QuarterCarParams | None = None,
    belief: QuarterCarParams | None = None,
    u_max: float = 3000.0,
    uncertainty: Uncertainty | None = None,
    alpha: float = COMFORT_LIMITS["alpha"],
    rms_travel_max: float = COMFORT_LIMITS["rms_travel_max"],
    rms_tyre_load_max: float = COMFORT_LIMITS["rms_tyre_load_max"],
    rms_force_max: float | None = None,
    S_range: tuple[float, float] | None = None,
    K_range: tuple[float, float] | None = None,
    L_range: tuple[float, float] | None = None,
    phi: float = DEFAULT_VALUES["phi"],
    kst_shares: Sequence[float] = (0.0, 0.5),
    n_search: int = 256,
    seed: int = 0,
    verify_T: float = 30.0,
    verify_roads: Sequence[Road] | None = None,
    iso_seed: int = 0,
    on_infeasible: str = "raise",
    progress: bool = False,
    hardware: Hardware | None = None,
    surface: Any = "linear",
) -> ComfortTuning:
    """Tune the SMC + DOB for ride comfort on an ISO 8608 road, whole loop certified.

    Minimises the ISO 2631-1 Wk-weighted RMS body acceleration of the nominal loop on
    the ISO 8608 road ``road_class`` at ``speed``, subject to

    * whole-loop robust stability: every pole of every loop in ``uncertainty`` at
      ``Re <= -alpha``, proved by a common quadratic Lyapunov function
      (:func:`~suspension_ctrl.certificates.loop_stability`; the search asks
      ``1.2 alpha`` of the frozen corners, then more, see below; the certificate
      ``alpha`` of the box);
    * RMS suspension travel ``<= rms_travel_max``, RMS dynamic tyre load
      ``<= rms_tyre_load_max`` of the static load, RMS force ``<= rms_force_max``
      (default ``u_max / 3``: a Gaussian response then stays inside ``u_max`` 99.7 %
      of the time);
    * bandwidth limits ``S_range, K_range, L_range`` on the body poles ``S``,
      ``K_eff = K + kst/phi`` and ``L`` (1/s), by default scaled to the road and the
      speed (:func:`search_ranges`);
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
    hypercube of ``n_search`` points in log-gain space, a second one of ``n_search``
    points zoomed on the best of the first (a small feasible pocket of a rough road gets
    points of its own), then Nelder-Mead from the three best feasible points on a
    penalised objective. The best candidates are certified and verified, best first;
    when none of a round is certified, the next round asks the frozen corners for more
    margin (1.2, 1.5, 2 and 3 ``alpha``: the comfort optimum of a smooth road sits where
    the frozen poles just meet ``alpha`` and no common Lyapunov function exists), and a
    peak force over ``u_max`` in the verification lowers the largest gain the next round
    may use to 0.7 of the failing one's (with a relief-limited actuator, a hydraulic one,
    a peak at the relief instead raises a floor on ``S`` to twice the failing one's: its
    force loop resists the stroke even with zero demand, and slower gains make it worse;
    see :func:`_certified`). For the paper's surfaces (on ``x1``) the linear
    loop depends on the gains only through the set ``{S, K_eff, L}`` (the controller
    enters as ``(s + S)(s + K_eff)(s + L)``), so with equal ranges (the default) the
    search judges each set once, sorted, and the verification tries the orders
    fastest-as-``K_eff``/slowest-as-``L`` first, then the two orders one swap away. The
    same holds for every surface ``(s + S) d`` on one coordinate ``d = x1 + m3 x3``
    (``travel-rate``: ``d`` the travel); on any other (``travel``) only ``{K_eff, L}`` is
    a set (the law reads ``K_eff + L`` and ``K_eff L``) and ``S`` is searched as itself.
    The
    split of ``K_eff`` into ``K`` and the switching gain ``kst = share K_eff phi`` does
    not change the linear loop; the share in ``kst_shares`` with the lowest verified
    nonlinear Wk RMS is kept. ``phi`` is fixed and ``l3 = 0``: inside the boundary layer
    neither changes the loop (only ``K_eff`` and ``p'(0) = l1`` do), so the spectral
    objective cannot rank them; they shape the response outside the layer, which only
    the verification sees.

    When no searched gains meet every limit, the limits conflict: with
    ``on_infeasible="raise"`` the error names each conflicting limit, its best value with
    every other limit met, its best alone and the passive car's own value; with
    ``"relax"`` the conflicting RMS limits are raised to their values at the gains of the
    least relaxation (the searched stable gains with the smallest largest relative excess,
    a minimax; plus 2 %, then 10 % and 25 % if no candidate is certified and verified) and
    the best design under them is returned, the raised limits in ``relaxed_limits``.
    Stability (``alpha``), ``u_max``
    and the verification are never relaxed.

    Parameters
    ----------
    road_class : str
        ISO 8608 class "A" .. "H".
    speed : float
        Speed, m/s.
    params : QuarterCarParams, optional
        Plant truth for the certificate and the verification (default: the belief, else
        Lin & Kanellakopoulos).
    belief : QuarterCarParams, optional
        The controller's belief (default: ``params``); ``gm = 1/ms``.
    u_max : float
        Actuator force limit, N.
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
    S_range, K_range, L_range : tuple of float, optional
        Bandwidth limits on ``S``, ``K_eff`` and ``L``, 1/s (default
        :func:`search_ranges`).
    phi : float
        Boundary layer, m/s.
    kst_shares : sequence of float
        Shares of ``K_eff`` given to the switching term, each in [0, 1).
    n_search : int
        Points of each Latin hypercube.
    seed : int
        Seed of the search (an integer >= 0).
    verify_T : float
        Horizon of every verification run, s (>= 30).
    verify_roads : sequence of Road, optional
        Roads of the verification.
    iso_seed : int
        Seed of the ISO road of the verification (an integer >= 0).
    on_infeasible : {"raise", "relax"}
        What to do when the limits conflict (see above).
    progress : bool
        Show a progress bar on standard error (one step per search stage and per
        candidate certified and verified).
    hardware : Hardware, optional
        The car's actuator, sampling and sensors (:mod:`suspension_ctrl.hardware`).
        Then the certificate is that of the loop *with* them
        (:func:`~suspension_ctrl.certificates.loop_stability` with ``hardware``: with a
        sample time ``ts``, every pole of the sampled loop, the digital controller's own
        one-sample map with its estimator, at ``|z| <= exp(-alpha ts)`` over the box),
        and every verification run is on the nonlinear car with them (sensor noise and
        bias, the sample time, the actuator). The search's spectral objective stays the
        ideal loop's (the hardware's lag shows in the certificate and the verification).
    surface : str or callable
        The surface family: ``"linear"`` (``s = S x1``, the default), ``"tanh"`` or
        ``"cubic"`` (the paper's nonlinear shapes with slope ``S`` at zero),
        ``"travel"`` or ``"travel-rate"`` (on the measured travel: ``S (x1 - x3) + x2``,
        ``S (x1 - x3) + x2 - x4``), or a callable ``S -> Surface`` (1/s), e.g. a family of
        :mod:`suspension_ctrl.surfaces`. The search's spectral objective and frozen
        margins are those of the chosen surface's own equivalent linear loop (its slope
        at zero and its weights ``m3, c4`` of ``x3, x4``:
        :func:`~suspension_ctrl.linear.design_weights`); the nonlinear shape only the
        verification sees.

    Returns
    -------
    ComfortTuning

    Raises
    ------
    TuningInfeasible
        The limits conflict (``on_infeasible="raise"``), no candidate is certified, or
        the verification fails; the message names what failed and by how much. No
        unverified gains come out.

    Examples
    --------
    >>> res = tune(road_class="C", speed=20.0, n_search=64)
    >>> bool(res.spectral["wk_rms_body_acc"] < 1.0), res.loop.margin <= -0.5
    (True, True)
    """
    t0 = time.perf_counter()
    truth, belief = _truth_and_belief(params, belief, "tune")
    box = loop_family(truth, uncertainty)  # validates both
    assert box.uncertainty is not None  # loop_family fills in the default box
    uncertainty = box.uncertainty
    if on_infeasible not in ON_INFEASIBLE:
        raise ParameterError(
            f"on_infeasible must be one of {list(ON_INFEASIBLE)}; received "
            f"{on_infeasible!r}. Pass 'raise' (the default) or 'relax'."
        )
    if hardware is not None and not isinstance(hardware, Hardware):
        raise ParameterTypeError(
            f"tune hardware must be a Hardware(...) or None; received {hardware!r}. "
            "Build one with Hardware(first_order(60.0), Sampling(0.01), Sensors(...))."
        )
    for name, value in (("seed", seed), ("iso_seed", iso_seed)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
            raise ParameterError(
                f"tune {name} must be an integer >= 0; received {value!r}. "
                f"Pass e.g. {name}=0 (CLI: --{name.replace('_', '-')} 0)."
            )
    u_max = check_positive("tune u_max", u_max, unit="N")
    alpha = check_nonnegative("tune alpha", alpha, unit="1/s")
    lim = {
        "alpha": alpha,
        "rms_travel_max": check_positive("tune rms_travel_max", rms_travel_max, unit="m"),
        "rms_tyre_load_max": check_positive("tune rms_tyre_load_max", rms_tyre_load_max),
        "rms_force_max": check_positive(
            "tune rms_force_max", u_max / 3.0 if rms_force_max is None else rms_force_max, unit="N"
        ),
    }
    default = search_ranges(road_class, speed, alpha=alpha, rms_travel_max=lim["rms_travel_max"])
    given = {"S_range": S_range, "K_range": K_range, "L_range": L_range}
    used = {k: _pair(k, default[k] if v is None else v, "1/s") for k, v in given.items()}
    ranges = np.log([used["S_range"], used["K_range"], used["L_range"]])
    phi = check_positive("tune phi", phi, unit="m/s")
    shares = [float(s) for s in kst_shares]
    if not shares or any(not (0.0 <= s < 1.0) for s in shares):
        raise ParameterError(f"kst_shares must be values in [0, 1); received {kst_shares!r}.")
    if not isinstance(n_search, int) or n_search < 8:
        raise ParameterError(f"n_search must be an integer >= 8; received {n_search!r}.")
    verify_T = check_positive("tune verify_T", verify_T, unit="s")
    if verify_T < 30.0:
        raise ParameterError(
            f"verify_T must be >= 30 s so that a slowly growing mode shows; "
            f"received {verify_T}. Pass verify_T=30.0 or more."
        )
    if verify_roads is None:
        verify_roads = [
            roads_mod.iso8608(road_class, speed, duration=verify_T, seed=iso_seed),
            roads_mod.two_bump(duration=verify_T),
            roads_mod.step(),
            roads_mod.sine(duration=verify_T),
        ]
    verify_roads = list(verify_roads)
    family = _surface_family(surface)
    base = _Judge(truth, belief, uncertainty, road_class, speed, family)
    # the orders of the gains the linear loop cannot tell apart (see _Recorder): all
    # three for a surface (s + S) d on one coordinate d = x1 + m3 x3 (c4 = m3; probed at
    # both ends of the S range: a callable family may change weights with S), K_eff and
    # L on any surface
    probe = [base.linear_rows(np.array([[S, 1.0, 1.0]]))[1] for S in used["S_range"]]
    one_coordinate = all(w is None or bool(np.all(w[:, 0] == w[:, 1])) for w in probe)
    fold = (3 if one_coordinate and used["S_range"] == used["K_range"] else 2) * (
        used["K_range"] == used["L_range"]
    )
    judge = _Recorder(base, fold)
    where = f"ISO 8608 {road_class.upper()} at {speed:g} m/s"

    def make(S: float, K_eff: float, L: float) -> list[SMCDesign]:
        return [
            SMCDesign(
                family(S),
                K=(1.0 - s) * K_eff,
                kst=s * K_eff * phi,
                phi=phi,
                gain=LinearGain(L),
                u_max=u_max,
            )
            for s in shares
        ]

    failed_on = [""]  # the road of the last failed verification
    relief = _relief(hardware)

    def check(row: np.ndarray) -> tuple[Any, str, str, int]:
        g = [float(v) for v in row[:3]]
        # folded search: the linear loop depends on the set {S, K_eff, L} only (on x1;
        # on {K_eff, L} for any surface), the nonlinear loop (boundary layer,
        # verification) on the order. Tried first: the fastest pole as K_eff, the slowest
        # as L (the order the C@20 tuning found); then the orders one swap away, when the
        # first fails the verification
        lo, mid, hi = sorted(g)
        if fold == 3:
            orders = list(dict.fromkeys([(mid, hi, lo), (lo, hi, mid), (hi, mid, lo)]))
        elif fold == 2:
            k_lo, k_hi = sorted(g[1:])
            orders = list(dict.fromkeys([(g[0], k_hi, k_lo), (g[0], k_lo, k_hi)]))
        else:
            orders = [(g[0], g[1], g[2])]
        first: tuple[str, str] | None = None
        runs = 0
        for s_, k_, L in orders:
            designs = make(s_, k_, L)
            head = f"S={s_:.3g}, K_eff={k_:.3g}, L={L:.3g}: "
            lc = loop_stability(
                designs[0],
                params=truth,
                uncertainty=uncertainty,
                alpha=alpha,
                bisect=False,
                hardware=hardware,
                belief=belief,
                u_max=u_max,
                common_lyapunov=False,
            )
            if not lc.holds:
                why = head + "; ".join(lc.violations)
                kind = "certificate" if hardware is None else "hardware"
                first = first or (why, kind)
                continue
            # the road the last candidate failed on is run first, alone: a candidate that
            # fails there costs a quarter of the runs (with hardware the verification is
            # most of the search's time); one that passes is then run on every road
            for rs in ([r for r in verify_roads if r.label == failed_on[0]], verify_roads):
                if not rs:
                    continue
                table = verify(
                    designs,
                    params=truth,
                    roads=rs,
                    T=verify_T,
                    u_max=u_max,
                    uncertainty=uncertainty,
                    belief=belief,
                    hardware=hardware,
                )
                passed = table.groupby("design")["ok"].all()
                if not passed.any():
                    break
            runs += 1
            if not passed.any():
                bad = table[~table["ok"]].sort_values("peak_u", ascending=False).iloc[0]
                failed_on[0] = str(bad["road"])
                kind = "force" if bad["why"].startswith("peak force") else "verification"
                first = first or (
                    head + f"{bad['why']} on {bad['road']} (belief ms = "
                    f"{bad['belief_ms']:.4g} kg, ct = {bad['ct']:.4g} N s/m)",
                    kind,
                )
                if kind == "force" and float(bad["peak_u"]) >= 0.999 * relief:
                    # at the relief the sliding motion is too slow (see _certified): the
                    # other orders of K_eff and L share S and fail there too
                    break
                continue
            nom_rows = table[
                np.isclose(table["belief_ms"], belief.ms)
                & np.isclose(table["ct"], truth.ct)
                & (table["road"] == verify_roads[0].label)
            ]
            wk = nom_rows.groupby("design")["wk_rms_body_acc"].mean()
            best = cast(int, wk[passed[passed].index].idxmin())  # the design's index
            return (
                (
                    designs[best],
                    lc,
                    table[table["design"] == best].drop(columns="design").reset_index(drop=True),
                ),
                "",
                "ok",
                runs,
            )
        assert first is not None
        return None, *first, runs

    rng = np.random.default_rng(seed)
    relaxed: dict[str, float] = {}
    with _progress.bar(2, "tune", enabled=progress, unit="stage") as pb:
        pb.set_postfix_str("search")
        pool = _explore(judge, ranges, lim, n_search, rng)
        pb.update(2)
        feasible = bool(np.any(_violations(pool, lim).sum(axis=1) == 0))
        rooms: Sequence[float] = (1.0,)
        if not feasible:
            pb.set_postfix_str("conflict analysis")
            passive = iso8608_rms(
                passive_linear_loop(truth), road_class, speed, static_load=base.static
            )
            conflict = _analyse_conflict(judge, ranges, lim, passive, where)
            if on_infeasible == "raise" or not conflict.relaxed:
                raise TuningInfeasible(conflict.message, summary=conflict.summary)
            rooms = _RELAX_ROOM
        failures: list[str] = []
        for room in rooms:
            work = dict(lim)
            if not feasible:
                relaxed = {k: v * room for k, v in conflict.relaxed.items()}
                work.update(relaxed)
            found, why = _certified(
                judge,
                judge.all(),
                work,
                ranges,
                check,
                pb,
                u_max,
                hardware is not None,
                rng,
                max(32, n_search // 4),
                _relief(hardware),
            )
            failures += why
            if found is not None:
                break
    search = pd.DataFrame(judge.all(), columns=_COLUMNS)
    if found is None:
        raise TuningInfeasible(
            f"{where}: no candidate passed the whole-loop certificate and the nonlinear "
            "verification ("
            + " | ".join(failures[:6])
            + (f" | ... {len(failures) - 6} more" if len(failures) > 6 else "")
            + "). Raise u_max, lower alpha, narrow the uncertainty or widen the RMS limits; "
            "no gains were returned.",
            summary="not certified and verified: " + _worst(failures),
        )
    design, lc, table = found
    search["feasible"] = _violations(search.to_numpy(), {**lim, **relaxed}).sum(axis=1) == 0
    search["refined"] = np.arange(len(search)) >= 2 * n_search
    spectral = iso8608_rms(
        linear_loop(design, truth, belief=belief), road_class, speed, static_load=base.static
    )
    settings = _jsonable(
        {
            "road_class": road_class,
            "speed_m_per_s": speed,
            "u_max_N": u_max,
            "alpha_1_per_s": alpha,
            **{k: v for k, v in lim.items() if k != "alpha"},
            **{k: list(v) for k, v in used.items()},
            "phi": phi,
            "kst_shares": shares,
            "n_search": n_search,
            "seed": seed,
            "verify_T_s": verify_T,
            "verify_roads": [r.label for r in verify_roads],
            "uncertainty": {k: list(v) for k, v in uncertainty.ranges(truth).items()},
            "travel_sector_m": uncertainty.travel,
            "on_infeasible": on_infeasible,
            "hardware": "ideal" if hardware is None else hardware.label,
            "surface": str(getattr(design.surface, "family", type(design.surface).__name__)),
        }
    )
    return ComfortTuning(
        design, lc, spectral, table, search, belief, settings, time.perf_counter() - t0, relaxed
    )


def verify(
    designs: SMCDesign | Sequence[SMCDesign],
    *,
    params: QuarterCarParams | None = None,
    belief: QuarterCarParams | None = None,
    roads: Sequence[Road] | None = None,
    T: float = 30.0,
    u_max: float | None = None,
    uncertainty: Uncertainty | None = None,
    window: float = 5.0,
    max_growth: float = 1.5,
    hardware: Hardware | None = None,
) -> pd.DataFrame:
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
        Plant truth (default: the belief, else Lin & Kanellakopoulos).
    belief : QuarterCarParams, optional
        The controller's belief at the middle of the range (default: the truth).
    roads : sequence of Road, optional
        Default: ISO 8608 C at 20 m/s, two bumps, the 5 cm step.
    T : float
        Horizon, s (>= 30 is what :func:`tune` uses).
    u_max : float, optional
        Force limit, N (default: each design's ``u_max``).
    uncertainty : Uncertainty, optional
        Its ``belief_ms`` range gives the beliefs (default ``Uncertainty()``).
    window : float
        Window of the growth measure, s.
    max_growth : float
        Largest accepted growth.
    hardware : Hardware, optional
        Actuator, sampling and sensors of every run (default: ideal, continuous,
        perfect): the car the design must hold on.

    Returns
    -------
    pandas.DataFrame
        Columns ``design`` (index into ``designs``), ``road``, ``belief_ms`` (kg),
        ``ct`` (N s/m), ``peak_u`` (N), ``rms_u`` (N), ``wk_rms_body_acc`` (m/s^2),
        ``peak_susp_travel`` (m), ``growth``, ``status``, ``ok``, ``why``.

    Examples
    --------
    >>> from suspension_ctrl.design import default_design
    >>> tab = verify(default_design(), roads=[roads_mod.two_bump()], T=30.0)
    >>> bool(tab["ok"].all()), len(tab)
    (True, 6)
    """
    from .engine.run import simulate_batch
    from .engine.table import design_table

    designs = [designs] if isinstance(designs, SMCDesign) else list(designs)
    params, belief = _truth_and_belief(params, belief, "verify")
    uncertainty = Uncertainty() if uncertainty is None else uncertainty
    if roads is None:
        roads = [
            roads_mod.iso8608("C", 20.0, duration=T),
            roads_mod.two_bump(duration=T),
            roads_mod.step(),
        ]
    roads = list(roads)
    lo, hi = uncertainty.belief_ms
    beliefs = sorted({lo, 1.0, hi})
    cts = sorted({0.0, params.ct})
    rows, ds, ps, noms, rids = [], [], [], [], []
    for i, d in enumerate(designs):
        for r in range(len(roads)):
            for b in beliefs:
                for c in cts:
                    rows.append((i, roads[r].label, b * belief.ms, c))
                    ds.append(d.replace(u_max=math.inf))
                    ps.append(params.replace(ct=c))
                    noms.append(belief.replace(ms=b * belief.ms))
                    rids.append(r)
    tab = design_table(ds, params=ps, belief=noms, road=rids, hardware=hardware)
    res = simulate_batch(tab, roads, T=T, keep=["u"])
    u = res.signals["u"]
    dt = res.time[1] - res.time[0]
    w = int(round(window / dt))
    nwin = u.shape[1] // w
    stds = np.stack([np.std(u[:, k * w : (k + 1) * w], axis=1) for k in range(nwin)], axis=1)
    earlier = np.max(stds[:, 1:-1], axis=1) if nwin > 2 else stds[:, 0]
    growth = np.where(stds[:, -1] < 1.0, 0.0, stds[:, -1] / np.maximum(earlier, 1e-12))
    out = pd.DataFrame(rows, columns=["design", "road", "belief_ms", "ct"])
    m = res.metrics
    for k in ("peak_u", "rms_u", "wk_rms_body_acc", "peak_susp_travel"):
        out[k] = m[k].to_numpy()
    out["growth"] = growth
    out["status"] = m["status"].to_numpy()
    limits = np.array([designs[i].u_max if u_max is None else u_max for i in out["design"]])
    why = []
    for st, pk, g, lim in zip(out["status"], out["peak_u"], out["growth"], limits, strict=True):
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


def iso_comparison(
    designs: Mapping[str, SMCDesign | None],
    *,
    params: QuarterCarParams | None = None,
    road_class: str = "C",
    speed: float = 20.0,
    T: float = 60.0,
    seed: int = 0,
) -> pd.DataFrame:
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
        r = spectral_vs_time(loop, [road_class], speed=speed, T=T, seed=seed, params=params).iloc[0]
        rows[name] = {
            "wk_rms_body_acc": r["wk_rms_body_acc_spectral"],
            "rms_susp_travel": r["rms_susp_travel_spectral"],
            "rms_tyre_load_ratio": r["rms_tyre_load_ratio_spectral"],
            "rms_u": r["rms_u_spectral"],
            "wk_rms_body_acc_batch": r["wk_rms_body_acc_batch"],
            "rms_tyre_load_ratio_batch": r["rms_tyre_load_ratio_batch"],
            "rms_u_batch": r["rms_u_batch"],
            "wk_ratio": r["wk_rms_body_acc_ratio"],
        }
    return pd.DataFrame(rows).T
