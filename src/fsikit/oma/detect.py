"""Detection of an identification: the automatic settings, PolyMAX or SSI stabilisation and selection (§I.4.2).

:func:`resolve_settings` resolves ``"auto"`` settings from a coarse ladder of PolyMAX passes
(:mod:`fsikit.oma.auto`) and runs the detector (PolyMAX, :mod:`fsikit.oma.polymax`, or covariance-driven SSI,
:mod:`fsikit.oma.ssi`) with the given or automatic maximum order; :func:`detector_on` runs the same detection on
a block of the record, :func:`match_poles` pairs its poles with the whole record's.
"""

from __future__ import annotations

import numpy as np

from fsikit.errors import InputError
from fsikit.oma import auto, closemodes, clusters, polymax, spectra, ssi
from fsikit.oma.options import Options, Work, check_lines

LADDER_REFS = 3     # references of the coarse ladder passes (their cost grows with the cube of the references)

__all__ = ["LADDER_REFS", "resolve_settings", "detector_on", "detector_poles", "record_blocks", "match_poles",
           "model_orders", "polymax_select", "ssi_select"]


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



def model_orders(opts: Options, nmax: int) -> range:
    return range(max(1, opts.min_order), nmax + 1)


def polymax_select(f, H, band, beta, opts: Options, nmax: int):
    """PolyMAX poles, stabilisation and selection. A band starting at 0 Hz (the default whole band) has no
    fitted edge there: its low margin is 4 spectral lines instead of 2 % of the band (which would hide
    every mode below 0.01 fs, e.g. a 2 Hz storey mode sampled at 256 Hz)."""
    P = polymax.lscf_poles(f, H, model_orders(opts, nmax), band=band, beta=beta)
    return _stab_select(P, f, band, opts)


def _stab_select(P: dict, f, band, opts: Options, known=None):
    stab = polymax.stabilisation(P, band, opts.criteria, known)
    edges = (min(opts.criteria.edge * (band[1] - band[0]), 4 * float(f[1] - f[0])), None) if band[0] <= 0 else None
    return stab, polymax.select_physical(stab, statuses=opts.statuses, edges=edges)


def _polymax_grown(f, H, band, beta, opts: Options, cap: int):
    """:func:`_auto_orders` of PolyMAX: the poles of every order are computed once (generators of order ``cap``,
    computed once) and kept as the maximum order grows (each step refitted orders 1..k: 3-7 s of a 10-channel
    record)."""
    poles: dict = {}
    last: list = [None]                  # the previous step's stabilisation: its orders' labels are kept
    gen = polymax.normal_blocks(f, H, [cap], band=band)      # every step's orders read the same generators

    def run(k):
        new = [n for n in model_orders(opts, k) if n not in poles]
        if new:
            poles.update(polymax.lscf_poles(f, H, new, beta=beta, blocks=gen))
        out = _stab_select({n: poles[n] for n in model_orders(opts, k)}, f, band, opts, last[0])
        last[0] = out[0]
        return out
    return _auto_orders(run, opts, cap)


def ssi_select(R, fs, band, rows, opts: Options, nmax: int):
    stab = ssi.ssi_stabilisation(R, fs, model_orders(opts, nmax), rows, band, opts.criteria)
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
            cap = min(cap, min((rows - 1) * y.shape[0], rows * len(refs)) // 2)   # the state ssi_poles allows
            stab_all = ssi.ssi_stabilisation(R, fs, model_orders(opts, cap), rows, band, opts.criteria)

            def run(k):     # one SVD for every maximum order: stabilisation runs order by order
                stab_k = ssi.up_to(stab_all, k)
                return stab_k, polymax.select_physical(stab_k, statuses=opts.statuses)
            n, stab, sel = _auto_orders(run, opts, cap)
        else:
            n = nmax_opt
            stab, sel = ssi_select(R, fs, band, rows, opts, n)
        return sp, stab, sel, n, rows
    if nmax_opt == "auto":
        n, stab, sel = _polymax_grown(sp.f, sp.half, band, sp.beta, opts, min(128, cap_lines))
    else:
        n = nmax_opt
        check_lines(band, lags, fs, n)
        stab, sel = polymax_select(sp.f, sp.half, band, sp.beta, opts, n)
    return sp, stab, sel, n, None


def _pass(R, fs, band, lags, window, opts: Options, nmax_opt):
    """One PolyMAX pass on the first ``lags`` correlations ``R``: ``(max_order, selection)``."""
    f, H = spectra.half_spectra(R[:lags], fs, window, band)
    beta = spectra.window_decay_rate(window, lags, fs)
    cap = max(1, min(128, f.size // 2 - 1))
    if nmax_opt == "auto":
        n, _, sel = _polymax_grown(f, H, band, beta, opts, cap)
        return n, sel
    n = min(int(nmax_opt), cap)
    return n, polymax_select(f, H, band, beta, opts, n)[1]


def _ladder(y, fs, opts: Options, band, refs, passes):
    """The selections of the ladder passes ``passes`` ((lags, window, max_order), longest lags first), on the
    first :data:`LADDER_REFS` references: the ladder's cost grows with the cube of the references (the companion
    matrices of ``orders x references``; ``--refs all`` on 6 channels spent 85 % of its time there), while its
    modes (decay rates, and the fast-decaying modes it reports) need the shapes of a few references only."""
    refs = np.asarray(refs)[:LADDER_REFS]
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


def _physical_clusters(cl: list, band: tuple[float, float], df: float, opts: Options, notes: list | None) -> list:
    """The SSI clusters that pass the detector's own physical criteria (:func:`polymax.select_physical`): inside the
    band by its edge margin (``criteria.edge`` of the band; at a band starting at 0 Hz, 4 lines ``df`` [Hz] as in
    :func:`_stab_select`) and ``0 < zeta < criteria.zeta_max``. A cluster at a band edge is the edge of what the
    record holds (a band-limited load's filter, an anti-alias filter), not a mode: the detector never selects one
    there, so a cluster there could only be added as a mode the detector missed (the S15 virtual record, load
    white in 12-18 kHz, had 2 %-damped clusters at 12.09 and 17.95 kHz)."""
    c = opts.criteria
    e = c.edge * (band[1] - band[0])
    e_lo = min(e, 4 * df) if band[0] <= 0 else e
    ok = [band[0] + e_lo < k.f_hz < band[1] - e and 0 < k.damping < c.zeta_max for k in cl]
    keep = [k for k, good in zip(cl, ok) if good]
    out = [k for k, good in zip(cl, ok) if not good]
    if out and notes is not None:
        notes.append("covariance-SSI clusters not taken as modes (at a band edge or above the damping limit "
                     f"{c.zeta_max:g}): " + ", ".join(f"{k.f_hz:.6g} Hz ({k.damping:.3g})" for k in out))
    return keep


def resolve_settings(y, fs, opts: Options, refs, notes: list | None = None):
    """Resolve the automatic settings (coarse PolyMAX ladder for the decay rates) and detect the modes; ``notes``
    receives the warnings (a record short for a mode's decay)."""
    n = y.shape[1]
    band = opts.band if opts.band is not None else (0.0, fs / 2)
    chosen = {}
    if opts.band is None:
        chosen["band"] = "0 .. fs/2 (no band given)"
    lags, window, f_min = opts.lags, opts.window, max(band[0], fs / n)
    passes, sels, lags_pole = (), [], None
    if lags == "auto" or window == "auto":
        passes, sels, lam0 = _coarse(y, fs, opts, band, refs)
        sig, f0 = np.abs(lam0.real), polymax.pole_to_modal(lam0)[0]
        f_min = max(f_min, float(f0.min()) / 2)
        if lags == "auto":
            lags, short = auto.lags_for(sig, f0, fs, n)
            lags_pole = float(f0[np.argmin(sig)])
            if short and notes is not None:
                notes.append(short)
            chosen["lags"] = (f"{auto.LAG_DECAYS:g} fs / sigma_min (sigma_min = {sig.min():.4g} 1/s, the mode at "
                              f"{f0[np.argmin(sig)]:.4g} Hz of coarse passes with {passes[-1][0]}-{passes[0][0]} "
                              f"lags); modes whose own lags 4 fs / sigma are more than {auto.KEEP_FIRST:g}x away come "
                              f"from the coarse pass nearest to them")
        if window == "auto":
            window = auto.window_for(float(sig.min()), int(lags), fs)
            chosen["window"] = f"exp window adding {auto.WINDOW_FRACTION:g} sigma_min to every decay rate"
    sp, stab, sel, nmax, rows = _detect(y, fs, opts, band, lags, window, opts.max_order, f_min, refs)
    if opts.lags == "auto" and opts.estimator != "ssi" and len(passes) > 0:
        sel = auto.merge_passes([lags] + [L for L, _, _ in passes], [sel] + sels, fs)
    else:
        passes = ()
    if opts.clusters and sel:
        f_low = max(float(min(p.f_hz for p in sel)) / 2, band[0], fs / n)
        cl = _physical_clusters(clusters.ssi_clusters(y, fs, band, f_low, unbiased=opts.unbiased,
                                                      workers=opts.workers), band, float(sp.f[1] - sp.f[0]), opts,
                                notes)
        sel = closemodes.reconcile(sel, cl, notes if notes is not None else [], y, fs, opts.halfwidth, band)
    if opts.max_order == "auto":
        chosen["max_order"] = f"orders grown through {list(auto.ORDER_STEPS)} until the selected modes repeat"
    if rows is not None and opts.block_rows is None:
        chosen["block_rows"] = "max((2 max_order + 2) / refs, fs / f_min)"
    assert isinstance(window, spectra.LagWindow)          # "auto" was resolved above
    st = auto.Settings((float(band[0]), float(band[1])), int(lags), window, int(nmax), rows, sp.beta, chosen,
                       tuple(passes), lags_pole_hz=lags_pole)
    return st, sp, stab, sel



def record_blocks(w: Work):
    """Independent blocks ``(K, samples)`` views, or an empty list when the record is too short."""
    K = int(w.opts.blocks)
    if K < 2:
        return []
    nb = w.y.shape[1] // K
    rows = w.st.block_rows
    need = ssi.min_samples(rows) if w.detector == "ssi" and rows is not None else 4 * w.st.lags
    return [w.y[:, b * nb:(b + 1) * nb] for b in range(K)] if nb >= need else []


def detector_on(w: Work, yb):
    """The detector's selection on a block: corrected poles."""
    refs = np.asarray(w.opts.refs)
    if w.detector == "ssi":
        assert w.st.block_rows is not None                 # set whenever the detector is SSI
        R = spectra.correlations(yb, 2 * w.st.block_rows, refs, unbiased=w.opts.unbiased, check=False)
        sel = ssi_select(R, w.fs, w.st.band, w.st.block_rows, w.opts, w.st.max_order)[1]
    else:
        spb = spectra.output_spectra(yb, w.fs, w.st.lags, w.st.window, w.st.band, refs, unbiased=w.opts.unbiased,
                                     check=False, workers=w.opts.workers)
        sel = polymax_select(spb.f, spb.half, w.st.band, spb.beta, w.opts, w.st.max_order)[1]
        if w.st.passes:
            more = _ladder(yb, w.fs, w.opts, w.st.band, refs, w.st.passes)
            sel = auto.merge_passes([w.st.lags] + [p[0] for p in w.st.passes], [sel] + more, w.fs)
    return np.array([p.lam_c for p in sel], dtype=complex)


def detector_poles(w: Work) -> np.ndarray:
    return np.array([p.lam_c for p in w.sel], dtype=complex)

