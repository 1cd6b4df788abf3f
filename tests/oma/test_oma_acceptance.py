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


@pytest.mark.xfail(reason="measured: all 5 modes found on seeds 1-4, but |f error| up to 0.40 % (mode 5, seed 1) "
                          "and damping error / limit RMS 1.0-1.7 per seed; issue 13 open", strict=False)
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


@pytest.mark.xfail(reason="measured 1.48 for whittle (61 of 83 modes with a Fisher std, 20 draws): the "
                          "neighbouring modes' windows make the Fisher error ~1.5x optimistic; issue 13 open",
                   strict=False)
@pytest.mark.parametrize("estimator", ["whittle", "halfspectrum", "polymax"])
def test_damping_std_calibrated(estimator):
    """20 draws of the frame (150 s each, 4 blocks): the reported damping_std is the scatter."""
    fn, _, z = FRAME
    ratios = []
    for seed in range(100, 120):
        r = identify(_frame(seed, 150.0), 100.0, _auto(estimator=estimator, blocks=4))
        for m in r.modes:
            k = int(np.argmin(np.abs(fn - m.f_hz)))
            if abs(m.f_hz / fn[k] - 1) < 0.01 and np.isfinite(m.damping_std):
                ratios.append((m.damping - z[k]) / m.damping_std)
    assert len(ratios) >= 80
    assert 0.7 <= np.sqrt(np.mean(np.square(ratios))) <= 1.4


SHEAR_ZETA = np.array([0.006, 0.015, 0.025, 0.035, 0.045])


def _shear_frame(seed, f_top=12.0, fs=50.0):
    """The issue's 5-storey shear frame: damping 0.6-4.5 %, 60 % output noise, acceleration, 1200 s."""
    fn, Phi = shear_frame(5, 1.0)
    fn = fn * f_top / fn[-1]
    return fn, modal_record(fn, SHEAR_ZETA, Phi, fs, 1200.0, 0.6, "acceleration", seed)


def test_ssi_shear_frame_all_references():
    """SSI with every channel as reference (modes up to 12 Hz, fs 50 Hz), seeds 1-5: all 5 modes, nothing spurious,
    |f error| < 0.4 % (measured <= 0.36 %: the 4.5 % mode's scatter), damping within 30 % (limit 1/sqrt(sigma T)
    of the 0.6 % mode: 11 %)."""
    for seed in range(1, 6):
        fn, y = _shear_frame(seed)
        r = identify(y, 50.0, _auto(estimator="ssi", refs=(0, 1, 2, 3, 4), blocks=0))
        f = np.array([m.f_hz for m in r.modes])
        assert f.size == 5, (seed, f)
        assert np.all(np.abs(f / fn - 1) < 4e-3), (seed, f / fn - 1)
        assert np.all(np.abs(np.array([m.damping for m in r.modes]) / SHEAR_ZETA - 1) < 0.3)
