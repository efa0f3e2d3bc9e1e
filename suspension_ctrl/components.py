"""Parameters declared once: name, unit, bounds, default and meaning; validation from them.

Every tunable parameter of a component (a controller's gain, a surface's slope, an
actuator's bandwidth) is a :class:`Param`. Objects (``SMCDesign``, surfaces), sweep columns,
``params=`` overrides and CLI flags all validate through :meth:`Param.check` or
:meth:`Param.check_column`, so a rule is written once and its message is the same
everywhere. The sliding-mode design's parameters are declared here (:data:`SMC_PARAMS`);
the other controllers declare theirs in :mod:`suspension_ctrl.controllers`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import control as ct
import numpy as np

from ._validation import ParameterError, check_real

__all__ = [
    "Param",
    "declare",
    "SMC_PARAMS",
    "DEFAULT_VALUES",
    "CONTROL_KINDS",
    "LTI_MAX_STATES",
    "LTI_SIZE",
    "check_values",
    "check_smc_gains",
    "encode_lti",
    "discretise_lti",
]


@dataclass(frozen=True)
class Param:
    """A component parameter: its unit, its admissible interval and its default.

    Parameters
    ----------
    name : str
        Name (as used in ``params=`` dicts, sweep columns and ``--value`` flags).
    unit : str
        SI unit.
    default : float
        Default value.
    lo, hi : float
        Bounds of the admissible interval.
    lo_open, hi_open : bool
        Whether the bounds themselves are excluded.
    allow_inf : bool
        Whether ``inf`` is admitted (e.g. ``u_max``: no limit).
    doc : str
        What the parameter means (one line; also the hint of an error message).

    Examples
    --------
    >>> k = Param("K", "1/s", 15.0, lo=0.0, lo_open=True, doc="reaching gain")
    >>> k.rule
    '> 0'
    >>> k.check(20, "SMCDesign ")
    20.0
    """

    name: str
    unit: str
    default: float
    lo: float = -math.inf
    hi: float = math.inf
    lo_open: bool = False
    hi_open: bool = False
    allow_inf: bool = False
    doc: str = ""

    @property
    def rule(self) -> str:
        """The admissible interval in words, e.g. ``'> 0'`` or ``'in [0, 1)'``."""
        if math.isinf(self.hi):
            return (
                f"{'>' if self.lo_open else '>='} {self.lo:g}"
                if math.isfinite(self.lo)
                else "finite"
            )
        if math.isinf(self.lo):
            return f"{'<' if self.hi_open else '<='} {self.hi:g}"
        return (
            f"in {'(' if self.lo_open else '['}{self.lo:g}, {self.hi:g}"
            f"{')' if self.hi_open else ']'}"
        )

    def _bad(self, v: np.ndarray) -> np.ndarray:
        lo = v <= self.lo if self.lo_open else v < self.lo
        hi = v >= self.hi if self.hi_open else v > self.hi
        inf = np.isposinf(v) & self.allow_inf
        return np.asarray(~inf & (lo | hi | ~np.isfinite(v)), dtype=bool)

    def check(self, value: Any, owner: str = "", *, name: str | None = None) -> float:
        """Return ``value`` as a float inside the interval, or raise a message that names it.

        Parameters
        ----------
        value : float
            The value.
        owner : str
            Prefix of the name in messages, e.g. ``"SMCDesign "`` or ``"--value "``.
        name : str, optional
            The name to show, where the owner calls the parameter otherwise.

        Raises
        ------
        ParameterTypeError
            Not a real number.
        ParameterError
            Outside the interval.
        """
        name = f"{owner}{self.name if name is None else name}"
        if self.allow_inf and isinstance(value, (int, float)) and value == math.inf:
            return math.inf
        v = check_real(name, value, unit=self.unit, fix=self._hint())
        if self._bad(np.array([v]))[0]:
            raise ParameterError(
                f"{name} must be {self.rule} (in {self.unit}); received {v:g}. {self._hint()}"
            )
        return v

    def check_column(self, values: Any, column: str | None = None) -> np.ndarray:
        """Validate an array (a sweep column): every entry inside the interval.

        Raises
        ------
        ParameterError
            Naming the column, the rule and the first offending row.

        Examples
        --------
        >>> try:
        ...     Param("c_sky", "N s/m", 2500.0, lo=0.0).check_column([100.0, -5.0])
        ... except ParameterError as exc:
        ...     print(str(exc)[:58])
        column 'c_sky' row 1: c_sky must be >= 0 (in N s/m); recei
        """
        try:
            v = np.asarray(values, dtype=float)
        except (TypeError, ValueError):
            raise ParameterError(
                f"column {column or self.name!r} must hold numbers in "
                f"{self.unit}; received {list(values)[:3]!r}..."
            ) from None
        bad = self._bad(v)
        if bad.any():
            i = int(np.argmax(bad))
            raise ParameterError(
                f"column {column or self.name!r} row {i}: {self.name} must be "
                f"{self.rule} (in {self.unit}); received {v.flat[i]:g}. "
                f"{self._hint()}"
            )
        return v

    def _hint(self) -> str:
        text = f"{self.name} is the {self.doc}" if self.doc else ""
        return (text + ".") if text else "Pass a value inside the interval."


def declare(*params: Param) -> dict[str, Param]:
    """A registry of parameter declarations by name, in the order given.

    The one way the package's parameter tables (:data:`SMC_PARAMS`,
    :data:`~suspension_ctrl.params.CONTACT_PARAMS`, ...) are built: a name declared twice
    is refused (a dict would silently keep the second).

    Parameters
    ----------
    *params : Param
        The declarations.

    Returns
    -------
    dict of str to Param
        ``{param.name: param}``.

    Raises
    ------
    ParameterError
        A name declared twice.

    Examples
    --------
    >>> reg = declare(Param("K", "1/s", 15.0, lo=0.0), Param("phi", "m/s", 0.05, lo=0.0))
    >>> list(reg), reg["K"].unit
    (['K', 'phi'], '1/s')
    """
    out: dict[str, Param] = {}
    for p in params:
        if p.name in out:
            raise ParameterError(
                f"parameter {p.name!r} is declared twice; received {out[p.name]!r} and "
                f"{p!r}. Give each declaration its own name."
            )
        out[p.name] = p
    return out


def _p(name: str, unit: str, default: float, doc: str, **kw: Any) -> Param:
    return Param(name, unit, default, doc=doc, **kw)


#: The sliding-mode controller's and observer's parameters (eqs. 13, 20, 26, 27, 29).
SMC_PARAMS: dict[str, Param] = declare(
    _p(
        "S",
        "1/s",
        5.0,
        "sliding-surface slope (far from rest for tanh and cubic)",
        lo=0.0,
        lo_open=True,
    ),
    _p("S0", "1/s", 15.0, "tanh surface's slope at rest", lo=0.0, lo_open=True),
    _p("width", "m", 0.002, "tanh surface's width of the steep region", lo=0.0, lo_open=True),
    _p("S3", "1/(s m^2)", 4e4, "cubic surface's cubic coefficient", lo=0.0),
    _p("c1", "1/s", 5.0, "state surface's weight of the body height x1", lo=0.0, lo_open=True),
    _p("c3", "1/s", 0.0, "state surface's weight of the wheel height x3"),
    _p("c4", "-", 0.0, "state surface's weight of the wheel velocity x4 (1/ms - c4/mu > 0)"),
    _p("K", "1/s", 15.0, "reaching gain", lo=0.0, lo_open=True),
    _p("kst", "m/s^2", 0.5, "switching gain", lo=0.0),
    _p("phi", "m/s", 0.05, "boundary layer's positive width", lo=0.0, lo_open=True),
    _p("L", "1/s", 50.0, "observer gain p'(0) = l1", lo=0.0, lo_open=True),
    _p("l3", "s/m^2", 0.0, "observer gain's cubic coefficient", lo=0.0),
    _p(
        "u_max",
        "N",
        math.inf,
        "actuator force limit (inf: none)",
        lo=0.0,
        lo_open=True,
        allow_inf=True,
    ),
)


#: The kinds of law both engines run: no force, the sliding-mode law of ``equations``, an
#: LTI law. The one list: :data:`suspension_ctrl.controllers.KINDS` and
#: :data:`suspension_ctrl.engine.layout.CONTROL_KINDS` are this tuple, and a kind's
#: position in it is the batch engine's ``use_ctrl`` code (declared here, with the other
#: declarations the compiled kernels freeze, so a change makes their cache stale).
CONTROL_KINDS = ("passive", "smc", "lti")

#: Largest number of states of an LTI controller (the batch engine's fixed-size block).
LTI_MAX_STATES = 10

#: Flattened size of an LTI controller's ``(A, B, C, D)`` on the 4 plant states.
LTI_SIZE = LTI_MAX_STATES * LTI_MAX_STATES + 4 * LTI_MAX_STATES + LTI_MAX_STATES + 4

#: Default values of the SMC + DOB controller (S, K in 1/s; L in 1/s; kst in m/s^2; phi in
#: m/s), from the declarations above (``DEFAULT_GAINS``, its deprecated alias, until 0.2).
#: Chosen by simulation on the two-bump road (see docs/paper.md): peak ``|x1|`` cut by
#: > 70 % within +-3 kN.
DEFAULT_VALUES: dict[str, float] = {k: SMC_PARAMS[k].default for k in ("S", "K", "L", "kst", "phi")}


def check_values(
    values: Mapping[str, Any], params: Mapping[str, Param], owner: str
) -> dict[str, float]:
    """Validate a mapping of values against declared parameters; unknown names raise.

    Parameters
    ----------
    values : mapping
        Name -> value.
    params : mapping
        Name -> :class:`Param` (the declarations).
    owner : str
        Who takes them, for messages (e.g. ``"skyhook"``).

    Examples
    --------
    >>> check_values({"K": 20}, SMC_PARAMS, "smc-dob")
    {'K': 20.0}
    >>> try:
    ...     check_values({"k": 20}, SMC_PARAMS, "smc-dob")
    ... except ParameterError as exc:
    ...     print(str(exc)[:48])
    unknown parameter(s) ['k'] for smc-dob; expected
    """
    unknown = sorted(set(values) - set(params))
    if unknown:
        raise ParameterError(
            f"unknown parameter(s) {unknown} for {owner}; expected some of {list(params)}."
        )
    return {k: params[k].check(v, f"{owner} ") for k, v in values.items()}


def check_smc_gains(owner: str, K: Any, kst: Any, phi: Any) -> tuple[float, float, float]:
    """Validate the reaching gain (1/s), switching gain (m/s^2) and boundary layer (m/s).

    Parameters
    ----------
    owner : str
        Who takes them, for messages.
    K, kst, phi : float
        The values (1/s, m/s^2, m/s).

    Examples
    --------
    >>> check_smc_gains("SMCDesign", 15, 0.5, 0.05)
    (15.0, 0.5, 0.05)
    """
    return tuple(
        SMC_PARAMS[k].check(v, f"{owner} ")
        for k, v in (("K", K), ("kst", kst), ("phi", phi))  # type: ignore[return-value]
    )


def encode_lti(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray) -> np.ndarray:
    """Flatten an LTI controller on the plant states into the table's ``lti*`` columns.

    ``xc' = A xc + B x``, ``u = C xc + D x`` with ``x = (x1, x2, x3, x4)``; ``A`` is
    ``nc x nc`` with ``nc <= LTI_MAX_STATES``. Returns ``nc`` followed by the
    zero-padded ``A`` (row-major, ``LTI_MAX_STATES`` square), ``B``, ``C``, ``D``.

    Examples
    --------
    >>> row = encode_lti(np.zeros((0, 0)), np.zeros((0, 4)), np.zeros((1, 0)),
    ...                  np.array([[0.0, -2500.0, 0.0, 0.0]]))   # skyhook, 2500 N s/m
    >>> row.size == 1 + LTI_SIZE, float(row[0]), float(row[1 + LTI_SIZE - 3])
    (True, 0.0, -2500.0)
    """
    A, B, C, D = (np.asarray(m, dtype=float) for m in (A, B, C, D))
    nc = A.shape[0] if A.size else 0
    if nc > LTI_MAX_STATES:
        raise ParameterError(
            f"an LTI controller may have at most {LTI_MAX_STATES} states in "
            f"the batch engine; received {nc}. Reduce it first (e.g. "
            "control.balred)."
        )
    if B.size != 4 * nc or C.size != nc or D.size != 4:
        raise ParameterError(
            f"an LTI controller needs B ({nc} x 4), C (1 x {nc}) and D "
            f"(1 x 4) on the plant states x1..x4; received {B.shape}, "
            f"{C.shape}, {D.shape}."
        )
    m = LTI_MAX_STATES
    Ap = np.zeros((m, m))
    Bp = np.zeros((m, 4))
    Cp = np.zeros(m)
    Ap[:nc, :nc] = A.reshape(nc, nc)
    Bp[:nc] = B.reshape(nc, 4)
    Cp[:nc] = C.reshape(nc)
    return np.concatenate([[float(nc)], Ap.ravel(), Bp.ravel(), Cp, D.ravel()])


def discretise_lti(block: np.ndarray, ts: float) -> np.ndarray:
    """An encoded LTI controller (:func:`encode_lti`) sampled with ZOH at ``ts`` (s).

    ``(A, B)`` become ``(Ad, Bd)`` of ``control.sample_system(..., method="zoh")``; ``C, D``
    stay. Both engines run the sampled LTI law from this block.

    Examples
    --------
    >>> blk = encode_lti([[-10.0]], [[1.0, 0, 0, 0]], [[1.0]], [[0, 0, 0, 0]])
    >>> float(discretise_lti(blk, 0.1)[1]) == float(np.exp(-1.0))
    True
    """
    blk = np.asarray(block, dtype=float).copy()
    nc = int(blk[0])
    if nc == 0:
        return blk
    m = LTI_MAX_STATES
    A = blk[1 : 1 + m * m].reshape(m, m)[:nc, :nc]
    B = blk[1 + m * m : 1 + m * m + 4 * m].reshape(m, 4)[:nc]
    C = blk[1 + m * m + 4 * m : 1 + m * m + 5 * m][:nc].reshape(1, nc)
    D = blk[1 + m * m + 5 * m :].reshape(1, 4)
    sd = ct.sample_system(ct.ss(A, B, C, D), ts, method="zoh")
    return encode_lti(sd.A, sd.B, sd.C, sd.D)


#: Deprecated names (one release): old -> new; each use warns (:mod:`._deprecation`).
_RENAMED = {"DEFAULT_GAINS": "DEFAULT_VALUES"}


def __getattr__(name: str) -> Any:
    from ._deprecation import renamed_attribute

    return renamed_attribute(__name__, name, _RENAMED, globals())
