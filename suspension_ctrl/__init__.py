"""suspension_ctrl: sliding-mode control with a disturbance observer for active suspensions."""

from . import (
    batch,
    certificates,
    classroom,
    compare,
    components,
    controllers,
    design,
    equations,
    experiments,
    frequency,
    linear,
    metrics,
    plots,
    roads,
    sweep,
    tuning,
)
from ._validation import (
    ParameterError,
    ParameterTypeError,
    SignalError,
    SimulationError,
    SuspensionCtrlError,
)
from .blocks import (
    DEFAULT_GAINS,
    closed_loop,
    disturbance_observer,
    linearize,
    passive_loop,
    quarter_car,
    smc_controller,
    smc_dob_loop,
)
from .params import (
    PRESETS,
    DamperVariation,
    QuarterCarParams,
    lin_kanellakopoulos,
    matlab_robust_toolbox,
    preset,
)
from .simulate import simulate
from .surfaces import CubicSurface, LinearGain, LinearSurface, PolynomialGain, TanhSurface

__version__ = "0.1.0"

__all__ = [
    "batch", "certificates", "classroom", "compare", "components", "controllers", "equations",
    "frequency", "linear", "roads", "design", "experiments", "metrics", "plots", "sweep",
    "tuning",
    "ParameterError", "ParameterTypeError", "SignalError", "SimulationError",
    "SuspensionCtrlError",
    "DEFAULT_GAINS", "closed_loop", "disturbance_observer", "linearize", "passive_loop",
    "quarter_car", "smc_controller", "smc_dob_loop",
    "PRESETS", "DamperVariation", "QuarterCarParams", "lin_kanellakopoulos",
    "matlab_robust_toolbox", "preset", "simulate",
    "CubicSurface", "LinearGain", "LinearSurface", "PolynomialGain", "TanhSurface",
    "__version__",
]
