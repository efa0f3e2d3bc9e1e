"""The batch engine's runner: :func:`simulate_batch`, the block scheduler and the road
samples it shares between chunks."""

from __future__ import annotations

import math
import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable, Sequence
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass, field
from typing import Any

import control as ct
import numba
import numpy as np
import pandas as pd
from scipy.optimize import newton

from .. import equations as eq
from .._validation import ParameterError, ParameterTypeError, check_positive
from ..components import LTI_SIZE, discretise_lti
from ..design import default_design
from ..hardware import (
    Hardware,
    Sampling,
    estimator_matrices,
    fastest_rate,
    first_order,
    hydraulic,
    variable_damper,
)
from ..metrics import energy_per_km, road_speed, wk_discrete
from ..params import DamperVariation, QuarterCarParams, lin_kanellakopoulos, realistic
from ..roads import Road, two_bump, warn_horizon
from ..surfaces import CubicSurface, TanhSurface
from .compile import _compile_lock, _vector_options
from .kernels import _BLOCKS, _hw_kernel
from .layout import (
    ACT_FIRST_ORDER,
    ACT_HYDRAULIC,
    ACT_IDEAL,
    ACT_MR_DAMPER,
    ACT_PARAMS,
    ACT_VARIABLE_DAMPER,
    COL,
    CONTACT_COLUMNS,
    CTRL_LTI,
    CTRL_PASSIVE,
    HW_IDX,
    LANES,
    METRICS,
    MODE_CUBIC,
    MODE_FIRST_ORDER,
    MODE_HYDRAULIC,
    MODE_IDEAL_SAMPLED,
    MODE_LINEAR,
    MODE_LTI,
    MODE_TANH,
    MODE_VARIABLE_DAMPER,
    SIGNALS,
    STATE_BOUND,
    STATUS,
    C,
)
from .table import _validate_table, controller_table, design_table

__all__ = [
    "BatchResult",
    "simulate_batch",
    "DEFAULT_STEP",
    "STEP_PER_RATE",
    "MAX_STEPS",
    "KERNELS",
    "precompile",
    "check_horizon",
]

#: Default RK4 step, s. Chosen so that x1 agrees with python-control's adaptive path at
#: tight tolerances to better than 1e-6 of its peak on the paper's roads (see tests and
#: benchmarks/batch_speed.py); the output grid ``dt`` must be a multiple of it.
DEFAULT_STEP = 5e-4


@dataclass
class BatchResult:
    """Output of :func:`simulate_batch`.

    Attributes
    ----------
    metrics : pandas.DataFrame
        One row per simulation: the metrics of :data:`~suspension_ctrl.metrics.METRIC_UNITS`
        and ``status`` (see :data:`STATUS`); metrics of a diverged row are NaN and its
        status says so.
    time : numpy.ndarray
        Output grid, s.
    signals : dict
        Requested trajectories, name -> array (simulations x time).

    Examples
    --------
    >>> from suspension_ctrl import roads
    >>> from suspension_ctrl.engine import design_table
    >>> res = simulate_batch(design_table(), [roads.bump()], T=0.5)
    >>> list(res.metrics["status"])
    ['ok']
    """

    metrics: pd.DataFrame
    time: np.ndarray
    signals: dict[str, np.ndarray] = field(default_factory=dict)

    def response(self, i: int, *, name: str | None = None) -> ct.TimeResponseData:
        """Row ``i``'s kept trajectories as a :class:`control.TimeResponseData`.

        Outputs are the signals passed in ``keep`` (SI units, names as in
        :func:`~suspension_ctrl.simulate.simulate`), so the plotting helpers take it.

        Parameters
        ----------
        i : int
            Row of the design table (position, from 0).
        name : str, optional
            System name for titles.

        Examples
        --------
        >>> from suspension_ctrl import roads
        >>> from suspension_ctrl.engine import design_table
        >>> res = simulate_batch(design_table(), [roads.bump()], T=0.5, keep=["x1", "u"])
        >>> r = res.response(0)
        >>> r.output_labels, r.outputs.shape
        (['x1', 'u'], (2, 501))
        """
        if not self.signals:
            raise ParameterError(
                "no trajectories were kept; call simulate_batch(..., "
                "keep=['x1', 'u', ...]) to get responses."
            )
        n = next(iter(self.signals.values())).shape[0]
        if not isinstance(i, (int, np.integer)) or not 0 <= i < n:
            raise ParameterError(f"row must be an integer in [0, {n}); received {i!r}.")
        labels = list(self.signals)
        return ct.TimeResponseData(
            self.time,
            np.stack([self.signals[k][i] for k in labels]),
            output_labels=labels,
            sysname=name or f"row{i}",
            issiso=False,
            title=name,
        )


def _choose_step(arr: np.ndarray, h: float, dt: float) -> float:
    """RK4 step: at most ``h``, dividing ``dt`` and every sample time, and at most
    :data:`STEP_PER_RATE` over the fastest actuator mode
    (:func:`~suspension_ctrl.hardware.fastest_rate`)."""
    rate = 0.0
    # an ideal actuator has no rate: only rows with one are read (np.unique over the
    # rows of a large table costs more than a short run)
    real = arr[arr[:, C.act_kind] != ACT_IDEAL]
    for row in np.unique(real[:, [COL[k] for k in _RATE_KEYS]], axis=0):
        rec = dict(zip(_RATE_KEYS, row, strict=True))
        rate = max(rate, fastest_rate(rec, rec["ms"], rec["mu"]))
    hmax = h if rate == 0.0 else min(h, STEP_PER_RATE / rate)
    n = max(1, math.ceil(dt / hmax - 1e-9))
    while True:
        hh = dt / n
        ts = arr[arr[:, C.ts] > 0, C.ts]
        m = ts / hh
        if np.all(np.abs(m - np.round(m)) <= 1e-9 * np.maximum(m, 1)):
            return hh
        n += 1
        if n > 8 * max(1, math.ceil(dt / hmax)):
            raise ParameterError(
                f"the sample times {sorted(set(ts.tolist()))[:4]} s and the "
                f"output grid dt = {dt} s have no common RK4 step near "
                f"{hmax:g} s; pick sample times that are whole multiples of "
                "dt/k (e.g. 1e-3, 2e-3, 0.02 with dt = 1e-3)."
            )


#: RK4 step times the fastest actuator rate. RK4 is stable to 2.8, but its error per step
#: grows as (h lambda)^5: measured on the hydraulic preset (lambda = 333 1/s) against
#: python-control at rtol 1e-11, x1 is off by 4.4e-5 of its peak at h lambda = 0.17,
#: 1.8e-6 at 0.083 and 3.4e-7 at 0.021; 0.03 keeps it below 1e-6.
STEP_PER_RATE = 0.03

#: Most RK4 steps of one run (the road is sampled at every half step).
MAX_STEPS = 20_000_000

_RATE_KEYS = ("act_kind", "ms", "mu", *ACT_PARAMS)  # what fastest_rate reads


def check_horizon(
    name: str,
    T: Any,
    *,
    hardware: Hardware | None = None,
    params: QuarterCarParams | None = None,
    dt: float = 1e-3,
) -> float:
    """A run's horizon as a float, refused before any work when the batch engine cannot run it.

    A study that tunes or designs before it simulates (the comparison, the report) calls
    this first, so that a horizon of 1e7 s is refused in a second rather than after minutes
    of work. The step is chosen as :func:`simulate_batch` chooses it: at most
    :data:`DEFAULT_STEP`, at most :data:`STEP_PER_RATE` over the hardware's fastest mode,
    dividing ``dt``; a run is at most :data:`MAX_STEPS` such steps.

    Parameters
    ----------
    name : str
        How the horizon is named in the message (a flag, ``"compare T"``).
    T : float
        Horizon, s.
    hardware : Hardware, optional
        The actuator the runs use; ideal when omitted.
    params : QuarterCarParams, optional
        The plant (its masses set a hydraulic actuator's oil-column mode).
    dt : float
        Output grid of the runs, s.

    Returns
    -------
    float
        ``T``.

    Raises
    ------
    ParameterError
        When ``T`` is not positive and finite, or needs more than :data:`MAX_STEPS` steps.

    Examples
    --------
    >>> check_horizon("T", 30)
    30.0
    >>> check_horizon("T", 1e7)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    suspension_ctrl._validation.ParameterError: T = 1e+07 s is longer ... pass at most 10000 s.
    """
    T = check_positive(name, T, unit="s")
    hmax = DEFAULT_STEP
    if hardware is not None:
        p = lin_kanellakopoulos() if params is None else params
        rate = fastest_rate(hardware.columns(), p.ms, p.mu)
        if rate > 0.0:
            hmax = min(hmax, STEP_PER_RATE / rate)
    h = dt / max(1, math.ceil(dt / hmax - 1e-9))
    longest = MAX_STEPS * h
    if T > longest:
        raise ParameterError(
            f"{name} = {T:g} s is longer than a run of the batch engine can be "
            f"({MAX_STEPS:.3g} RK4 steps of {h:.3g} s: {longest:.6g} s); pass at "
            f"most {longest:.6g} s."
        )
    return float(T)


def _discretise_sampled_lti(arr: np.ndarray) -> np.ndarray:
    """Rows with a sampled LTI controller get its exact ZOH ``(Ad, Bd)`` in place of ``(A, B)``."""
    rows = np.flatnonzero(
        (arr[:, C.ts] > 0) & (arr[:, C.use_ctrl] == CTRL_LTI) & (arr[:, C.lti_nc] > 0)
    )
    if rows.size == 0:
        return arr
    arr = arr.copy()
    blk = slice(C.lti_nc, C.lti0 + LTI_SIZE)
    cache: dict[bytes, np.ndarray] = {}
    for i in rows:
        key = arr[i, blk].tobytes() + arr[i, C.ts].tobytes()
        if key not in cache:
            cache[key] = discretise_lti(arr[i, blk], float(arr[i, C.ts]))
        arr[i, blk] = cache[key]
    return arr


def _statics(arr: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    ms, mu, k1s, k2s, kt, g = (arr[:, COL[k]] for k in ("ms", "mu", "k1s", "k2s", "kt", "g"))
    w = ms * g
    # spring_force(d) = -ms g has one real root (increasing cubic); vectorised Newton, the
    # same equation QuarterCarParams.delta0 solves one car at a time
    d0 = newton(
        lambda d: eq.spring_force(d, k1s, k2s) + w,
        -w / k1s,
        fprime=lambda d: eq.spring_stiffness(d, k1s, k2s),
        tol=1e-15,
        maxiter=100,
    )
    return np.asarray(d0, dtype=float), eq.tyre_static_deflection(ms, mu, kt, g)


def _kernel(
    P: np.ndarray,
    damp_idx: np.ndarray,
    threads: int,
    *args: Any,
    on_block: Callable[[int], None] | None = None,
) -> None:
    """Run the rows of ``P`` without hardware, block by block, on ``threads`` threads.

    ``args`` are the compiled functions' arguments after ``damp_idx``, from ``h`` to
    ``est``; each block is one task, so blocks of unequal cost balance out.
    ``on_block(n)`` is called in this thread after each block with its number of rows
    (padding excluded), for progress bars; on an interrupt the queued blocks are dropped.
    """
    tasks = [
        (
            _BLOCKS[mode],
            order,
            starts,
            b,
        )
        for mode, (order, starts) in _blocks(P, damp_idx).items()
        for b in range(starts.size - 1)
    ]
    delta0, xur, road_z, road_zd, cs_tab, *rest = args

    Task = tuple[Any, np.ndarray, np.ndarray, int]  # kernel, block order, starts, block

    def run(task: Task) -> Task:
        fn, order, starts, b = task
        fn(P, delta0, xur, road_z, road_zd, cs_tab, damp_idx, order, starts, *rest, b, b + 1)
        return task

    def done(task: Task) -> None:
        if on_block is not None:  # distinct rows: a short block is padded with repeats
            _, order, starts, b = task
            on_block(np.unique(order[starts[b] : starts[b + 1]]).size)

    first: dict[Any, Task] = {}
    for t in tasks:
        first.setdefault(t[0], t)
    for fn, t in first.items():
        if not fn.signatures:  # compiled (or loaded from the cache) by its first run
            with _compile_lock(fn.__name__), _vector_options():
                done(run(t))
            tasks.remove(t)
    if threads <= 1 or len(tasks) <= 1:
        for t in tasks:
            done(run(t))
        return
    pool = ThreadPoolExecutor(max_workers=threads)
    try:
        for f in as_completed([pool.submit(run, t) for t in tasks]):
            done(f.result())
    finally:  # on Ctrl-C: wait only for the running blocks, drop the queued ones
        pool.shutdown(wait=True, cancel_futures=True)


def _lane_mode(arr: np.ndarray) -> np.ndarray:
    """Each row's block mode (``MODE_*``), or -1 for the one-design hardware path (an
    actuator driven by a continuous dynamic LTI law or SMC on a nonlinear surface)."""
    ctrl, act = arr[:, C.use_ctrl], arr[:, C.act_kind]
    linear = (ctrl == CTRL_PASSIVE) | (arr[:, C.kind] == eq.SURF_LINEAR)
    mode = np.where(
        ctrl == CTRL_LTI, MODE_LTI, np.where(ctrl == CTRL_PASSIVE, MODE_LINEAR, arr[:, C.kind])
    )
    # with an actuator: SMC on a linear surface, passive, or a static LTI law (no states)
    lanes_ok = np.where(ctrl == CTRL_LTI, arr[:, C.lti_nc] == 0, linear)
    mode = np.where(
        act == ACT_FIRST_ORDER,
        np.where(lanes_ok, MODE_FIRST_ORDER, -1),
        np.where(act == ACT_HYDRAULIC, np.where(lanes_ok, MODE_HYDRAULIC, -1), mode),
    )
    mode = np.where(act == ACT_VARIABLE_DAMPER, np.where(lanes_ok, MODE_VARIABLE_DAMPER, -1), mode)
    # sampled data: between samples the plant and actuator see a held demand, whatever
    # the digital law (SMC on any surface, dynamic LTI), so every such row has lanes
    sampled = np.where(
        act == ACT_FIRST_ORDER,
        MODE_FIRST_ORDER,
        np.where(act == ACT_HYDRAULIC, MODE_HYDRAULIC, MODE_IDEAL_SAMPLED),
    )
    sampled = np.where(act == ACT_VARIABLE_DAMPER, MODE_VARIABLE_DAMPER, sampled)
    out = np.where(arr[:, C.ts] > 0, sampled, mode).astype(int)
    # the MR damper runs on the one-design path (continuous control only, for now)
    mr = act == ACT_MR_DAMPER
    if np.any(mr & (arr[:, C.ts] > 0)):
        ts = float(arr[mr & (arr[:, C.ts] > 0), C.ts][0])
        raise ParameterError(
            "the compiled engine runs the actuator mr-damper with continuous control only; "
            f"received a sample time of {ts:g} s. Run it with engine='python', or without "
            "sampling (no sample time)."
        )
    return np.where(mr, -1, out)


def _blocks(
    arr: np.ndarray, damp_idx: np.ndarray, lanes: int = LANES
) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """Group rows into blocks that cost alike: one mode (surface family, LTI order or
    actuator kind), one road, one damper shape, one set of actuator parameters, one
    sample time, one set of the plant's contact options.

    Every block has exactly ``lanes`` designs, a short one padded with copies of its last
    row (they recompute that row): every design then runs in the vector body of the lane
    loops, so its result does not depend on its position, the chunk size or the number
    of threads (a scalar remainder would round differently).

    Returns ``{mode: (order, starts)}``: block ``b`` of a mode is rows
    ``order[starts[b]:starts[b+1]]``.
    """
    ctrl = arr[:, C.use_ctrl]
    mode = _lane_mode(arr)
    nc = np.where(ctrl == CTRL_LTI, arr[:, C.lti_nc], 0)
    # an actuator's parameters are scalars of its block: one actuator per block
    actuator = np.zeros(arr.shape[0], dtype=np.int64)
    act = np.flatnonzero(mode >= MODE_FIRST_ORDER)
    if act.size:
        actuator[act] = (
            1 + np.unique(arr[np.ix_(act, HW_IDX)], axis=0, return_inverse=True)[1].ravel()
        )
    # the plant's contact options too: scalars of the hardware blocks (engine.kernels)
    cols = [COL[k] for k in CONTACT_COLUMNS]
    contact = np.unique(arr[:, cols], axis=0, return_inverse=True)[1].ravel()
    keys = np.stack(
        [
            mode,
            arr[:, C.road],
            damp_idx,
            nc,
            actuator,
            arr[:, C.ts],
            contact,
            ctrl,
            arr[:, C.use_obs],
        ]
    )
    out = {}
    for m in np.unique(mode).astype(int):
        sel = np.flatnonzero(mode == m)
        order = sel[np.lexsort(keys[::-1][:, sel])]
        group = keys[:7, order]
        cuts = np.flatnonzero(np.any(group[:, 1:] != group[:, :-1], axis=0)) + 1
        parts = []
        for g in np.split(order, cuts):
            pad = -g.size % lanes
            parts.append(np.concatenate([g, np.repeat(g[-1:], pad)]))
        padded = np.concatenate(parts).astype(np.int64)
        out[m] = (padded, np.arange(0, padded.size + 1, lanes, dtype=np.int64))
    return out


class _RoadCache:
    """Road samples by ``(roads, T, h, nsteps)``, least recently used first out.

    Bounded by entries and bytes (one entry larger than :attr:`max_bytes` is not kept),
    and safe to share between threads: sweeps and the classroom call
    :func:`simulate_batch` with the same roads chunk after chunk, from several threads.
    """

    def __init__(self, max_entries: int = 8, max_bytes: int = 256 * 2**20) -> None:
        self.max_entries, self.max_bytes = max_entries, max_bytes
        self._items: OrderedDict[Hashable, tuple[np.ndarray, np.ndarray]] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, key: Hashable) -> tuple[np.ndarray, np.ndarray] | None:
        with self._lock:
            val = self._items.get(key)
            if val is not None:
                self._items.move_to_end(key)
            return val

    def put(self, key: Hashable, val: tuple[np.ndarray, np.ndarray]) -> None:
        size = sum(a.nbytes for a in val)
        if size > self.max_bytes:
            return
        with self._lock:
            self._items[key] = val
            self._items.move_to_end(key)
            while (
                len(self._items) > self.max_entries
                or sum(a.nbytes for v in self._items.values() for a in v) > self.max_bytes
            ):
                self._items.popitem(last=False)

    def clear(self) -> None:
        with self._lock:
            self._items.clear()

    def __len__(self) -> int:
        with self._lock:
            return len(self._items)


_ROAD_CACHE = _RoadCache()


def _sample_roads(
    roads: tuple[Road, ...], T: float, h: float, nsteps: int
) -> tuple[np.ndarray, np.ndarray]:
    """z and zdot of each road at every half step; cached (sweeps call this per chunk).

    Roads that cannot be hashed are sampled at every call. The kernels only read the
    arrays, so one cached pair serves every caller.
    """
    key: Hashable | None = (roads, T, h, nsteps)
    try:
        hash(key)
    except TypeError:
        key = None
    if key is not None:
        hit = _ROAD_CACHE.get(key)
        if hit is not None:
            return hit
    t_half = np.arange(2 * nsteps + 1) * (h / 2.0)
    rz = np.empty((len(roads), t_half.size))
    rzd = np.empty_like(rz)
    for j, road in enumerate(roads):
        zz = road(t_half)
        rz[j], rzd[j] = zz[0], zz[1]
    if key is not None:
        _ROAD_CACHE.put(key, (rz, rzd))
    return rz, rzd


def simulate_batch(
    table: pd.DataFrame,
    roads: Road | Sequence[Road],
    *,
    T: float = 5.0,
    h: float = DEFAULT_STEP,
    dt: float = 1e-3,
    keep: Sequence[str] = (),
    state_bound: Sequence[float] = STATE_BOUND,
    substeps: int = 16,
    chunk_size: int = 4096,
    on_progress: Callable[[int], None] | None = None,
) -> BatchResult:
    """Simulate every row of a design table on its road with the compiled RK4 kernel.

    Parameters
    ----------
    table : pandas.DataFrame
        From :func:`design_table` (or :mod:`suspension_ctrl.sweep`): columns
        :data:`COLUMNS`, SI units.
    roads : Road or sequence of Road
        Roads indexed by the table's ``road`` column.
    T : float
        Horizon, s.
    h : float
        Largest RK4 step, s (default :data:`DEFAULT_STEP`). With an actuator the step is
        cut to at most :data:`STEP_PER_RATE` over its fastest mode (hydraulic preset: the
        spool, 333 1/s, and the oil column's stiffness against the masses, 322 1/s, give
        83 us with ``dt = 1 ms``) and to divide every sample time; see
        :func:`~suspension_ctrl.hardware.fastest_rate`.
    dt : float
        Output grid, s; a multiple of ``h``. Metrics are computed on it, as
        :func:`~suspension_ctrl.metrics.evaluate` does on a :func:`simulate` response.
    keep : sequence of str
        Trajectories to return, from ``x1, x2, x3, x4, dhat, u, body_acc, susp_travel,
        tyre_force``. Default none (memory stays O(chunk)).
    state_bound : sequence of 4 floats
        Bounds on ``|x1|`` (m), ``|x2|`` (m/s), ``|x3|`` (m), ``|x4|`` (m/s); a row that
        leaves them is stopped and flagged ``diverged (state bound)``. Default
        :data:`STATE_BOUND`.
    substeps : int
        A step across a kink of ``sat(sigma/phi)`` is redone in this many substeps
        (RK4 loses two orders at a kink); 1 disables it.
    chunk_size : int
        Rows per kernel call.
    on_progress : callable, optional
        ``on_progress(n)`` after every ``n`` rows finished (a block of lanes, or one kernel
        call of the one-design hardware path), in the calling thread: for progress bars.

    Returns
    -------
    BatchResult

    Examples
    --------
    >>> from suspension_ctrl import roads
    >>> from suspension_ctrl.design import default_design
    >>> from suspension_ctrl.engine import design_table
    >>> tab = design_table([default_design()] * 2, controller=["smc-dob", "passive"])
    >>> res = simulate_batch(tab, roads.two_bump(), T=1.0)
    >>> bool(res.metrics.loc[0, "peak_x1"] < res.metrics.loc[1, "peak_x1"])
    True
    """
    roads = [roads] if isinstance(roads, Road) else list(roads)
    if not roads or not all(isinstance(r, Road) for r in roads):
        raise ParameterTypeError(f"roads must be Road objects; received {roads!r}.")
    arr = _validate_table(table, len(roads))
    T = check_positive("simulate_batch T", T, unit="s")
    for r in roads:
        warn_horizon(r, T)
    h = check_positive("simulate_batch h", h, unit="s")
    dt = check_positive("simulate_batch dt", dt, unit="s")
    decim = int(round(dt / h))
    if decim < 1 or abs(decim * h - dt) > 1e-9 * dt:
        raise ParameterError(
            f"dt ({dt} s) must be a whole multiple of h ({h} s); e.g. "
            f"h = {dt / max(1, round(dt / h))} s."
        )
    h = _choose_step(arr, h, dt)
    decim = int(round(dt / h))
    nsteps = int(round(T / dt)) * decim
    if nsteps > MAX_STEPS:
        # an ideal actuator has no mode to slow down: only T and the step are left to change
        fix = (
            "the step follows the fastest actuator mode "
            f"({STEP_PER_RATE} / rate). Lower the actuator's bandwidth (an ideal actuator "
            "is the limit of a fast one) or T."
            if np.any(arr[:, C.act_kind] != ACT_IDEAL)
            else f"Shorten T (at most {MAX_STEPS * h:.4g} s at this step) or raise dt (the "
            "step is at most dt/2 and DEFAULT_STEP)."
        )
        raise ParameterError(
            f"{nsteps:.3g} RK4 steps of {h:.3g} s for T = {T} s exceed {MAX_STEPS:.0e}: {fix}"
        )
    arr = _discretise_sampled_lti(arr)
    est_mat = np.zeros((arr.shape[0], 6))
    ests = np.flatnonzero(arr[:, C.est] != 0)
    if ests.size:
        keys, inv = np.unique(arr[ests][:, [COL["w_hp"], C.ts]], axis=0, return_inverse=True)
        mats = np.array([estimator_matrices(w, ts) for w, ts in keys])
        est_mat[ests] = mats[inv.ravel()]
    unknown = [k for k in keep if k not in SIGNALS]
    if unknown:
        raise ParameterError(f"unknown signal(s) {unknown} in keep; choose from {SIGNALS}.")
    bound = np.asarray(state_bound, dtype=float)
    if bound.shape != (4,) or not np.all(bound > 0):
        raise ParameterError(
            f"state_bound must be 4 positive numbers (m, m/s, m, m/s); received {state_bound!r}."
        )
    t_half = np.arange(2 * nsteps + 1) * (h / 2.0)
    rz, rzd = _sample_roads(tuple(roads), float(T), float(h), nsteps)
    # cs(t) / c0 of each distinct damper shape, from DamperVariation itself (one formula);
    # the kernel scales it by the row's c0, so a sweep over the mean damping adds no table
    damp_cols = [COL[k] for k in ("amp", "freq", "phase")]
    dampers, damp_idx = np.unique(arr[:, damp_cols], axis=0, return_inverse=True)
    cs_tab = np.empty((dampers.shape[0], t_half.size))
    for j, (amp, freq, phase) in enumerate(dampers):
        cs_tab[j] = DamperVariation(1.0, amp, freq, phase)(t_half)
    damp_idx = np.ascontiguousarray(damp_idx.ravel().astype(np.int64))
    Ad, Bd, Cd, Dd = wk_discrete(decim * h)
    delta0, xur = _statics(arr)
    n = arr.shape[0]
    nout = nsteps // decim + 1
    metrics = np.empty((n, len(METRICS)))
    status = np.zeros(n, dtype=np.int64)
    keep_idx = np.array([SIGNALS.index(k) for k in keep], dtype=np.int64)
    traj_all = np.empty((n, len(keep), nout) if keep else (0, 0, 0))
    hw_rows = _lane_mode(arr) < 0  # the one-design hardware path
    threads = numba.get_num_threads()
    for lo in range(0, n, chunk_size):
        hi = min(n, lo + chunk_size)
        # the one-design hardware path is its own compiled kernel, compiled only when used
        for hw, rows in (
            (False, np.flatnonzero(~hw_rows[lo:hi]) + lo),
            (True, np.flatnonzero(hw_rows[lo:hi]) + lo),
        ):
            if rows.size == 0:
                continue
            m_out = np.empty((rows.size, metrics.shape[1]))
            s_out = np.zeros(rows.size, dtype=np.int64)
            traj = np.empty((rows.size, len(keep), nout)) if keep else np.empty((1, 0, 1))
            P = np.ascontiguousarray(arr[rows])
            args = (Ad, Bd, Cd, Dd, bound, m_out, s_out, traj, keep_idx)
            if hw:
                # dynamic scheduling in small blocks: rows differ in cost (actuator, rate)
                with numba.parallel_chunksize(16):
                    _hw_kernel(
                        P,
                        delta0[rows],
                        xur[rows],
                        rz,
                        rzd,
                        cs_tab,
                        damp_idx[rows],
                        h,
                        nsteps,
                        decim,
                        int(substeps),
                        *args,
                    )
                if on_progress is not None:
                    on_progress(rows.size)
            else:
                _kernel(
                    P,
                    damp_idx[rows],
                    threads,
                    delta0[rows],
                    xur[rows],
                    rz,
                    rzd,
                    cs_tab,
                    h,
                    nsteps,
                    decim,
                    int(substeps),
                    *args,
                    est_mat[rows],
                    on_block=on_progress,
                )
            metrics[rows], status[rows] = m_out, s_out
            if keep:
                traj_all[rows] = traj
    # energy per km: the reducer's mean positive power over each row's road speed (NaN on a
    # road given in time), metrics.energy_per_km as evaluate() applies it
    pos, ekm = METRICS.index("mean_positive_power"), METRICS.index("energy_per_km")
    for j, road in enumerate(roads):
        on = arr[:, C.road] == j
        metrics[on, ekm] = energy_per_km(metrics[on, pos], road_speed(road))
    df = pd.DataFrame(metrics, columns=METRICS, index=table.index)
    df["status"] = [STATUS[int(s)] for s in status]
    signals = {k: traj_all[:, j, :] for j, k in enumerate(keep)} if keep else {}
    return BatchResult(df, np.arange(nout) * dt, signals)


def _kernel_example(name: str, contact: bool = False) -> pd.DataFrame:
    """A one-row table that runs on kernel ``name`` of :data:`KERNELS`; with ``contact``,
    on the plant with the unilateral tyre and end stops (its lanes kernel with them)."""
    d = default_design()
    p = realistic() if contact else None
    if name == "tanh":
        return design_table(d.replace(surface=TanhSurface(5.0, 15.0, 0.01)), params=p)
    if name == "cubic":
        return design_table(d.replace(surface=CubicSurface(5.0, 1e4)), params=p)
    if name == "lti":
        return controller_table("skyhook", None, p)
    if name == "first_order":
        return design_table(d, hardware=Hardware(first_order(60.0)), params=p)
    if name == "hydraulic":
        return design_table(d, hardware=Hardware(hydraulic()), params=p)
    if name == "variable_damper":
        return design_table(d, hardware=Hardware(variable_damper()), params=p)
    if name == "ideal_sampled":
        return design_table(d, hardware=Hardware(sampling=Sampling(1e-3)), params=p)
    if name == "one_design":
        return controller_table("hinf", None, p, hardware=Hardware(first_order(60.0)))
    return design_table(d, params=p)


# kernel name -> its block mode (-1: the one-design hardware path)
_KERNEL_MODES = {
    "linear": MODE_LINEAR,
    "tanh": MODE_TANH,
    "cubic": MODE_CUBIC,
    "lti": MODE_LTI,
    "first_order": MODE_FIRST_ORDER,
    "hydraulic": MODE_HYDRAULIC,
    "ideal_sampled": MODE_IDEAL_SAMPLED,
    "variable_damper": MODE_VARIABLE_DAMPER,
    "one_design": -1,
}
#: The batch engine's compiled kernels: the lane modes (SMC on a linear, tanh or cubic
#: surface; an LTI controller; a first-order or hydraulic actuator; an ideal actuator under
#: a sampled-data controller) and the one-design hardware path.
KERNELS = tuple(_KERNEL_MODES)


def precompile(kernels: str | Sequence[str] | None = None) -> list[str]:
    """Compile the batch engine's kernels now, or load them from numba's cache.

    Each kernel compiles when first used (20-60 s each, about 3 minutes for all of them
    on two processes; once per copy of the package, or once per version under
    ``NUMBA_CACHE_DIR``: :func:`~suspension_ctrl.engine.compile.cache_on_sources`).
    Calling this before a study, a class or a set of workers moves that cost to a moment
    of your choosing; two processes that precompile different kernels at once compile in
    parallel and then load each other's caches.

    Parameters
    ----------
    kernels : str or sequence of str, optional
        A name from :data:`KERNELS`, or several; all of them by default.

    Returns
    -------
    list of str
        The kernels made ready, in the order given.

    Examples
    --------
    >>> precompile(["linear"])
    ['linear']
    """
    if kernels is not None and not isinstance(kernels, str | Sequence):
        raise ParameterTypeError(
            f"kernels must be a name or a sequence of names from "
            f"{list(KERNELS)}; received {type(kernels).__name__}."
        )
    names = list(KERNELS if kernels is None else [kernels] if isinstance(kernels, str) else kernels)
    unknown = [k for k in names if k not in KERNELS]
    if unknown:
        raise ParameterError(f"unknown kernel(s) {unknown}; choose from {list(KERNELS)}.")
    road = two_bump()
    for name in names:
        # one kernel per mode serves the plant with and without contact options
        simulate_batch(_kernel_example(name), road, T=2e-3)
    return names
