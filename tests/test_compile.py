"""The engine's numba cache (engine/compile.py): stale when a source it compiles in
changes, shared between copies of the same sources under ``NUMBA_CACHE_DIR``."""

import os
import subprocess
import sys
import textwrap

import pytest

_KERNEL = textwrap.dedent(
    """
    import numba
    import dep
    from suspension_ctrl.engine.compile import cache_on_sources

    @numba.njit(cache=True)
    def f(x):
        return x + dep.OFFSET

    cache_on_sources(f, [dep])
    """
)
_RUN = (
    "import kmod; v = kmod.f(1.0); s = kmod.f.stats; "
    "print(v, sum(s.cache_hits.values()), sum(s.cache_misses.values()))"
)


def _copy(where, offset):
    where.mkdir()
    (where / "kmod.py").write_text(_KERNEL)
    (where / "dep.py").write_text(f"OFFSET = {offset}\n")
    return where


def _run(where, cache):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache), PYTHONDONTWRITEBYTECODE="1")
    env["PYTHONPATH"] = os.pathsep.join([str(where), env.get("PYTHONPATH", "")])
    out = subprocess.run(
        [sys.executable, "-c", _RUN],
        cwd=where,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
        check=True,
    ).stdout.split()
    return float(out[0]), int(out[1]), int(out[2])


@pytest.mark.slow  # four fresh processes that import numba: about 10 s
def test_copies_of_equal_sources_share_the_cache_and_a_changed_dependency_is_stale(tmp_path):
    cache = tmp_path / "cache"
    a = _copy(tmp_path / "checkout", 2.0)
    b = _copy(tmp_path / "site-packages", 2.0)  # the same sources at another path
    c = _copy(tmp_path / "edited", 5.0)  # the kernel's own file unchanged, its dependency not
    assert _run(a, cache) == (3.0, 0, 1)  # compiled
    assert _run(b, cache) == (3.0, 1, 0)  # loaded: equal sources elsewhere
    assert _run(c, cache) == (6.0, 0, 1)  # compiled again: the frozen constant changed
    assert _run(a, cache) == (3.0, 1, 0)  # the first copy's entry is still there
