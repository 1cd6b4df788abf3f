"""Harmonics of the loads are not modes (fsikit.oma.harmonics; Brincker, Andersen & Møller, IMAC 2000).

A band-filtered structural response under random loads is Gaussian: its envelope fluctuates, with var/mean^2 of
|x|^2 equal to 1 - 1/L for L equally weighted lines. A sinusoid's envelope is constant.
"""

import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fsikit.oma import harmonics
from fsikit.oma.identify import Options, identify
from fsikit.oma.simulate import shear_frame, true_poles

sys.path.insert(0, str(Path(__file__).resolve().parent))
from exact_records import exact_record  # noqa: E402


def test_envelope_of_two_lines_beats():
    """Two lines of amplitudes a, b over the whole period: |x|^2 = a^2 + b^2 + 2 a b cos(.), so the statistic is
    2 a^2 b^2 / (a^2 + b^2)^2 exactly (0.5 for equal lines: the beat of two modes, or of a mode's two lines)."""
    for a, b, gap in ((1.0, 1.0, 1), (1.0, 0.3, 3), (2.0, 0.5, 7)):
        X = np.zeros(10, dtype=complex)
        X[1], X[1 + gap] = a, b * np.exp(0.7j)
        assert harmonics.envelope_cv2(X, trim=0.0) == pytest.approx(2 * a * a * b * b / (a * a + b * b) ** 2, rel=1e-9)


def test_envelope_of_gaussian_lines_fluctuates():
    """L independent complex Gaussian lines of one variance (a mode's band under random loads): the statistic is
    far from a harmonic's 0 -- never below 0.1 in 4000 draws for L >= 17 (the bands of fsikit.oma.harmonics hold
    at least 17 lines), mean above 0.8."""
    rng = np.random.default_rng(2)
    for L in (17, 33, 65):
        Z = rng.standard_normal((4000, L)) + 1j * rng.standard_normal((4000, L))
        c = harmonics.envelope_cv2(Z)
        assert c.min() > harmonics.HARMONIC_CV2 and c.mean() > 0.8, (L, c.min(), c.mean())


@settings(max_examples=30, deadline=None)
@given(k=st.integers(0, 15), L=st.integers(2, 16), a=st.floats(0.1, 10.0), phase=st.floats(0, 6.3))
def test_envelope_of_one_line_is_constant(k, L, a, phase):
    """A sinusoid (one line of the band, any amplitude and phase) has a constant envelope: exactly 0."""
    X = np.zeros(max(L, k + 1), dtype=complex)
    X[k] = a * np.exp(1j * phase)
    assert harmonics.envelope_cv2(X) < 1e-20


def test_a_sinusoid_between_two_lines_is_a_harmonic():
    """A 12 Hz sinusoid midway between two lines of a 240 s record, in broadband noise, on 3 channels: c < 0.02 and
    p < 1e-3 (a mode would put independent random amplitudes on the two lines, which beat)."""
    rng = np.random.default_rng(5)
    fs, T = 100.0, 240.0
    t = np.arange(int(fs * T)) / fs
    f0 = 12.0 + 0.5 / T
    y = np.array([1.0, -0.6, 0.3])[:, None] * np.sin(2 * np.pi * f0 * t + 0.4) + 0.05 * rng.standard_normal((3, t.size))
    c, p = harmonics.harmonics(y, fs, [complex(true_poles([f0], [2e-4])[0])])[0]
    assert c < 0.02 and p < harmonics.HARMONIC_P


@pytest.mark.parametrize("sigma_t", [0.3, 2.0, 10.0])
def test_modes_of_any_width_are_rarely_called_harmonics(sigma_t):
    """The bands of a mode under random loads (Gaussian lines weighted by its Lorentzian, sigma T from a third of
    the record's resolution to 10, plus white noise), 300 draws: called a harmonic in at most 1 % (the test's
    level is 1e-3 per pole)."""
    rng = np.random.default_rng(int(10 * sigma_t))
    T, f0 = 240.0, 12.0
    k = np.arange(2860, 2901)
    f = k / T
    lam = complex(-sigma_t / T + 2j * np.pi * f0)
    w = 1.0 / ((2 * np.pi * f - lam.imag) ** 2 + lam.real ** 2)
    called = 0
    for _ in range(300):
        Z = (rng.standard_normal((2, k.size)) + 1j * rng.standard_normal((2, k.size))) * np.sqrt(w)
        Z += 0.01 * np.sqrt(w.max()) * (rng.standard_normal(Z.shape) + 1j * rng.standard_normal(Z.shape))
        c, p = harmonics.harmonic_test(f, Z * np.array([[1.0], [0.5]]), lam)
        called += c < harmonics.HARMONIC_CV2 and p < harmonics.HARMONIC_P
    assert called <= 3, called


def test_a_wandering_12_hz_harmonic_on_a_steel_frame_record_is_no_mode():
    """The 240 s steel-frame-like record (8 modes 1.6-19.3 Hz, 0.15-0.25 %) with a 12 Hz sinusoid of slowly
    wandering phase in every channel (a machine): before, 9 modes with one at 12.000 Hz, 0.03 %; now the 8 modes,
    the harmonic named in the warnings, and the 13.35 Hz mode beside it as without the harmonic (the harmonic stays
    in the model of the record's lines)."""
    fn, phi = shear_frame(10, 1.6)
    fn, phi = fn[:8], phi[:8]
    y = exact_record(fn, np.linspace(0.0015, 0.0025, 8), phi, 100.0, 240.0, 0.1, "acceleration", 3)
    rng = np.random.default_rng(3)
    n = y.shape[1]
    phase = 2 * np.pi * 12.0 * np.arange(n) / 100.0 + np.cumsum(0.02 * rng.standard_normal(n))
    yh = y + 0.3 * y.std(axis=1, keepdims=True) * rng.uniform(0.5, 1.5, (10, 1)) * np.sin(phase)[None, :]
    o = Options(band=None, lags="auto", window="auto", max_order="auto", per_point=False, blocks=0,
                response="acceleration")
    r, r0 = identify(yh, 100.0, o), identify(y, 100.0, o)
    f = np.sort([m.f_hz for m in r.modes])
    assert f.size == fn.size and np.all(np.abs(f / fn - 1) < 2e-3), f
    assert any("harmonic of the loads" in w and "12.0" in w for w in r.warnings)
    if r.settings.lags_pole_hz is not None and abs(r.settings.lags_pole_hz / 12.0 - 1) < 5e-3:
        assert any("automatic lags" in w and "harmonic" in w for w in r.warnings)   # the lags it set are named
    z, z0 = ({round(m.f_hz, 1): m.damping for m in res.modes} for res in (r, r0))
    assert abs(z[13.3] - z0[13.3]) < 0.2 * z0[13.3]
    assert not any("harmonic" in w for w in r0.warnings)
