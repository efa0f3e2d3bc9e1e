"""Compiling the batch engine's kernels: LLVM options while a lane kernel compiles, a
file lock so one process at a time compiles, and a numba cache that follows the sources
a kernel compiles in (:func:`cache_on_sources`). :func:`~suspension_ctrl.engine.run.precompile`
compiles them ahead of use.

Nothing is probed or set at import: the CPU's vector width is read, and LLVM's options
set, when a kernel first compiles.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import os
import sys
import tempfile
import threading
import types
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

__all__ = ["cache_on_sources"]


@functools.cache
def _content_stamp(path: str) -> tuple[str, str]:
    with open(path, "rb") as fh:
        return (os.path.basename(path), hashlib.sha256(fh.read()).hexdigest())


def cache_on_sources(fn: Any, modules: Sequence[types.ModuleType]) -> Any:
    """Make a cached kernel's numba cache stale when any of ``modules``' sources change.

    numba keys its cache on the kernel's own file: a module-level constant it froze
    (a column's position from :mod:`~suspension_ctrl.engine.layout`) or a function it
    inlined (:mod:`~suspension_ctrl.equations`) can change without the kernel's file
    changing, and the cache would then load a kernel that reads the old layout. The
    kernel's cache stamp here is its own file's and every module's in ``modules``
    (a hash of each file's content, as numba's own stamp).

    Where the cache lives: numba's default (``__pycache__`` beside the source, else the
    user's cache folder), or, when the ``NUMBA_CACHE_DIR`` environment variable names a
    folder, a subfolder of it named by that content stamp. Two copies of the same sources
    (a checkout and an installed wheel, several virtual environments) then share their
    compiled kernels: numba's own subfolder is named by the source's path, so each copy
    would compile everything again (about 3 minutes for the engine's kernels).

    Parameters
    ----------
    fn : numba dispatcher
        A kernel decorated with ``cache=True``, not yet compiled.
    modules : sequence of module
        The modules whose constants or functions it compiles in.

    Returns
    -------
    numba dispatcher
        ``fn``, its cache replaced.

    Examples
    --------
    The lane kernels' stamps name the layout first:

    >>> from suspension_ctrl.engine import kernels
    >>> stamp = kernels._blocks_linear._cache._impl.locator.get_source_stamp()
    >>> stamp[1][0][0]
    'layout.py'
    """
    from numba.core import caching, config

    extra = tuple(_content_stamp(str(m.__file__)) for m in modules)

    class Stamped:
        def get_source_stamp(self) -> Any:
            return (super().get_source_stamp(), extra)  # type: ignore[misc]

    class SharedStamped(Stamped, caching.UserProvidedCacheLocator):
        # under NUMBA_CACHE_DIR: a folder named by the content (not the path) of every
        # source the kernel compiles in, so equal sources anywhere find one cache
        def __init__(self, py_func: Any, py_file: str) -> None:
            super().__init__(py_func, py_file)  # type: ignore[no-untyped-call]
            key = hashlib.sha256(repr((_content_stamp(py_file), extra)).encode()).hexdigest()
            self._cache_path = os.path.join(
                getattr(config, "CACHE_DIR", ""), f"suspension_ctrl-{key[:20]}"
            )

    locators = [SharedStamped] + [
        type(f"Stamped{c.__name__}", (Stamped, c), {})
        for c in caching.CompileResultCacheImpl._locator_classes
        if c is not caching.UserProvidedCacheLocator
    ]
    impl = type("StampedImpl", (caching.CompileResultCacheImpl,), {"_locator_classes": locators})
    cache = type("StampedCache", (caching.FunctionCache,), {"_impl_class": impl})
    fn._cache = cache(fn.py_func)
    return fn


#: One thread at a time sets LLVM's process-wide options and redirects stderr.
_OPTIONS_LOCK = threading.RLock()


@functools.cache
def _llvm_options() -> tuple[tuple[str, ...], tuple[str, ...]]:
    """LLVM options for a lane kernel's compilation and the defaults restored after it.

    Read from the CPU when a kernel first compiles (not at import): 512-bit vectors on
    AVX-512 CPUs, nothing elsewhere.
    """
    import llvmlite.binding as llvm

    avx512 = "+avx512f" in llvm.get_host_cpu_features().flatten().split(",")
    if not avx512:
        return (), ()
    return ("-force-vector-width=8",), ("-force-vector-width=0",)  # 0: the vectoriser chooses


@contextlib.contextmanager
def _vector_options() -> Iterator[None]:
    """LLVM options while a lane kernel compiles (once per machine: the result is cached).

    On AVX-512 CPUs LLVM keeps 256-bit vectors by default; 512-bit ones run the lane
    loops 1.1-1.3x faster here (``benchmarks/batch_speed.py``). The option is global to
    LLVM, so it is set for this compilation only. With a forced width LLVM prints a
    "remark: loop not vectorized" line for every loop it leaves scalar (the scalar fix-up
    loops, by design); those lines are dropped and anything else written to stderr
    meanwhile is passed on.
    """
    import llvmlite.binding as llvm

    options, defaults = _llvm_options()
    with _OPTIONS_LOCK, tempfile.TemporaryFile() as tmp:
        sys.stderr.flush()
        saved = os.dup(2)
        os.dup2(tmp.fileno(), 2)
        for opt in options:
            llvm.set_option("", opt)
        try:
            yield
        finally:
            for opt in defaults:
                llvm.set_option("", opt)
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            rest = [
                ln
                for ln in tmp.read().decode(errors="replace").splitlines(keepends=True)
                if not ln.startswith("remark: ")
            ]
            if rest:
                sys.stderr.write("".join(rest))


@contextlib.contextmanager
def _compile_lock(name: str) -> Iterator[None]:
    """One process at a time compiles a lane kernel; the others wait and load its cache
    (pytest-xdist workers, dask workers on one machine): each compile takes about 9 s."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover  (not POSIX: no lock, each process compiles)
        yield
        return
    # keyed by where the cache is: each checkout (or install) has its own numba cache, so
    # two of them need not wait for each other's compiles, unless NUMBA_CACHE_DIR gives
    # them one (cache_on_sources)
    from numba.core import config

    place = getattr(config, "CACHE_DIR", "") or str(Path(__file__).resolve().parent)
    where = hashlib.sha1(place.encode()).hexdigest()[:10]
    path = Path(tempfile.gettempdir()) / f"suspension_ctrl-{os.getuid()}-{where}-{name}.lock"
    with open(path, "a") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)
