"""Automatic identification settings: lags, lag window, model orders and SSI block rows.

The rules (docs/oma.md, "Choosing settings"), from the decay rates ``sigma = zeta omega`` [1/s]
of a first coarse pass:

* **lags** ``L = 4 fs / sigma_min`` (rounded up to a fast FFT length): the correlations of
  the slowest mode have decayed to ``e^-4`` (1.8 %) at the last lag, so truncation costs
  nothing, while the half spectra of fast-decaying modes are not drowned in the noise of long
  lags. The record must be at least ``4 L`` long (``16 / sigma_min``, for which the
  finite-record limit of that mode's damping is 25 %); on a shorter one the lags are cut to a quarter of
  the record and a warning names the mode and the record length it would need.
* **window** ``exp:P`` with ``beta = WINDOW_FRACTION sigma_min`` (25 %): the damping the window
  adds is a quarter of the smallest decay identified (and is removed exactly afterwards).
* **ladder** (modes with very different decay rates): the coarse pass is a ladder of lags ``N/16,
  N/32, ..., 64`` (:func:`coarse_ladder`, windows :data:`LADDER_WINDOWS` on each rung): at lags long
  enough for a slow mode the half spectra of a fast-decaying one are noise, so each mode shows where
  the lags suit it. The detection reports a mode from the rule's pass when its own lags
  ``4 fs / sigma`` are within 2x of that pass's, otherwise from the ladder pass nearest to them
  (:func:`merge_passes`).
* **orders** grow through :data:`ORDER_STEPS` until two consecutive maxima select the same
  modes (same count, frequencies within the stabilisation tolerance).
* **decimation** (a record sampled far above its content: real records at 200-1000 Hz of modes below 20 Hz):
  the content edge ``f_c`` is the highest frequency at which some channel's spectrum stands above its noise floor
  (:func:`content_edge`); when ``fs / (2 q) >= DECIMATE_MARGIN f_c`` for an integer ``q >= 2`` the record is
  analysed at ``fs / q`` (:func:`decimation`; :func:`fsikit.oma.spectra.decimate` keeps every Fourier line below
  the new Nyquist frequency exactly, so the periodogram the final estimators fit is the record's own). Over a
  band of which the modes fill a tenth, a low-order PolyMAX spends its poles on the noise (a 10-storey frame
  at 200 Hz: no mode of the coarse passes), and SSI's poles crowd at ``z = 1``.
* **block rows** (SSI) ``i = max(ceil((2 n_max + 2) / r), ceil(fs / f_min))`` with ``r`` the
  number of references: a state of ``2 n_max`` fits, and ``2 i`` lags span two periods of the
  lowest mode.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.fft as sfft

from fsikit.errors import InputError
from fsikit.oma.spectra import LagWindow

__all__ = ["Settings", "LAG_DECAYS", "WINDOW_FRACTION", "ORDER_STEPS", "coarse_lags", "lags_for", "window_for",
           "rows_for", "orders_agree",
           "coarse_ladder", "distinct_poles", "merge_passes", "content_edge", "decimation", "DECIMATE_MARGIN"]

LAG_DECAYS = 4.0          # lags span 4 decay times of the slowest mode
WINDOW_FRACTION = 0.25    # the exponential window adds 25 % of the smallest decay rate
RECORD_LAGS = 4           # the record holds at least 4 x the lags
#: the maximum orders tried, about a fifth to a third apart above 24: each order's poles are computed once as they grow
#: (the companion matrices' eigenvalues cost the cube of order x references), so the step that confirms the
#: previous one is most of the cost; a 10-mode frame whose selections settle at 80 (7 modes at 64, 8 at 72-128) had
#: confirmed 96 at 128 (2/3 of its detection), and with every channel a reference its settled 32 at 48
ORDER_STEPS = (8, 16, 24, 32, 40, 48, 64, 80, 96, 128)
KEEP_FIRST = 2.0          # the rule's pass reports the modes whose own lags are within 2x of its lags
MAX_MISFIT = 8.0          # no pass reports a mode whose own lags are more than 8x away from its lags
MIN_LAGS = 64
LADDER_WINDOWS = (0.01, 0.1)   # exp:P windows of every ladder rung
LADDER_STEP = 2.0          # ratio of consecutive ladder lags
DECIMATE_MARGIN = 2.0      # the decimated Nyquist frequency is at least this many times the content edge
DECIMATE_MIN_SAMPLES = 4096   # a decimated record keeps at least this many samples
FLOOR_SIGMAS = 8.0         # a line stands above the noise floor by more than 8 standard errors of the Welch average


@dataclass(frozen=True)
class Settings:
    """The settings an identification ran with (given or chosen) and how each was chosen."""

    band: tuple[float, float]
    lags: int
    window: LagWindow
    max_order: int
    block_rows: int | None
    beta: float
    chosen: dict = field(default_factory=dict)      # setting -> rule text, for the automatic ones
    passes: tuple = ()    # further detection passes of faster-decaying modes: (lags, LagWindow, max_order)
    response: str = ""    # the Whittle estimator's residue phases: free or tied to a response, and why
    response_source: str = ""   # where the response came from: given, the record's declared units, or the likelihood
    decimation: int = 1   # the record was analysed at fs / decimation (:func:`decimation`)
    lags_pole_hz: float | None = None   # the coarse pole whose decay set the automatic lags (None: lags given)

    def as_dict(self) -> dict:
        return {"band": list(self.band), "lags": self.lags, "window": str(self.window),
                "max_order": self.max_order, "block_rows": self.block_rows, "window_decay_rate": self.beta,
                "passes": [{"lags": L, "window": str(w), "max_order": n} for L, w, n in self.passes],
                "response": self.response, "response_source": self.response_source, "decimation": self.decimation,
                "automatic": dict(self.chosen)}


def coarse_lags(n: int) -> int:
    """Lags of the coarse pass: a power of two near ``n / 16``, between 256 and 131072."""
    return int(min(131072, max(256, 2 ** int(math.floor(math.log2(max(n // 16, 2)))))))


def coarse_ladder(n: int, fs: float, band: tuple[float, float], min_lines: int = 18) -> list[int]:
    """Lags of the coarse passes: :func:`coarse_lags` divided by :data:`LADDER_STEP` (2) down to
    :data:`MIN_LAGS`, while the band holds ``min_lines`` lines of the grid ``fs / L`` (enough for order 8)."""
    L0, out = coarse_lags(n), []
    for k in range(64):
        L = int(round(L0 / LADDER_STEP ** k))
        if L < MIN_LAGS or (band[1] - band[0]) * L / fs < min_lines:
            break
        out.append(L)
    return out or [L0]


def _own_lags(lam: np.ndarray, fs: float) -> np.ndarray:
    return LAG_DECAYS * fs / np.maximum(-np.asarray(lam, dtype=complex).real, 1e-300)


def distinct_poles(passes: list[np.ndarray]) -> np.ndarray:
    """Poles [rad/s] of several passes (in order of preference) without repeats: a pole within one decay
    rate ``|lambda_a - lambda_b| < max(sigma_a, sigma_b)`` of a kept one is the same mode."""
    kept: list[complex] = []
    for lam in passes:
        for p in np.atleast_1d(lam):
            if p.real < 0 and all(abs(p - q) >= max(-p.real, -q.real) for q in kept):
                kept.append(complex(p))
    return np.array(kept, dtype=complex)


def merge_passes(lags: list[int], sels: list[list], fs: float) -> list:
    """One selection from detection passes with lags ``lags`` (their selected poles ``sels``: ``Pole`` with
    ``lam_c``), the first being the pass of the automatic rule.

    A pole's *misfit* is the ratio of its own lags ``4 fs / sigma`` to its pass's lags (>= 1). Poles of
    different passes within one decay rate of each other (``|lambda_a - lambda_b| < max(sigma_a, sigma_b)``)
    are the same mode (two poles of the same pass never are: its model holds both), reported by the first pass if
    its misfit is at most :data:`KEEP_FIRST` and otherwise by
    the pass with the smallest misfit; a pole whose misfit exceeds :data:`MAX_MISFIT` is not reported (a
    pass sees its modes well only when its lags suit their decay). A single pass is returned as it is.
    """
    if len(sels) == 1:
        return list(sels[0])
    logL = np.log(np.asarray(lags, dtype=float))
    cand = []
    for g, sel in enumerate(sels):
        for p in sel:
            d = float(abs(np.log(_own_lags(p.lam_c, fs)) - logL[g]))
            if d <= math.log(MAX_MISFIT):
                cand.append((-1.0 if g == 0 and d <= math.log(KEEP_FIRST) else d, g, p))
    cand.sort(key=lambda c: c[0])
    kept: list = []
    for _, g, p in cand:        # two poles of one pass are two modes of its model, never one
        if all(h == g or abs(p.lam_c - q.lam_c) >= max(-p.lam_c.real, -q.lam_c.real) for h, q in kept):
            kept.append((g, p))
    return sorted((p for _, p in kept), key=lambda p: p.f_hz)


def lags_for(sig: np.ndarray, f_hz: np.ndarray, fs: float, n: int) -> tuple[int, str]:
    """Lags ``4 fs / sigma_min`` for decay rates ``sig`` [1/s] of modes at ``f_hz`` on a record of ``n`` samples:
    ``(lags, warning)``. A record shorter than :data:`RECORD_LAGS` x those lags is no reason for no answer: the
    lags are cut to what it supports (``n / RECORD_LAGS``, at least :data:`MIN_LAGS` when it holds 4 x that) and
    the warning names the mode and the record length the rule needs (the final estimators' standard errors come
    from the whole record's periodogram, so they widen with the short record by themselves); ``""`` otherwise."""
    i = int(np.argmin(sig))
    L = max(int(sfft.next_fast_len(int(math.ceil(LAG_DECAYS * fs / sig[i])))), MIN_LAGS)
    if RECORD_LAGS * L <= n:
        return L, ""
    cut = int(max(n // RECORD_LAGS, min(MIN_LAGS, n // 2), 16))
    if cut > n:
        raise InputError(f"the record has {n} samples, too few for any correlation lag", field="lags")
    need = RECORD_LAGS * L / fs
    return cut, (f"the record ({n / fs:.4g} s) is short for the mode at {f_hz[i]:.4g} Hz (damping "
                 f"{sig[i] / (2 * np.pi * f_hz[i]):.2g}, decay time {1 / sig[i]:.3g} s): lags cut from {L} to {cut} "
                 f"({cut * sig[i] / fs:.2g} decay times); the default accuracy needs a record of at least "
                 f"{need:.4g} s (its standard errors are those of the short record)")


def window_for(sig_min: float, lags: int, fs: float) -> LagWindow:
    """``exp:P`` whose decay rate ``beta = -ln(P) fs / (L - 1)`` is ``WINDOW_FRACTION sigma_min``."""
    p = math.exp(-WINDOW_FRACTION * sig_min * (lags - 1) / fs)
    return LagWindow("exp", float(min(max(p, 1e-6), 0.99)))


def rows_for(max_order: int, refs: int, fs: float, f_min: float) -> int:
    """SSI block rows of the module docstring."""
    return int(max(math.ceil((2 * max_order + 2) / max(refs, 1)), math.ceil(fs / max(f_min, 1e-300)), 4))


def orders_agree(a: list, b: list, df: float) -> bool:
    """Two selections (lists of poles with ``f_hz``) name the same modes."""
    if len(a) != len(b) or not a:
        return False
    fa, fb = np.sort([p.f_hz for p in a]), np.sort([p.f_hz for p in b])
    return bool(np.all(np.abs(fa - fb) <= df * fb))


def content_edge(y: np.ndarray, fs: float) -> float:
    """The record's content edge [Hz]: the highest frequency at which some channel's Welch spectrum (Hann segments
    of about ``N / 32`` samples, half overlapping) stands above that channel's noise floor, on three neighbouring
    lines. The floor is the channel's median level over ``fs/4 .. fs/2``; a line stands above it by
    ``max(2, 1 + FLOOR_SIGMAS / sqrt(K))`` (``K`` segments: the relative standard error of the average is
    ``1 / sqrt(K)``, so noise lines never reach it). A record whose upper half holds modes has its floor raised
    by them and its edge near ``fs / 2``: nothing is cut from it."""
    from scipy import signal

    n = y.shape[1]
    nper = int(min(4096, max(256, 2 ** int(math.floor(math.log2(max(n // 32, 2)))))))
    nper = min(nper, n)
    f, P = signal.welch(y, fs, nperseg=nper, axis=-1)
    K = max(1, 2 * n // nper - 1)
    upper = f >= fs / 4
    floor = np.median(P[:, upper], axis=1, keepdims=True)
    above = P > max(2.0, 1.0 + FLOOR_SIGMAS / math.sqrt(K)) * np.maximum(floor, 1e-300)
    run = above[:, :-2] & above[:, 1:-1] & above[:, 2:]       # three neighbouring lines (a Hann peak spans four)
    hit = np.flatnonzero(run.any(axis=0))
    return float(f[hit[-1] + 2]) if hit.size else float(fs / 2)


def decimation(y: np.ndarray, fs: float, band_hi: float | None = None) -> tuple[int, str]:
    """``(q, rule)``: the integer decimation of the record ``y (channels, N)`` at ``fs`` [Hz] (1: none), with the
    text of the rule. ``band_hi``: the upper edge [Hz] of a band the user gave (the content of interest), else the
    :func:`content_edge`. ``q`` is the largest integer with ``fs / (2 q) >= DECIMATE_MARGIN x edge`` and at
    least :data:`DECIMATE_MIN_SAMPLES` samples left."""
    edge = float(band_hi) if band_hi is not None else content_edge(y, fs)
    q = int(min(fs / (2 * DECIMATE_MARGIN * max(edge, 1e-300)), y.shape[1] // DECIMATE_MIN_SAMPLES))
    if q < 2:
        return 1, ""
    what = f"the band's upper edge {edge:.4g} Hz" if band_hi is not None else (
        f"the record's content ends near {edge:.4g} Hz (every channel's spectrum at its noise floor above)")
    return q, (f"{what}: analysed at fs / {q} = {fs / q:.6g} Hz (Nyquist frequency >= {DECIMATE_MARGIN:g} x that; "
               f"every Fourier line below it kept exactly)")
