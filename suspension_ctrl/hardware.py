"""The hardware between a control law and the car: actuators, force loop, sampling, sensors.

Each piece is a component declared once: its parameters (:class:`~suspension_ctrl.components.Param`,
SI units and bounds), its python-control block and its law in
:mod:`suspension_ctrl.equations` (the batch kernel compiles the same functions).

* **Actuators** (:data:`ACTUATORS`): ``ideal`` (the demanded force, at once),
  ``first-order`` (``F = u_d / (1 + s/w)`` with force and rate limits, ``w = 60 rad/s`` as in
  the MathWorks Robust Control Toolbox active-suspension example) and ``hydraulic`` (the
  electro-hydraulic actuator of Alleyne & Hedrick, IEEE TCST 3(1), 1995, as used by Lin &
  Kanellakopoulos 1997, driven through the :data:`FORCE_LOOP`, with cross-port relief
  valves at ``P_relief <= P_s``), and the semi-active ``variable-damper``
  (``F = -c (xs' - xu')``, ``c`` in ``[c_min, c_max]`` lagging its command), on which any
  controller runs **clipped**: it applies the demand where that is dissipative, otherwise
  the nearest force it can give (:func:`variable_damper`).
  For every actuator the loop's ``u_max`` bounds the force applied, not only the demand
  (the hydraulic one's relief valves are set to ``min(P_relief, u_max / A)``).
  The semi-active ``mr-damper`` (:func:`mr_damper`: the magnetorheological damper of
  Spencer, Dyke, Sain & Carlson 1997, a modified Bouc-Wen model, its voltage set by the
  clipped-optimal law of Dyke et al. 1996 from any controller's demand); its force is what
  the damper gives (``u_max`` bounds its demand).
* **Force loop**: turns any controller's force demand into a valve voltage, proportional
  with optional integral action and back-calculation anti-windup. It is analog (continuous),
  as a servo amplifier's inner loop is.
* **Sampling** (:class:`Sampling`): the controller runs every ``ts`` seconds with a
  zero-order hold on its demand and, optionally, one sample of computation delay; the car
  and the actuator are integrated continuously between samples. The sliding-mode observer
  is advanced by forward Euler (what an embedded controller computes); an LTI controller by
  its exact ZOH discretisation (``control.sample_system``).
* **Sensors** (:class:`Sensors`): which signals the controller reads, with seeded white
  noise and bias per signal. A car cannot measure the body's absolute displacement; the
  ``"accelerometer"`` estimator integrates body (and wheel) accelerometers through a
  second-order high-pass ``s^2/(s^2 + 2 zeta w s + w^2)`` (``zeta = 1/sqrt 2``), which is
  what the sliding-mode law then sees as ``x1, x2`` (and an LTI law as ``x3, x4``).
  Sensors are read by a digital controller, so noise, bias and the estimator need a
  :class:`Sampling`.

Sign convention: the force ``u`` (N) pushes the body up and the wheel down.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import control as ct
import numpy as np
from scipy.linalg import expm

from . import equations as eq
from ._validation import ParameterError, ParameterTypeError
from .components import LTI_MAX_STATES, SMC_PARAMS, Param, check_values

if TYPE_CHECKING:
    from .controllers import ControllerSpec
    from .params import QuarterCarParams

__all__ = [
    "ACTUATORS",
    "SEMI_ACTIVE",
    "FORCE_LOOP",
    "SAMPLING_PARAMS",
    "SENSOR_SIGNALS",
    "SENSOR_PARAMS",
    "ESTIMATORS",
    "ESTIMATOR_SIGNALS",
    "HW_COLUMNS",
    "DIGITAL_STATES",
    "ActuatorKind",
    "Actuator",
    "Sampling",
    "Sensors",
    "Hardware",
    "ideal",
    "first_order",
    "hydraulic",
    "variable_damper",
    "check_damping_range",
    "mr_damper",
    "MR_DAMPER_PARAMS",
    "MR_FORCE_COEFFICIENTS",
    "MR_RATE_VELOCITY",
    "MR_PLATEAU_WEIGHT",
    "check_mr_damper",
    "mr_fastest_rate",
    "parse_actuator",
    "check_relief",
    "actuator_blocks",
    "estimator_matrices",
    "fastest_rate",
    "LAW_KEYS",
    "DIGITAL_INPUTS",
    "digital_controller",
    "SampledLoop",
    "actuator_of",
]


@dataclass(frozen=True)
class ActuatorKind:
    """A registered actuator: its code in the batch engine, states and parameters.

    Parameters
    ----------
    name : str
        Registry name (``ideal``, ``first_order``, ``hydraulic``).
    code : int
        The actuator's code in the batch engine's table.
    summary : str
        One line for listings and the command line's help.
    states : tuple of str
        The actuator's states, in the order the engines hold them.
    params : dict of str to Param
        Its declared parameters (unit, default, bounds).
    semi_active : bool
        A damper that can only dissipate: any controller runs clipped on it
        (:data:`SEMI_ACTIVE`).

    Examples
    --------
    >>> ACTUATORS["hydraulic"].states
    ('p_load', 'x_v', 'xi')
    """

    name: str
    code: int
    summary: str
    states: tuple[str, ...] = ()
    params: dict[str, Param] = field(default_factory=dict)
    semi_active: bool = False


def _decl(*ps: Param) -> dict[str, Param]:
    return {p.name: p for p in ps}


#: The force loop's parameters (hydraulic actuator's valve voltage from a force demand).
FORCE_LOOP: dict[str, Param] = _decl(
    Param("k_p", "V/N", 6e-5, lo=0.0, lo_open=True, doc="force loop's proportional gain"),
    Param("k_i", "V/(N s)", 0.0, lo=0.0, doc="force loop's integral gain (0: proportional)"),
    Param("k_aw", "1/s", 20.0, lo=0.0, doc="force loop's anti-windup tracking rate"),
    Param(
        "k_vel",
        "V/(m/s)",
        3.04,
        lo=0.0,
        doc="force loop's travel-rate feedforward (3.04 = alpha A/(gamma sqrt(P_s) K_v) "
        "of the preset)",
    ),
)

#: The MR damper's parameters: the prototype damper of Spencer, Dyke, Sain & Carlson 1997
#: ("Phenomenological model for magnetorheological dampers", J. Eng. Mech. 123(3):230-238,
#: Table 1: given there in cm and V, here in SI: N s/cm x 100 = N s/m, N/cm x 100 = N/m,
#: cm x 0.01 = m, cm^-2 x 1e4 = m^-2), the order of equations.mr_damper_step's tuple.
MR_DAMPER_PARAMS: dict[str, Param] = _decl(
    Param(
        "mr_c0a", "N s/m", 2100.0, lo=0.0, lo_open=True, doc="MR viscous c0 at 0 V (21.0 N s/cm)"
    ),
    Param("mr_c0b", "N s/(m V)", 350.0, lo=0.0, doc="MR c0 per volt (3.50 N s/(cm V))"),
    Param("mr_k0", "N/m", 4690.0, lo=0.0, doc="MR stiffness k0 at large velocity (46.9 N/cm)"),
    Param("mr_c1a", "N s/m", 28300.0, lo=0.0, lo_open=True, doc="MR c1 at 0 V (283 N s/cm)"),
    Param("mr_c1b", "N s/(m V)", 295.0, lo=0.0, doc="MR c1 per volt (2.95 N s/(cm V))"),
    Param("mr_k1", "N/m", 500.0, lo=0.0, doc="MR accumulator stiffness k1 (5.00 N/cm)"),
    Param("mr_x0", "m", 0.143, doc="MR accumulator's initial displacement x0 (14.3 cm)"),
    Param("mr_alpha_a", "N/m", 14000.0, lo=0.0, doc="MR Bouc-Wen alpha at 0 V (140 N/cm)"),
    Param("mr_alpha_b", "N/(m V)", 69500.0, lo=0.0, doc="MR alpha per volt (695 N/(cm V))"),
    Param("mr_gamma", "m^-n", 3.63e6, doc="MR Bouc-Wen gamma (363 cm^-2)"),
    Param("mr_beta", "m^-n", 3.63e6, doc="MR Bouc-Wen beta (363 cm^-2)"),
    Param("mr_A", "1", 301.0, lo=0.0, lo_open=True, doc="MR Bouc-Wen A (301)"),
    Param("mr_n", "1", 2.0, lo=1.0, doc="MR Bouc-Wen exponent n (2)"),
    Param(
        "mr_eta", "1/s", 190.0, lo=0.0, lo_open=True, doc="MR voltage filter's rate eta (190 1/s)"
    ),
    Param(
        "mr_v_max",
        "V",
        2.25,
        lo=0.0,
        doc="MR command voltage: the clipped-optimal law's V_max, or the constant voltage "
        "(2.25 V: the damper's saturation, Dyke et al. 1996)",
    ),
    Param(
        "mr_mode",
        "1",
        0.0,
        lo=0.0,
        hi=1.0,
        doc="MR command: 0 clipped-optimal towards the demand, 1 constant mr_v_max",
    ),
)

#: The actuators, by name: the only list of them.
ACTUATORS: dict[str, ActuatorKind] = {
    a.name: a
    for a in (
        ActuatorKind("ideal", 0, "the demanded force, applied at once and exactly"),
        ActuatorKind(
            "first-order",
            1,
            "force lag 1/(1 + s/w) with force and rate limits",
            ("force",),
            _decl(
                Param(
                    "w", "rad/s", 60.0, lo=0.0, lo_open=True, doc="first-order actuator's bandwidth"
                ),
                Param(
                    "f_max",
                    "N",
                    math.inf,
                    lo=0.0,
                    lo_open=True,
                    allow_inf=True,
                    doc="first-order actuator's force limit (inf: none)",
                ),
                Param(
                    "rate_max",
                    "N/s",
                    math.inf,
                    lo=0.0,
                    lo_open=True,
                    allow_inf=True,
                    doc="first-order actuator's force-rate limit (inf: none)",
                ),
            ),
        ),
        ActuatorKind(
            "hydraulic",
            2,
            "electro-hydraulic servo-valve and cylinder (Alleyne & Hedrick 1995) in a force loop",
            ("p_load", "x_v", "xi"),
            _decl(
                Param("area", "m^2", 3.35e-4, lo=0.0, lo_open=True, doc="cylinder's piston area A"),
                Param(
                    "alpha_h",
                    "N/m^5",
                    4.515e13,
                    lo=0.0,
                    lo_open=True,
                    doc="hydraulic coefficient alpha (bulk modulus over volume)",
                ),
                Param("beta_h", "1/s", 1.0, lo=0.0, doc="leakage coefficient beta"),
                Param(
                    "gamma_h",
                    "N/(m^(5/2) kg^(1/2))",
                    1.545e9,
                    lo=0.0,
                    lo_open=True,
                    doc="valve flow coefficient gamma",
                ),
                Param("p_s", "Pa", 10342500.0, lo=0.0, lo_open=True, doc="supply pressure P_s"),
                Param(
                    "p_relief",
                    "Pa",
                    10342500.0,
                    lo=0.0,
                    lo_open=True,
                    doc="cross-port relief valves' setting, |P_L| <= p_relief <= P_s "
                    "(default: at P_s)",
                ),
                Param(
                    "tau",
                    "s",
                    0.003,
                    lo=0.0,
                    lo_open=True,
                    doc="spool time constant (3 ms in Alleyne & Hedrick; 1/30 s lumped)",
                ),
                Param(
                    "k_v",
                    "m/V",
                    1e-3,
                    lo=0.0,
                    lo_open=True,
                    doc="valve gain: spool travel per volt",
                ),
                Param("v_max", "V", 5.0, lo=0.0, lo_open=True, doc="valve voltage limit"),
                *FORCE_LOOP.values(),
            ),
        ),
        # a semi-active damper in the place of the car's passive one; see
        # variable_damper() for the defaults' reasoning
        ActuatorKind(
            "variable-damper",
            3,
            "ideal continuously variable damper F = -c (xs' - xu'), c in [c_min, c_max] "
            "lagging its command; any controller runs clipped on it",
            ("dc",),
            _decl(
                Param("c_min", "N s/m", 300.0, lo=0.0, doc="variable damper's least damping"),
                Param(
                    "c_max",
                    "N s/m",
                    4000.0,
                    lo=0.0,
                    lo_open=True,
                    doc="variable damper's most damping (>= c_min)",
                ),
                Param(
                    "tau_c",
                    "s",
                    0.015,
                    lo=0.0,
                    lo_open=True,
                    doc="variable damper's time constant: c lags its command by 1/(1 + s tau_c)",
                ),
                Param(
                    "v_dead",
                    "m/s",
                    1e-4,
                    lo=0.0,
                    doc="variable damper's travel-rate deadband: below it the command is c_min",
                ),
            ),
            semi_active=True,
        ),
        ActuatorKind(
            "mr-damper",
            eq.ACT_MR,
            "magnetorheological damper (Spencer et al. 1997 Bouc-Wen), clipped-optimal voltage",
            ("y", "z", "volt"),
            MR_DAMPER_PARAMS,
            semi_active=True,
        ),
    )
}
# the MR damper's parameters are the tail of equations.hardware_loop_rhs's hw tuple
assert list(ACTUATORS)[-1] == "mr-damper" and len(MR_DAMPER_PARAMS) == eq.MR_N_PARAMS

#: The semi-active actuators: dampers that can only dissipate, on which any controller runs
#: clipped (``compare --semi-active``, :func:`~suspension_ctrl.studies.compare.semi_active_rows`).
SEMI_ACTIVE = tuple(name for name, kind in ACTUATORS.items() if kind.semi_active)

#: Sampled-data control's parameters.
SAMPLING_PARAMS: dict[str, Param] = _decl(
    Param("ts", "s", 1e-3, lo=0.0, lo_open=True, doc="controller's sample time"),
)

#: Signals a sensor can read, with their units (the order is the kernel's channel order).
SENSOR_SIGNALS: dict[str, str] = {
    "x1": "m",
    "x2": "m/s",
    "x3": "m",
    "x4": "m/s",
    "body_acc": "m/s^2",
    "wheel_acc": "m/s^2",
    "susp_travel": "m",  # a travel sensor (LVDT) across the suspension: x1 - x3
}

#: Estimators of the states a controller uses, by name -> kernel code.
ESTIMATORS: dict[str, int] = {"states": 0, "accelerometer": 1, "accelerometer+travel": 2}

#: The signals each estimator gives a law without drift (:attr:`Sensors.signals`; the
#: names of ``surfaces.SURFACE_SIGNALS``, ``travel_rate = x2 - x4``): the accelerometers'
#: double integrals ``x1_hat, x3_hat`` wander with their noise (the high-pass bounds only
#: what it passes), their single integrals ``x2_hat, x4_hat`` do not.
ESTIMATOR_SIGNALS: dict[str, tuple[str, ...]] = {
    "states": ("x1", "x2", "x3", "x4", "susp_travel", "travel_rate"),
    "accelerometer": ("x2", "x4", "travel_rate"),
    "accelerometer+travel": ("x2", "x4", "susp_travel", "travel_rate"),
}

#: Sensor parameters: white-noise standard deviation and bias of every signal, and the
#: accelerometer estimator's high-pass corner.
SENSOR_PARAMS: dict[str, Param] = _decl(
    *[
        Param(
            f"noise_{s}",
            u,
            0.0,
            lo=0.0,
            doc=f"standard deviation of the {s} sensor's white noise (per sample)",
        )
        for s, u in SENSOR_SIGNALS.items()
    ],
    *[Param(f"bias_{s}", u, 0.0, doc=f"{s} sensor's bias") for s, u in SENSOR_SIGNALS.items()],
    Param(
        "w_hp",
        "rad/s",
        2 * math.pi * 0.1,
        lo=0.0,
        lo_open=True,
        doc="accelerometer estimator's high-pass corner",
    ),
)

#: The digital controller's state (both engines): held demand, two estimator filters,
#: observer state, LTI controller states.
DIGITAL_STATES = [
    "u_hold",
    "p_body",
    "v_body",
    "p_wheel",
    "v_wheel",
    "dhat",
    *[f"xc{j}" for j in range(LTI_MAX_STATES)],
]


def _actuator_columns() -> list[str]:
    out: list[str] = []
    for a in ACTUATORS.values():
        out += [k for k in a.params if k not in out]
    return out


#: Design-table columns of the hardware, generated from the declarations above.
HW_COLUMNS: list[str] = [
    "act_kind",
    *_actuator_columns(),
    "ts",
    "delay",
    "est",
    *SENSOR_PARAMS,
    "seed",
]


def check_relief(
    p_relief: float | np.ndarray,
    p_s: float | np.ndarray,
    owner: str,
    rows: np.ndarray | None = None,
) -> None:
    """Refuse a relief setting above the supply pressure (one rule for objects and tables).

    Parameters
    ----------
    p_relief, p_s : float or numpy.ndarray
        Relief setting and supply pressure, Pa.
    owner : str
        What holds them, for the message (``"actuator hydraulic"``, ``"design table"``).
    rows : numpy.ndarray, optional
        The table's row numbers of the entries, named in the message.

    Raises
    ------
    ParameterError
        Where ``p_relief > p_s``: the four-way valve's model holds for ``|P_L| <= P_s``.

    Examples
    --------
    >>> check_relief(8e6, 1e7, "actuator hydraulic")   # below the supply: accepted
    """
    pr, ps = np.atleast_1d(np.asarray(p_relief, float)), np.atleast_1d(np.asarray(p_s, float))
    bad = pr > ps
    if bad.any():
        i = int(np.argmax(bad))
        where = "" if rows is None else f" (row {int(rows[i])})"
        raise ParameterError(
            f"{owner} p_relief must be <= p_s{where}; received p_relief = "
            f"{pr[i]:g} Pa > p_s = {ps[i]:g} Pa. The valve model holds for "
            "|P_L| <= P_s: lower p_relief (a sweep over p_s needs a p_relief "
            "column too), or leave it out of hydraulic(...) to set the relief "
            "valves at P_s."
        )


_U_MAX = SMC_PARAMS["u_max"]


@dataclass(frozen=True)
class Actuator:
    """An actuator with its parameter values (validated by its declaration).

    Build with :func:`ideal`, :func:`first_order`, :func:`hydraulic` or
    :func:`parse_actuator`.

    Examples
    --------
    >>> a = first_order(30.0)
    >>> a.kind, a.values["w"], a.label
    ('first-order', 30.0, 'first order 30 rad/s')
    """

    kind: str = "ideal"
    values: dict[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.kind not in ACTUATORS:
            raise ParameterError(
                f"unknown actuator {self.kind!r}; expected one of {list(ACTUATORS)}."
            )
        decl = ACTUATORS[self.kind].params
        vals = {k: p.default for k, p in decl.items()}
        given = check_values(self.values, decl, f"actuator {self.kind}")
        vals.update(given)
        if self.kind == "hydraulic":
            if "p_relief" not in given:
                # the relief valves default to the supply pressure the user chose
                vals["p_relief"] = vals["p_s"]
            check_relief(vals["p_relief"], vals["p_s"], f"actuator {self.kind}")
        if self.kind == "variable-damper":
            check_damping_range(vals["c_min"], vals["c_max"], f"actuator {self.kind}")
        if self.kind == "mr-damper":
            check_mr_damper(vals)
        object.__setattr__(self, "values", vals)

    @property
    def code(self) -> int:
        """The batch engine's code of this actuator kind."""
        return ACTUATORS[self.kind].code

    @property
    def label(self) -> str:
        """Short text for legends."""
        if self.kind == "first-order":
            return f"first order {self.values['w']:g} rad/s"
        if self.kind == "hydraulic":
            return f"hydraulic, tau {1e3 * self.values['tau']:.3g} ms"
        if self.kind == "variable-damper":
            v = self.values
            return f"variable damper {v['c_min']:g}-{v['c_max']:g} N s/m, {1e3 * v['tau_c']:.3g} ms"
        if self.kind == "mr-damper":
            scale = self.values["mr_c0a"] / MR_DAMPER_PARAMS["mr_c0a"].default
            volt = f"{self.values['mr_v_max']:g} V"
            law = f"constant {volt}" if self.values["mr_mode"] else f"clipped-optimal {volt}"
            return f"MR damper ({law}" + (f", x{scale:.3g}" if scale != 1.0 else "") + ")"
        return "ideal actuator"

    def __hash__(self) -> int:
        return hash((self.kind, tuple(sorted(self.values.items()))))


def ideal() -> Actuator:
    """The ideal actuator: the demanded force, at once (today's default).

    Examples
    --------
    >>> ideal().code
    0
    """
    return Actuator("ideal")


def first_order(
    w: float = 60.0, *, f_max: float = math.inf, rate_max: float = math.inf
) -> Actuator:
    """A force lag ``1/(1 + s/w)`` with force and force-rate limits.

    Parameters
    ----------
    w : float
        Bandwidth, rad/s (60 in the MathWorks active-suspension example).
    f_max : float
        Force limit, N (the demand is clipped to it; ``inf`` for none).
    rate_max : float
        Force-rate limit, N/s (``inf`` for none).

    Examples
    --------
    >>> first_order(100.0, rate_max=2e5).values["rate_max"]
    200000.0
    """
    return Actuator("first-order", {"w": w, "f_max": f_max, "rate_max": rate_max})


def hydraulic(**values: float) -> Actuator:
    """The electro-hydraulic actuator of Alleyne & Hedrick (1995) in a force loop.

    States: load pressure ``p_load`` (Pa), spool position ``x_v`` (m), force-loop integrator
    ``xi`` (N s). ``F = A P_L``; see :func:`~suspension_ctrl.equations.hydraulic_rates` and
    :func:`~suspension_ctrl.equations.force_loop`.

    **Force limit.** Cross-port relief valves hold ``|P_L| <= P_relief <= P_s`` (modelled
    as ideal valves, without pressure override). Merritt, *Hydraulic Control Systems*,
    Wiley 1967: a four-way valve's load pressure lies within ``+-P_s`` (at ``P_L = P_s``
    it passes no flow), and relief valves across the actuator's lines limit the pressure
    peaks an external stroke drives, which Alleyne & Hedrick's model, with no relief,
    lets grow past ``P_s``. The loop's ``u_max`` sets them to
    ``min(P_relief, u_max / A)``, so the applied force obeys
    ``|F| <= min(u_max, A P_relief) <= A P_s``. With the defaults ``A P_s`` =
    ``A P_relief`` = 3.35e-4 m^2 x 10342500 Pa = 3465 N: ``u_max`` binds below it (e.g.
    the 3 kN of ``suspension-ctrl hardware`` and ``tune``), the relief setting above it
    (``u_max = inf``: 3465 N), and a demand the force loop cannot meet is then clipped by
    the valves, not followed.

    Parameters
    ----------
    **values : float
        Any of ``area`` (m^2), ``alpha_h`` (N/m^5), ``beta_h`` (1/s), ``gamma_h``
        (N/(m^(5/2) kg^(1/2))), ``p_s`` (Pa), ``p_relief`` (Pa, ``<= p_s``; default: at
        ``p_s``), ``tau`` (s), ``k_v`` (m/V), ``v_max`` (V) and
        the force loop's ``k_p`` (V/N), ``k_i`` (V/(N s)), ``k_aw`` (1/s). Defaults: the
        preset of the papers, ``tau = 3 ms``, ``k_v = 1e-3 m/V`` (5 mm of spool at
        ``v_max = 5 V``: enough flow for 1.6 m/s of stroke, the two bumps need 1 m/s),
        ``k_p = 6e-5 V/N`` (force-loop crossover
        ``A gamma sqrt(P_s) K_v k_p`` = 100 rad/s, a third of ``1/tau``), ``k_i = 0`` and
        ``k_vel`` = 3.04 V/(m/s), the travel-rate feedforward that cancels the cylinder's
        natural velocity feedback (see :func:`~suspension_ctrl.equations.force_loop`).

    Raises
    ------
    ParameterError
        ``p_relief > p_s``, or a value outside its declaration.

    Examples
    --------
    >>> hydraulic(tau=0.003).values["tau"]
    0.003
    >>> a = hydraulic(p_relief=8e6)          # valves at 8 MPa: at most 2680 N
    >>> round(a.values["area"] * a.values["p_relief"])
    2680
    """
    return Actuator("hydraulic", dict(values))


def variable_damper(
    c_min: float = 300.0, c_max: float = 4000.0, *, tau_c: float = 0.015, v_dead: float = 1e-4
) -> Actuator:
    """An ideal continuously variable (semi-active) damper: ``F = -c(t) (xs' - xu')``.

    State ``dc = c - c_min`` (N s/m). The damping ``c`` lags its command by
    ``1/(1 + s tau_c)`` and stays in ``[c_min, c_max]``; the command is the **clipped**
    form of whatever force ``u_d`` the controller demands
    (:func:`~suspension_ctrl.equations.clipped_damping`): where ``u_d (xs' - xu') < 0``
    (the demand is dissipative) ``c = -u_d / (xs' - xu')`` clipped to ``[c_min, c_max]``,
    otherwise ``c_min``: the force nearest the demand the damper can give. So any
    controller of the registry runs semi-active on it (clipped skyhook, clipped LQR,
    clipped SMC + DOB: Karnopp, Crosby & Harwood, *J. Eng. Ind.* 96(2), 1974; Savaresi et
    al., *Semi-Active Suspension Control Design for Vehicles*, 2010). Sign: ``u`` pushes
    the body up and the wheel down (:func:`~suspension_ctrl.equations.plant_rhs`), so
    ``F (xs' - xu') = -c (x2 - x4)^2 <= 0``: the damper only dissipates. The loop's
    ``u_max`` bounds ``|F|`` too (a blow-off valve; the clip keeps the sign, so the force
    stays dissipative). The SMC + DOB observer sees the force applied, ``F``, as with the
    other actuators.

    The damper takes the place of the car's passive damper ``cs``: the controller's
    demand ``u_d`` is, as on every actuator, the force on top of the passive damper's, so
    the damper's own demand is ``u_d - cs v`` and the force the loop adds to the plant
    (which keeps its ``cs v`` term) is ``u = F + cs v``
    (:func:`~suspension_ctrl.equations.damper_force`). ``passive`` on it is the passive
    car (``c`` settles at ``cs`` within the range) and a controller's semi-active row
    differs from its active row only in the device.

    Parameters
    ----------
    c_min, c_max : float
        Damping range, N s/m (``0 <= c_min <= c_max``, ``c_max > 0``). Defaults 300 and
        4000, reasoned by scaling from the paper's car (not from a data sheet): body-mode
        damping ratios ``c/(2 sqrt(k1s ms))`` of 0.07-0.91 for ``k1s = 16812`` N/m, ``ms
        = 290`` kg, bracketing its passive ``cs = 1000`` N s/m (0.23): from well below the
        passive setting to near-critical, the order of a passenger car's continuously
        variable damper (some 300-4000 N s/m).
    tau_c : float
        Time constant of the damping's response to its command, s (default 15 ms, the
        10-20 ms order of a solenoid-valve CVD; an assumption, stated).
    v_dead : float
        Travel-rate deadband, m/s (default 0.1 mm/s): below it the command is ``c_min``,
        where ``-u_d/v`` is ill-conditioned (rounding at rest would set it at random,
        :func:`~suspension_ctrl.equations.clipped_damping`); the forces it leaves out are
        below ``(c_max - c_min) v_dead`` = 0.37 N with the defaults.

    Raises
    ------
    ParameterError
        ``c_min > c_max``, or a value outside its declaration.

    Examples
    --------
    >>> a = variable_damper(300.0, 4000.0, tau_c=0.01)
    >>> a.kind, a.values["c_max"], a.label
    ('variable-damper', 4000.0, 'variable damper 300-4000 N s/m, 10 ms')
    """
    return Actuator(
        "variable-damper", {"c_min": c_min, "c_max": c_max, "tau_c": tau_c, "v_dead": v_dead}
    )


def check_damping_range(
    c_min: float | np.ndarray,
    c_max: float | np.ndarray,
    owner: str,
    rows: np.ndarray | None = None,
) -> None:
    """Refuse a variable damper whose least damping exceeds its most (objects and tables).

    Parameters
    ----------
    c_min, c_max : float or numpy.ndarray
        Least and most damping, N s/m.
    owner : str
        What holds them, for the message.
    rows : numpy.ndarray, optional
        The table's row numbers of the entries, named in the message.

    Raises
    ------
    ParameterError
        Where ``c_min > c_max``.

    Examples
    --------
    >>> check_damping_range(300.0, 4000.0, "actuator variable-damper")   # accepted
    """
    lo, hi = np.atleast_1d(np.asarray(c_min, float)), np.atleast_1d(np.asarray(c_max, float))
    bad = lo > hi
    if bad.any():
        i = int(np.argmax(bad))
        where = "" if rows is None else f" (row {int(rows[i])})"
        raise ParameterError(
            f"{owner} c_min must be <= c_max{where}; received c_min = {lo[i]:g} N s/m > "
            f"c_max = {hi[i]:g} N s/m. Swap them, or raise c_max (the "
            "defaults: c_min = 300, c_max = 4000)."
        )


#: The force coefficients :func:`mr_damper`'s ``scale`` multiplies (the force scales with
#: them exactly: ``y'`` is a ratio of them, ``z`` does not see them).
MR_FORCE_COEFFICIENTS = (
    "mr_c0a",
    "mr_c0b",
    "mr_k0",
    "mr_c1a",
    "mr_c1b",
    "mr_k1",
    "mr_alpha_a",
    "mr_alpha_b",
)


def check_mr_damper(values: Mapping[str, float]) -> None:
    """Refuse MR damper values the Bouc-Wen model cannot run.

    Parameters
    ----------
    values : mapping of str to float
        The damper's values (:data:`MR_DAMPER_PARAMS`' names, all of them).

    Raises
    ------
    ParameterError
        ``mr_gamma + mr_beta <= 0`` (the hysteretic variable ``z`` has no plateau and grows
        without bound), or ``mr_mode`` not 0 or 1.

    Examples
    --------
    >>> check_mr_damper(mr_damper().values)   # the source's damper: accepted
    """
    g, b = values["mr_gamma"], values["mr_beta"]
    if g + b <= 0.0:
        raise ParameterError(
            f"actuator mr-damper needs mr_gamma + mr_beta > 0; received mr_gamma = {g:g}, "
            f"mr_beta = {b:g} (m^-n). The hysteretic variable z then has no yield plateau "
            "(A/(gamma + beta))^(1/n) and grows without bound: raise them (the source's "
            "damper: 3.63e6 each)."
        )
    if values["mr_mode"] not in (0.0, 1.0):
        raise ParameterError(
            f"actuator mr-damper mr_mode must be 0 (clipped-optimal) or 1 (constant "
            f"voltage); received {values['mr_mode']!r}."
        )


def mr_damper(*, scale: float = 1.0, **values: float) -> Actuator:
    """The magnetorheological damper of Spencer, Dyke, Sain & Carlson (1997).

    The modified Bouc-Wen model (J. Eng. Mech. 123(3):230-238) of their prototype damper
    (:data:`MR_DAMPER_PARAMS`, their Table 1 in SI), with states ``y`` (m), ``z`` (m) and
    the filtered voltage ``volt`` (V, ``volt' = -eta (volt - v)``); see
    :func:`~suspension_ctrl.equations.mr_damper_step`. The command ``v`` is the
    clipped-optimal law of Dyke, Spencer, Sain & Carlson (1996, Smart Mater. Struct.
    5:565-575), ``v = V_max H((f_c - f) f)`` with ``f_c`` the controller's demanded force
    and ``f`` the damper's: any controller drives it (``mr_mode = 0``), or a constant
    ``mr_v_max`` (``mr_mode = 1``; ``mr_v_max = 0``: "passive off"). The damper acts
    beside the plant's passive damper ``cs`` (give the plant a small ``cs`` to let it
    replace it). Its force is what the damper gives: the loop's ``u_max`` bounds the
    demand, not the force (a passive device cannot be limited).

    Parameters
    ----------
    scale : float
        Multiplies every force coefficient (:data:`MR_FORCE_COEFFICIENTS`), so the force
        at every displacement, velocity and voltage by exactly ``scale`` (> 0): a damper
        of another size with the source's shape. 1 (default): the source's damper, whose
        force at 2.25 V and 0.24 m/s is about 1.5 kN.
    **values : float
        Any of :data:`MR_DAMPER_PARAMS` (SI units), applied before the scale.

    Raises
    ------
    ParameterError
        ``scale <= 0``, a value outside its declaration, or :func:`check_mr_damper`.

    Examples
    --------
    >>> a = mr_damper()
    >>> a.values["mr_c0a"], a.values["mr_eta"], a.label
    (2100.0, 190.0, 'MR damper (clipped-optimal 2.25 V)')
    >>> mr_damper(scale=2.0, mr_mode=1).label
    'MR damper (constant 2.25 V, x2)'
    """
    scale = _MR_SCALE.check(scale, "mr_damper ")
    decl = ACTUATORS["mr-damper"].params
    vals = {k: p.default for k, p in decl.items()}
    vals.update(check_values(values, decl, "actuator mr-damper"))
    for k in MR_FORCE_COEFFICIENTS:
        vals[k] *= scale
    return Actuator("mr-damper", vals)


_MR_SCALE = Param("scale", "1", 1.0, lo=0.0, lo_open=True, doc="MR damper's force scale")


def parse_actuator(text: str) -> Actuator:
    """An actuator from CLI text: ``ideal``, ``first-order:w=60``, ``hydraulic:tau=0.0333``.

    Examples
    --------
    >>> parse_actuator("first-order:w=30,rate_max=1e5").values["w"]
    30.0
    """
    if not isinstance(text, str):
        raise ParameterTypeError(
            f"an actuator spec must be text like 'first-order:w=60'; "
            f"received {type(text).__name__}."
        )
    name, _, rest = text.partition(":")
    name = name.strip()
    if name not in ACTUATORS:
        raise ParameterError(
            f"unknown actuator {name!r}; expected one of {list(ACTUATORS)} "
            "(e.g. 'first-order:w=60' or 'hydraulic:tau=0.003')."
        )
    values: dict[str, float] = {}
    for item in filter(None, (s.strip() for s in rest.split(","))):
        key, eqs, val = item.partition("=")
        if not eqs:
            raise ParameterError(
                f"actuator option {item!r} must be key=value; keys of "
                f"{name}: {list(ACTUATORS[name].params)}."
            )
        try:
            values[key.strip()] = float(val)
        except ValueError:
            raise ParameterError(
                f"actuator option {key.strip()}={val!r} is not a number; e.g. {key.strip()}=0.003."
            ) from None
    return Actuator(name, values)


@dataclass(frozen=True)
class Sampling:
    """Sampled-data control: sample time, zero-order hold, optional computation delay.

    Parameters
    ----------
    ts : float
        Sample time, s (a whole multiple of the batch engine's RK4 step).
    delay : bool
        One sample of computation delay: the demand computed at ``t_k`` is applied from
        ``t_{k+1}``.

    Examples
    --------
    >>> Sampling(0.02).rate
    50.0
    """

    ts: float = 1e-3
    delay: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "ts", SAMPLING_PARAMS["ts"].check(self.ts, "Sampling "))
        if not isinstance(self.delay, (bool, np.bool_)):
            raise ParameterTypeError(
                f"Sampling delay must be True or False; received {self.delay!r}."
            )

    @property
    def rate(self) -> float:
        """Sample rate, Hz."""
        return 1.0 / self.ts


@dataclass(frozen=True)
class Sensors:
    """The signals a digital controller reads: noise, bias and the state estimator.

    Parameters
    ----------
    estimator : {"states", "accelerometer", "accelerometer+travel"}
        ``"states"``: the controller reads ``x1..x4`` (each with its noise and bias), an
        idealised state sensor. ``"accelerometer"``: body and wheel accelerometers,
        double-integrated through the high-pass of corner ``w_hp``; the estimates replace
        ``x1..x4``. ``"accelerometer+travel"``: as ``"accelerometer"``, with a travel
        sensor (LVDT) reading ``susp_travel = x1 - x3`` (with its noise and bias): the
        wheel's height estimate is then ``x3_hat = x1_hat - susp_travel``, so a law's
        ``x1 - x3`` is the measured travel, whatever ``x1_hat`` does.
    noise : mapping, optional
        Signal -> white-noise standard deviation per sample, in the signal's unit
        (:data:`SENSOR_SIGNALS`).
    bias : mapping, optional
        Signal -> bias, in the signal's unit.
    w_hp : float
        High-pass corner, rad/s (default 0.1 Hz).
    seed : int
        Noise stream (>= 0); the same seed gives the same noise in both engines.
    allow_drift : bool
        Let a sliding surface read signals the estimator only integrates (``x1``, ``x3``
        from the accelerometers), which drift; off, such a surface is refused
        (:meth:`check_surface`).

    Examples
    --------
    >>> s = Sensors("accelerometer", noise={"body_acc": 0.05})
    >>> s.values()["noise_body_acc"]
    0.05
    >>> Sensors("accelerometer+travel", noise={"susp_travel": 5e-4}).signals
    ('x2', 'x4', 'susp_travel', 'travel_rate')
    """

    estimator: str = "states"
    noise: Mapping[str, float] = field(default_factory=dict)
    bias: Mapping[str, float] = field(default_factory=dict)
    w_hp: float = SENSOR_PARAMS["w_hp"].default
    seed: int = 0
    allow_drift: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.allow_drift, (bool, np.bool_)):
            raise ParameterTypeError(
                f"Sensors allow_drift must be True or False; received {self.allow_drift!r}."
            )
        if self.estimator not in ESTIMATORS:
            raise ParameterError(
                f"unknown estimator {self.estimator!r}; expected one of {list(ESTIMATORS)}."
            )
        for what, m in (("noise", self.noise), ("bias", self.bias)):
            if not isinstance(m, Mapping):
                raise ParameterTypeError(
                    f"Sensors {what} must be a dict signal -> value; received {m!r}."
                )
            bad = sorted(set(m) - set(SENSOR_SIGNALS))
            if bad:
                raise ParameterError(
                    f"unknown sensor signal(s) {bad} in {what}; expected "
                    f"some of {list(SENSOR_SIGNALS)}."
                )
        if (
            isinstance(self.seed, bool)
            or not isinstance(self.seed, (int, np.integer))
            or self.seed < 0
        ):
            raise ParameterError(
                f"Sensors seed must be a whole number >= 0; received {self.seed!r}."
            )
        object.__setattr__(self, "noise", dict(self.noise))
        object.__setattr__(self, "bias", dict(self.bias))
        self.values()  # validate

    def values(self) -> dict[str, float]:
        """The sensor parameters by declared name (validated)."""
        v = {f"noise_{k}": x for k, x in self.noise.items()}
        v.update({f"bias_{k}": x for k, x in self.bias.items()})
        v["w_hp"] = self.w_hp
        out = {k: p.default for k, p in SENSOR_PARAMS.items()}
        out.update(check_values(v, SENSOR_PARAMS, "Sensors"))
        return out

    @property
    def signals(self) -> tuple[str, ...]:
        """The signals a law gets from these sensors without drift
        (:data:`ESTIMATOR_SIGNALS`): a surface needing others cannot run on them."""
        return ESTIMATOR_SIGNALS[self.estimator]

    @property
    def perfect(self) -> bool:
        """True when the controller reads the true states (no noise, bias or estimator)."""
        return (
            self.estimator == "states"
            and not any(self.noise.values())
            and not any(self.bias.values())
        )

    def __hash__(self) -> int:
        return hash(
            (
                self.estimator,
                tuple(sorted(self.noise.items())),
                tuple(sorted(self.bias.items())),
                self.w_hp,
                self.seed,
                self.allow_drift,
            )
        )

    def check_surface(self, surface: Any, who: str = "the sliding surface") -> None:
        """Refuse a surface that needs a signal these sensors cannot give without drift.

        The paper's ``sigma = s(x1) + x2`` needs the absolute body height ``x1``; the
        accelerometer estimators only integrate it twice from the body accelerometer, so
        it drifts with the sensor's bias and noise (issue 21). A surface on the measured
        travel (``TravelSurface`` with the ``"accelerometer+travel"`` estimator) does
        not. ``allow_drift=True`` runs it anyway (the drift regression case).

        Parameters
        ----------
        surface : Surface
            Anything with ``.signals`` (the names of ``surfaces.SURFACE_SIGNALS``).
        who : str
            How the surface is named in the message.

        Raises
        ------
        ParameterError
            Naming the missing signals, what the estimator gives and the fix.

        Examples
        --------
        >>> from suspension_ctrl.surfaces import LinearSurface, TravelSurface
        >>> Sensors("accelerometer+travel").check_surface(TravelSurface(8.0))
        >>> Sensors("accelerometer").check_surface(LinearSurface(5.0))  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        suspension_ctrl._validation.ParameterError: the sliding surface needs ['x1'], ...
        >>> Sensors("accelerometer", allow_drift=True).check_surface(LinearSurface(5.0))
        """
        if self.allow_drift:
            return
        missing = [k for k in surface.signals if k not in self.signals]
        if missing:
            # the families the travel sensor serves without drift, from the one map (the
            # state family's signals depend on its weights: not named here)
            from .surfaces import SURFACE_FAMILIES, StateSurface

            est = "accelerometer+travel"
            fams = [
                f
                for f, cls in SURFACE_FAMILIES.items()
                if cls is not StateSurface
                and all(k in ESTIMATOR_SIGNALS[est] for k in cls().signals)
            ]
            # keyword forms (family=..., Sensors(..., allow_drift=True)): the CLI
            # translates them into its flags (cli._as_flags)
            raise ParameterError(
                f"{who} needs {missing}, which the {self.estimator!r} estimator gives only "
                f"by integrating accelerometers (it drifts with their bias and noise); it "
                f"gives {list(self.signals)} without drift. Use a surface on the measured "
                f"travel, family={fams[0]!r} (or {', '.join(map(repr, fams[1:]))}), with "
                f"Sensors(estimator={est!r}, ...), or run it anyway with "
                "Sensors(..., allow_drift=True)."
            )


@dataclass(frozen=True)
class Hardware:
    """Actuator, sampling and sensors of a loop (defaults: ideal, continuous, perfect).

    The loop's force limit ``u_max`` (a controller's parameter) bounds the force the
    actuator applies, whichever it is: ``ideal`` applies the clipped demand, ``first-order``
    lags it (so ``|F| <= min(u_max, f_max)``), ``hydraulic`` has its relief valves set to
    ``min(P_relief, u_max / A)`` (so ``|F| <= min(u_max, A P_relief)``; defaults:
    ``A P_relief = A P_s`` = 3465 N, see :func:`hydraulic`).

    Examples
    --------
    >>> hw = Hardware(first_order(60.0), Sampling(0.001))
    >>> row = hw.columns()
    >>> row["act_kind"], row["w"], row["ts"]
    (1.0, 60.0, 0.001)
    """

    actuator: Actuator = field(default_factory=ideal)
    sampling: Sampling | None = None
    sensors: Sensors = field(default_factory=Sensors)

    def __post_init__(self) -> None:
        if not isinstance(self.actuator, Actuator):
            raise ParameterTypeError(
                f"actuator must be an Actuator (ideal(), first_order(w), "
                f"hydraulic()); received {self.actuator!r}."
            )
        if self.sampling is not None and not isinstance(self.sampling, Sampling):
            raise ParameterTypeError(
                f"sampling must be a Sampling(ts) or None; received {self.sampling!r}."
            )
        if not isinstance(self.sensors, Sensors):
            raise ParameterTypeError(f"sensors must be a Sensors(...); received {self.sensors!r}.")
        if self.sampling is None and not self.sensors.perfect:
            raise ParameterError(
                "sensor noise, bias and the accelerometer estimator are read "
                "by a digital controller; give a sample time too, e.g. "
                "Hardware(..., sampling=Sampling(0.001)) or --sample-time "
                "0.001."
            )

    @property
    def is_ideal(self) -> bool:
        """Ideal actuator, continuous control, perfect sensors: today's loop."""
        return self.actuator.kind == "ideal" and self.sampling is None

    def columns(self) -> dict[str, float]:
        """This hardware as the design table's :data:`HW_COLUMNS` (floats)."""
        row = dict.fromkeys(HW_COLUMNS, 0.0)
        for a in ACTUATORS.values():
            row.update({k: p.default for k, p in a.params.items()})
        row.update(self.actuator.values)
        row["act_kind"] = float(self.actuator.code)
        row["ts"] = 0.0 if self.sampling is None else self.sampling.ts
        row["delay"] = float(bool(self.sampling is not None and self.sampling.delay))
        row["est"] = float(ESTIMATORS[self.sensors.estimator])
        row.update(self.sensors.values())
        row["seed"] = float(self.sensors.seed)
        return {k: float(v) for k, v in row.items()}

    @property
    def label(self) -> str:
        """Short text for legends and tables."""
        parts = [self.actuator.label]
        if self.sampling is not None:
            parts.append(f"{self.sampling.rate:g} Hz" + (" + delay" if self.sampling.delay else ""))
        if not self.sensors.perfect:
            parts.append(f"{self.sensors.estimator} sensors")
        return ", ".join(parts)


def estimator_matrices(w: float, ts: float) -> np.ndarray:
    """``(f11, f12, f21, f22, g1, g2)``: ZOH discretisation of the accelerometer estimator.

    Of ``p' = v, v' = a - 2 zeta w v - w^2 p`` with ``zeta = 1/sqrt 2``, at sample time ``ts``.

    Examples
    --------
    >>> m = estimator_matrices(1.0, 1e-3)
    >>> bool(abs(m[0] - 1.0) < 1e-6 and abs(m[5] - 1e-3) < 1e-5)
    True
    """
    A = np.array([[0.0, 1.0], [-w * w, -math.sqrt(2.0) * w]])
    M = np.zeros((3, 3))
    M[:2, :2] = A * ts
    M[1, 2] = ts
    E = expm(M)
    return np.array([E[0, 0], E[0, 1], E[1, 0], E[1, 1], E[0, 2], E[1, 2]])


def fastest_rate(row: Mapping[str, float], ms: float, mu: float) -> float:
    """The fastest actuator mode's rate, 1/s, that sets the RK4 step.

    Hydraulic: the largest of the oil column's stiffness ``alpha A^2`` against the two
    masses ``sqrt(alpha A^2 (1/ms + 1/mu))``, the spool ``1/tau`` and the force loop's
    ``A gamma sqrt(P_s) K_v k_p``; first order: ``w``; ideal: 0.

    Parameters
    ----------
    row : mapping of str to float
        One design's hardware columns (:meth:`Hardware.columns`).
    ms, mu : float
        Sprung and unsprung masses, kg.

    Examples
    --------
    >>> r = Hardware(hydraulic()).columns()
    >>> round(fastest_rate(r, 290.0, 59.0))   # the 3 ms spool
    333
    """
    kind = int(row["act_kind"])
    if kind == ACTUATORS["first-order"].code:
        return float(row["w"])
    if kind == ACTUATORS["hydraulic"].code:
        A, al, tau = row["area"], row["alpha_h"], row["tau"]
        stiff = math.sqrt(al * A * A * (1.0 / ms + 1.0 / mu))
        loop = A * row["gamma_h"] * math.sqrt(row["p_s"]) * row["k_v"] * row["k_p"]
        return float(max(stiff, 1.0 / tau, loop))
    if kind == ACTUATORS["variable-damper"].code:
        # the damping's lag, and the fastest mode of the damping at c_max between the
        # two masses
        return float(max(1.0 / row["tau_c"], row["c_max"] * (1.0 / ms + 1.0 / mu)))
    if kind == ACTUATORS["mr-damper"].code:
        return mr_fastest_rate(row)
    return 0.0


#: The damper's relative velocity, m/s, at which :func:`mr_fastest_rate` rates the
#: Bouc-Wen variable (a car's suspension passes 1 m/s only on harsh bumps).
MR_RATE_VELOCITY = 1.0
#: The Bouc-Wen plateau's weight in :func:`mr_fastest_rate`: a decaying mode (``z`` is
#: pulled back onto its plateau), which fixed-step RK4 follows at ten times the step the
#: oscillatory modes need (the batch engine's step is ``0.03 / rate``, so ``h lambda <= 0.3``
#: here). Measured on the source's test (2.5 Hz, 1.5 cm, 2.25 V, lambda = 2.2e4 1/s)
#: against Radau at rtol 1e-10: the force is off by 1.6e-6 of its peak at ``h lambda =
#: 0.44``, 1.1e-7 at 0.22.
MR_PLATEAU_WEIGHT = 0.1


def mr_fastest_rate(row: Mapping[str, float]) -> float:
    """The MR damper's fastest mode, 1/s, at :data:`MR_RATE_VELOCITY`.

    The largest of the voltage filter's ``eta``, the internal ``y``'s
    ``A alpha / (c0 + c1)`` (``z`` pulled back through ``y'``) and the Bouc-Wen
    plateau's ``n (gamma + beta) z_s^(n-1) |v|`` with ``z_s = (A/(gamma + beta))^(1/n)``
    (linearised about the plateau, at ``|v| =`` :data:`MR_RATE_VELOCITY`, weighted by
    :data:`MR_PLATEAU_WEIGHT`), at the larger voltage ``mr_v_max``. The source's damper:
    190, 1.6e3 and 9.3e4 1/s (x 0.1: 9.3e3); the plateau is stiff (the damper yields
    within ``z_s / A`` = 21 um of travel).

    Parameters
    ----------
    row : mapping of str to float
        One design's hardware columns (:meth:`Hardware.columns`).

    Examples
    --------
    >>> round(mr_fastest_rate(Hardware(mr_damper()).columns()), -2)
    9300.0
    """
    v = row["mr_v_max"]
    c0 = row["mr_c0a"] + row["mr_c0b"] * v
    c1 = row["mr_c1a"] + row["mr_c1b"] * v
    alpha = row["mr_alpha_a"] + row["mr_alpha_b"] * v
    g, n, a = row["mr_gamma"] + row["mr_beta"], row["mr_n"], row["mr_A"]
    zs = (a / g) ** (1.0 / n)
    plateau = n * g * zs ** (n - 1.0) * MR_RATE_VELOCITY
    return float(max(row["mr_eta"], a * alpha / (c0 + c1), MR_PLATEAU_WEIGHT * plateau))


# --- python-control blocks ---------------------------------------------------------------


def _ideal_output(t: float, x: Any, u: Any, params: dict[str, Any]) -> np.ndarray:
    return np.array([u[0]])


def _first_order_output(t: float, x: Any, u: Any, params: dict[str, Any]) -> np.ndarray:
    return np.array([x[0]])


def _first_order_update(t: float, x: Any, u: Any, params: dict[str, Any]) -> np.ndarray:
    return np.array(
        [eq.first_order_rate(x[0], u[0], params["w"], params["f_max"], params["rate_max"])]
    )


def _relief(params: dict[str, Any]) -> float:
    return eq.relief_pressure(params["p_relief"], params["u_max"], params["area"])


def _hydraulic_update(t: float, x: Any, u: Any, params: dict[str, Any]) -> np.ndarray:
    dp, dxv = eq.hydraulic_rates(
        x[0],
        x[1],
        u[0],
        u[1],
        u[2],
        params["area"],
        params["alpha_h"],
        params["beta_h"],
        params["gamma_h"],
        params["p_s"],
        params["tau"],
        params["k_v"],
        params["v_max"],
        _relief(params),
    )
    return np.array([dp, dxv])


def _hydraulic_output(t: float, x: Any, u: Any, params: dict[str, Any]) -> np.ndarray:
    return np.array([eq.actuator_force(2, 0.0, x[0], params["area"], _relief(params))])


def _damper_update(t: float, x: Any, u: Any, params: dict[str, Any]) -> np.ndarray:
    return np.array(
        [
            eq.variable_damper_rate(
                x[0],
                u[0] - _passive_cs(params, t) * (u[1] - u[2]),  # the damper's own demand
                u[1] - u[2],
                params["c_min"],
                params["c_max"],
                params["tau_c"],
                params["v_dead"],
            )
        ]
    )


def _passive_cs(params: dict[str, Any], t: float) -> float:
    cs = params["cs"]
    return float(cs(t)) if callable(cs) else float(cs)


def _damper_output(t: float, x: Any, u: Any, params: dict[str, Any]) -> np.ndarray:
    c = eq.variable_damping(x[0], params["c_min"], params["c_max"])
    return np.array([eq.damper_force(c, u[1] - u[2], params["u_max"], _passive_cs(params, t))])


def _force_loop(t: float, x: Any, u: Any, params: dict[str, Any]) -> tuple[float, float]:
    return eq.force_loop(
        u[0],
        u[1],
        x[0],
        u[2] - u[3],
        params["k_p"],
        params["k_i"],
        params["k_aw"],
        params["k_vel"],
        params["v_max"],
    )


def _force_loop_output(t: float, x: Any, u: Any, params: dict[str, Any]) -> np.ndarray:
    return np.array([_force_loop(t, x, u, params)[0]])


def _force_loop_update(t: float, x: Any, u: Any, params: dict[str, Any]) -> np.ndarray:
    return np.array([_force_loop(t, x, u, params)[1]])


def actuator_blocks(
    actuator: Actuator, *, u_max: float = math.inf, cs: Any = None
) -> list[ct.NonlinearIOSystem]:
    """python-control blocks of an actuator: input ``u_demand`` (N), output ``u`` (N).

    ``ideal``: a static pass-through. ``first-order``: state ``force`` (N).
    ``hydraulic``: the valve and cylinder (states ``p_load`` Pa, ``x_v`` m; inputs ``v`` V,
    ``x2, x4`` m/s) and the force loop (state ``xi`` N s; inputs ``u_demand``, ``u``,
    ``x2, x4``; output ``v``). ``variable-damper``: state ``dc = c - c_min`` (N s/m),
    inputs ``u_demand`` (N), ``x2, x4`` (m/s); it applies the clipped demand
    (:func:`variable_damper`).
    ``x2, x4``; output ``v``). ``mr-damper``: states ``y`` (m), ``z`` (m), ``volt`` (V);
    inputs ``u_demand`` (the clipped-optimal law's demand, N), ``susp_travel`` (m),
    ``x2, x4`` (m/s).

    Parameters
    ----------
    actuator : Actuator
        The actuator.
    u_max : float
        The loop's force limit, N (``inf``: none). The ideal and first-order actuators
        follow a demand already clipped to it; the hydraulic one's relief valves are set
        to ``min(p_relief, u_max / A)`` (:func:`~suspension_ctrl.equations.relief_pressure`),
        so its applied force ``A P_L`` stays within ``u_max`` too.
    cs : float or callable, optional
        The plant's passive damping, N s/m (``QuarterCarParams.cs``, a float or ``cs(t)``):
        the variable damper takes its place (needed for it; the others ignore it).

    Examples
    --------
    >>> [b.name for b in actuator_blocks(hydraulic())]
    ['hydraulic', 'force_loop']
    """
    if not isinstance(actuator, Actuator):
        raise ParameterTypeError(f"actuator must be an Actuator; received {actuator!r}.")
    v = dict(actuator.values)
    v["u_max"] = _U_MAX.check(u_max, "actuator_blocks ")
    if actuator.kind == "ideal":
        return [
            ct.nlsys(
                None, _ideal_output, inputs=["u_demand"], outputs=["u"], params=v, name="actuator"
            )
        ]
    if actuator.kind == "variable-damper":
        if cs is None:
            raise ParameterError(
                "the variable damper takes the place of the plant's passive damper: pass "
                "its cs, e.g. actuator_blocks(variable_damper(), cs=params.cs)."
            )
        v["cs"] = cs
        return [
            ct.nlsys(
                _damper_update,
                _damper_output,
                inputs=["u_demand", "x2", "x4"],
                outputs=["u"],
                states=["dc"],
                params=v,
                name="actuator",
            )
        ]
    if actuator.kind == "first-order":
        return [
            ct.nlsys(
                _first_order_update,
                _first_order_output,
                inputs=["u_demand"],
                outputs=["u"],
                states=["force"],
                params=v,
                name="actuator",
            )
        ]
    if actuator.kind == "mr-damper":
        return [
            ct.nlsys(
                _mr_update,
                _mr_output,
                inputs=["u_demand", "susp_travel", "x2", "x4"],
                outputs=["u"],
                states=list(ACTUATORS["mr-damper"].states),
                params=v,
                name="mr_damper",
            )
        ]
    hyd = ct.nlsys(
        _hydraulic_update,
        _hydraulic_output,
        inputs=["v", "x2", "x4"],
        outputs=["u"],
        states=["p_load", "x_v"],
        params=v,
        name="hydraulic",
    )
    loop = ct.nlsys(
        _force_loop_update,
        _force_loop_output,
        inputs=["u_demand", "u", "x2", "x4"],
        outputs=["v"],
        states=["xi"],
        params=v,
        name="force_loop",
    )
    return [hyd, loop]


def _mr_tuple(params: dict[str, Any]) -> tuple[float, ...]:
    return tuple(float(params[k]) for k in MR_DAMPER_PARAMS)


def _mr_step(u: Any, x: Any, params: dict[str, Any]) -> tuple[float, float, float, float]:
    return eq.mr_damper_step(u[1], u[2] - u[3], x[0], x[1], x[2], u[0], _mr_tuple(params))


def _mr_update(t: float, x: Any, u: Any, params: dict[str, Any]) -> np.ndarray:
    return np.array(_mr_step(u, x, params)[1:])


def _mr_output(t: float, x: Any, u: Any, params: dict[str, Any]) -> np.ndarray:
    return np.array([_mr_step(u, x, params)[0]])


#: The actuator blocks by the functions that define them: (update, output) -> kind.
_ACTUATOR_FUNCTIONS: dict[tuple[Any, Any], str] = {
    (None, _ideal_output): "ideal",
    (_first_order_update, _first_order_output): "first-order",
    (_hydraulic_update, _hydraulic_output): "hydraulic",
    (_force_loop_update, _force_loop_output): "hydraulic",
    (_damper_update, _damper_output): "variable-damper",
    (_mr_update, _mr_output): "mr-damper",
}


def actuator_of(blocks: Sequence[Any]) -> tuple[Actuator, float] | None:
    """The actuator and force limit (N) whose :func:`actuator_blocks` are ``blocks``.

    Known by the blocks' update and output functions (python-control's public
    ``updfcn``, ``outfcn``) and read from their ``params``.

    Parameters
    ----------
    blocks : sequence of control.InputOutputSystem
        Blocks of a loop.

    Returns
    -------
    (Actuator, float) or None
        None when ``blocks`` are not exactly one actuator's blocks.

    Examples
    --------
    >>> act, u_max = actuator_of(actuator_blocks(first_order(30.0), u_max=2000.0))
    >>> act == first_order(30.0), u_max
    (True, 2000.0)
    """
    kinds = []
    for b in blocks:
        upd, out = getattr(b, "updfcn", None), getattr(b, "outfcn", None)
        kind = _ACTUATOR_FUNCTIONS.get((upd, out)) or _ACTUATOR_FUNCTIONS.get((None, out))
        if kind is None:
            return None
        kinds.append(kind)
    want = {"ideal": 1, "first-order": 1, "hydraulic": 2, "variable-damper": 1, "mr-damper": 1}
    if not kinds or len(set(kinds)) != 1 or len(kinds) != want[kinds[0]]:
        return None
    p = dict(blocks[0].params)
    p.pop("cs", None)
    decl = ACTUATORS[kinds[0]].params
    return Actuator(kinds[0], {k: p[k] for k in decl}), float(p["u_max"])


#: The control law a digital controller runs, as :func:`digital_controller` takes it:
#: ``use_ctrl`` (0 none, 1 sliding mode, 2 LTI) and the law's numbers: the surface's code
#: (:class:`~suspension_ctrl.surfaces.SurfaceCode`, its weights ``m3, c4`` last), the
#: gains, the belief's ``gm = 1/ms`` and ``gmu = 1/mu``.
LAW_KEYS = (
    "use_ctrl",
    "kind",
    "S",
    "b",
    "c",
    "K",
    "kst",
    "phi",
    "gm",
    "u_max",
    "l1",
    "l3",
    "use_obs",
    "m3",
    "c4",
    "gmu",
)

#: Inputs of the digital controller: the true signals at a sample, and the applied force.
DIGITAL_INPUTS = [*SENSOR_SIGNALS, "u"]
N_SIGNALS = len(SENSOR_SIGNALS)


def digital_controller(
    law: Mapping[str, float], lti: np.ndarray, hardware: Hardware, *, name: str = "digital"
) -> ct.NonlinearIOSystem:
    """The sampled-data controller as a discrete python-control block (``dt = ts``).

    Its update and output both run :func:`~suspension_ctrl.equations.digital_step`, the
    function the batch kernel compiles: sensor noise and bias, the estimator, the law,
    the hold and the optional delay.

    Parameters
    ----------
    law : mapping
        :data:`LAW_KEYS` -> number (from the controller's design).
    lti : numpy.ndarray
        The LTI law's encoded block (:func:`~suspension_ctrl.components.encode_lti`),
        already sampled (:func:`~suspension_ctrl.components.discretise_lti`); zeros for
        the other laws.
    hardware : Hardware
        With a :class:`Sampling`.
    name : str
        System name.

    Returns
    -------
    control.NonlinearIOSystem
        Discrete time; inputs :data:`DIGITAL_INPUTS`, output ``u_demand`` (N), states the
        first ``6 + nc`` of :data:`DIGITAL_STATES`.

    Examples
    --------
    >>> from suspension_ctrl.components import LTI_SIZE
    >>> law = dict.fromkeys(LAW_KEYS, 0.0)
    >>> blk = digital_controller(law, np.zeros(1 + LTI_SIZE), Hardware(sampling=Sampling(0.01)))
    >>> blk.dt, blk.output_labels
    (0.01, ['u_demand'])
    """
    if hardware.sampling is None:
        raise ParameterError(
            "a digital controller needs a sample time: Hardware(..., sampling=Sampling(ts))."
        )
    missing = [k for k in LAW_KEYS if k not in law]
    if missing:
        raise ParameterError(f"law lacks {missing}; expected the keys {list(LAW_KEYS)}.")
    ts, delay = hardware.sampling.ts, int(hardware.sampling.delay)
    lti = np.asarray(lti, dtype=float)
    nc = int(lti[0]) if int(law["use_ctrl"]) == 2 else 0
    L = lti[1:]
    sv = hardware.sensors.values()
    noise = np.array([sv[f"noise_{k}"] for k in SENSOR_SIGNALS])
    bias = np.array([sv[f"bias_{k}"] for k in SENSOR_SIGNALS])
    est = ESTIMATORS[hardware.sensors.estimator]
    E = estimator_matrices(sv["w_hp"], ts)
    seed = int(hardware.sensors.seed)
    # the observer's force over a hold from the measured one (equations.smc_sample)
    hw = hardware.columns()
    lag, f_lim = eq.force_average_coefficients(hardware.actuator.code, hw["w"], hw["f_max"], ts)
    m = LTI_MAX_STATES
    S, b, c, K, kst, phi, gm, u_max, l1, l3, m3, c4, gmu = (
        float(law[k])
        for k in ("S", "b", "c", "K", "kst", "phi", "gm", "u_max", "l1", "l3", "m3", "c4", "gmu")
    )
    use_ctrl, kind, use_obs = int(law["use_ctrl"]), int(law["kind"]), int(law["use_obs"])
    beta = eq.hold_factor(l1, ts)  # the observer's, once per design (equations.smc_sample)

    def step(t: float, x: Any, u: Any) -> tuple[float, np.ndarray]:
        D = np.zeros(6 + 2 * m)
        D[: 6 + nc] = x
        k = int(round(t / ts))
        # one controller: row 0 of one-row tables
        out = eq.digital_step(
            D[None],
            np.asarray(u[:N_SIGNALS], dtype=float),
            float(u[N_SIGNALS]),
            lag,
            f_lim,
            k,
            ts,
            delay,
            est,
            E[None],
            noise[None],
            bias[None],
            seed,
            use_ctrl,
            kind,
            S,
            b,
            c,
            K,
            kst,
            phi,
            gm,
            u_max,
            l1,
            l3,
            use_obs,
            L[None],
            nc,
            m,
            0,
            m3,
            c4,
            gmu,
            beta,
        )
        return out, D[: 6 + nc]

    return ct.nlsys(
        lambda t, x, u, params: step(t, x, u)[1],
        lambda t, x, u, params: np.array([step(t, x, u)[0]]),
        inputs=DIGITAL_INPUTS,
        outputs=["u_demand"],
        states=DIGITAL_STATES[: 6 + nc],
        dt=ts,
        name=name,
    )


@dataclass(frozen=True)
class SampledLoop:
    """A sampled-data loop: the continuous car and actuator, and a discrete controller.

    python-control joins systems of one time base only, so the two parts are kept side by
    side and :func:`~suspension_ctrl.simulate.simulate` runs them with an explicit
    zero-order hold: the continuous part is integrated over each sample interval with the
    held demand, the controller is stepped at each sample.

    Attributes
    ----------
    continuous : control.InterconnectedSystem
        Plant + actuator: inputs ``u_demand`` (N), ``z``, ``zdot``; outputs the plant's,
        ``u`` (applied force, N) and ``wheel_acc`` (m/s^2).
    controller : control.NonlinearIOSystem
        From :func:`digital_controller` (``dt = ts``).
    hardware : Hardware
        What the loop was built with.
    name : str
        Name.
    plant : QuarterCarParams, optional
        The true plant (not ``params``: python-control systems' ``params`` is their
        parameter dict, and code that reads ``system.params`` takes a loop for one).
    law : ControllerSpec, optional
        The controller the digital block runs
        (:func:`~suspension_ctrl.controllers.resolve_controller`).
    u_max : float
        The loop's force limit, N.

    With ``plant`` and ``law`` (as :func:`~suspension_ctrl.controllers.controller_loop`
    builds it), :func:`~suspension_ctrl.loops.loop_spec` reads what the loop is and
    :func:`~suspension_ctrl.simulate.simulate` can run it in the compiled engine. The
    discrete controller cannot be joined with the continuous part in one python-control
    system, so this loop is the one wrapper type of the toolbox.

    Examples
    --------
    >>> from suspension_ctrl.controllers import controller_loop
    >>> loop = controller_loop("skyhook", hardware=Hardware(sampling=Sampling(1e-3)))
    >>> type(loop).__name__, loop.controller.dt
    ('SampledLoop', 0.001)
    """

    continuous: ct.InterconnectedSystem
    controller: ct.NonlinearIOSystem
    hardware: Hardware
    name: str = "sampled_loop"
    plant: QuarterCarParams | None = field(default=None, compare=False, repr=False)
    law: ControllerSpec | None = field(default=None, compare=False, repr=False)
    u_max: float = math.inf

    @property
    def input_labels(self) -> list[str]:
        """``['z', 'zdot']``, as every loop of the toolbox."""
        return ["z", "zdot"]

    @property
    def output_labels(self) -> list[str]:
        """The continuous part's outputs and the held demand ``u_demand``."""
        return [k for k in self.continuous.output_labels if k != "wheel_acc"] + ["u_demand"]
