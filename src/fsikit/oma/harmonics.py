"""Harmonics: sinusoids in the loads (rotating machinery, pumps, fans) that an identification would report as
lightly damped modes.

The indicator is that of Brincker, Andersen & Møller, "An indicator for separation of structural and harmonic modes
in output-only modal testing" (IMAC XVIII, 2000). A structural mode driven by random loads has a Gaussian
band-filtered response, so its envelope fluctuates: ``|x|^2`` is exponential, with a coefficient of variation
near 1. A harmonic's band-filtered response is a sinusoid, and its envelope is constant.

Here ``x`` is the analytic signal of the record's DFT lines in the pole's band, ``|f - f0| <= max(sigma / pi,
8 fs / N)``, projected on their principal direction (the first left singular vector of the lines: the peak's
shape, as in frequency-domain decomposition). Its statistic is ``c = var(|x|^2) / mean(|x|^2)^2`` over the
central 80 % of the record (:func:`envelope_cv2`).

A mode narrower than the record's resolution also has an envelope that hardly varies (its decay time exceeds the
record). So the statistic is judged against its law under the mode hypothesis: Gaussian lines weighted by the
pole's own Lorentzian ``1 / ((omega - omega_0)^2 + sigma^2)`` (a Monte Carlo of :data:`DRAWS`, seeded, so the
answer is reproducible). A pole is a harmonic when ``c < HARMONIC_CV2`` and a mode of its width gives such a
constant envelope with probability below :data:`HARMONIC_P`.

Measured on 240 s steel-frame-like records (8 modes at 0.15-0.25 %, 10 % noise) with a 12 Hz sinusoid of slowly
wandering phase added: ``c`` = 0.00-0.03 (p <= 5e-4) for the harmonic; a stationary sinusoid between two lines
gives 0.007. For the 8 modes of 4 records, and the
modes of the 1200 s and 600 s frames, it was 0.40-2.0. Where a pair shares a band, the two modes beat, and the
envelope varies all the more.
"""

from __future__ import annotations

import numpy as np
import scipy.fft as sfft

from fsikit.oma import whittle

__all__ = ["HARMONIC", "HARMONIC_CV2", "HARMONIC_P", "DRAWS", "envelope_cv2", "harmonic_test", "harmonics"]

HARMONIC = "h"        # Pole.status of a harmonic: kept in the model of the record, never reported as a mode
HARMONIC_CV2 = 0.1    # a band's envelope this constant (var / mean^2 of |x|^2; a Gaussian band's is 1 - 1/L) ...
HARMONIC_P = 1e-3     # ... and this unlikely for a mode of the pole's own width: a harmonic
DRAWS = 2000          # Monte Carlo draws of the mode hypothesis
MIN_LINES = 8         # band half-width in DFT lines, at least
TRIM = 0.1            # the envelope is judged over the record but its first and last 10 %


def envelope_cv2(X: np.ndarray, trim: float = TRIM) -> np.ndarray:
    """``var(|x|^2) / mean(|x|^2)^2`` of the analytic signal ``x`` whose DFT lines are ``X (..., L)`` (one band,
    consecutive lines), over the record but its first and last ``trim`` fraction: ``x`` is sampled at
    ``max(64, 8 L)`` points of the period (the lines shifted to 0 Hz: the envelope is the same). The band of a
    sinusoid between two lines is that of the periodic extension of the record, whose phase jumps at the ends;
    over the central 80 % its envelope is constant to 3 % with 4 lines either side, 0.7 % with 8. With
    ``trim=0`` the statistic is exactly ``1 - sum |X|^4 / (sum |X|^2)^2`` (for ``L`` independent Gaussian lines of
    one variance, ``(L - 1) / (L + 1)`` on average)."""
    m = max(64, 8 * X.shape[-1])
    x = sfft.ifft(X, m, axis=-1)
    e = x.real ** 2 + x.imag ** 2
    e = e[..., int(trim * m):m - int(trim * m)]
    mean = e.mean(axis=-1)
    return e.var(axis=-1) / np.maximum(mean * mean, 1e-300)


def harmonic_test(f: np.ndarray, Y: np.ndarray, lam: complex, seed: int = 0) -> tuple[float, float]:
    """``(c, p)`` for the pole ``lam`` [rad/s] on the record's DFT lines ``Y (channels, L)`` at ``f`` [Hz] (its
    band): the envelope statistic of the lines' principal projection, and the probability of a ``c`` that small
    for a mode of the pole's width. ``p`` is 1 when ``c >= HARMONIC_CV2``: the Monte Carlo runs only for envelopes
    that constant."""
    u = np.linalg.svd(Y, full_matrices=False)[0][:, 0]
    c = float(envelope_cv2(u.conj() @ Y))
    if c >= HARMONIC_CV2:
        return c, 1.0
    w = 2 * np.pi * np.asarray(f, dtype=float)
    weight = 1.0 / ((w - lam.imag) ** 2 + lam.real ** 2)
    rng = np.random.default_rng(seed)
    Z = (rng.standard_normal((DRAWS, w.size)) + 1j * rng.standard_normal((DRAWS, w.size))) * np.sqrt(weight)
    return c, float((np.sum(envelope_cv2(Z) <= c) + 1) / (DRAWS + 1))


def harmonics(y: np.ndarray, fs: float, lam: np.ndarray, workers: int | None = None) -> list[tuple[float, float]]:
    """:func:`harmonic_test` of each pole ``lam`` [rad/s] on the record ``y (channels, N)`` sampled at ``fs``
    [Hz]: ``(c, p)`` per pole (``(nan, 1)`` where its band holds no line); a harmonic where ``c < HARMONIC_CV2``
    and ``p < HARMONIC_P``."""
    n = y.shape[1]
    out = []
    for p in np.atleast_1d(np.asarray(lam, dtype=complex)):
        f0, half = p.imag / (2 * np.pi), max(abs(p.real) / np.pi, MIN_LINES * fs / n)
        keep = np.arange(max(1, int(np.ceil((f0 - half) * n / fs))), min(n // 2, int(np.floor((f0 + half) * n / fs)))
                         + 1)
        if keep.size < 2:
            out.append((float("nan"), 1.0))
            continue
        out.append(harmonic_test(keep * fs / n, whittle.fft_lines(y, fs, keep, workers), complex(p)))
    return out
