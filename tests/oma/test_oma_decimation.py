"""Oversampled records: analysed at the sampling rate their content needs (fsikit.oma.auto.decimation).

Real records are often sampled at 200-1000 Hz for modes below 20 Hz. Over a band of which the modes fill a tenth, a
low-order PolyMAX spends its poles on the noise floor: before this, a 10-storey frame at 200 Hz lost its 1 Hz mode
and a lightly damped frame at 500 Hz two of its eight.
"""

import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fsikit.oma import auto, spectra, whittle
from fsikit.oma.identify import Options, identify
from fsikit.oma.simulate import modal_record, shear_frame

sys.path.insert(0, str(Path(__file__).resolve().parent))
from exact_records import exact_record  # noqa: E402  (written as an outside program would: matrix exponential)

AUTO = dict(band=None, lags="auto", window="auto", max_order="auto", response="acceleration")


@settings(max_examples=25, deadline=None)
@given(n=st.integers(200, 3000), q=st.integers(2, 9), seed=st.integers(0, 2 ** 16))
def test_decimation_keeps_every_periodogram_line_below_the_new_nyquist(n, q, seed):
    """The decimated record's periodogram is the record's own at every line below fs / (2 q), for any length and
    factor (the first N // q x q samples): an ideal anti-alias filter, nothing bent near the new Nyquist."""
    y = np.random.default_rng(seed).standard_normal((2, n))
    fs, m = 100.0, n // q
    f0, P0 = whittle.periodogram(y[:, :m * q], fs)
    f1, P1 = whittle.periodogram(spectra.decimate(y, q), fs / q)
    k = f1 < fs / (2 * q) - 1e-9
    assert np.allclose(f1[k], f0[:k.sum()])
    assert np.allclose(P1[:, k][:, 1:], P0[:, :k.sum()][:, 1:], rtol=1e-9, atol=1e-12 * P0.max())


def test_content_edge_of_white_noise_is_nyquist_and_nothing_is_cut():
    """A record without a noise floor above its content (white noise, or modes up to fs/2) is never decimated."""
    y = np.random.default_rng(1).standard_normal((4, 120_000))
    assert auto.content_edge(y, 100.0) == pytest.approx(50.0, rel=0.01)
    assert auto.decimation(y, 100.0) == (1, "")
    fn, phi = shear_frame(4, 8.0)            # 8 .. 43 Hz of a 100 Hz record
    y = modal_record(fn, np.full(4, 0.02), phi, 100.0, 600.0, 0.1, "acceleration", 2)
    assert auto.decimation(y, 100.0)[0] == 1


def test_content_edge_sits_above_the_last_mode():
    """Modes 1-13 Hz at 200 Hz (10 % noise): the edge is above the 13.2 Hz mode and below a quarter of fs, so the
    record is analysed at 100 Hz; a given band's upper edge decides instead when there is one."""
    fn, phi = shear_frame(10, 1.0)
    y = modal_record(fn, np.full(10, 0.02), phi, 200.0, 300.0, 0.1, "acceleration", 4)
    edge = auto.content_edge(y, 200.0)
    assert fn.max() < edge < 50.0
    assert auto.decimation(y, 200.0)[0] == 2
    assert auto.decimation(y, 200.0, band_hi=10.0)[0] == 5


def test_a_frame_at_200_hz_keeps_its_lowest_mode():
    """The 10-storey frame (1-13.2 Hz, 2 %) sampled at 200 Hz for 600 s: all ten modes within 0.5 %, as at 100 Hz
    (the whole band 0-100 Hz lost the 1 Hz mode: 'at a band edge' of lags chosen for 12 Hz)."""
    fn, phi = shear_frame(10, 1.0)
    y = modal_record(fn, np.full(10, 0.02), phi, 200.0, 600.0, 0.1, "acceleration", 6)
    r = identify(y, 200.0, Options(**AUTO))
    f = np.array([m.f_hz for m in r.modes])
    assert r.settings.decimation == 2 and "decimation" in r.settings.chosen
    assert f.size == fn.size, f
    assert np.all(np.abs(np.sort(f) / fn - 1) < 5e-3), f


def test_a_lightly_damped_frame_at_500_hz_gives_all_its_modes():
    """A steel-frame-like record: 8 modes 1.6-19.3 Hz at 0.15-0.25 %, 240 s at 500 Hz (10 channels, exact
    discretisation, 10 % noise). All 8 within 0.2 % in f, each damping within 4 std of the truth (the whole band
    gave 6: the 1.6 Hz mode silently, the 19.3 Hz one 'not confirmed')."""
    fn, phi = shear_frame(10, 1.6)
    fn, phi = fn[:8], phi[:8]
    z = np.linspace(0.0015, 0.0025, 8)
    y = exact_record(fn, z, phi, 500.0, 240.0, 0.1, "acceleration", 3)
    r = identify(y, 500.0, Options(**AUTO, blocks=0, per_point=False))
    assert r.settings.decimation >= 4
    f = np.array([m.f_hz for m in r.modes])
    assert f.size == fn.size, f
    order = np.argsort(f)
    assert np.all(np.abs(f[order] / fn - 1) < 2e-3), f
    zeta = np.array([m.damping for m in r.modes])[order]
    std = np.array([m.damping_std for m in r.modes])[order]
    assert np.all(np.abs(zeta - z) < 4 * std), (zeta, z, std)


def test_no_decimation_with_lags_given_or_turned_off():
    """Lags given in samples are the record's samples: such a run is not decimated, nor one with decimate=False."""
    fn, phi = shear_frame(3, 1.0)
    y = modal_record(fn, np.full(3, 0.02), phi, 200.0, 300.0, 0.1, "acceleration", 1)
    o = dict(AUTO, blocks=0, per_point=False)
    assert identify(y, 200.0, Options(**{**o, "lags": 4096})).settings.decimation == 1
    assert identify(y, 200.0, Options(**o, decimate=False)).settings.decimation == 1
