"""Shared fixtures."""

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

import suspension_ctrl as sc  # noqa: E402


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)


@pytest.fixture(params=["lin-kanellakopoulos", "matlab-robust"])
def preset_params(request):
    return sc.preset(request.param)
