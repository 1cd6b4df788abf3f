"""Output-only identification of a record: detection (PolyMAX or SSI) -> final estimator -> shapes (§I.4.2).

:func:`identify` chains

1. the settings (:mod:`fsikit.oma.auto`: given, or chosen from a coarse ladder of passes, whose passes also
   report the modes whose decay suits their lags better),
2. the correlogram half spectra (:mod:`fsikit.oma.spectra`, Eqs. (I.46)-(I.48)),
3. a *detector* that finds the physical poles: PolyMAX (:mod:`fsikit.oma.polymax`, stabilisation,
   automatic selection, exponential-window correction) or covariance-driven SSI
   (:mod:`fsikit.oma.ssi`, same stabilisation and selection),
4. one of the *estimators* of :data:`ESTIMATORS` for the final frequency and damping:

   * ``whittle`` (default): Whittle maximum likelihood of the exact modal (pole-residue) spectrum on
     the raw periodogram of every mode's projection of all channels (:mod:`fsikit.oma.whittle`),
     with its Fisher standard error;
   * ``halfspectrum``: nonlinear least squares on the whole half-spectrum matrix
     (:mod:`fsikit.oma.halfspectrum`);
   * ``polymax`` / ``ssi``: the detector's own poles,

5. the mode shapes from the residues of Eq. (I.51) (:mod:`fsikit.oma.shapes`), and
6. the per-point estimates of Table I.4 (:func:`per_point`): each channel on its own.

Every estimate also runs on ``blocks`` independent blocks of the record (its poles matched to the
whole-record ones, :func:`match_poles`); their scatter / sqrt(K) is ``damping_std_blocks`` and the
``damping_std`` of the estimators without a Fisher information. A mode whose final fit fails keeps
the detector's value and says so (``Mode.estimator``, ``Mode.note``).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from fsikit.oma import auto, closemodes, harmonics, polymax, shapes, spectra, ssi, whittle
from fsikit.oma.detect import detector_poles, match_poles, model_orders, record_blocks, resolve_settings  # noqa: F401 (re-exported)
from fsikit.oma.estimators import ESTIMATE, uncertainty_law
from fsikit.oma.halfspectrum import refine_poles
from fsikit.oma.options import ESTIMATORS, RESPONSES, Estimate, Options, Response, Work, check_options  # noqa: F401
from fsikit.oma.whittle_estimator import (
    AGREE,
    add_blocks,
    estimate_whittle,
    fit_significance,
    leakage_corrected,
    record_lines,
    screened,
    shares_peak,
    significant,
)

__all__ = ["Options", "Response", "Mode", "PointEstimate", "Identification", "ESTIMATORS", "RESPONSES", "identify",
           "check_options", "match_poles", "refine_poles", "per_point", "significant", "STAGES"]

STAGES = ("settings and detection", "estimation", "shapes", "per-point estimates")


def _mpc(v: np.ndarray) -> float:
    """Modal phase collinearity (Pappa et al.): 1 for a real (normal) mode."""
    return float(ssi.mpc(np.ravel(v))[0])


@dataclass(frozen=True, kw_only=True)
class Mode:
    """An identified mode (frequency [Hz], damping ratio, Q = 1/(2 zeta), shape at the points).

    A standard error that the record cannot give (too few blocks or degrees of freedom) is NaN and ``std_note``
    says why; ``damping_halfspectrum`` is NaN unless the ``halfspectrum`` estimator ran."""

    f_hz: float
    damping: float
    q: float
    shape: np.ndarray             # real-ised, largest component +1
    shape_complex: np.ndarray
    lam: complex                  # final pole [rad/s]
    lam_windowed: complex         # as on the windowed half spectra
    f_std_hz: float
    damping_std: float
    detector: str                 # "polymax" or "ssi": the detector that found the mode
    f_detector_hz: float          # the detector's values
    damping_detector: float
    damping_halfspectrum: float   # the half-spectrum fit's damping (NaN: not run)
    damping_std_blocks: float
    orders: int                   # orders in the stable cluster
    mpc: float                    # modal phase collinearity of the shape (1 = real mode)
    estimator: str = "whittle"    # which estimator produced f_hz / damping
    note: str = ""                # why another one was not used
    std_note: str = ""            # how the standard errors were obtained, or why there are none

    @property
    def damping_polymax(self) -> float:
        """The PolyMAX detector's damping (NaN when the detector was SSI)."""
        return self.damping_detector if self.detector == "polymax" else float("nan")

    @property
    def f_polymax_hz(self) -> float:
        """The PolyMAX detector's frequency [Hz] (NaN when the detector was SSI)."""
        return self.f_detector_hz if self.detector == "polymax" else float("nan")


@dataclass(frozen=True)
class PointEstimate:
    point: int                    # 1-based point number
    mode: int                     # 0-based index into Identification.modes
    f_hz: float
    damping: float
    q: float
    damping_std: float = float("nan")
    damping_detector: float = float("nan")   # the channel's own detector pole (PolyMAX or SSI)
    detector: str = "polymax"

    @property
    def damping_polymax(self) -> float:
        """The channel's own PolyMAX damping (NaN when the detector was SSI)."""
        return self.damping_detector if self.detector == "polymax" else float("nan")


@dataclass(frozen=True)
class Identification:
    modes: list[Mode]
    points: list[PointEstimate]
    spectra: spectra.OutputSpectra
    stab: polymax.Stabilisation
    fit: np.ndarray               # (nf, l, m) synthesised half spectra of the modal model
    blocks: int
    block_dampings: np.ndarray = field(repr=False)   # (blocks, modes)
    settings: auto.Settings | None = None
    detector: str = "polymax"
    warnings: tuple[str, ...] = ()   # what the user must know: short record, dropped poles, unresolved pairs



# ------------------------------------------------------------------------------------------ modes

def _block_std(blk: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Standard errors of f [Hz] and zeta from the block poles (NaN where fewer than 2 blocks found the mode)."""
    n = blk.shape[1] if blk.ndim == 2 else 0
    fs_, zs_ = np.full(n, np.nan), np.full(n, np.nan)
    for i in range(n):
        ok = np.isfinite(blk[:, i])
        if ok.sum() >= 2:
            fb, zb = polymax.pole_to_modal(blk[ok, i])
            fs_[i], zs_[i] = np.std(fb, ddof=1) / np.sqrt(ok.sum()), np.std(zb, ddof=1) / np.sqrt(ok.sum())
    return fs_, zs_


MIN_DOF = 3        # a block std from fewer degrees of freedom is no std (the t-distribution has no variance)


def _stds(est: Estimate, i: int, lam: complex, fb_std: float, zb_std: float, name: str, duration: float):
    """``(damping_std, f_std_hz, std_note)`` of mode ``i``: the estimator's Fisher error, else the block scatter
    widened to the std of a t-distributed error with its degrees of freedom; when the blocks give fewer than
    :data:`MIN_DOF` degrees of freedom, the uncertainty law of the record's ``duration`` [s] and the mode's own
    f and damping (:func:`fsikit.oma.estimators.uncertainty_law`), with the reason; NaN only without a damping."""
    fisher = bool(np.isfinite(est.s_std[i]) and est.ok[i])
    nu = int(np.isfinite(est.blocks[:, i]).sum()) - 1 if est.blocks.ndim == 2 else 0
    if fisher:
        note = "Fisher information of the Whittle likelihood" if name == "whittle" else (
            "Whittle bound x the estimator's efficiency" + (" (no blocks)" if est.blocks.shape[0] < 2 else ""))
        return float(est.s_std[i] / abs(lam)), float(est.w_std[i] / (2 * np.pi)), note
    if nu >= MIN_DOF and np.isfinite(zb_std):
        t = np.sqrt(nu / (nu - 2))                          # std of the t-distributed error (nu dof)
        return float(zb_std * t), float(fb_std * t), f"block std only ({nu} dof, widened x {t:.2f})"
    why = ("record too short for the blocks" if est.blocks.shape[0] < 2 else
           f"the blocks give {max(nu, 0)} degree(s) of freedom, fewer than {MIN_DOF}")
    fc, zc = polymax.pole_to_modal(lam)
    if not (np.isfinite(zc) and zc > 0):
        return float("nan"), float("nan"), f"no std: {why}"
    f_std, z_std = uncertainty_law(float(fc), float(zc), duration)
    return z_std, f_std, (f"uncertainty law of a {duration:.4g} s record (Au 2014; no Fisher error of the estimator "
                          f"and {why}): a lower bound where the noise is not small")


def _modes(w: Work, est: Estimate, hs_damping: np.ndarray):
    lam_det = detector_poles(w)
    split = np.array([p.status == closemodes.SPLIT for p in w.sel], dtype=bool)
    joint_pair = split & (est.pair if est.pair is not None else False)     # the pair's joint fit held (pairfit)
    split &= ~joint_pair
    own = est.ok & ~split & (w.opts.estimator == "whittle")     # fitted to the whole record's periodogram
    lam = np.where(own, leakage_corrected(est.lam, w.y.shape[1] / w.fs), np.where(est.ok & ~split, est.lam, lam_det))
    V = (shapes.shapes_from_residues(shapes.lsfd_residues(w.sp.f, w.sp.half, lam - w.sp.beta)[0]) if lam.size
         else np.zeros((0, w.y.shape[0])))
    for i, p in enumerate(w.sel):     # a close pair's shapes: the SSI cluster's (every channel a reference)
        if p.status in closemodes.FROM_CLUSTERS and np.size(p.participation) == V.shape[1]:
            V[i] = shapes.normalise_shape(p.participation)
    fb_std, zb_std = _block_std(est.blocks)
    modes = []
    for i, p in enumerate(w.sel):
        fc, zc = polymax.pole_to_modal(lam[i])
        name, note = w.opts.estimator, ""
        if joint_pair[i]:
            note = ("close pair: the joint fit of both poles, shapes and their load correlation on all channels' "
                    "periodogram matrix")
        elif split[i]:
            name = "ssi"
            note = ("close pair: the covariance-SSI clusters' pole (every channel a reference; a mode's projection "
                    "fit is pulled by its neighbour in the same peak), std from its Whittle fit")
        elif not est.ok[i]:
            name = w.detector
            note = f"{w.opts.estimator} fit did not converge to a pole near the {w.detector} one: {w.detector} value"
        elif est.matrix is not None:
            note = ("all channels' periodogram matrix" if est.matrix[i] else
                    "its projection of the channels (the periodogram-matrix fit did not hold)")
        z_std, f_std, std_note = _stds(est, i, lam[i], fb_std[i], zb_std[i], name, w.y.shape[1] / w.fs)
        modes.append(Mode(f_hz=float(fc), damping=float(zc), q=float(1 / (2 * zc)) if zc > 0 else float("inf"),
                          shape=shapes.real_shape(V[i]), shape_complex=V[i], lam=complex(lam[i]),
                          lam_windowed=complex(lam[i] - w.sp.beta), f_std_hz=f_std, damping_std=z_std,
                          std_note=std_note,
                          detector=w.detector, damping_detector=p.damping, f_detector_hz=p.f_hz,
                          damping_halfspectrum=float(hs_damping[i]),
                          damping_std_blocks=float(zb_std[i]), orders=p.order, mpc=_mpc(V[i]), estimator=name,
                          note=note))
    return modes, lam



# -------------------------------------------------------------------------------------- per point

def _point_poles_detector(w: Work):
    """Each channel's own detector poles (PolyMAX on its auto half spectrum, or single-channel SSI)."""
    nmax = w.st.max_order
    orders = model_orders(w.opts, nmax)
    if w.detector == "ssi":
        assert w.st.block_rows is not None                 # set whenever the detector is SSI
        rows = max(w.st.block_rows, nmax + 2)
        Ra = spectra.correlations(w.y, 2 * rows, [0], unbiased=w.opts.unbiased, auto=True, check=False)[1]
        out = []
        for ch in range(w.y.shape[0]):
            stab = ssi.ssi_stabilisation(Ra[:, ch:ch + 1, :], w.fs, orders, rows, w.st.band, w.opts.criteria)
            out.append(polymax.select_physical(stab, statuses=w.opts.statuses))
        return out
    if w.opts.max_order != "auto":
        return _point_selections(w, list(range(w.y.shape[0])), orders)
    return _point_poles_grown(w, nmax)


def _point_selections(w: Work, channels, orders, kept: dict | None = None, blocks=None,
                      stabs: dict | None = None) -> list:
    """PolyMAX selections of the auto half spectra of ``channels`` at model orders ``orders``; ``kept``: each
    channel's poles of the orders computed before (extended here; ``blocks``: every channel's generators,
    :func:`fsikit.oma.polymax.auto_blocks`, else those of ``orders``), ``stabs`` its stabilisation at fewer orders
    (replaced here: only the new orders are labelled)."""
    kept = {} if kept is None else kept
    stabs = {} if stabs is None else stabs
    new = [n for n in orders if n not in kept.get(channels[0], {})] if channels else []
    if new:
        assert w.sp.auto is not None                       # the per-point table asks for auto spectra
        P_pts = polymax.lscf_poles_auto(w.sp.f, w.sp.auto[:, :, 0], new, band=w.st.band, beta=w.sp.beta,
                                        blocks=blocks, columns=list(channels))
        for ch, P in zip(channels, P_pts):
            kept.setdefault(ch, {}).update(P)
    for ch in channels:
        stabs[ch] = polymax.stabilisation({n: kept[ch][n] for n in orders}, w.st.band, w.opts.criteria, stabs.get(ch))
    return [polymax.select_physical(stabs[ch], statuses=w.opts.statuses) for ch in channels]


def _point_poles_grown(w: Work, nmax: int) -> list:
    """Automatic orders, channel by channel: a channel's maximum order grows through :data:`auto.ORDER_STEPS` (up
    to the record's ``nmax``) until two consecutive maxima give the same poles at the modes of the whole record
    (the same modes matched, frequencies within the stabilisation tolerance) -- the rule of the record's own
    detector applied to what the per-point table reports. A single channel stabilises at far lower orders than
    the multi-reference fit (the companion matrices' eigenvalues cost the fourth power of the maximum order: orders
    1-128 on 10 channels were a third of a default run); each order's poles are computed once as the orders grow."""
    lam = np.array([p.lam_c for p in w.sel], dtype=complex)
    df = w.opts.criteria.df
    steps = [n for n in auto.ORDER_STEPS if n < nmax] + [nmax]
    out: list = [None] * w.y.shape[0]
    prev: dict[int, tuple] = {}
    todo = list(range(w.y.shape[0]))
    kept: dict = {}
    stabs: dict = {}
    assert w.sp.auto is not None                           # the per-point table asks for auto spectra
    gen = polymax.auto_blocks(w.sp.f, w.sp.auto[:, :, 0], [nmax], band=w.st.band)   # every step's orders read them
    for k, n in enumerate(steps):
        sels = _point_selections(w, todo, model_orders(w.opts, n), kept, gen, stabs)
        left = []
        for ch, sel in zip(todo, sels):
            fm = polymax.pole_to_modal(match_poles(np.array([q.lam_c for q in sel], dtype=complex), lam, df))[0]
            p = prev.get(ch)
            same = (p is not None and np.array_equal(np.isfinite(fm), np.isfinite(p[1])) and np.isfinite(fm).any()
                    and bool(np.all(np.abs(fm - p[1])[np.isfinite(fm)] <= df * fm[np.isfinite(fm)])))
            if same or k == len(steps) - 1:
                out[ch] = p[0] if same and p is not None else sel
            else:
                prev[ch] = (sel, fm)
                left.append(ch)
        todo = left
        if not todo:
            break
    return out


#: the per-point table's Whittle fits bin their lines finer than the record's (fsikit.oma.fitting.BIN_FRACTION): a
#: channel that sees a mode weakly, or a close pair as one peak, has a flat likelihood that coarser bins move (median
#: 0.06 of the cells' std at 0.025 on a pair record, 0.017 at this value)
POINT_BIN_FRACTION = 0.01


def per_point(w: Work, lam: np.ndarray, progress=lambda x: x) -> list[PointEstimate]:
    """Table I.4: every channel's own estimate of every mode (its periodogram for ``whittle``, its own
    detector poles otherwise, refined on its auto half spectrum for ``halfspectrum``), beside its detector value."""
    if not lam.size:
        return []
    sel_pts = _point_poles_detector(w)
    df = w.opts.criteria.df
    if w.opts.estimator == "whittle":
        fk, Y = record_lines(w.y, w.fs, lam, w.opts.halfwidth, w.st.band, w.opts.workers)
        lp, sp_std, _, okp = whittle.whittle_poles(fk, np.abs(Y) ** 2, lam, w.fs, w.opts.halfwidth, w.st.band,
                                                   bin_fraction=POINT_BIN_FRACTION)
        lp = leakage_corrected(lp, w.y.shape[1] / w.fs)
    points = []
    for ch in progress(range(w.y.shape[0])):
        own = np.array([q.lam_c for q in sel_pts[ch]], dtype=complex)
        zpoly = polymax.pole_to_modal(match_poles(own, lam, df))[1]
        if w.opts.estimator == "whittle":
            lc, zstd = np.where(okp[ch], lp[ch], np.nan), sp_std[ch] / np.abs(lp[ch])
        else:
            lc = match_poles(own, lam, df)
            if w.opts.estimator == "halfspectrum" and np.isfinite(lc).any():
                assert w.sp.auto is not None                   # the per-point table asks for auto spectra
                ok = np.isfinite(lc)
                lc[ok] = refine_poles(w.sp.f, w.sp.auto[:, ch:ch + 1, :], lc[ok] - w.sp.beta, w.fs,
                                      w.opts.halfwidth) + w.sp.beta
            zstd = np.full(lam.size, np.nan)
        fp, zp = polymax.pole_to_modal(lc)
        for mi in range(lam.size):
            if np.isfinite(fp[mi]) and zp[mi] > 0:
                points.append(PointEstimate(ch + 1, mi, float(fp[mi]), float(zp[mi]), float(1 / (2 * zp[mi])),
                                            float(zstd[mi]), float(zpoly[mi]), w.detector))
    return points



def _cluster_lr(w: Work, est: Estimate, added: np.ndarray) -> np.ndarray:
    """The likelihood-ratio statistics with every cluster-only pole (``added``) held at its cluster's pole, the mode
    the clusters claim (the fitted pole is free to wander to a neighbour's peak or to a misfit of the background,
    :func:`fsikit.oma.closemodes.unconfirmed_clusters`); the other poles' as fitted."""
    assert est.lr is not None
    if not added.any() or est.fit is None:      # the detector's estimates test the detector's (cluster's) poles
        return est.lr
    ft, start = est.fit
    return np.where(added, fit_significance(w, ft, np.where(added, detector_poles(w), start), added), est.lr)


def _drop_insignificant(w: Work, est: Estimate, progress, dropped: list) -> tuple[Work, Estimate]:
    """A detector pole that the likelihood does not need is no mode when it shares a peak with another pole, or sits
    near Nyquist, where the half spectra the detector fits are shaped by the anti-alias cut or the folded band
    (an anti-alias filtered 60 %-noise frame put a 0.2 % pole at 0.98 x Nyquist) and only the likelihood, which
    models both, can vouch for a mode: drop the broadest such pole, refit, test again (on the whole record: the
    Whittle blocks are added once, to the final estimate). ``dropped`` receives a reason for every pole dropped.

    A detector pole no cluster confirms (:data:`fsikit.oma.closemodes.UNCONFIRMED`) is tested as a cluster-only pole
    is, and goes near Nyquist (SSI put a 4.5 % mode at 5.39 Hz, 0.9 x Nyquist, at 5.52 Hz, 1.3 %, on a 12 Hz record).
    A cluster-only pole (:data:`fsikit.oma.closemodes.ADDED`) is a claim beyond the detector's modes, which are the
    null hypothesis: it is tested at its cluster's pole (:func:`_cluster_lr`), it goes when its fit does not stay
    in its own peak (:func:`fsikit.oma.closemodes.unconfirmed_clusters`), and the cluster-only poles are screened
    before any detector pole, since a spurious pole in the model takes part of a real mode's peak or channels (a
    60 %-noise 5-channel frame with two such poles, 7 poles in 5 channels, found its 10.5 Hz mode insignificant)."""
    while est.lr is not None and w.sel:
        lam_d = detector_poles(w)
        lam_t = np.where(est.ok, est.lam, lam_d)
        added = np.array([p.status in closemodes.DOUBTFUL for p in w.sel], dtype=bool)
        alone = np.array([p.status == closemodes.UNCONFIRMED for p in w.sel], dtype=bool)
        lam_s = np.where(added, lam_d, lam_t)
        sig, margin = significant(lam_s, _cluster_lr(w, est, added), w.st.band, w.y.shape[1] / w.fs)
        nyq, pair = whittle.near_nyquist(lam_s, w.fs), shares_peak(lam_d)
        left = closemodes.unconfirmed_clusters(lam_t, lam_d, added)
        off = est.astray if est.astray is not None else np.zeros(lam_t.size, dtype=bool)
        keep = ((sig & ~off) | ~screened(w, lam_t)) & ~np.array([bool(x) for x in left], dtype=bool) & ~(alone & nyq)
        env = harmonics.harmonics(w.y, w.fs, lam_t, w.opts.workers)
        known = np.array([p.status == harmonics.HARMONIC for p in w.sel], dtype=bool)
        harm = np.array([c < harmonics.HARMONIC_CV2 and q < harmonics.HARMONIC_P for c, q in env], dtype=bool) & ~known
        keep = (keep & ~harm) | known
        if keep.all():
            break
        cand = ~keep & added if (~keep & added).any() else ~keep
        i = int(np.argmax(np.where(cand, -lam_s.real, -np.inf)))
        f, z = polymax.pole_to_modal(lam_s[i])
        if harm[i]:                  # kept in the model (its lines are the record's), not reported as a mode
            dropped.append(f"pole at {f:.6g} Hz (damping {z:.3g}) not reported: a harmonic of the loads (a sinusoid: "
                           f"its band's envelope is constant, var/mean^2 of |x|^2 = {env[i][0]:.2g} against about 1 "
                           f"for a mode, probability {env[i][1]:.1g} for a mode of its width; fsikit.oma.harmonics)")
            w = replace(w, sel=[replace(p, status=harmonics.HARMONIC) if j == i else p for j, p in enumerate(w.sel)])
            continue
        only = ("confirmed by no mode of the covariance-SSI clusters (none stable over the orders with a consistent "
                "shape there)" if alone[i] else "found by the SSI clusters only")
        why = ("near the Nyquist frequency" if nyq[i] else "sharing its peak with another pole" if pair[i] else only)
        dropped.append(f"pole at {f:.6g} Hz (damping {z:.3g}) dropped: " + (
            f"{only} and {left[i]}" if left[i] else
            f"{only}, near the Nyquist frequency, where the detector's model of the sampled record does not hold"
            if alone[i] and nyq[i] else
            "near the Nyquist frequency, where the detector's model of the sampled record does not hold, and the "
            f"likelihood of the record's spectrum puts that mode elsewhere (more than {AGREE:g} standard errors "
            "away); the default estimator (whittle) fits it" if off[i] and sig[i] else
            f"{why} and not significant above the noise floor (likelihood ratio {margin[i]:.2g} x the false-alarm "
            f"threshold)"))
        w = replace(w, sel=[p for j, p in enumerate(w.sel) if j != i])
        est = _estimate(w, progress)
    return w, add_blocks(w, est, progress)


def _harmonic_lags(st: auto.Settings, f_harm: list[float]) -> list[str]:
    """A warning when the pole whose decay set the automatic lags (``st.lags_pole_hz``) is a harmonic (``f_harm``
    [Hz]): the lags were chosen for a decay a harmonic does not have."""
    f0 = st.lags_pole_hz
    if f0 is None or not any(abs(f0 / fh - 1) < 5e-3 for fh in f_harm):
        return []
    return [f"the automatic lags ({st.lags}) were set by the pole at {f0:.4g} Hz, a harmonic of the loads, not a "
            "mode: give --lags for the modes"]


def _estimate(w: Work, progress) -> Estimate:
    """The estimator on the whole record; the Whittle blocks wait for the screening of the poles
    (:func:`_drop_insignificant` adds them once: each dropped pole cost a pass of block fits)."""
    if w.opts.estimator == "whittle":
        return estimate_whittle(w, progress, blocks=False)
    return ESTIMATE[w.opts.estimator](w, progress)


@spectra.shares_transforms
def identify(y: np.ndarray, fs: float, opts: Options | None = None, progress=lambda x: x) -> Identification:
    """Identify the modes of record ``y`` (channels, samples) sampled at ``fs`` [Hz].

    ``progress``: the documented callable ``iterable -> iterable`` (docs/DEVELOPING.md); it is handed the
    :data:`STAGES` of the run, and each estimator's blocks and the per-point channels as they are done."""
    opts = Options() if opts is None else opts
    y = spectra.check_record(y)
    if not opts.refine and opts.estimator != "ssi":
        opts = replace(opts, estimator="polymax")
    check_options(y.shape[0], y.shape[1], fs, opts)
    refs = np.asarray(opts.refs, dtype=int)
    notes: list[str] = []
    stages = iter(progress(STAGES))
    next(stages, None)
    q, rule = (auto.decimation(y, fs, None if opts.band is None else opts.band[1])
               if opts.decimate and opts.lags == "auto" and opts.block_rows is None else (1, ""))
    if q > 1:                    # every sample count below (lags, block rows) is one of the analysed record
        y, fs = spectra.decimate(y, q, opts.workers), fs / q
    st, sp, stab, sel = resolve_settings(y, fs, opts, refs, notes)
    if q > 1:
        st = replace(st, decimation=q, chosen={"decimation": rule, **st.chosen})
    w = Work(y, fs, opts, st, sp, stab, sel, "ssi" if opts.estimator == "ssi" else "polymax")
    next(stages, None)
    w, est = _drop_insignificant(w, _estimate(w, progress), progress, notes)
    notes += _harmonic_lags(st, [p.f_hz for p in w.sel if p.status == harmonics.HARMONIC])
    notes += list(est.pair_notes)
    sel = w.sel
    next(stages, None)
    hs = polymax.pole_to_modal(est.lam)[1] if opts.estimator == "halfspectrum" else np.full(len(sel), np.nan)
    modes, lam = _modes(w, est, hs)
    real = np.array([p.status != harmonics.HARMONIC for p in w.sel], dtype=bool)    # harmonics: model terms only
    modes, lam = [m for m, r in zip(modes, real) if r], lam[real]
    shp = np.array([m.shape for m in modes]).reshape(len(modes), y.shape[0])
    for r, text in closemodes.unresolved_pairs(y, fs, lam, opts.halfwidth, st.band, shp):
        notes.append(text)
        modes[r] = replace(modes[r], note=(modes[r].note + "; " if modes[r].note else "") + "may be two close modes "
                           "(see warnings)")
    Hfit = shapes.lsfd_residues(sp.f, sp.half, lam - sp.beta)[3] if sel else sp.half * 0
    next(stages, None)
    points = per_point(w, lam, progress) if opts.per_point else []
    for _ in stages:
        pass
    blk_z = polymax.pole_to_modal(est.blocks)[1][:, real] if sel else np.zeros((len(record_blocks(w)), 0))
    source = opts.response_source or ("the likeliest of displacement, velocity and acceleration (no unit declared)"
                                      if opts.response == "auto" else f"given ({opts.response})")
    st = replace(st, response=est.response, response_source=source)
    return Identification(modes, points, sp, stab, Hfit, len(record_blocks(w)), blk_z, st, w.detector,
                          tuple(notes))
