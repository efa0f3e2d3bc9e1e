import math

import numpy as np
import pytest

import suspension_ctrl as sc
from suspension_ctrl import DamperVariation, QuarterCarParams


def test_lin_kanellakopoulos_values():
    p = sc.lin_kanellakopoulos()
    assert (p.ms, p.mu, p.k1s, p.kt) == (290.0, 59.0, 16812.0, 190000.0)
    assert p.damper.c0 == 1000.0
    assert p.k2s > 0 and p.ct > 0 and p.damper.amplitude > 0


def test_matlab_preset_values():
    p = sc.matlab_robust_toolbox()
    assert (p.ms, p.mu, p.k1s, p.k2s, p.cs, p.kt, p.ct) == (
        300.0,
        60.0,
        16000.0,
        0.0,
        1000.0,
        190000.0,
        0.0,
    )


def test_static_deflections_by_hand(preset_params):
    p = preset_params
    # delta0 solves k1s d + k2s d^3 = -ms g and is negative (paper, after eq. 4)
    d = p.delta0
    assert d < 0
    assert p.k1s * d + p.k2s * d**3 == pytest.approx(-p.ms * p.g, rel=1e-12)
    assert p.x_ur == pytest.approx(-(p.ms + p.mu) * p.g / p.kt, rel=1e-15)
    assert p.x_sr == pytest.approx(p.x_ur + d, rel=1e-15)


def test_linear_spring_static_deflection_closed_form():
    p = sc.matlab_robust_toolbox()
    assert p.delta0 == pytest.approx(-300 * 9.81 / 16000, rel=1e-15)


@pytest.mark.parametrize(
    "field, value, match",
    [
        ("ms", 0.0, r"ms must be > 0 \(in kg\); received 0.0"),
        ("mu", -1.0, r"mu must be > 0"),
        ("k1s", math.nan, r"k1s must be finite"),
        ("kt", math.inf, r"kt must be finite"),
        ("k2s", -5.0, r"k2s must be >= 0"),
        ("ct", -1.0, r"ct must be >= 0"),
        ("cs", 0.0, r"cs must be > 0"),
        ("g", -9.81, r"g must be > 0"),
    ],
)
def test_bad_values_name_the_field(field, value, match):
    with pytest.raises(sc.ParameterError, match=match):
        QuarterCarParams(**{field: value})


@pytest.mark.parametrize("value", ["290", None, True])
def test_bad_types(value):
    with pytest.raises(sc.ParameterTypeError, match=r"ms must be a real number"):
        QuarterCarParams(ms=value)


def test_callable_damper_validated():
    with pytest.raises(sc.ParameterError, match=r"cs\(t\) must be finite and > 0"):
        QuarterCarParams(cs=lambda t: -1.0)
    with pytest.raises(sc.ParameterTypeError, match=r"must return a float"):
        QuarterCarParams(cs=lambda t: "x")


def test_general_callable_damper_has_no_coefficients():
    p = QuarterCarParams(cs=lambda t: 1000.0 + t)
    assert p.cs_at(2.0) == 1002.0
    with pytest.raises(sc.ParameterTypeError, match="DamperVariation"):
        _ = p.damper


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"c0": 0.0}, r"c0 must be > 0"),
        ({"c0": 1000.0, "amplitude": 1.0}, r"amplitude must lie in \[0.0, 1.0\)"),
        ({"c0": 1000.0, "freq": -1.0}, r"freq must be >= 0"),
    ],
)
def test_damper_variation_rejects(kwargs, match):
    with pytest.raises(sc.ParameterError, match=match):
        DamperVariation(**kwargs)


def test_damper_variation_formula():
    d = DamperVariation(1000.0, 0.15, 0.5)
    t = np.linspace(0, 4, 9)
    np.testing.assert_allclose(d(t), 1000.0 * (1 + 0.15 * np.sin(np.pi * t)), rtol=1e-15)


def test_replace_and_unknown_field():
    p = sc.lin_kanellakopoulos().replace(ms=320.0)
    assert p.ms == 320.0
    with pytest.raises(sc.ParameterError, match=r"unknown QuarterCarParams field\(s\) \['mass'\]"):
        sc.lin_kanellakopoulos().replace(mass=1.0)
    with pytest.raises(sc.ParameterError, match="ms must be > 0"):
        sc.lin_kanellakopoulos().replace(ms=-1.0)


def test_unknown_preset():
    with pytest.raises(sc.ParameterError, match=r"unknown preset 'tesla'; expected one of"):
        sc.preset("tesla")


def test_params_frozen():
    p = sc.lin_kanellakopoulos()
    with pytest.raises(AttributeError):
        p.ms = 1.0


def test_a_parameter_declared_twice_is_refused():
    # components.declare builds every parameter table; a dict literal would silently keep
    # the second declaration of a name
    from suspension_ctrl.components import Param, declare

    a, b = Param("k", "N/m", 1.0, lo=0.0), Param("k", "N/m", 2.0, lo=0.0)
    with pytest.raises(sc.ParameterError, match=r"parameter 'k' is declared twice; received"):
        declare(a, b)
    reg = declare(a, Param("c", "N s/m", 3.0))
    assert list(reg) == ["k", "c"] and reg["k"] is a
