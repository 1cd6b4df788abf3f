"""The Whittle estimator of an identification (the default): each mode's projection of the channels, then the
periodogram matrix of all channels (§I.4.2; :mod:`fsikit.oma.whittle`, :mod:`fsikit.oma.joint`).

:func:`whittle_fit` fits every detected mode on its modal-filter projection (:func:`modal_filter`) with the exact
modal spectrum, then on the periodogram matrix of all channels (:func:`fsikit.oma.joint.refine`) or, where that
does not apply, with the residue phases tied to the likeliest response; :func:`estimate_whittle` adds the blocks
and the likelihood-ratio significance (:func:`significant`) of the poles the screening of poles reads
(:func:`screened`; the others ``inf``).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.special import chdtri  # chi2.isf(q, dof) = chdtri(dof, q); scipy.stats costs ~1 s to import

from fsikit.oma import closemodes, joint, pairfit, shapes, whittle
from fsikit.oma.detect import detector_poles, record_blocks
from fsikit.oma.options import RESPONSES, Estimate, Work

__all__ = ["TIE_LEVEL", "AGREE", "FALSE_ALARM", "WhittleFit", "whittle_fit", "estimate_whittle", "significant",
           "shares_peak", "modal_filter", "record_lines",
           "fit_significance", "screened", "add_blocks", "leakage_corrected"]

TIE_LEVEL = 0.01        # a tied residue phase is kept unless the likelihood rejects it at this level
AGREE = 5.0             # the matrix fit of a pole is kept within this many standard errors of its projection fit
FALSE_ALARM = 1e-3      # chance that a pure-noise pole anywhere in the band passes the Whittle significance test


def leakage_corrected(lam: np.ndarray, duration: float) -> np.ndarray:
    """Poles ``lam`` [rad/s] fitted to the periodogram of a ``duration`` [s] record, less the decay rate its leakage
    adds: ``sigma - 1 / T``, at most half of ``sigma`` (where ``sigma T < 2`` the mode is at the record's resolution
    and the first order below no longer holds).

    The expected periodogram is the spectrum seen through the Fejer kernel: its correlation is the process's times
    ``1 - |tau| / T``, which is ``e^{-|tau| / T}`` to first order in ``tau / T``. A mode's expected periodogram is
    therefore, near its peak, that of a mode decaying at ``sigma + 1 / T`` (to ``O(1 / (sigma T)^2)``), which the
    Whittle likelihood of the raw periodogram fits. The debiased Whittle likelihood (Sykulski et al., Biometrika
    106, 2019) fits the kernel itself; to first order the two agree. On seven 240 s steel-frame-like records, the
    1.6 Hz mode at 0.15 % (sigma T = 3.6) came out with a median of +29 %, and +1 % after this correction. The
    correction is 0.5 % of the S15 record's 3.5e-5 (60 s, sigma T = 200) and 0.1 % of a 2 % mode at 1 Hz in
    1200 s."""
    lam = np.asarray(lam, dtype=complex)
    sig = -lam.real
    return np.where(np.isfinite(lam), -np.maximum(sig - 1.0 / duration, 0.5 * sig) + 1j * lam.imag, lam)



def shares_peak(lam: np.ndarray) -> np.ndarray:
    """True for poles with another within two decay rates of the broader, ``|lam_a - lam_b| < 2 max(sigma)``:
    one resonance described by two poles (the split of :func:`fsikit.oma.polymax.split_poles`)."""
    d = np.abs(lam[:, None] - lam[None, :]) < 2 * np.maximum(-lam.real[:, None], -lam.real[None, :])
    return (d & ~np.eye(lam.size, dtype=bool)).any(axis=1)


def significant(lam: np.ndarray, lr: np.ndarray, band: tuple[float, float], duration: float):
    """``(keep, lr / quantile)``: keep is True for the poles ``lam`` [rad/s] whose likelihood-ratio statistic
    ``lr`` (:func:`fsikit.oma.whittle.significance`) exceeds the chi-square quantile of their 3 (real residue)
    or 4 parameters at the false-alarm probability :data:`FALSE_ALARM` shared by the band's resolution cells: a
    pole of half-power bandwidth ``sigma / pi`` [Hz] could sit in any of ``(band width) / (sigma / pi)`` places
    (look-elsewhere correction);
    ``duration`` [s] of the record."""
    lam = np.asarray(lam, dtype=complex)
    sig = np.maximum(np.abs(lam.real), 1e-300)
    cells = np.maximum(1.0, (band[1] - band[0]) * np.pi / sig)
    dof = np.where(whittle.real_residues(lam, duration), 3, 4)
    margin = np.asarray(lr) / chdtri(dof, FALSE_ALARM / cells)
    return margin > 1.0, margin


def modal_filter(V: np.ndarray, noise: np.ndarray, r: int, others) -> tuple[np.ndarray, list]:
    """Channel weights of mode ``r`` that null the modes ``others`` (nearest first) at least noise cost.

    ``w`` minimises the noise power ``w^T N w`` (``N = diag(noise)``) subject to ``w . V[r] = 1`` and
    ``w . V[s] = 0`` for the nulled ``s`` (generalised least squares: ``w = N^-1 V_M^T (V_M N^-1 V_M^T)^-1 e_r``).
    A mode is nulled while there are channels left and the noise power stays within 4x that of the matched
    filter ``N^-1 V[r]`` (nearly collinear shapes are left to the spectral model). Returns ``(w, nulled)``.
    """
    ni = 1.0 / noise
    matched = float(V[r] @ (ni * V[r]))
    w = ni * V[r] / matched
    nulled: list[int] = []
    for s in others:
        M = [r] + nulled + [s]
        if len(M) > V.shape[1]:
            break
        VM = V[M]
        try:
            c = np.linalg.solve((VM * ni) @ VM.T, np.eye(len(M))[:, 0])
        except np.linalg.LinAlgError:
            continue
        wt = ni * (VM.T @ c)
        if np.all(np.isfinite(wt)) and float(wt @ (noise * wt)) * matched <= 4.0:
            w, nulled = wt, nulled + [s]
    return w, nulled


def _projection_weights(lam, sp, floor, halfwidth, known=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per mode, real channel weights (unit norm, ``(n, channels)``), the neighbours they null ``(n, n)`` and the
    real shapes they are built from ``(n, channels)``.

    The shapes are the Eq. (I.51) residues, real-ised, in raw units; each channel's noise is its floor
    (:func:`fsikit.oma.whittle.fft_lines`). Mode ``r``'s weights are a modal filter (:func:`modal_filter`)
    for the modes within ``halfwidth`` of its half-power bandwidths, plus 3 of theirs (its Whittle window):
    its projection then holds the mode alone over white-ish noise, its Fisher error needs no neighbour
    parameters, and the neighbours it could not null stay in the fit with their poles free.
    """
    A = shapes.lsfd_residues(sp.f, sp.half, lam - sp.beta)[0]
    V = np.array([shapes.real_shape(v) for v in shapes.shapes_from_residues(A)]).reshape(lam.size, -1)
    for r, v in (known or {}).items():     # shapes the detector knows better (a close pair's SSI clusters)
        V[r] = shapes.real_shape(v)
    sig = np.abs(lam.real)                  # half-power bandwidth 2 sigma [rad/s]
    W, hold = np.zeros_like(V), np.zeros((lam.size, lam.size), dtype=bool)
    for r in range(lam.size):
        d = np.abs(lam.imag - lam.imag[r])
        near = [int(s) for s in np.argsort(d) if s != r and d[s] <= 2 * halfwidth * sig[r] + 6 * sig[s]]
        W[r], nulled = modal_filter(V, floor, r, near)
        hold[r, nulled] = True
    return W / np.linalg.norm(W, axis=1, keepdims=True), hold, V


def record_lines(y, fs, lam, halfwidth, band, workers, floor=False):
    """The record's DFT lines inside the fitted windows of the poles ``lam``: ``(f, Y[, floor])``."""
    n = y.shape[1]
    fgrid = np.arange(n // 2 + 1) * fs / n
    keep = np.unique(np.concatenate([np.arange(n // 2 + 1)[whittle.window_lines(fgrid, lr, halfwidth, band, lam)]
                                     for lr in lam]))
    res = whittle.fft_lines(y, fs, keep, workers, floor=floor)
    return (fgrid[keep],) + (res if floor else (res,))


def _fit_projections(fk, Y, lam, W, fs, halfwidth, band, hold=None, kind=None):
    """Whittle fits of every mode ``r`` on the periodogram of the projection ``W[r] @ y``: ``(lam, s, w, ok)``."""
    out = whittle.whittle_poles(fk, np.abs(W @ Y) ** 2, lam, fs, halfwidth, band, own_rows=True, hold=hold,
                                kind=kind)
    return tuple(np.diagonal(o).copy() for o in out)


@dataclass
class WhittleFit:
    """The Whittle fit of a record: poles, Fisher errors, which modes it gave, and how."""

    lam: np.ndarray
    s_std: np.ndarray
    w_std: np.ndarray
    ok: np.ndarray
    W: np.ndarray                 # each mode's projection weights (channels)
    hold: np.ndarray              # the neighbours each projection nulls
    kind: int | None              # the response the projections' residue phases are tied to (None: free)
    why: str
    psi: np.ndarray               # shapes (n, channels) of the matrix fit (the projections' shapes if none)
    matrix: np.ndarray            # the modes whose values come from the periodogram matrix (joint.refine)
    matrix_kind: int | None = None
    tried: bool = False           # the periodogram-matrix fit was run
    pair: np.ndarray | None = None   # the close pairs' modes whose values come from their joint fit (pairfit)
    pair_notes: tuple = ()        # why a close pair's joint fit did not hold
    starts: dict | None = None    # the matrix fit's clusters' linear parameters: its blocks' starts (joint.refine)


def cluster_shapes(w: Work) -> dict[int, np.ndarray]:
    """The shapes of the detector's poles that came from the SSI clusters (every channel a reference), by index:
    a close pair's shapes, which the half spectra of a few references do not separate."""
    c = w.y.shape[0]
    return {i: p.participation for i, p in enumerate(w.sel)
            if p.status in closemodes.FROM_CLUSTERS and np.size(p.participation) == c}


def whittle_fit(w: Work, lam0: np.ndarray) -> WhittleFit:
    """The Whittle fit of every mode on its projection of the channels (residue phases free), then

    * with 2 .. :data:`fsikit.oma.joint.MAX_CHANNELS` channels: on the periodogram matrix of all channels
      (:func:`fsikit.oma.joint.refine`, started from the projections' poles and shapes; the response, of
      ``response="auto"``, the likeliest of displacement, velocity and acceleration); a mode whose matrix fit
      fails (not converged, or content the model lacks) keeps its projection value;
    * else on the projections with the residue phases tied where the likelihood allows (:func:`_response`)."""
    hw, band = w.opts.halfwidth, w.st.band
    fk, Y, floor = record_lines(w.y, w.fs, lam0, hw, band, w.opts.workers, floor=True)
    W, hold, V = _projection_weights(lam0, w.sp, floor, hw, cluster_shapes(w))
    lam, s_std, w_std, ok = _fit_projections(fk, Y, lam0, W, w.fs, hw, band, hold)
    start = np.where(ok, lam, lam0)
    opt = w.opts.response
    kinds = [0, 1, 2] if opt == "auto" else [] if opt == "free" else [RESPONSES[opt]]
    nomatrix = np.zeros(lam.size, dtype=bool)
    if not (w.opts.matrix and kinds and 2 <= w.y.shape[0] <= joint.MAX_CHANNELS):
        fits, kind, why = _response(w, fk, np.abs(W @ Y) ** 2, start, hold)
        lam, s_std, w_std, okk = fits[kind]
        back = ~okk & fits[None][3]          # a mode whose tied fit failed keeps its free one
        lam, s_std, w_std = (np.where(back, b, a) for a, b in zip((lam, s_std, w_std), fits[None][:3]))
        return WhittleFit(lam, s_std, w_std, okk | back, W, hold, kind, why, V, nomatrix)
    starts: dict = {}
    lj, sj, wj, matrix, psi, kind = joint.refine(w.y, w.fs, start, V, kinds, hw, band, w.opts.workers, starts)
    pair, lp, sp_, wp, notes = _pair_fits(w, lam0, np.where(matrix, lj, start), psi, kind)
    with np.errstate(invalid="ignore"):     # two consistent estimates of one pole differ by less than the larger
        far = (np.abs(lj.real - lam.real) > AGREE * np.fmax(s_std, sj)) | (np.abs(lj.imag - lam.imag)
                                                                          > AGREE * np.fmax(w_std, wj))
    matrix &= ~(ok & far)                   # error: else the matrix model is not the record's (noise-free, ...)
    name = {v: k for k, v in RESPONSES.items()}[kind]
    lam, s_std, w_std = (np.where(matrix, a, b) for a, b in zip((lj, sj, wj), (lam, s_std, w_std)))
    how = "given" if opt != "auto" else "the likeliest of the three"
    lam, s_std, w_std = (np.where(pair, a, b) for a, b in zip((lp, sp_, wp), (lam, s_std, w_std)))
    if not matrix.any():
        return WhittleFit(lam, s_std, w_std, ok | pair, W, hold, None, f"free (the periodogram-matrix fit as {name}, "
                          f"{how}, did not hold: each mode's projection with free residue phases)", V, nomatrix,
                          tried=True, pair=pair, pair_notes=notes)
    why = (f"{name} ({how}; {int(matrix.sum())} of {lam.size} modes from the periodogram matrix of all channels"
           + ("" if matrix.all() else ", the others from their projection with free residue phases") + ")")
    return WhittleFit(lam, s_std, w_std, ok | matrix | pair, W, hold, None, why, psi, matrix, kind, tried=True,
                      pair=pair, pair_notes=notes, starts=starts)


def _pair_fits(w: Work, lam0: np.ndarray, lam: np.ndarray, psi: np.ndarray, kind: int):
    """The joint fit (:func:`fsikit.oma.pairfit.fit_pair`) of every close pair the SSI clusters split
    (:data:`fsikit.oma.closemodes.SPLIT`), from the clusters' poles ``lam0`` and shapes, the other modes (poles
    ``lam``, shapes ``psi``) as tails: ``(held (n,), lam, s_std, w_std, notes)``, a note for every pair whose fit
    did not hold (its modes keep the clusters' poles)."""
    n = lam0.size
    held, s_std, w_std, out = np.zeros(n, dtype=bool), np.full(n, np.nan), np.full(n, np.nan), lam0.copy()
    notes: list[str] = []
    split = np.array([p.status == closemodes.SPLIT for p in w.sel], dtype=bool)
    known = cluster_shapes(w)
    for g in pairfit.pair_groups(lam0, split):
        rest = np.setdiff1d(np.arange(n), g)
        sh = np.real(np.array([shapes.real_shape(known[i]) if i in known else psi[i] for i in g]))
        res = pairfit.fit_pair(w.y, w.fs, lam0[g], sh, kind, w.st.band, lam[rest], np.real(psi[rest]),
                               w.opts.workers)
        if res.held:
            out[g], s_std[g], w_std[g], held[g] = res.lam, res.s_std, res.w_std, True
        else:
            names = " and ".join(f"{abs(lam0[i]) / (2 * np.pi):.6g} Hz" for i in g)
            notes.append(f"close pair {names}: the joint fit of both poles and shapes did not hold ({res.why}); "
                         f"the covariance-SSI clusters' poles are kept")
    return held, out, s_std, w_std, notes


def _response(w: Work, fk, P, start, hold):
    """Residue phases free or tied to the poles (:func:`fsikit.oma.whittle.tied_phase`) for a displacement,
    velocity or acceleration response: ``(fits, kind, why)``, ``fits[k] = (lam, s_std, w_std, ok)`` of one joint
    pass from ``start`` on the same windows for each candidate ``k`` (None: free).

    Used where the periodogram matrix is not (one channel, more than :data:`fsikit.oma.joint.MAX_CHANNELS`, or
    ``matrix=False``). ``response="auto"``: the tie of the three that the likelihood prefers is kept unless its
    likelihood ratio against the free phases, summed over the windows, exceeds the chi-square quantile (one
    degree of freedom per residue phase a tie fixes, the target's and its neighbours') at :data:`TIE_LEVEL`
    (modes of a classical structure under uncorrelated or nulled loads follow the tie; mixed units or a mode's
    projection still holding a correlated neighbour do not). A tied phase costs no parameter:
    on the 60 %-noise frame the 4.5 % mode's frequency scatter went from 0.20 % to 0.14 %."""
    hw, band, opt = w.opts.halfwidth, w.st.band, w.opts.response
    table: dict[str, list[int | None]] = {"auto": [None, 0, 1, 2], "free": [None]}
    cands = table.get(opt, [RESPONSES.get(opt)])
    fits: dict[int | None, tuple] = {}
    nll: dict[int | None, np.ndarray] = {}
    lines: dict[int | None, np.ndarray] = {}
    dof: np.ndarray | None = None
    for k in cands:
        d: dict = {}
        out = whittle.whittle_poles(fk, P, start, w.fs, hw, band, own_rows=True, hold=hold, kind=k, passes=1,
                                    joint=True, diag=d)
        fits[k] = tuple(np.diagonal(o).copy() for o in out)
        nll[k], lines[k] = np.diagonal(d["nll"]).copy(), d["lines"]
        dof = d["phases"] if k is None else dof
    names = {v: n for n, v in RESPONSES.items()}
    if opt != "auto":
        return fits, cands[0], f"{opt} (given; each mode's projection of the channels)"
    both = {k: fits[k][3] & fits[None][3] & np.all(lines[k] == lines[None], axis=1) for k in (0, 1, 2)}
    lr = {k: 2.0 * float(np.sum(nll[k][both[k]] - nll[None][both[k]])) for k in (0, 1, 2)}
    k = min(lr, key=lambda j: (-int(both[j].sum()), lr[j]))
    assert dof is not None                 # the free fit (k = None) is always among the candidates of "auto"
    m = int(dof[both[k]].sum())
    if m == 0 or lr[k] > chdtri(m, TIE_LEVEL):
        return fits, None, (f"free (the likeliest tie, {names[k]}, rejected: likelihood ratio {lr[k]:.3g}, "
                            f"{m} phases)" if m else "free (no mode fitted)")
    return fits, k, (f"{names[k]} (residue phases tied to the poles; likelihood ratio against free phases "
                     f"{lr[k]:.3g} for {m} phases, {names[min((j for j in lr if j != k), key=lambda j: lr[j])]} "
                     f"{min(v for j, v in lr.items() if j != k):.3g})")


def fit_significance(w: Work, ft: WhittleFit, lam: np.ndarray, test: np.ndarray | None = None) -> np.ndarray:
    """Every pole's likelihood-ratio statistic (:func:`fsikit.oma.whittle.significance`) on its projection of the
    channels in the Whittle fit ``ft``, the poles at ``lam`` [rad/s] (``test``: only these poles, the others
    ``inf``)."""
    hw, band = w.opts.halfwidth, w.st.band
    fk, Y = record_lines(w.y, w.fs, lam, hw, band, w.opts.workers)
    return whittle.significance(fk, np.abs(ft.W @ Y) ** 2, lam, w.fs, hw, band, ft.hold, kind=ft.kind, test=test)


def screened(w: Work, lam: np.ndarray, cluster_only: bool = True) -> np.ndarray:
    """The poles whose significance decides whether they stay (:func:`fsikit.oma.identify` drops a pole the
    likelihood does not need only among these): those sharing a peak with another detector pole
    (:func:`shares_peak`), near the Nyquist frequency at ``lam`` [rad/s] (the cluster-only ones at the detector's
    pole) and the cluster-only ones (:data:`fsikit.oma.closemodes.ADDED`; ``cluster_only=False``: not these, which
    are tested at their cluster's pole)."""
    lam_d = detector_poles(w)
    added = np.array([p.status in closemodes.DOUBTFUL for p in w.sel], dtype=bool)
    out = shares_peak(lam_d) | whittle.near_nyquist(np.where(added, lam_d, lam), w.fs) | added
    return out if cluster_only else out & ~added


def estimate_whittle(w: Work, progress, blocks: bool = True) -> Estimate:
    """``whittle``: each mode's projection of all channels, exact modal spectrum, Whittle ML (record and blocks).
    ``blocks=False``: the whole record only (no block poles; :func:`add_blocks` adds them to this estimate)."""
    lam0 = detector_poles(w)
    if not lam0.size:
        empty = np.zeros(0)
        blk = np.zeros((len(record_blocks(w)), 0), dtype=complex)
        return Estimate(lam0, empty, empty, np.zeros(0, dtype=bool), blk)
    ft = whittle_fit(w, lam0)
    start = np.where(ft.ok, ft.lam, lam0)
    lr = fit_significance(w, ft, start, screened(w, start, cluster_only=False))   # the others stay whatever it is
    est = Estimate(ft.lam, ft.s_std, ft.w_std, ft.ok, np.zeros((0, lam0.size), dtype=complex), lr, ft.why,
                   ft.matrix if ft.tried else None, fit=(ft, start), pair=ft.pair, pair_notes=ft.pair_notes)
    return add_blocks(w, est, progress) if blocks else est


def add_blocks(w: Work, est: Estimate, progress) -> Estimate:
    """The block poles of a whole-record estimate of :func:`estimate_whittle` (``blocks=False``): each block through
    the same estimator, from the record's poles, shapes and (matrix fit) backgrounds (the screening of poles needs no
    blocks: a pole dropped then costs no block fits)."""
    if est.fit is None:
        return est
    ft, start = est.fit
    hw, band, n = w.opts.halfwidth, w.st.band, start.size
    blk = []
    for yb in progress(record_blocks(w)):      # each block through the same estimator
        lb, okb = np.full(n, np.nan + 0j), np.zeros(n, dtype=bool)
        if not ft.matrix.all():
            fb, Yb = record_lines(yb, w.fs, start, hw, band, w.opts.workers)
            lb, _, _, okb = _fit_projections(fb, Yb, start, ft.W, w.fs, hw, band, ft.hold, ft.kind)
        if ft.matrix.any():
            lj, _, _, okj = joint.refine(yb, w.fs, start, ft.psi, ft.matrix_kind, hw, band, w.opts.workers,
                                         dict(ft.starts or {}))[:4]
            lb, okb = np.where(ft.matrix, lj, lb), np.where(ft.matrix, okj, okb)
        blk.append(np.where(okb, lb, np.nan))
    return replace(est, blocks=np.array(blk, dtype=complex).reshape(len(blk), n), fit=None)
