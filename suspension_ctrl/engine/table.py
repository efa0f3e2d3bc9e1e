"""The one encoder: designs, controllers and sweep spaces as rows of the design table.

A row of the kernel's table (:data:`~suspension_ctrl.engine.layout.COLUMNS`) is read from
a *space* row (:data:`SPACE_COLUMNS`: a controller, a surface family, parameter values,
plant scales, hardware values) over a plant (``params``), a belief, a design and a
hardware. :func:`space_to_table` encodes sweep spaces by column; :func:`design_table`
(SMCDesign objects, plants, any controller form) and :func:`controller_table` (one
controller with its values) build a space of one row per simulation and encode it the
same way, so every table is written by one encoder:

- a parameter's value is the row's cell, else the row's design's (the sliding-mode
  parameters), else its declaration's default (:data:`~suspension_ctrl.components.
  SMC_PARAMS`, the controllers' declarations, 1 for a plant scale, the hardware's);
- a cell the row's law does not read is refused, naming the row, the column and the
  controller or the surface family;
- the surface's columns are its class's own :attr:`~suspension_ctrl.surfaces.Surface.code`;
- an LTI law on the plant states obeys one rule, :func:`~suspension_ctrl.controllers.
  lti_controller` (inputs among ``x1..x4`` and ``susp_travel``), whichever function
  builds it (:func:`~suspension_ctrl.controllers.resolve_controller` reads every
  controller form).

:func:`validate_table` checks a table before the kernels run it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any

import numpy as np
import pandas as pd

from .. import equations as eq
from .._validation import ParameterError, ParameterTypeError
from ..components import (
    LTI_MAX_STATES,
    LTI_SIZE,
    SMC_PARAMS,
    Param,
    discretise_lti,
    encode_lti,
)
from ..controllers import (
    DESIGNED_FAMILY,
    PARAMETERS,
    REGISTRY,
    Controller,
    ControllerSpec,
    resolve_controller,
)
from ..design import SMCDesign, default_design
from ..hardware import (
    ACTUATORS,
    ESTIMATORS,
    SAMPLING_PARAMS,
    SENSOR_PARAMS,
    Hardware,
    check_damping_range,
    check_relief,
)
from ..params import CONTACT_PARAMS, QuarterCarParams, lin_kanellakopoulos
from ..surfaces import SURFACE_FAMILIES, Surface, family_params, surface_signals
from .layout import (
    COL,
    COLUMNS,
    CONTACT_COLUMNS,
    CTRL_CODE,
    CTRL_LTI,
    CTRL_PASSIVE,
    CTRL_SMC,
    LAW_COLUMNS,
    N_SENSORS,
    SURFACE_COLUMNS,
)

__all__ = [
    "SPACE_COLUMNS",
    "PLANT_SCALES",
    "HW_PARAMS",
    "SURFACES",
    "FAMILY_PARAMS",
    "DEFAULT_CONTROLLER",
    "check_space",
    "design_table",
    "controller_table",
    "encode_space",
    "space_to_table",
    "resolve_space",
    "validate_table",
    "encode_lti",
    "discretise_lti",
    "LTI_SIZE",
    "LTI_MAX_STATES",
]


# ---- declarations: what a space may name and what each table column holds -----------------
#: Plant-uncertainty columns of a space: ratios of the truth (or the belief) to the plant.
PLANT_SCALES: dict[str, Param] = {
    k: Param(k, "1", 1.0, lo=0.0, lo_open=True, doc=doc)
    for k, doc in (
        ("ms_scale", "ratio of the true sprung mass to the plant's"),
        ("mu_scale", "ratio of the true unsprung mass to the plant's"),
        ("k1s_scale", "ratio of the true spring stiffness to the plant's"),
        ("cs_scale", "ratio of the true mean damping to the plant's"),
        ("belief_ms_scale", "ratio of the controller's belief of ms to the belief's"),
    )
}

#: Hardware parameters a space may vary (actuator, force loop, sample time, sensors).
HW_PARAMS: dict[str, Param] = {k: p for a in ACTUATORS.values() for k, p in a.params.items()}
HW_PARAMS.update(SAMPLING_PARAMS)
HW_PARAMS.update(SENSOR_PARAMS)

#: Every column a space may have, generated from the declarations.
SPACE_COLUMNS = ("family", "controller", "actuator", *PARAMETERS, *PLANT_SCALES, *HW_PARAMS)

#: The sliding surfaces by family name (:data:`~suspension_ctrl.surfaces.SURFACE_FAMILIES`,
#: the one map): each class's ``family``, ``kind`` (the kernel's code), fields (its
#: parameters) and ``code`` (its table columns) are the declarations the encoder reads.
SURFACES: dict[str, type[Surface]] = SURFACE_FAMILIES

#: Surface family -> the parameters its surface takes (its class's fields).
FAMILY_PARAMS: dict[str, tuple[str, ...]] = family_params()
_SURFACE_PARAMS = frozenset(k for ps in FAMILY_PARAMS.values() for k in ps)

#: The sliding-mode law's table columns after the surface's code, each with the parameter
#: it holds.
_HOLDS = {"K": "K", "kst": "kst", "phi": "phi", "u_max": "u_max", "l1": "L", "l3": "l3"}
assert tuple(_HOLDS) == LAW_COLUMNS
#: The plant's table columns: the QuarterCarParams attributes, then the damper's
#: coefficients (``DamperVariation.coefficients``).
_PLANT_COLUMNS = ("ms", "mu", "k1s", "k2s", "kt", "ct", "g", *CONTACT_COLUMNS)
_DAMPER_COLUMNS = ("c0", "amp", "freq", "phase")
#: Table column -> the space column that scales it.
_SCALED = {"ms": "ms_scale", "mu": "mu_scale", "k1s": "k1s_scale", "c0": "cs_scale"}
#: The controller of a row whose ``controller`` cell is empty.
DEFAULT_CONTROLLER = "smc-dob"
#: Parameters every row obeys whatever its controller declares: ``u_max`` is the
#: actuator's force limit, which clips the LTI laws too.
_EVERY_CONTROLLER = ("u_max",)
#: Every controller parameter's declared default (a row's design overrides the SMC ones).
_DECLARED = {k: p.default for k, p in PARAMETERS.items()}


def check_space(space: Any) -> pd.DataFrame:
    """``space`` as a DataFrame of known columns (index reset), or a message naming them.

    Examples
    --------
    >>> list(check_space(pd.DataFrame({"S": [2.0]})).columns)
    ['S']
    """
    if not isinstance(space, pd.DataFrame):
        raise ParameterTypeError(
            f"space must be a pandas DataFrame (grid(), explicit(), ...); "
            f"received {type(space).__name__}."
        )
    unknown = [c for c in space.columns if c not in SPACE_COLUMNS]
    if unknown:
        raise ParameterError(
            f"unknown space column(s) {unknown}; expected some of {list(SPACE_COLUMNS)}."
        )
    return space.reset_index(drop=True)


# ---- the encoder -----------------------------------------------------------------------------
@dataclass(frozen=True)
class _Law:
    """What a row's controller cell says: a registry entry (its law is made from the row's
    values) or a resolved :class:`~suspension_ctrl.controllers.ControllerSpec` (its design
    or LTI law as it is)."""

    name: str
    kind: str
    observer: bool
    params: Mapping[str, Param]
    entry: Controller | None = None
    spec: ControllerSpec | None = None


class _PerRow:
    """One object or one per row, held as the distinct objects and each row's index."""

    def __init__(self, what: str, value: Any, n: int, cls: type, fix: str) -> None:
        seq = list(value) if isinstance(value, (list, tuple)) else [value]
        if len(seq) == 1:
            if not isinstance(value := seq[0], cls):
                raise ParameterTypeError(f"{what} must be {fix}; received {value!r}.")
            self.objects: list[Any] = [value]
            self.index = np.zeros(n, dtype=np.int64)
            return
        if len(seq) != n:
            raise ParameterError(
                f"{what} has {len(seq)} entries for {n} rows; pass one per row or a single one."
            )
        ids: dict[int, int] = {}
        self.objects = []
        self.index = np.empty(n, dtype=np.int64)
        for i, obj in enumerate(seq):
            j = ids.get(id(obj))
            if j is None:
                if not isinstance(obj, cls):
                    raise ParameterTypeError(f"{what} must be {fix}; received {obj!r}.")
                j = ids[id(obj)] = len(self.objects)
                self.objects.append(obj)
            self.index[i] = j

    def columns(self, fn: Callable[[Any], Mapping[str, Any]]) -> dict[str, np.ndarray]:
        """``fn(object)``'s items, one value per row."""
        rows = [fn(o) for o in self.objects]
        return {k: np.array([r[k] for r in rows])[self.index] for k in rows[0]}


@dataclass
class _Resolved:
    space: pd.DataFrame  # the space as reported (empty cells filled where used)
    laws: list[_Law]  # the distinct controllers; ``law[i]`` indexes them
    law: np.ndarray
    full: dict[str, np.ndarray]  # every value the table reads, one per row
    given: frozenset[str]  # the parameter columns the space names


def _plant_columns(p: QuarterCarParams) -> dict[str, float]:
    return {
        **{k: float(getattr(p, k)) for k in _PLANT_COLUMNS},
        **dict(zip(_DAMPER_COLUMNS, p.damper.coefficients, strict=True)),
    }


def _design_values(d: SMCDesign) -> dict[str, Any]:
    return {**_DECLARED, **d.values()}


def _law_of(cell: Any, belief: QuarterCarParams) -> _Law:
    if isinstance(cell, str | Controller):
        c = REGISTRY[cell if isinstance(cell, str) else cell.name]
        return _Law(c.name, c.kind, bool(c.observer), c.params, entry=c)
    # any other form is read by the one reader of a controller (an LTI system by the one
    # rule for a law on the plant states, controllers.lti_controller)
    spec = resolve_controller(cell, belief=belief)
    return _Law(spec.name, spec.kind, spec.observer, {}, spec=spec)


def _laws(space: pd.DataFrame, beliefs: _PerRow) -> tuple[list[_Law], np.ndarray]:
    """The rows' controllers (distinct) and each row's index into them."""
    n = len(space)
    if "controller" not in space.columns:
        return [_law_of(DEFAULT_CONTROLLER, beliefs.objects[0])], np.zeros(n, dtype=np.int64)
    cells = space["controller"].to_numpy(dtype=object)
    names = [c for c in cells if isinstance(c, str)]
    bad = sorted(set(names) - set(REGISTRY))
    if bad:
        raise ParameterError(
            f"unknown controller {bad} in the space's controller column; "
            f"expected some of {list(REGISTRY)}."
        )
    keys: dict[tuple[Any, ...], int] = {}
    laws: list[_Law] = []
    index = np.empty(n, dtype=np.int64)
    for i, cell in enumerate(cells):
        cell = (
            DEFAULT_CONTROLLER
            if cell is None or (isinstance(cell, float) and math.isnan(cell))
            else cell
        )
        by_name = isinstance(cell, str | Controller)
        # a registry entry reads the row's values; a spec is designed on the row's belief
        key = (
            (cell,)
            if isinstance(cell, str)
            else (id(cell), None if by_name else int(beliefs.index[i]))
        )
        j = keys.get(key)
        if j is None:
            j = keys[key] = len(laws)
            laws.append(_law_of(cell, beliefs.objects[beliefs.index[i]]))
        index[i] = j
    return laws, index


def _text(
    space: pd.DataFrame,
    name: str,
    default: np.ndarray,
    allowed: Mapping[str, Any],
    rows: np.ndarray,
    what: str,
) -> np.ndarray:
    """A text column (family, actuator), empty cells as ``default``, checked on ``rows``."""
    if name not in space.columns:
        return default.astype(object)
    v = space[name].to_numpy(dtype=object)
    given = ~pd.isna(v)
    bad = sorted({str(x) for x in v[given & rows]} - set(allowed))
    if bad:
        raise ParameterError(
            f"unknown {what} {bad} in the space's {name} column; expected some of {list(allowed)}."
        )
    return np.where(given, v, default)


def _rows_text(rows: np.ndarray) -> str:
    return f"{rows[:5].tolist()}{' ...' if rows.size > 5 else ''}"


def _resolve(
    space: pd.DataFrame, designs: _PerRow, beliefs: _PerRow, hardware: _PerRow
) -> _Resolved:
    """The checked space with its empty cells filled, and the values the table reads.

    A parameter's value on a row is the row's cell; else the row's design's value (an
    SMC parameter); else its declaration's default (:data:`~suspension_ctrl.components.
    SMC_PARAMS`, the controllers' declarations, 1 for a plant scale, the row's hardware).
    The reported space fills an empty cell only where the row uses the column.
    """
    space = check_space(space)
    n = len(space)
    if n == 0:
        raise ParameterError("the space is empty; give at least one design.")
    out = space.copy()
    laws, law = _laws(space, beliefs)
    kind = np.array([c.kind for c in laws])[law]
    smc = kind == "smc"
    # a resolved SMC spec's design stands for the row's design
    own = [
        c.spec.design if c.spec is not None and c.spec.design is not None else None for c in laws
    ]
    dflt = designs.columns(_design_values)
    for j, d in enumerate(own):
        if d is not None:
            rows = law == j
            for k, v in _design_values(d).items():
                dflt[k] = np.where(rows, v, dflt[k])
    family = _text(space, "family", dflt["family"], SURFACES, smc, "surface family")
    family = np.where(smc, family, dflt["family"])  # a law without a surface: any serves
    # a designed surface's family is its designer's (Controller.surface_design)
    designed = [j for j, c in enumerate(laws) if c.entry is not None and c.entry.surface_design]
    for j in designed:
        rows = law == j
        if "family" in space.columns:
            cells = space["family"].to_numpy(dtype=object)
            bad = np.flatnonzero(rows & ~pd.isna(cells) & (cells != DESIGNED_FAMILY))
            if bad.size:
                raise ParameterError(
                    f"column 'family' row(s) {_rows_text(bad)}: controller {laws[j].name!r} "
                    f"designs its surface (a {DESIGNED_FAMILY!r} surface from its values); "
                    f"received family {cells[bad[0]]!r}. Leave those cells empty (NaN) or "
                    "use smc-dob to choose a surface family."
                )
        family = np.where(rows, DESIGNED_FAMILY, family)
    full: dict[str, np.ndarray] = {"family": family}
    if "controller" in out.columns:
        out["controller"] = np.array([c.name for c in laws], dtype=object)[law]
    if "family" in out.columns:
        out["family"] = np.where(smc, family, out["family"].to_numpy(dtype=object))
    hw_kind = hardware.columns(lambda h: {"actuator": h.actuator.kind})["actuator"]
    full["actuator"] = _text(
        space, "actuator", hw_kind, ACTUATORS, np.ones(n, dtype=bool), "actuator"
    )
    if "actuator" in out.columns:
        out["actuator"] = full["actuator"]

    def uses(name: str) -> np.ndarray:
        """The rows whose law reads ``name``."""
        if name not in PARAMETERS:
            return np.ones(n, dtype=bool)
        if name in _EVERY_CONTROLLER:
            has = np.ones(n, dtype=bool)
        else:
            has = np.array([name in c.params for c in laws])[law]
        if name in _SURFACE_PARAMS:
            has &= np.isin(family, [f for f, ps in FAMILY_PARAMS.items() if name in ps])
        return has

    # pass 1: what the space gives is checked (numbers, finite, the declaration's rule, and
    # a parameter only on a row whose law reads it)
    given: dict[str, np.ndarray] = {}
    for name in space.columns:
        rule = PARAMETERS.get(name) or PLANT_SCALES.get(name) or HW_PARAMS.get(name)
        if rule is None:
            continue
        raw = space[name].to_numpy(dtype=object)
        v = pd.to_numeric(space[name], errors="coerce").to_numpy(dtype=float)
        odd = ~pd.isna(raw) & np.isnan(v)
        if odd.any():
            i = int(np.argmax(odd))
            raise ParameterError(
                f"column {name!r} row {i} must hold a number (in {rule.unit}); received {raw[i]!r}."
            )
        used = uses(name)
        wrong = ~np.isnan(v) & ~used
        if wrong.any():
            rows = np.flatnonzero(wrong)
            c = laws[law[rows[0]]]
            if name not in c.params and name not in _EVERY_CONTROLLER:
                rows = rows[law[rows] == law[rows[0]]]
                valid = list(c.params) or "none"
                raise ParameterError(
                    f"column {name!r} row(s) {_rows_text(rows)}: controller {c.name!r} has "
                    f"no parameter {name!r} (its parameters: {valid}; u_max applies to every "
                    f"controller). Leave those cells empty (NaN) or change the rows' "
                    f"controller."
                )
            fam = family[rows[0]]
            rows = rows[family[rows] == fam]
            owners = [f for f, ps in FAMILY_PARAMS.items() if name in ps]
            raise ParameterError(
                f"column {name!r} row(s) {_rows_text(rows)}: the {fam!r} surface family has "
                f"no parameter {name!r} (its parameters: {list(FAMILY_PARAMS[fam])}; "
                f"{name} belongs to {owners}). Leave those cells empty (NaN) or set the "
                f"rows' family."
            )
        v = np.where(used, v, np.nan)
        nonfinite = ~np.isnan(v) & ~np.isfinite(v) & ~(np.isposinf(v) & rule.allow_inf)
        if nonfinite.any():
            i = int(np.argmax(nonfinite))
            raise ParameterError(
                f"column {name!r} row {i}: {name} must be finite (in "
                f"{rule.unit}); received {v[i]:g}. Pass a finite value."
            )
        if name not in SAMPLING_PARAMS:  # ts = 0 is continuous; the table's check holds
            # row numbers stay the space's: unused and empty cells hold the valid default
            rule.check_column(np.where(np.isnan(v), rule.default, v), name)
        given[name] = v

    # pass 2: the values used where a cell is empty
    hw_cols = hardware.columns(lambda h: h.columns())

    def fill(name: str, default: Any) -> np.ndarray:
        v = given.get(name, np.full(n, np.nan))
        v = np.where(uses(name) & np.isnan(v), default, v)
        if name in out.columns:
            out[name] = v
        # unused: any valid number serves the kernel, which does not read it
        return np.where(np.isnan(v), default, v)

    for name in dict.fromkeys([*SMC_PARAMS, *given]):
        if name in PARAMETERS:
            full[name] = fill(name, dflt[name])
    for name in PLANT_SCALES:
        full[name] = fill(name, PLANT_SCALES[name].default)
    for name in HW_PARAMS:
        if name in given:
            full[name] = fill(name, hw_cols[name])
    # designed surfaces: designed once per distinct (values, belief, belief's ms scale) on
    # the row's belief, as an LTI entry's law is in _encode; the coefficients the rows run
    # are reported in the space's c1, c3, c4 columns
    for j in designed:
        entry = laws[j].entry
        assert entry is not None and entry.surface_design is not None
        rows = np.flatnonzero(law == j)
        made: dict[tuple[Any, ...], tuple[float, float, float]] = {}
        for col in ("c1", "c3", "c4"):
            if col not in out.columns:
                out[col] = np.nan
        for r in rows.tolist():
            vals = entry.surface_values(
                {k: (full[k] if k in full else dflt[k])[r] for k in entry.params}
            )
            scale = float(full["belief_ms_scale"][r])
            key = (tuple(vals.items()), int(beliefs.index[r]), scale)
            if key not in made:
                b = beliefs.objects[beliefs.index[r]]
                b = b if scale == 1.0 else b.replace(ms=b.ms * scale)
                s = entry.surface_design(vals, b)
                made[key] = (s.c1, s.c3, s.c4)
            for col, v in zip(("c1", "c3", "c4"), made[key], strict=True):
                full[col][r] = v
                out.loc[r, col] = v
    return _Resolved(out, laws, law, full, frozenset(given))


def _encode(res: _Resolved, truths: _PerRow, beliefs: _PerRow, hardware: _PerRow) -> np.ndarray:
    """The table's rows (``road`` 0) of a resolved space: one array, columns by name."""
    full, laws, law = res.full, res.laws, res.law
    n = len(law)
    arr = np.zeros((n, len(COLUMNS)))
    for k, v in truths.columns(_plant_columns).items():
        arr[:, COL[k]] = v * full[_SCALED[k]] if k in _SCALED else v
    scale = full["belief_ms_scale"]
    masses = beliefs.columns(lambda b: {"gm": b.gm, "gmu": 1.0 / b.mu})
    arr[:, COL["gm"]] = masses["gm"] / scale
    arr[:, COL["gmu"]] = masses["gmu"]
    for fam, cls in SURFACES.items():
        rows = full["family"] == fam
        if rows.any():
            # the surface's one encoding (Surface.encode) evaluated on the rows' columns
            surface_code = cls.encode(**{k: full[k][rows] for k in FAMILY_PARAMS[fam]})
            for col, value in zip(SURFACE_COLUMNS, surface_code, strict=True):
                arr[rows, COL[col]] = value
    for col, name in _HOLDS.items():
        arr[:, COL[col]] = full[name]
    arr[:, COL["use_ctrl"]] = np.array([CTRL_CODE[c.kind] for c in laws])[law]
    arr[:, COL["use_obs"]] = np.array([c.kind == "smc" and c.observer for c in laws])[law]
    hw_cols = hardware.columns(lambda h: h.columns())
    for k, v in hw_cols.items():
        arr[:, COL[k]] = full.get(k, v)
    kinds, at = np.unique(full["actuator"].astype(str), return_inverse=True)
    arr[:, COL["act_kind"]] = np.array([ACTUATORS[k].code for k in kinds])[at]
    # a surface that needs a signal the row's sensors give only with drift is refused,
    # as controllers.controller_loop refuses it (Sensors.check_surface: the one rule)
    smc = np.flatnonzero(arr[:, COL["use_ctrl"]] == CTRL_CODE["smc"])
    if smc.size:
        combos = np.unique(np.c_[arr[smc][:, [COL["m3"], COL["c4"]]], hardware.index[smc]], axis=0)
        for m3, c4, h in combos:
            needs = SimpleNamespace(signals=surface_signals(float(m3), float(c4)))
            hardware.objects[int(h)].sensors.check_surface(needs)
    # LTI laws: a registry entry's is designed on the row's belief with the row's values
    blocks: dict[tuple[Any, ...], np.ndarray] = {}
    for i in np.flatnonzero(np.array([c.kind == "lti" for c in laws])[law]):
        c = laws[law[i]]
        if c.spec is not None:
            key: tuple[Any, ...] = (law[i],)
        else:
            values = {k: float(full[k][i]) for k in c.params if k in res.given}
            key = (law[i], tuple(sorted(values.items())), beliefs.index[i], scale[i])
        if key not in blocks:
            if c.spec is not None:
                sys = c.spec.law
            else:
                b = beliefs.objects[beliefs.index[i]]
                b = b if scale[i] == 1.0 else b.replace(ms=b.ms * scale[i])
                assert c.entry is not None
                sys = c.entry.lti(values, b)
            assert sys is not None
            blocks[key] = encode_lti(sys.A, sys.B, sys.C, sys.D)
        arr[i, COL["lti_nc"]] = blocks[key][0]  # then A, B, C, D from lti0 (encode_lti)
        arr[i, COL["lti0"] : COL["lti0"] + blocks[key].size - 1] = blocks[key][1:]
    return arr


def _space_rows(
    space: pd.DataFrame,
    params: Any,
    belief: Any,
    design: Any,
    hardware: Any,
    design_arg: str = "design",
) -> tuple[np.ndarray, pd.DataFrame]:
    space = check_space(space)
    n = len(space)
    truths = _PerRow(
        "params",
        lin_kanellakopoulos() if params is None else params,
        n,
        QuarterCarParams,
        "QuarterCarParams (e.g. preset())",
    )
    beliefs = (
        truths
        if belief is None
        else _PerRow("belief", belief, n, QuarterCarParams, "QuarterCarParams (e.g. preset())")
    )
    designs = _PerRow(
        design_arg, default_design() if design is None else design, n, SMCDesign, "an SMCDesign"
    )
    hws = _PerRow(
        "hardware", Hardware() if hardware is None else hardware, n, Hardware, "a Hardware(...)"
    )
    res = _resolve(space, designs, beliefs, hws)
    return _encode(res, truths, beliefs, hws), res.space


# ---- entry points ------------------------------------------------------------------------------
def _broadcast(items: Mapping[str, Any], pair_ok: str) -> int:
    """The common length of the sequences among ``items`` (1 if none), checked."""
    lengths = {k: len(v) for k, v in items.items() if _is_seq(v, k == pair_ok)}
    if len(set(lengths.values())) > 1:
        raise ParameterError(
            f"design_table sequences differ in length: {lengths}; pass "
            "sequences of one length or scalars."
        )
    return next(iter(lengths.values()), 1)


def _is_seq(v: Any, pair_ok: bool) -> bool:
    if (
        pair_ok
        and isinstance(v, tuple)
        and len(v) == 2
        and isinstance(v[0], str)
        and (v[1] is None or isinstance(v[1], Mapping))
    ):
        return False  # a controller named as (name, values)
    return isinstance(v, (list, tuple))


def design_table(
    designs: SMCDesign | Sequence[SMCDesign] | None = None,
    *,
    params: QuarterCarParams | Sequence[QuarterCarParams] | None = None,
    belief: QuarterCarParams | Sequence[QuarterCarParams] | None = None,
    controller: Any = DEFAULT_CONTROLLER,
    road: int | Sequence[int] = 0,
    hardware: Hardware | Sequence[Hardware] | None = None,
) -> pd.DataFrame:
    """Encode designs and plants as the kernel's table (one row per simulation).

    Scalars broadcast against sequences; all sequences must have one length. The rows
    are encoded as a space of one row per design (:func:`encode_space`): one encoder.

    Parameters
    ----------
    designs : SMCDesign or sequence of SMCDesign, optional
        Sliding-mode designs (default: :func:`~suspension_ctrl.design.default_design`);
        every row's ``u_max`` comes from its design.
    params : QuarterCarParams or sequence, optional
        Plant truth (default preset). Its damper must be a float or a
        :class:`~suspension_ctrl.params.DamperVariation`.
    belief : QuarterCarParams or sequence, optional
        The controller's belief (default: the truth): the sliding-mode law reads
        ``gm = 1 / belief.ms`` (and ``gmu = 1 / belief.mu`` for a surface weighing
        ``x4``); LQR and H-infinity are designed on it.
    controller : controller spec or a sequence of them
        A name of :data:`~suspension_ctrl.controllers.REGISTRY` (``"smc-dob"`` and
        ``"smc"`` run ``designs``; an LTI entry runs with its default values, see
        :func:`controller_table` for others), or any other form
        :func:`~suspension_ctrl.controllers.resolve_controller` reads (a ``(name,
        values)`` pair, an LTI ``control.StateSpace`` on ``x1..x4`` or on
        ``susp_travel``, a :class:`~suspension_ctrl.controllers.ControllerSpec`, ...).
    road : int or sequence of int
        Index into the ``roads`` list passed to
        :func:`~suspension_ctrl.engine.run.simulate_batch`.
    hardware : Hardware or sequence of Hardware, optional
        Actuator, sampling and sensors (:mod:`suspension_ctrl.hardware`; default: ideal,
        continuous, perfect).

    Returns
    -------
    pandas.DataFrame
        Columns :data:`~suspension_ctrl.engine.layout.COLUMNS`.

    Examples
    --------
    >>> tab = design_table([default_design(), default_design().replace(K=30.0)])
    >>> tab.shape == (2, len(COLUMNS)), list(tab["K"])
    (True, [15.0, 30.0])
    """
    items = {
        "designs": designs,
        "params": params,
        "belief": belief,
        "controller": controller,
        "road": road,
        "hardware": hardware,
    }
    n = _broadcast(items, "controller")
    cells = np.empty(n, dtype=object)
    cells[:] = [controller] * n if not _is_seq(controller, True) else list(controller)
    roads: list[Any] = [road] * n if not isinstance(road, (list, tuple)) else list(road)
    arr, _ = _space_rows(
        pd.DataFrame({"controller": cells}), params, belief, designs, hardware, "designs"
    )
    arr[:, COL["road"]] = [int(r) for r in roads]
    return pd.DataFrame(arr, columns=COLUMNS, copy=False)


def controller_table(
    controller: Any,
    values: Mapping[str, Any] | None = None,
    params: QuarterCarParams | None = None,
    *,
    belief: QuarterCarParams | None = None,
    u_max: float = math.inf,
    road: int = 0,
    hardware: Hardware | None = None,
) -> pd.DataFrame:
    """One design-table row for a controller with its parameter values.

    Parameters
    ----------
    controller : controller spec
        A name of :data:`~suspension_ctrl.controllers.REGISTRY` or any form
        :func:`~suspension_ctrl.controllers.resolve_controller` reads.
    values : dict, optional
        Its parameter values (validated by its declarations).
    params : QuarterCarParams, optional
        Plant truth.
    belief : QuarterCarParams, optional
        The controller's belief (default: the truth; LQR and H-infinity are designed on
        it).
    u_max : float
        Actuator limit, N.
    road : int
        Road index.
    hardware : Hardware, optional
        Actuator, sampling and sensors (default: ideal, continuous).

    Examples
    --------
    >>> tab = controller_table("skyhook", {"c_sky": 3000.0})
    >>> int(tab["use_ctrl"].iloc[0]) == CTRL_LTI, float(tab["lti153"].iloc[0])
    (True, 0.0)
    """
    params = lin_kanellakopoulos() if params is None else params
    belief = params if belief is None else belief
    u_max = SMC_PARAMS["u_max"].check(u_max, "controller_table ")
    spec = resolve_controller(controller, values=values, belief=belief)
    if spec.kind == "smc" and not math.isinf(u_max):
        spec = resolve_controller(spec, values={"u_max": u_max})
    return design_table(
        default_design().replace(u_max=u_max),
        params=params,
        belief=belief,
        controller=spec,
        road=road,
        hardware=hardware,
    )


def encode_space(
    space: pd.DataFrame,
    n_roads: int = 1,
    *,
    params: QuarterCarParams | None = None,
    belief: QuarterCarParams | None = None,
    design: SMCDesign | None = None,
    hardware: Hardware | None = None,
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The kernel table of every (design, road) and the space as it runs, from one reading.

    Rows are ordered design-major: row ``i * n_roads + j`` is design ``i`` on road ``j``.
    The table is :func:`space_to_table`'s, the space :func:`resolve_space`'s.

    Parameters
    ----------
    space : pandas.DataFrame
        The designs (:data:`SPACE_COLUMNS`; see :mod:`suspension_ctrl.sweep`).
    n_roads : int
        Number of roads.
    params : QuarterCarParams, optional
        The plant the scale columns scale (default preset; its damper must be a float or
        :class:`~suspension_ctrl.params.DamperVariation`).
    belief : QuarterCarParams, optional
        The controller's belief, which ``belief_ms_scale`` scales (default: ``params``).
    design : SMCDesign, optional
        The design for whatever the space does not name (default design).
    hardware : Hardware, optional
        Actuator, sampling and sensors for whatever the space does not name (an
        ``actuator`` column names the kind; ``w``, ``tau``, ``ts``, ``noise_*`` ...
        columns set their values; ``ts = 0`` is continuous control).

    Returns
    -------
    (pandas.DataFrame, pandas.DataFrame)
        The table (:data:`~suspension_ctrl.engine.layout.COLUMNS`) and the space with
        the values used.

    Examples
    --------
    >>> tab, used = encode_space(pd.DataFrame({"S": [2.0, 5.0], "K": [np.nan, 30.0]}), 3)
    >>> tab.shape[0], used["K"].tolist()
    (6, [15.0, 30.0])
    """
    if isinstance(n_roads, bool) or not isinstance(n_roads, (int, np.integer)) or n_roads < 1:
        raise ParameterError(f"n_roads must be a positive integer; received {n_roads!r}.")
    arr, used = _space_rows(space, params, belief, design, hardware)
    arr = np.repeat(arr, n_roads, axis=0)
    arr[:, COL["road"]] = np.tile(np.arange(n_roads), len(used))
    return pd.DataFrame(arr, columns=COLUMNS, copy=False), used


def space_to_table(
    space: pd.DataFrame,
    n_roads: int,
    *,
    params: QuarterCarParams | None = None,
    belief: QuarterCarParams | None = None,
    design: SMCDesign | None = None,
    hardware: Hardware | None = None,
) -> pd.DataFrame:
    """Kernel table (:data:`~suspension_ctrl.engine.layout.COLUMNS`) for every (design, road).

    The table of :func:`encode_space`; rows design-major (row ``i * n_roads + j`` is
    design ``i`` on road ``j``).

    Parameters
    ----------
    space : pandas.DataFrame
        The designs (:data:`SPACE_COLUMNS`).
    n_roads : int
        Number of roads.
    params, belief : QuarterCarParams, optional
        The plant the scale columns scale, and the controller's belief (default:
        ``params``), as in :func:`encode_space`.
    design : SMCDesign, optional
        The design for whatever the space does not name.
    hardware : Hardware, optional
        Actuator, sampling and sensors for whatever the space does not name.

    Returns
    -------
    pandas.DataFrame
        The table.

    Examples
    --------
    >>> space_to_table(pd.DataFrame({"S": [2.0, 5.0]}), 3).shape[0]
    6
    """
    return encode_space(
        space, n_roads, params=params, belief=belief, design=design, hardware=hardware
    )[0]


def resolve_space(
    space: pd.DataFrame, *, design: SMCDesign | None = None, hardware: Hardware | None = None
) -> pd.DataFrame:
    """The space as a sweep runs it: checked, with every empty cell it uses filled.

    An empty cell (NaN) means "the base value": the design's (for the sliding-mode
    parameters it has), else the declaration's default (:data:`~suspension_ctrl.
    components.SMC_PARAMS`, the row's controller's declarations, 1 for a plant scale)
    or the hardware's. The sweep's table reports the value used, not NaN. A cell the row
    does not use stays NaN: ``S`` on an LQR row, ``S0`` on a linear surface. A value in a
    column the row does not use is refused, naming the row, the column and the
    controller (``c_sky`` on an ``lqr`` row) or the surface family (``S0`` on a linear
    row), as are non-numbers, non-finite values (``inf`` only where the declaration
    allows it, e.g. ``u_max``) and values outside the declared rule.

    Parameters
    ----------
    space : pandas.DataFrame
        The designs.
    design : SMCDesign, optional
        Design for what the space does not vary (default design).
    hardware : Hardware, optional
        Hardware for what the space does not vary.

    Returns
    -------
    pandas.DataFrame
        The same columns and rows, empty cells filled where used.

    Raises
    ------
    ParameterError
        Naming the column, the row and the rule (or the controller and its parameters,
        or the surface family and its parameters).

    Examples
    --------
    >>> resolve_space(pd.DataFrame({"K": [20.0, np.nan], "S": [np.nan, 8.0]})
    ...               )[["S", "K"]].values.tolist()
    [[5.0, 20.0], [8.0, 15.0]]
    """
    space = check_space(space)
    n = len(space)
    beliefs = _PerRow("belief", lin_kanellakopoulos(), n, QuarterCarParams, "")
    designs = _PerRow(
        "design", default_design() if design is None else design, n, SMCDesign, "an SMCDesign"
    )
    hws = _PerRow(
        "hardware", Hardware() if hardware is None else hardware, n, Hardware, "a Hardware(...)"
    )
    return _resolve(space, designs, beliefs, hws).space


# ---- validation --------------------------------------------------------------------------
def validate_table(tab: pd.DataFrame, n_roads: int) -> np.ndarray:
    """The table as the kernels read it (floats, :data:`~suspension_ctrl.engine.layout.
    COLUMNS` in order), every column checked by its rule.

    Parameters
    ----------
    tab : pandas.DataFrame
        A design table (:func:`design_table`, :func:`space_to_table`, ...).
    n_roads : int
        Number of roads its ``road`` column indexes.

    Returns
    -------
    numpy.ndarray
        Rows x columns.

    Raises
    ------
    ParameterError
        Naming the row, the column and the rule.

    Examples
    --------
    >>> validate_table(design_table(), 1).shape == (1, len(COLUMNS))
    True
    """
    if not isinstance(tab, pd.DataFrame):
        raise ParameterTypeError(
            f"table must be a pandas DataFrame from design_table(); received {type(tab).__name__}."
        )
    missing = [c for c in COLUMNS if c not in tab.columns]
    if missing:
        raise ParameterError(
            f"design table lacks columns {missing}; build it with "
            "design_table() or sweep's space helpers."
        )
    arr = tab[COLUMNS].to_numpy(dtype=float, copy=True)
    finite = np.isfinite(arr)
    for k in ("u_max", "f_max", "rate_max", "travel_max"):
        finite[:, COL[k]] |= np.isposinf(arr[:, COL[k]])  # inf means no limit (no stops)
    if not finite.all():
        r, c = np.argwhere(~finite)[0]
        raise ParameterError(
            f"design table row {int(r)} has a non-finite {COLUMNS[c]} "
            f"({float(arr[r, c]):g}); every value except the limits u_max, f_max, "
            "rate_max must be finite."
        )
    # the sign rules of the plant's and the law's columns: one check, two rules
    sign_rules = (
        (
            ("ms", "mu", "k1s", "kt", "g", "c0", "gm", "gmu", "K", "phi", "l1", "S"),
            "> 0",
            np.less_equal,
        ),
        (("k2s", "ct", "amp", "kst", "l3"), ">= 0", np.less),
    )
    for names, rule, fails in sign_rules:
        for name in names:
            v = arr[:, COL[name]]
            bad = fails(v, 0.0)
            if bad.any():
                r = int(np.argmax(bad))
                raise ParameterError(
                    f"design table row {r}: {name} must be {rule}; received {float(v[r]):g}."
                )
    for name in CONTACT_COLUMNS:  # the plant's contact options, by their declarations
        CONTACT_PARAMS[name].check_column(arr[:, COL[name]], name)
    lift = arr[:, COL["unilateral_tyre"]]
    if not np.isin(lift, (0.0, 1.0)).all():
        r = int(np.argmax(~np.isin(lift, (0.0, 1.0))))
        raise ParameterError(
            f"design table row {r}: unilateral_tyre must be 0 or 1; received "
            f"{float(lift[r]):g}. Use 1 for the tyre that only pushes, 0 for eq. (2)'s."
        )
    codes = arr[:, COL["use_ctrl"]]
    # the law divides by the surface's input gain gm - c4 gmu (1/ms - c4/mu of the belief)
    gs = eq.surface_gain(arr[:, COL["gm"]], arr[:, COL["gmu"]], arr[:, COL["c4"]])
    bad = (codes == CTRL_SMC) & ~(gs > 0)
    if bad.any():
        r = int(np.argmax(bad))
        raise ParameterError(
            f"design table row {r}: the surface's input gain gm - c4 gmu (1/ms - c4/mu of "
            f"the belief) must be > 0; received {float(gs[r]):g} 1/kg (c4 = "
            f"{float(arr[r, COL['c4']]):g}). Use c4 < mu/ms of the belief."
        )
    if not np.isin(codes, (CTRL_PASSIVE, CTRL_SMC, CTRL_LTI)).all():
        raise ParameterError(
            f"design table use_ctrl must be {CTRL_PASSIVE} (passive), "
            f"{CTRL_SMC} (SMC) or {CTRL_LTI} (LTI); received "
            f"{sorted(set(codes.tolist()))[:5]}."
        )
    nc = arr[:, COL["lti_nc"]]
    if ((nc < 0) | (nc > LTI_MAX_STATES) | (nc != np.round(nc))).any():
        raise ParameterError(
            f"design table lti_nc must be a whole number in [0, {LTI_MAX_STATES}]."
        )
    if (arr[:, COL["amp"]] >= 1).any():
        raise ParameterError("design table: damper amplitude must be < 1 (cs(t) > 0).")
    _validate_hardware(arr)
    roads_idx = arr[:, COL["road"]]
    if ((roads_idx < 0) | (roads_idx >= n_roads) | (roads_idx != np.round(roads_idx))).any():
        raise ParameterError(
            f"design table road indices must be integers in [0, {n_roads}); "
            f"received {sorted(set(roads_idx.tolist()))[:10]}."
        )
    if (arr[:, COL["kind"]] == eq.SURF_TANH).any() and (
        arr[arr[:, COL["kind"]] == eq.SURF_TANH, COL["c"]] <= 0
    ).any():
        raise ParameterError("tanh surfaces need width c > 0.")
    return arr


def _validate_hardware(arr: np.ndarray) -> None:
    """The hardware columns by their declarations (one rule with the objects')."""
    codes = {a.code: a for a in ACTUATORS.values()}
    act = arr[:, COL["act_kind"]]
    if not np.isin(act, list(codes)).all():
        raise ParameterError(
            f"design table act_kind must be one of {sorted(codes)} "
            f"({[a.name for a in codes.values()]}); received "
            f"{sorted(set(act.tolist()))[:5]}."
        )
    for a in ACTUATORS.values():
        rows = act == a.code
        if rows.any():
            for k, prm in a.params.items():
                prm.check_column(arr[rows, COL[k]], k)
    hyd = act == ACTUATORS["hydraulic"].code
    if hyd.any():
        check_relief(
            arr[hyd, COL["p_relief"]], arr[hyd, COL["p_s"]], "design table", np.flatnonzero(hyd)
        )
    vd = act == ACTUATORS["variable-damper"].code
    if vd.any():
        check_damping_range(
            arr[vd, COL["c_min"]], arr[vd, COL["c_max"]], "design table", np.flatnonzero(vd)
        )
    sampled = arr[:, COL["ts"]] != 0
    if sampled.any():
        SAMPLING_PARAMS["ts"].check_column(arr[sampled, COL["ts"]], "ts")
    for k, prm in SENSOR_PARAMS.items():
        prm.check_column(arr[:, COL[k]], k)
    if not np.isin(arr[:, COL["est"]], list(ESTIMATORS.values())).all():
        raise ParameterError(f"design table est must be one of {ESTIMATORS}.")
    if not np.isin(arr[:, COL["delay"]], (0.0, 1.0)).all():
        raise ParameterError("design table delay must be 0 or 1.")
    seed = arr[:, COL["seed"]]
    if ((seed < 0) | (seed != np.round(seed)) | (seed >= 2**31)).any():
        raise ParameterError("design table seed must be a whole number in [0, 2^31).")
    noisy = (arr[:, COL["noise_x1"] : COL["noise_x1"] + 2 * N_SENSORS] != 0).any(axis=1) | (
        arr[:, COL["est"]] != 0
    )
    if (noisy & ~sampled).any():
        r = int(np.argmax(noisy & ~sampled))
        raise ParameterError(
            f"design table row {r}: sensor noise, bias and the estimator "
            "need a sampled-data controller (ts > 0)."
        )


#: Former name of :func:`validate_table` (the engine's run and batch's re-exports).
_validate_table = validate_table
