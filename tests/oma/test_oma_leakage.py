"""The periodogram's leakage and its correction (fsikit.oma.whittle_estimator.leakage_corrected).

The expected periodogram of a stationary record of N samples is the spectrum seen through the Fejer kernel: its
correlation is the process's times the triangle ``1 - |tau| / N``. For a damped exponential ``u^tau``,
``u = e^{(lambda - i omega) dt}``, the triangle-weighted sum has the closed form
``1 / (1 - u) - u (1 - u^N) / (N (1 - u)^2)`` (Sykulski et al., Biometrika 106, 2019, the debiased Whittle
likelihood). Fitted to it, the Whittle likelihood of the raw periodogram finds ``sigma + 1 / T``.
"""

import numpy as np
import pytest

from fsikit.oma import whittle
from fsikit.oma.whittle_estimator import leakage_corrected


def _expected_periodogram(sig, w0, T, fs, k):
    """E[I_k] of a record of ``T`` s at ``fs`` whose correlation is ``e^{-sig |tau|} cos(w0 tau)`` (unit variance)."""
    N, dt = int(round(T * fs)), 1.0 / fs
    wk = 2 * np.pi * k / T
    out = np.zeros(k.size)
    for lam in (-sig + 1j * w0, -sig - 1j * w0):
        u = np.exp((lam - 1j * wk) * dt)
        G = 1 / (1 - u) - u * (1 - u ** N) / (N * (1 - u) ** 2)        # sum_{tau=0}^{N-1} (1 - tau / N) u^tau
        out += G.real - 0.5                                              # lags tau and -tau, lag 0 once
    return out


@pytest.mark.parametrize("sigma_t", [5.0, 10.0, 30.0])
def test_whittle_on_the_expected_periodogram_finds_sigma_plus_one_over_t(sigma_t):
    """A 1 Hz mode in 600 s at 20 Hz with sigma T = 5, 10, 30: fsikit's Whittle fit of the exact expected periodogram
    (no noise: the estimator's limit) decays at sigma + (1.00 ... 1.04) / T, and the correction leaves at most
    0.04 / T (the next order, 1 / (sigma T^2), is 0.2 / T at sigma T = 5)."""
    fs, T, w0 = 20.0, 600.0, 2 * np.pi * 1.0
    sig = sigma_t / T
    k = np.arange(1, int(T * fs) // 2)
    P = _expected_periodogram(sig, w0, T, fs, k) + 1e-6
    lam = whittle.whittle_poles(k / T, P[None, :], np.array([-sig + 1j * w0]), fs, 25.0, (0.0, fs / 2))[0][0]
    assert (-lam.real[0] - sig) * T == pytest.approx(1.0, abs=0.05)
    assert abs(-leakage_corrected(lam, T).real[0] - sig) * T < 0.05
    assert leakage_corrected(lam, T).imag[0] == lam.imag[0]


def test_correction_is_at_most_half_the_decay():
    """Where sigma T < 2 the mode is at the record's resolution: the correction stops at half the fitted decay, and
    a pole without a value stays without one."""
    T = 100.0
    lam = np.array([-0.5 / T + 6j, -10.0 / T + 6j, np.nan + 0j])
    out = leakage_corrected(lam, T)
    assert out[0].real == pytest.approx(-0.25 / T) and out[1].real == pytest.approx(-9.0 / T)
    assert np.isnan(out[2])
