"""python-control blocks: plant, sliding-mode controller, disturbance observer, loops.

Every block's update and output functions take ``(t, x, u, params)`` and call the
scalar equations of :mod:`suspension_ctrl.equations`. Parameters share one
python-control namespace, so the plant's truth and the controller's belief carry
distinct names:

=============  ==========================================================  =========
name           meaning                                                     unit
=============  ==========================================================  =========
ms, mu         true sprung / unsprung mass (plant)                         kg
k1s, k2s       true linear / cubic spring stiffness (plant)                N/m, N/m^3
cs             true damper, float or callable cs(t) (plant)                N s/m
kt, ct         true tyre stiffness / damping (plant)                       N/m, N s/m
g              gravitational acceleration (plant)                          m/s^2
gm             controller's believed input gain 1/ms of its belief         1/kg
gmu            controller's believed 1/mu (read by surfaces with c4 != 0)  1/kg
surface        controller's sliding surface (:class:`Surface`)             --
K              reaching gain (eq. 20)                                      1/s
kst            switching gain (eq. 27)                                     m/s^2
phi            boundary-layer width of sat(sigma/phi)                      m/s
u_max          actuator force limit                                        N
gain           observer gain function p(sigma) (:class:`PolynomialGain`)   --
=============  ==========================================================  =========
"""

from __future__ import annotations

import functools
import math
from typing import Any

import control as ct
import numpy as np

from . import equations as eq
from ._validation import ParameterError, ParameterTypeError, check_positive
from .components import DEFAULT_VALUES, check_smc_gains
from .params import QuarterCarParams, lin_kanellakopoulos
from .surfaces import LinearGain, LinearSurface, PolynomialGain, Surface

__all__ = [
    "PLANT_STATES",
    "PLANT_OUTPUTS",
    "quarter_car",
    "linearize",
    "smc_controller",
    "disturbance_observer",
    "closed_loop",
    "smc_dob_loop",
    "passive_loop",
    "wheel_accelerometer",
    "zero_source",
    "block_kind",
    "DEFAULT_VALUES",
]

PLANT_STATES = ["x1", "x2", "x3", "x4"]
PLANT_OUTPUTS = ["x1", "x2", "x3", "x4", "body_acc", "susp_travel", "tyre_force"]


@functools.lru_cache(maxsize=256)
def _statics(
    ms: float, mu: float, k1s: float, k2s: float, kt: float, g: float
) -> tuple[float, float]:
    p = QuarterCarParams(ms=ms, mu=mu, k1s=k1s, k2s=k2s, kt=kt, g=g)
    return p.delta0, p.x_ur


def _plant_args(t: float, params: dict[str, Any]) -> tuple[float, ...]:
    ms, mu, k1s, k2s = params["ms"], params["mu"], params["k1s"], params["k2s"]
    kt, ctyre, g = params["kt"], params["ct"], params["g"]
    cs = params["cs"]
    cs = float(cs(t)) if callable(cs) else float(cs)
    delta0, xur = _statics(ms, mu, k1s, k2s, kt, g)
    # the contact options of equations.plant_rhs (a params dict without them, e.g. one
    # written before they existed, is today's plant)
    lift = 1.0 if params.get("unilateral_tyre", False) else 0.0
    tmax = float(params.get("travel_max", math.inf))
    k_stop, k3_stop = float(params.get("k_stop", 0.0)), float(params.get("k3_stop", 0.0))
    return (cs, ms, mu, k1s, k2s, kt, ctyre, g, delta0, xur, lift, tmax, k_stop, k3_stop)


def _plant_update(t: float, x: Any, u: Any, params: dict[str, Any]) -> np.ndarray:
    return np.array(eq.plant_rhs(x[0], x[1], x[2], x[3], u[0], u[1], u[2], *_plant_args(t, params)))


def _plant_output(t: float, x: Any, u: Any, params: dict[str, Any]) -> np.ndarray:
    extra = eq.plant_outputs(x[0], x[1], x[2], x[3], u[0], u[1], u[2], *_plant_args(t, params))
    return np.array([x[0], x[1], x[2], x[3], *extra])


def _check_params(params: Any) -> QuarterCarParams:
    if not isinstance(params, QuarterCarParams):
        raise ParameterTypeError(
            f"params must be a QuarterCarParams; received {type(params).__name__}. "
            "Build one with QuarterCarParams(...) or suspension_ctrl.preset(name)."
        )
    return params


def quarter_car(
    params: QuarterCarParams | None = None, *, linear: bool = False, name: str = "plant"
) -> ct.NonlinearIOSystem | ct.StateSpace:
    """The nonlinear quarter car of eqs. (1)-(2) in the state form of eq. (5).

    Parameters
    ----------
    params : QuarterCarParams, optional
        Plant truth (default: :func:`~suspension_ctrl.params.lin_kanellakopoulos`).
    linear : bool
        If True, return :func:`linearize` of the plant instead.
    name : str
        System name.

    Returns
    -------
    control.NonlinearIOSystem
        States ``x1..x4`` (m, m/s, m, m/s), inputs ``u`` (N), ``z`` (m), ``zdot`` (m/s),
        outputs ``x1..x4``, ``body_acc`` (m/s^2), ``susp_travel`` (m),
        ``tyre_force`` (N, dynamic part). ``x = 0`` is the static equilibrium.

    Examples
    --------
    >>> import numpy as np
    >>> plant = quarter_car()
    >>> np.allclose(plant.dynamics(0.0, np.zeros(4), np.zeros(3)), 0.0)
    True
    """
    params = lin_kanellakopoulos() if params is None else _check_params(params)
    if linear:
        return linearize(params, name=name)
    return ct.nlsys(
        _plant_update,
        _plant_output,
        inputs=["u", "z", "zdot"],
        outputs=PLANT_OUTPUTS,
        states=PLANT_STATES,
        params=params.as_dict(),
        name=name,
    )


def linearize(params: QuarterCarParams | None = None, *, name: str = "plant") -> ct.StateSpace:
    """Linearise the quarter car at its static equilibrium ``x = 0, u = z = zdot = 0``.

    Uses :func:`control.linearize`; a time-varying damper is taken at its mean ``c0``
    and the cubic spring at its tangent stiffness ``k1s + 3 k2s delta0^2``.

    Parameters
    ----------
    params : QuarterCarParams, optional
        Plant truth (default: the Lin & Kanellakopoulos preset).
    name : str
        System name.

    Returns
    -------
    control.StateSpace
        Same state, input and output names as :func:`quarter_car`.

    Examples
    --------
    >>> sys = linearize()
    >>> sys.A.shape, sys.input_labels
    ((4, 4), ['u', 'z', 'zdot'])
    """
    params = lin_kanellakopoulos() if params is None else _check_params(params)
    nl = quarter_car(params, name=name)
    mean_cs = params.damper.c0 if callable(params.cs) else params.cs
    lin = ct.linearize(
        nl, np.zeros(4), np.zeros(3), params={"cs": mean_cs}, copy_names=True, name=name
    )
    return lin


def _states(surface: Surface, u: Any) -> tuple[float, float, float, float, int]:
    """``x1..x4`` from a block's inputs (the surface's :attr:`~Surface.states` first; a
    paper surface reads no ``x3, x4``: its weights are 0) and the next input's index."""
    n = len(surface.states)
    if n == 2:
        return float(u[0]), float(u[1]), 0.0, 0.0, 2
    return float(u[0]), float(u[1]), float(u[2]), float(u[3]), 4


def _smc_output(t: float, x: Any, u: Any, params: dict[str, Any]) -> np.ndarray:
    surface = params["surface"]
    x1, x2, x3, x4, n = _states(surface, u)
    ehat = u[n] if len(u) > n else 0.0
    kind, S, b, c, m3, c4 = surface.code
    force, sigma = eq.smc_force(
        x1,
        x2,
        x3,
        x4,
        ehat,
        kind,
        S,
        b,
        c,
        m3,
        c4,
        params["K"],
        params["kst"],
        params["phi"],
        eq.surface_gain(params["gm"], params["gmu"], surface.c4),
        params["u_max"],
    )
    return np.array([force, sigma])


def _check_surface(surface: Any) -> Surface:
    if isinstance(surface, (int, float)) and not isinstance(surface, bool):
        return LinearSurface(float(surface))
    if not isinstance(surface, Surface):
        raise ParameterTypeError(
            f"surface must be a Surface (e.g. LinearSurface(S)) or a slope S in 1/s; "
            f"received {surface!r}."
        )
    return surface


def _check_gains(owner: str, surface: Surface, gm: float, gmu: float) -> tuple[float, float]:
    gm = check_positive(f"{owner} gm", gm, unit="1/kg", fix="gm is 1/ms of the belief, e.g. 1/290.")
    gmu = check_positive(
        f"{owner} gmu", gmu, unit="1/kg", fix="gmu is 1/mu of the belief, e.g. 1/59."
    )
    surface.input_gain(1.0 / gm, 1.0 / gmu)  # refuses a surface the force cannot steer
    return gm, gmu


def smc_controller(
    surface: Surface | float = DEFAULT_VALUES["S"],
    *,
    K: float = DEFAULT_VALUES["K"],
    kst: float = DEFAULT_VALUES["kst"],
    phi: float = DEFAULT_VALUES["phi"],
    gm: float = 1.0 / 290.0,
    gmu: float = 1.0 / 59.0,
    u_max: float = math.inf,
    estimate: bool = True,
    name: str = "smc",
) -> ct.NonlinearIOSystem:
    """Sliding-mode controller (eqs. 13, 20, 22, 26, 27 with the 1/gm erratum).

    With the paper's surfaces it measures only ``x1`` and ``x2`` (the paper's premise);
    a surface on the wheel's states (:attr:`~suspension_ctrl.surfaces.Surface.states`)
    reads ``x1..x4``. It uses only the believed input gain ``gm - c4 gmu`` of ``sigma``
    (:func:`~suspension_ctrl.equations.surface_gain`).

    Parameters
    ----------
    surface : Surface or float
        Sliding surface; a float ``S`` (1/s) means ``LinearSurface(S)``.
    K : float
        Reaching gain, 1/s (> 0).
    kst : float
        Switching gain, m/s^2 (>= 0).
    phi : float
        Boundary-layer width, m/s (> 0).
    gm : float
        Believed input gain ``1/ms`` of the belief, 1/kg (> 0).
    gmu : float
        ``1/mu`` of the belief, 1/kg (> 0); read by a surface with ``c4 != 0``.
    u_max : float
        Actuator force limit, N (> 0, ``inf`` for none).
    estimate : bool
        If True the block has an input ``ehat`` (m/s^2) from an observer.
    name : str
        System name.

    Returns
    -------
    control.NonlinearIOSystem
        Static block, inputs the surface's states (``x1, x2`` or ``x1..x4``) ``[, ehat]``,
        outputs ``u`` (N), ``sigma`` (m/s).

    Raises
    ------
    ParameterError
        If the surface's input gain ``gm - c4 gmu`` is not positive.

    Examples
    --------
    >>> ctrl = smc_controller(LinearSurface(5.0), K=15.0, gm=1 / 290)
    >>> ctrl.input_labels, ctrl.output_labels
    (['x1', 'x2', 'ehat'], ['u', 'sigma'])
    """
    K, kst, phi = check_smc_gains("smc_controller", K, kst, phi)
    surf = _check_surface(surface)
    gm, gmu = _check_gains("smc_controller", surf, gm, gmu)
    p = {
        "surface": surf,
        "K": K,
        "kst": kst,
        "phi": phi,
        "gm": gm,
        "gmu": gmu,
        "u_max": _check_umax(u_max),
    }
    inputs = [*surf.states, "ehat"] if estimate else list(surf.states)
    return ct.nlsys(None, _smc_output, inputs=inputs, outputs=["u", "sigma"], params=p, name=name)


def _check_umax(u_max: float) -> float:
    if u_max == math.inf:
        return math.inf
    return check_positive("u_max", u_max, unit="N", fix="Use inf (math.inf) for no force limit.")


def _observer_update(t: float, x: Any, u: Any, params: dict[str, Any]) -> np.ndarray:
    surface = params["surface"]
    x1, x2, x3, x4, n = _states(surface, u)
    l1, l3 = params["gain"].code
    gs = eq.surface_gain(params["gm"], params["gmu"], surface.c4)
    kind, S, b, c, m3, c4 = surface.code
    rate = eq.observer_rate(x1, x2, x3, x4, x[0], u[n], kind, S, b, c, m3, c4, l1, l3, gs)
    return np.array([rate])


def _observer_output(t: float, x: Any, u: Any, params: dict[str, Any]) -> np.ndarray:
    surface = params["surface"]
    x1, x2, x3, x4, _n = _states(surface, u)
    l1, l3 = params["gain"].code
    kind, S, b, c, m3, c4 = surface.code
    return np.array([eq.observer_estimate(x1, x2, x3, x4, x[0], kind, S, b, c, m3, c4, l1, l3)])


def disturbance_observer(
    surface: Surface | float = DEFAULT_VALUES["S"],
    gain: PolynomialGain | float = DEFAULT_VALUES["L"],
    *,
    gm: float = 1.0 / 290.0,
    gmu: float = 1.0 / 59.0,
    name: str = "dob",
) -> ct.NonlinearIOSystem:
    """Disturbance observer of eqs. (29)-(33), corrected to use the applied force.

    ``ehat = dhat + p(sigma)``, ``dhat' = -p'(sigma)(kappa + ehat + g u)`` with ``kappa``
    the kinematic part of ``sigma'`` (``s'(x1) x2`` for the paper's surfaces), ``g = gm -
    c4 gmu`` the surface's input gain and ``u`` the force actually applied, so that
    ``ehat' = p'(sigma) (e - ehat)`` holds with the switching term and any actuator
    clipping.

    Parameters
    ----------
    surface : Surface or float
        The controller's sliding surface (a float ``S`` in 1/s means linear).
    gain : PolynomialGain or float
        ``p(sigma)``; a float ``L`` (1/s) means ``LinearGain(L)``.
    gm : float
        Nominal input gain ``1/ms``, 1/kg (> 0).
    gmu : float
        Nominal ``1/mu``, 1/kg (> 0); read by a surface with ``c4 != 0``.
    name : str
        System name.

    Returns
    -------
    control.NonlinearIOSystem
        State ``dhat`` (m/s^2), inputs the surface's states (``x1, x2`` or ``x1..x4``)
        and ``u``, output ``ehat`` (m/s^2).

    Examples
    --------
    >>> dob = disturbance_observer(5.0, 50.0)
    >>> dob.state_labels, dob.output_labels
    (['dhat'], ['ehat'])
    """
    if isinstance(gain, (int, float)) and not isinstance(gain, bool):
        gain = LinearGain(float(gain))
    if not isinstance(gain, PolynomialGain):
        raise ParameterTypeError(
            f"gain must be a PolynomialGain (e.g. LinearGain(L)) or a float L in 1/s; "
            f"received {gain!r}."
        )
    surf = _check_surface(surface)
    gm, gmu = _check_gains("disturbance_observer", surf, gm, gmu)
    p = {"surface": surf, "gain": gain, "gm": gm, "gmu": gmu}
    return ct.nlsys(
        _observer_update,
        _observer_output,
        inputs=[*surf.states, "u"],
        outputs=["ehat"],
        states=["dhat"],
        params=p,
        name=name,
    )


def closed_loop(
    plant: ct.NonlinearIOSystem,
    controller: ct.NonlinearIOSystem | None = None,
    observer: ct.NonlinearIOSystem | None = None,
    *,
    name: str = "loop",
) -> ct.InterconnectedSystem:
    """Join plant, controller and observer with :func:`control.interconnect`.

    Parameters
    ----------
    plant : control.NonlinearIOSystem
        From :func:`quarter_car`.
    controller : control.InputOutputSystem, optional
        From :func:`smc_controller`, or any block with output ``u`` whose inputs are
        plant outputs (e.g. a state feedback on ``x1..x4``, see
        :mod:`suspension_ctrl.controllers`). None: the passive car (``u = 0``).
    observer : control.NonlinearIOSystem, optional
        From :func:`disturbance_observer`. None with a controller: "SMC without
        observer" (``ehat = 0``).
    name : str
        System name.

    Returns
    -------
    control.InterconnectedSystem
        Inputs ``z`` (m), ``zdot`` (m/s). Outputs: the plant's, ``u`` (N) and, with a
        controller, ``sigma`` (m/s) and ``ehat`` (m/s^2). A plain python-control system:
        :func:`~suspension_ctrl.loops.loop_spec` reads what it is from its public
        ``syslist`` and ``params`` (the compiled engine runs it when it recognises it).
        The true lumped uncertainty of eq. (17) is recoverable as
        ``e = body_acc - gm u``; :func:`simulate` adds it and ``e_tilde = e - ehat`` to
        its responses.

    Examples
    --------
    >>> loop = closed_loop(quarter_car())
    >>> loop.input_labels
    ['z', 'zdot']
    """
    if not isinstance(plant, ct.NonlinearIOSystem) or "u" not in plant.input_labels:
        raise ParameterTypeError(
            f"plant must be the NonlinearIOSystem from quarter_car(); received {plant!r}."
        )
    if observer is not None and controller is None:
        raise ParameterError(
            "an observer was given without a controller; the observer's estimate has no "
            "use in a passive car. Pass controller=smc_controller(...) or drop the observer."
        )
    outputs = list(PLANT_OUTPUTS) + ["u"]
    if controller is None:
        zero = zero_source("u", name="passive")
        return ct.interconnect([plant, zero], inputs=["z", "zdot"], outputs=outputs, name=name)
    systems = [plant, controller]
    if "ehat" in controller.input_labels:
        if observer is None:
            systems.append(zero_source("ehat", name="no_observer"))
        else:
            systems.append(observer)
    elif observer is not None:
        raise ParameterError(
            "the controller was built with estimate=False, so it ignores the observer. "
            "Build it with smc_controller(..., estimate=True)."
        )
    if "u" not in controller.output_labels:
        raise ParameterError(
            f"the controller must have an output 'u' (N); it has "
            f"{list(controller.output_labels)}. Name it with outputs=['u']."
        )
    # the SMC's own signals, where the controller has them
    outputs += [
        k
        for k in ("sigma", "ehat")
        if k in controller.output_labels or any(k in b.output_labels for b in systems[2:])
    ]
    return ct.interconnect(systems, inputs=["z", "zdot"], outputs=outputs, name=name)


def _zero_output(t: float, x: Any, u: Any, params: dict[str, Any]) -> np.ndarray:
    return np.zeros(1)


def zero_source(output: str, *, name: str) -> ct.NonlinearIOSystem:
    """A static block without inputs whose one output ``output`` is 0.

    The passive car's force (``u = 0``) and the "SMC without observer" estimate
    (``ehat = 0``) in a loop; :func:`block_kind` knows it as ``"zero"``.

    Parameters
    ----------
    output : str
        Output name.
    name : str
        Block name.

    Examples
    --------
    >>> z = zero_source("ehat", name="no_observer")
    >>> z.output_labels, block_kind(z)
    (['ehat'], 'zero')
    """
    return ct.nlsys(None, _zero_output, inputs=0, outputs=[output], name=name)


#: The toolbox's blocks by the function that defines them: (update, output) -> kind.
_KINDS = {
    "plant": ("_plant_update", "_plant_output"),
    "smc": (None, "_smc_output"),
    "dob": ("_observer_update", None),
    "zero": (None, "_zero_output"),
}


def block_kind(block: Any) -> str | None:
    """Which block of this module ``block`` is: ``"plant"``, ``"smc"``, ``"dob"``, ``"zero"``.

    Known by its update or output function (python-control's public ``updfcn`` and
    ``outfcn``), so it holds for copies and for blocks inside any interconnect.

    Parameters
    ----------
    block : control.InputOutputSystem
        A block.

    Returns
    -------
    str or None
        None for a block not built here.

    Examples
    --------
    >>> block_kind(quarter_car()), block_kind(smc_controller()), block_kind(linearize())
    ('plant', 'smc', None)
    """
    upd, out = getattr(block, "updfcn", None), getattr(block, "outfcn", None)
    for kind, (u_name, o_name) in _KINDS.items():
        if (u_name is None or upd is globals()[u_name]) and (
            o_name is None or out is globals()[o_name]
        ):
            return kind
    return None


def smc_dob_loop(
    params: QuarterCarParams | None = None,
    *,
    S: float | None = None,
    K: float | None = None,
    L: float | None = None,
    kst: float | None = None,
    phi: float | None = None,
    surface: Surface | None = None,
    gain: PolynomialGain | None = None,
    belief: QuarterCarParams | None = None,
    u_max: float = math.inf,
    observer: bool = True,
    name: str = "smc_dob",
) -> ct.InterconnectedSystem:
    """The paper's loop in one call: quarter car + SMC + disturbance observer.

    Parameters
    ----------
    params : QuarterCarParams, optional
        Plant truth (default: Lin & Kanellakopoulos preset).
    S, K, L, kst, phi : float, optional
        Surface slope (1/s), reaching gain (1/s), observer gain (1/s), switching gain
        (m/s^2), boundary layer (m/s). Defaults: :data:`DEFAULT_VALUES`.
    surface : Surface, optional
        A surface object, overriding ``S``.
    gain : PolynomialGain, optional
        An observer gain object, overriding ``L``.
    belief : QuarterCarParams, optional
        The plant the controller believes; only its masses are used (``gm = 1/ms``, and
        ``gmu = 1/mu`` for a surface with ``c4 != 0``). Default: the truth.
    u_max : float
        Actuator force limit, N.
    observer : bool
        False gives the "SMC without observer" ablation.
    name : str
        System name.

    Returns
    -------
    control.InterconnectedSystem
        As :func:`closed_loop`; :func:`~suspension_ctrl.loops.loop_spec` reads it back
        (what :func:`~suspension_ctrl.simulate.simulate` runs compiled).

    Examples
    --------
    >>> loop = smc_dob_loop()
    >>> loop.nstates
    5
    """
    params = lin_kanellakopoulos() if params is None else _check_params(params)
    belief = params if belief is None else _check_params(belief)
    d = DEFAULT_VALUES
    if surface is not None and S is not None:
        raise ParameterError(
            "pass either S or surface, not both; S is the slope of a LinearSurface."
        )
    if gain is not None and L is not None:
        raise ParameterError("pass either L or gain, not both; L is the slope of a LinearGain.")
    surf = surface if surface is not None else LinearSurface(d["S"] if S is None else S)
    gobj = gain if gain is not None else LinearGain(d["L"] if L is None else L)
    gm, gmu = belief.gm, 1.0 / belief.mu
    ctrl = smc_controller(
        surf,
        K=d["K"] if K is None else K,
        kst=d["kst"] if kst is None else kst,
        phi=d["phi"] if phi is None else phi,
        gm=gm,
        gmu=gmu,
        u_max=u_max,
        estimate=True,
    )
    dob = disturbance_observer(surf, gobj, gm=gm, gmu=gmu) if observer else None
    return closed_loop(quarter_car(params), ctrl, dob, name=name)


def passive_loop(
    params: QuarterCarParams | None = None, *, name: str = "passive"
) -> ct.InterconnectedSystem:
    """The passive quarter car (``u = 0``) as a loop with inputs ``z, zdot``.

    Parameters
    ----------
    params : QuarterCarParams, optional
        Plant truth (default: Lin & Kanellakopoulos preset).
    name : str
        System name.

    Returns
    -------
    control.InterconnectedSystem
        As :func:`closed_loop`.

    Examples
    --------
    >>> passive_loop().nstates
    4
    """
    params = lin_kanellakopoulos() if params is None else _check_params(params)
    return closed_loop(quarter_car(params), name=name)


def _wheel_acc_output(t: float, x: Any, u: Any, params: dict[str, Any]) -> np.ndarray:
    return np.array(
        [eq.plant_rhs(u[0], u[1], u[2], u[3], u[4], u[5], u[6], *_plant_args(t, params))[3]]
    )


def wheel_accelerometer(
    params: QuarterCarParams | None = None, *, name: str = "wheel_accelerometer"
) -> ct.NonlinearIOSystem:
    """The wheel's true acceleration ``x4'`` (m/s^2) from the plant's states and inputs.

    A static block with the plant's own parameters (the same equation,
    :func:`~suspension_ctrl.equations.plant_rhs`), for the sensors of a digital controller.

    Parameters
    ----------
    params : QuarterCarParams, optional
        Plant truth (default preset).
    name : str
        System name.

    Examples
    --------
    >>> import numpy as np
    >>> acc = wheel_accelerometer()
    >>> abs(float(acc.output(0.0, [], np.zeros(7))[0])) < 1e-12   # at rest
    True
    """
    params = lin_kanellakopoulos() if params is None else _check_params(params)
    return ct.nlsys(
        None,
        _wheel_acc_output,
        inputs=["x1", "x2", "x3", "x4", "u", "z", "zdot"],
        outputs=["wheel_acc"],
        params=params.as_dict(),
        name=name,
    )


#: Deprecated names (one release): old -> new; each use warns (:mod:`._deprecation`).
_RENAMED = {"DEFAULT_GAINS": "DEFAULT_VALUES"}


def __getattr__(name: str) -> Any:
    from ._deprecation import renamed_attribute

    return renamed_attribute(__name__, name, _RENAMED, globals())
