import numpy as np
import pytest
from scipy.signal import welch

import suspension_ctrl as sc
from suspension_ctrl import roads

ROADS = [roads.step(), roads.step(height=-0.03, t0=0.2, rise_time=0.05), roads.bump(),
         roads.two_bump(), roads.sine(0.02, 2.0, 0.3), roads.iso8608("C", 20.0, seed=3),
         roads.from_samples(np.linspace(0, 5, 51), 0.01 * np.sin(np.linspace(0, 5, 51)))]


@pytest.mark.parametrize("road", ROADS, ids=lambda r: r.label)
def test_zdot_is_the_derivative_of_z(road, rng):
    t = rng.uniform(0.05, 4.9, 200)
    h = 1e-6
    fd = (road.z(t + h) - road.z(t - h)) / (2 * h)
    # central-difference error h^2 |z'''| / 6 < 1e-6 of the largest slope for these roads
    scale = max(np.max(np.abs(road.zdot(np.linspace(0, 5, 20001)))), 1e-12)
    np.testing.assert_allclose(road.zdot(t), fd, atol=1e-6 * scale + 1e-9)


@pytest.mark.parametrize("road", ROADS, ids=lambda r: r.label)
def test_call_returns_signals_by_time(road):
    t = np.linspace(0, 2, 7)
    y = road(t)
    assert y.shape == (2, 7)
    np.testing.assert_allclose(y[0], road.z(t))


def test_step_shape():
    r = roads.step(height=0.05, t0=0.5, rise_time=0.02)
    assert r.z(0.49) == 0.0 and r.z(0.52) == pytest.approx(0.05) and r.z(3.0) == 0.05
    assert r.z(0.51) == pytest.approx(0.025)           # half-way through the cosine rise
    assert r.zdot(0.51) == pytest.approx(0.05 * np.pi / (2 * 0.02))  # peak rate


def test_two_bump_defaults_match_the_paper():
    r = roads.two_bump()
    assert r.starts == (0.5, 3.0) and r.length == 0.25 and r.height == 0.05
    assert r.z(0.625) == pytest.approx(0.05) and r.z(3.125) == pytest.approx(0.05)
    assert r.z(np.array([0.4, 0.8, 2.9, 3.3])) == pytest.approx(0.0)


@pytest.mark.parametrize("road_class", list("ABCDEFGH"))
def test_iso8608_psd_level_at_n0(road_class):
    # Long realisation, spatial Welch PSD, level normalised to n0 = 0.1 cycles/m by the
    # slope -2, averaged over 0.05..0.4 cycles/m. The harmonic method has exact amplitudes
    # (only phases random) so the spread comes from Welch's window leakage and averaging
    # over ~60 bins: 10 % is > 5 standard errors.
    speed, fs = 20.0, 200.0
    r = roads.iso8608(road_class, speed, seed=11, n_waves=2000)
    t = np.arange(0, 200.0, 1 / fs)            # 4 km of road
    x_step = speed / fs
    f, pxx = welch(r.z(t), fs=1 / x_step, nperseg=8192)
    band = (f >= 0.05) & (f <= 0.4)
    gd0 = np.mean(pxx[band] * (f[band] / 0.1) ** 2)
    assert gd0 == pytest.approx(sc.roads.ISO8608_GD0[road_class], rel=0.10)


def test_iso8608_class_table():
    assert roads.ISO8608_GD0["A"] == pytest.approx(16e-6)
    assert roads.ISO8608_GD0["C"] == pytest.approx(256e-6)
    assert roads.ISO8608_GD0["H"] == pytest.approx(262144e-6)


def test_iso8608_seeded():
    a, b, c = roads.iso8608(seed=1), roads.iso8608(seed=1), roads.iso8608(seed=2)
    t = np.linspace(0, 5, 101)
    np.testing.assert_array_equal(a.z(t), b.z(t))
    assert not np.allclose(a.z(t), c.z(t))
    assert a == b and a != c


def test_from_samples_csv(tmp_path):
    t = np.linspace(0, 2, 41)
    z = 0.01 * t**2
    path = tmp_path / "road.csv"
    path.write_text("t,z\n" + "\n".join(f"{a},{b}" for a, b in zip(t, z, strict=True)))
    r = roads.from_samples(path)
    np.testing.assert_allclose(r.z(t), z, atol=1e-12)
    # a cubic spline reproduces a quadratic's slope away from the natural ends
    np.testing.assert_allclose(r.zdot(t[10:30]), 0.02 * t[10:30], rtol=1e-2)
    assert r.zdot(5.0) == 0.0 and r.z(5.0) == pytest.approx(z[-1])


@pytest.mark.parametrize("call, exc, match", [
    (lambda: roads.step(rise_time=0.0), sc.ParameterError, r"rise_time must be > 0 .*finite rise"),
    (lambda: roads.bump(length=-1), sc.ParameterError, r"bump length must be > 0"),
    (lambda: roads.two_bump(starts=(0.5, 0.6)), sc.ParameterError, r"bumps overlap"),
    (lambda: roads.iso8608("Z"), sc.ParameterError, r"road_class must be one of"),
    (lambda: roads.iso8608("C", -3.0), sc.ParameterError, r"speed must be > 0"),
    (lambda: roads.iso8608(seed=1.5), sc.ParameterTypeError, r"seed must be an integer"),
    (lambda: roads.sine(freq=0.0), sc.ParameterError, r"sine freq must be > 0"),
    (lambda: roads.from_samples([0, 1, 1, 2], [0, 0, 0, 0]), sc.SignalError,
     r"strictly increasing"),
    (lambda: roads.from_samples([0, 1, 2, 3], [0, np.nan, 0, 0]), sc.SignalError, r"NaN"),
    (lambda: roads.from_samples([0, 1, 2, 3], [0, 0]), sc.SignalError, r"shape of t"),
    (lambda: roads.from_samples([0, 1, 2, 3]), sc.SignalError, r"needs z"),
    (lambda: roads.from_samples("/nonexistent/road.csv"), sc.SignalError, r"not found"),
])
def test_bad_roads(call, exc, match):
    with pytest.raises(exc, match=match):
        call()


def test_csv_missing_column(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("time,height\n0,0\n1,0\n2,0\n3,0\n")
    with pytest.raises(sc.SignalError, match=r"lacks column\(s\) \['t', 'z'\]"):
        roads.from_samples(path)


@pytest.mark.parametrize("seed, exc, match", [
    (-1, sc.ParameterError, r"iso8608 seed must be >= 0.*received -1"),
    (1.5, sc.ParameterTypeError, r"iso8608 seed must be an integer; received 1.5"),
    (True, sc.ParameterTypeError, r"iso8608 seed must be an integer; received True"),
])
def test_iso8608_seed_is_validated(seed, exc, match):
    with pytest.raises(exc, match=match):
        roads.iso8608(seed=seed)


def test_iso8608_fast_path_equals_the_cosine_sum():
    # uniform grids use blocked phasors; check them against cos/sin of every argument
    r = roads.iso8608("D", 15.0, seed=5, fade_in=0.0)   # the raw sum (the fade has its test)
    t = 0.1 + np.arange(3001) * 2.5e-4
    arg = 2 * np.pi * r.frequencies[:, None] * t[None, :] + r.phases[:, None]
    z = r.amplitudes @ np.cos(arg)
    zd = -(2 * np.pi * r.frequencies * r.amplitudes) @ np.sin(arg)
    got = r(t)
    # the grid t0 + h k differs from t by rounding only: 1e-11 of the peak
    np.testing.assert_allclose(got[0], z, atol=1e-11 * np.abs(z).max())
    np.testing.assert_allclose(got[1], zd, atol=1e-11 * np.abs(zd).max())
    np.testing.assert_allclose(r.z(t[:7]), z[:7], rtol=1e-13)   # short: the direct sum


def test_csv_with_a_non_numeric_cell_names_the_line(tmp_path):
    f = tmp_path / "road.csv"
    f.write_text("t,z\n0,0\n0.1,abc\n0.2,0\n0.3,0\n0.4,0\n")
    with pytest.raises(sc.SignalError, match=r"line 3 of the file: column z holds 'abc', not a "
                                             r"number. Fix or delete that line"):
        roads.from_samples(f)


def test_samples_shorter_than_the_run_warn_in_both_engines():
    road = roads.from_samples([0.5, 0.6, 0.7, 0.8, 0.9], [0, 0.01, 0, 0, 0])
    with pytest.warns(roads.RoadHorizonWarning, match=r"samples from 0.5 s to 0.9 s, but the "
                                                      r"run covers 0 to 1 s"):
        sc.simulate(sc.passive_loop(), road, 1.0)
    with pytest.warns(roads.RoadHorizonWarning, match=r"held at its end values"):
        sc.batch.simulate_batch(sc.batch.design_table(controller="passive"), road, T=1.0)


def test_iso8608_fades_in_so_the_car_starts_without_a_kick():
    import suspension_ctrl as sc
    from suspension_ctrl.batch import controller_table, simulate_batch

    r = roads.iso8608("C", 20.0, duration=3.0)
    raw = roads.iso8608("C", 20.0, duration=3.0, fade_in=0.0)
    assert r.z(0.0) == 0.0 and r.zdot(0.0) == 0.0
    t = np.linspace(1.0, 3.0, 301)
    assert np.array_equal(r(t), raw(t))                 # the raw sum from fade_in on
    # zdot is the exact derivative of z inside the window (central differences, h = 1e-6 s)
    tt = np.linspace(0.01, 0.99, 50)
    fd = (r.z(tt + 1e-6) - r.z(tt - 1e-6)) / 2e-6
    assert np.allclose(r.zdot(tt), fd, rtol=1e-6, atol=1e-7)
    # without the fade the passive car takes a 1.8 kN tyre kick at t = 0; with it, none
    tab = controller_table("passive")
    kick = [simulate_batch(tab, road, T=0.05, keep=["tyre_force"]).signals["tyre_force"][0]
            for road in (raw, r)]
    assert np.max(np.abs(kick[0])) > 1000.0
    assert np.max(np.abs(kick[1])) < 20.0
    assert sc.roads.iso8608("C", fade_in=0.5) != r


def test_iso8608_fade_in_is_validated():
    with pytest.raises(sc.ParameterError, match="iso8608 fade_in must be >= 0"):
        roads.iso8608("C", fade_in=-1.0)
