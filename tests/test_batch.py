"""The batch engine against python-control's path, divergence handling, validation."""

import math

import numpy as np
import pytest
from reference import REFERENCE

import suspension_ctrl as sc
from suspension_ctrl import engine, roads
from suspension_ctrl.design import SMCDesign, default_design
from suspension_ctrl.metrics import METRIC_UNITS, evaluate


def random_case(rng):
    fam = rng.integers(3)
    S = rng.uniform(2, 12)
    surf = [sc.LinearSurface(S), sc.TanhSurface(S, 3 * S, 0.01), sc.CubicSurface(S, 1e4)][fam]
    d = SMCDesign(
        surf,
        K=rng.uniform(5, 40),
        kst=rng.uniform(0, 1.5),
        phi=rng.uniform(0.02, 0.2),
        gain=sc.PolynomialGain(rng.uniform(20, 150), rng.uniform(0, 10)),
    )
    p = sc.lin_kanellakopoulos()
    truth = p.replace(ms=p.ms * rng.uniform(0.8, 1.2), k1s=p.k1s * rng.uniform(0.9, 1.1))
    return d, truth, p


def _agreement(seed, road, T):
    rng = np.random.default_rng(seed)
    d, truth, nominal = random_case(rng)
    ref = sc.simulate(d.closed_loop(truth, belief=nominal), road, T, **REFERENCE)
    res = engine.simulate_batch(
        engine.design_table(d, params=truth, belief=nominal), road, T=T, keep=["x1", "u"]
    )
    x1 = np.asarray(ref.outputs[0])
    err = np.max(np.abs(res.signals["x1"][0] - x1)) / np.max(np.abs(x1))
    return err, ref, res, truth


@pytest.mark.parametrize("seed, road", [(1, roads.two_bump()), (2, roads.step())])
# python-control reference runs (CPU seconds): in the slow pass; the default pass keeps
# the compiled path's checks
@pytest.mark.slow
def test_agrees_with_python_control(seed, road):
    err, ref, res, truth = _agreement(seed, road, 1.5)
    assert err <= 1e-6
    # the metrics are the same definitions on the same grid: they agree as closely
    m_ref = evaluate(ref, truth)
    for k in METRIC_UNITS:
        if math.isinf(m_ref[k]):
            assert math.isinf(res.metrics.loc[0, k])
        else:
            # NaN where neither engine has the quantity (no hydraulic supply, no road speed)
            assert res.metrics.loc[0, k] == pytest.approx(
                m_ref[k], rel=1e-4, abs=1e-9, nan_ok=True
            ), k


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(3, 9))
@pytest.mark.parametrize(
    "road",
    [roads.step(), roads.two_bump(), roads.iso8608("C", 20.0, seed=1)],
    ids=lambda r: r.label,
)
def test_agrees_with_python_control_many(seed, road):
    err, *_ = _agreement(seed, road, 5.0)
    assert err <= 1e-6


def test_controllers_encode_like_the_blocks():
    d = default_design()
    tab = engine.design_table([d] * 3, controller=["smc-dob", "smc", "passive"])
    res = engine.simulate_batch(tab, roads.two_bump(), T=1.5)
    for row, ctrl in enumerate(["smc-dob", "smc", "passive"]):
        ref = evaluate(sc.studies.experiments.run_case(ctrl, roads.two_bump(), T=1.5))
        assert res.metrics.loc[row, "peak_x1"] == pytest.approx(ref["peak_x1"], rel=1e-5)
    assert res.metrics.loc[2, "peak_u"] == 0.0


def test_diverging_design_is_flagged_and_does_not_poison_others():
    good = default_design()
    wild = good.replace(K=2e5)  # explicit RK4 at 0.5 ms is unstable for K h >> 2.8
    tab = engine.design_table([good, wild, good])
    res = engine.simulate_batch(tab, roads.step(), T=1.0)
    st = list(res.metrics["status"])
    assert st[0] == st[2] == "ok" and st[1].startswith("diverged")
    assert res.metrics.loc[1, list(METRIC_UNITS)].isna().all()
    alone = engine.simulate_batch(engine.design_table(good), roads.step(), T=1.0)
    assert res.metrics.loc[0, "peak_x1"] == alone.metrics.loc[0, "peak_x1"]


def test_state_bound_flags():
    res = engine.simulate_batch(
        engine.design_table(default_design(), controller="passive"),
        roads.step(),
        T=1.0,
        state_bound=(1e-3, 50, 1, 50),
    )
    assert res.metrics.loc[0, "status"] == "diverged (state bound)"


def test_no_trajectories_unless_asked_and_chunks_agree():
    tab = engine.design_table([default_design().replace(K=k) for k in np.linspace(5, 40, 37)])
    a = engine.simulate_batch(tab, roads.bump(), T=0.5, chunk_size=5)
    b = engine.simulate_batch(tab, roads.bump(), T=0.5, chunk_size=4096)
    assert a.signals == {}
    np.testing.assert_array_equal(a.metrics["peak_x1"], b.metrics["peak_x1"])


@pytest.mark.parametrize(
    "mutate, kwargs, match",
    [
        (lambda t: t.drop(columns="K"), {}, r"lacks columns \['K'\]"),
        (lambda t: t.assign(ms=-1.0), {}, r"row 0: ms must be > 0"),
        (lambda t: t.assign(road=3), {}, r"road indices must be integers in \[0, 1\)"),
        (lambda t: t.assign(K=np.nan), {}, r"non-finite K"),
        (lambda t: t, {"dt": 7e-4}, r"must be a whole multiple of h"),
        (lambda t: t, {"keep": ["x9"]}, r"unknown signal\(s\) \['x9'\]"),
        (lambda t: t, {"state_bound": (1, 2)}, r"state_bound must be 4 positive numbers"),
    ],
)
def test_rejects_bad_input(mutate, kwargs, match):
    tab = mutate(engine.design_table())
    with pytest.raises(sc.ParameterError, match=match):
        engine.simulate_batch(tab, roads.bump(), T=0.1, **kwargs)


def test_rejects_general_callable_damper():
    p = sc.QuarterCarParams(cs=lambda t: 1000.0)
    with pytest.raises(sc.ParameterTypeError, match="DamperVariation"):
        engine.design_table(params=p)


def test_rejects_bad_roads_and_tables():
    with pytest.raises(sc.ParameterTypeError, match="roads must be Road objects"):
        engine.simulate_batch(engine.design_table(), ["bump"])
    with pytest.raises(sc.ParameterTypeError, match="pandas DataFrame"):
        engine.simulate_batch({"K": 1}, roads.bump())


def test_road_cache_is_keyed_bounded_and_thread_safe():
    # the cache itself is the point (private): sweeps share road samples between chunks
    from concurrent.futures import ThreadPoolExecutor

    from suspension_ctrl.engine import run

    pair = (np.zeros(5), np.ones(5))  # 80 bytes
    cache = run._RoadCache(max_entries=3, max_bytes=4 * 80)
    for k in range(5):
        cache.put(("road", k), pair)
    assert len(cache) == 3 and cache.get(("road", 0)) is None and cache.get(("road", 4))
    cache.put("big", (np.zeros(25), np.zeros(25)))  # larger than max_bytes: not kept
    assert cache.get("big") is None
    with ThreadPoolExecutor(4) as pool:
        list(pool.map(lambda k: cache.put(k, pair) or cache.get(k), range(200)))
    assert len(cache) <= 3
    cache.put("a", (np.zeros(15), np.zeros(15)))  # 240 bytes: two of the others leave
    assert len(cache) == 2 and cache.get("a") is not None
    # simulate_batch reuses one sampling for the same roads, horizon and step
    tab = engine.design_table()
    engine.simulate_batch(tab, roads.two_bump(), T=0.2)
    key = ((roads.two_bump(),), 0.2, engine.DEFAULT_STEP, 400)
    assert run._ROAD_CACHE.get(key) is not None
