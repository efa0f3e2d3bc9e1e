"""Batch engine: the lanes kernel vs today's kernel vs python-control, in one run.

Run: ``python benchmarks/batch_speed.py`` (``--quick`` for a shorter run; in a git
checkout: today's kernel is read from git, see ``_baseline.py``).

``python benchmarks/batch_speed.py --against REF [--repeats 5] [--N 1000]`` instead times
this tree against the commit ``REF`` (checked out with ``git worktree add`` under the
temporary directory): the same cases, each tree's package in its own process (its own
numba cache), the processes alternating (before, now, now, before, ...) so that a shared
machine's load falls on both alike; it prints each case's median time per design, the
ratio, the largest metric difference between the two trees and the ratio of the CPU time
(all threads) per design, with the load average: on a loaded machine the wall-clock ratio
moves with the others' work, the CPU ratio less. Then three cases again
on the plant with the unilateral tyre and the end stops ON (the realistic preset),
against the same cases OFF in each tree (issue 22: within 1.3x per design).

First, side by side and alternating (median of 3 runs each): the lanes kernel and today's
one-design-per-thread kernel on N = 1000 designs, two bumps, 5 s, all metrics, for SMC +
DOB (random designs), skyhook, LQR, H-infinity, the hydraulic actuator (SMC + DOB and
skyhook, 2 s) and sampled-data controllers (SMC + DOB at 1 kHz, skyhook at 50 Hz),
with the largest difference of any metric between the two engines. Then python-control and
a plain solve_ivp loop, the accuracy against python-control at tight tolerances, and how the
cost grows with N and with the horizon.
"""

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

import suspension_ctrl as sc
from suspension_ctrl import roads

# The engine package; --against also runs this script in trees from before it, where the
# editable install's finder would otherwise lend them the installed tree's engine package.
if (Path(sc.__file__).parent / "engine").is_dir():
    from suspension_ctrl import engine as batch
else:
    from suspension_ctrl import batch  # type: ignore[no-redef]
from suspension_ctrl import equations as eq
from suspension_ctrl.design import SMCDesign
from suspension_ctrl.hardware import Hardware, Sampling, hydraulic

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _baseline  # noqa: E402


def designs(n, seed=0):
    rng = np.random.default_rng(seed)
    return [
        SMCDesign(
            sc.LinearSurface(rng.uniform(2, 12)),
            K=rng.uniform(5, 40),
            kst=rng.uniform(0, 1.5),
            phi=rng.uniform(0.02, 0.2),
            gain=sc.LinearGain(rng.uniform(20, 150)),
        )
        for _ in range(n)
    ]


def solve_ivp_loop(d, p, road, T):
    """The plain alternative: scipy's solve_ivp over the same scalar equations."""
    c0, amp, freq, phase = p.damper.coefficients
    kind, a, b, c = d.surface.code[:4]  # the paper's surfaces: m3 = c4 = 0
    args = (
        c0,
        amp,
        freq,
        phase,
        p.ms,
        p.mu,
        p.k1s,
        p.k2s,
        p.kt,
        p.ct,
        p.g,
        p.delta0,
        p.x_ur,
        kind,
        a,
        b,
        c,
        d.K,
        d.kst,
        d.phi,
        p.gm,
        d.u_max,
        d.gain.l1,
        d.gain.l3,
        1,
        1,
    )

    def f(t, x):
        z, zd = road(t)
        return eq.loop_rhs(t, *x, z, zd, *args)[:5]

    t = np.arange(0, T + 1e-12, 1e-3)
    return solve_ivp(
        f, (0, T), np.zeros(5), t_eval=t, rtol=1e-6, atol=1e-9, max_step=road.feature_time / 8
    )


def side_by_side(p, road, N, repeats):
    """Lanes kernel vs today's kernel, alternating, same tables, same machine state."""
    before = _baseline.load()
    print(
        f"lanes kernel vs today's kernel ({_baseline.BASELINE}), N = {N}, two bumps, "
        f"all metrics, median of {repeats}"
    )
    print(
        f"{'case':22s} {'T [s]':>5s} {'lanes [ms/design]':>18s} {'today [ms/design]':>18s} "
        f"{'ratio':>7s} {'max rel. metric diff':>21s}"
    )
    for name, tab, T in cases(p, N):
        if name.endswith(ON):  # today's kernel has no contact options
            continue
        old_tab = tab.rename(columns=_baseline.RENAMED)
        batch.simulate_batch(tab.iloc[:2], road, T=0.1)  # compile / load the cache
        before.simulate_batch(old_tab.iloc[:2], road, T=0.1)
        t_new, t_old = [], []
        for _ in range(repeats):
            t0 = time.perf_counter()
            a = batch.simulate_batch(tab, road, T=T)
            t_new.append((time.perf_counter() - t0) / len(tab))
            t0 = time.perf_counter()
            b = before.simulate_batch(old_tab, road, T=T)
            t_old.append((time.perf_counter() - t0) / len(tab))
        common = [
            c for c in b.metrics if c in a.metrics and c not in ("status", "settling_time_x1")
        ]
        ma, mb = a.metrics[common].to_numpy(), b.metrics[common].to_numpy()  # by name
        diff = np.nanmax(np.abs(ma - mb) / np.maximum(np.abs(mb), 1e-12))
        tn, to = statistics.median(t_new), statistics.median(t_old)
        print(f"{name:22s} {T:5.1f} {tn * 1e3:18.4f} {to * 1e3:18.4f} {to / tn:6.2f}x {diff:21.1e}")


def cases(p, N):
    """The side-by-side cases: (name, table, T). Built through ``batch``: the engine
    package here, the ``batch`` module in a tree from before it (both provide these names)."""
    out = [("SMC + DOB", batch.design_table(designs(N)), 5.0)]
    for name in ("skyhook", "lqr", "hinf"):
        row = batch.controller_table(name, None, p)
        out.append((name, row.loc[row.index.repeat(N)].reset_index(drop=True), 5.0))
    for name, label in (("smc-dob", "hydraulic SMC + DOB"), ("skyhook", "hydraulic skyhook")):
        row = batch.controller_table(name, None, p, hardware=Hardware(hydraulic()))
        out.append((label, row.loc[row.index.repeat(N)].reset_index(drop=True), 2.0))
    for name, ts, label in (
        ("smc-dob", 1e-3, "SMC + DOB at 1 kHz"),
        ("skyhook", 0.02, "skyhook at 50 Hz"),
    ):
        row = batch.controller_table(name, None, p, hardware=Hardware(sampling=Sampling(ts)))
        out.append((label, row.loc[row.index.repeat(N)].reset_index(drop=True), 5.0))
    return out + contact_cases(N)


#: The realistic plant's preset (unilateral tyre, +-80 mm bump and rebound stops); a tree
#: from before the contact options has none, and then no contact cases.
REALISTIC = "lin-kanellakopoulos-realistic"
#: Suffix of a case on the realistic plant; its plain twin is the name without it.
ON = " + tyre, stops"


def contact_cases(N):
    """Three of :func:`cases` again on the plant with the unilateral tyre and end stops ON
    (issue 22: within 1.3x of the plain plant per design); none in a tree without them."""
    try:
        r = sc.preset(REALISTIC)
    except Exception:  # a tree from before the contact options
        return []
    out = [("SMC + DOB" + ON, batch.design_table(designs(N), params=r), 5.0)]
    row = batch.controller_table("skyhook", None, r)
    out.append(("skyhook" + ON, row.loc[row.index.repeat(N)].reset_index(drop=True), 5.0))
    row = batch.controller_table("skyhook", None, r, hardware=Hardware(hydraulic()))
    out.append(("hydraulic skyhook" + ON, row.loc[row.index.repeat(N)].reset_index(drop=True), 2.0))
    return out


def time_cases(N):
    """One process's run of :func:`cases` (warm: kernels loaded first): per-design time
    (s) and the metrics of each case, as JSON on stdout (for ``--against``)."""
    p, road = sc.lin_kanellakopoulos(), roads.two_bump()
    out = {"package": sc.__file__}
    for name, tab, T in cases(p, N):
        batch.simulate_batch(tab.iloc[:2], road, T=0.1)  # compile / load the cache
        t0, c0 = time.perf_counter(), time.process_time()
        res = batch.simulate_batch(tab, road, T=T)
        t, c = time.perf_counter() - t0, time.process_time() - c0
        m = res.metrics.drop(columns=["status", "settling_time_x1"])
        # by name: the trees compared may hold different metric lists; "c" is the process's
        # CPU time (all threads), which the other users of a shared machine disturb less
        out[name] = {"t": t / len(tab), "c": c / len(tab), "m": m.to_dict("list")}
    print(json.dumps(out))


def _worktree(root, ref, label):
    sha = subprocess.run(
        ["git", "-C", str(root), "rev-parse", "--short", ref],
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    wt = Path(tempfile.gettempdir()) / f"wt-{label}-{sha}"
    if not wt.exists():
        subprocess.run(
            ["git", "-C", str(root), "worktree", "add", "--detach", str(wt), sha],
            check=True,
            capture_output=True,
        )
    return wt, sha


def _time_tree(tree, N):
    env = {**os.environ, "PYTHONPATH": str(tree)}
    res = subprocess.run(
        [sys.executable, __file__, "--time-cases", "--N", str(N)],
        env=env,
        capture_output=True,
        text=True,
        cwd=tree,
    )
    if res.returncode:  # say which tree failed and why, not only the exit status
        raise SystemExit(f"timing {tree} failed (exit {res.returncode}):\n{res.stderr[-3000:]}")
    out = json.loads(res.stdout.strip().splitlines()[-1])
    assert Path(out.pop("package")).is_relative_to(tree), "timed the wrong package"
    return out


def against(ref, N, repeats, now=None):
    """This tree (or commit ``now``) against commit ``ref``, in alternating processes (see
    the module doc); a first untimed process per tree compiles its kernels."""
    root = Path(__file__).resolve().parent.parent
    wt, sha = _worktree(root, ref, "before")
    trees = {"before": wt, "now": root if now is None else _worktree(root, now, "now")[0]}
    for label, tree in trees.items():
        _time_tree(tree, 64)
        print(f"  {label} ({tree}) compiled", file=sys.stderr)
    runs = {k: [] for k in trees}
    print("load average at the start: {:.2f} {:.2f} {:.2f}".format(*os.getloadavg()))
    for r in range(repeats):
        for label in ("before", "now") if r % 2 == 0 else ("now", "before"):
            runs[label].append(_time_tree(trees[label], N))
        # the table so far after each pair: a run cut short still reports what it has
        print(
            f"batch engine, {now or 'this tree'} vs {ref} ({sha}), N = {N}, two bumps, all "
            f"metrics; median of {r + 1} alternating processes per tree; load average "
            "{:.2f} {:.2f} {:.2f}".format(*os.getloadavg())
        )
        _report(runs)
        sys.stdout.flush()


def _report(runs):
    print(
        f"{'case':22s} {'before [ms/design]':>19s} {'now [ms/design]':>16s} "
        f"{'before/now':>11s} {'max rel. metric diff':>21s} {'CPU before/now':>15s}"
    )
    ratios, cpu = [], []
    for name in runs["now"][0]:
        if name not in runs["before"][0]:  # a case the older tree cannot run: see below
            continue
        tb = statistics.median(o[name]["t"] for o in runs["before"])
        tn = statistics.median(o[name]["t"] for o in runs["now"])
        # the metrics both trees report (a tree may add some); NaN where one is undefined
        b, n = (runs[k][0][name]["m"] for k in ("before", "now"))
        common = [c for c in b if c in n]
        mb, mn = (np.array([d[c] for c in common], dtype=float) for d in (b, n))
        diff = np.nanmax(np.abs(mn - mb) / np.maximum(np.abs(mb), 1e-12))
        ratios.append(tb / tn)
        # CPU time per design (all threads), where both trees' runs recorded it
        cb, cn = (
            statistics.median(o[name].get("c", float("nan")) for o in runs[k])
            for k in ("before", "now")
        )
        cpu.append(cb / cn)
        print(
            f"{name:22s} {tb * 1e3:19.4f} {tn * 1e3:16.4f} {tb / tn:10.3f}x {diff:21.1e} "
            f"{cb / cn:14.3f}x"
        )
    print(
        f"geometric mean of before/now: {float(np.exp(np.mean(np.log(ratios)))):.3f}x "
        f"(> 1: now is faster); of CPU time: {float(np.exp(np.mean(np.log(cpu)))):.3f}x"
    )
    _report_contact(runs)


def _report_contact(runs):
    """The contact cases (:func:`contact_cases`): each against its plain twin, in this
    tree and in the older one (if it has the twin), per design."""
    on = [k for k in runs["now"][0] if k.endswith(ON)]
    if not on:
        return
    print(
        f"{'unilateral tyre + stops ON':32s} {'ON [ms/design]':>15s} {'OFF now':>10s} "
        f"{'ON/OFF now':>11s} {'OFF before':>11s} {'ON/OFF before':>14s}"
    )
    for name in on:
        off = name[: -len(ON)]
        t_on = statistics.median(o[name]["t"] for o in runs["now"])
        t_off = statistics.median(o[off]["t"] for o in runs["now"])
        t_bef = (
            statistics.median(o[off]["t"] for o in runs["before"])
            if off in runs["before"][0]
            else float("nan")
        )
        print(
            f"{off:32s} {t_on * 1e3:15.4f} {t_off * 1e3:10.4f} {t_on / t_off:10.3f}x "
            f"{t_bef * 1e3:11.4f} {t_on / t_bef:13.3f}x"
        )
    print("(issue 22: ON within 1.3x of OFF per design)")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--against", metavar="REF", help="time this tree against commit REF")
    ap.add_argument("--now", metavar="REF", help="with --against: time commit REF, not this tree")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--N", type=int, default=1000)
    ap.add_argument("--time-cases", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.time_cases:
        return time_cases(args.N)
    if args.against:
        return against(args.against, args.N, args.repeats, args.now)
    p = sc.lin_kanellakopoulos()
    road = roads.two_bump()
    T, N = 5.0, 1000
    side_by_side(p, road, N, 2 if args.quick else 3)
    print()
    ds = designs(N)
    tab = batch.design_table(ds)
    batch.simulate_batch(tab.iloc[:2], road, T=T)  # compile / load the cache
    t0 = time.perf_counter()
    res = batch.simulate_batch(tab, road, T=T)
    t_batch = (time.perf_counter() - t0) / N
    n_ref = 2 if args.quick else 3
    t_pc, t_ivp, errs = [], [], []
    for d in ds[:n_ref]:
        t0 = time.perf_counter()
        sc.simulate(d.closed_loop(p), road, T)  # python-control, default settings
        t_pc.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        solve_ivp_loop(d, p, road, T)
        t_ivp.append(time.perf_counter() - t0)
        ref = sc.simulate(d.closed_loop(p), road, T, rtol=1e-10, atol=1e-13)
        one = batch.simulate_batch(batch.design_table(d), road, T=T, keep=["x1"])
        x1 = np.asarray(ref.outputs[0])
        errs.append(np.max(np.abs(one.signals["x1"][0] - x1)) / np.max(np.abs(x1)))
    pc, ivp = statistics.median(t_pc), statistics.median(t_ivp)
    print(
        f"SMC+DOB on the two-bump road, T = {T} s, N = {N} designs, "
        f"RK4 h = {batch.DEFAULT_STEP} s, 2 cores"
    )
    print(f"{'path':44s} {'per design [s]':>15s} {'batch is faster by':>20s}")
    print(f"{'batch engine (numba RK4, all designs)':44s} {t_batch:15.6f} {'1x':>20s}")
    print(f"{'python-control interconnect + i/o response':44s} {pc:15.3f} {pc / t_batch:19.0f}x")
    print(f"{'plain scipy solve_ivp loop':44s} {ivp:15.3f} {ivp / t_batch:19.0f}x")
    print(
        f"accuracy: max|dx1| / max|x1| vs python-control at rtol 1e-10: "
        f"{max(errs):.2e} (worst of {len(errs)})"
    )
    print(f"all {N} rows ok: {bool((res.metrics['status'] == 'ok').all())}")

    # every registered LTI controller the same way: N rows in the batch engine against
    # python-control's default path, per design, side by side
    from suspension_ctrl.controllers import controller

    print(f"\nLTI controllers, N = {N} rows each, two-bump road, T = {T} s:")
    print(
        f"{'controller':12s} {'batch [ms/design]':>18s} {'python-control [s]':>19s} "
        f"{'ratio':>8s} {'max|dx1|/max|x1|':>17s}"
    )
    for name in ("skyhook", "lqr", "hinf"):
        c = controller(name)
        row = batch.controller_table(name, None, p)
        tab_c = row.loc[row.index.repeat(N)].reset_index(drop=True)
        batch.simulate_batch(tab_c.iloc[:2], road, T=T)
        t0 = time.perf_counter()
        batch.simulate_batch(tab_c, road, T=T)
        tb = (time.perf_counter() - t0) / N
        t0 = time.perf_counter()
        sc.simulate(c.loop(params=p), road, T, engine="python-control")
        tpc = time.perf_counter() - t0
        ref = sc.simulate(c.loop(params=p), road, T, rtol=1e-10, atol=1e-13)
        one = batch.simulate_batch(row, road, T=T, keep=["x1"])
        x1 = np.asarray(ref.outputs[0])
        err = np.max(np.abs(one.signals["x1"][0] - x1)) / np.max(np.abs(x1))
        print(f"{name:12s} {tb * 1e3:18.4f} {tpc:19.3f} {tpc / tb:7.0f}x {err:17.2e}")

    print("\nscaling with N (T = 5 s):")
    sizes = [100, 1000, 10_000] if args.quick else [100, 1000, 10_000, 100_000]
    for n in sizes:
        tab_n = batch.design_table(designs(min(n, 1000), seed=1) * (n // min(n, 1000)))
        t0 = time.perf_counter()
        batch.simulate_batch(tab_n, road, T=T)
        el = time.perf_counter() - t0
        rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        print(
            f"  N = {n:7d}: {el:8.2f} s total, {el / n * 1e3:6.3f} ms/design, "
            f"peak RSS so far {rss:7.0f} MB"
        )
    print("\nscaling with the horizon (N = 1000):")
    for Th in (1.0, 2.5, 5.0, 10.0):
        r = roads.two_bump(duration=Th)
        batch.simulate_batch(tab.iloc[:1], r, T=Th)
        t0 = time.perf_counter()
        batch.simulate_batch(tab, r, T=Th)
        el = time.perf_counter() - t0
        print(f"  T = {Th:5.1f} s: {el:7.2f} s total, {el / N * 1e3:6.3f} ms/design")


if __name__ == "__main__":
    main()
