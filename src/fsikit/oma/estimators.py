"""The estimators of an identification other than Whittle: ``halfspectrum`` (nonlinear least squares on the
half-spectrum matrix, :mod:`fsikit.oma.halfspectrum`) and ``polymax`` / ``ssi`` (the detector's own poles), with
standard errors from the Whittle bound scaled by the estimator's efficiency (§I.4.2). :data:`ESTIMATE` maps every
name of :data:`fsikit.oma.options.ESTIMATORS` to its estimator."""

from __future__ import annotations

import numpy as np

from fsikit.oma import spectra, whittle
from fsikit.oma.detect import detector_on, detector_poles, match_poles, record_blocks
from fsikit.oma.halfspectrum import refine_poles
from fsikit.oma.options import Estimate, Work
from fsikit.oma.whittle_estimator import AGREE, estimate_whittle, fit_significance, whittle_fit

__all__ = ["ESTIMATE", "estimate_detector", "estimate_halfspectrum", "scaled_bound", "astray", "BANDWIDTH_RATIO",
           "uncertainty_law"]

BANDWIDTH_RATIO = 2.0   # a likelihood peak this many times wider or narrower than the detector pole's is another


def uncertainty_law(f_hz: float, zeta: float, duration: float) -> tuple[float, float]:
    """``(f_std [Hz], zeta_std)`` of a lightly damped, well separated mode at ``f_hz`` with damping ``zeta`` from a
    record of ``duration`` [s], by the uncertainty law of ambient modal identification (Au, MSSP 48, 2014, Eqs. for a
    wide band and high signal-to-noise ratio): ``(std zeta / zeta)^2 = 1 / (2 pi zeta N_c)`` and ``(std f / f)^2 =
    zeta / (2 pi N_c)``, ``N_c = f T`` cycles. A lower bound where the noise is not small: the standard error of a
    mode whose own fit gave none (the frequency's is ``sqrt(sigma / T)``, as in
    :func:`fsikit.oma.closemodes.separating_record`)."""
    cycles = max(float(f_hz) * float(duration), 1e-300)
    z = abs(float(zeta))
    return float(f_hz) * float(np.sqrt(z / (2 * np.pi * cycles))), float(np.sqrt(z / (2 * np.pi * cycles)))


def _pooled(r2: np.ndarray) -> float:
    """``sqrt(mean(r2))`` over the finite entries (NaN when there are none)."""
    r2 = r2[np.isfinite(r2)]
    return float(np.sqrt(np.mean(r2))) if r2.size else float("nan")


def _block_ratio2(vals: np.ndarray, bound: np.ndarray) -> np.ndarray:
    """Per mode ``(std(block values) / sqrt(K) / bound)^2`` (NaN where fewer than 2 blocks found the mode)."""
    fin = np.isfinite(vals)
    cnt = fin.sum(axis=0)
    v = np.where(fin, vals, 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        dev = np.where(fin, v - v.sum(axis=0) / cnt, 0.0)
        return np.where(cnt >= 2, np.sum(dev ** 2, axis=0) / ((cnt - 1) * cnt) / bound ** 2, np.nan)


def scaled_bound(w: Work, lam: np.ndarray,
                 blk: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Standard errors ``(sigma [1/s], omega [rad/s])`` of an estimator without its own Fisher information.

    The Whittle Fisher error of each mode (the Cramer-Rao bound of its projection: noise, neighbours and
    record length, mode by mode) times the estimator's efficiency ``e >= 1``, pooled over the modes, the
    larger of two estimates (each for the decay rate and the frequency):

    * blocks: ``e^2 = mean_r (s_blocks,r / s_bound,r)^2``, ``s_blocks = std(blocks) / sqrt(K)``; a block std
      alone has ``K - 1`` degrees of freedom (``(zeta - zeta_true) / std`` is then t-like: RMS sqrt(3) for
      K = 4), pooled over ``n`` modes ``n (K - 1)``;
    * the efficient Whittle estimate ``x_W`` of the same record: the difference ``d = x - x_W`` of any
      consistent estimate ``x`` is uncorrelated with ``x_W`` (Hausman), so ``E (x - x_true)^2 = var(x_W) +
      E d^2`` and ``e^2 = 1 + mean_r (d_r / s_bound,r)^2``; it includes the estimator's bias, which the
      blocks do not see, and needs no blocks.

    NaN where the Whittle fit fails. Third: every pole's likelihood-ratio significance on its projection
    (:func:`fsikit.oma.whittle_estimator.fit_significance`, for the drop of poles the record does not need);
    fourth: the poles the likelihood places elsewhere near Nyquist (:func:`astray`).
    """
    ft = whittle_fit(w, lam)
    lw, s_b, w_b, ok = ft.lam, ft.s_std, ft.w_std, ft.ok
    s_b, w_b = np.where(ok, s_b, np.nan), np.where(ok, w_b, np.nan)
    off = astray(lam, lw, s_b, w_b, w.fs)
    out = []
    for part, bound in ((lambda x: -x.real, s_b), (lambda x: x.imag, w_b)):
        with np.errstate(invalid="ignore", divide="ignore"):
            e_h = np.sqrt(1.0 + _pooled(((part(lam) - part(lw)) / bound) ** 2) ** 2)
        vals = np.where(np.isfinite(blk), part(blk), np.nan)        # a missing block pole is NaN + 0j
        e_b = _pooled(_block_ratio2(vals, bound)) if blk.shape[0] >= 2 else float("nan")
        out.append(bound * np.nanmax([1.0, e_h, e_b]))
    return out[0], out[1], fit_significance(w, ft, lam), off


def astray(lam: np.ndarray, lam_w: np.ndarray, s_std: np.ndarray, w_std: np.ndarray, fs: float) -> np.ndarray:
    """The detector's poles ``lam`` [rad/s] near the Nyquist frequency (:func:`fsikit.oma.whittle.near_nyquist`)
    that are not the record's mode: the Whittle fit started there (``lam_w``, standard errors ``s_std``,
    ``w_std``) lies more than :data:`fsikit.oma.whittle_estimator.AGREE` standard errors away in decay rate or
    frequency *and* describes another peak: a half-power bandwidth more than :data:`BANDWIDTH_RATIO` times
    wider or narrower, or a frequency outside the detector pole's half-power band.

    Near Nyquist the sampled (or anti-alias filtered) record's correlation is not the sum of damped exponentials
    the detectors fit (its spectrum is cut or folded at ``fs / 2``), so their poles of a broad mode there are
    biased, while the likelihood models the lines themselves: on the 60 %-noise 5-storey frame sampled at 12 Hz
    the 4.5 % mode at 5.39 Hz (0.90 x Nyquist) came out of SSI at 5.586 Hz with 1.34 % damping, the Whittle fit
    from that pole at 5.397 Hz with 4.38 % (22 and 14 standard errors away, a bandwidth 3.2 x wider). The
    likelihood-ratio test does not see it: the content of the real mode's broad peak makes the shifted pole
    significant. A detector's scatter alone is no reason: SSI with every reference put the same frame's 4.5 %
    mode at 12 Hz (fs 50 Hz) at 4.0 % against the likelihood's 4.6 %, 6 standard errors but the same peak."""
    lam, lam_w = np.asarray(lam, dtype=complex), np.asarray(lam_w, dtype=complex)
    sig, sig_w = np.abs(lam.real), np.abs(lam_w.real)
    with np.errstate(invalid="ignore", divide="ignore"):
        far = (np.abs(sig - sig_w) > AGREE * s_std) | (np.abs(lam.imag - lam_w.imag) > AGREE * w_std)
        other = ((sig_w > BANDWIDTH_RATIO * sig) | (sig > BANDWIDTH_RATIO * sig_w)
                 | (np.abs(lam.imag - lam_w.imag) > sig))
    return whittle.near_nyquist(lam, fs) & far & other


def estimate_detector(w: Work, progress) -> Estimate:
    """``polymax`` / ``ssi``: the detector's cluster poles; blocks: the whole selection per block."""
    lam = detector_poles(w)
    found = [match_poles(detector_on(w, yb), lam, w.opts.criteria.df) for yb in progress(record_blocks(w))]
    blk = np.array(found, dtype=complex).reshape(len(found), lam.size)
    s_std, w_std, lr, off = scaled_bound(w, lam, blk) if lam.size else (np.zeros(0), np.zeros(0), None, None)
    return Estimate(lam, s_std, w_std, np.ones(lam.size, bool), blk, lr, astray=off)


def estimate_halfspectrum(w: Work, progress) -> Estimate:
    """``halfspectrum``: the detector's poles refined on the half-spectrum matrix (record and blocks)."""
    lam_w = detector_poles(w) - w.sp.beta
    lam = refine_poles(w.sp.f, w.sp.half, lam_w, w.fs, w.opts.halfwidth) + w.sp.beta
    found = []
    for yb in progress(record_blocks(w)):
        spb = spectra.output_spectra(yb, w.fs, w.st.lags, w.st.window, w.st.band, np.asarray(w.opts.refs),
                                     unbiased=w.opts.unbiased, check=False, workers=w.opts.workers)
        found.append(refine_poles(spb.f, spb.half, lam - spb.beta, w.fs, w.opts.halfwidth, keep_start=False)
                     + spb.beta)
    blk = np.array(found, dtype=complex).reshape(len(found), lam.size)
    s_std, w_std, lr, off = scaled_bound(w, lam, blk) if lam.size else (np.zeros(0), np.zeros(0), None, None)
    return Estimate(lam, s_std, w_std, np.ones(lam.size, bool), blk, lr, astray=off)


ESTIMATE = {"whittle": estimate_whittle, "halfspectrum": estimate_halfspectrum, "polymax": estimate_detector,
             "ssi": estimate_detector}

