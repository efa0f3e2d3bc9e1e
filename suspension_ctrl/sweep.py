"""SMCDesign sweeps on the batch engine: spaces, executors, checkpoints, the surface study.

A *space* is a pandas DataFrame, one row per design, whose columns name what varies
(anything not named comes from ``base_params`` / ``base_design``):

=================  ========================================================  ===========
column             meaning                                                   unit
=================  ========================================================  ===========
family             surface family: ``linear``, ``tanh`` or ``cubic``         --
S                  surface slope (far-field slope for ``tanh``)              1/s
S0                 ``tanh`` slope at rest                                    1/s
width              ``tanh`` transition deflection                            m
S3                 ``cubic`` coefficient                                     1/(s m^2)
K, kst, phi        reaching gain, switching gain, boundary layer             1/s, m/s^2, m/s
L, l3              observer gain ``p = L sigma + l3 sigma^3``                1/s, s/m^2
u_max              actuator limit                                            N
controller         a name of :data:`~suspension_ctrl.controllers.REGISTRY`   --
(parameters)       any controller's parameter (``c_sky``, ``q_travel``, ...:  SI
                   :data:`~suspension_ctrl.controllers.PARAMETERS`)
ms_scale           true sprung mass / base (plant uncertainty)               1
mu_scale           true unsprung mass / base                                 1
k1s_scale          true spring stiffness / base                              1
cs_scale           true damper (mean) / base                                 1
nominal_ms_scale   controller's belief of ms / base                          1
=================  ========================================================  ===========
"""

from __future__ import annotations

import concurrent.futures as cf
import hashlib
import json
import math
import os
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from scipy.stats import qmc
from tqdm.auto import tqdm

from . import equations as eq
from ._validation import ParameterError, ParameterTypeError, check_positive
from .batch import (
    COLUMNS,
    CTRL_LTI,
    CTRL_PASSIVE,
    CTRL_SMC,
    DEFAULT_STEP,
    encode_lti,
    simulate_batch,
)
from .components import Param
from .controllers import PARAMETERS, REGISTRY
from .design import SMCDesign, default_design
from .hardware import ACTUATORS, HW_COLUMNS, SAMPLING_PARAMS, SENSOR_PARAMS, Hardware
from .params import QuarterCarParams, lin_kanellakopoulos
from .roads import Road

__all__ = [
    "SPACE_COLUMNS",
    "PLANT_SCALES",
    "HW_PARAMS",
    "grid",
    "explicit",
    "random_space",
    "latin_hypercube",
    "cross",
    "space_to_table",
    "sweep",
    "pareto_front",
    "surface_study",
    "study_roads",
    "study_findings",
    "MC_RANGES",
    "robustness_mc",
    "mc_summary",
]

#: Plant-uncertainty columns: ratios of the truth (or the belief) to the base plant.
PLANT_SCALES: dict[str, Param] = {k: Param(k, "1", 1.0, lo=0.0, lo_open=True, doc=doc)
                                  for k, doc in (
    ("ms_scale", "ratio of the true sprung mass to the base plant's"),
    ("mu_scale", "ratio of the true unsprung mass to the base plant's"),
    ("k1s_scale", "ratio of the true spring stiffness to the base plant's"),
    ("cs_scale", "ratio of the true mean damping to the base plant's"),
    ("nominal_ms_scale", "ratio of the controller's belief of ms to the base plant's"))}

#: Hardware parameters a space may vary (actuator, force loop, sample time, sensors).
HW_PARAMS: dict[str, Param] = {k: p for a in ACTUATORS.values() for k, p in a.params.items()}
HW_PARAMS.update(SAMPLING_PARAMS)
HW_PARAMS.update(SENSOR_PARAMS)

#: Every column a space may have, generated from the declarations.
SPACE_COLUMNS = ("family", "controller", "actuator", *PARAMETERS, *PLANT_SCALES, *HW_PARAMS)
_FAMILY = {"linear": eq.SURF_LINEAR, "tanh": eq.SURF_TANH, "cubic": eq.SURF_CUBIC}


# ---- spaces --------------------------------------------------------------------------------
def _check_columns(df: pd.DataFrame) -> pd.DataFrame:
    unknown = [c for c in df.columns if c not in SPACE_COLUMNS]
    if unknown:
        raise ParameterError(f"unknown space column(s) {unknown}; expected some of "
                             f"{list(SPACE_COLUMNS)}.")
    return df.reset_index(drop=True)


def grid(**axes: Sequence[Any]) -> pd.DataFrame:
    """Full-factorial space: every combination of the given axis values.

    Examples
    --------
    >>> grid(S=[2.0, 5.0], phi=[0.02, 0.05, 0.1]).shape
    (6, 2)
    """
    if not axes:
        raise ParameterError("grid needs at least one axis, e.g. grid(S=[2, 5, 10]).")
    index = pd.MultiIndex.from_product([list(v) for v in axes.values()], names=list(axes))
    return _check_columns(index.to_frame(index=False))


def explicit(rows: Sequence[Mapping[str, Any]]) -> pd.DataFrame:
    """Space from an explicit list of designs.

    Parameters
    ----------
    rows : sequence of mapping
        One dict of space columns per design; missing keys take the base values.

    Examples
    --------
    >>> explicit([{"S": 5.0}, {"S": 8.0, "K": 20.0}])["K"].isna().tolist()
    [True, False]
    """
    return _check_columns(pd.DataFrame(list(rows)))


def random_space(n: int, seed: int, **ranges: tuple[float, float]) -> pd.DataFrame:
    """``n`` designs drawn uniformly and independently in the given ``(low, high)`` ranges.

    Examples
    --------
    >>> random_space(4, seed=1, ms_scale=(0.8, 1.2)).shape
    (4, 1)
    """
    rng = np.random.default_rng(seed)
    return _check_columns(pd.DataFrame({k: rng.uniform(lo, hi, n) for k, (lo, hi) in
                                        _check_ranges(ranges).items()}))


def latin_hypercube(n: int, seed: int, **ranges: tuple[float, float]) -> pd.DataFrame:
    """``n`` designs from a seeded Latin hypercube (:class:`scipy.stats.qmc.LatinHypercube`).

    Examples
    --------
    >>> d = latin_hypercube(10, seed=0, S=(2.0, 20.0), ms_scale=(0.8, 1.2))
    >>> sorted(((d["S"] - 2.0) // 1.8).astype(int).tolist()) == list(range(10))  # 1 per stratum
    True
    """
    ranges = _check_ranges(ranges)
    sample = qmc.LatinHypercube(d=len(ranges), seed=seed).random(n)
    lo = np.array([r[0] for r in ranges.values()])
    hi = np.array([r[1] for r in ranges.values()])
    return _check_columns(pd.DataFrame(qmc.scale(sample, lo, hi), columns=list(ranges)))


def _check_ranges(ranges: Mapping[str, Any]) -> dict[str, tuple[float, float]]:
    out = {}
    for k, v in ranges.items():
        try:
            lo, hi = float(v[0]), float(v[1])
        except (TypeError, ValueError, IndexError):
            raise ParameterError(f"range {k} must be (low, high); received {v!r}.") from None
        if not (math.isfinite(lo) and math.isfinite(hi) and hi > lo):
            raise ParameterError(f"range {k} must have finite low < high; received {v!r}.")
        out[k] = (lo, hi)
    if not out:
        raise ParameterError("give at least one range, e.g. S=(2, 20).")
    return out


def cross(*spaces: pd.DataFrame) -> pd.DataFrame:
    """Cartesian product of spaces (e.g. a design grid x a mass Monte Carlo).

    Examples
    --------
    >>> cross(grid(S=[2.0, 5.0]), random_space(3, 0, ms_scale=(0.8, 1.2))).shape
    (6, 2)
    """
    out = spaces[0]
    for s in spaces[1:]:
        out = out.merge(s, how="cross")
    return _check_columns(out)


# ---- space -> kernel table -----------------------------------------------------------------
def space_to_table(space: pd.DataFrame, n_roads: int, *,
                   base_params: QuarterCarParams | None = None,
                   base_design: SMCDesign | None = None,
                   hardware: Hardware | None = None) -> pd.DataFrame:
    """Kernel table (:data:`~suspension_ctrl.batch.COLUMNS`) for every (design, road).

    Rows are ordered design-major: row ``i * n_roads + j`` is design ``i`` on road ``j``.

    Parameters
    ----------
    space : pandas.DataFrame
        The designs (see the module docstring for its columns).
    n_roads : int
        Number of roads.
    base_params : QuarterCarParams, optional
        Plant for whatever the space does not vary (default preset; its damper must be a
        float or :class:`~suspension_ctrl.params.DamperVariation`).
    base_design : SMCDesign, optional
        SMCDesign for whatever the space does not vary (default design).
    hardware : Hardware, optional
        Actuator, sampling and sensors for whatever the space does not vary (an
        ``actuator`` column names the kind; ``w``, ``tau``, ``ts``, ``noise_*`` ... columns
        set their values; ``ts = 0`` is continuous control).

    Examples
    --------
    >>> space_to_table(grid(S=[2.0, 5.0]), 3).shape[0]
    6
    """
    if not isinstance(space, pd.DataFrame):
        raise ParameterTypeError(f"space must be a pandas DataFrame (grid(), explicit(), ...); "
                                 f"received {type(space).__name__}.")
    space = _check_columns(space)
    p = lin_kanellakopoulos() if base_params is None else base_params
    d = default_design() if base_design is None else base_design
    n = len(space)
    if n == 0:
        raise ParameterError("the space is empty; give at least one design.")

    def col(name: str, default: Any) -> np.ndarray:
        if name in space.columns:
            v = space[name].to_numpy()
            if v.dtype == object:
                v = np.where(pd.isna(v), default, v)
            else:
                v = np.where(np.isnan(v.astype(float)), default, v.astype(float))
            return v
        return np.full(n, default)

    kind0, a0, b0, c0 = d.surface.code
    fam_default = {v: k for k, v in _FAMILY.items()}[kind0]
    family = col("family", fam_default)
    bad = sorted(set(family) - set(_FAMILY))
    if bad:
        raise ParameterError(f"unknown surface family {bad}; expected {sorted(_FAMILY)}.")
    kind = np.array([_FAMILY[f] for f in family], dtype=float)
    S = col("S", a0).astype(float)
    a = S
    # a tanh row without S0 is 3x steeper at rest than far out (or the base design's S0)
    s0 = col("S0", np.nan).astype(float)
    s0 = np.where(np.isnan(s0), b0 if kind0 == eq.SURF_TANH else 3.0 * S, s0)
    s3 = col("S3", b0 if kind0 == eq.SURF_CUBIC else 4e4).astype(float)
    b = np.where(kind == eq.SURF_TANH, s0, np.where(kind == eq.SURF_CUBIC, s3, 0.0))
    c = np.where(kind == eq.SURF_TANH, col("width", c0 if kind0 == eq.SURF_TANH else 0.01),
                 1.0)
    ctrl = col("controller", "smc-dob")
    badc = sorted(set(ctrl) - set(REGISTRY))
    if badc:
        raise ParameterError(f"unknown controller {badc} in the space's controller column; "
                             f"expected some of {list(REGISTRY)}.")
    # every declared column checked by its declaration, the same rule as the objects'
    for name in space.columns:
        rule = PARAMETERS.get(name) or PLANT_SCALES.get(name) or HW_PARAMS.get(name)
        if name == "ts":
            rule = None  # 0 means continuous; the kernel table checks ts > 0 elsewhere
        if rule is not None:
            v = pd.to_numeric(space[name], errors="coerce").to_numpy(dtype=float)
            rule.check_column(v[~np.isnan(v)], name)
    damper = p.damper
    tab = pd.DataFrame({
        "ms": p.ms * col("ms_scale", 1.0), "mu": p.mu * col("mu_scale", 1.0),
        "k1s": p.k1s * col("k1s_scale", 1.0), "k2s": np.full(n, p.k2s),
        "kt": np.full(n, p.kt), "ct": np.full(n, p.ct), "g": np.full(n, p.g),
        "c0": damper.c0 * col("cs_scale", 1.0), "amp": np.full(n, damper.amplitude),
        "freq": np.full(n, damper.freq), "phase": np.full(n, damper.phase),
        "gm": 1.0 / (p.ms * col("nominal_ms_scale", 1.0)),
        "kind": kind, "a": a, "b": b.astype(float), "c": c.astype(float),
        "K": col("K", d.K), "kst": col("kst", d.kst), "phi": col("phi", d.phi),
        "u_max": col("u_max", d.u_max), "l1": col("L", d.gain.l1), "l3": col("l3", d.gain.l3),
        "use_ctrl": np.array([{"passive": CTRL_PASSIVE, "smc": CTRL_SMC, "lti": CTRL_LTI}[
            REGISTRY[c].kind] for c in ctrl], dtype=float),
        "use_obs": np.array([bool(REGISTRY[c].observer) for c in ctrl], dtype=float),
    })
    lti = np.zeros((n, len(COLUMNS) - COLUMNS.index("lti_nc")))
    nominal_scale = col("nominal_ms_scale", 1.0).astype(float)
    cache: dict[tuple, np.ndarray] = {}
    for i in np.flatnonzero(tab["use_ctrl"].to_numpy() == CTRL_LTI):
        c = REGISTRY[ctrl[i]]
        values = {k: float(space.at[i, k]) for k in c.params
                  if k in space.columns and not pd.isna(space.at[i, k])}
        key = (c.name, tuple(sorted(values.items())), nominal_scale[i])
        if key not in cache:  # LQR and H-infinity are designed on the controller's belief
            law = c.lti(values, p.replace(ms=p.ms * nominal_scale[i]))
            cache[key] = encode_lti(law.A, law.B, law.C, law.D)
        lti[i, :cache[key].size] = cache[key]
    hw_cols = (Hardware() if hardware is None else hardware).columns()
    first_hw = COLUMNS.index(HW_COLUMNS[0]) - COLUMNS.index("lti_nc")
    lti[:, first_hw:] = np.array(list(hw_cols.values()))
    for name in space.columns:
        if name in hw_cols:
            lti[:, first_hw + HW_COLUMNS.index(name)] = col(name, hw_cols[name]).astype(float)
    if "actuator" in space.columns:
        kinds = col("actuator", "ideal")
        bad = sorted(set(kinds) - set(ACTUATORS))
        if bad:
            raise ParameterError(f"unknown actuator {bad} in the space's actuator column; "
                                 f"expected some of {list(ACTUATORS)}.")
        lti[:, first_hw] = [ACTUATORS[k].code for k in kinds]
    tab = pd.concat([tab, pd.DataFrame(lti, columns=COLUMNS[COLUMNS.index("lti_nc"):])],
                    axis=1)
    tab = tab.loc[tab.index.repeat(n_roads)].reset_index(drop=True)
    tab["road"] = np.tile(np.arange(n_roads), n)
    return tab[COLUMNS]


# ---- running -------------------------------------------------------------------------------
def _validate_space(space: pd.DataFrame, n_roads: int, build: dict[str, Any]) -> None:
    """Every design of ``space`` checked before any work, in bounded memory: the kernel
    table is built (and validated, as :func:`~suspension_ctrl.batch.simulate_batch` does)
    in slices and dropped."""
    from .batch import _validate_table

    step = 20_000
    for lo in range(0, len(space), step):
        _validate_table(space_to_table(space.iloc[lo:lo + step].reset_index(drop=True),
                                       n_roads, **build), n_roads)
def _run_chunk(space: pd.DataFrame, roads: list[Road], settings: dict[str, Any],
               threads: int | None, build: dict[str, Any]) -> pd.DataFrame:
    """Metrics of a chunk of designs on every road; its kernel table is built here, so a
    sweep holds one chunk's table at a time and ships only designs to workers."""
    if threads is not None:
        import numba

        numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
    table = space_to_table(space.reset_index(drop=True), len(roads), **build)
    return simulate_batch(table, roads, **settings).metrics


def _spec_hash(space: pd.DataFrame, roads: list[Road], settings: dict[str, Any],
               base_params: Any, base_design: Any, chunk_size: int) -> str:
    h = hashlib.sha256()
    h.update(pd.util.hash_pandas_object(space.astype(str), index=True).values.tobytes())
    h.update(repr(list(space.columns)).encode())
    h.update(repr([repr(r) for r in roads]).encode())
    h.update(repr(sorted(settings.items())).encode())
    h.update(repr(base_params).encode() + repr(base_design).encode())
    h.update(str(chunk_size).encode())
    return h.hexdigest()


def _write_atomic(df: pd.DataFrame, path: Path) -> None:
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    df.to_parquet(tmp, index=False)
    with open(tmp, "rb") as fh:
        os.fsync(fh.fileno())
    os.replace(tmp, path)  # atomic on POSIX: a part file is whole or absent


def sweep(space: pd.DataFrame, roads: Road | Sequence[Road], *,
          base_params: QuarterCarParams | None = None, base_design: SMCDesign | None = None,
          T: float = 5.0, h: float = DEFAULT_STEP, dt: float = 1e-3,
          executor: cf.Executor | None = None, chunk_size: int = 2048,
          checkpoint: str | os.PathLike | None = None, progress: bool = True,
          hardware: Hardware | None = None, collect: bool = True) -> pd.DataFrame:
    """Simulate every design of ``space`` on every road; one tidy row per (design, road).

    Parameters
    ----------
    space : pandas.DataFrame
        Designs (:func:`grid`, :func:`explicit`, :func:`random_space`,
        :func:`latin_hypercube`, :func:`cross`).
    roads : Road or sequence of Road
        Roads.
    base_params : QuarterCarParams, optional
        Plant for whatever ``space`` does not vary.
    base_design : SMCDesign, optional
        SMCDesign for whatever ``space`` does not vary.
    T, h, dt : float
        Horizon, RK4 step and output grid, s (see
        :func:`~suspension_ctrl.batch.simulate_batch`).
    executor : concurrent.futures.Executor, optional
        Runs chunks (e.g. a ``ProcessPoolExecutor`` with the ``spawn`` start method, or
        dask's ``Client(...).get_executor()``); each task then uses one numba thread.
        Default: in this process, the compiled kernel threads over all cores.
    chunk_size : int
        Simulations per chunk (the unit of work and of checkpointing).
    checkpoint : path, optional
        Folder of Parquet part files, one per finished chunk, each written atomically.
        Calling again with the same arguments resumes: finished chunks are read back,
        not recomputed. A folder written by a different sweep is refused.
    progress : bool
        Show a tqdm progress bar (False for quiet scripts).
    hardware : Hardware, optional
        Actuator, sampling and sensors for what the space does not vary.
    collect : bool
        False (with ``checkpoint``): keep nothing in memory; the metrics stay in the part
        files (each with its global ``row``: design ``row // n_roads`` on road
        ``row % n_roads``) and an empty table is returned. For runs too many to hold.

    Returns
    -------
    pandas.DataFrame
        The space's columns, ``design_id``, ``road_id``, ``road`` (label), every metric of
        :data:`~suspension_ctrl.metrics.METRIC_UNITS` and ``status``. ``attrs`` holds
        ``computed_chunks``, ``resumed_chunks``, ``wall_time`` (s) and ``parts`` (the part
        files, with ``checkpoint``).

    Examples
    --------
    >>> from suspension_ctrl import roads
    >>> df = sweep(grid(S=[3.0, 8.0]), [roads.bump()], T=1.0, progress=False)
    >>> df[["S", "road", "status"]].values.tolist()
    [[3.0, 'bump', 'ok'], [8.0, 'bump', 'ok']]
    """
    t_start = time.perf_counter()
    if not collect and checkpoint is None:
        raise ParameterError("collect=False keeps the metrics only in the checkpoint's part "
                             "files; give checkpoint=FOLDER too.")
    roads = [roads] if isinstance(roads, Road) else list(roads)
    if not roads or not all(isinstance(r, Road) for r in roads):
        raise ParameterTypeError(f"roads must be Road objects; received {roads!r}.")
    if not isinstance(chunk_size, int) or chunk_size < 1:
        raise ParameterError(f"chunk_size must be a positive integer; received {chunk_size!r}.")
    check_positive("sweep T", T, unit="s")
    ctx = getattr(executor, "_mp_context", None)
    if isinstance(executor, cf.ProcessPoolExecutor) and ctx is not None and \
            ctx.get_start_method() == "fork":
        raise ParameterError(
            "a ProcessPoolExecutor that forks would copy the compiled kernel's OpenMP "
            "threads, which is unsafe. Use ProcessPoolExecutor(mp_context="
            "multiprocessing.get_context('spawn')) or a dask executor."
        )
    space = _check_columns(space) if isinstance(space, pd.DataFrame) else space
    build = {"base_params": base_params, "base_design": base_design, "hardware": hardware}
    if not isinstance(space, pd.DataFrame) or len(space) == 0:
        space_to_table(space, len(roads), **build)   # its own message for a bad space
    settings = {"T": float(T), "h": float(h), "dt": float(dt)}
    n_roads = len(roads)
    per = max(1, chunk_size // n_roads)          # designs per chunk
    n = len(space) * n_roads
    dbounds = [(lo, min(len(space), lo + per)) for lo in range(0, len(space), per)]
    bounds = [(lo * n_roads, hi * n_roads) for lo, hi in dbounds]
    _validate_space(space, len(roads), build)
    done: dict[int, pd.DataFrame] = {}
    folder = None
    if checkpoint is not None:
        folder = Path(checkpoint)
        folder.mkdir(parents=True, exist_ok=True)
        spec = _spec_hash(space, roads, settings, base_params, base_design, chunk_size)
        manifest = folder / "manifest.json"
        if manifest.exists():
            old = json.loads(manifest.read_text())
            if old.get("spec") != spec:
                raise ParameterError(
                    f"checkpoint {os.fspath(folder)!r} belongs to a different sweep (its "
                    "space, roads or settings differ). Use a new folder or delete this one."
                )
        else:
            manifest.write_text(json.dumps({"spec": spec, "chunks": len(bounds),
                                            "rows": n}))
        for part in folder.glob("part-*.parquet"):
            cid = int(part.stem.split("-")[1])
            done[cid] = pd.read_parquet(part) if collect else None
    resumed = sorted(done)
    todo = [cid for cid in range(len(bounds)) if cid not in done]
    bar = tqdm(total=len(bounds), initial=len(resumed), disable=not progress,
               desc="sweep", unit="chunk")

    def finish(cid: int, metrics: pd.DataFrame) -> None:
        metrics = metrics.reset_index(drop=True)
        metrics.insert(0, "row", np.arange(*bounds[cid]))
        if folder is not None:
            _write_atomic(metrics, folder / f"part-{cid:05d}.parquet")
        done[cid] = metrics if collect else None
        bar.update(1)

    try:
        if executor is None:
            for cid in todo:
                lo, hi = dbounds[cid]
                finish(cid, _run_chunk(space.iloc[lo:hi], roads, settings, None, build))
        else:
            futures = {executor.submit(_run_chunk, space.iloc[lo:hi], roads, settings, 1,
                                       build): cid
                       for cid, (lo, hi) in ((c, dbounds[c]) for c in todo)}
            for fut in cf.as_completed(futures):
                finish(futures[fut], fut.result())
    finally:
        bar.close()
    parts = ([folder / f"part-{c:05d}.parquet" for c in range(len(bounds))]
             if folder is not None else [])
    if not collect:
        out = pd.DataFrame()
        out.attrs.update(computed_chunks=todo, resumed_chunks=resumed, parts=parts,
                         wall_time=time.perf_counter() - t_start)
        return out
    metrics = pd.concat([done[c] for c in range(len(bounds))], ignore_index=True)
    metrics = metrics.sort_values("row").drop(columns="row").reset_index(drop=True)
    design_id = np.repeat(np.arange(len(space)), n_roads)
    road_id = np.tile(np.arange(n_roads), len(space))
    left = space.loc[design_id].reset_index(drop=True)
    left.insert(0, "design_id", design_id)
    left["road_id"] = road_id
    left["road"] = [roads[j].label for j in road_id]
    out = pd.concat([left, metrics], axis=1)
    out.attrs.update(computed_chunks=todo, resumed_chunks=resumed, parts=parts,
                     wall_time=time.perf_counter() - t_start)
    return out


# ---- analysis ------------------------------------------------------------------------------
def pareto_front(df: pd.DataFrame, objectives: Sequence[str]) -> pd.Series:
    """Boolean mask of the rows no other row beats in every objective (all minimised).

    Parameters
    ----------
    df : pandas.DataFrame
        Candidates; rows with a non-finite objective are never on the front.
    objectives : sequence of str
        Columns to minimise.

    Examples
    --------
    >>> d = pd.DataFrame({"a": [1, 2, 3], "b": [3, 1, 4]})
    >>> pareto_front(d, ["a", "b"]).tolist()
    [True, True, False]
    """
    vals = df[list(objectives)].to_numpy(dtype=float)
    ok = np.isfinite(vals).all(axis=1)
    mask = np.zeros(len(df), dtype=bool)
    idx = np.flatnonzero(ok)
    v = vals[idx]
    for k, i in enumerate(idx):
        dominated = np.all(v <= v[k], axis=1) & np.any(v < v[k], axis=1)
        mask[i] = not dominated.any()
    return pd.Series(mask, index=df.index)


def study_roads(T: float = 5.0) -> list[Road]:
    """The study's roads: 5 cm step, the paper's two bumps, ISO 8608 class C at 20 m/s.

    Examples
    --------
    >>> [r.label for r in study_roads()]
    ['step', 'two_bump', 'isoC20']
    """
    from . import roads as rd

    return [rd.step(duration=T), rd.two_bump(duration=T),
            rd.iso8608("C", 20.0, duration=T, seed=8608)]


def surface_study(*, S_values: Sequence[float] | None = None,
                  phi_values: Sequence[float] | None = None,
                  ms_scales: Sequence[float] = (0.8, 1.0, 1.2), tanh_ratio: float = 3.0,
                  tanh_width: float = 0.002, cubic_S3: float = 1.0e6, T: float = 5.0,
                  executor: cf.Executor | None = None, checkpoint: Any = None,
                  progress: bool = True, chunk_size: int = 2048,
                  hardware: Hardware | None = None) -> pd.DataFrame:
    """How the choice of sliding surface affects performance.

    Crosses three surface families (linear ``S x1``; ``tanh`` with ``S0 = tanh_ratio S``
    at rest; ``cubic`` with ``S3 = cubic_S3``) over ``S_values`` with the boundary layer
    ``phi_values`` and a true sprung mass ``ms_scales`` x nominal, on
    :func:`study_roads`. The other gains are the defaults (``K = 15, L = 50 1/s,
    kst = 0.5 m/s^2``), and the paper's default design (linear, ``S = 5``,
    ``phi = 0.05``) is always in the grid. The body moves by millimetres under this
    controller, so the non-linear families act there: the tanh width is 2 mm and the
    cubic term ``3 S3 x1^2`` adds 12 1/s to the slope at 2 mm. One passive row per mass
    (``controller = "passive"``) gives the baseline.

    Parameters
    ----------
    S_values : sequence of float, optional
        Slopes, 1/s (default 12 values from 1 to 20, with 5).
    phi_values : sequence of float, optional
        Boundary layers, m/s (default 0.01 .. 0.2 with 0.05).
    ms_scales : sequence of float
        True sprung mass over the nominal.
    tanh_ratio : float
        ``S0 / S`` of the tanh family.
    tanh_width : float
        Width of the tanh family, m (default 2 mm).
    cubic_S3 : float
        Cubic coefficient, 1/(s m^2) (default 1e6).
    T : float
        Horizon, s.
    executor, checkpoint, progress, chunk_size, hardware
        As :func:`sweep`.

    Returns
    -------
    pandas.DataFrame
        The :func:`sweep` table.

    Examples
    --------
    >>> df = surface_study(S_values=[5.0], phi_values=[0.05], ms_scales=[1.0], T=0.5,
    ...                    progress=False)
    >>> sorted(df["family"].unique())
    ['cubic', 'linear', 'tanh']
    """
    S_values = sorted(set(S_values if S_values is not None else
                          [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 12.0, 14.0, 17.0, 20.0]))
    phi_values = sorted(set(phi_values if phi_values is not None else
                            [0.01, 0.02, 0.05, 0.1, 0.2]))
    fams = []
    for fam in ("linear", "tanh", "cubic"):
        g = grid(family=[fam], S=S_values, phi=phi_values, ms_scale=list(ms_scales))
        if fam == "tanh":
            g["S0"] = tanh_ratio * g["S"]
            g["width"] = tanh_width
        if fam == "cubic":
            g["S3"] = cubic_S3
        g["controller"] = "smc-dob"
        fams.append(g)
    fams.append(grid(family=["linear"], controller=["passive"], ms_scale=list(ms_scales)))
    space = pd.concat(fams, ignore_index=True)
    return sweep(space, study_roads(T), T=T, executor=executor, checkpoint=checkpoint,
                 hardware=hardware,
                 progress=progress, chunk_size=chunk_size)


def study_findings(df: pd.DataFrame, *, phi: float = 0.05) -> str:
    """A short written finding of a :func:`surface_study` table, with its numbers.

    Compares, at nominal mass and boundary layer ``phi``, each family's best slope for
    comfort against the paper's design (linear, ``S = 5``), and states the effect of
    ``S``, of ``phi`` and of the mass uncertainty.

    Parameters
    ----------
    df : pandas.DataFrame
        The study table.
    phi : float
        Boundary layer of the comparisons, m/s.

    Examples
    --------
    >>> df = surface_study(S_values=[2.0, 5.0], phi_values=[0.05, 0.1], T=1.0,
    ...                    progress=False)
    >>> "paper's design" in study_findings(df)
    True
    """
    ok = df[df["status"] == "ok"]
    lines = []
    bad = len(df) - len(ok)
    lines.append(f"{len(df)} simulations ({df['design_id'].nunique()} designs x "
                 f"{df['road'].nunique()} roads), {bad} flagged diverged.")
    passive = ok[(ok.get("controller", "smc-dob") == "passive") & np.isclose(
        ok["ms_scale"], 1.0)] if "controller" in ok else ok.iloc[:0]
    if "controller" in ok:
        ok = ok[ok["controller"] != "passive"]
    nom = ok[np.isclose(ok["ms_scale"], 1.0) & np.isclose(ok["phi"], phi)]
    for road in dict.fromkeys(df["road"]):
        r = nom[nom["road"] == road]
        base = r[(r["family"] == "linear") & np.isclose(r["S"], 5.0)]
        if base.empty:
            continue
        b = base.iloc[0]
        parts = []
        pr = passive[passive["road"] == road]
        if not pr.empty:
            q = pr.iloc[0]
            parts.append(f"passive: Wk {q['wk_rms_body_acc']:.3f} m/s^2, travel "
                         f"{q['peak_susp_travel'] * 1e3:.1f} mm, tyre "
                         f"{q['rms_tyre_load_ratio']:.3f}, peak |x1| {q['peak_x1'] * 1e3:.1f} mm")
        for fam in dict.fromkeys(r["family"]):
            f = r[r["family"] == fam]
            best = f.loc[f["wk_rms_body_acc"].idxmin()]
            parts.append(f"{fam} best at S = {best['S']:g}: Wk {best['wk_rms_body_acc']:.3f} "
                         f"m/s^2, travel {best['peak_susp_travel'] * 1e3:.1f} mm, tyre "
                         f"{best['rms_tyre_load_ratio']:.3f}, peak |u| {best['peak_u']:.0f} N")
        lin = r[r["family"] == "linear"].sort_values("S")
        lines.append(
            f"{road}: paper's design (linear S = 5) Wk {b['wk_rms_body_acc']:.3f} m/s^2, "
            f"travel {b['peak_susp_travel'] * 1e3:.1f} mm, tyre {b['rms_tyre_load_ratio']:.3f}"
            f", peak |u| {b['peak_u']:.0f} N. " + "; ".join(parts) + ". Linear S "
            f"{lin['S'].iloc[0]:g} -> {lin['S'].iloc[-1]:g}: Wk "
            f"{lin['wk_rms_body_acc'].iloc[0]:.3f} -> {lin['wk_rms_body_acc'].iloc[-1]:.3f} "
            f"m/s^2, travel "
            f"{lin['peak_susp_travel'].iloc[0] * 1e3:.1f} -> "
            f"{lin['peak_susp_travel'].iloc[-1] * 1e3:.1f} mm, peak |x1| "
            f"{lin['peak_x1'].iloc[0] * 1e3:.2f} -> {lin['peak_x1'].iloc[-1] * 1e3:.2f} mm.")
    lin5 = ok[(ok["family"] == "linear") & np.isclose(ok["S"], 5.0) & np.isclose(
        ok["ms_scale"], 1.0)]
    if lin5["phi"].nunique() > 1:
        g = lin5.groupby("phi")[["wk_rms_body_acc", "peak_u"]].mean()
        lines.append(f"boundary layer phi {g.index[0]:g} -> {g.index[-1]:g} m/s (linear S = 5,"
                     f" mean over roads): Wk {g['wk_rms_body_acc'].iloc[0]:.3f} -> "
                     f"{g['wk_rms_body_acc'].iloc[-1]:.3f} m/s^2, peak |u| "
                     f"{g['peak_u'].iloc[0]:.0f} -> {g['peak_u'].iloc[-1]:.0f} N.")
    if ok["ms_scale"].nunique() > 1:
        m = ok[np.isclose(ok["phi"], phi)].groupby(["road", "ms_scale"])[
            "wk_rms_body_acc"].median().unstack()
        spread = ((m.max(axis=1) - m.min(axis=1)) / m.median(axis=1)).max()
        lines.append(f"sprung mass {m.columns.min():g}..{m.columns.max():g} x nominal moves the "
                     f"median Wk RMS by at most {spread:.1%} on any road.")
    return "\n".join(lines)


#: The Monte Carlo's plant uncertainty: ratios of the truth to the base plant (the
#: controllers keep believing the base plant).
MC_RANGES: dict[str, tuple[float, float]] = {
    "ms_scale": (0.8, 1.2), "mu_scale": (0.8, 1.2), "k1s_scale": (0.8, 1.2),
    "cs_scale": (0.7, 1.3)}


def robustness_mc(runs: int, *, controllers: Sequence[str] = ("smc-dob", "skyhook", "lqr"),
                  T: float = 5.0, seed: int = 0,
                  ranges: Mapping[str, tuple[float, float]] | None = None,
                  executor: cf.Executor | None = None, checkpoint: Any = None,
                  chunk_size: int = 4096, progress: bool = True,
                  collect: bool = True) -> pd.DataFrame:
    """Robustness Monte Carlo: plant uncertainty x controllers x roads, metrics only.

    ``runs`` simulations split evenly over the controllers (registry defaults) and the
    roads (two bumps and ISO 8608 C at 20 m/s, seed 8608, ``T`` s each); each controller
    meets the same seeded Latin-hypercube sample of true plants (:data:`MC_RANGES`). Memory
    stays bounded: :func:`sweep` builds one chunk's kernel table at a time, ships only
    designs to the workers and, with ``checkpoint``, streams each chunk's metrics to a
    Parquet part file.

    Parameters
    ----------
    runs : int
        Total simulations (rounded down to a multiple of controllers x roads).
    controllers : sequence of str
        Registered controllers.
    T : float
        Horizon, s.
    seed : int
        Seed of the plant sample.
    ranges : mapping, optional
        Plant-scale column -> (low, high); default :data:`MC_RANGES`.
    executor, checkpoint, chunk_size, progress, collect
        As :func:`sweep` (a ``distributed.Client(...).get_executor()`` scales out; with
        ``collect=False`` the metrics stay in the part files and :func:`mc_summary` reads
        them back column by column).

    Returns
    -------
    pandas.DataFrame
        As :func:`sweep`; ``attrs["space"]`` and ``attrs["roads"]`` say which design and
        road each row is.

    Examples
    --------
    >>> df = robustness_mc(12, T=0.5, progress=False)
    >>> len(df), sorted(df["controller"].unique())
    (12, ['lqr', 'skyhook', 'smc-dob'])
    """
    from .roads import iso8608, two_bump

    if isinstance(runs, bool) or not isinstance(runs, (int, np.integer)) or runs < 1:
        raise ParameterError(f"runs must be a whole number >= 1; received {runs!r}.")
    roads = [two_bump(duration=T), iso8608("C", 20.0, duration=T, seed=8608)]
    per = int(runs) // (len(controllers) * len(roads))
    if per < 1:
        raise ParameterError(f"runs = {runs} is fewer than one per controller and road "
                             f"({len(controllers)} x {len(roads)}); ask for more.")
    for c in controllers:
        if c not in REGISTRY:
            raise ParameterError(f"unknown controller {c!r}; expected some of "
                                 f"{list(REGISTRY)}.")
    plants = latin_hypercube(per, seed, **dict(MC_RANGES if ranges is None else ranges))
    space = pd.concat([plants.assign(controller=c) for c in controllers], ignore_index=True)
    df = sweep(space, roads, T=T, executor=executor, checkpoint=checkpoint,
               chunk_size=chunk_size, progress=progress, collect=collect)
    df.attrs.update(space=space, roads=[r.label for r in roads])
    return df


def mc_summary(df: pd.DataFrame) -> pd.DataFrame:
    """Per controller and road: runs, diverged, and quantiles of comfort, travel, tyre
    load and force.

    Works on a collected table, or on the part files of ``collect=False`` (read four
    metric columns at a time, so memory stays bounded).

    Examples
    --------
    >>> df = robustness_mc(12, T=0.5, progress=False)
    >>> sorted(mc_summary(df).columns)[:2]
    ['controller', 'diverged']
    """
    cols = ["wk_rms_body_acc", "peak_susp_travel", "rms_tyre_load_ratio", "peak_u"]
    if len(df):
        frame = df[["controller", "road", "status", *cols]]
    else:
        space, roads = df.attrs["space"], df.attrs["roads"]
        ctrl = space["controller"].to_numpy()
        pieces = []
        for part in df.attrs["parts"]:
            m = pd.read_parquet(part, columns=["row", "status", *cols])
            row = m.pop("row").to_numpy()
            m.insert(0, "controller", ctrl[row // len(roads)])
            m.insert(1, "road", np.asarray(roads)[row % len(roads)])
            pieces.append(m)
        frame = pd.concat(pieces, ignore_index=True)
    rows = []
    for (c, r), g in frame.groupby(["controller", "road"], sort=False):
        ok = g[g["status"] == "ok"]
        row = {"controller": c, "road": r, "runs": len(g),
               "diverged": int((g["status"] != "ok").sum())}
        for m in cols:
            q = ok[m].quantile([0.5, 0.95, 1.0]).to_numpy()
            row.update({f"{m} median": q[0], f"{m} p95": q[1], f"{m} max": q[2]})
        rows.append(row)
    return pd.DataFrame(rows)
