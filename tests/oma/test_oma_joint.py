"""The periodogram-matrix Whittle fit (fsikit.oma.joint) and the tied residue phases (whittle.tied_phase)."""

import numpy as np
import pytest

from fsikit.oma import joint, whittle
from fsikit.oma.simulate import modal_record, shear_frame, true_poles


def _spectrum(f, lam, psi, p, noise):
    """The model's spectral matrix on lines ``f`` [Hz]: classical modes, white loads, white noise."""
    w = 2 * np.pi * f
    s = np.stack([w ** (2 * p) / np.abs((1j * w - lr) * (1j * w - np.conj(lr))) ** 2 for lr in lam], axis=1)
    return np.einsum("kr,ra,rb->kab", s, psi, psi) + np.diag(noise)[None]


@pytest.mark.parametrize("p", [0, 1, 2])
def test_tied_phase_is_exact_for_each_response(p):
    """Fitted to the exact spectrum of one mode, omega^{2p} |h|^2 (continuous time), with the residue phase tied
    (1 parameter: the amplitude) the pole comes back exactly for displacement, velocity and acceleration: the
    phase (2p - 1) arctan(sigma / omega) of C_p = (-1)^p lambda^{2p} C_0 is right; a wrong tie is not."""
    fn, z, T = 4.0, 0.04, 400.0
    lam = true_poles([fn], [z])
    f = np.arange(1, int(12 * T)) / T
    S = _spectrum(f, lam, np.ones((1, 1)), p, [0.0])[:, 0, 0][None]
    S += 1e-4 * S.max()                                         # a white floor: the fit keeps S > 0 on every line
    start = lam.real * 1.1 + 1j * lam.imag * 1.002
    got = whittle.fit_window(f, S, 50.0, start, model="continuous", kind=p)[0][0, 0]
    assert abs(got / lam[0] - 1) < 1e-7
    wrong = whittle.fit_window(f, S, 50.0, start, model="continuous", kind=(p + 1) % 3)[0][0, 0]
    assert abs(wrong / lam[0] - 1) > 1e-4


def test_matrix_fit_exact_on_the_expected_spectrum():
    """On the expected periodogram matrix (I = S) of 3 overlapping modes seen by 4 channels the fit returns
    the true poles from starts 0.5 % / 20 % off and shapes 10 % off (consistency of the likelihood), on every
    line; on the bins of lines (the default) within 2 % of the Fisher error."""
    fs, T = 40.0, 300.0
    lam = true_poles([3.0, 3.4, 6.0], [0.02, 0.03, 0.01])
    rng = np.random.default_rng(3)
    psi = rng.standard_normal((3, 4))
    f = np.arange(int(1.0 * T), int(9.0 * T)) / T
    I = _spectrum(f, lam, psi, 2, np.full(4, 0.5))
    start = lam.real * np.array([1.2, 0.8, 1.1]) + 1j * lam.imag * np.array([1.005, 0.995, 1.003])
    sh = psi + 0.1 * rng.standard_normal(psi.shape)
    got, s_std, w_std, conv, _, _ = joint.fit_matrix(f, I, fs, start, sh, 2, bin_fraction=0)
    assert conv
    np.testing.assert_allclose(got, lam, rtol=1e-6)
    assert np.all(np.isfinite(s_std)) and np.all(s_std > 0)
    binned, sb, wb, conv, _, _ = joint.fit_matrix(f, I, fs, start, sh, 2)
    assert conv and joint.bins(f, lam).size < f.size / 4
    assert np.all(np.abs(binned.real - lam.real) < 0.02 * s_std)
    assert np.all(np.abs(binned.imag - lam.imag) < 0.02 * w_std)
    np.testing.assert_allclose(sb, s_std, rtol=0.02)


def test_matrix_fit_calibrated_and_unbiased():
    """12 records of a 3-storey frame (acceleration, 60 % noise, 300 s, damping 1-4 %): the Fisher std of the
    matrix fit is calibrated (RMS of (sigma - sigma_true) / std in [0.6, 1.5]) and unbiased (each mode's mean
    within 3 standard errors of the mean)."""
    fs, T = 30.0, 300.0
    fn, Phi = shear_frame(3, 2.0)
    z = np.array([0.01, 0.04, 0.02])
    lam = true_poles(fn, z)
    ratio = []
    for seed in range(12):
        y = modal_record(fn, z, Phi, fs, T, 0.6, "acceleration", seed)
        got, s_std, _, ok = joint.refine(y, fs, lam * 1.002, Phi, 2, 25.0, (0.3, 14.7))[:4]
        assert ok.all()
        ratio.append((-got.real - z * np.abs(lam)) / s_std)
    ratio = np.array(ratio)
    assert 0.6 < np.sqrt(np.mean(ratio ** 2)) < 1.5
    assert np.all(np.abs(ratio.mean(axis=0)) < 3 / np.sqrt(12))


def test_misfit_rejects_a_missing_mode():
    """A record with three modes fitted with two: the whitened periodogram runs above its Gamma(c) mean where the
    third mode sits, and the fit reports not converged (identify then keeps the projection values)."""
    fs, T = 30.0, 300.0
    fn, Phi = shear_frame(3, 2.0)
    z = np.array([0.01, 0.02, 0.02])
    y = modal_record(fn, z, Phi, fs, T, 0.3, "acceleration", 1)
    lam = true_poles(fn, z)
    N = y.shape[1]
    keep = np.arange(int(0.5 * T), int(14.5 * T))
    Y = whittle.fft_lines(y, fs, keep)
    assert joint.fit_cluster(keep * fs / N, Y, fs, lam, Phi, 2)[3]
    assert not joint.fit_cluster(keep * fs / N, Y, fs, lam[:2], Phi[:2], 2)[3]


def test_clusters_merge_overlapping_windows():
    lam = true_poles([1.0, 1.05, 5.0], [0.01, 0.01, 0.001])
    cl = joint.clusters(lam, 25.0, (0.0, 10.0))
    assert [c[2] for c in cl] == [[0, 1], [2]]
    assert cl[0][0] == pytest.approx(1.0 - 25 * 0.01 * 2 * np.pi * 1.0 / np.pi, rel=1e-3)


@pytest.mark.parametrize("kind", ["displacement", "velocity", "acceleration"])
def test_identify_chooses_the_response_and_uses_the_matrix(kind):
    """A 3-storey frame (damping 1-4 %, 300 s, 30 % noise) measured as displacement, velocity or acceleration:
    the likeliest response is the record's, every mode comes from the periodogram matrix, within 4 Fisher errors
    in frequency and damping; ``response="free"`` uses the projections only."""
    from fsikit.oma.identify import Options, identify
    fs, T = 30.0, 300.0
    fn, Phi = shear_frame(3, 2.0)
    z = np.array([0.01, 0.04, 0.02])
    y = modal_record(fn, z, Phi, fs, T, 0.3, kind, 5)
    opts = Options(band=None, lags="auto", window="auto", max_order="auto", per_point=False, blocks=0)
    r = identify(y, fs, opts)
    assert r.settings.response.startswith(kind), r.settings.response
    assert len(r.modes) == 3
    for m, f0, z0 in zip(sorted(r.modes, key=lambda m: m.f_hz), fn, z):
        assert m.note == "all channels' periodogram matrix"
        assert abs(m.f_hz - f0) < 4 * m.f_std_hz, (m.f_hz, f0, m.f_std_hz)
        assert abs(m.damping - z0) < 4 * m.damping_std, (m.damping, z0, m.damping_std)
    free = identify(y, fs, Options(**{**opts.__dict__, "response": "free"}))
    assert free.settings.response.startswith("free") and all(m.note == "" for m in free.modes)
