"""The travel sensor (LVDT): signal ``susp_travel``, its declarations, and the estimator
``accelerometer+travel`` that gives a law the measured travel (issue 21)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from suspension_ctrl import roads
from suspension_ctrl._validation import ParameterError, ParameterTypeError
from suspension_ctrl.components import LTI_SIZE, encode_lti
from suspension_ctrl.controllers import controller_loop
from suspension_ctrl.engine.layout import COL, COLUMNS, N_SENSORS
from suspension_ctrl.hardware import (
    DIGITAL_INPUTS,
    LAW_KEYS,
    SENSOR_PARAMS,
    SENSOR_SIGNALS,
    Hardware,
    Sampling,
    Sensors,
    digital_controller,
)
from suspension_ctrl.simulate import simulate


def test_travel_signal_is_declared_with_unit_and_bounds() -> None:
    assert SENSOR_SIGNALS["susp_travel"] == "m"
    noise, bias = SENSOR_PARAMS["noise_susp_travel"], SENSOR_PARAMS["bias_susp_travel"]
    assert (noise.unit, noise.lo, noise.default) == ("m", 0.0, 0.0)
    assert (bias.unit, bias.default) == ("m", 0.0)
    # the engine's columns come from the declarations, in the kernels' channel order
    assert N_SENSORS == len(SENSOR_SIGNALS)
    assert COLUMNS[COL["noise_x1"] + list(SENSOR_SIGNALS).index("susp_travel")] == (
        "noise_susp_travel"
    )
    assert DIGITAL_INPUTS[-2:] == ["susp_travel", "u"]


def test_travel_sensor_values_are_checked() -> None:
    with pytest.raises(ParameterError, match="noise_susp_travel must be >= 0"):
        Sensors("accelerometer+travel", noise={"susp_travel": -1e-3})
    with pytest.raises(ParameterError, match="unknown estimator 'lvdt'"):
        Sensors("lvdt")
    assert Sensors("accelerometer+travel").signals == ("x2", "x4", "susp_travel", "travel_rate")
    assert "susp_travel" not in Sensors("accelerometer").signals
    assert "x1" in Sensors("states").signals


def test_law_reads_the_measured_travel() -> None:
    """A static law ``u = k (x1 - x3)`` on the accelerometer+travel sensors, by hand: at the
    first sample the filters hold 0, so ``x1_hat = 0`` and ``x3_hat = 0 - (d + bias)``; the
    law reads ``x1_hat - x3_hat = d + bias`` whatever the accelerometers say."""
    k, d, bias = 1e4, 0.012, 0.001
    law = dict.fromkeys(LAW_KEYS, 0.0)
    law.update(use_ctrl=2.0, u_max=math.inf)
    lti = encode_lti(np.zeros((0, 0)), np.zeros((0, 4)), np.zeros((1, 0)), [[k, 0, -k, 0]])
    assert lti.size == 1 + LTI_SIZE
    hw = Hardware(
        sampling=Sampling(1e-3),
        sensors=Sensors("accelerometer+travel", bias={"susp_travel": bias}),
    )
    dc = digital_controller(law, lti, hw)
    # true x1..x4, body_acc, wheel_acc, susp_travel, applied force
    meas = np.array([0.3, 0.1, -0.2, 0.4, 5.0, -7.0, d, 0.0])
    assert float(dc.output(0.0, np.zeros(dc.nstates), meas)[0]) == pytest.approx(k * (d + bias))
    # with the accelerometer estimator alone the law reads x1_hat - x3_hat = 0 here
    hw0 = Hardware(sampling=Sampling(1e-3), sensors=Sensors("accelerometer"))
    dc0 = digital_controller(law, lti, hw0)
    assert float(dc0.output(0.0, np.zeros(dc0.nstates), meas)[0]) == 0.0


@pytest.mark.slow  # python-control's sampled loop at 1 kHz (about 10 s)
def test_engines_agree_with_the_travel_sensor() -> None:
    """Noise and bias on every channel, the travel sensor's included: both engines draw
    the same noise (counter-based) and run equations.digital_step, so they agree to the
    python-control solver's tolerance (1e-6 of peak |x1|, the engines' agreement bound)."""
    sensors = Sensors(
        "accelerometer+travel",
        noise={"body_acc": 0.05, "wheel_acc": 0.05, "susp_travel": 5e-4},
        bias={"body_acc": 0.02, "wheel_acc": 0.02, "susp_travel": 1e-4},
        seed=3,
    )
    loop = controller_loop("lqr", hardware=Hardware(sampling=Sampling(1e-3), sensors=sensors))
    road = roads.two_bump()
    a = simulate(loop, road, 3.0, engine="compiled")
    b = simulate(loop, road, 3.0, rtol=1e-10, atol=1e-12)
    i = list(a.output_labels).index("x1")
    j = list(b.output_labels).index("x1")
    peak = np.abs(b.outputs[j]).max()
    assert np.abs(a.outputs[i] - b.outputs[j]).max() <= 1e-6 * peak


# ---- a surface needs signals the sensors give without drift (issue 21) --------------------
_ACC = Hardware(sampling=Sampling(1e-3), sensors=Sensors("accelerometer"))
_NEEDS_X1 = (
    r"needs \['x1'\], which the 'accelerometer' estimator .*accelerometer\+travel.*allow_drift=True"
)


def test_the_papers_surface_on_the_accelerometer_estimate_is_refused_in_both_engines() -> None:
    from suspension_ctrl.engine import controller_table

    with pytest.raises(ParameterError, match=_NEEDS_X1):
        controller_loop("smc-dob", hardware=_ACC)
    with pytest.raises(ParameterError, match=_NEEDS_X1):
        controller_table("smc-dob", hardware=_ACC)
    # a travel surface needs the measured travel: refused without the travel sensor ...
    with pytest.raises(ParameterError, match=r"needs \['susp_travel'\]"):
        controller_table("smc-dob", values={"family": "travel", "S": 6.0}, hardware=_ACC)
    # ... and runs with it; LTI laws read the estimates as before (no surface)
    hw = Hardware(sampling=Sampling(1e-3), sensors=Sensors("accelerometer+travel"))
    assert len(controller_table("smc-dob", values={"family": "travel", "S": 6.0}, hardware=hw))
    assert len(controller_table("lqr", hardware=_ACC))


def test_allow_drift_runs_the_regression_case_and_is_checked() -> None:
    from suspension_ctrl.engine import controller_table

    hw = Hardware(sampling=Sampling(1e-3), sensors=Sensors("accelerometer", allow_drift=True))
    assert len(controller_table("smc-dob", hardware=hw)) == 1
    with pytest.raises(ParameterTypeError, match="allow_drift must be True or False"):
        Sensors("accelerometer", allow_drift="yes")  # type: ignore[arg-type]


def test_cli_refuses_the_drifting_surface_in_one_line_and_allow_drift_runs_it(
    capsys, tmp_path
) -> None:
    from suspension_ctrl.cli import main

    argv = ["simulate", "--quiet", "--T", "0.2", "--sample-time", "0.001", "--out", str(tmp_path)]
    argv += ["--estimator", "accelerometer", "--controller", "smc-dob"]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    # the fix in the flags the CLI user types (cli._as_flags), not the API's keywords
    assert len(err) == 1 and err[0].endswith(
        "with --estimator accelerometer+travel, or run it anyway with --allow-drift."
    )
    assert "--surface travel (or 'travel-tanh'" in err[0]
    assert "allow_drift" not in err[0] and "Sensors(" not in err[0]
    assert main([*argv, "--allow-drift"]) == 0
    # sweep names the families with --families
    sweep = ["sweep", "--quiet", "--T", "0.2", "--n-S", "2", "--n-phi", "1", "--out"]
    sweep += [str(tmp_path / "s"), "--sample-time", "0.001", "--estimator", "accelerometer"]
    capsys.readouterr()
    assert main(sweep) == 2
    err = capsys.readouterr().err
    assert "--families travel (or" in err and "--allow-drift." in err


def test_as_flags_turns_keywords_into_flags() -> None:
    from suspension_ctrl.cli import _as_flags

    flags = {"allow_drift": "--allow-drift", "estimator": "--estimator", "family": "--surface"}
    with pytest.raises(ParameterError, match=r"^--surface travel with --estimator a\+t, or "):
        raise _as_flags(
            ParameterError(
                "family='travel' with Sensors(estimator='a+t', ...), or "
                "Sensors(..., allow_drift=True)."
            ),
            **flags,
        )
    with pytest.raises(ParameterError, match=r"or --allow-drift\.$"):
        raise _as_flags(ParameterError("x, or Sensors(..., allow_drift=True)."), **flags)
    # a bare keyword, and the older rules: a leading name, an underscored name as a word
    with pytest.raises(ParameterError, match=r"^pass --allow-drift\.$"):
        raise _as_flags(ParameterError("pass allow_drift=True."), **flags)
    with pytest.raises(ParameterError, match=r"^--n-S must be >= 2; n_phi too$"):
        raise _as_flags(ParameterError("n_S must be >= 2; n_phi too"), n_S="--n-S")
