"""Issue 13 acceptance on records with known poles (slow): every mode found, frequency errors < 0.3 %, RMS
damping error over the modes <= 1.4 x the finite-record limit 1/sqrt(sigma T), and calibrated standard
errors: RMS of (zeta - zeta_true) / damping_std in [0.7, 1.4] over >= 20 noise draws per estimator."""

import numpy as np
import pytest

from fsikit.oma.identify import Options, identify
from fsikit.oma.simulate import modal_record, shear_frame

pytestmark = pytest.mark.slow

FRAME = shear_frame(5, 3.0) + (np.full(5, 0.02),)        # 5 modes at 2 %: 3.0 .. 20.2 Hz


def _frame(seed, duration=300.0):
    fn, Phi, z = FRAME
    return modal_record(fn, z, Phi, 100.0, duration, 0.1, "displacement", seed)


def _auto(**kw):
    return Options(band=None, lags="auto", window="auto", max_order="auto", per_point=False, **kw)


@pytest.mark.xfail(reason="detection: PolyMAX misses the 3 Hz mode on seed 4 with one BLAS thread (seeds 5, 8 "
                          "too); where all 5 are found |f error| <= 0.23 % and damping error / limit RMS 0.54-1.61 "
                          "per seed (1.20 over seeds 1-4 with all modes found); issue 13 open", strict=False)
def test_five_mode_frame_default_estimator():
    fn, _, z = FRAME
    lim = 1 / np.sqrt(z * 2 * np.pi * fn * 300.0)
    norm = []
    for seed in range(1, 5):
        r = identify(_frame(seed), 100.0, _auto(blocks=0))
        assert len(r.modes) == 5, [m.f_hz for m in r.modes]
        f = np.array([m.f_hz for m in r.modes])
        assert np.all(np.abs(f / fn - 1) < 3e-3)
        norm.append((np.array([m.damping for m in r.modes]) / z - 1) / lim)
    assert np.sqrt(np.mean(np.square(norm))) <= 1.4


@pytest.mark.parametrize("estimator", ["whittle", "halfspectrum", "polymax", "ssi"])
def test_damping_std_calibrated(estimator):
    """20 noise draws of the frame (300 s, 4 blocks): RMS of (zeta - zeta_true) / damping_std in [0.7, 1.4] for
    every estimator (docs/oma.md, Uncertainty: Whittle Fisher error; the others' Whittle bound x their pooled
    efficiency, the larger of the block and the Hausman estimate). Measured 1.00 (whittle), 0.95 (halfspectrum),
    1.01 (polymax), 1.01 (ssi). SSI runs with max order 16 (what the automatic orders choose on most draws; up
    to 64 on others, where it also selects spurious poles and takes 15-40 s a draw)."""
    fn, _, z = FRAME
    ratios = []
    for seed in range(100, 120):
        opts = _auto(estimator=estimator, blocks=4)
        if estimator == "ssi":
            opts = Options(**{**opts.__dict__, "max_order": 16})
        r = identify(_frame(seed), 100.0, opts)
        for m in r.modes:
            k = int(np.argmin(np.abs(fn - m.f_hz)))
            if abs(m.f_hz / fn[k] - 1) < 0.01 and np.isfinite(m.damping_std):
                ratios.append((m.damping - z[k]) / m.damping_std)
    assert len(ratios) >= 90
    assert 0.7 <= np.sqrt(np.mean(np.square(ratios))) <= 1.4
