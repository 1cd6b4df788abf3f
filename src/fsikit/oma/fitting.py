"""What the two Whittle fits share: one Levenberg-Marquardt, one Fisher standard error, one acceptance rule and
one misfit test (the scalar projections of :mod:`fsikit.oma.whittle` and the periodogram matrix of
:mod:`fsikit.oma.joint`).

Both fits parametrise every fitted pole as ``sigma = sigma_0 e^u``, ``omega = omega_0 + v sigma_0`` (``u, v``
the first ``2 n`` parameters, ``n`` poles) and minimise a Whittle negative log-likelihood by Fisher scoring
(Gauss-Newton for the likelihood) with Levenberg-Marquardt damping of the diagonal (Marquardt's scaling). The
inverse Fisher information is the Cramer-Rao bound of every parameter, hence the poles' standard errors.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import lapack

__all__ = ["MAX_MOVE", "BIN_FRACTION", "minimise", "pole_stds", "accept", "excess_runs", "line_bins", "misfit_cut"]

MAX_MOVE = np.log(20.0)      # a trial step moving a decay rate by more than 20x is refused
NU_START, NU_MAX = 1e-3, 1e10
BIN_FRACTION = 0.025          # a bin of lines spans at most this fraction of its distance to the nearest pole


def minimise(nll, score, th: np.ndarray, cols: np.ndarray, npole: int, max_iter: int,
             tol_abs: float = 0.0, tol_rel: float = 1e-10, stall_rel: float = np.inf, kept_only: bool = False):
    """Levenberg-Marquardt on a batch of ``B`` independent problems: ``(theta (B, P), nll (B,), converged (B,))``.

    ``nll(theta (k, P), rows (k,)) -> (k,)`` (``inf`` off the model's domain) and ``score(theta, rows) ->
    (g (k, m), F (k, m, m))`` (gradient and Fisher information in the free parameters ``cols``, ``m`` of them)
    for the rows ``rows`` of the batch. A step is kept when it lowers the likelihood (and moves no decay rate by
    more than :data:`MAX_MOVE`), the damping ``nu`` then divided by 3, else multiplied by 10; a problem has
    converged after a kept step of pole parameters below 1e-8 or a decrease below ``tol_abs + tol_rel |nll|``, or
    when no damping below :data:`NU_MAX` lowers it and the last refused trial was within ``stall_rel |nll|``
    (``inf``: at any distance: at the minimum). ``max_iter`` counts the trial steps (``kept_only``: the kept
    ones)."""
    th = np.array(th, dtype=float)
    B = th.shape[0]
    if B == 1:
        return _minimise_one(nll, score, th, cols, npole, max_iter, tol_abs, tol_rel, stall_rel, kept_only)
    f = nll(th, np.arange(B))
    nu = np.full(B, NU_START)
    active = np.flatnonzero(np.isfinite(f))         # the rows still iterating
    converged = np.zeros(B, dtype=bool)
    kept = np.zeros(B, dtype=int)
    g, F = score(th, np.arange(B))
    eye = np.eye(F.shape[1])
    uv = np.asarray(cols) < 2 * npole                # the free poles' (u, v) among the free parameters
    trials = 0
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):    # inf / NaN trials are refused below
        while active.size and (kept_only or trials < max_iter):
            trials += 1
            a, Fa, na = active, F[active], nu[active]
            lhs = Fa + na[:, None, None] * (np.einsum("bii->bi", Fa)[:, :, None] * eye + 1e-300)
            try:
                step = -np.linalg.solve(lhs, g[a][:, :, None])[:, :, 0]
            except np.linalg.LinAlgError:
                step = -np.stack([np.linalg.lstsq(m, v, rcond=None)[0] for m, v in zip(lhs, g[a])])
            trial = th[a]
            trial[:, cols] += step
            ok = np.all(np.abs(trial[:, :npole]) < MAX_MOVE, axis=1) & np.all(np.isfinite(trial), axis=1)
            ft = np.full(a.size, np.inf)
            if ok.any():
                ft[ok] = nll(trial[ok] if not ok.all() else trial, a[ok])
            fa = f[a]
            acc = ok & (ft <= fa)
            stalled = ~acc & (na * 10.0 >= NU_MAX)
            small = np.max(np.abs(step[:, uv]), axis=1, initial=0.0) < 1e-8
            done = acc & (small | (fa - ft < tol_abs + tol_rel * np.abs(fa)))
            at_min = True if np.isinf(stall_rel) else np.abs(fa - ft) < stall_rel * np.abs(fa)
            converged[a] |= done | (stalled & at_min)
            th[a[acc]] = trial[acc]
            f[a] = np.where(acc, ft, fa)
            nu[a] = na = np.where(acc, np.maximum(na / 3.0, 1e-12), na * 10.0)
            kept[a] += acc
            live = ~done & (na < NU_MAX) & ((kept[a] < max_iter) if kept_only else True)
            upd = a[acc & live]
            active = a[live]
            if upd.size:
                g[upd], F[upd] = score(th[upd], upd)
    return th, f, converged


def _minimise_one(nll, score, th, cols, npole, max_iter, tol_abs, tol_rel, stall_rel, kept_only):
    """:func:`minimise` of a batch of one (the same steps and tests, on scalars: no row bookkeeping)."""
    rows = np.zeros(1, dtype=int)
    f, conv = float(nll(th, rows)[0]), False
    if not np.isfinite(f):
        return th, np.array([f]), np.array([False])
    g, F = (x[0] for x in score(th, rows))
    th, nu, kept, trials = th[0], NU_START, 0, 0
    eye, uv = np.eye(F.shape[0]), np.asarray(cols) < 2 * npole
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):    # inf / NaN trials are refused below
        while kept_only or trials < max_iter:
            trials += 1
            lhs = F + nu * (np.diagonal(F)[:, None] * eye + 1e-300)
            step, info = lapack.dgesv(lhs, g)[2:]           # np.linalg.solve's LAPACK call, without its checks
            if info:                                         # singular (np.linalg.solve raises)
                step = np.linalg.lstsq(lhs, g, rcond=None)[0]
            step = -step
            trial = th.copy()
            trial[cols] += step
            ok = bool(np.all(np.abs(trial[:npole]) < MAX_MOVE) and np.all(np.isfinite(trial)))
            ft = float(nll(trial[None], rows)[0]) if ok else np.inf
            acc = ok and ft <= f
            small = np.max(np.abs(step[uv]), initial=0.0) < 1e-8
            done = acc and (small or f - ft < tol_abs + tol_rel * abs(f))
            stalled = not acc and nu * 10.0 >= NU_MAX
            conv = conv or done or (stalled and (np.isinf(stall_rel) or abs(f - ft) < stall_rel * abs(f)))
            if acc:
                th, f = trial, ft
            nu = max(nu / 3.0, 1e-12) if acc else nu * 10.0
            kept += acc
            if done or nu >= NU_MAX or (kept_only and kept >= max_iter):
                break
            if acc:
                g, F = (x[0] for x in score(th[None], rows))
    return th[None], np.array([f]), np.array([conv])


def pole_stds(F: np.ndarray, cols: np.ndarray, size: int, sig: np.ndarray, sig0: np.ndarray, npole: int):
    """Standard errors ``(sigma_std, omega_std)`` [1/s, rad/s], ``(B, n)``, from the Fisher information
    ``F (B, m, m)`` in the free parameters ``cols`` of ``size``: ``d sigma = sigma d u``, ``d omega = sigma_0 d v``
    (NaN for a pole not fitted or an information that is not positive definite)."""
    with np.errstate(invalid="ignore"):
        try:
            cov = np.linalg.inv(F)
        except np.linalg.LinAlgError:
            cov = np.full_like(F, np.nan)
        var = np.full((F.shape[0], size), np.nan)
        var[:, cols] = np.einsum("bii->bi", cov)
        s_std = sig * np.sqrt(np.where(var[:, :npole] > 0, var[:, :npole], np.nan))
        w_std = sig0 * np.sqrt(np.where(var[:, npole:2 * npole] > 0, var[:, npole:2 * npole], np.nan))
    return s_std, w_std


def accept(lam: np.ndarray, lam0: np.ndarray, s_std: np.ndarray, w_std: np.ndarray, converged,
           f_lo: float, f_hi: float) -> np.ndarray:
    """A fitted pole ``lam`` [rad/s] from start ``lam0`` is an estimate when its fit converged, its decay rate stayed
    within 5x of the start, its frequency inside the fitted lines ``f_lo .. f_hi`` [Hz] and it has finite errors."""
    sig, sig0 = -np.asarray(lam).real, np.abs(np.asarray(lam0).real)
    with np.errstate(invalid="ignore"):
        ok = np.asarray(converged) & (sig < 5 * sig0) & (sig > sig0 / 5) & np.isfinite(s_std) & np.isfinite(w_std)
        return ok & (np.asarray(lam).imag >= 2 * np.pi * f_lo) & (np.asarray(lam).imag <= 2 * np.pi * f_hi)


def excess_runs(q: np.ndarray, mean: float, var: float, m: int, nsd: float = 6.0) -> np.ndarray:
    """Starts of the runs of ``m`` consecutive lines whose mean of the statistic ``q`` (independent lines of mean
    ``mean`` and variance ``var`` where the model holds) exceeds ``mean`` by more than ``nsd`` of its standard
    deviation ``sqrt(var / m)``: spectral content the fitted model lacks (empty when ``q`` is shorter than ``m``)."""
    if q.size < m:
        return np.zeros(0, dtype=int)
    run = np.convolve(q, np.ones(m) / m, mode="valid")
    return np.flatnonzero(run > mean + nsd * np.sqrt(var / m))


def line_bins(f: np.ndarray, poles: np.ndarray, fraction: float | None = None) -> np.ndarray:
    """Edges (indices into the lines ``f`` [Hz], resolution ``df``) of bins of adjacent lines over which the
    modal spectrum of ``poles`` [rad/s] changes little: each at most ``fraction`` (:data:`BIN_FRACTION`) of its
    distance to the nearest pole (``sqrt((f - f_r)^2 + (sigma_r / 2 pi)^2)``), at least one line. A bin's mean
    periodogram (matrix) is (complex Wishart) Gamma distributed with as many degrees of freedom as lines, about the
    spectrum at its centre to ``O(fraction^2)``: near a peak every line stays, far from the poles hundreds share one
    bin; the Fisher information lost is ``O(fraction^2 / 12)`` of the whole (an estimate moves by ``O(fraction)``
    of its standard error at most: 0.007 at the default)."""
    fraction = BIN_FRACTION if fraction is None else fraction
    f = np.asarray(f, dtype=float)
    poles = np.atleast_1d(np.asarray(poles, dtype=complex))
    if f.size < 2 or fraction <= 0 or not poles.size:
        return np.arange(f.size + 1)
    df = float(f[1] - f[0])
    f0, hw = poles.imag / (2 * np.pi), np.abs(poles.real) / (2 * np.pi)
    d = f[None, :] - f0[:, None]                      # (poles, lines), in place: the nearest pole's distance
    d *= d
    d += (hw ** 2)[:, None]
    d = np.sqrt(d.min(axis=0))                         # sqrt is monotone: the root of the least square
    width = np.maximum(1.0, np.floor(fraction * d / df))
    s = np.floor(np.concatenate([[0.0], np.cumsum(1.0 / width)]) + 1e-9)   # bin number of each line: a bin of w
    return np.concatenate([[0], np.flatnonzero(np.diff(s[:-1])) + 1, [f.size]])     # lines where the width is w


def misfit_cut(fk, ratio, f0, m: int = 16, nsd: float = 6.0):
    """Sub-slice of the window ``fk`` without its unmodelled peaks, or None when there are none.

    Where the model holds, ``ratio = P / S`` is exponential with mean 1 on every line (independent lines), so
    its mean over ``m`` lines (and the rows) has the standard deviation ``1 / sqrt(m B)``; a run above
    ``1 + nsd`` of those is spectral content the model lacks. The window is cut at the nearest such run on
    each side of the target ``f0`` [Hz] (none is cut when a run covers ``f0``: the target's own peak).
    """
    if ratio is None or ratio.shape[1] < 2 * m:
        return None
    bad = excess_runs(np.mean(ratio, axis=0), 1.0, 1.0 / ratio.shape[0], m, nsd)
    if not bad.size:
        return None
    t = int(np.searchsorted(fk, f0))
    if np.any((bad <= t) & (bad + m > t)):
        return None
    below, above = bad[bad + m <= t], bad[bad > t]
    lo = int(below.max()) + m if below.size else 0
    hi = int(above.min()) if above.size else fk.size
    return slice(lo, hi)
