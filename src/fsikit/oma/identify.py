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
from scipy.stats import chi2

from fsikit.errors import InputError
from fsikit.oma import auto, joint, polymax, shapes, spectra, ssi, whittle
from fsikit.oma.halfspectrum import refine_poles

__all__ = ["Options", "Mode", "PointEstimate", "Identification", "ESTIMATORS", "identify", "check_options",
           "match_poles", "refine_poles", "per_point"]


@dataclass(frozen=True)
class Options:
    """Identification settings (units: Hz, lags as counts). ``"auto"`` / ``None`` where noted: chosen by rule."""

    band: tuple[float, float] | None = (12000.0, 18000.0)    # None: 0 .. fs/2
    lags: int | str = 102400                                  # or "auto"
    window: spectra.LagWindow | str = spectra.LagWindow("exp", 0.01)   # or "auto"
    max_order: int | str = 64                                 # or "auto"
    min_order: int = 1
    refs: tuple[int, ...] = (0,)
    refine: bool = True
    estimator: str = "whittle"     # "whittle", "halfspectrum", "polymax" or "ssi"
    blocks: int = 4
    per_point: bool = True
    unbiased: bool = True
    block_rows: int | None = None  # SSI block rows (None: automatic)
    halfwidth: float = 25.0        # fitted window of the refinements, in half-power bandwidths
    statuses: tuple[str, ...] = ("s",)       # stabilisation labels of the candidate poles (polymax.select_physical)
    workers: int | None = None     # FFT threads (scipy.fft)
    criteria: polymax.StabCriteria = polymax.StabCriteria()
    response: str = "auto"         # Whittle residue phases: "auto", "free", or tied for one of RESPONSES
    matrix: bool = True            # Whittle: refine on all channels' periodogram matrix (tied phases, <= 12 ch)


@dataclass(frozen=True, kw_only=True)
class Mode:
    """An identified mode (frequency [Hz], damping ratio, Q = 1/(2 zeta), shape at the points)."""

    f_hz: float
    damping: float
    q: float
    shape: np.ndarray             # real-ised, largest component +1
    shape_complex: np.ndarray
    lam: complex                  # final pole [rad/s]
    lam_windowed: complex         # as on the windowed half spectra
    f_std_hz: float
    damping_std: float
    damping_polymax: float        # the detector's values (PolyMAX or SSI)
    f_polymax_hz: float
    damping_halfspectrum: float
    damping_std_blocks: float
    orders: int                   # orders in the stable cluster
    mpc: float                    # modal phase collinearity of the shape (1 = real mode)
    estimator: str = "whittle"    # which estimator produced f_hz / damping
    note: str = ""                # why another one was not used


@dataclass(frozen=True)
class PointEstimate:
    point: int                    # 1-based point number
    mode: int                     # 0-based index into Identification.modes
    f_hz: float
    damping: float
    q: float
    damping_std: float = float("nan")
    damping_polymax: float = float("nan")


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


@dataclass(frozen=True)
class _Work:
    """What the estimators share: the record, settings, spectra and the detector's poles."""

    y: np.ndarray
    fs: float
    opts: Options
    st: auto.Settings
    sp: spectra.OutputSpectra
    stab: polymax.Stabilisation
    sel: list
    detector: str


@dataclass
class _Estimate:
    lam: np.ndarray                       # final corrected poles (n,)
    s_std: np.ndarray                     # Fisher std of the decay rate [1/s] (NaN: none)
    w_std: np.ndarray                     # Fisher std of the frequency [rad/s]
    ok: np.ndarray                        # the estimator's own value (else the detector's)
    blocks: np.ndarray                    # (K, n) corrected block poles (NaN: not found)
    lr: np.ndarray | None = None          # likelihood-ratio statistic of each pole (whittle.significance)
    response: str = ""                    # the Whittle residue phases: free or tied, and why (_response)
    matrix: np.ndarray | None = None      # the modes from all channels' periodogram matrix (joint.refine)


ESTIMATORS = ("whittle", "halfspectrum", "polymax", "ssi")
RESPONSES = {"displacement": 0, "velocity": 1, "acceleration": 2}
TIE_LEVEL = 0.01        # a tied residue phase is kept unless the likelihood rejects it at this level
AGREE = 5.0             # the matrix fit of a pole is kept within this many standard errors of its projection fit
FALSE_ALARM = 1e-3      # chance that a pure-noise pole anywhere in the band passes the Whittle significance test


def _mpc(v: np.ndarray) -> float:
    """Modal phase collinearity (Pappa et al.): 1 for a real (normal) mode."""
    return float(ssi.mpc(np.ravel(v))[0])


def match_poles(lam: np.ndarray, targets: np.ndarray, df: float) -> np.ndarray:
    """For each target pole [rad/s], the pole of ``lam`` nearest in frequency if it lies within the relative
    frequency tolerance ``df`` (the stabilisation's, 1 %) and is damped, else NaN; each pole is used once
    (targets taken from the strongest match)."""
    lam = np.atleast_1d(np.asarray(lam, dtype=complex))
    targets = np.atleast_1d(np.asarray(targets, dtype=complex))
    out = np.full(targets.size, np.nan, dtype=complex)
    if lam.size == 0 or targets.size == 0:
        return out
    ft, fl = polymax.pole_to_modal(targets)[0], polymax.pole_to_modal(lam)[0]
    d = np.abs(fl[None, :] - ft[:, None]) / ft[:, None]
    d[:, ~(lam.real < 0)] = np.inf
    used = np.zeros(lam.size, bool)
    for i in np.argsort(d.min(axis=1)):
        cand = np.where(used, np.inf, d[i])
        j = int(np.argmin(cand))
        if cand[j] <= df:
            out[i], used[j] = lam[j], True
    return out


# ----------------------------------------------------------------------------------------- checks

def check_options(channels: int, samples: int | None, fs: float | None, opts: Options) -> None:
    """Bad options, before any work (``samples``/``fs`` may be unknown: ``None``). Fields are parameter names."""
    if opts.estimator not in ESTIMATORS:
        raise InputError(f"unknown estimator {opts.estimator!r} ({', '.join(ESTIMATORS)})", field="estimator")
    for name in ("lags", "max_order"):
        v = getattr(opts, name)
        if isinstance(v, str) and v != "auto":
            raise InputError(f"expected an integer or 'auto', got {v!r}", field=name)
    if isinstance(opts.window, str) and opts.window != "auto":
        raise InputError(f"expected exp:P, hann, rect or 'auto', got {opts.window!r}", field="window")
    if opts.band is not None and not (0 <= opts.band[0] < opts.band[1]):
        raise InputError(f"band must be 0 <= f_lo < f_hi, got {opts.band[0]:g} {opts.band[1]:g}", field="band")
    if isinstance(opts.lags, int) and opts.lags < 16:
        raise InputError(f"need at least 16 lags, got {opts.lags}", field="lags")
    if isinstance(opts.max_order, int) and opts.max_order < 1:
        raise InputError(f"must be >= 1, got {opts.max_order}", field="max_order")
    if opts.blocks < 0 or opts.blocks == 1:
        raise InputError(f"must be 0 (none) or >= 2, got {opts.blocks}", field="blocks")
    if opts.block_rows is not None and opts.block_rows < 2:
        raise InputError(f"must be >= 2, got {opts.block_rows}", field="block_rows")
    bad = [r for r in opts.refs if not 0 <= r < channels]
    if bad or not opts.refs:
        raise InputError(f"reference channel {bad[0] + 1 if bad else '(none)'} does not exist "
                         f"(record has {channels})", field="refs")
    if fs is not None and opts.band is not None and opts.band[1] > fs / 2:
        raise InputError(f"band upper edge {opts.band[1]:g} Hz is above the Nyquist frequency {fs / 2:g} Hz",
                         field="band")
    if samples is not None:
        if isinstance(opts.lags, int) and samples < opts.lags:
            raise InputError(f"record has {samples} samples, fewer than the {opts.lags} lags", field="lags")
        if opts.block_rows is not None and samples < ssi.min_samples(opts.block_rows):
            raise InputError(f"{opts.block_rows} block rows need a record of at least "
                             f"{ssi.min_samples(opts.block_rows)} samples (8 x the 2 x rows lags), "
                             f"it has {samples}", field="block_rows")


def _check_lines(band, lags, fs, max_order) -> None:
    if (band[1] - band[0]) * lags / fs < 2 * (max_order + 1):
        raise InputError(f"band holds {(band[1] - band[0]) * lags / fs:.0f} spectral lines, too few for order "
                         f"{max_order}: widen the band or use more lags", field="band")


# -------------------------------------------------------------------------------------- detectors

def _orders(opts: Options, nmax: int) -> range:
    return range(max(1, opts.min_order), nmax + 1)


def _polymax_select(f, H, band, beta, opts: Options, nmax: int):
    """PolyMAX poles, stabilisation and selection. A band starting at 0 Hz (the default whole band) has no
    fitted edge there: its low margin is 4 spectral lines instead of 2 % of the band (which would hide
    every mode below 0.01 fs, e.g. a 2 Hz storey mode sampled at 256 Hz)."""
    P = polymax.lscf_poles(f, H, _orders(opts, nmax), band=band, beta=beta)
    stab = polymax.stabilisation(P, band, opts.criteria)
    edges = (min(opts.criteria.edge * (band[1] - band[0]), 4 * float(f[1] - f[0])), None) if band[0] <= 0 else None
    return stab, polymax.select_physical(stab, statuses=opts.statuses, edges=edges)


def _ssi_select(R, fs, band, rows, opts: Options, nmax: int):
    stab = ssi.ssi_stabilisation(R, fs, _orders(opts, nmax), rows, band, opts.criteria)
    return stab, polymax.select_physical(stab, statuses=opts.statuses)


def _auto_orders(run, opts: Options, cap: int):
    """Grow the maximum order until two consecutive ones select the same modes: ``(n, stab, sel)``."""
    steps = [n for n in auto.ORDER_STEPS if n < cap] + [min(cap, auto.ORDER_STEPS[-1])]
    prev = None
    for n in steps:
        stab, sel = run(n)
        if prev is not None and auto.orders_agree(prev[2], sel, opts.criteria.df):
            return prev
        prev = (n, stab, sel)
    return prev


def _ssi_rows(y, fs, opts, band, nmax, f_min) -> int:
    rows = opts.block_rows or auto.rows_for(nmax, len(opts.refs), fs, f_min)
    if y.shape[1] < ssi.min_samples(rows):
        how = "" if opts.block_rows else (f" (automatic: orders up to {nmax} with {len(opts.refs)} reference(s), "
                                          f"two periods of {f_min:.4g} Hz)")
        raise InputError(f"{rows} block rows{how} need a record of at least {ssi.min_samples(rows)} samples "
                         f"(8 x the 2 x rows lags), it has {y.shape[1]}: give at most "
                         f"{y.shape[1] // ssi.min_samples(1)}", field="block_rows")
    return rows


def _detect(y, fs, opts: Options, band, lags, window, nmax_opt, f_min, refs):
    """Spectra, then PolyMAX or SSI with the given or automatic maximum order: ``(sp, stab, sel, nmax, rows)``."""
    sp = spectra.output_spectra(y, fs, lags, window, band, refs, unbiased=opts.unbiased, auto=opts.per_point,
                                check=False, workers=opts.workers)
    cap_lines = max(1, int(sp.f.size // 2 - 1))
    if opts.estimator == "ssi":
        cap = 64 if nmax_opt == "auto" else nmax_opt
        rows = _ssi_rows(y, fs, opts, band, cap, f_min)
        R = spectra.correlations(y, 2 * rows, refs, unbiased=opts.unbiased, check=False, workers=opts.workers)
        if nmax_opt == "auto":
            cap = min(cap, (min(y.shape[0], len(refs)) * rows - 2) // 2)
            stab_all = ssi.ssi_stabilisation(R, fs, _orders(opts, cap), rows, band, opts.criteria)

            def run(k):     # one SVD for every maximum order: stabilisation runs order by order
                stab_k = ssi.up_to(stab_all, k)
                return stab_k, polymax.select_physical(stab_k, statuses=opts.statuses)
            n, stab, sel = _auto_orders(run, opts, cap)
        else:
            n = nmax_opt
            stab, sel = _ssi_select(R, fs, band, rows, opts, n)
        return sp, stab, sel, n, rows
    if nmax_opt == "auto":
        n, stab, sel = _auto_orders(lambda k: _polymax_select(sp.f, sp.half, band, sp.beta, opts, k), opts,
                                    min(128, cap_lines))
    else:
        n = nmax_opt
        _check_lines(band, lags, fs, n)
        stab, sel = _polymax_select(sp.f, sp.half, band, sp.beta, opts, n)
    return sp, stab, sel, n, None


def _pass(R, fs, band, lags, window, opts: Options, nmax_opt):
    """One PolyMAX pass on the first ``lags`` correlations ``R``: ``(max_order, selection)``."""
    f, H = spectra.half_spectra(R[:lags], fs, window, band)
    beta = spectra.window_decay_rate(window, lags, fs)
    cap = max(1, min(128, f.size // 2 - 1))
    if nmax_opt == "auto":
        n, _, sel = _auto_orders(lambda k: _polymax_select(f, H, band, beta, opts, k), opts, cap)
        return n, sel
    n = min(int(nmax_opt), cap)
    return n, _polymax_select(f, H, band, beta, opts, n)[1]


def _ladder(y, fs, opts: Options, band, refs, passes):
    """The selections of the ladder passes ``passes`` ((lags, window, max_order), longest lags first)."""
    R = spectra.correlations(y, passes[0][0], refs, unbiased=opts.unbiased, check=False, workers=opts.workers)
    return [_pass(R, fs, band, L, win, opts, k)[1] for L, win, k in passes]


def _coarse(y, fs, opts: Options, band, refs):
    """Coarse ladder (:func:`fsikit.oma.auto.coarse_ladder`, exp:0.01, orders up to 32): its passes, their
    selections and the distinct corrected poles found (a shorter pass's only within 8x of their own lags)."""
    nmax0 = opts.max_order if isinstance(opts.max_order, int) else 32
    passes = [(L, spectra.LagWindow("exp", p), nmax0) for L in auto.coarse_ladder(y.shape[1], fs, band)
              for p in auto.LADDER_WINDOWS]
    sels = _ladder(y, fs, opts, band, refs, passes)
    lam = [np.array([p.lam_c for p in sel if j == 0 or -p.lam_c.real * L * auto.MAX_MISFIT >= auto.LAG_DECAYS * fs],
                    dtype=complex) for j, ((L, _, _), sel) in enumerate(zip(passes, sels))]
    lam0 = auto.distinct_poles(lam)
    if not lam0.size:
        raise InputError(f"the coarse passes ({passes[-1][0]}-{passes[0][0]} lags, orders up to {nmax0}) found no "
                         f"mode in the band {band[0]:g}-{band[1]:g} Hz: give --lags and --window", field="lags")
    return passes, sels, lam0


def _settings(y, fs, opts: Options, refs):
    """Resolve the automatic settings (coarse PolyMAX ladder for the decay rates) and detect the modes."""
    n = y.shape[1]
    band = opts.band if opts.band is not None else (0.0, fs / 2)
    chosen = {}
    if opts.band is None:
        chosen["band"] = "0 .. fs/2 (no band given)"
    lags, window, f_min = opts.lags, opts.window, max(band[0], fs / n)
    passes, sels = (), []
    if lags == "auto" or window == "auto":
        passes, sels, lam0 = _coarse(y, fs, opts, band, refs)
        sig, f0 = np.abs(lam0.real), polymax.pole_to_modal(lam0)[0]
        f_min = max(f_min, float(f0.min()) / 2)
        if lags == "auto":
            lags = auto.lags_for(sig, f0, fs, n)
            chosen["lags"] = (f"{auto.LAG_DECAYS:g} fs / sigma_min (sigma_min = {sig.min():.4g} 1/s, the mode at "
                              f"{f0[np.argmin(sig)]:.4g} Hz of coarse passes with {passes[-1][0]}-{passes[0][0]} "
                              f"lags); modes whose own lags 4 fs / sigma are more than {auto.KEEP_FIRST:g}x away come "
                              f"from the coarse pass nearest to them")
        if window == "auto":
            window = auto.window_for(float(sig.min()), lags, fs)
            chosen["window"] = f"exp window adding {auto.WINDOW_FRACTION:g} sigma_min to every decay rate"
    sp, stab, sel, nmax, rows = _detect(y, fs, opts, band, lags, window, opts.max_order, f_min, refs)
    if opts.lags == "auto" and opts.estimator != "ssi" and len(passes) > 0:
        sel = auto.merge_passes([lags] + [L for L, _, _ in passes], [sel] + sels, fs)
    else:
        passes = ()
    if opts.max_order == "auto":
        chosen["max_order"] = f"orders grown through {list(auto.ORDER_STEPS)} until the selected modes repeat"
    if rows is not None and opts.block_rows is None:
        chosen["block_rows"] = "max((2 max_order + 2) / refs, fs / f_min)"
    st = auto.Settings(tuple(band), int(lags), window, int(nmax), rows, sp.beta, chosen, tuple(passes))
    return st, sp, stab, sel


# ------------------------------------------------------------------------------------- estimators

def _shares_peak(lam: np.ndarray) -> np.ndarray:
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
    margin = np.asarray(lr) / chi2.isf(FALSE_ALARM / cells, dof)
    return margin > 1.0, margin


def _blocks(w: _Work):
    """Independent blocks ``(K, samples)`` views, or an empty list when the record is too short."""
    K = int(w.opts.blocks)
    if K < 2:
        return []
    nb = w.y.shape[1] // K
    need = ssi.min_samples(w.st.block_rows) if w.detector == "ssi" else 4 * w.st.lags
    return [w.y[:, b * nb:(b + 1) * nb] for b in range(K)] if nb >= need else []


def _detector_on(w: _Work, yb):
    """The detector's selection on a block: corrected poles."""
    refs = np.asarray(w.opts.refs)
    if w.detector == "ssi":
        R = spectra.correlations(yb, 2 * w.st.block_rows, refs, unbiased=w.opts.unbiased, check=False)
        sel = _ssi_select(R, w.fs, w.st.band, w.st.block_rows, w.opts, w.st.max_order)[1]
    else:
        spb = spectra.output_spectra(yb, w.fs, w.st.lags, w.st.window, w.st.band, refs, unbiased=w.opts.unbiased,
                                     check=False, workers=w.opts.workers)
        sel = _polymax_select(spb.f, spb.half, w.st.band, spb.beta, w.opts, w.st.max_order)[1]
        if w.st.passes:
            more = _ladder(yb, w.fs, w.opts, w.st.band, refs, w.st.passes)
            sel = auto.merge_passes([w.st.lags] + [p[0] for p in w.st.passes], [sel] + more, w.fs)
    return np.array([p.lam_c for p in sel], dtype=complex)


def _lam_detector(w: _Work) -> np.ndarray:
    return np.array([p.lam_c for p in w.sel], dtype=complex)


def _modal_filter(V: np.ndarray, noise: np.ndarray, r: int, others) -> tuple[np.ndarray, list]:
    """Channel weights of mode ``r`` that null the modes ``others`` (nearest first) at least noise cost.

    ``w`` minimises the noise power ``w^T N w`` (``N = diag(noise)``) subject to ``w . V[r] = 1`` and
    ``w . V[s] = 0`` for the nulled ``s`` (generalised least squares: ``w = N^-1 V_M^T (V_M N^-1 V_M^T)^-1 e_r``).
    A mode is nulled while there are channels left and the noise power stays within 4x that of the matched
    filter ``N^-1 V[r]`` (nearly collinear shapes are left to the spectral model). Returns ``(w, nulled)``.
    """
    ni = 1.0 / noise
    matched = float(V[r] @ (ni * V[r]))
    w, nulled = ni * V[r] / matched, []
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


def _projection_weights(lam, sp, floor, halfwidth) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per mode, real channel weights (unit norm, ``(n, channels)``), the neighbours they null ``(n, n)`` and the
    real shapes they are built from ``(n, channels)``.

    The shapes are the Eq. (I.51) residues, real-ised, in raw units; each channel's noise is its floor
    (:func:`fsikit.oma.whittle.fft_lines`). Mode ``r``'s weights are a modal filter (:func:`_modal_filter`)
    for the modes within ``halfwidth`` of its half-power bandwidths, plus 3 of theirs (its Whittle window):
    its projection then holds the mode alone over white-ish noise, its Fisher error needs no neighbour
    parameters, and the neighbours it could not null stay in the fit with their poles free.
    """
    A = shapes.lsfd_residues(sp.f, sp.half, lam - sp.beta)[0]
    V = np.array([shapes.real_shape(v) for v in shapes.shapes_from_residues(A)]).reshape(lam.size, -1)
    sig = np.abs(lam.real)                  # half-power bandwidth 2 sigma [rad/s]
    W, hold = np.zeros_like(V), np.zeros((lam.size, lam.size), dtype=bool)
    for r in range(lam.size):
        d = np.abs(lam.imag - lam.imag[r])
        near = [int(s) for s in np.argsort(d) if s != r and d[s] <= 2 * halfwidth * sig[r] + 6 * sig[s]]
        W[r], nulled = _modal_filter(V, floor, r, near)
        hold[r, nulled] = True
    return W / np.linalg.norm(W, axis=1, keepdims=True), hold, V


def _lines(y, fs, lam, halfwidth, band, workers, floor=False):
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
class _Fit:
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


def _whittle_fit(w: _Work, lam0: np.ndarray) -> _Fit:
    """The Whittle fit of every mode on its projection of the channels (residue phases free), then

    * with 2 .. :data:`fsikit.oma.joint.MAX_CHANNELS` channels: on the periodogram matrix of all channels
      (:func:`fsikit.oma.joint.refine`, started from the projections' poles and shapes; the response, of
      ``response="auto"``, the likeliest of displacement, velocity and acceleration); a mode whose matrix fit
      fails (not converged, or content the model lacks) keeps its projection value;
    * else on the projections with the residue phases tied where the likelihood allows (:func:`_response`)."""
    hw, band = w.opts.halfwidth, w.st.band
    fk, Y, floor = _lines(w.y, w.fs, lam0, hw, band, w.opts.workers, floor=True)
    W, hold, V = _projection_weights(lam0, w.sp, floor, hw)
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
        return _Fit(lam, s_std, w_std, okk | back, W, hold, kind, why, V, nomatrix)
    lj, sj, wj, matrix, psi, kind = joint.refine(w.y, w.fs, start, V, kinds, hw, band, w.opts.workers)
    with np.errstate(invalid="ignore"):     # two consistent estimates of one pole differ by less than the larger
        far = (np.abs(lj.real - lam.real) > AGREE * np.fmax(s_std, sj)) | (np.abs(lj.imag - lam.imag)
                                                                          > AGREE * np.fmax(w_std, wj))
    matrix &= ~(ok & far)                   # error: else the matrix model is not the record's (noise-free, ...)
    name = {v: k for k, v in RESPONSES.items()}[kind]
    lam, s_std, w_std = (np.where(matrix, a, b) for a, b in zip((lj, sj, wj), (lam, s_std, w_std)))
    how = "given" if opt != "auto" else "the likeliest of the three"
    if not matrix.any():
        return _Fit(lam, s_std, w_std, ok, W, hold, None, f"free (the periodogram-matrix fit as {name}, {how}, "
                    "did not hold: each mode's projection with free residue phases)", V, nomatrix, tried=True)
    why = (f"{name} ({how}; {int(matrix.sum())} of {lam.size} modes from the periodogram matrix of all channels"
           + ("" if matrix.all() else ", the others from their projection with free residue phases") + ")")
    return _Fit(lam, s_std, w_std, ok | matrix, W, hold, None, why, psi, matrix, kind, tried=True)


def _response(w: _Work, fk, P, start, hold):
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
    cands = {"auto": [None, 0, 1, 2], "free": [None]}.get(opt, [RESPONSES.get(opt)])
    fits, nll, lines, dof = {}, {}, {}, None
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
    m = int(dof[both[k]].sum())
    if m == 0 or lr[k] > chi2.isf(TIE_LEVEL, m):
        return fits, None, (f"free (the likeliest tie, {names[k]}, rejected: likelihood ratio {lr[k]:.3g}, "
                            f"{m} phases)" if m else "free (no mode fitted)")
    return fits, k, (f"{names[k]} (residue phases tied to the poles; likelihood ratio against free phases "
                     f"{lr[k]:.3g} for {m} phases, {names[min((j for j in lr if j != k), key=lr.get)]} "
                     f"{min(v for j, v in lr.items() if j != k):.3g})")


def _est_whittle(w: _Work, progress) -> _Estimate:
    """``whittle``: each mode's projection of all channels, exact modal spectrum, Whittle ML (record and blocks)."""
    lam0 = _lam_detector(w)
    if not lam0.size:
        return _est_detector(w, progress)
    hw, band = w.opts.halfwidth, w.st.band
    ft = _whittle_fit(w, lam0)
    start = np.where(ft.ok, ft.lam, lam0)
    fk, Y = _lines(w.y, w.fs, start, hw, band, w.opts.workers)
    lr = whittle.significance(fk, np.abs(ft.W @ Y) ** 2, start, w.fs, hw, band, ft.hold, kind=ft.kind)
    blk = []
    for yb in progress(_blocks(w), desc="blocks"):      # each block through the same estimator
        lb, okb = np.full(lam0.size, np.nan + 0j), np.zeros(lam0.size, dtype=bool)
        if not ft.matrix.all():
            fb, Yb = _lines(yb, w.fs, start, hw, band, w.opts.workers)
            lb, _, _, okb = _fit_projections(fb, Yb, start, ft.W, w.fs, hw, band, ft.hold, ft.kind)
        if ft.matrix.any():
            lj, _, _, okj = joint.refine(yb, w.fs, start, ft.psi, ft.matrix_kind, hw, band, w.opts.workers)[:4]
            lb, okb = np.where(ft.matrix, lj, lb), np.where(ft.matrix, okj, okb)
        blk.append(np.where(okb, lb, np.nan))
    blk = np.array(blk, dtype=complex).reshape(len(blk), lam0.size)
    return _Estimate(ft.lam, ft.s_std, ft.w_std, ft.ok, blk, lr, ft.why, ft.matrix if ft.tried else None)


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


def _scaled_bound(w: _Work, lam: np.ndarray, blk: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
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

    NaN where the Whittle fit fails.
    """
    ft = _whittle_fit(w, lam)
    lw, s_b, w_b, ok = ft.lam, ft.s_std, ft.w_std, ft.ok
    s_b, w_b = np.where(ok, s_b, np.nan), np.where(ok, w_b, np.nan)
    out = []
    for part, bound in ((lambda x: -x.real, s_b), (lambda x: x.imag, w_b)):
        with np.errstate(invalid="ignore", divide="ignore"):
            e_h = np.sqrt(1.0 + _pooled(((part(lam) - part(lw)) / bound) ** 2) ** 2)
        vals = np.where(np.isfinite(blk), part(blk), np.nan)        # a missing block pole is NaN + 0j
        e_b = _pooled(_block_ratio2(vals, bound)) if blk.shape[0] >= 2 else float("nan")
        out.append(bound * np.nanmax([1.0, e_h, e_b]))
    return out[0], out[1]


def _est_detector(w: _Work, progress) -> _Estimate:
    """``polymax`` / ``ssi``: the detector's cluster poles; blocks: the whole selection per block."""
    lam = _lam_detector(w)
    blk = [match_poles(_detector_on(w, yb), lam, w.opts.criteria.df) for yb in progress(_blocks(w), desc="blocks")]
    blk = np.array(blk, dtype=complex).reshape(len(blk), lam.size)
    s_std, w_std = _scaled_bound(w, lam, blk) if lam.size else (np.zeros(0), np.zeros(0))
    return _Estimate(lam, s_std, w_std, np.ones(lam.size, bool), blk)


def _est_halfspectrum(w: _Work, progress) -> _Estimate:
    """``halfspectrum``: the detector's poles refined on the half-spectrum matrix (record and blocks)."""
    lam_w = _lam_detector(w) - w.sp.beta
    lam = refine_poles(w.sp.f, w.sp.half, lam_w, w.fs, w.opts.halfwidth) + w.sp.beta
    blk = []
    for yb in progress(_blocks(w), desc="blocks"):
        spb = spectra.output_spectra(yb, w.fs, w.st.lags, w.st.window, w.st.band, np.asarray(w.opts.refs),
                                     unbiased=w.opts.unbiased, check=False, workers=w.opts.workers)
        blk.append(refine_poles(spb.f, spb.half, lam - spb.beta, w.fs, w.opts.halfwidth, keep_start=False) + spb.beta)
    blk = np.array(blk, dtype=complex).reshape(len(blk), lam.size)
    s_std, w_std = _scaled_bound(w, lam, blk) if lam.size else (np.zeros(0), np.zeros(0))
    return _Estimate(lam, s_std, w_std, np.ones(lam.size, bool), blk)


_ESTIMATE = {"whittle": _est_whittle, "halfspectrum": _est_halfspectrum, "polymax": _est_detector,
             "ssi": _est_detector}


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


def _modes(w: _Work, est: _Estimate, hs_damping: np.ndarray):
    lam_det = _lam_detector(w)
    lam = np.where(est.ok, est.lam, lam_det)
    A = shapes.lsfd_residues(w.sp.f, w.sp.half, lam - w.sp.beta)[0] if lam.size else None
    V = shapes.shapes_from_residues(A) if lam.size else np.zeros((0, w.y.shape[0]))
    fb_std, zb_std = _block_std(est.blocks)
    modes = []
    for i, p in enumerate(w.sel):
        fc, zc = polymax.pole_to_modal(lam[i])
        name, note = w.opts.estimator, ""
        if not est.ok[i]:
            name = w.detector
            note = f"{w.opts.estimator} fit did not converge to a pole near the {w.detector} one: {w.detector} value"
        elif est.matrix is not None:
            note = ("all channels' periodogram matrix" if est.matrix[i] else
                    "its projection of the channels (the periodogram-matrix fit did not hold)")
        fisher = np.isfinite(est.s_std[i]) and est.ok[i]
        nu = int(np.isfinite(est.blocks[:, i]).sum()) - 1 if est.blocks.ndim == 2 else 0
        t = np.sqrt(nu / (nu - 2)) if nu >= 3 else 1.0      # std of the t-distributed error (nu dof)
        z_std = float(est.s_std[i] / abs(lam[i])) if fisher else float(zb_std[i] * t)
        f_std = float(est.w_std[i] / (2 * np.pi)) if fisher else float(fb_std[i] * t)
        if fisher and name != "whittle" and est.blocks.shape[0] < 2:
            note = (note + "; " if note else "") + "damping_std: Whittle bound x efficiency vs Whittle (no blocks)"
        elif not fisher and np.isfinite(z_std):
            note = (note + "; " if note else "") + f"damping_std: block std only ({nu} dof)"
        if not np.isfinite(z_std):
            note = (note + "; " if note else "") + "no damping_std: record too short for the blocks"
        modes.append(Mode(f_hz=float(fc), damping=float(zc), q=float(1 / (2 * zc)) if zc > 0 else float("inf"),
                          shape=shapes.real_shape(V[i]), shape_complex=V[i], lam=complex(lam[i]),
                          lam_windowed=complex(lam[i] - w.sp.beta), f_std_hz=f_std, damping_std=z_std,
                          damping_polymax=p.damping, f_polymax_hz=p.f_hz, damping_halfspectrum=float(hs_damping[i]),
                          damping_std_blocks=float(zb_std[i]), orders=p.order, mpc=_mpc(V[i]), estimator=name,
                          note=note))
    return modes, lam


# -------------------------------------------------------------------------------------- per point

def _point_poles_detector(w: _Work):
    """Each channel's own detector poles (PolyMAX on its auto half spectrum, or single-channel SSI)."""
    nmax = w.st.max_order
    orders = _orders(w.opts, nmax)
    if w.detector == "ssi":
        rows = max(w.st.block_rows, nmax + 2)
        Ra = spectra.correlations(w.y, 2 * rows, [0], unbiased=w.opts.unbiased, auto=True, check=False)[1]
        out = []
        for ch in range(w.y.shape[0]):
            stab = ssi.ssi_stabilisation(Ra[:, ch:ch + 1, :], w.fs, orders, rows, w.st.band, w.opts.criteria)
            out.append(polymax.select_physical(stab, statuses=w.opts.statuses))
        return out
    P_pts = polymax.lscf_poles_auto(w.sp.f, w.sp.auto[:, :, 0], orders, band=w.st.band, beta=w.sp.beta)
    return [polymax.select_physical(polymax.stabilisation(P, w.st.band, w.opts.criteria), statuses=w.opts.statuses)
            for P in P_pts]


def per_point(w: _Work, lam: np.ndarray, progress=lambda x, **k: x) -> list[PointEstimate]:
    """Table I.4: every channel's own estimate of every mode (its periodogram for ``whittle``, its own
    detector poles otherwise, refined on its auto half spectrum for ``halfspectrum``), beside its detector value."""
    if not lam.size:
        return []
    sel_pts = _point_poles_detector(w)
    df = w.opts.criteria.df
    if w.opts.estimator == "whittle":
        fk, Y = _lines(w.y, w.fs, lam, w.opts.halfwidth, w.st.band, w.opts.workers)
        lp, sp_std, _, okp = whittle.whittle_poles(fk, np.abs(Y) ** 2, lam, w.fs, w.opts.halfwidth, w.st.band)
    points = []
    for ch in progress(range(w.y.shape[0]), total=w.y.shape[0], desc="points"):
        own = np.array([q.lam_c for q in sel_pts[ch]], dtype=complex)
        zpoly = polymax.pole_to_modal(match_poles(own, lam, df))[1]
        if w.opts.estimator == "whittle":
            lc, zstd = np.where(okp[ch], lp[ch], np.nan), sp_std[ch] / np.abs(lp[ch])
        else:
            lc = match_poles(own, lam, df)
            if w.opts.estimator == "halfspectrum" and np.isfinite(lc).any():
                ok = np.isfinite(lc)
                lc[ok] = refine_poles(w.sp.f, w.sp.auto[:, ch:ch + 1, :], lc[ok] - w.sp.beta, w.fs,
                                      w.opts.halfwidth) + w.sp.beta
            zstd = np.full(lam.size, np.nan)
        fp, zp = polymax.pole_to_modal(lc)
        for mi in range(lam.size):
            if np.isfinite(fp[mi]) and zp[mi] > 0:
                points.append(PointEstimate(ch + 1, mi, float(fp[mi]), float(zp[mi]), float(1 / (2 * zp[mi])),
                                            float(zstd[mi]), float(zpoly[mi])))
    return points


def identify(y: np.ndarray, fs: float, opts: Options = Options(), progress=lambda x, **k: x) -> Identification:
    """Identify the modes of record ``y`` (channels, samples) sampled at ``fs`` [Hz]."""
    y = spectra._check_record(y)
    if not opts.refine and opts.estimator != "ssi":
        opts = Options(**{**opts.__dict__, "estimator": "polymax"})
    check_options(y.shape[0], y.shape[1], fs, opts)
    refs = np.asarray(opts.refs, dtype=int)
    st, sp, stab, sel = _settings(y, fs, opts, refs)
    w = _Work(y, fs, opts, st, sp, stab, sel, "ssi" if opts.estimator == "ssi" else "polymax")
    est = _ESTIMATE[opts.estimator](w, progress)
    # A detector pole that the likelihood does not need is no mode when it shares a peak with another pole, or sits
    # near Nyquist, where the half spectra the detector fits are shaped by the anti-alias cut or the folded band
    # (an anti-alias filtered 60 %-noise frame put a 0.2 % pole at 0.98 x Nyquist) and only the likelihood, which
    # models both, can vouch for a mode: drop the broadest such pole, refit, test again.
    while est.lr is not None and sel:
        lam_t = np.where(est.ok, est.lam, _lam_detector(w))
        keep = significant(lam_t, est.lr, st.band, y.shape[1] / fs)[0] | ~(_shares_peak(_lam_detector(w))
                                                                            | whittle.near_nyquist(lam_t, fs))
        if keep.all():
            break
        sel = [p for i, p in enumerate(sel) if i != int(np.argmax(np.where(keep, -np.inf, -lam_t.real)))]
        w = replace(w, sel=sel)
        est = _ESTIMATE[opts.estimator](w, progress)
    hs = np.full(len(sel), np.nan)
    if opts.estimator == "halfspectrum":
        hs = polymax.pole_to_modal(est.lam)[1]
    modes, lam = _modes(w, est, hs)
    Hfit = shapes.lsfd_residues(sp.f, sp.half, lam - sp.beta)[3] if sel else sp.half * 0
    points = per_point(w, lam, progress) if opts.per_point else []
    blk_z = polymax.pole_to_modal(est.blocks)[1] if sel else np.zeros((len(_blocks(w)), 0))
    st = replace(st, response=est.response)
    return Identification(modes, points, sp, stab, Hfit, len(_blocks(w)), blk_z, st, w.detector)
