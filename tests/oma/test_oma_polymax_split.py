"""PolyMAX damping on random records reaches the finite-record scatter (split-peak poles).

At high model orders pLSCF often models one sharp resonance of a noisy correlogram with two
poles: the physical one and a broad companion within a few decay rates that fits the random
error of the spectral estimate. The physical pole's damping then depends on how the two share
the peak. Taking the cluster median over such split orders scattered 2x the finite-record
limit (-26 % on the virtual S15 record, seed 1); :func:`fsikit.oma.polymax.select_physical`
uses only the unsplit members.
"""

import numpy as np
import scipy.signal as ss

from fsikit.oma import polymax, spectra

FS, T, LAGS = 4000.0, 60.0, 8000
MODES = [(900.0, 3.0), (1100.0, 3.5)]          # (f [Hz], sigma [1/s])
BAND = (600.0, 1400.0)
SHAPES = np.array([[1, .8, .6, .4, .3, .2, .1], [1, .7, .4, .2, .0, -.1, -.2]])


def _record(seed: int) -> np.ndarray:
    """Two modes, each an exact discrete-time resonator driven by white noise, 7 channels."""
    rng = np.random.default_rng(seed)
    n = int(FS * T)
    y = np.zeros((7, n))
    for k, (fn, sig) in enumerate(MODES):
        lam = -sig + 1j * np.sqrt((2 * np.pi * fn) ** 2 - sig ** 2)
        p = np.exp(lam / FS)
        x = ss.lfilter([1.0], [1.0, -2 * p.real, abs(p) ** 2], rng.standard_normal(n + 20000))[20000:]
        y += SHAPES[k][:, None] * x / np.std(x)
    return y + 0.01 * rng.standard_normal(y.shape)


def _errors(split: float) -> np.ndarray:
    out = []
    for seed in range(6):
        sp = spectra.output_spectra(_record(seed), FS, LAGS, spectra.LagWindow("exp", 0.01), BAND, [0])
        P = polymax.lscf_poles(sp.f, sp.half, range(1, 65), band=BAND, beta=sp.beta)
        sel = polymax.select_physical(polymax.stabilisation(P, BAND), split=split)
        row = []
        for fn, sig in MODES:
            p = min(sel, key=lambda q: abs(q.f_hz - fn))
            assert abs(p.f_hz - fn) < 0.2      # half-power bandwidth ~1 Hz
            row.append(p.damping / (sig / (2 * np.pi * fn)) - 1)
        out.append(row)
    return np.array(out)


def test_polymax_damping_rms_at_finite_record_limit():
    rms = np.sqrt(np.mean(_errors(4.0) ** 2, axis=0))
    limit = np.array([1 / np.sqrt(sig * T) for _, sig in MODES])   # std(sigma)/sigma ~ 1/sqrt(sigma T)
    # measured: 6.2 %, 6.5 % (limits 7.5 %, 6.9 %); the median over split orders gave 14.7 %, 14.1 %
    assert np.all(rms < 1.3 * limit), (rms, limit)


def test_split_poles_detects_shared_peak():
    band = (100.0, 200.0)
    lam = -2.0 + 1j * 2 * np.pi * 150.0

    def pole(n, l):
        return polymax.Pole(n, l, l, *polymax.pole_to_modal(l), np.ones(1), "s")

    stab = polymax.Stabilisation({1: [pole(1, lam)], 2: [pole(2, lam), pole(2, lam - 4.0 + 3.0j)],
                                  3: [pole(3, lam), pole(3, lam - 40.0 + 200.0j)]}, band, polymax.StabCriteria())
    cand = [ps[0] for ps in stab.poles.values()]
    assert polymax.split_poles(stab, cand, 4.0).tolist() == [False, True, False]


def test_lscf_poles_auto_matches_single():
    rng = np.random.default_rng(3)
    f = np.linspace(100.0, 200.0, 401)
    w = 2j * np.pi * f
    lams = np.array([-3.0 + 2j * np.pi * 130.0, -4.0 + 2j * np.pi * 170.0])
    Hs = np.stack([sum(a / (w - lam) + np.conj(a) / (w - np.conj(lam)) for a, lam in zip(amp, lams))
                   for amp in ([1.0, 0.5], [0.3 + 0.1j, -1.0], [2.0, 0.2])], axis=1)
    Hs = Hs * (1 + 1e-3 * rng.standard_normal(Hs.shape))
    batch = polymax.lscf_poles_auto(f, Hs, range(1, 9), band=(100.0, 200.0), beta=1.5)
    for b in range(Hs.shape[1]):
        single = polymax.lscf_poles(f, Hs[:, b], range(1, 9), band=(100.0, 200.0), beta=1.5)
        for n in single:
            a1 = np.array([p.lam_c for p in single[n]])
            a2 = np.array([p.lam_c for p in batch[b][n]])
            assert a1.shape == a2.shape
            np.testing.assert_allclose(a2, a1, rtol=1e-7)      # roundoff only


def test_polymax_block_uncertainty_matches_finite_record_scatter():
    """``estimator="polymax"`` reports block standard errors like the other estimators: the whole PolyMAX
    selection on each of 4 blocks, poles matched to the whole-record ones. Short records (24 s, 6000 lags):
    the reported relative damping std must be of the order of the finite-record scatter 1/sqrt(sigma T)
    (docs/oma.md: PolyMAX's seed scatter sits at that limit). One std from 4 blocks is itself uncertain by
    ~40 % (measured per seed and mode: 0.2-2.0x the limit), so the mean over 3 seeds x 2 modes is tested
    (measured 0.96x)."""
    from fsikit.oma.identify import Options, identify

    T_short = 24.0
    n = int(FS * T_short)
    rel = []
    for seed in range(3):
        res = identify(_record(seed)[:, :n], FS, Options(band=BAND, lags=6000, max_order=32, estimator="polymax",
                                                          per_point=False, blocks=4))
        row = []
        for fn, sig in MODES:
            m = min(res.modes, key=lambda q: abs(q.f_hz - fn))
            assert abs(m.f_hz - fn) < 0.5
            for v in (m.damping_std, m.f_std_hz, m.damping_std_blocks):
                assert np.isfinite(v) and v > 0
            assert m.f_std_hz < sig / np.pi     # below the half-power bandwidth [Hz]
            row.append(m.damping_std / m.damping)
        rel.append(row)
    limit = np.array([1 / np.sqrt(sig * T_short) for _, sig in MODES])
    ratio = float(np.mean(np.asarray(rel) / limit))
    assert 0.5 < ratio < 2.0, (ratio, rel, limit)
