"""How the choice of sliding surface affects performance: the surface study.

The study crosses surface families, slopes, boundary layers and sprung masses on the
batch engine (:func:`suspension_ctrl.sweep.sweep`) and returns the metrics table;
:func:`suspension_ctrl.report.study_findings` reads it (the prose lives in the report
layer, not in the study).
"""

from __future__ import annotations

import concurrent.futures as cf
from collections.abc import Sequence
from typing import Any

import pandas as pd

from .._validation import ParameterError
from ..hardware import Hardware
from ..roads import Road
from ..surfaces import family_params
from ..sweep import grid, sweep

__all__ = ["S_VALUES", "PHI_VALUES", "study_grid", "study_roads", "surface_study"]

#: The study's default slopes, 1/s; the paper's S = 5 among them.
S_VALUES = (1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 12.0, 14.0, 17.0, 20.0)
#: The study's default boundary layers, m/s; the paper's phi = 0.05 among them.
PHI_VALUES = (0.01, 0.02, 0.05, 0.1, 0.2)
#: The paper's design point (S in 1/s, phi in m/s), always in the grid.
PAPER_POINT = (5.0, 0.05)


def study_grid(
    n_S: int = len(S_VALUES), n_phi: int = len(PHI_VALUES)
) -> tuple[list[float], list[float]]:
    """Slopes and boundary layers of a study of about ``n_S`` x ``n_phi`` designs.

    At the default sizes: :data:`S_VALUES` and :data:`PHI_VALUES`. Otherwise ``n_S``
    slopes evenly from 1 to 20 1/s rounded to 0.5 1/s, and ``n_phi`` boundary layers
    log-spaced from 0.01 to 0.2 m/s to 2 digits, with the paper's point
    (:data:`PAPER_POINT`) added: so a grid may hold one more value, or fewer after rounding.

    Parameters
    ----------
    n_S : int
        Number of slopes (>= 2).
    n_phi : int
        Number of boundary layers (>= 1).

    Returns
    -------
    tuple of list of float
        ``(S_values, phi_values)``, sorted.

    Examples
    --------
    >>> study_grid(3, 1)
    ([1.0, 5.0, 10.5, 20.0], [0.01, 0.05])
    """
    import numpy as np

    from .._validation import ParameterError

    if (
        isinstance(n_S, bool)
        or not isinstance(n_S, int)
        or n_S < 2
        or isinstance(n_phi, bool)
        or not isinstance(n_phi, int)
        or n_phi < 1
    ):
        raise ParameterError(
            f"n_S must be an integer >= 2 and n_phi an integer >= 1; received {n_S!r}, {n_phi!r}."
        )
    S0, phi0 = PAPER_POINT
    S = (
        list(S_VALUES)
        if n_S == len(S_VALUES)
        else sorted({float(v) for v in np.round(np.linspace(1.0, 20.0, n_S) * 2) / 2} | {S0})
    )
    phi = (
        list(PHI_VALUES)
        if n_phi == len(PHI_VALUES)
        else sorted({float(f"{v:.2g}") for v in np.geomspace(0.01, 0.2, n_phi)} | {phi0})
    )
    return S, phi


def study_roads(T: float = 5.0) -> list[Road]:
    """The study's roads: 5 cm step, the paper's two bumps, ISO 8608 class C at 20 m/s.

    Examples
    --------
    >>> [r.label for r in study_roads()]
    ['step', 'two_bump', 'isoC20']
    """
    from .. import roads as rd

    return [
        rd.step(duration=T),
        rd.two_bump(duration=T),
        rd.iso8608("C", 20.0, duration=T, seed=8608),
    ]


def surface_study(
    *,
    S_values: Sequence[float] | None = None,
    phi_values: Sequence[float] | None = None,
    ms_scales: Sequence[float] = (0.8, 1.0, 1.2),
    tanh_ratio: float = 3.0,
    tanh_width: float = 0.002,
    cubic_S3: float = 1.0e6,
    T: float = 5.0,
    executor: cf.Executor | None = None,
    checkpoint: Any = None,
    progress: bool = True,
    chunk_size: int = 2048,
    hardware: Hardware | None = None,
    families: Sequence[str] = ("linear", "tanh", "cubic"),
) -> pd.DataFrame:
    """How the choice of sliding surface affects performance.

    Crosses three surface families (linear ``S x1``; ``tanh`` with ``S0 = tanh_ratio S``
    at rest; ``cubic`` with ``S3 = cubic_S3``) over ``S_values`` with the boundary layer
    ``phi_values`` and a true sprung mass ``ms_scales`` x nominal, on
    :func:`study_roads`. The other gains are the defaults (``K = 15, L = 50 1/s,
    kst = 0.5 m/s^2``), and the paper's default design (linear, ``S = 5``,
    ``phi = 0.05``) is always in the grid. The body moves by millimetres under this
    controller, so the non-linear families act there: the tanh width is 2 mm and the
    cubic term ``3 S3 x1^2`` adds 12 1/s to the slope at 2 mm. One passive row per mass
    (``controller = "passive"``) gives the baseline.

    Parameters
    ----------
    S_values : sequence of float, optional
        Slopes, 1/s (default 12 values from 1 to 20, with 5).
    phi_values : sequence of float, optional
        Boundary layers, m/s (default 0.01 .. 0.2 with 0.05).
    ms_scales : sequence of float
        True sprung mass over the nominal.
    tanh_ratio : float
        ``S0 / S`` of the tanh family.
    tanh_width : float
        Width of the tanh family, m (default 2 mm).
    cubic_S3 : float
        Cubic coefficient, 1/(s m^2) (default 1e6).
    T : float
        Horizon, s.
    executor, checkpoint, progress, chunk_size, hardware
        As :func:`sweep`.
    families : sequence of str
        Surface families of :data:`~suspension_ctrl.surfaces.SURFACE_FAMILIES` with a
        slope ``S`` (the paper's ``linear, tanh, cubic`` by default; ``travel``,
        ``travel-tanh``, ``travel-cubic``, ``travel-rate``, ``travel-rate-tanh``,
        ``travel-rate-cubic`` put the surface on the suspension travel); a tanh or cubic
        shape takes ``tanh_ratio, tanh_width`` or
        ``cubic_S3``.

    Raises
    ------
    ParameterError
        A family that is unknown or has no slope ``S`` (``state``: sweep its ``c1, c3,
        c4`` with :func:`~suspension_ctrl.sweep.sweep`).

    Returns
    -------
    pandas.DataFrame
        The :func:`sweep` table.

    Examples
    --------
    >>> df = surface_study(S_values=[5.0], phi_values=[0.05], ms_scales=[1.0], T=0.5,
    ...                    progress=False)
    >>> sorted(df["family"].unique())
    ['cubic', 'linear', 'tanh']
    """
    S_values = sorted(set(S_values if S_values is not None else S_VALUES))
    phi_values = sorted(set(phi_values if phi_values is not None else PHI_VALUES))
    fams = []
    params = family_params()
    for fam in families:
        if fam not in params or "S" not in params[fam]:
            raise ParameterError(
                f"surface_study families must be surface families with a slope S, some of "
                f"{[f for f, ps in params.items() if 'S' in ps]}; received {fam!r}."
            )
    for fam in families:
        g = grid(family=[fam], S=S_values, phi=phi_values, ms_scale=list(ms_scales))
        if "S0" in params[fam]:
            g["S0"] = tanh_ratio * g["S"]
            g["width"] = tanh_width
        if "S3" in params[fam]:
            g["S3"] = cubic_S3
        g["controller"] = "smc-dob"
        fams.append(g)
    fams.append(grid(family=["linear"], controller=["passive"], ms_scale=list(ms_scales)))
    space = pd.concat(fams, ignore_index=True)
    return sweep(
        space,
        study_roads(T),
        T=T,
        executor=executor,
        checkpoint=checkpoint,
        hardware=hardware,
        progress=progress,
        chunk_size=chunk_size,
    )
