"""python-control blocks of the half car and the full car, and their linear models.

The plants of :mod:`suspension_ctrl.vehicle_params` as named ``NonlinearIOSystem`` blocks
whose update and output functions call the scalar equations of
:mod:`suspension_ctrl.equations` (:func:`~suspension_ctrl.equations.half_car_rhs`,
:func:`~suspension_ctrl.equations.full_car_rhs`), built on the quarter car's corner
(:func:`~suspension_ctrl.equations.corner_rhs`). States are measured from the static
equilibrium (``x = 0`` at rest, as the quarter car's), in ISO 8855 axes: positive pitch
lowers the front, positive roll raises the left side.

Signals (corners ``f, r`` of the half car, ``fl, fr, rl, rr`` of the full car):

=================  ========================================================  =======
name               meaning                                                   unit
=================  ========================================================  =======
heave, heave_vel   the CG's height and velocity                              m, m/s
pitch, pitch_vel   pitch angle and rate                                      rad, rad/s
roll, roll_vel     roll angle and rate (full car)                            rad, rad/s
x3_c, x4_c         wheel height and velocity of corner ``c``                 m, m/s
u_c                actuator force of corner ``c`` (input)                    N
zr_c, zrdot_c      road height and rate under corner ``c`` (inputs)          m, m/s
heave_acc ...      heave, pitch, roll accelerations                          m/s^2, rad/s^2
seat_acc           vertical acceleration at the seat (``seat_x, seat_y``)    m/s^2
x1_c, x2_c         body height and velocity at corner ``c`` (the quarter     m, m/s
                   car's ``x1, x2`` of that corner)
body_acc_c         body acceleration at corner ``c``                         m/s^2
susp_travel_c      ``x1_c - x3_c``                                           m
tyre_force_c       dynamic tyre force (0 at rest)                            N
tyre_defl_c        ``x3_c - zr_c``                                           m
=================  ========================================================  =======

A road plugs in per wheel: the rear wheels see the front's road ``L/v`` later (``L = a +
b`` the wheelbase, ``v`` the speed). A quarter-car block works on a corner by its signal
names: :func:`~suspension_ctrl.blocks.smc_controller` and its observer, designed on the
corner's quarter car (:meth:`~suspension_ctrl.vehicle_params.HalfCarParams.corner`), read
``x1_f, x2_f`` and drive ``u_f`` through ``control.interconnect``'s ``connections``. Pass
``params={}`` to it: python-control merges every block's ``params`` into one namespace
(the last block's ``gm`` would be both corners'), an empty global dict keeps each block's
own (tests/test_half_car.py: per-corner SMC + DOB on the decoupled half car is the
paper's loop on each corner's quarter car).

The batch engine does not run these plants yet. The equations are ready for it: scalar
``register_jitable`` functions on arrays and float tuples
(:func:`~suspension_ctrl.equations.half_car_rhs`, ``full_car_rhs`` and their outputs,
tests/test_half_car.py compiles them); a lane would hold the 8 or 14 states of a design,
its :data:`~suspension_ctrl.equations.CornerTuple` per axle and body tuple as table
columns, read the rear road at ``t - L/v`` and run a quarter-car law per corner on that
corner's ``x1..x4``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

import control as ct
import numpy as np

from . import equations as eq
from ._validation import ParameterError, ParameterTypeError
from .vehicle_params import FullCarParams, HalfCarParams, _car_params

__all__ = [
    "HALF_CAR_CORNERS",
    "FULL_CAR_CORNERS",
    "HALF_CAR_STATES",
    "HALF_CAR_INPUTS",
    "HALF_CAR_OUTPUTS",
    "FULL_CAR_STATES",
    "FULL_CAR_INPUTS",
    "FULL_CAR_OUTPUTS",
    "half_car",
    "full_car",
    "linearize",
]

HALF_CAR_CORNERS = ("f", "r")
FULL_CAR_CORNERS = ("fl", "fr", "rl", "rr")
_CORNER_SIGNALS = ("x1", "x2", "body_acc", "susp_travel", "tyre_force", "tyre_defl")


def _per_corner(names: tuple[str, ...], corners: tuple[str, ...]) -> list[str]:
    return [f"{n}_{c}" for c in corners for n in names]


def _signals(
    modes: tuple[str, ...], corners: tuple[str, ...]
) -> tuple[list[str], list[str], list[str]]:
    # (states, inputs, outputs) of a car whose body moves in modes (heave, pitch[, roll]):
    # each mode's position and rate, then each corner's wheel; the outputs are the states,
    # each mode's acceleration, the seat's, then each corner's signals
    states = [
        *(f"{m}{k}" for m in modes for k in ("", "_vel")),
        *_per_corner(("x3", "x4"), corners),
    ]
    inputs = [f"{k}_{c}" for k in ("u", "zr", "zrdot") for c in corners]
    outputs = [
        *states,
        *(f"{m}_acc" for m in modes),
        "seat_acc",
        *_per_corner(_CORNER_SIGNALS, corners),
    ]
    return states, inputs, outputs


HALF_CAR_STATES, HALF_CAR_INPUTS, HALF_CAR_OUTPUTS = _signals(("heave", "pitch"), HALF_CAR_CORNERS)
FULL_CAR_STATES, FULL_CAR_INPUTS, FULL_CAR_OUTPUTS = _signals(
    ("heave", "pitch", "roll"), FULL_CAR_CORNERS
)


def _cs(cs: Any, t: float) -> float:
    return float(cs(t)) if callable(cs) else float(cs)


# half_car_rhs's arguments: x, the six inputs, the two dampers, body, front and rear
_HalfArgs = tuple[Any, Any, Any, Any, Any, Any, Any, float, float, Any, Any, Any]
# full_car_rhs's: x, the corners' u, z, zdot and cs, body, front and rear
_FullArgs = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, Any, Any, Any]


def _half_args(t: float, x: Any, u: Any, params: dict[str, Any]) -> _HalfArgs:
    # the arguments half_car_rhs and half_car_outputs share (the outputs add the seat)
    return (
        x,
        u[0],
        u[1],
        u[2],
        u[3],
        u[4],
        u[5],
        _cs(params["cs_f"], t),
        _cs(params["cs_r"], t),
        params["body"],
        params["front"],
        params["rear"],
    )


def _half_update(t: float, x: Any, u: Any, params: dict[str, Any]) -> np.ndarray:
    return np.array(eq.half_car_rhs(*_half_args(t, x, u, params)))


def _half_output(t: float, x: Any, u: Any, params: dict[str, Any]) -> np.ndarray:
    extra = eq.half_car_outputs(*_half_args(t, x, u, params), params["seat_x"])
    return np.concatenate([np.asarray(x, dtype=float), extra])


def _full_args(t: float, x: Any, u: Any, params: dict[str, Any]) -> _FullArgs:
    # the arguments full_car_rhs and full_car_outputs share: the corners' inputs and
    # dampers as arrays (fl, fr, rl, rr), an axle's damper on both its corners
    u = np.asarray(u, dtype=float)
    f, r = _cs(params["cs_f"], t), _cs(params["cs_r"], t)
    return (
        np.asarray(x, dtype=float),
        u[0:4],
        u[4:8],
        u[8:12],
        np.array([f, f, r, r]),
        params["body"],
        params["front"],
        params["rear"],
    )


def _full_update(t: float, x: Any, u: Any, params: dict[str, Any]) -> np.ndarray:
    return np.array(eq.full_car_rhs(*_full_args(t, x, u, params)))


def _full_output(t: float, x: Any, u: Any, params: dict[str, Any]) -> np.ndarray:
    extra = eq.full_car_outputs(*_full_args(t, x, u, params), params["seat_x"], params["seat_y"])
    return np.concatenate([np.asarray(x, dtype=float), extra])


def _block_params(p: HalfCarParams | FullCarParams) -> dict[str, Any]:
    front, rear = p.corner_tuples()
    out: dict[str, Any] = {
        "body": p.body,
        "front": front,
        "rear": rear,
        "cs_f": p.front.cs,
        "cs_r": p.rear.cs,
        "seat_x": p.seat_x,
    }
    if isinstance(p, FullCarParams):
        out["seat_y"] = p.seat_y
    return out


class _Car(NamedTuple):
    # what differs between the half and the full car's blocks: one builder serves both
    cls: type[HalfCarParams] | type[FullCarParams]
    update: Callable[..., np.ndarray]
    output: Callable[..., np.ndarray]
    states: list[str]
    inputs: list[str]
    outputs: list[str]
    corners: tuple[str, ...]


_HALF = _Car(
    HalfCarParams,
    _half_update,
    _half_output,
    HALF_CAR_STATES,
    HALF_CAR_INPUTS,
    HALF_CAR_OUTPUTS,
    HALF_CAR_CORNERS,
)
_FULL = _Car(
    FullCarParams,
    _full_update,
    _full_output,
    FULL_CAR_STATES,
    FULL_CAR_INPUTS,
    FULL_CAR_OUTPUTS,
    FULL_CAR_CORNERS,
)


def _car_block(car: _Car, params: Any, fn: str, name: str) -> ct.NonlinearIOSystem:
    # the block of half_car / full_car (fn, for the message), params checked
    p = _car_params(params, fn, (car.cls,))
    return ct.nlsys(
        car.update,
        car.output,
        inputs=car.inputs,
        outputs=car.outputs,
        states=car.states,
        params=_block_params(p),
        name=name,
    )


def half_car(
    params: HalfCarParams | None = None, *, name: str = "half_car"
) -> ct.NonlinearIOSystem:
    """The nonlinear half car (4 DOF) as a named python-control block.

    Parameters
    ----------
    params : HalfCarParams, optional
        Plant truth (default :func:`~suspension_ctrl.vehicle_params.mathworks_half_car`).
    name : str
        System name.

    Returns
    -------
    control.NonlinearIOSystem
        States :data:`HALF_CAR_STATES`, inputs :data:`HALF_CAR_INPUTS` (``u_f, u_r`` N,
        ``zr_f, zr_r`` m, ``zrdot_f, zrdot_r`` m/s), outputs :data:`HALF_CAR_OUTPUTS`.
        ``x = 0`` is the static equilibrium.

    Raises
    ------
    ParameterTypeError
        ``params`` is not a :class:`~suspension_ctrl.vehicle_params.HalfCarParams`.

    Examples
    --------
    >>> import numpy as np
    >>> sys = half_car()
    >>> sys.nstates, sys.input_labels[:2]
    (8, ['u_f', 'u_r'])
    >>> bool(np.abs(sys.dynamics(0.0, np.zeros(8), np.zeros(6))).max() < 1e-12)   # at rest
    True
    """
    return _car_block(_HALF, params, "half_car", name)


def full_car(
    params: FullCarParams | None = None, *, name: str = "full_car"
) -> ct.NonlinearIOSystem:
    """The nonlinear full car (7 DOF) as a named python-control block.

    Parameters
    ----------
    params : FullCarParams, optional
        Plant truth (default :func:`~suspension_ctrl.vehicle_params.mathworks_full_car`).
    name : str
        System name.

    Returns
    -------
    control.NonlinearIOSystem
        States :data:`FULL_CAR_STATES`, inputs :data:`FULL_CAR_INPUTS` (forces N, road
        heights m, rates m/s, corners fl, fr, rl, rr), outputs :data:`FULL_CAR_OUTPUTS`.

    Raises
    ------
    ParameterTypeError
        ``params`` is not a :class:`~suspension_ctrl.vehicle_params.FullCarParams`.

    Examples
    --------
    >>> import numpy as np
    >>> sys = full_car()
    >>> sys.nstates, sys.ninputs, "roll_acc" in sys.output_labels
    (14, 12, True)
    >>> bool(np.abs(sys.dynamics(0.0, np.zeros(14), np.zeros(12))).max() < 1e-12)
    True
    """
    return _car_block(_FULL, params, "full_car", name)


def _mean(cs: Any) -> float:
    # a drifting damper at its mean, as the quarter car's linearize takes it
    c0 = getattr(cs, "c0", None)
    if c0 is not None:
        return float(c0)
    if callable(cs):
        raise ParameterTypeError(
            f"linearize needs a float or DamperVariation damper; received {cs!r}. "
            "Express the variation as DamperVariation(c0, amplitude, freq)."
        )
    return float(cs)


def _linearize_at_rest(p: HalfCarParams | FullCarParams, name: str, eps: float) -> ct.StateSpace:
    car = _HALF if isinstance(p, HalfCarParams) else _FULL
    bp = _block_params(p)
    bp["cs_f"], bp["cs_r"] = _mean(p.front.cs), _mean(p.rear.cs)
    upd, out = car.update, car.output
    states, inputs, outputs = car.states, car.inputs, car.outputs
    n, m = len(states), len(inputs)
    x0, u0 = np.zeros(n), np.zeros(m)
    cols_x: list[tuple[np.ndarray, np.ndarray]] = []
    cols_u: list[tuple[np.ndarray, np.ndarray]] = []
    # central differences: python-control's linearize is one-sided (error O(eps) from the
    # cubic spring's curvature, which couples heave and pitch by ~1e-5 of the stiffness);
    # central differences of the cubic spring are exact up to k2s eps^2 and rounding
    n_force = len(car.corners)
    for k in range(n + m):
        dx, du = np.zeros(n), np.zeros(m)
        # the forces (N) by eps * 1e6 (1 N): they enter linearly, so the step costs no
        # accuracy, and a micro-newton would be lost in the rounding of kN forces
        step = eps * 1e6 if n <= k < n + n_force else eps
        (dx if k < n else du)[k if k < n else k - n] = step
        f = (upd(0.0, x0 + dx, u0 + du, bp) - upd(0.0, x0 - dx, u0 - du, bp)) / (2 * step)
        h = (out(0.0, x0 + dx, u0 + du, bp) - out(0.0, x0 - dx, u0 - du, bp)) / (2 * step)
        (cols_x if k < n else cols_u).append((f, h))
    A = np.column_stack([c[0] for c in cols_x])
    C = np.column_stack([c[1] for c in cols_x])
    B = np.column_stack([c[0] for c in cols_u])
    D = np.column_stack([c[1] for c in cols_u])
    return ct.ss(A, B, C, D, states=states, inputs=inputs, outputs=outputs, name=name)


def linearize(
    params: HalfCarParams | FullCarParams | None = None,
    *,
    name: str | None = None,
    eps: float = 1e-6,
) -> ct.StateSpace:
    """The half or the full car linearised at its static equilibrium ``x = 0, u = 0``.

    Central differences of the block's own update and output functions (the one set of
    equations); a drifting damper is taken at its mean ``c0``, the cubic spring at its
    tangent stiffness at the static deflection, the tyre in contact.

    Parameters
    ----------
    params : HalfCarParams or FullCarParams, optional
        The car (default: the MathWorks half car).
    name : str, optional
        System name (default ``"half_car"`` or ``"full_car"``).
    eps : float
        Perturbation of each state and road input, in its unit (> 0); the actuator forces
        are perturbed by ``1e6 eps`` N.

    Returns
    -------
    control.StateSpace
        The names of :func:`half_car` or :func:`full_car`.

    Raises
    ------
    ParameterTypeError
        ``params`` is neither car.
    ParameterError
        ``eps`` is not a positive finite number.

    Examples
    --------
    >>> sys = linearize()
    >>> sys.nstates, sys.input_labels[2:4]
    (8, ['zr_f', 'zr_r'])
    >>> round(float(sys.A[1, 0]), 3)   # heave stiffness / M: -(56000 + 42000) / 1200
    -81.667
    """
    p = _car_params(
        params,
        "linearize",
        (HalfCarParams, FullCarParams),
        "For the quarter car use suspension_ctrl.blocks.linearize.",
    )
    if not (isinstance(eps, (int, float)) and np.isfinite(eps) and eps > 0):
        raise ParameterError(
            f"linearize: eps must be a positive finite number (in the states' units); "
            f"received {eps!r}. The default 1e-6 suits metres and radians."
        )
    label = (
        name if name is not None else ("half_car" if isinstance(p, HalfCarParams) else "full_car")
    )
    return _linearize_at_rest(p, label, float(eps))
