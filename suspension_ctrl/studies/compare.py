"""Every controller side by side, on a fair footing, and the comfort trade-off fronts.

:func:`compare` runs every controller of :data:`~suspension_ctrl.controllers.REGISTRY`
on the step, the two bumps and ISO 8608 C and D at 20 m/s with the batch engine. The
rule that makes it fair: every controller gets its best comfort (spectral Wk RMS of its
linear loop on ISO 8608 C at 20 m/s) under the limits the SMC + DOB tuner uses - RMS
force at most that of the comfort-tuned SMC + DOB (:func:`~suspension_ctrl.tuning.tune`),
RMS dynamic tyre load at most 1/3 of the static load, RMS travel at most 25 mm, every
pole of the nominal loop at ``Re <= -0.5 1/s`` - over the grid of its parameters in
:data:`TUNING_GRIDS`. The table says which rule each row follows.

:func:`pareto_study` sweeps an LQR weight grid, a skyhook/groundhook (hybrid) grid and
the SMC + DOB's surfaces (linear, tanh, cubic) and gains, and returns the fronts of comfort (Wk RMS)
against RMS dynamic tyre load and against RMS travel on ISO 8608 C and the two bumps.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import control as ct
import numpy as np
import pandas as pd
import scipy.optimize

from .. import roads as roads_mod
from .. import sliding
from .. import surfaces as surfaces_mod
from .._progress import bar
from .._validation import ParameterError
from ..controllers import REGISTRY, controller
from ..engine.run import check_horizon, simulate_batch
from ..engine.table import controller_table, space_to_table
from ..frequency import band_rms, iso8608_rms, road_velocity_psd
from ..hardware import SEMI_ACTIVE, Actuator, Hardware, variable_damper
from ..linear import LOOP_OUTPUTS, linear_loop, loop_family
from ..params import QuarterCarParams, lin_kanellakopoulos
from ..sweep import cross, grid, pareto_front, sweep
from ..tuning import COMFORT_LIMITS, tune

__all__ = [
    "TUNING_GRIDS",
    "LIMITS",
    "UNTUNED",
    "COMPARE_METRICS",
    "MARGIN_OMEGA",
    "stability_margins",
    "grid_size",
    "best_under_limits",
    "CompareResult",
    "compare_roads",
    "compare",
    "semi_active_rows",
    "semi_active_front",
    "FRONT_FAMILIES",
    "search_front",
    "pareto_study",
    "front_gap",
    "front_families",
    "front_gaps",
    "front_summary",
    "FRONT_OBJECTIVES",
]

#: The grid each controller is tuned over for the comparison (the others at defaults).
TUNING_GRIDS: dict[str, dict[str, list[float]]] = {
    "skyhook": {"c_sky": list(np.geomspace(100.0, 2e4, 40))},
    "groundhook": {"c_gnd": list(np.geomspace(100.0, 2e4, 40))},
    "hybrid": {"c": list(np.geomspace(100.0, 2e4, 20)), "alpha": list(np.linspace(0, 1, 11))},
    "lqr": {
        "q_acc": list(np.geomspace(0.01, 100.0, 7)),
        "q_travel": [0.0, 1e3, 1e4, 1e5],
        "q_tyre": [0.0, 4e3, 4e4, 4e5],
    },
    "hinf": {
        "w_acc": list(np.geomspace(0.1, 10.0, 6)),
        "w_travel": list(np.geomspace(1.0, 100.0, 6)),
    },
    "smc": {"S": list(np.geomspace(0.5, 20.0, 10)), "K": list(np.geomspace(1.0, 100.0, 10))},
}

#: Registered controllers the comparison runs at their registry defaults, and why.
UNTUNED: dict[str, str] = {
    "smc-lq": "registry defaults: no point of its LQ knobs (q_travel 1e3..1e5, q_tyre "
    "4e3..4e5, r_force 1e-5..1, K 1..15, L 1..50) meets the force limit; the LQ "
    "hyperplanes need more RMS force than the tuned SMC + DOB, and hold the body at -c3/c1 "
    "road heights on a constant road (a level-road design; docs/fronts.md)",
}

#: The limits of the comparison's tuning rule (besides the RMS force of the tuned SMC + DOB):
#: those of the comfort tuner, read from its one declaration.
LIMITS = {
    "rms_tyre_load_ratio": COMFORT_LIMITS["rms_tyre_load_max"],
    "rms_susp_travel": COMFORT_LIMITS["rms_travel_max"],
    "alpha": COMFORT_LIMITS["alpha"],
}

#: The comparison's metrics (names of :data:`~suspension_ctrl.metrics.METRICS`).
COMPARE_METRICS = [
    "wk_rms_body_acc",
    # ISO 2631-1 shocks: the VDV, the MTVV and the three ratios of metrics.ISO2631_LIMITS
    *("vdv_body_acc", "mtvv_body_acc", "crest_factor", "vdv_ratio", "mtvv_ratio"),
    *("mean_positive_power", "peak_power", "energy_per_km"),  # actuator power (J/km: ISO roads)
    "peak_susp_travel",
    "rms_susp_travel",
    "rms_tyre_load_ratio",
    "lift_off_time",
    "rms_u",
    "peak_u",
]


def compare_roads(T: float = 10.0) -> list[roads_mod.Road]:
    """The comparison's roads: 5 cm step, two bumps, ISO 8608 C and D at 20 m/s (seed 0).

    Examples
    --------
    >>> [r.label for r in compare_roads()]
    ['step', 'two_bump', 'isoC20', 'isoD20']
    """
    return [
        roads_mod.step(duration=T),
        roads_mod.two_bump(duration=T),
        roads_mod.iso8608("C", 20.0, duration=T),
        roads_mod.iso8608("D", 20.0, duration=T),
    ]


@dataclass
class CompareResult:
    """Output of :func:`compare`.

    Attributes
    ----------
    table : pandas.DataFrame
        One row per (controller, road): :data:`COMPARE_METRICS` (SI units), with
        ``margins_too`` the robust-stability margins ``rs_margin`` (guaranteed) and
        ``rs_margin_at_most`` (:func:`stability_margins`), the controller's ``values``
        and the ``rule`` that set them.
    values : dict
        Controller name -> its parameter values.
    rules : dict
        Controller name -> how its values were chosen.
    reference_rms_u : float
        The RMS force all force-scaled controllers match, N.
    responses : dict
        (controller, road label) -> :class:`control.TimeResponseData` of the batch engine.

    Examples
    --------
    >>> sorted(CompareResult.__dataclass_fields__)    # compare() returns one
    ['reference_rms_u', 'responses', 'rules', 'table', 'values']
    """

    table: pd.DataFrame
    values: dict[str, dict[str, Any]]
    rules: dict[str, str]
    reference_rms_u: float
    responses: dict[tuple[str, str], Any] = field(repr=False, default_factory=dict)


#: Frequencies of the comparison's robust-stability margins, rad/s (0, where a parameter can
#: move a pole through the origin, and 40 from 0.1 to 1000).
MARGIN_OMEGA = np.r_[0.0, np.geomspace(0.1, 1e3, 40)]


def stability_margins(
    name: str,
    values: dict[str, Any] | None = None,
    params: QuarterCarParams | None = None,
    *,
    omega: Any = None,
) -> dict[str, float]:
    """A controller's robust-stability margins, as the comparison table shows them.

    mu of the loop (the controller with ``values`` designed on ``params``) against
    :data:`suspension_ctrl.mu.UNCERTAINTY` (MathWorks' actuator ``1/(1 + s/60)`` with
    ``W_unc = makeweight(0.40, 15, 3)``, +-20 % on ms and ks), D-G scaling for the real
    blocks (:func:`suspension_ctrl.mu.robust_stability`).

    Parameters
    ----------
    name : str
        A registry controller.
    values : dict, optional
        Its parameter values (default: its defaults).
    params : QuarterCarParams, optional
        The plant (truth and belief; default Lin & Kanellakopoulos).
    omega : array_like, optional
        Frequencies, rad/s (default :data:`MARGIN_OMEGA`).

    Returns
    -------
    dict
        ``rs_margin``: the guaranteed multiple of the declared uncertainty the loop
        survives (``1 / mu`` upper bound); ``rs_margin_at_most``: the multiple of the
        destabilising perturbation found (``1 / mu`` lower bound); both 0 when the loop is
        unstable with the nominal actuator.

    Examples
    --------
    >>> m = stability_margins("passive", omega=[0.0])   # ks -> 0 at -5 x 20 %
    >>> round(m["rs_margin"], 4), round(m["rs_margin_at_most"], 4)
    (5.0, 5.0)
    """
    from ..mu import robust_stability

    params = lin_kanellakopoulos() if params is None else params
    try:
        r = robust_stability(
            name,
            params,
            values=values,
            omega=MARGIN_OMEGA if omega is None else omega,
            g_scaling=True,
        )
    except ParameterError:
        return {"rs_margin": 0.0, "rs_margin_at_most": 0.0}
    return {"rs_margin": r.margin[0], "rs_margin_at_most": r.margin[1]}


def _linear(name: str, values: dict[str, Any], params: QuarterCarParams) -> ct.StateSpace:
    return controller(name).linear(values, params)


def grid_size(grid_values: dict[str, list[float]]) -> int:
    """Number of points of a tuning grid (the product of its axes' lengths).

    Parameters
    ----------
    grid_values : dict
        Parameter name -> the values tried, as in :data:`TUNING_GRIDS`.

    Returns
    -------
    int
        The number of grid points (what a progress bar over the grid counts).

    Examples
    --------
    >>> grid_size(TUNING_GRIDS["hybrid"])
    220
    """
    return math.prod(len(v) for v in grid_values.values())


def best_under_limits(
    name: str,
    params: QuarterCarParams,
    rms_u_max: float,
    grid_values: dict[str, list[float]] | None = None,
    *,
    on_point: Callable[[], Any] | None = None,
) -> tuple[dict[str, float], pd.Series]:
    """The grid point with the lowest spectral Wk RMS on ISO 8608 C at 20 m/s under :data:`LIMITS`.

    Parameters
    ----------
    name : str
        A registered controller.
    params : QuarterCarParams
        Plant (truth and belief).
    rms_u_max : float
        RMS force limit, N.
    grid_values : dict, optional
        Parameter -> values (default :data:`TUNING_GRIDS`).
    on_point : callable, optional
        Called after each grid point is evaluated (:func:`grid_size` calls in all), e.g.
        a progress bar's ``update``.

    Returns
    -------
    (dict, pandas.Series)
        The chosen values and their spectral RMS (:func:`~suspension_ctrl.frequency.iso8608_rms`).

    Examples
    --------
    >>> v, rms = best_under_limits("skyhook", lin_kanellakopoulos(), 300.0)
    >>> bool(rms["rms_u"] <= 300.0)
    True
    """
    axes = TUNING_GRIDS[name] if grid_values is None else grid_values
    static = (params.ms + params.mu) * params.g
    keys = list(axes)
    best: tuple[float, dict[str, float], pd.Series] | None = None
    for combo in np.array(np.meshgrid(*axes.values(), indexing="ij")).reshape(len(keys), -1).T:
        values = dict(zip(keys, (float(v) for v in combo), strict=True))
        try:
            sysl = _linear(name, values, params)
        except (ParameterError, ValueError, np.linalg.LinAlgError):
            sysl = None  # no stabilising design at this point (hinfsyn, lqr)
        finally:
            if on_point is not None:
                on_point()
        if sysl is None or np.max(sysl.poles().real) > -LIMITS["alpha"]:
            continue
        rms = iso8608_rms(sysl, "C", 20.0, static_load=static)
        if (
            rms["rms_u"] <= rms_u_max * (1 + 1e-9)
            and rms["rms_tyre_load_ratio"] <= LIMITS["rms_tyre_load_ratio"]
            and rms["rms_susp_travel"] <= LIMITS["rms_susp_travel"]
            and (best is None or rms["wk_rms_body_acc"] < best[0])
        ):
            best = (float(rms["wk_rms_body_acc"]), values, rms)
    if best is None:
        raise ParameterError(
            f"no point of {name}'s grid meets the comparison's limits; "
            "widen TUNING_GRIDS or relax LIMITS."
        )
    return best[1], best[2]


def compare(
    params: QuarterCarParams | None = None,
    *,
    T: float = 10.0,
    u_max: float = math.inf,
    grids: dict[str, dict[str, list[float]]] | None = None,
    hardware: Hardware | None = None,
    progress: bool = False,
    margins_too: bool = False,
) -> CompareResult:
    """Every registered controller on the comparison roads, force-matched (batch engine).

    Parameters
    ----------
    params : QuarterCarParams, optional
        Plant (truth and every controller's belief; default Lin & Kanellakopoulos).
    T : float
        Horizon of every run, s.
    u_max : float
        Actuator limit for every controller, N.
    grids : dict, optional
        Controller -> parameter -> values, replacing entries of :data:`TUNING_GRIDS`.
    hardware : Hardware, optional
        Actuator, sampling and sensors of every controller's runs (the parameters are
        still chosen on the ideal hardware, as a designer would before the hardware is
        known; default: ideal).
    progress : bool
        Show two progress bars on standard error: choosing the parameters (the SMC + DOB
        tuning, then one step per grid point of each controller) and the runs (one step
        per run finished, road by road).
    margins_too : bool
        Add each controller's robust-stability margins (:func:`stability_margins`, a few
        seconds each) as the columns ``rs_margin`` and ``rs_margin_at_most``.

    Returns
    -------
    CompareResult

    Examples
    --------
    >>> small = {"hinf": {"w_acc": [0.25], "w_travel": [6.3]}, "lqr": {"q_tyre": [4e3]}}
    >>> res = compare(T=2.0, grids=small)
    >>> sorted(set(res.table["controller"])) == sorted(REGISTRY)
    True
    >>> float(res.table.loc[res.table["controller"] == "passive", "rms_u"].max())
    0.0
    """

    params = lin_kanellakopoulos() if params is None else params
    # before the tuning and the grids, which take minutes: a horizon the engine refuses
    T = check_horizon("compare T", T, hardware=hardware, params=params)
    use = {name: (grids or {}).get(name, TUNING_GRIDS[name]) for name in TUNING_GRIDS}
    with bar(
        1 + sum(grid_size(g) for g in use.values()),
        "compare: parameters",
        enabled=progress,
        unit="design",
    ) as pbar:
        pbar.set_postfix_str("tuning SMC + DOB")
        tuned = tune("C", 20.0, params=params, progress=progress)
        pbar.update()
        d = tuned.design
        ref = float(iso8608_rms(linear_loop(d, params), "C", 20.0)["rms_u"])
        values: dict[str, dict[str, Any]] = {"smc-dob": d.values()}
        rules = {
            "passive": "no force",
            "smc-dob": "tuning.tune: best Wk RMS on ISO 8608 C at 20 m/s under its limits",
        }
        values["passive"] = {}
        limits = (
            f"best Wk RMS on ISO 8608 C at 20 m/s over its grid with RMS force <= "
            f"{ref:.0f} N (the tuned SMC + DOB's), RMS tyre load <= 1/3, RMS travel <= "
            "25 mm, poles at Re <= -0.5 1/s"
        )
        for name, g in use.items():
            pbar.set_postfix_str(name)
            values[name], _ = best_under_limits(name, params, ref, g, on_point=pbar.update)
            rules[name] = limits
        for name, why in UNTUNED.items():
            values[name] = controller(name).validate()
            rules[name] = why
    rds = compare_roads(T)
    names = list(REGISTRY)
    margins = {n: stability_margins(n, values[n], params) if margins_too else {} for n in names}
    rows = []
    responses = {}
    # road by road: the bar moves on every engine path, and the runs are independent
    with bar(len(rds) * len(names), "compare: runs", enabled=progress, unit="run") as pbar:
        for r, road in enumerate(rds):
            pbar.set_postfix_str(road.label)
            tab = pd.concat(
                [
                    controller_table(n, values[n], params, u_max=u_max, road=r, hardware=hardware)
                    for n in names
                ],
                ignore_index=True,
            )
            run = simulate_batch(
                tab,
                rds,
                T=T,
                keep=["x1", "susp_travel", "tyre_force", "u"],
                on_progress=pbar.update,
            )
            for k, n in enumerate(names):
                m = run.metrics.iloc[k]
                rows.append(
                    {
                        "controller": n,
                        "label": REGISTRY[n].label,
                        "road": road.label,
                        **{c: float(m[c]) for c in COMPARE_METRICS},
                        **margins[n],
                        "status": m["status"],
                        "values": ", ".join(
                            f"{a}={b:.4g}" if isinstance(b, float) else f"{a}={b}"
                            for a, b in values[n].items()
                        )
                        or "-",
                        "rule": rules[n],
                    }
                )
                responses[(n, road.label)] = run.response(k, name=REGISTRY[n].label)
    return CompareResult(pd.DataFrame(rows), values, rules, ref, responses)


#: The families of the trade-off fronts (:func:`pareto_study`'s ``family_name``): what
#: each sweeps, and the measured signals its law needs (a surface's
#: :attr:`~suspension_ctrl.surfaces.Surface.signals`; an LTI law's inputs).
FRONT_FAMILIES: dict[str, dict[str, Any]] = {
    "LQR": {
        "how": "control.lqr over r_force x q_travel x q_tyre",
        "signals": ("x1", "x2", "x3", "x4"),
    },
    "sky/ground": {"how": "hybrid c x alpha", "signals": ("x2", "x4")},
    "SMC + DOB": {
        "how": "the paper's surfaces s(x1) + x2 (linear, tanh, cubic) swept: S x K x L",
        "signals": surfaces_mod.LinearSurface().signals,
    },
    "SMC travel": {
        "how": "travel surfaces s(x1 - x3) + x2 (linear, tanh, cubic) swept: S x K x L",
        "signals": surfaces_mod.TravelSurface().signals,
    },
    "SMC travel-rate": {
        "how": "S (x1 - x3) + (x2 - x4) swept: S x K x L",
        "signals": surfaces_mod.TravelRateSurface().signals,
    },
    "SMC state, placed": {
        "how": "c1 x1 + x2 + c3 x3 + c4 x4 by pole placement (sliding.place_surface): "
        "body pole x wheel damping x K x L",
        "signals": surfaces_mod.StateSurface(5.0, -1.0, 0.1).signals,
    },
    "SMC state, LQ": {
        "how": "the smc-lq entry: the Utkin-Young hyperplane (sliding.lq_surface) of the "
        "LQ knobs q_travel x q_tyre x r_force, x K x L",
        "signals": surfaces_mod.StateSurface(5.0, -1.0, 0.1).signals,
    },
    "SMC state, searched": {
        "how": "(c1, c3, c4, K, L) searched for the least spectral Wk RMS on ISO 8608 C at "
        "20 m/s under each RMS tyre-load bound (search_front)",
        "signals": surfaces_mod.StateSurface(5.0, -1.0, 0.1).signals,
    },
    "SMC travel, searched": {
        "how": "(S, K, L) of the linear travel surface searched as the state surface",
        "signals": surfaces_mod.TravelSurface().signals,
    },
    "SMC + DOB, searched": {
        "how": "(S, K, L) of the paper's linear surface searched as the state surface",
        "signals": surfaces_mod.LinearSurface().signals,
    },
}

#: search_front's structures: which of (c1, c3, c4) are free (the others follow from c1)
_STRUCTURES = ("state", "travel", "travel-rate", "linear")
#: search bounds of (c1 1/s, c3 1/s, c4 -, K 1/s, L 1/s): c1 > 0 as declared, c4 below
#: mu/ms of the Lin & Kanellakopoulos car (0.203), the gains over three decades
_SEARCH_BOX = np.array([[0.1, 30.0], [-100.0, 100.0], [-2.0, 0.19], [1.0, 1000.0], [0.1, 300.0]])


def _structured(x: np.ndarray, structure: str) -> np.ndarray:
    """Rows ``(c1, c3, c4, K, L)`` with the structure's tied coefficients set."""
    x = np.array(x, dtype=float, copy=True)
    if structure in ("travel", "travel-rate"):
        x[:, 1] = -x[:, 0]
    if structure == "travel":
        x[:, 2] = 0.0
    if structure == "travel-rate":
        x[:, 2] = -1.0
    if structure == "linear":
        x[:, 1] = x[:, 2] = 0.0
    return x


def search_front(
    params: QuarterCarParams | None = None,
    tyre_targets: Sequence[float] = (0.25, 0.3, 0.35, 0.4, 0.5),
    *,
    structure: str = "state",
    road_class: str = "C",
    speed: float = 20.0,
    n_random: int = 4000,
    seed: int = 0,
) -> pd.DataFrame:
    """SMC + DOB designs of least comfort cost under RMS tyre-load bounds, from the spectrum.

    For each bound ``t`` of ``tyre_targets``, minimises the spectral Wk RMS of the
    linearised SMC + DOB loop (``kst = 0``: :class:`~suspension_ctrl.linear.LoopFamily`,
    the loop both engines run inside the boundary layer) on ISO 8608 ``road_class`` at
    ``speed`` (:func:`~suspension_ctrl.frequency.band_rms`) over the surface
    ``sigma = c1 x1 + x2 + c3 x3 + c4 x4`` and the gains ``K``, ``L``, subject to RMS
    tyre load ``<= t`` (static load) and every pole at ``Re <= -0.5 1/s``: the best of
    ``n_random`` seeded random designs, then Nelder-Mead on the penalised cost (a local
    search on a non-convex cost: the result is a design, not a proven optimum).

    Parameters
    ----------
    params : QuarterCarParams, optional
        Plant (truth and belief; default Lin & Kanellakopoulos).
    tyre_targets : sequence of float
        RMS dynamic tyre-load bounds (ratio to the static load, 1).
    structure : {"state", "travel", "travel-rate", "linear"}
        Which coefficients are free: all three, or the travel surface's (``c3 = -c1``,
        ``c4 = 0``), the travel-rate surface's (``c3 = -c1``, ``c4 = -1``), the paper's
        (``c3 = c4 = 0``).
    road_class : str
        ISO 8608 class of the objective.
    speed : float
        Speed of the objective, m/s.
    n_random : int
        Random designs the local searches start from (log-uniform gains and slope).
    seed : int
        Seed of the random designs.

    Returns
    -------
    pandas.DataFrame
        One row per bound: ``tyre_target``, ``c1``, ``c3``, ``c4`` (1/s, 1/s, -), ``K``,
        ``L`` (1/s) and the spectral ``wk_rms_body_acc`` (m/s^2), ``rms_susp_travel`` (m),
        ``rms_tyre_load_ratio`` (1); bounds no design meets are left out.

    Raises
    ------
    ParameterError
        An unknown structure, or bounds that are not positive numbers.

    Examples
    --------
    >>> res = search_front(tyre_targets=[0.3], n_random=300)
    >>> bool(res["rms_tyre_load_ratio"].iloc[0] <= 0.3 * (1 + 1e-9))
    True
    """
    if structure not in _STRUCTURES:
        raise ParameterError(
            f"search_front structure must be one of {list(_STRUCTURES)}; received {structure!r}."
        )
    try:
        targets = np.asarray(tyre_targets, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ParameterError(
            f"tyre_targets must be numbers (RMS tyre load / static load); received "
            f"{tyre_targets!r}."
        ) from None
    if targets.size == 0 or not np.all(np.isfinite(targets) & (targets > 0)):
        raise ParameterError(
            f"tyre_targets must be finite RMS tyre-load ratios > 0; received {tyre_targets!r}."
        )
    params = lin_kanellakopoulos() if params is None else params
    fam = loop_family(params, nominal_only=True)
    psd = road_velocity_psd(road_class, speed)
    band = (roads_mod.ISO8608_BAND[0] * speed, roads_mod.ISO8608_BAND[1] * speed)
    rows = [LOOP_OUTPUTS.index(k) for k in ("body_acc", "susp_travel", "tyre_force")]
    static = (params.ms + params.mu) * params.g
    lo, hi = _SEARCH_BOX[:, 0], _SEARCH_BOX[:, 1]
    logs = np.array([True, False, False, True, True])  # c1, K, L searched in log

    def judge(x: np.ndarray) -> np.ndarray:
        x = _structured(np.atleast_2d(x), structure)
        out = np.full((len(x), 3), np.inf)
        inside = np.all((x >= lo) & (x <= hi), axis=1) & (1.0 / params.ms - x[:, 2] / params.mu > 0)
        if not inside.any():
            return out
        xi = x[inside]
        gains = np.c_[xi[:, 0], xi[:, 3], xi[:, 4]]
        A, B, C, D = (
            y[:, 0]
            for y in fam.closed(
                gains, ms_nom=np.array([params.ms]), weights=np.c_[xi[:, 1] / xi[:, 0], xi[:, 2]]
            )
        )
        ok = np.max(np.linalg.eigvals(A).real, axis=-1) <= -LIMITS["alpha"]
        idx = np.flatnonzero(inside)[ok]
        if idx.size:
            rms = band_rms(
                A[ok],
                B[ok],
                C[ok][:, rows],
                D[ok][:, rows],
                psd,
                *band,
                weighted=np.array([True, False, False]),
                n_points=401,
            )
            out[idx] = np.c_[rms[:, 0], rms[:, 1], rms[:, 2] / static]
        return out

    rng = np.random.default_rng(seed)
    u = rng.uniform(size=(int(n_random), 5))
    X = lo + (hi - lo) * u
    X[:, logs] = lo[logs] * (hi[logs] / lo[logs]) ** u[:, logs]
    X = _structured(X, structure)
    R = judge(X)
    free = {"state": [0, 1, 2, 3, 4], "linear": [0, 3, 4]}.get(structure, [0, 3, 4])
    found = []
    for t in targets:
        feas = np.flatnonzero(R[:, 2] <= t)
        if feas.size == 0:
            continue
        x0 = X[feas[np.argmin(R[feas, 0])]]
        wk0 = float(R[feas, 0].min())

        def cost(z: np.ndarray, x0: np.ndarray = x0, t: float = t, wk0: float = wk0) -> float:
            x = x0.copy()
            # log steps for the positive ones, steps of the box's width for c3, c4
            for k, zk in zip(free, z, strict=True):
                x[k] = x0[k] * math.exp(zk) if logs[k] else x0[k] + zk * (hi[k] - lo[k])
            r = judge(x)[0]
            if not np.isfinite(r[0]):
                return math.inf
            return float(r[0] / wk0 + 100.0 * max(0.0, r[2] / t - 1.0))

        res = scipy.optimize.minimize(
            cost,
            np.zeros(len(free)),
            method="Nelder-Mead",
            options={
                "maxfev": 150 * len(free),
                "xatol": 1e-4,
                "fatol": 1e-6,
                "initial_simplex": np.vstack([np.zeros(len(free)), 0.1 * np.eye(len(free))]),
            },
        )
        x = x0.copy()
        for k, zk in zip(free, res.x, strict=True):
            x[k] = x0[k] * math.exp(zk) if logs[k] else x0[k] + zk * (hi[k] - lo[k])
        x = _structured(x[None, :], structure)[0]
        r = judge(x)[0]
        if not (np.isfinite(r[0]) and r[2] <= t * (1 + 1e-9) and r[0] <= wk0):
            x, r = x0, R[feas[np.argmin(R[feas, 0])]]  # the search found nothing better
        found.append(
            {
                "tyre_target": float(t),
                "c1": float(x[0]),
                "c3": float(x[1]),
                "c4": float(x[2]),
                "K": float(x[3]),
                "L": float(x[4]),
                "wk_rms_body_acc": float(r[0]),
                "rms_susp_travel": float(r[1]),
                "rms_tyre_load_ratio": float(r[2]),
            }
        )
    return pd.DataFrame(found)


def _pick(values: Sequence[float], n: int) -> list[float]:
    """All of ``values`` for ``n >= len(values)``, else the middle one (a small study)."""
    v = list(values)
    return v if n >= len(v) else [v[len(v) // 2]]


def _front_spaces(params: QuarterCarParams, n: int, families: Sequence[str]) -> pd.DataFrame:
    """The sweep space of each family (``family_name`` column added)."""
    gains = cross(
        grid(K=list(np.geomspace(1.0, 60.0, n))), grid(L=[1.0, 5.0, 50.0]), grid(kst=[0.0])
    )
    S = list(np.geomspace(0.5, 20.0, n))
    wheel = math.sqrt(params.kt / params.mu)  # the wheel's natural frequency on its tyre
    # the searched families' RMS tyre-load bounds: across the LQ front's range
    tyre = list(np.geomspace(0.22, 1.0, max(2, n)))
    out = []
    for name in families:
        if name == "LQR":
            sp = cross(
                grid(controller=["lqr"]),
                grid(r_force=list(np.geomspace(1e-8, 1e-4, n))),
                grid(q_travel=[0.0, 1e4, 1e5]),
                grid(q_tyre=[0.0, 4e4, 4e5]),
            )
        elif name == "sky/ground":
            sp = cross(
                grid(controller=["hybrid"]),
                grid(c=list(np.geomspace(200.0, 1e4, n))),
                grid(alpha=list(np.linspace(0.0, 1.0, 5))),
            )
        elif name in ("SMC + DOB", "SMC travel"):
            shapes = ["linear", "tanh", "cubic"]
            if name == "SMC travel":
                shapes = ["travel", "travel-tanh", "travel-cubic"]
            sp = cross(grid(controller=["smc-dob"]), grid(family=shapes), grid(S=S), gains)
        elif name == "SMC travel-rate":
            sp = cross(grid(controller=["smc-dob"]), grid(family=["travel-rate"]), grid(S=S), gains)
        elif name == "SMC state, placed":
            rows = []
            for a in np.geomspace(0.5, 20.0, n):
                for zeta in (0.1, 0.3, 0.6):
                    pair = wheel * (-zeta + 1j * math.sqrt(1 - zeta**2))
                    d = sliding.place_surface([-a, pair, pair.conjugate()], params)
                    rows.append({"family": "state", "c1": d.c1, "c3": d.c3, "c4": d.c4})
            sp = cross(grid(controller=["smc-dob"]), pd.DataFrame(rows), gains)
        elif name == "SMC state, LQ":
            sp = cross(
                grid(controller=["smc-lq"]),
                grid(q_travel=_pick([1e3, 1e4, 1e5], n)),
                grid(q_tyre=_pick([4e3, 4e4, 4e5], n)),
                grid(r_force=list(np.geomspace(1e-8, 1e-4, max(2, n // 2)))),
                gains,
            )
        elif name in ("SMC state, searched", "SMC travel, searched", "SMC + DOB, searched"):
            structure = {"SMC state, searched": "state", "SMC travel, searched": "travel"}.get(
                name, "linear"
            )
            found = search_front(params, tyre, structure=structure, n_random=500 * n)
            cols = {"state": ["c1", "c3", "c4"], "travel": ["c1"], "linear": ["c1"]}[structure]
            sp = found[[*cols, "K", "L"]].copy()
            if structure != "state":
                sp = sp.rename(columns={"c1": "S"})
            sp.insert(0, "family", {"state": "state", "travel": "travel"}.get(structure, "linear"))
            sp.insert(0, "controller", "smc-dob")
            sp["kst"] = 0.0
        else:
            raise ParameterError(
                f"unknown front family {name!r}; expected some of {list(FRONT_FAMILIES)}."
            )
        sp = sp.copy()
        sp["family_name"] = name
        out.append(sp)
    return pd.concat(out, ignore_index=True)


#: The fronts' abscissae (what comfort is traded against, each minimised) and the column of
#: :func:`pareto_study` that marks a row on its family's front of Wk RMS against it: RMS
#: dynamic tyre load (1), RMS travel (m) and the actuator's mean positive mechanical power
#: ``u (x2 - x4)`` (W, :func:`~suspension_ctrl.equations.actuator_power`).
FRONT_OBJECTIVES: dict[str, str] = {
    "rms_tyre_load_ratio": "front_tyre",
    "rms_susp_travel": "front_travel",
    "mean_positive_power": "front_power",
}


def front_families(families: Sequence[str] | None = None) -> list[str]:
    """The :data:`FRONT_FAMILIES` names of ``families`` (all of them for None), checked.

    Raises
    ------
    ParameterError
        A name that is not a key of :data:`FRONT_FAMILIES` (the message lists them).

    Examples
    --------
    >>> front_families(["LQR", "SMC travel"])
    ['LQR', 'SMC travel']
    """
    names = list(FRONT_FAMILIES) if families is None else list(families)
    bad = [f for f in names if f not in FRONT_FAMILIES]
    if bad:
        raise ParameterError(
            f"unknown front families {bad}; expected some of {list(FRONT_FAMILIES)}."
        )
    return names


def pareto_study(
    params: QuarterCarParams | None = None,
    *,
    T: float = 20.0,
    n: int = 8,
    families: Sequence[str] | None = None,
    progress: bool = False,
) -> pd.DataFrame:
    """Comfort against tyre load and travel: LQR, sky/ground and every SMC + DOB surface family.

    The families are :data:`FRONT_FAMILIES`: LQR weightings, skyhook/groundhook hybrids,
    and SMC + DOB on the paper's surfaces ``s(x1) + x2``, on the travel ``s(x1 - x3) + x2``
    and the travel rate, and on state surfaces ``c1 x1 + x2 + c3 x3 + c4 x4`` designed by
    pole placement, as the LQ-optimal hyperplane of the LQ knobs (the ``smc-lq`` entry) and
    by a spectral search (:func:`search_front`), in linear, tanh and cubic shapes where
    they exist. Every design runs ``T`` s on ISO 8608 C at 20 m/s and on the two bumps,
    with the same plant, roads, metrics and no force limit, in one sweep (batch engine).

    Parameters
    ----------
    params : QuarterCarParams, optional
        Plant (default Lin & Kanellakopoulos).
    T : float
        Horizon, s.
    n : int
        Points per swept axis (the searched families: RMS tyre-load bounds).
    families : sequence of str, optional
        Names of :data:`FRONT_FAMILIES` (default: all).
    progress : bool
        Show a progress bar.

    Returns
    -------
    pandas.DataFrame
        One row per (design, road) with the swept columns (the designed surfaces' ``c1``,
        ``c3``, ``c4``), ``family_name``, the metrics (with the actuator's
        ``mean_positive_power``, W, and ``energy_per_km``), and ``front_travel`` /
        ``front_tyre`` / ``front_power``: whether the row is on its family's Pareto front of
        Wk RMS against RMS travel / RMS tyre load / mean positive power on its road
        (:data:`FRONT_OBJECTIVES`).

    Raises
    ------
    ParameterError
        An unknown family name.

    Examples
    --------
    >>> df = pareto_study(T=2.0, n=2, families=["LQR", "sky/ground", "SMC + DOB"])
    >>> sorted(set(df["family_name"]))
    ['LQR', 'SMC + DOB', 'sky/ground']
    """
    params = lin_kanellakopoulos() if params is None else params
    names = front_families(families)
    rds = [roads_mod.iso8608("C", 20.0, duration=T), roads_mod.two_bump(duration=T)]
    space = _front_spaces(params, n, names)
    label = space.pop("family_name").to_numpy()
    df = sweep(space, rds, params=params, T=T, progress=progress)
    df["family_name"] = label[df["design_id"].to_numpy(dtype=int)]  # the space's row
    for col in FRONT_OBJECTIVES.values():
        df[col] = False
    ok = df["status"] == "ok"
    for (_, _), sub in df[ok].groupby(["road", "family_name"]):
        for obj, col in FRONT_OBJECTIVES.items():
            df.loc[sub.index, col] = pareto_front(sub, ["wk_rms_body_acc", obj]).to_numpy()
    return df


def front_gap(
    df: pd.DataFrame,
    road: str,
    family: str = "SMC + DOB",
    against: str = "LQR",
    objective: str = "rms_tyre_load_ratio",
) -> pd.DataFrame:
    """How far ``family``'s front lies above ``against``'s: Wk RMS at the same ``objective``.

    For each front point of ``family`` on ``road``, the Wk RMS of ``against``'s front
    interpolated at the same ``objective`` value (NaN outside its range) and the ratio.
    ``objective`` is a key of :data:`FRONT_OBJECTIVES`; every front point carries its
    ``mean_positive_power`` (W) too.

    Raises
    ------
    ParameterError
        An ``objective`` that is not a key of :data:`FRONT_OBJECTIVES`.

    Examples
    --------
    >>> df = pareto_study(T=2.0, n=2, families=["LQR", "SMC + DOB"])
    >>> list(front_gap(df, "two_bump").columns)[-1]
    'ratio'
    """
    if objective not in FRONT_OBJECTIVES:
        raise ParameterError(
            f"front objective must be one of {list(FRONT_OBJECTIVES)}; received {objective!r}."
        )
    sub = df[(df["road"] == road) & df[FRONT_OBJECTIVES[objective]]]
    a = sub[sub["family_name"] == family].sort_values(objective)
    b = sub[sub["family_name"] == against].sort_values(objective)
    ref = np.interp(a[objective], b[objective], b["wk_rms_body_acc"], left=np.nan, right=np.nan)
    cols = dict.fromkeys([objective, "wk_rms_body_acc", "mean_positive_power"])
    out = a[[c for c in cols if c in a.columns]].copy()  # a table without power: without
    out[f"{against}_wk_rms_body_acc"] = ref
    out["ratio"] = out["wk_rms_body_acc"] / out[f"{against}_wk_rms_body_acc"]
    return out.reset_index(drop=True)


def front_gaps(
    df: pd.DataFrame,
    roads: Sequence[str] = ("isoC20", "two_bump"),
    objectives: Sequence[str] = ("rms_tyre_load_ratio", "rms_susp_travel"),
    family: str = "SMC + DOB",
    against: str = "LQR",
) -> pd.DataFrame:
    """:func:`front_gap`'s ratios summarised: one row per road and objective.

    Parameters
    ----------
    df : pandas.DataFrame
        A :func:`pareto_study` table.
    roads, objectives : sequence of str
        The roads and the abscissae (``rms_tyre_load_ratio``, 1, or ``rms_susp_travel``,
        m) of the fronts compared.
    family, against : str
        The two front families (``family_name`` values).

    Returns
    -------
    pandas.DataFrame
        ``road``, ``objective``, ``median``, ``min``, ``max`` of the ratio of ``family``'s
        Wk RMS to ``against``'s at equal abscissa, and ``points`` (front points with a
        ratio: those inside ``against``'s range).

    Examples
    --------
    >>> df = pareto_study(T=2.0, n=2, families=["LQR", "SMC + DOB"])
    >>> list(front_gaps(df, roads=["two_bump"]).columns)
    ['road', 'objective', 'median', 'min', 'max', 'points']
    """
    rows = []
    for road in roads:
        for obj in objectives:
            g = front_gap(df, road, family, against, objective=obj)["ratio"].dropna()
            rows.append(
                {
                    "road": road,
                    "objective": obj,
                    "median": float(g.median()),
                    "min": float(g.min()),
                    "max": float(g.max()),
                    "points": len(g),
                }
            )
    return pd.DataFrame(rows)


def front_summary(
    df: pd.DataFrame,
    roads: Sequence[str] = ("isoC20", "two_bump"),
    objectives: Sequence[str] = ("rms_tyre_load_ratio", "rms_susp_travel"),
    against: str = "LQR",
) -> pd.DataFrame:
    """Every family's front against ``against``'s: :func:`front_gaps` for each family.

    Parameters
    ----------
    df : pandas.DataFrame
        A :func:`pareto_study` table.
    roads, objectives : sequence of str
        As :func:`front_gaps`.
    against : str
        The reference family (``family_name``).

    Returns
    -------
    pandas.DataFrame
        One row per (family, road, objective): ``family``, ``road``, ``objective``,
        ``median``, ``min``, ``max``, ``points`` (NaN and 0 where no front point lies in
        ``against``'s range), ``lowest_wk`` (the least Wk RMS of the family's designs on
        the road, m/s^2: where its front ends), ``against_lowest_wk``,
        ``power_at_lowest_wk`` (the mean positive actuator power of that least-Wk design,
        W), ``median_power`` (the median mean positive power of the family's front points
        against ``objective``, W) and ``signals`` (what the family's law measures,
        :data:`FRONT_FAMILIES`).

    Examples
    --------
    >>> df = pareto_study(T=2.0, n=2, families=["LQR", "SMC + DOB"])
    >>> s = front_summary(df, roads=["two_bump"], objectives=["rms_tyre_load_ratio"])
    >>> s["family"].tolist()
    ['SMC + DOB']
    """
    ok = df[df["status"] == "ok"]
    rows = []
    for fam in dict.fromkeys(df["family_name"]):
        if fam == against:
            continue
        for road in roads:
            on = ok[ok["road"] == road]
            low = on.loc[on["family_name"] == fam, "wk_rms_body_acc"]
            ref_low = on.loc[on["family_name"] == against, "wk_rms_body_acc"]
            p_low = (
                on.loc[low.idxmin(), "mean_positive_power"]
                if len(low) and "mean_positive_power" in on
                else math.nan
            )
            for obj in objectives:
                gap = front_gap(df, road, fam, against, objective=obj)
                g = gap["ratio"].dropna()
                rows.append(
                    {
                        "family": fam,
                        "road": road,
                        "objective": obj,
                        "median": float(g.median()) if len(g) else math.nan,
                        "min": float(g.min()) if len(g) else math.nan,
                        "max": float(g.max()) if len(g) else math.nan,
                        "points": len(g),
                        "lowest_wk": float(low.min()) if len(low) else math.nan,
                        "against_lowest_wk": float(ref_low.min()) if len(ref_low) else math.nan,
                        "power_at_lowest_wk": float(p_low),
                        "median_power": float(gap["mean_positive_power"].median())
                        if len(gap) and "mean_positive_power" in gap
                        else math.nan,
                        "signals": ", ".join(FRONT_FAMILIES.get(fam, {}).get("signals", ())),
                    }
                )
    return pd.DataFrame(rows)


# --- semi-active rows (issue 22, item 2) ---------------------------------------------------


def semi_active_rows(
    result: CompareResult,
    actuator: Actuator | None = None,
    *,
    params: QuarterCarParams | None = None,
    T: float | None = None,
    u_max: float = math.inf,
) -> pd.DataFrame:
    """Each controller of a comparison clipped on a semi-active damper, beside its active
    row and passive.

    Every controller of ``result`` runs with its values on the comparison's roads on
    ``actuator`` (default :func:`~suspension_ctrl.hardware.variable_damper`), where it is
    clipped: the damper applies its demand where that is dissipative, otherwise the nearest
    force it can give (:func:`~suspension_ctrl.equations.clipped_damping`).

    Parameters
    ----------
    result : CompareResult
        From :func:`compare` (its active rows and values).
    actuator : Actuator, optional
        The semi-active device.
    params : QuarterCarParams, optional
        The plant ``compare`` ran (default Lin & Kanellakopoulos).
    T : float, optional
        Horizon, s (default: that of ``result``'s responses, else 10).
    u_max : float
        Force limit, N, as given to ``compare``.

    Returns
    -------
    pandas.DataFrame
        One row per (road, controller, ``device``): ``"active"`` (``result``'s row),
        ``"semi-active"``, and ``"passive"`` for the passive car; :data:`COMPARE_METRICS`
        and ``status``.

    Examples
    --------
    >>> from suspension_ctrl.controllers import controller
    >>> vals = {n: controller(n).validate() for n in ("passive", "skyhook")}
    >>> active = pd.DataFrame([{"controller": n, "road": "step", "status": "ok",
    ...     **dict.fromkeys(COMPARE_METRICS, 0.0)} for n in vals])
    >>> out = semi_active_rows(CompareResult(active, vals, {}, 0.0), T=0.5)
    >>> sorted(set(out["device"]))
    ['active', 'passive', 'semi-active']
    """
    act = variable_damper() if actuator is None else actuator
    params = lin_kanellakopoulos() if params is None else params
    if T is None:
        T = float(next(iter(result.responses.values())).time[-1]) if result.responses else 10.0
    rds = compare_roads(T)
    names = [n for n in result.values if n != "passive"]
    rows = []
    for r, road in enumerate(rds):
        if road.label not in set(result.table["road"]):
            continue
        tab = pd.concat(
            [
                controller_table(
                    n, result.values[n], params, u_max=u_max, road=r, hardware=Hardware(act)
                )
                for n in names
            ],
            ignore_index=True,
        )
        run = simulate_batch(tab, rds, T=T)
        for k, n in enumerate(names):
            m = run.metrics.iloc[k]
            rows.append(
                {
                    "controller": n,
                    "road": road.label,
                    "device": "semi-active",
                    **{c: float(m[c]) for c in COMPARE_METRICS},
                    "status": m["status"],
                }
            )
    keep = ["controller", "road", *COMPARE_METRICS, "status"]
    base = result.table[keep].copy()
    base["device"] = np.where(base["controller"] == "passive", "passive", "active")
    out = pd.concat([base, pd.DataFrame(rows)], ignore_index=True)
    order = {n: i for i, n in enumerate(result.values)}
    out["_o"] = out["controller"].map(order)
    out = out.sort_values(["road", "_o", "device"], kind="stable").drop(columns="_o")
    return out.reset_index(drop=True)


def semi_active_front(
    params: QuarterCarParams | None = None,
    *,
    T: float = 20.0,
    n: int = 8,
    families: Sequence[str] = ("LQR", "sky/ground"),
    actuator: Actuator | None = None,
) -> pd.DataFrame:
    """The fronts' designs clipped on a semi-active damper: their comfort and the damper's
    own power, on ISO 8608 C at 20 m/s.

    Every design :func:`pareto_study` sweeps for ``families`` (at ``n`` points per axis)
    runs ``T`` s clipped on ``actuator`` (default
    :func:`~suspension_ctrl.hardware.variable_damper`). On the power axis of the fronts a
    semi-active design is placed at the damper's own mechanical power ``F (x2 - x4)``
    (W), not at the metric ``mean_positive_power`` of the loop's ``u``: the variable
    damper's ``u = F + cs (x2 - x4)`` is its force beyond the passive damper it replaces
    (:func:`~suspension_ctrl.equations.damper_force`), the MR damper's ``u = F`` acts
    beside it. ``F v <= 0`` at every sample (the damper dissipates), so its mean positive
    part is 0 W up to the rounding of ``u - cs v``; the power a real damper's valve or
    coil draws (some 10 W) is not modelled.

    Parameters
    ----------
    params : QuarterCarParams, optional
        Plant (default Lin & Kanellakopoulos).
    T : float
        Horizon, s.
    n : int
        Points per swept axis, as in :func:`pareto_study`.
    families : sequence of str
        Names of :data:`FRONT_FAMILIES` (default LQR and sky/ground, the textbook clipped
        laws).
    actuator : Actuator, optional
        A semi-active damper (:data:`~suspension_ctrl.hardware.SEMI_ACTIVE`).

    Returns
    -------
    pandas.DataFrame
        One row per design: the space's columns, ``family_name`` (``"<family>,
        semi-active"``), ``road``, ``device`` (the damper's label), the metrics and
        ``status``, ``damper_power`` (the mean positive part of ``F v``, W),
        ``dissipation`` (``max(F v) / max |F v|``, <= 0 when the damper only dissipates)
        and ``front_power`` (on its family's Pareto front of Wk RMS against
        ``damper_power``).

    Raises
    ------
    ParameterError
        An actuator that is not semi-active, or an unknown family.

    Examples
    --------
    >>> df = semi_active_front(T=1.0, n=2, families=["sky/ground"])
    >>> sorted(set(df["family_name"])), bool((df["dissipation"] <= 1e-9).all())
    (['sky/ground, semi-active'], True)
    """
    params = lin_kanellakopoulos() if params is None else params
    act = variable_damper() if actuator is None else actuator
    if not isinstance(act, Actuator) or act.kind not in SEMI_ACTIVE:
        raise ParameterError(
            f"semi_active_front needs a semi-active damper, one of {list(SEMI_ACTIVE)}; "
            f"received {getattr(act, 'kind', act)!r}. Pass hardware.variable_damper() or "
            "hardware.mr_damper()."
        )
    names = front_families(families)
    road = roads_mod.iso8608("C", 20.0, duration=T)
    space = _front_spaces(params, n, names)
    label = space.pop("family_name").to_numpy()
    tab = space_to_table(space.reset_index(drop=True), 1, params=params, hardware=Hardware(act))
    run = simulate_batch(tab, [road], T=T, keep=["u", "x2", "x4"])
    cs_of: Any = params.cs  # a DamperVariation takes the time grid whole
    cs = cs_of(run.time) if callable(cs_of) else cs_of
    v = run.signals["x2"] - run.signals["x4"]
    # the damper's own force: the variable damper replaces the passive cs v, the MR beside it
    F = run.signals["u"] - (cs * v if act.kind == "variable-damper" else 0.0)
    pw = F * v
    out = pd.concat([space.reset_index(drop=True), run.metrics.reset_index(drop=True)], axis=1)
    out = out.loc[:, ~out.columns.duplicated()].copy()
    out["family_name"] = [f"{f}, semi-active" for f in label]
    out["road"] = road.label
    out["device"] = act.label
    out["damper_power"] = np.mean(np.maximum(pw, 0.0), axis=1)
    out["dissipation"] = np.max(pw, axis=1) / np.maximum(np.max(np.abs(pw), axis=1), 1e-300)
    out["front_power"] = False
    ok = out["status"] == "ok"
    for _, sub in out[ok].groupby("family_name"):
        front = pareto_front(sub, ["wk_rms_body_acc", "damper_power"])
        out.loc[sub.index, "front_power"] = front.to_numpy()
    return out
