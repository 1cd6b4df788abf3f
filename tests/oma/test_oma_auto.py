"""Issue 13: automatic settings, all channels (independent of the reference order), SSI-cov, bad input."""

import json

import numpy as np
import pytest

from fsikit.cli import main
from fsikit.errors import InputError
from fsikit.oma import spectra, ssi
from fsikit.oma.identify import Options, check_options, identify
from fsikit.oma.simulate import modal_record, shear_frame, true_poles


def test_ssi_exact_correlations_give_the_poles():
    """On exact correlations R_k = Re sum C_r exp(lambda_r k dt) the SSI-cov poles at order 2 are the true ones."""
    fs = 100.0
    lam = true_poles([10.0, 13.0], [0.02, 0.03])
    k = np.arange(400) / fs
    C = np.array([[1.0, 0.5, -0.3], [0.4, -1.0, 0.8]]) * np.array([1 - 0.1j, 0.7 + 0.2j])[:, None]
    R = np.real(np.einsum("rl,rk->kl", C, np.exp(np.outer(lam, k))))[:, :, None]     # (lags, 3 outputs, 1 ref)
    P = ssi.ssi_poles(R, fs, [2], rows=20, band=(0, 50))
    got = np.sort_complex(np.array([p.lam for p in P[2]]))
    assert np.allclose(got, np.sort_complex(lam), rtol=1e-8)


def test_ssi_reference_order_does_not_matter():
    """Permuting the references permutes the columns of the block Toeplitz matrix: same poles at every order."""
    fn, Phi = shear_frame(3, 3.0)
    y = modal_record(fn, [0.02, 0.03, 0.04], Phi, 50.0, 120.0, 0.3, "acceleration", 2)
    R = spectra.correlations(y, 60, [0, 2], unbiased=True)
    a = ssi.ssi_poles(R, 50.0, range(1, 13), 30, (0, 25))
    b = ssi.ssi_poles(R[:, :, ::-1], 50.0, range(1, 13), 30, (0, 25))
    for n in a:
        assert np.allclose([p.lam for p in a[n]], [p.lam for p in b[n]], rtol=1e-8)


def test_mpc_of_real_circular_and_45_degree_shapes():
    """Modal phase collinearity (Pappa et al. 1993): 1 for a real shape at any complex scaling, 0 for [1, i],
    1/2 for [1, exp(i pi/4)] (sxx = 3/2, syy = sxy = 1/2)."""
    real = np.array([1.0, -0.5, 0.3]) * np.exp(0.7j)
    got = ssi.mpc(np.column_stack([real, [1, 1j, 0], [1, np.exp(1j * np.pi / 4), 0]]))
    assert np.allclose(got, [1.0, 0.0, 0.5], atol=1e-12)


def test_ssi_keeps_a_mode_in_the_lowest_2_percent_of_the_band():
    """SSI never sees the band: a 2 Hz mode of a 256 Hz record (below 2 % of 0 .. fs/2, the frequency-domain
    edge rule) is found with the default whole band (it was dropped although stable at every order). Both modes
    within 1 %: the frequency scatter of a 2 % mode in 240 s is zeta / sqrt(sigma T) = 0.16 % (5.2 Hz)."""
    fn, Phi = shear_frame(2, 2.0)
    y = modal_record(fn, [0.02, 0.02], Phi, 256.0, 240.0, 0.2, "acceleration", 3)
    r = identify(y, 256.0, Options(band=None, lags="auto", window="auto", max_order="auto", estimator="ssi",
                                   refs=(0, 1), blocks=0, per_point=False, decimate=False))   # the whole band
    f = np.array([m.f_hz for m in r.modes])
    assert np.all(np.min(np.abs(f[None, :] / fn[:, None] - 1), axis=1) < 1e-2), f


def test_ssi_block_rows_beyond_the_record():
    with pytest.raises(InputError, match="block rows need a record of at least"):
        check_options(3, 1000, 100.0, Options(band=None, lags="auto", estimator="ssi", block_rows=200))


def test_result_independent_of_reference_order():
    """Issue 13: the same two references in the other order give the same modes (they changed by 35-60 %)."""
    fn, Phi = shear_frame(3, 3.0)
    y = modal_record(fn, [0.02, 0.02, 0.02], Phi, 50.0, 200.0, 0.3, "displacement", 4)
    o = dict(band=None, lags=1024, window="auto", max_order=16, blocks=0, per_point=False)
    a = identify(y, 50.0, Options(refs=(0, 2), **o))
    b = identify(y, 50.0, Options(refs=(2, 0), **o))
    assert len(a.modes) == len(b.modes) == 3
    for ma, mb in zip(a.modes, b.modes):
        assert ma.estimator == "whittle"
        assert ma.f_hz == pytest.approx(mb.f_hz, rel=1e-6) and ma.damping == pytest.approx(mb.damping, rel=1e-4)


def test_auto_lags_on_a_short_record_answer_with_a_warning(tmp_path, capsys):
    """`--lags auto` on a record short for the slowest mode: an answer, and a warning naming the mode and the
    record length the default accuracy needs (never a refusal)."""
    y = modal_record([1.0], [0.02], [[1.0]], 20.0, 40.0, 0.1, "displacement", 1)
    p = tmp_path / "short.npz"
    np.savez(p, y=y, fs=20.0)
    code = main(["oma", "identify", str(p), "--lags", "auto", "--window", "auto", "--json"])
    cap = capsys.readouterr()
    d = json.loads(cap.out)
    assert code == 0 and len(d["modes"]) == 1
    assert d["modes"][0]["f_hz"] == pytest.approx(1.0, rel=0.02)
    w = [s for s in d["warnings"] if "short" in s]
    assert len(w) == 1 and "mode at 1" in w[0] and "at least" in w[0] and "warning" in cap.err


def test_settings_in_the_json(tmp_path, capsys):
    fn, Phi = shear_frame(2, 3.0)
    y = modal_record(fn, [0.02, 0.02], Phi, 50.0, 200.0, 0.2, "velocity", 2)
    p = tmp_path / "rec.npz"
    np.savez(p, y=y, fs=50.0)
    code = main(["oma", "identify", str(p), "--json", "--blocks", "0"])
    d = json.loads(capsys.readouterr().out)
    assert code == 0 and len(d["modes"]) == 2
    st = d["settings"]
    assert set(st["automatic"]) >= {"band", "lags", "window", "max_order"}
    sig = 2 * np.pi * 3.0 * 0.02                                   # the slowest decay rate [1/s]
    assert st["lags"] == pytest.approx(4 * 50.0 / sig, rel=0.15)     # lags = 4 fs / sigma_min
    assert st["window_decay_rate"] == pytest.approx(0.25 * sig, rel=0.15)
    for m, f in zip(d["modes"], fn):
        assert m["estimator"] == "whittle" and abs(m["f_hz"] / f - 1) < 3e-3


def test_auto_ladder_finds_fast_and_slow_modes():
    """Issue 13: damping 0.6 ... 4.5 % on one record (decay times 33 s ... 0.65 s), acceleration, 60 % noise. The
    lags for the slowest mode (4 fs / sigma_min = 130 s) drown the 3 % and 4.5 % modes in correlogram noise; the
    coarse ladder of lags reports each mode from the pass whose lags suit its decay: all five, none invented."""
    fn, Phi = shear_frame(5, 0.8)
    z = np.array([0.006, 0.012, 0.02, 0.03, 0.045])
    y = modal_record(fn, z, Phi, 12.0, 1200.0, 0.6, "acceleration", 1)
    r = identify(y, 12.0, Options(band=None, lags="auto", window="auto", max_order="auto", blocks=0, per_point=False))
    f = np.array([m.f_hz for m in r.modes])
    assert f.size == 5 and np.all(np.abs(f / fn - 1) < 0.01), f
    sig = 2 * np.pi * fn * z
    assert 0.5 < r.settings.lags / (4 * 12.0 / sig[0]) < 2                      # the rule's pass: slowest mode
    assert min(L for L, _, _ in r.settings.passes) <= 4 * 4 * 12.0 / sig[-1]      # a pass within 4x of the fastest
    assert "passes" in r.settings.as_dict()


def test_whole_band_keeps_modes_near_0_hz():
    """With no --band (0 .. fs/2) the low edge is not a fitted edge: a 0.4 Hz mode sampled at 100 Hz (0.8 % of
    the band, inside the 2 % margin kept at fitted edges) is found."""
    fn, Phi = shear_frame(2, 0.4)
    y = modal_record(fn, [0.02, 0.02], Phi, 100.0, 600.0, 0.1, "displacement", 3)
    r = identify(y, 100.0, Options(band=None, lags="auto", window="auto", max_order="auto", blocks=0, per_point=False))
    f = np.array([m.f_hz for m in r.modes])
    assert f.size == 2 and np.all(np.abs(f / fn - 1) < 0.01), (fn, f)
