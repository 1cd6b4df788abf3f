"""The Whittle significance test of a detector pole (``whittle.significance``, ``identify.significant``): under
the null (no mode at the pole) the likelihood ratio is chi-square (Wilks), a broad pole beside a lightly damped
mode that is not in the record fails the test, the same broad mode present in the record passes it."""

import numpy as np

from fsikit.oma import whittle
from fsikit.oma.identify import significant
from fsikit.oma.simulate import true_poles

FS, T, BAND = 100.0, 200.0, (5.0, 15.0)
F = np.arange(int(BAND[0] * T), int(BAND[1] * T) + 1) / T           # the record's DFT lines [Hz]


def _spectrum(lam, amp, noise=1.0):
    C = np.asarray(amp, dtype=float) * (1 + 1j * lam.real / lam.imag)
    return whittle.modal_spectrum(F, FS, lam, C, np.array([2 * C.real.sum() + noise, 0.0]))


def test_null_statistic_is_chi_square():
    """A pole of pure white noise, its residue fitted (real and imaginary part, pole held): Wilks' chi-square
    with 2 degrees of freedom, mean 2 and variance 4, over 300 periodograms (3 standard errors)."""
    lam = true_poles([10.0], [0.02])
    rng = np.random.default_rng(1)
    lr = np.array([whittle.significance(F, rng.exponential(1.0, (1, F.size)), lam, FS, limits=BAND)[0]
                   for _ in range(300)])
    assert abs(lr.mean() - 2.0) < 3 * 2.0 / np.sqrt(300)
    assert abs(lr.var() - 4.0) < 3 * 4.0 * np.sqrt(2 / 300) * 1.5
    assert not significant(np.repeat(lam, lr.size), lr, BAND, T)[0].any()


def test_broad_companion_of_a_light_mode():
    """A 0.2 % mode at 10 Hz, peak/noise ~ 100; a 2 % pole 0.3 Hz below it (within its own half-power bandwidth
    0.4 Hz, the split PolyMAX pole of the virtual S15 records): not significant on 20 periodograms of the single
    mode, and the true mode alone is (the broadest insignificant pole is dropped first: beside it, freed, the
    broad pole can take the light mode's peak); with a real 2 % mode there (peak/noise ~ 3) both are."""
    light, broad = true_poles([10.0], [0.002]), true_poles([9.7], [0.02])
    lam = np.concatenate([broad, light])
    rng = np.random.default_rng(2)
    for amp, expect in (([0.0, 1.0], False), ([0.5, 1.0], True)):
        S = _spectrum(lam, amp)
        for _ in range(20):
            P = S * rng.exponential(1.0, (2, F.size))
            keep = significant(lam, whittle.significance(F, P, lam, FS, limits=BAND), BAND, T)[0]
            assert keep[0] == expect
            if expect:
                assert keep[1]
            else:
                assert significant(light, whittle.significance(F, P[1:], light, FS, limits=BAND), BAND, T)[0][0]
