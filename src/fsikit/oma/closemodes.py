"""Close modes: does one identified mode hold two? (the rank of the periodogram matrix in its peak, §I.4.2).

Where one mode dominates, the spectral matrix of the channels is rank one plus the noise,
``S(omega) = |h(omega)|^2 psi psi^T + N``, over the whole peak: its second eigenvalue stays at the noise level,
however the peak's height varies. Two modes with distinct shapes inside one half-power band make it rank two
there: the second eigenvalue rises with the weaker mode's peak. :func:`second_shape` measures, for a mode
``lambda``, the mean second eigenvalue of the smoothed periodogram matrix (``Re Y Y^H`` averaged over a tenth of a
half-power bandwidth, at least 5 lines) over the half-power band ``|f - f_r| < sigma / pi``, relative to its median
over the mode's ``+- halfwidth`` bandwidth window (every ``m``-th line of it, :func:`_level_rows`): about 1 for an
isolated mode (0.5-3.7 measured on isolated modes of 1-3 % damping, 1-10 % noise, 6 channels, 1200 s), 12-290 for
pairs 1-1.5 % apart
(``tests/oma/test_oma_closemodes.py``). A ratio above :data:`RANK_RATIO` with no other identified mode in the
band is a pair the identification did not separate: :func:`unresolved_pairs` names it in a warning, never a
silent merge.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from fsikit.oma import polymax, whittle
from fsikit.oma.clusters import MAC_STABLE, Cluster, mac_matrix

__all__ = ["RANK_RATIO", "second_shape", "unresolved_pairs", "reconcile", "peak_groups", "ADDED", "SPLIT",
           "FROM_CLUSTERS", "UNCONFIRMED", "DOUBTFUL", "EXPLAINED", "unconfirmed_clusters", "SEPARATION_STDS",
           "separating_record", "rank_ratio_below", "BOUND_CHANNELS"]

RANK_RATIO = 8.0


def _smoothed_matrix(Y: np.ndarray, m: int, rows: np.ndarray) -> np.ndarray:
    """``Re Y_k Y_k^H`` (len(rows), c, c) of the DFT lines ``Y (c, K)`` averaged over the ``2 m + 1`` lines around each
    line of ``rows`` (fewer at the ends): one batched product of each row's window of lines with itself."""
    c, K = Y.shape
    k = np.asarray(rows, dtype=int)
    W = sliding_window_view(np.pad(Y, ((0, 0), (m, m))), 2 * m + 1, axis=1)[:, k].transpose(1, 0, 2)
    Wr, Wi = np.ascontiguousarray(W.real), np.ascontiguousarray(W.imag)
    S = Wr @ Wr.transpose(0, 2, 1) + Wi @ Wi.transpose(0, 2, 1)
    return S / (np.minimum(k + m + 1, K) - np.maximum(k - m, 0))[:, None, None]


def _level_rows(K: int, m: int) -> np.ndarray:
    """The lines of a window of ``K`` whose smoothed matrices (``2 m + 1`` lines each) give the window's median
    level: every ``m``-th line. Neighbouring lines' averages share all but ``2 k`` of their ``2 m + 1`` lines, so
    the median of the window's second eigenvalues is the median of these (a window of 25 bandwidths at 10 lines per
    tenth of a bandwidth has 2,500 of them), at a ``1 / m`` of the eigenvalue problems."""
    return np.arange(m // 2, K, max(1, m))


def second_shape(y: np.ndarray, fs: float, lam: complex, halfwidth: float = 25.0,
                 limits: tuple[float, float] | None = None):
    """For the mode ``lam`` [rad/s] of record ``y (c, N)`` sampled at ``fs`` [Hz]: ``(ratio, f2 [Hz], u1, u2)``, the
    second eigenvalue's ratio of the module docstring, the frequency where the second eigenvalue peaks in the
    half-power band, and the first and second eigenvectors there (unit, real). ``ratio`` is NaN when the window
    holds too few lines or the record one channel."""
    ratio, _, f2, u1, u2 = _shapes_in_peak(y, fs, lam, halfwidth, limits)
    return ratio, f2, u1, u2


def _shapes_in_peak(y, fs: float, lam: complex, halfwidth: float, limits, k: int = 2):
    """:func:`second_shape` and, second, the frequency [Hz] where the first eigenvalue peaks in the half-power band:
    ``(ratio, f1, f2, u1, u2)``; ``k > 2``: the ratio of the ``k``-th eigenvalue instead (a ``k``-th shape), its
    line and eigenvector as ``f2``, ``u2``."""
    y = np.asarray(y, dtype=float)
    c, N = y.shape
    sig = abs(lam.real)
    f0 = lam.imag / (2 * np.pi)
    lo, hi = f0 - halfwidth * sig / np.pi, f0 + halfwidth * sig / np.pi
    if limits is not None:
        lo, hi = max(lo, limits[0]), min(hi, limits[1])
    keep = np.arange(max(1, int(np.ceil(lo * N / fs))), min(N // 2, int(np.floor(hi * N / fs))) + 1)
    nan = (float("nan"), float("nan"), float("nan"), np.zeros(c), np.zeros(c))
    if c < k or keep.size < 32:
        return nan
    f = keep * fs / N
    m = max(2, int(0.1 * sig / np.pi / (fs / N)))
    Y = whittle.fft_lines(y, fs, keep)
    band = np.flatnonzero(np.abs(f - f0) < sig / np.pi)
    if band.size < 1:
        return nan
    level = float(np.median(np.linalg.eigvalsh(_smoothed_matrix(Y, m, _level_rows(keep.size, m)))[:, -k]))
    S = _smoothed_matrix(Y, m, band)
    ev = np.linalg.eigvalsh(S)                  # the eigenvectors only at the line where they are used
    ratio = float(np.mean(ev[:, -k]) / level) if level > 0 else float("inf")
    i, i1 = int(np.argmax(ev[:, -k])), int(np.argmax(ev[:, -1]))
    V = np.linalg.eigh(S[i])[1]
    return ratio, float(f[band[i1]]), float(f[band[i]]), V[:, -1], V[:, -k]


SEPARATION_STDS = 3.0   # a pair is separated when its spacing is this many standard errors of the difference


def separating_record(f1_hz: float, f2_hz: float, zeta1: float, zeta2: float) -> float:
    """The record length [s] that separates two modes at ``f1_hz``, ``f2_hz`` [Hz] with damping ratios ``zeta1``,
    ``zeta2``: the duration at which their spacing is :data:`SEPARATION_STDS` standard errors of the difference of
    their frequency estimates.

    A mode's frequency estimated from a record of duration ``T`` (its whole peak, noise well below it) has the
    standard error ``std(omega) = sqrt(sigma / T)``, ``sigma = zeta omega`` its decay rate: the uncertainty law of
    Au (Mech. Syst. Signal Process. 48 (2014) 15-33), coefficient of variation ``sqrt(zeta / (2 pi N_c B_f))`` with
    ``N_c = f T`` periods and the bandwidth factor ``B_f -> 1`` of a wide band; the Whittle Fisher information of
    one mode's spectrum gives the same (``tests/oma/test_oma_closemodes.py``). Independent estimates of the two
    modes then differ with the std ``sqrt((sigma_1 + sigma_2) / T)``, and

        T = k^2 (sigma_1 + sigma_2) / (omega_1 - omega_2)^2,   k = SEPARATION_STDS:

    four times longer for half the spacing, twice for twice the damping. The bandwidth does not shrink with ``T``
    (it is the damping), but the poles are determined better. It is a lower bound: close modes' frequencies are
    more uncertain than separated ones' (Au, Brownjohn, Li & Raby, Mech. Syst. Signal Process. 147 (2021) 107018),
    the more so the more collinear their shapes at the channels, and noise at the peaks adds to it."""
    w1, w2 = 2 * np.pi * float(f1_hz), 2 * np.pi * float(f2_hz)
    sig = float(zeta1) * w1 + float(zeta2) * w2
    dw = abs(w1 - w2)
    return float(SEPARATION_STDS ** 2 * sig / dw ** 2) if dw > 0 else float("inf")


BOUND_CHANNELS = 4   # rank_ratio_below bounds with the 2 x 2 submatrices of this many channels (the noisiest)


def rank_ratio_below(y: np.ndarray, fs: float, lam: complex, threshold: float = RANK_RATIO, halfwidth: float = 25.0,
                     limits: tuple[float, float] | None = None) -> bool:
    """True when the ratio of :func:`second_shape` for the mode ``lam`` [rad/s] provably does not exceed
    ``threshold``, at a fraction of its cost: the second eigenvalues only on the half-power band's lines (a
    twenty-fifth of the window's), and below the window's median a bound. Every line's second eigenvalue is at least
    the second eigenvalue of each 2 x 2 principal submatrix of its matrix (Cauchy's interlacing theorem), so the
    median is at least the median of the largest of those (closed form, the :data:`BOUND_CHANNELS` channels of
    highest median periodogram, the same smoothed entries). False: not decided (:func:`second_shape` gives the
    ratio). Where it returns True, ``second_shape(...)[0] > threshold`` is False."""
    y = np.asarray(y, dtype=float)
    c, N = y.shape
    sig, f0 = abs(lam.real), lam.imag / (2 * np.pi)
    lo, hi = f0 - halfwidth * sig / np.pi, f0 + halfwidth * sig / np.pi
    if limits is not None:
        lo, hi = max(lo, limits[0]), min(hi, limits[1])
    keep = np.arange(max(1, int(np.ceil(lo * N / fs))), min(N // 2, int(np.floor(hi * N / fs))) + 1)
    if c < 2 or keep.size < 32:
        return False
    band = np.flatnonzero(np.abs(keep * fs / N - f0) < sig / np.pi)
    if band.size < 1:
        return False
    m = max(2, int(0.1 * sig / np.pi / (fs / N)))
    Y = whittle.fft_lines(y, fs, keep)
    top = np.sort(np.argsort(np.median(Y.real ** 2 + Y.imag ** 2, axis=1))[-min(c, BOUND_CHANNELS):])
    S = _smoothed_matrix(Y[top], m, _level_rows(keep.size, m))   # these channels' entries of second_shape's level
    i, j = np.triu_indices(top.size, 1)
    a, d, b = S[:, i, i], S[:, j, j], S[:, i, j]
    level = float(np.median(np.max(0.5 * (a + d) - np.sqrt((0.5 * (a - d)) ** 2 + b ** 2), axis=1)))
    ev2 = np.linalg.eigvalsh(_smoothed_matrix(Y, m, band))[:, -2]
    return bool(level > 0 and float(np.mean(ev2)) <= threshold * level * (1.0 - 1e-9))


EXPLAINED = 0.75   # share of the second shape's energy in the span of identified shapes that explains it


def _explained(u2: np.ndarray, shapes: np.ndarray | None, near: np.ndarray) -> bool:
    """The second eigenvector ``u2`` lies in the span of the identified shapes ``shapes[near]`` (real parts): the
    rank two of the peak is the tails of identified neighbours (a 10-storey frame's 12.06 Hz mode, its second shape
    a mix of its own and the 12.79 Hz mode's, MAC 0.55 and 0.44), not a hidden mode."""
    if shapes is None or near.size < 2 or near.size >= u2.size:    # the mode alone never explains its pair
        return False
    B = np.real(np.asarray(shapes)[near]).T
    coef = np.linalg.lstsq(B, u2, rcond=None)[0]
    return bool(np.sum((B @ coef) ** 2) >= EXPLAINED * np.sum(u2 ** 2))


def unresolved_pairs(y: np.ndarray, fs: float, lam: np.ndarray, halfwidth: float = 25.0,
                     limits: tuple[float, float] | None = None,
                     shapes: np.ndarray | None = None) -> list[tuple[int, str]]:
    """The identified modes ``lam`` [rad/s] that hold a second mode with another shape (:func:`second_shape`
    above :data:`RANK_RATIO`, no other identified mode in their half-power band, the second shape not in the span
    of the identified ``shapes (n, channels)`` of the mode and its neighbours within 6 decay rates, whose tails
    reach its peak): ``[(index, warning)]``. The warning names what would separate the pair, with the record length
    of :func:`separating_record` for two modes at the mode's damping, as far apart as the peaks of the first and the
    second eigenvalue in the band (at least one line ``fs / N``): the weaker mode's peak, or the crossing of the two
    modes' peaks when they are as strong, so the spacing is that or up to twice that."""
    lam = np.atleast_1d(np.asarray(lam, dtype=complex))
    out = []
    for r, p in enumerate(lam):
        sig = abs(p.real)
        others = np.delete(lam, r)
        if others.size and np.any(np.abs(others.imag - p.imag) < 2 * sig):
            continue                        # its pair is identified
        if rank_ratio_below(y, fs, p, RANK_RATIO, halfwidth, limits):
            continue                        # not a pair (proved on the half-power band's lines)
        ratio, f1, f2, u1, u2 = _shapes_in_peak(y, fs, p, halfwidth, limits)
        if not ratio > RANK_RATIO:
            continue
        near = np.flatnonzero(np.abs(lam.imag - p.imag) <= 6 * np.maximum(sig, np.abs(lam.real)))   # tails
        if _explained(u2, shapes, near):
            continue
        f0, z0 = abs(p) / (2 * np.pi), sig / abs(p)
        df = max(abs(f2 - f1), fs / y.shape[1])     # the peaks of the two shapes, at least a line apart
        t, dur = separating_record(f0 - df / 2, f0 + df / 2, z0, z0), y.shape[1] / fs
        length = (f"a longer record: about {t:.3g} s ({t / dur:.2g} x this one)" if t > dur else
                  f"not a longer record (this one, {dur:.3g} s, is longer than the {t:.3g} s they need)")
        out.append((r, f"the mode at {f0:.6g} Hz (damping {z0:.3g}) may be two close modes: the channels' "
                       f"periodogram matrix has a second shape in its half-power band (second eigenvalue "
                       f"{ratio:.3g} x its level in the window, largest at {f2:.6g} Hz, the first at {f1:.6g} Hz), "
                       f"which the identification did not separate; its damping and shape describe the pair. To "
                       f"separate them: --refs all, channels where the two shapes differ; {length} for modes "
                       f"{df:.3g} Hz apart at this damping ({SEPARATION_STDS:g} standard errors of their frequency "
                       f"difference, fsikit.oma.closemodes.separating_record); check the shapes (autoMAC) of the "
                       f"result"))
    return out


def peak_groups(lam_a: np.ndarray, lam_b: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """Connected groups of the poles ``lam_a`` and ``lam_b`` [rad/s] under "shares a peak" (``|lambda_i -
    lambda_j| < 2 max(sigma_i, sigma_j)``): ``[(indices into lam_a, indices into lam_b)]``, by frequency."""
    lam = np.concatenate([np.asarray(lam_a, dtype=complex), np.asarray(lam_b, dtype=complex)])
    na = len(lam_a)
    sig = np.abs(lam.real)
    A = np.abs(lam[:, None] - lam[None, :]) < 2 * np.maximum(sig[:, None], sig[None, :])
    lab = -np.ones(lam.size, int)
    for s in np.argsort(lam.imag):
        if lab[s] >= 0:
            continue
        todo, lab[s] = [s], s
        while todo:
            k = todo.pop()
            for j in np.flatnonzero(A[k] & (lab < 0)):
                lab[j] = s
                todo.append(j)
    out = []
    for g in dict.fromkeys(lab[np.argsort(lam.imag)]):
        i = np.flatnonzero(lab == g)
        out.append((i[i < na], i[i >= na] - na))
    return out


ADDED = "c"     # Pole.status of a cluster the detector did not see (it must prove significant to stay)
SPLIT = "p"     # Pole.status of a cluster of a peak the detector merged (a close pair)
FROM_CLUSTERS = (ADDED, SPLIT)   # poles whose shape is the cluster's (all channels as references)
UNCONFIRMED = "u"   # Pole.status of a detector pole no cluster is near (it must prove significant to stay)
DOUBTFUL = (ADDED, UNCONFIRMED)  # poles the clusters and the detector do not both see: tested at their pole


def unconfirmed_clusters(lam_fit: np.ndarray, lam_cl: np.ndarray, added: np.ndarray) -> list[str]:
    """Why the fit of each cluster-only pole (``added``, status :data:`ADDED`; also the detector's poles no cluster
    confirms, :data:`UNCONFIRMED`) does not confirm its cluster (or detector pole), ``""`` where it does.
    ``lam_fit`` [rad/s] are the estimator's poles, ``lam_cl`` the detector's (the cluster's for an added pole).
    A cluster-only pole claims a mode at the cluster's pole; the likelihood confirms it only where its fitted pole
    stays in that peak (``|lam_fit - lam_cl| < 2 max(sigma)``, the peak of :func:`peak_groups`) and shares no peak
    with another pole. A fit that leaves the peak found no mode where the cluster had one (a 240 s record's 7.02 Hz
    cluster fitted at 6.45 Hz, 8.6 decay rates away); a fit that joins another mode's peak is a split of that mode
    with no evidence of a second shape (a 60 %-noise frame's 4.62 Hz cluster fitted at 4.702 Hz beside the
    4.730 Hz mode), which :func:`reconcile` would only have accepted with the rank-two test."""
    lam_fit, lam_cl = np.asarray(lam_fit, dtype=complex), np.asarray(lam_cl, dtype=complex)
    sig = np.abs(lam_fit.real)
    near = np.abs(lam_fit[:, None] - lam_fit[None, :]) < 2 * np.maximum(sig[:, None], sig[None, :])
    np.fill_diagonal(near, False)
    out = []
    for r in range(lam_fit.size):
        f, f0 = lam_fit[r].imag / (2 * np.pi), lam_cl[r].imag / (2 * np.pi)
        if not added[r]:
            out.append("")
        elif abs(lam_fit[r] - lam_cl[r]) >= 2 * max(sig[r], abs(lam_cl[r].real)):
            out.append(f"its fit left its peak ({f0:.6g} -> {f:.6g} Hz): no mode where one was claimed")
        elif near[r].any():
            g = lam_fit[int(np.flatnonzero(near[r])[0])].imag / (2 * np.pi)
            out.append(f"its fit ({f:.6g} Hz) shares the peak of the pole at {g:.6g} Hz: a split of that mode, with no "
                       f"second shape in the record's peak")
        else:
            out.append("")
    return out


def _pole_of(c: Cluster, status: str = "s") -> polymax.Pole:
    return polymax.Pole(c.size, c.lam, c.lam, c.f_hz, c.damping, c.shape, status)


def _distinct_shapes(j: np.ndarray, clusters: list[Cluster]) -> np.ndarray:
    """The clusters ``j`` of one peak without repeats of a shape: a cluster whose shape has MAC >= MAC_STABLE with
    a larger one of the peak is that mode again (a 60 %-noise frame's 3.68 Hz mode gave clusters at 3.67 Hz of 46
    poles and 3.80 Hz of 14, both with its shape)."""
    keep: list[int] = []
    for k in sorted(j, key=lambda k: -clusters[k].size):
        if all(mac_matrix(clusters[k].shape[:, None], clusters[q].shape[:, None])[0, 0] < MAC_STABLE for q in keep):
            keep.append(k)
    return np.array(sorted(keep, key=lambda k: clusters[k].f_hz), dtype=int)


DISTINCT = 0.9   # MAC below which two shapes are two modes (and above which the channels cannot tell them apart)
TAILS = 6.0      # decay rates of the broader of two poles within which one's tails reach the other's peak


def _tail_of(k: int, clusters: list[Cluster]) -> int | None:
    """The larger cluster whose mode cluster ``k`` repeats: its shape (MAC >= :data:`DISTINCT`) within
    :data:`TAILS` decay rates of the broader of the two, or None. Covariance SSI on a record short for its lightly
    damped modes describes a mode's correlation with extra broad poles of that mode's shape: on ten 240 s records
    of 0.15 % modes, every cluster no mode was near (4.40 Hz at 1.9 %, 4.81 Hz at 3.9 %, 1.70 Hz at 3.2 %, ...)
    had the shape of the mode beside it (MAC 0.90-0.99; the three modes' shapes 0.00-0.05 apart)."""
    c = clusters[k]
    for q, o in enumerate(clusters):
        near = abs(o.lam - c.lam) < TAILS * max(-o.lam.real, -c.lam.real)
        if q != k and o.size > c.size and near and mac_matrix(o.shape[:, None], c.shape[:, None])[0, 0] >= DISTINCT:
            return q
    return None


def _without_tails(j: np.ndarray, clusters: list[Cluster], notes: list) -> np.ndarray:
    """The clusters ``j`` of a peak that are not the tails of a larger one (:func:`_tail_of`), one per shape
    (:func:`_distinct_shapes`); each tail left out is named in ``notes``."""
    own = []
    for k in j:
        q = _tail_of(int(k), clusters)
        if q is None:
            own.append(int(k))
            continue
        c, o = clusters[int(k)], clusters[q]
        notes.append(f"covariance-SSI cluster at {c.f_hz:.6g} Hz (damping {c.damping:.3g}) not taken as a mode: its "
                     f"shape is that of the mode at {o.f_hz:.6g} Hz beside it (a repeat of that mode's tails)")
    return _distinct_shapes(np.array(own, dtype=int), clusters) if own else np.zeros(0, dtype=int)


def _cluster_only(j: np.ndarray, clusters: list[Cluster], notes: list, y, fs: float, halfwidth: float,
                  limits) -> list:
    """The poles to add for the clusters ``j`` of a peak no detector pole is in (status :data:`ADDED`): not the tails
    of a larger cluster (:func:`_tail_of`), one per shape (:func:`_distinct_shapes`), and two or more only where
    their shapes are distinct and the periodogram matrix holds a second shape there (:func:`_rank_two`): a pair, as
    in a detector's peak (status :data:`SPLIT`); else the largest."""
    j = _without_tails(j, clusters, notes)
    if not j.size:
        return []
    V = np.array([clusters[k].shape for k in j]).T
    lam = np.array([clusters[k].lam for k in j])
    if j.size < 2:
        return [_pole_of(clusters[k], ADDED) for k in j]
    if float(np.min(mac_matrix(V, V))) < DISTINCT and (y is None or _rank_two(y, fs, lam, halfwidth, limits)):
        return [_pole_of(clusters[k], SPLIT) for k in j]
    return [_pole_of(clusters[int(j[np.argmax([clusters[k].size for k in j])])], ADDED)]


def _rank_two(y, fs, lam: np.ndarray, halfwidth: float, limits) -> bool:
    """The periodogram matrix holds a second shape in the peak of the broadest pole of ``lam``
    (:func:`second_shape` above :data:`RANK_RATIO`): the record's own evidence of a pair."""
    p = complex(lam[int(np.argmin(lam.real))])
    return not rank_ratio_below(y, fs, p, RANK_RATIO, halfwidth, limits) and bool(
        second_shape(y, fs, p, halfwidth, limits)[0] > RANK_RATIO)


def reconcile(sel: list, clusters: list[Cluster], notes: list, y=None, fs: float = 1.0, halfwidth: float = 25.0,
              limits: tuple[float, float] | None = None) -> list:
    """The detector's selection ``sel`` (``Pole``) checked against the SSI clusters (:mod:`fsikit.oma.clusters`),
    peak by peak (:func:`peak_groups`):

    * as many detector poles as clusters: the detector's poles (the detector sees the modes);
    * more detector poles than clusters of distinct shapes: the detector pole nearest each cluster, the others
      dropped with the reason in ``notes`` (one shape in a peak is one mode: a split of its resonance);
    * the clusters of a peak are first rid of the tails of a larger cluster (:func:`_tail_of`: a 10-storey frame's
      13.23 Hz mode at 2 %, 600 s, gave clusters at 13.21 Hz, 0.9 %, and 13.39 Hz, 1.9 %, with its shape, MAC 0.93
      to each other: three "modes" in its peak with the 12.79 Hz one);
    * a peak holding more clusters of distinct shapes than detector poles, or two or more clusters with distinct
      shapes (MAC < 0.9), where the record's periodogram matrix holds a second shape (:func:`second_shape`, when
      ``y`` is given): the clusters (a close pair the detector merged: two shapes are two modes; one shape in one
      peak is one mode, :func:`_distinct_shapes`). Without that second shape the detector's poles are kept: a
      10-storey frame's clusters held a 0.3 % pole of 11 orders 3.5 % below a 2 % mode, an SSI noise pole;
    * a cluster that no detector pole is near: added (a mode the detector missed), with status :data:`ADDED`:
      it stays only if the likelihood finds it significant at its pole and its fit stays in its peak
      (``fsikit.oma.identify``, :func:`unconfirmed_clusters`); not where its shape is that of a larger cluster beside
      it (:func:`_tail_of`), and one per peak unless two distinct shapes make a pair (:func:`_cluster_only`);
    * a detector pole that no cluster confirms: status :data:`UNCONFIRMED`, tested as a cluster-only pole is (it
      stays only if significant at its pole, its fit stays in its peak and, near Nyquist, the likelihood puts it
      where the detector does: ``fsikit.oma.identify``). The detector's poles are stable over its orders; the
      clusters miss lightly damped modes of short records (240 s of 0.15-0.25 % modes: one of eight modes dropped
      on two records of five, 7.83 and 15.69 Hz, both significant). Dropping them all instead had been chosen for
      an SSI pole at 5.52 Hz, 0.7 %, for a 4.5 % mode at 5.39 Hz near Nyquist (``--estimator ssi``), which
      :func:`fsikit.oma.estimators.astray` now drops.

    With no cluster at all, or clusters confirming fewer than half of the detector's poles (a record the cluster
    pass does not suit: too short, a mode too light for its lags), the selection is kept, with a note."""
    if not clusters:
        return list(sel)
    lam_s = np.array([p.lam_c for p in sel], dtype=complex)
    lam_c = np.array([c.lam for c in clusters], dtype=complex)
    out = []
    groups = peak_groups(lam_s, lam_c)
    confirmed = sum(i.size for i, j in groups if j.size)
    if 2 * confirmed < len(sel):       # the cluster pass does not see this record's modes: no judge of them
        notes.append(f"the covariance-SSI clusters confirm {confirmed} of the detector's {len(sel)} modes: "
                     f"the detector's selection is kept unchecked (close pairs and spurious poles not looked for)")
        return list(sel)
    for i, j in groups:
        if j.size == 0:              # a claim of the detector alone: it stays only if the likelihood needs it
            out += [replace(sel[k], status=UNCONFIRMED) for k in i]
            continue
        if i.size == 0:
            out += _cluster_only(j, clusters, notes, y, fs, halfwidth, limits)
            continue
        j = _without_tails(j, clusters, notes)
        V = np.array([clusters[k].shape for k in j]).T
        distinct = j.size >= 2 and float(np.min(mac_matrix(V, V))) < DISTINCT
        pair = (j.size > i.size or distinct) and (y is None or _rank_two(y, fs, lam_s[i], halfwidth, limits))
        if pair:
            out += [_pole_of(clusters[k], SPLIT) for k in j]
        elif j.size > i.size or distinct:
            out += [sel[k] for k in i]     # no second shape in the record's peak: the clusters' extra pole is noise
        elif i.size > j.size:          # one shape per cluster: the detector pole nearest each, the others repeats
            near = {int(i[np.argmin(np.abs(lam_s[i] - lam_c[k]))]) for k in j}
            out += [sel[k] for k in sorted(near)]
            for k in sorted(set(i.tolist()) - near):
                p = sel[k]
                notes.append(f"pole at {p.f_hz:.6g} Hz (damping {p.damping:.3g}) dropped: its peak holds "
                             f"{j.size} shape(s) in the covariance-SSI clusters, already described by "
                             f"{', '.join(f'{sel[q].f_hz:.6g} Hz' for q in sorted(near))}")
        else:
            out += [sel[k] for k in i]
    return sorted(out, key=lambda p: p.f_hz)
