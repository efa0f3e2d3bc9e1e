"""Controllers as components: each declared once and run by both engines.

A :class:`Controller` declares its parameters (:class:`~suspension_ctrl.components.Param`:
unit, bounds, default), how to build its python-control block, and what the batch
engine runs: either the sliding-mode law of :mod:`suspension_ctrl.equations` (SMC,
SMC + DOB) or an LTI law ``xc' = A xc + B x, u = C xc + D x`` on the plant states
``x = (x1, x2, x3, x4)`` (everything else here: skyhook, groundhook, hybrid, LQR,
H-infinity). :data:`REGISTRY` is the only list of controllers; the CLI, sweeps, the batch
engine's encoder and the comparison read it. Adding a controller is one entry here.

Sign convention: ``u`` (N) pushes the body up and the wheel down (eqs. 1-2).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import control as ct
import numpy as np

from . import blocks
from ._deprecation import renamed_keyword
from ._validation import ParameterError, ParameterTypeError
from .blocks import PLANT_OUTPUTS, PLANT_STATES, closed_loop, linearize, quarter_car, smc_dob_loop
from .components import (
    CONTROL_KINDS,
    LTI_MAX_STATES,
    LTI_SIZE,
    SMC_PARAMS,
    Param,
    check_values,
    declare,
    discretise_lti,
    encode_lti,
)
from .design import SMCDesign
from .hardware import Hardware, SampledLoop, actuator_blocks, digital_controller
from .params import QuarterCarParams, lin_kanellakopoulos
from .robust import HinfDesign, SynthesisError, hinf_synthesis

# the LQ weights are declared with the designs on the linear model (sliding), which the
# LQ-surface entry runs; re-exported here, where the lqr entry has always named them
from .sliding import LQR_PARAMS, lq_surface, lqr_weights
from .surfaces import (
    SURFACE_FAMILIES,
    PolynomialGain,
    StateSurface,
    Surface,
    surface_from_values,
)

__all__ = [
    "Controller",
    "REGISTRY",
    "controller",
    "lqr",
    "lqr_weights",
    "hinf",
    "lti_controller",
    "controller_loop",
    "digital_law",
    "PARAMETERS",
    "KINDS",
    "ControllerSpec",
    "resolve_controller",
    "DESIGNED_FAMILY",
    "SMC_LQ_PARAMS",
]

_X = ["x1", "x2", "x3", "x4"]
#: Measured signals an LTI controller may take, as rows on the plant states.
_MEASURES = {
    "x1": [1, 0, 0, 0],
    "x2": [0, 1, 0, 0],
    "x3": [0, 0, 1, 0],
    "x4": [0, 0, 0, 1],
    "susp_travel": [1, 0, -1, 0],
}


def _static(D: Sequence[float], name: str) -> ct.StateSpace:
    return ct.ss(
        np.zeros((0, 0)),
        np.zeros((0, 4)),
        np.zeros((1, 0)),
        np.atleast_2d(D),
        inputs=_X,
        outputs=["u"],
        name=name,
    )


def lti_controller(sys: ct.StateSpace, *, name: str | None = None) -> ct.StateSpace:
    """Check a python-control controller and express it on the plant states ``x1..x4``.

    Any LTI controller of order <= :data:`~suspension_ctrl.components.LTI_MAX_STATES` whose
    inputs are among ``x1, x2, x3, x4`` and ``susp_travel`` and whose one output is ``u``
    runs in both engines.

    Parameters
    ----------
    sys : control.StateSpace
        The controller (named inputs, output ``u``).
    name : str, optional
        System name.

    Returns
    -------
    control.StateSpace
        The same law with inputs ``x1..x4``.

    Examples
    --------
    >>> k = ct.ss([[-1.0]], [[1.0]], [[-500.0]], [[-1000.0]], inputs=["susp_travel"],
    ...           outputs=["u"])
    >>> lti_controller(k).input_labels
    ['x1', 'x2', 'x3', 'x4']
    """
    if not isinstance(sys, ct.StateSpace):
        raise ParameterTypeError(
            f"an LTI controller must be a control.StateSpace; received {type(sys).__name__}."
        )
    bad = [k for k in sys.input_labels if k not in _MEASURES]
    if bad or list(sys.output_labels) != ["u"]:
        raise ParameterError(
            f"an LTI controller's inputs must be among {list(_MEASURES)} and its one output "
            f"'u'; received inputs {list(sys.input_labels)}, outputs "
            f"{list(sys.output_labels)}. Name them with control.ss(..., inputs=[...], "
            "outputs=['u'])."
        )
    if sys.nstates > LTI_MAX_STATES:
        raise ParameterError(
            f"the controller has {sys.nstates} states; the batch engine takes "
            f"at most {LTI_MAX_STATES}. Reduce it (control.balred)."
        )
    if sys.isdtime(strict=True):
        raise ParameterError("the controller is discrete-time; pass a continuous-time one.")
    M = np.array([_MEASURES[k] for k in sys.input_labels], dtype=float)
    states = list(sys.state_labels) if sys.nstates else 0
    return ct.ss(
        sys.A,
        sys.B @ M,
        sys.C,
        sys.D @ M,
        inputs=_X,
        outputs=["u"],
        states=states,
        name=name or sys.name,
    )


def lqr(
    belief: QuarterCarParams | None = None,
    Q: Any = None,
    R: Any = None,
    N: Any = None,
    *,
    name: str = "lqr",
    params: QuarterCarParams | None = None,
) -> ct.StateSpace:
    """Linear-quadratic state feedback ``u = -K x`` by :func:`control.lqr`.

    ``K`` is ``control.lqr(A, B, Q, R, N)`` with ``A`` and ``B`` (input ``u``) of
    :func:`~suspension_ctrl.blocks.linearize` of ``belief``, exactly as python-control
    takes them. Default weights: :func:`lqr_weights`.

    Parameters
    ----------
    belief : QuarterCarParams, optional
        The plant the design believes (default: Lin & Kanellakopoulos).
    Q, R, N : array_like, optional
        Weights (4 x 4, 1 x 1, 4 x 1); all three default to :func:`lqr_weights`.
    name : str
        System name.
    params : QuarterCarParams, optional
        Deprecated name of ``belief`` (until 0.2; warns with ``DeprecationWarning``).

    Returns
    -------
    control.StateSpace
        Static controller: inputs ``x1..x4``, output ``u`` (N), ``D = -K``.

    Examples
    --------
    >>> K = lqr()
    >>> K.nstates, K.D.shape
    (0, (1, 4))
    """
    belief = renamed_keyword("lqr", "params", params, "belief", belief)
    belief = lin_kanellakopoulos() if belief is None else belief
    if Q is None and R is None and N is None:
        Q, R, N = lqr_weights(belief)
    elif Q is None or R is None:
        raise ParameterError(
            "lqr needs both Q (4 x 4) and R (1 x 1), or neither (then lqr_weights(belief) is used)."
        )
    lin = linearize(belief)
    args = (lin.A, lin.B[:, :1], np.atleast_2d(Q), np.atleast_2d(R))
    K, _, _ = _synthesis(
        "lqr", "Q, R, N", lambda: ct.lqr(*args) if N is None else ct.lqr(*args, np.atleast_2d(N))
    )
    return _static(list(-np.asarray(K, dtype=float).ravel()), name)


def _synthesis(what: str, weights: str, call: Callable[[], Any]) -> Any:
    """Run a python-control synthesis; its numerical failure becomes a ParameterError.

    control.lqr and control.hinfsyn raise slycot's errors (or its accuracy warning, which
    python-control turns into an error) for weights or plants that are badly scaled; the
    user needs to hear which of their numbers to change, not slycot's Fortran message.
    """
    try:
        out = call()
    except (ValueError, ArithmeticError, RuntimeError, np.linalg.LinAlgError, UserWarning) as exc:
        reason = " ".join(str(exc).split()).rstrip(".;") or type(exc).__name__
        raise ParameterError(
            f"{what}: python-control's synthesis failed for these weights ({weights}) on this "
            f"plant: {reason[:160]}. Bring the weights nearer their defaults and the plant "
            "parameters to a vehicle's."
        ) from None
    gains = out[0]
    if not np.all(np.isfinite(np.asarray(getattr(gains, "D", gains), dtype=float))):
        raise ParameterError(
            f"{what}: the synthesis returned non-finite gains for these "
            f"weights ({weights}); bring them nearer their defaults."
        )
    return out


def hinf(
    belief: QuarterCarParams | None = None,
    *,
    w_acc: float = 1.0,
    w_travel: float = 30.0,
    w_force: float = 2e-3,
    w_road: float = 1.0,
    noise: float = 0.01,
    name: str = "hinf",
    params: QuarterCarParams | None = None,
) -> HinfDesign:
    """H-infinity controller from suspension travel and body velocity, with a checked gamma.

    Like the MathWorks Robust Control Toolbox active-suspension example: the road
    velocity (weight ``w_road``) and two sensor noises (``noise``) in; weighted body
    acceleration, travel and force out. The plant is written in coordinates relative
    to the road (``x1 - z``, ``x3 - z``), where the road enters only through ``zdot``,
    so the generalized plant is stabilizable. Measurements: travel ``x1 - x3`` and
    body velocity ``x2`` (strictly proper in ``u``, so the loop has no algebraic loop).

    Synthesis by :func:`~suspension_ctrl.robust.hinf_synthesis` with the force in kN and
    each measurement in units of its noise (so ``D12`` and ``D21`` are of order one); the
    reported gamma is checked against the closed loop's H-infinity norm (1 %).

    Parameters
    ----------
    belief : QuarterCarParams, optional
        The plant the design believes (default: Lin & Kanellakopoulos).
    w_acc : float
        Weight on body acceleration, 1/(m/s^2).
    w_travel : float
        Weight on travel, 1/m.
    w_force : float
        Weight on force, 1/N (> 0).
    w_road : float
        Scale of the road velocity input, m/s.
    noise : float
        Scale of the sensor noises, m and m/s (> 0).
    name : str
        System name.
    params : QuarterCarParams, optional
        Deprecated name of ``belief`` (until 0.2; warns with ``DeprecationWarning``).

    Returns
    -------
    HinfDesign
        ``.controller``: the law on ``x1..x4`` (4 states, output ``u``, the registry's
        form); ``.raw_controller``: on ``susp_travel, x2``; ``.gamma``; ``.closed_loop_norm``;
        ``.generalized_plant`` (inputs ``zdot, n_travel, n_vel, u``); ``.rcond``;
        ``.weights``.

    Raises
    ------
    SynthesisError
        No controller whose closed loop matches its gamma (1 %) was found.

    Examples
    --------
    >>> d = hinf()
    >>> d.controller.nstates, d.controller.input_labels
    (4, ['x1', 'x2', 'x3', 'x4'])
    >>> bool(abs(d.closed_loop_norm / d.gamma - 1) <= 0.01)
    True
    """
    belief = renamed_keyword("hinf", "params", params, "belief", belief)
    belief = lin_kanellakopoulos() if belief is None else belief
    w = check_values(
        {
            "w_acc": w_acc,
            "w_travel": w_travel,
            "w_force": w_force,
            "w_road": w_road,
            "noise": noise,
        },
        HINF_PARAMS,
        "hinf",
    )
    lin = linearize(belief)
    A, Bu, Bzd = lin.A, lin.B[:, :1], lin.B[:, 2:3]
    e13 = np.array([[1.0], [0.0], [1.0], [0.0]])
    ia = PLANT_OUTPUTS.index("body_acc")
    Ca, Da = lin.C[ia : ia + 1], lin.D[ia : ia + 1, :1]
    tr = np.array([[1.0, 0.0, -1.0, 0.0]])
    B1 = np.hstack([(Bzd - e13) * w["w_road"], np.zeros((4, 2))])
    C1 = np.vstack([w["w_acc"] * Ca, w["w_travel"] * tr, np.zeros((1, 4))])
    D12 = np.vstack([w["w_acc"] * Da, [[0.0]], [[w["w_force"]]]])
    C2 = np.vstack([tr, [[0.0, 1.0, 0.0, 0.0]]])
    D21 = np.hstack([np.zeros((2, 1)), w["noise"] * np.eye(2)])
    P = ct.ss(
        A,
        np.hstack([B1, Bu]),
        np.vstack([C1, C2]),
        np.block([[np.zeros((3, 3)), D12], [D21, np.zeros((2, 1))]]),
        inputs=["zdot", "n_travel", "n_vel", "u"],
        outputs=["e_acc", "e_travel", "e_force", "susp_travel", "x2"],
        name="hinf_plant",
    )
    try:
        d = hinf_synthesis(P, 2, 1, u_scale=1e3, y_scale=w["noise"], weights=w)
    except SynthesisError as exc:  # name the registry's weights the user gave
        given = ", ".join(f"{k}={v:g}" for k, v in w.items())
        raise SynthesisError(f"hinf ({given}): {exc}") from None
    return dataclasses.replace(d, controller=lti_controller(d.raw_controller, name=name))


HINF_PARAMS: dict[str, Param] = declare(
    Param("w_acc", "1/(m/s^2)", 1.0, lo=0.0, doc="H-infinity weight on body acceleration"),
    Param("w_travel", "1/m", 30.0, lo=0.0, doc="H-infinity weight on travel"),
    Param("w_force", "1/N", 2e-3, lo=0.0, lo_open=True, doc="H-infinity weight on force"),
    Param("w_road", "m/s", 1.0, lo=0.0, lo_open=True, doc="scale of the road velocity"),
    Param("noise", "m", 0.01, lo=0.0, lo_open=True, doc="scale of the sensor noise"),
)


@dataclass(frozen=True)
class Controller:
    """A registered controller: parameters, python-control block, batch-engine law.

    Parameters
    ----------
    name : str
        Registry key (CLI ``--controller``, sweep ``controller`` column).
    label : str
        Legend label.
    summary : str
        One line for ``--help`` and tables.
    params : dict of str to Param
        Its parameters (SI units, bounds, defaults).
    law : callable, optional
        For an LTI controller: ``law(values, belief) -> control.StateSpace`` on
        ``x1..x4`` (the batch engine runs the same matrices).
    observer : bool, optional
        For the sliding-mode entries: with the disturbance observer or without.
    surface_design : callable, optional
        For a sliding-mode entry whose surface is designed rather than given:
        ``surface_design(values, belief) -> StateSurface`` from the entry's values on the
        believed plant (its family is then ``"state"``; e.g. ``smc-lq``'s LQ-optimal
        hyperplane, :func:`~suspension_ctrl.sliding.lq_surface`). Both engines run the
        surface it returns (the batch engine's encoder designs it once per distinct row).

    Examples
    --------
    >>> sky = controller("skyhook")
    >>> sky.lti({"c_sky": 2000.0}).D
    array([[    0., -2000.,     0.,     0.]])
    """

    name: str
    label: str
    summary: str
    params: dict[str, Param] = field(default_factory=dict)
    law: Callable[[dict[str, float], QuarterCarParams], ct.StateSpace] | None = None
    observer: bool | None = None
    surface_design: Callable[[dict[str, float], QuarterCarParams], StateSurface] | None = None

    @property
    def kind(self) -> str:
        """``"passive"``, ``"smc"`` or ``"lti"``: which law the batch engine runs."""
        return "smc" if self.observer is not None else ("lti" if self.law else "passive")

    def validate(self, values: Mapping[str, Any] | None = None) -> dict[str, Any]:
        """All parameter values (defaults filled in), validated; unknown names raise."""
        values = dict(values or {})
        family = values.pop("family", None) if self.kind == "smc" else None
        out: dict[str, Any] = {k: p.default for k, p in self.params.items()}
        out.update(check_values(values, self.params, self.name))
        if self.kind == "smc" and self.surface_design is not None:
            # a designed surface: its family is the designer's, not a value to choose
            if family not in (None, DESIGNED_FAMILY):
                raise ParameterError(
                    f"{self.name}'s surface is designed (a {DESIGNED_FAMILY!r} surface from "
                    f"its values {list(self.params)}); received family={family!r}. Drop the "
                    "family, or use smc-dob to choose a surface family."
                )
            out["family"] = DESIGNED_FAMILY
        elif self.kind == "smc":
            fam = "linear" if family is None else family
            if fam not in SURFACE_FAMILIES:
                raise ParameterError(
                    f"{self.name} family must be one of {list(SURFACE_FAMILIES)}; received {fam!r}."
                )
            out["family"] = fam
        return out

    def design(
        self, values: Mapping[str, Any] | None = None, belief: QuarterCarParams | None = None
    ) -> SMCDesign:
        """The :class:`~suspension_ctrl.design.SMCDesign` of a sliding-mode entry.

        ``belief`` (default: Lin & Kanellakopoulos) is the plant a designed surface
        (``surface_design``) is designed on; the other entries do not read it.
        """
        if self.kind != "smc":
            raise ParameterError(
                f"{self.name} is not a sliding-mode controller; it has no SMCDesign."
            )
        v = self.validate(values)
        surface: Surface
        if self.surface_design is not None:
            b = lin_kanellakopoulos() if belief is None else belief
            surface = self.surface_design(self.surface_values(v), b)
        else:
            surface = surface_from_values(v["family"], v)
        gain = PolynomialGain(v.get("L", SMC_PARAMS["L"].default), v.get("l3", 0.0))
        return SMCDesign(surface, K=v["K"], kst=v["kst"], phi=v["phi"], gain=gain, u_max=v["u_max"])

    def surface_values(self, values: Mapping[str, Any]) -> dict[str, float]:
        """The values a designed surface is designed from: the entry's parameters that are
        not the sliding-mode law's (:data:`~suspension_ctrl.components.SMC_PARAMS`).

        Examples
        --------
        >>> sorted(controller("smc-lq").surface_values(controller("smc-lq").validate()))
        ['q_acc', 'q_travel', 'q_tyre', 'r_force']
        """
        return {k: float(values[k]) for k in self.params if k not in SMC_PARAMS}

    def lti(
        self, values: Mapping[str, Any] | None = None, belief: QuarterCarParams | None = None
    ) -> ct.StateSpace:
        """The LTI law on ``x1..x4`` (LTI entries; passive: zero gain)."""
        if self.kind == "smc":
            raise ParameterError(f"{self.name} is a sliding-mode controller; use design().")
        belief = lin_kanellakopoulos() if belief is None else belief
        if self.law is None:
            return _static([0.0, 0.0, 0.0, 0.0], self.name)
        return self.law(self.validate(values), belief)

    def linear(
        self, values: Mapping[str, Any] | None = None, params: QuarterCarParams | None = None
    ) -> ct.StateSpace:
        """The loop linearised at rest (inside the boundary layer for the SMC entries).

        Inputs ``z, zdot``; outputs the plant's and ``u``
        (:func:`~suspension_ctrl.linear.linear_loop`, ``lti_linear_loop`` or
        ``passive_linear_loop``; the controller believes the truth).
        """
        params = lin_kanellakopoulos() if params is None else params
        return resolve_controller(self, values=values, belief=params).linear(params)

    def loop(
        self,
        *,
        params: QuarterCarParams | None = None,
        belief: QuarterCarParams | None = None,
        values: Mapping[str, Any] | None = None,
        u_max: float = math.inf,
    ) -> ct.InterconnectedSystem | SampledLoop:
        """The closed loop in python-control (inputs ``z, zdot``), as :func:`controller_loop`."""
        return controller_loop(self.name, params=params, belief=belief, values=values, u_max=u_max)


_SMC_KEYS = ("S", "S0", "width", "S3", "c1", "c3", "c4", "K", "kst", "phi", "u_max")


def _sky(v: dict[str, float], belief: QuarterCarParams) -> ct.StateSpace:
    return _static([0.0, -v["c_sky"], 0.0, 0.0], "skyhook")


def _gnd(v: dict[str, float], belief: QuarterCarParams) -> ct.StateSpace:
    return _static([0.0, 0.0, 0.0, v["c_gnd"]], "groundhook")


def _hybrid(v: dict[str, float], belief: QuarterCarParams) -> ct.StateSpace:
    a, c = v["alpha"], v["c"]
    return _static([0.0, -a * c, 0.0, (1.0 - a) * c], "hybrid")


def _lqr(v: dict[str, float], belief: QuarterCarParams) -> ct.StateSpace:
    Q, R, N = lqr_weights(
        belief, body_acc=v["q_acc"], travel=v["q_travel"], tyre=v["q_tyre"], force=v["r_force"]
    )
    try:
        return lqr(belief, Q, R, N)
    except ParameterError as exc:  # name the registry's weights the user gave
        given = ", ".join(f"{k}={v[k]:g}" for k in LQR_PARAMS)
        raise ParameterError(str(exc).replace("(Q, R, N)", f"({given})")) from None


#: The surface family of a designed surface (a linear hyperplane on all four states).
DESIGNED_FAMILY = "state"

#: The ``smc-lq`` entry's parameters: the LQ weights (the ``lqr`` entry's, one meaning) and
#: the sliding-mode law's gains (no surface coefficient: the weights design the surface).
SMC_LQ_PARAMS: dict[str, Param] = {
    **LQR_PARAMS,
    **{k: SMC_PARAMS[k] for k in ("K", "kst", "phi", "L", "l3", "u_max")},
}


@functools.lru_cache(maxsize=256)
def _lq_coefficients(belief: QuarterCarParams, *weights: float) -> tuple[float, float, float]:
    # a fixed point of Riccati solutions (0.3 s): a sweep's validation and its encoding
    # ask for the same designs, so they are kept
    d = lq_surface(
        belief, body_acc=weights[0], travel=weights[1], tyre=weights[2], force=weights[3]
    )
    return d.c1, d.c3, d.c4


def _lq_surface(v: dict[str, float], belief: QuarterCarParams) -> StateSurface:
    # the Utkin-Young hyperplane of the lqr entry's weights, self-consistent Q_eq
    # (sliding.lq_surface), as StateSurface(c1, c3, c4)
    try:
        c1, c3, c4 = _lq_coefficients(belief, *(float(v[k]) for k in LQR_PARAMS))
    except ParameterError as exc:  # name the registry's weights the user gave
        given = ", ".join(f"{k}={v[k]:g}" for k in LQR_PARAMS)
        raise ParameterError(f"smc-lq ({given}): {exc}") from None
    return StateSurface(c1, c3, c4)


def _hinf(v: dict[str, float], belief: QuarterCarParams) -> ct.StateSpace:
    law: ct.StateSpace = hinf(
        belief,
        w_acc=v["w_acc"],
        w_travel=v["w_travel"],
        w_force=v["w_force"],
        w_road=v["w_road"],
        noise=v["noise"],
    ).controller
    return law


#: The controllers, by name: the only list of them.
REGISTRY: dict[str, Controller] = {
    c.name: c
    for c in (
        Controller("passive", "passive", "no force: the passive car"),
        Controller(
            "skyhook",
            "skyhook",
            "u = -c_sky x2: a damper to the sky",
            {"c_sky": Param("c_sky", "N s/m", 2500.0, lo=0.0, doc="skyhook damping")},
            law=_sky,
        ),
        Controller(
            "groundhook",
            "groundhook",
            "u = c_gnd x4: a damper from the wheel to the ground",
            {"c_gnd": Param("c_gnd", "N s/m", 1500.0, lo=0.0, doc="groundhook damping")},
            law=_gnd,
        ),
        Controller(
            "hybrid",
            "sky/ground hybrid",
            "u = -c (alpha x2 - (1 - alpha) x4): skyhook and groundhook mixed",
            {
                "c": Param("c", "N s/m", 2500.0, lo=0.0, doc="hybrid damping"),
                "alpha": Param(
                    "alpha", "1", 0.8, lo=0.0, hi=1.0, doc="skyhook share of the hybrid"
                ),
            },
            law=_hybrid,
        ),
        Controller(
            "lqr",
            "LQR",
            "u = -K x, control.lqr on weights of body acceleration, "
            "travel, tyre deflection and force",
            LQR_PARAMS,
            law=_lqr,
        ),
        Controller(
            "hinf",
            "H-infinity",
            "H-infinity (checked gamma) from travel and body velocity",
            HINF_PARAMS,
            law=_hinf,
        ),
        Controller(
            "smc",
            "SMC, no observer",
            "the paper's sliding-mode controller alone",
            {k: SMC_PARAMS[k] for k in _SMC_KEYS},
            observer=False,
        ),
        Controller(
            "smc-dob",
            "SMC + DOB",
            "the paper's sliding-mode controller with its disturbance observer",
            dict(SMC_PARAMS),
            observer=True,
        ),
        Controller(
            "smc-lq",
            "SMC + DOB, LQ surface",
            "SMC + DOB on the LQ-optimal sliding hyperplane (Utkin-Young) of the lqr "
            "entry's weights",
            SMC_LQ_PARAMS,
            observer=True,
            surface_design=_lq_surface,
        ),
    )
}


def _all_parameters() -> dict[str, Param]:
    out: dict[str, Param] = {}
    for c in REGISTRY.values():
        for k, p in c.params.items():
            if out.setdefault(k, p) != p:
                raise AssertionError(
                    f"parameter {k!r} is declared twice with different "
                    "rules; give it a distinct name"
                )
    return out


#: Every controller parameter by name (one namespace: names are unique across controllers).
PARAMETERS: dict[str, Param] = _all_parameters()


def controller(name: str) -> Controller:
    """The registered controller ``name`` (see :data:`REGISTRY`).

    Examples
    --------
    >>> controller("lqr").label
    'LQR'
    """
    try:
        return REGISTRY[name]
    except (KeyError, TypeError):
        raise ParameterError(
            f"unknown controller {name!r}; expected one of {list(REGISTRY)}."
        ) from None


#: The kinds of law the two engines run: no force, the sliding-mode law, an LTI law
#: (:data:`~suspension_ctrl.components.CONTROL_KINDS`, the one list, under the name this
#: module has always given it; a kind's position is its batch ``use_ctrl`` code).
KINDS = CONTROL_KINDS


@dataclass(frozen=True)
class ControllerSpec:
    """A controller named once, in the one form every function reads.

    Build it with :func:`resolve_controller` from any of the accepted forms (a registry
    name, a name with values, a :class:`Controller`, an
    :class:`~suspension_ctrl.design.SMCDesign`, a design object with a ``.controller``
    such as :class:`~suspension_ctrl.robust.HinfDesign`, or an LTI system); tables,
    loops, frequency responses and certificates take the spec (or anything it resolves).

    Parameters
    ----------
    name : str
        The registry key (:data:`REGISTRY`), or the LTI system's name for a law given as a
        system.
    kind : {"passive", "smc", "lti"}
        Which law the engines run (:data:`KINDS`).
    values : dict
        The registered controller's parameter values, validated, defaults filled in
        (SI units; empty for a law given as a system).
    belief : QuarterCarParams
        The plant the controller is designed on (LQR, H-infinity) or believes (the
        sliding-mode law reads ``gm = 1 / belief.ms``).
    design : SMCDesign, optional
        The sliding-mode design (``kind == "smc"``).
    observer : bool
        With the disturbance observer (``kind == "smc"``).
    law : control.StateSpace, optional
        The LTI law on the plant states ``x1..x4`` (``kind == "lti"``; the batch engine
        runs the same matrices).
    registered : bool
        Whether ``name`` is a :data:`REGISTRY` key (False for a law given as a system).

    Examples
    --------
    >>> spec = resolve_controller("skyhook", values={"c_sky": 3000.0})
    >>> spec.kind, spec.values, float(spec.law.D[0, 1])
    ('lti', {'c_sky': 3000.0}, -3000.0)
    """

    name: str
    kind: str
    values: dict[str, Any]
    belief: QuarterCarParams
    design: SMCDesign | None = None
    observer: bool = False
    law: ct.StateSpace | None = field(default=None, compare=False)
    registered: bool = True

    @property
    def entry(self) -> Controller | None:
        """The :data:`REGISTRY` entry, or None for a law given as a system."""
        return REGISTRY[self.name] if self.registered else None

    @property
    def label(self) -> str:
        """Legend label (the registry's, or the system's name)."""
        return REGISTRY[self.name].label if self.registered else self.name

    def linear(self, params: QuarterCarParams | None = None) -> ct.StateSpace:
        """The loop on the plant ``params`` (default: the belief) linearised at rest.

        Inputs ``z, zdot``; outputs the plant's and ``u``. The sliding-mode law is taken
        inside its boundary layer (:func:`~suspension_ctrl.linear.linear_loop`).

        Examples
        --------
        >>> resolve_controller("passive").linear().input_labels
        ['z', 'zdot']
        """
        from .linear import linear_loop, lti_linear_loop, passive_linear_loop

        params = self.belief if params is None else params
        if self.kind == "smc":
            assert self.design is not None
            return linear_loop(self.design, params, belief=self.belief, observer=self.observer)
        if self.kind == "passive":
            return passive_linear_loop(params)
        assert self.law is not None
        return lti_linear_loop(self.law, params)


def resolve_controller(
    spec: Any, *, values: Mapping[str, Any] | None = None, belief: QuarterCarParams | None = None
) -> ControllerSpec:
    """The one reading of a controller, whichever way it is named.

    Parameters
    ----------
    spec : str, (str, dict), Controller, SMCDesign, design, control.StateSpace, ControllerSpec
        - a name of :data:`REGISTRY` (``"skyhook"``), or a pair ``(name, values)``;
        - a :class:`Controller` (a registry entry);
        - an :class:`~suspension_ctrl.design.SMCDesign`: the ``smc-dob`` entry with the
          design's values;
        - a design object with an LTI ``.controller`` (e.g.
          :class:`~suspension_ctrl.robust.HinfDesign`);
        - an LTI system (``control.StateSpace`` or ``TransferFunction``) with output ``u``
          on ``x1..x4`` or on named measurements (``susp_travel``; the rules of
          :func:`lti_controller`);
        - a :class:`ControllerSpec` (returned as it is, or re-resolved with new values or
          belief).
    values : mapping, optional
        Parameter values of a registered controller (validated by its declarations;
        merged over the pair's or the design's values). Not taken by a law given as a
        system.
    belief : QuarterCarParams, optional
        The plant the controller is designed on / believes (default: the Lin &
        Kanellakopoulos preset).

    Returns
    -------
    ControllerSpec

    Raises
    ------
    ParameterTypeError
        ``spec`` is none of the forms above.
    ParameterError
        An unknown name, invalid values, values for a system, or an LTI system outside
        the :func:`lti_controller` rules.

    Examples
    --------
    >>> resolve_controller(("hybrid", {"alpha": 0.5})).values
    {'c': 2500.0, 'alpha': 0.5}
    >>> resolve_controller(controller("smc")).observer
    False
    >>> k = ct.ss([], [], [], [[-1000.0]], inputs=["susp_travel"], outputs=["u"], name="k")
    >>> s = resolve_controller(k)
    >>> s.kind, s.law.input_labels, float(s.law.D[0, 2])
    ('lti', ['x1', 'x2', 'x3', 'x4'], 1000.0)
    """
    if belief is not None and not isinstance(belief, QuarterCarParams):
        raise ParameterTypeError(
            f"belief must be a QuarterCarParams (e.g. preset()); received {type(belief).__name__}."
        )
    if values is not None and not isinstance(values, Mapping):
        raise ParameterTypeError(
            f"values must be a dict of parameter name -> value; received {type(values).__name__}."
        )
    extra = dict(values or {})
    if isinstance(spec, ControllerSpec):
        if not extra and (belief is None or belief == spec.belief):
            return spec
        if spec.registered:
            return _registered(
                spec.name, {**spec.values, **extra}, spec.belief if belief is None else belief
            )
        return _system(spec.law, extra, spec.belief if belief is None else belief)
    belief = lin_kanellakopoulos() if belief is None else belief
    if isinstance(spec, str):
        return _registered(spec, extra, belief)
    if isinstance(spec, tuple) and len(spec) == 2 and isinstance(spec[0], str):
        if spec[1] is not None and not isinstance(spec[1], Mapping):
            raise ParameterTypeError(
                f"a controller pair is (name, values) with values a dict; received {spec!r}."
            )
        return _registered(spec[0], {**dict(spec[1] or {}), **extra}, belief)
    if isinstance(spec, Controller):
        return _registered(spec.name, extra, belief)
    if isinstance(spec, SMCDesign):
        return _registered("smc-dob", {**spec.values(), **extra}, belief)
    if isinstance(spec, (ct.StateSpace, ct.TransferFunction)):
        return _system(spec, extra, belief)
    law = getattr(spec, "controller", None)
    if isinstance(law, (ct.StateSpace, ct.TransferFunction)):
        return _system(law, extra, belief)
    raise ParameterTypeError(
        f"a controller must be a registry name (one of {list(REGISTRY)}), a pair (name, "
        "values), a Controller, an SMCDesign, a design with an LTI .controller (e.g. "
        "HinfDesign) or a control.StateSpace with output 'u'; received "
        f"{type(spec).__name__}."
    )


def _registered(name: str, values: dict[str, Any], belief: QuarterCarParams) -> ControllerSpec:
    c = controller(name)
    if c.kind == "smc":
        v = c.validate(values)
        return ControllerSpec(
            c.name, c.kind, v, belief, design=c.design(v, belief), observer=bool(c.observer)
        )
    v = c.validate(values)
    return ControllerSpec(
        c.name, c.kind, v, belief, law=c.lti(v, belief) if c.kind == "lti" else None
    )


def _system(sys: Any, values: dict[str, Any], belief: QuarterCarParams) -> ControllerSpec:
    if values:
        raise ParameterError(
            f"values {sorted(values)} were given with an LTI system; a "
            "system's numbers are its matrices. Change the system, or name a "
            f"registered controller (one of {list(REGISTRY)})."
        )
    if isinstance(sys, ct.TransferFunction):
        sys = ct.ss(sys)
    law = lti_controller(sys)
    return ControllerSpec(law.name, "lti", {}, belief, law=law, registered=False)


def _lti_update(t: float, x: Any, u: Any, params: dict[str, Any]) -> np.ndarray:
    return np.asarray(params["lti_A"] @ x + params["lti_B"] @ u, dtype=float)


def _lti_output(t: float, x: Any, u: Any, params: dict[str, Any]) -> np.ndarray:
    y = params["lti_C"] @ x + params["lti_D"] @ u
    return np.asarray(np.clip(y, -params["u_max"], params["u_max"]), dtype=float)


def _clipped(sys: ct.StateSpace, u_max: float) -> ct.InputOutputSystem:
    # an LTI law with the actuator limit: the same matrices (python-control params
    # lti_A..lti_D, read by the update and output functions), the output clipped
    if math.isinf(u_max):
        return sys
    p = {
        "lti_A": np.asarray(sys.A, dtype=float),
        "lti_B": np.asarray(sys.B, dtype=float),
        "lti_C": np.asarray(sys.C, dtype=float),
        "lti_D": np.asarray(sys.D, dtype=float),
        "u_max": u_max,
    }
    if not sys.nstates:  # a static law: python-control refuses states=0 without an update
        return ct.nlsys(None, _lti_output, inputs=_X, outputs=["u"], params=p, name=sys.name)
    return ct.nlsys(
        _lti_update,
        _lti_output,
        inputs=_X,
        outputs=["u"],
        states=sys.nstates,
        params=p,
        name=sys.name,
    )


def lti_block_law(block: Any) -> tuple[ct.StateSpace, float] | None:
    """The LTI law of a controller block of a loop, and its force limit, N.

    The inverse of how :func:`controller_loop` builds an LTI controller's block: a
    ``control.StateSpace`` (no limit) or the clipped block of its matrices (python-control
    params ``lti_A`` .. ``lti_D``, ``u_max``). The law comes back with output ``u`` on
    ``x1..x4`` (:func:`lti_controller`), whatever the block's output is called (``u`` or,
    before an actuator, ``u_demand``).

    Parameters
    ----------
    block : control.InputOutputSystem
        A block.

    Returns
    -------
    (control.StateSpace, float) or None
        None for any other block.

    Examples
    --------
    >>> loop = controller_loop("skyhook", u_max=2000.0)
    >>> law, u_max = lti_block_law(loop.syslist[1])
    >>> float(law.D[0, 1]), u_max
    (-2500.0, 2000.0)
    """
    if len(getattr(block, "output_labels", [])) != 1:
        return None
    if isinstance(block, ct.StateSpace):
        A, B, C, D, lim = block.A, block.B, block.C, block.D, math.inf
    elif getattr(block, "outfcn", None) is _lti_output:
        p = block.params
        A, B, C, D, lim = p["lti_A"], p["lti_B"], p["lti_C"], p["lti_D"], float(p["u_max"])
    else:
        return None
    sys = ct.ss(A, B, C, D, inputs=list(block.input_labels), outputs=["u"], name=block.name)
    try:
        return lti_controller(sys), lim
    except ParameterError:
        return None


def controller_loop(
    controller: Any = "smc-dob",
    *,
    params: QuarterCarParams | None = None,
    belief: QuarterCarParams | None = None,
    values: Mapping[str, Any] | None = None,
    u_max: float = math.inf,
    hardware: Hardware | None = None,
) -> ct.InterconnectedSystem | SampledLoop:
    """The quarter car with a controller, in python-control.

    Parameters
    ----------
    controller : str, (str, dict), Controller, SMCDesign, design object or control.StateSpace
        Any form :func:`resolve_controller` reads: a key of :data:`REGISTRY`, with its
        values, a design, or an LTI system on ``x1..x4`` or named measurements.
    params : QuarterCarParams, optional
        Plant truth (default: Lin & Kanellakopoulos).
    belief : QuarterCarParams, optional
        The plant the controller believes (default: the truth): LQR and H-infinity are
        designed on it; the sliding-mode law uses its ``ms``.
    values : mapping, optional
        The controller's parameter values (validated; defaults fill the rest).
    u_max : float
        Actuator force limit, N.
    hardware : Hardware, optional
        Actuator, sampling and sensors (:mod:`suspension_ctrl.hardware`). Default: ideal
        actuator, continuous control, perfect measurements.

    Returns
    -------
    control.InterconnectedSystem or SampledLoop
        Inputs ``z, zdot``; the plant's outputs and ``u`` (and ``sigma, ehat`` for SMC).
        With an actuator also ``u_demand`` (``u`` is then the applied force). With a
        sample time a :class:`~suspension_ctrl.hardware.SampledLoop` (continuous car and
        actuator, discrete controller), which :func:`~suspension_ctrl.simulate.simulate`
        runs with an explicit zero-order hold. What the loop is (for the compiled engine)
        is read back by :func:`~suspension_ctrl.loops.loop_spec`.

    Examples
    --------
    >>> loop = controller_loop("skyhook", values={"c_sky": 3000.0})
    >>> loop.input_labels, loop.nstates
    (['z', 'zdot'], 4)
    """
    params = lin_kanellakopoulos() if params is None else params
    belief = params if belief is None else belief
    for what, p in (("params", params), ("belief", belief)):
        if not isinstance(p, QuarterCarParams):
            raise ParameterTypeError(
                f"{what} must be a QuarterCarParams (e.g. preset()); received {type(p).__name__}."
            )
    # the force limit is checked here, once, by its declaration (> 0 N or inf)
    u_max = SMC_PARAMS["u_max"].check(u_max)
    hardware = Hardware() if hardware is None else hardware
    if not isinstance(hardware, Hardware):
        raise ParameterTypeError(f"hardware must be a Hardware(...); received {hardware!r}.")
    spec = resolve_controller(controller, values=values, belief=belief)
    if spec.kind == "smc" and spec.design is not None:
        # the engine's encoder applies the same rule (engine.table)
        hardware.sensors.check_surface(spec.design.surface, f"{spec.name}'s surface")
    if not hardware.is_ideal:
        loop = _hardware_loop(spec, params, u_max, hardware)
        if isinstance(loop, SampledLoop):
            return dataclasses.replace(loop, plant=params, law=spec, u_max=u_max)
        return loop
    name = spec.name
    if spec.kind == "smc":
        d = spec.design
        assert d is not None
        return smc_dob_loop(
            params,
            surface=d.surface,
            K=d.K,
            kst=d.kst,
            phi=d.phi,
            gain=d.gain,
            belief=belief,
            u_max=min(u_max, d.u_max),
            observer=spec.observer,
            name=f"{name}_loop",
        )
    if spec.kind == "passive":
        return closed_loop(quarter_car(params), name="passive")
    assert spec.law is not None
    block = _clipped(
        ct.ss(
            spec.law.A,
            spec.law.B,
            spec.law.C,
            spec.law.D,
            inputs=_X,
            outputs=["u"],
            name=name if spec.registered else "ctrl",
        ),
        u_max,
    )
    return closed_loop(
        quarter_car(params), block, name=f"{name}_loop" if spec.registered else "lti_loop"
    )


def digital_law(
    c: Any, values: Mapping[str, Any] | None, belief: QuarterCarParams, u_max: float, ts: float
) -> tuple[dict[str, float], np.ndarray]:
    """The numbers a digital controller runs for ``c``: ``(law, sampled LTI block)``.

    The same numbers the batch engine's design table holds for it (tested equal).

    Parameters
    ----------
    c : Controller, ControllerSpec or any form :func:`resolve_controller` reads
        The controller.
    values : mapping, optional
        Its parameter values.
    belief : QuarterCarParams
        The plant the controller believes (``gm``; LQR and H-infinity are designed on it).
    u_max : float
        Force limit, N.
    ts : float
        Sample time, s (the LTI law is sampled with ZOH at it).

    Returns
    -------
    (dict, numpy.ndarray)
        :data:`~suspension_ctrl.hardware.LAW_KEYS` -> number, and the sampled LTI block
        (zeros for the other laws).

    Examples
    --------
    >>> law, blk = digital_law(controller("skyhook"), None, lin_kanellakopoulos(), 3000.0, 1e-3)
    >>> int(law["use_ctrl"]), float(blk[-3])
    (2, -2500.0)
    """
    spec = resolve_controller(c, values=values, belief=belief)
    law = {
        "use_ctrl": 0.0,
        "kind": 0.0,
        "S": 1.0,
        "b": 0.0,
        "c": 1.0,
        "K": 1.0,
        "kst": 0.0,
        "phi": 1.0,
        "gm": spec.belief.gm,
        "u_max": u_max,
        "l1": 1.0,
        "l3": 0.0,
        "use_obs": 0.0,
        "m3": 0.0,
        "c4": 0.0,
        "gmu": 1.0 / spec.belief.mu,
    }
    blk = np.zeros(1 + LTI_SIZE)
    if spec.kind == "smc":
        d = spec.design
        assert d is not None
        d.surface.input_gain(spec.belief.ms, spec.belief.mu)  # refuses g <= 0
        # the surface's code by its field names (SurfaceCode: the table's columns too)
        law.update({k: float(v) for k, v in d.surface.code._asdict().items()})
        law.update(
            use_ctrl=1.0,
            K=d.K,
            kst=d.kst,
            phi=d.phi,
            u_max=min(u_max, d.u_max),
            l1=d.gain.l1,
            l3=d.gain.l3,
            use_obs=float(spec.observer),
        )
    elif spec.kind == "lti":
        k = spec.law
        assert k is not None
        law["use_ctrl"] = 2.0
        blk = discretise_lti(encode_lti(k.A, k.B, k.C, k.D), ts)
    return law, blk


def _hardware_loop(
    spec: ControllerSpec, params: QuarterCarParams, u_max: float, hw: Hardware
) -> ct.InterconnectedSystem | SampledLoop:
    plant = quarter_car(params)
    d = spec.design
    # u_max bounds the applied force (the hydraulic actuator's relief valves are set to it)
    u_lim = min(u_max, d.u_max) if d is not None else u_max
    acts = actuator_blocks(hw.actuator, u_max=u_lim, cs=params.cs)
    outputs = [*PLANT_OUTPUTS, "u"]
    if hw.sampling is not None:
        parts = [plant, *acts, blocks.wheel_accelerometer(params)]
        cont = ct.interconnect(
            parts, inputs=["u_demand", "z", "zdot"], outputs=[*outputs, "wheel_acc"], name="car"
        )
        law, blk = digital_law(spec, None, spec.belief, u_max, hw.sampling.ts)
        return SampledLoop(cont, digital_controller(law, blk, hw), hw, name=f"{spec.name}_sampled")
    systems: list[Any] = [plant, *acts]
    gm, gmu = spec.belief.gm, 1.0 / spec.belief.mu
    extra: list[str] = []
    if d is not None:
        ctrl = blocks.smc_controller(
            d.surface, K=d.K, kst=d.kst, phi=d.phi, gm=gm, gmu=gmu, u_max=u_lim, estimate=True
        )
        ctrl.update_names(outputs=["u_demand", "sigma"])
        obs = (
            blocks.disturbance_observer(d.surface, d.gain, gm=gm, gmu=gmu)
            if spec.observer
            else blocks.zero_source("ehat", name="no_observer")
        )
        systems += [ctrl, obs]
        extra = ["sigma", "ehat"]
    elif spec.law is not None:
        law = ct.ss(
            spec.law.A, spec.law.B, spec.law.C, spec.law.D, inputs=_X, outputs=["u"], name=spec.name
        )
        blk = _clipped(law, u_max)
        blk = ct.ss(blk) if isinstance(blk, ct.StateSpace) else blk
        blk.update_names(outputs=["u_demand"])
        systems.append(blk)
    else:
        systems.append(blocks.zero_source("u_demand", name="passive"))
    return ct.interconnect(
        systems,
        inputs=["z", "zdot"],
        outputs=[*outputs, "u_demand", *extra],
        name=f"{spec.name}_{hw.actuator.kind}",
    )


assert set(PLANT_STATES) == set(_X)
