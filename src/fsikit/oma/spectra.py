"""Output spectra for operational modal analysis (thesis §I.4.2, Eqs. (I.46)-(I.49)).

Arrays in, arrays out. A record ``y`` is ``(channels, samples)`` in any unit (m for a
vibrometer displacement), sampled at ``fs`` [Hz]; spectra come back as ``(nf, channels,
refs)`` arrays on the frequency grid ``f`` [Hz].

* :func:`correlations` — the biased output correlations of Eq. (I.46),
  ``R_i = 1/N sum_k u_{k+i} u_k^T``, computed by one zero-padded FFT per channel (not by a
  lag loop), for lags ``0 .. L-1`` against chosen reference channels.
* :func:`lag_window` — exponential (``exp:p`` decays to the fraction ``p`` at the last lag,
  the convention of modal-test software: ``exp:0.01`` is "a 1 % exponential window"),
  Hann (half window, 1 at lag 0), rectangular.
* :func:`half_spectra` — Eq. (I.48): ``S+(w) = w_0 R_0 / 2 + sum_{k=1}^{L-1} w_k R_k e^{-i w k dt}``.
  (As printed, Eq. (I.48) adds ``w_0 R_0 / 2`` to a sum that already starts at ``k = 0``; that
  would count lag 0 one and a half times and break Eq. (I.49). The sum starts at ``k = 1``.)
  With ``L`` lags the grid is ``f_j = j fs / L``: 102400 lags at 51.2 kHz give 0.5 Hz.
* :func:`full_spectra` — Eq. (I.49): ``S = S+ + (S+)^H`` (needs square reference sets: the
  Hermitian transpose swaps outputs and references; for output-vs-reference blocks we use
  the equivalent ``S_or = S+_or + conj(S+_ro)`` evaluated from the correlations at negative
  lags, i.e. the two-sided weighted correlogram of Eq. (I.47)).
* :func:`welch` — the averaged modified periodogram for comparison (Figs. I.14-I.15).

The exponential window multiplies the correlation (a sum of damped exponentials
``exp(lambda t)``, Eq. (I.50)) by ``exp(-beta t)``: every pole moves to ``lambda - beta``, so
an identified pole is corrected by ``lambda = lambda_w + beta`` (``beta`` in rad/s, see
:func:`window_decay_rate` and :func:`fsikit.oma.polymax.correct_exponential_window`).
"""

from __future__ import annotations

import functools
import math
from contextvars import ContextVar
from dataclasses import dataclass

import numpy as np
import scipy.fft as sfft

from fsikit.errors import InputError

__all__ = ["LagWindow", "parse_window", "lag_window", "window_decay_rate", "correlations", "auto_correlations",
           "check_record", "decimate", "half_spectra", "full_spectra", "correlogram", "welch", "OutputSpectra",
           "output_spectra",
           "shares_transforms", "channel_transform", "SHARE_BYTES"]

SHARE_BYTES = 64 * 2 ** 20      # records up to this size keep their transform while :func:`shares_transforms` runs
_SHARED: ContextVar[dict | None] = ContextVar("fsikit_oma_transforms", default=None)


def shares_transforms(func):
    """Decorator: while ``func`` runs, :func:`channel_transform` keeps the transform of each record (array) it is
    given, up to :data:`SHARE_BYTES`, for the later calls on the same array (an identification transforms its record
    for every Whittle fit, rank check and per-point table: 15 times on a 10-storey frame). The record must not
    change in place while ``func`` runs."""
    @functools.wraps(func)
    def inner(*args, **kwargs):
        token = _SHARED.set({})
        try:
            return func(*args, **kwargs)
        finally:
            _SHARED.reset(token)
    return inner


def channel_transform(y: np.ndarray, c: int, workers: int | None = None) -> np.ndarray:
    """``rfft`` of channel ``c`` of the record ``y (channels, N)`` less its mean (unscaled); inside
    :func:`shares_transforms` computed once per record for all its channels."""
    cache = _SHARED.get()
    if cache is None or y.nbytes > SHARE_BYTES:
        return sfft.rfft(y[c] - y[c].mean(), workers=workers)
    key = (y.__array_interface__["data"][0], y.shape, y.strides, y.dtype.str)
    if key not in cache:                # the array is kept with its transform: its memory is not reused meanwhile
        cache[key] = (y, np.stack([sfft.rfft(y[k] - y[k].mean(), workers=workers) for k in range(y.shape[0])]))
    return cache[key][1][c]


@dataclass(frozen=True)
class LagWindow:
    """A lag window: ``kind`` in {"exp", "hann", "rect"}; ``param`` the end value of "exp"."""

    kind: str = "exp"
    param: float = 0.01

    def __str__(self) -> str:
        return f"exp:{self.param:g}" if self.kind == "exp" else self.kind


def parse_window(text: str, name: str = "--window") -> LagWindow:
    """Parse ``exp:0.01`` (decay to 1 % at the last lag), ``hann``, ``rect``."""
    s = text.strip().lower()
    if s in ("rect", "none", "boxcar"):
        return LagWindow("rect", 1.0)
    if s in ("hann", "hanning"):
        return LagWindow("hann", 0.0)
    if s.startswith("exp"):
        _, _, p = s.partition(":")
        try:
            val = float(p) if p else 0.01
        except ValueError:
            raise InputError(f"expected exp:FRACTION (e.g. exp:0.01), got {text!r}", field=name) from None
        if not (0.0 < val < 1.0):
            raise InputError(f"exponential window end value must be in (0, 1), got {val:g}", field=name)
        return LagWindow("exp", val)
    raise InputError(f"unknown window {text!r} (use exp:P, hann or rect)", field=name)


def window_decay_rate(window: LagWindow, lags: int, fs: float) -> float:
    """Decay rate ``beta`` [rad/s... i.e. 1/s] of ``w(t) = exp(-beta t)``; 0 for other windows.

    The window reaches ``window.param`` at the last lag ``t = (L-1)/fs``:
    ``beta = -ln(p) fs / (L-1)``. It adds exactly ``beta`` to the decay rate ``sigma`` of every
    pole ``lambda = -sigma + i omega_d`` (units of ``sigma``: 1/s, i.e. rad/s on the real axis).
    """
    if window.kind != "exp":
        return 0.0
    return -math.log(window.param) * fs / (lags - 1)


def lag_window(window: LagWindow, lags: int, fs: float) -> np.ndarray:
    """Window values ``w_k`` for lags ``k = 0 .. lags-1`` (``w_0 = 1``)."""
    k = np.arange(lags, dtype=float)
    if window.kind == "exp":
        return np.exp(-window_decay_rate(window, lags, fs) * k / fs)
    if window.kind == "hann":
        return 0.5 * (1.0 + np.cos(np.pi * k / lags))
    return np.ones(lags)


def decimate(y: np.ndarray, q: int, workers: int | None = None) -> np.ndarray:
    """The record ``y (channels, N)`` at every ``q``-th sample of its band-limited version: the first ``M = N // q``
    x ``q`` samples are transformed, the Fourier lines below the new Nyquist frequency ``fs / (2 q)`` kept and
    transformed back on ``M`` samples (the Nyquist line, where it falls on the grid, halved into the real
    signal). Every kept line is the original's divided by ``q``, so the periodogram ``|Y|^2 / (N fs)`` at those
    frequencies is the record's own, exactly: an ideal anti-alias filter, where a time-domain filter would bend
    the spectrum near the new Nyquist frequency."""
    q = int(q)
    if q <= 1:
        return y
    M = y.shape[-1] // q
    Y = sfft.rfft(y[..., :M * q], axis=-1, workers=workers)[..., :M // 2 + 1] / q
    if M % 2 == 0:
        Y[..., -1] = Y[..., -1].real
    return sfft.irfft(Y, M, axis=-1, workers=workers)


def check_record(y: np.ndarray, lags: int | None = None) -> np.ndarray:
    y = np.asarray(y, dtype=float)
    if y.ndim == 1:
        y = y[None, :]
    if y.ndim != 2 or y.shape[1] < 2:
        raise InputError(f"record must be (channels, samples), got shape {y.shape}", field="y")
    if not np.all(np.isfinite(y)):
        bad = int(np.argmax(~np.all(np.isfinite(y), axis=1)))
        raise InputError(f"channel {bad + 1} contains NaN or infinite samples", field="y")
    std = y.std(axis=1)
    if np.any(std <= 1e-300 + 1e-12 * np.abs(y).max(axis=1)):
        raise InputError(f"channel {int(np.argmax(std <= 1e-300 + 1e-12 * np.abs(y).max(axis=1))) + 1} is constant",
                         field="y")
    if lags is not None and lags > y.shape[1]:
        raise InputError(f"{lags} lags need at least as many samples, the record has {y.shape[1]}", field="--lags")
    return y


def correlations(y: np.ndarray, lags: int, refs: list[int] | np.ndarray | None = None,
                 demean: bool = True, negative: bool = False, unbiased: bool = False,
                 workers: int | None = None, auto: bool = False, check: bool = True):
    """Biased output correlations of Eq. (I.46) for lags ``0 .. lags-1``.

    ``R[k, o, r] = 1/N sum_{n=0}^{N-1-k} y_o[n+k] y_ref_r[n]`` (zero beyond the record), by a
    zero-padded FFT of length ``>= N + lags`` (no circular wrap). Returns ``(lags, l, m)``;
    with ``negative=True`` also ``Rneg[k, o, r] = R_{-k}[o, r] = R_k[ref_r, o]`` (same shape).
    ``refs`` are channel indices (default: all channels); ``auto=True`` appends the
    auto-correlations of every channel ``(lags, l, 1)`` from the same FFT. ``unbiased=True`` divides lag ``k`` by
    ``N - k`` instead of ``N``: the biased estimate's expectation is ``R_k (1 - k/N)``, a linear
    taper that adds about ``1/T`` [1/s] to every pole's decay rate (0.5 % of the QEPAS mode's
    for a 60 s record with 2 s of lags; 2 % for 15 s blocks). ``check=False`` skips the record
    checks (NaN, constant channels) when the caller has made them.
    """
    y = check_record(y, lags) if check else np.asarray(y, dtype=float)
    n_ch, n = y.shape
    div = (n - np.arange(lags))[:, None] if unbiased else np.full((lags, 1), float(n))
    refs = np.arange(n_ch) if refs is None else np.asarray(refs, dtype=int)
    if demean:
        y = y - y.mean(axis=1, keepdims=True)
    nfft = sfft.next_fast_len(n + lags, real=True)
    Y = sfft.rfft(y, nfft, axis=1, workers=workers)
    out = np.empty((lags, n_ch, refs.size))
    neg = np.empty((lags, n_ch, refs.size)) if negative else None
    if auto:
        c = sfft.irfft(Y.real ** 2 + Y.imag ** 2, nfft, axis=1, workers=workers)[:, :lags].T
        auto_out = (c / div)[:, :, None]
    for j, r in enumerate(refs):
        c = sfft.irfft(Y * np.conj(Y[r]), nfft, axis=1, workers=workers)
        out[:, :, j] = c[:, :lags].T / div
        if neg is not None:
            neg[0, :, j] = c[:, 0] / div[0]
            neg[1:, :, j] = c[:, : nfft - lags: -1].T / div[1:]
    res: tuple = (out, neg) if negative else (out,)
    if auto:
        res = res + (auto_out,)
    return res if len(res) > 1 else res[0]


def auto_correlations(y: np.ndarray, lags: int, demean: bool = True, unbiased: bool = False,
                      workers: int | None = None) -> np.ndarray:
    """Auto-correlations ``R[k, o, 0]`` of every channel (Eq. (I.46) diagonal), ``(lags, l, 1)``."""
    y = check_record(y, lags)
    n = y.shape[1]
    if demean:
        y = y - y.mean(axis=1, keepdims=True)
    nfft = sfft.next_fast_len(n + lags, real=True)
    Y = sfft.rfft(y, nfft, axis=1, workers=workers)
    c = sfft.irfft(Y.real ** 2 + Y.imag ** 2, nfft, axis=1, workers=workers)[:, :lags].T
    div = (n - np.arange(lags))[:, None] if unbiased else float(n)
    return (c / div)[:, :, None]


def _lag_dft(x: np.ndarray, fs: float, band: tuple[float, float] | None) -> tuple[np.ndarray, np.ndarray]:
    """DFT over the lag axis (axis 0) of length ``len(x)``: grid ``j fs / L`` limited to ``band``."""
    lags = x.shape[0]
    X = sfft.rfft(x, axis=0)
    f = np.arange(X.shape[0]) * fs / lags
    if band is not None:
        sel = (f >= band[0] - 1e-9) & (f <= band[1] + 1e-9)
        return f[sel], X[sel]
    return f, X


def half_spectra(R: np.ndarray, fs: float, window: LagWindow | np.ndarray | None = None,
                 band: tuple[float, float] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Positive-lag half spectra, Eq. (I.48): ``(f [Hz], S+ (nf, l, m))``.

    ``S+(w) = w_0 R_0 / 2 + sum_{k=1}^{L-1} w_k R_k exp(-i w k dt)`` with ``R`` from
    :func:`correlations` and the frequency grid ``f_j = j fs / L`` (optionally only inside
    ``band``). Discrete scaling as in the thesis (unit^2 of the record, no ``dt`` factor).
    """
    lags = R.shape[0]
    if isinstance(window, LagWindow):
        w = lag_window(window, lags, fs)
    else:
        w = np.ones(lags) if window is None else np.asarray(window, dtype=float)
    x = R * w[:, None, None]
    x[0] = x[0] / 2.0
    return _lag_dft(x, fs, band)


def full_spectra(Sp: np.ndarray, Sp_neg: np.ndarray | None = None) -> np.ndarray:
    """Full spectra from half spectra, Eq. (I.49): ``S = S+ + (S+)^H``.

    For a square (all-references) ``Sp`` the Hermitian transpose is taken per frequency. For an
    outputs-vs-references block pass ``Sp_neg``, the half spectra of the negative-lag
    correlations ``R_{-k}[o, r]`` (:func:`correlations` with ``negative=True``): then
    ``S_or = S+_or + conj(S-_or)``, the same thing written element by element.
    """
    if Sp_neg is None:
        if Sp.shape[1] != Sp.shape[2]:
            raise ValueError("full_spectra of a non-square block needs the negative-lag half spectra")
        return Sp + np.conj(np.swapaxes(Sp, 1, 2))
    return Sp + np.conj(Sp_neg)


def correlogram(y: np.ndarray, fs: float, lags: int, window: LagWindow | None = None,
                refs: list[int] | np.ndarray | None = None, band: tuple[float, float] | None = None
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Half and full weighted-correlogram spectra of outputs vs references: ``(f, S+, S)``.

    Eq. (I.47) (two-sided sum over lags ``-L+1 .. L-1``) evaluated as Eq. (I.49).
    """
    R, Rn = correlations(y, lags, refs, negative=True)
    f, Sp = half_spectra(R, fs, window, band)
    _, Sm = half_spectra(Rn, fs, window, band)
    return f, Sp, full_spectra(Sp, Sm)


def welch(y: np.ndarray, fs: float, nperseg: int, refs: list[int] | np.ndarray | None = None,
          window: str = "hann", band: tuple[float, float] | None = None, overlap: float = 0.5
          ) -> tuple[np.ndarray, np.ndarray]:
    """Welch's averaged modified periodogram (two-sided-equivalent density, unit^2/Hz).

    Returns ``(f, P (nf, l, m))`` with ``P[:, o, r]`` the cross-spectral density of output
    ``o`` and reference ``r`` (``scipy.signal.csd``, one-sided, so ``P = 2 S dt`` in the
    correlogram's discrete scaling for ``f > 0``).
    """
    y = check_record(y, nperseg)
    refs = np.arange(y.shape[0]) if refs is None else np.asarray(refs, dtype=int)
    import scipy.signal as ss  # here: importing scipy.signal costs ~0.5 s CPU, and only Welch needs it

    f, P = ss.csd(y[:, None, :], y[refs][None, :, :], fs=fs, window=window, nperseg=nperseg,
                  noverlap=int(overlap * nperseg), axis=-1)
    # scipy's csd(x, y) = conj(X) Y; the correlogram convention is Y_o conj(Y_r)
    P = np.moveaxis(np.conj(P), -1, 0)
    if band is not None:
        sel = (f >= band[0]) & (f <= band[1])
        f, P = f[sel], P[sel]
    return f, P


@dataclass(frozen=True)
class OutputSpectra:
    """Half spectra (and the lag setup they came from) for identification."""

    f: np.ndarray          # (nf,) Hz
    half: np.ndarray       # (nf, l, m) S+ of Eq. (I.48)
    refs: np.ndarray       # (m,) reference channel indices
    fs: float
    lags: int
    window: LagWindow
    beta: float            # exponential-window decay rate added to every pole [1/s]
    auto: np.ndarray | None = None   # (nf, l, 1) auto half spectra of every channel


def output_spectra(y: np.ndarray, fs: float, lags: int, window: LagWindow, band: tuple[float, float],
                   refs: list[int] | np.ndarray | None = None, unbiased: bool = True,
                   auto: bool = False, check: bool = True, workers: int | None = None) -> OutputSpectra:
    """Weighted-correlogram half spectra of all outputs vs ``refs`` inside ``band``.

    With ``auto=True`` also every channel's auto half spectrum (for per-point estimates).
    """
    y = check_record(y, lags) if check else np.asarray(y, dtype=float)
    refs = np.arange(y.shape[0]) if refs is None else np.asarray(refs, dtype=int)
    res = correlations(y, lags, refs, unbiased=unbiased, auto=auto, check=False, workers=workers)
    R, Ra = res if auto else (res, None)
    f, Sp = half_spectra(R, fs, window, band)
    Sa = half_spectra(Ra, fs, window, band)[1] if Ra is not None else None
    return OutputSpectra(f, Sp, refs, fs, lags, window, window_decay_rate(window, lags, fs), Sa)
