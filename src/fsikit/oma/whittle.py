"""Maximum-likelihood (Whittle) refinement of poles on raw periodograms with the exact modal spectrum.

The periodogram of a stationary record at its full resolution ``1/T`` has nearly independent
lines, each exponentially distributed about the spectrum ``S(f)``. Whittle's likelihood

    -log L = sum_k [ log S(theta_k) + P_k / S(theta_k) ]

is then the efficient estimator (it reaches the finite-record limit
``std(sigma)/sigma ~ 1/sqrt(sigma T)``).

Spectral model. The sampled response of a linear system under white noise has, for lags
``k >= 1``, the correlation ``R_k = sum_r C_r mu_r^k + conj`` with ``mu_r = exp(lambda_r dt)``
(whatever the output: displacement, velocity or acceleration; the measurement noise and the
input's direct feed-through only change ``R_0``). Its spectrum is therefore exactly

    S(theta) = R_0 + 2 Re sum_r [ C_r g(mu_r) + conj(C_r) g(conj mu_r) ],   g(mu) = mu / (e^{i theta} - mu)

(``theta = omega dt``): the pole-residue model with the conjugate poles, which stays exact at any
damping and any sampling rate. Symmetric Lorentzians (the model of earlier versions) are its
lightly damped limit and are biased by several % at percent-level damping. Near the Nyquist frequency the
sampled model assumes the alias band folded in, which an anti-alias filtered record lacks: there the window is
also fitted with the continuous-time spectrum and the likelier model is kept (``MIRROR_BANDWIDTHS``). Each fit covers
``+- halfwidth`` half-power bandwidths around its target pole, holds every other pole inside
that window (neighbouring modes) and a linear background for the modes outside it (a wider
window pins down the residue from the tails, and so the decay rate from the peak: on the virtual
S15 records +-25 bandwidths scatter 4.4 % against 6.0 % for +-12).

Solver: Fisher scoring (Gauss-Newton for the likelihood) with Levenberg-Marquardt damping,
analytic derivatives of ``S`` in all parameters, batched over periodograms that share the
window and the poles (the per-point table: every channel at once). The inverse Fisher
information ``(sum_k J_k J_k^T / S_k^2)^-1`` gives the standard error of every parameter.
"""

from __future__ import annotations

import numpy as np
import scipy.fft as sfft

from fsikit.oma import fitting, spectra

__all__ = ["periodogram", "fft_lines", "modal_spectrum", "fit_window", "real_residues", "window_lines", "near_nyquist",
           "whittle_poles"]


# A target this close (half-power bandwidths sigma / pi) to its mirror image fs - f is fitted with both the sampled
# and the continuous-time model, and the likelier is kept: right whether or not the record was anti-alias filtered
# (the continuous model with the image as free background, ``model="image"``, is right for both too but costs its
# two parameters: the 4.5 % mode at 0.9 x Nyquist of the 60 %-noise frame scattered 4.2 x the limit with it, 3.2 x
# with the choice and tied residue phases, projections only).
# The sampled model on an anti-alias filtered record: -1.3 % in f at 2.5 bandwidths, -10.5 % in damping at 12,
# -5 % at 25 (tests/oma/test_oma_whittle.py::test_mode_near_nyquist_unbiased).
MIRROR_BANDWIDTHS = 40.0


def near_nyquist(lam: np.ndarray, fs: float) -> np.ndarray:
    """Poles ``lam`` [rad/s] within :data:`MIRROR_BANDWIDTHS` half-power bandwidths ``sigma / pi`` of their mirror
    image ``fs - f`` (sampling frequency ``fs`` [Hz]): where the sampled and the anti-alias filtered record differ."""
    lam = np.asarray(lam, dtype=complex)
    return fs - lam.imag / np.pi <= MIRROR_BANDWIDTHS * np.abs(lam.real) / np.pi


def periodogram(y: np.ndarray, fs: float, workers: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """One-sided periodogram ``(f [Hz], P (channels, nf) [unit^2/Hz])`` at resolution fs/N."""
    y = np.asarray(y, dtype=float)
    n = y.shape[-1]
    Y = sfft.rfft(y - y.mean(axis=-1, keepdims=True), axis=-1, workers=workers)
    return np.arange(Y.shape[-1]) * fs / n, (Y.real ** 2 + Y.imag ** 2) * (2.0 / (fs * n))


def fft_lines(y: np.ndarray, fs: float, keep: np.ndarray, workers: int | None = None, floor: bool = False):
    """The record's DFT lines ``keep`` (indices of the grid ``k fs / N``), channel by channel:
    ``(channels, keep.size)`` complex, scaled so that ``|Y|^2`` is the periodogram of :func:`periodogram`.

    With ``floor=True`` also each channel's noise floor: the 10th percentile of its periodogram
    smoothed over 64 lines, between 2 % and 98 % of the Nyquist frequency (the level between and
    outside the modes; only ratios between channels are used).
    """
    y = np.asarray(y, dtype=float)
    n = y.shape[-1]
    out = np.empty((y.shape[0], keep.size), dtype=complex)
    lev = np.empty(y.shape[0])
    for c in range(y.shape[0]):          # one channel at a time: the full transform is not kept (unless shared)
        Y = spectra.channel_transform(y, c, workers)
        out[c] = Y[keep]
        if floor:
            P = Y.real ** 2 + Y.imag ** 2
            P = P[int(0.02 * P.size):max(int(0.98 * P.size), int(0.02 * P.size) + 1)]
            k = max(1, min(64, P.size // 16))
            sm = P[:P.size // k * k].reshape(-1, k).mean(axis=1) if P.size >= k else P
            lev[c] = max(float(np.percentile(sm, 10)), 1e-300)
    out *= np.sqrt(2.0 / (fs * n))
    return (out, lev * 2.0 / (fs * n)) if floor else out


def _terms(f, fs, th, npole, sig0, om0, deriv: bool, continuous: bool = False, zz=None):
    """Basis of the modal spectrum on lines ``f`` [Hz] and, with ``deriv``, its derivatives in the pole parameters.

    Sampled (default): ``g(mu) = mu / (z - mu)``, ``z = e^{i omega dt}`` (the aliased spectrum of the sampled
    process). ``continuous``: ``g(lambda) = 1 / (i omega - lambda)``, the continuous-time spectrum of the
    same correlation ``sum C_r e^{lambda_r t} + conj`` (a record behind an ideal anti-alias filter).

    The derivatives use ``d g / d mu * mu = g (1 + g)`` (sampled; ``z / (z - mu)^2 * mu``) and ``d g / d lambda =
    g^2`` (continuous): with ``q = g (1 + g)`` (or ``g^2``) of the pole and of its conjugate, ``d mu / du = -sigma
    dt mu`` and ``d mu / dv = i sigma_0 dt mu`` give ``dS/du = -2 sigma dt (a Re(q1 + q2) - b Im(q1 - q2))`` and
    ``dS/dv = -2 sigma_0 dt (a Im(q1 - q2) + b Re(q1 + q2))`` (``a, b`` the residue's real and imaginary parts).
    Arrays are ``(B, np, nk)``: the lines last (contiguous), so every elementwise operation runs along them.
    ``zz``: ``z`` (or ``i omega``) on the lines (:func:`_constants`).
    """
    u, v = th[:, :npole], th[:, npole:2 * npole]
    sig = sig0 * np.exp(u)
    lam = (-sig + 1j * (om0 + v * sig0))[:, :, None]                        # (B, np, 1)
    if continuous:
        zz, mu, dz = 2j * np.pi * f if zz is None else zz, lam, 1.0
        g1, g2 = zz - mu, zz - np.conj(mu)
        np.reciprocal(g1, out=g1)
        np.reciprocal(g2, out=g2)
    else:
        zz, mu, dz = np.exp(2j * np.pi * f / fs) if zz is None else zz, np.exp(lam / fs), 1.0 / fs
        g1, g2 = zz - mu, zz - np.conj(mu)
        np.divide(mu, g1, out=g1)
        np.divide(np.conj(mu), g2, out=g2)
    gs, gd = g1 + g2, g1 - g2
    Ca, Cb = 2 * gs.real, -2 * gd.imag                                      # (B, np, nk)
    if not deriv:
        return Ca, Cb, None
    a, b = th[:, 2 * npole:3 * npole, None], th[:, 3 * npole:4 * npole, None]
    for g in (g1, g2):                                  # q = g (1 + g), or g^2 (continuous), in place
        if continuous:
            g *= g
        else:
            np.add(g, 1.0, out=gs)
            g *= gs
    np.add(g1, g2, out=gs)
    np.subtract(g1, g2, out=gd)
    qa, qb = gs.real, gd.imag
    du = a * qa
    du -= b * qb
    du *= (-2.0 * dz) * sig[:, :, None]
    dv = a * qb
    dv += b * qa
    dv *= (-2.0 * dz) * sig0[:, None]
    return Ca, Cb, [du, dv]


def modal_spectrum(f: np.ndarray, fs: float, lam: np.ndarray, residues: np.ndarray,
                   background: np.ndarray) -> np.ndarray:
    """The exact sampled spectrum of the module docstring on lines ``f`` [Hz]: poles ``lam`` [rad/s],
    complex residues ``C_r`` and ``background = (R_0, d1, ...)`` (``R_0 + d1 x + ...`` over the span of ``f``)."""
    f = np.asarray(f, dtype=float)
    lam = np.atleast_1d(np.asarray(lam, dtype=complex))
    th = np.concatenate([np.zeros(2 * lam.size), np.real(residues), np.imag(residues), np.atleast_1d(background)])[None]
    return _evaluate(f, fs, th, -lam.real, lam.imag)[0]


def _xgrid(f, span=None):
    lo, hi = (f[0], f[-1]) if span is None else span
    return (f - 0.5 * (lo + hi)) / max(0.5 * (hi - lo), 1e-300)


def _tied_phase(th, npole, sig0, om0, tie):
    """Residue phase ``phi = tie arctan(sigma / omega)`` of every pole and its derivatives in ``(u, v)``."""
    sig = sig0 * np.exp(th[:, :npole])
    om = om0 + th[:, npole:2 * npole] * sig0
    x = sig / om
    dphi = tie / (1.0 + x ** 2)
    return tie * np.arctan(x), dphi * x, -dphi * x * sig0 / om


def _fixed_terms(f, fs, th, free, sig0, om0, model):
    """The basis ``(Ca, Cb)`` (B, n_fixed, nk) of the poles a fit holds (``~free``): their ``u, v`` never move, so it
    is computed once per fit (:func:`_evaluate` ``fixed``)."""
    fx, n = np.flatnonzero(~free), free.size
    sub = th[:, np.concatenate([fx, n + fx, 2 * n + fx, 3 * n + fx])]
    return _terms(f, fs, sub, fx.size, sig0[fx], om0[fx], False, model != "sampled")[:2]


def _constants(f, fs, nb, sig0, om0, model, span, free):
    """What :func:`_evaluate` computes alike at every iteration of one fit: the lines' ``z`` (or ``i omega``), the
    background basis and the free and held poles' indices."""
    fi, fx = np.flatnonzero(free), np.flatnonzero(~free)
    n = free.size
    return {"zz": 2j * np.pi * f if model != "sampled" else np.exp(2j * np.pi * f / fs), "fi": fi, "fx": fx,
            "X": _background(f, fs, _xgrid(f, span), nb, sig0, om0, model == "image"),
            "take": np.concatenate([fi, n + fi, 2 * n + fi, 3 * n + fi])}


def _evaluate(f, fs, th, sig0, om0, deriv=False, model="sampled", tie=None, fixed=None, span=None, const=None):
    """Spectrum (B, nk) and, with ``deriv``, its Jacobian (B, params, nk). ``tie`` (a number ``2 p - 1``): every
    residue is ``C_r = A_r exp(i phi_r)`` with the phase of :func:`tied_phase`, ``A_r`` in the slot of ``Re C_r``
    (the slot of ``Im C_r`` unused). ``fixed = (free (n,), Ca, Cb)``: the held poles' basis for these rows
    (:func:`_fixed_terms`); the Jacobian then has the ``u, v`` rows of the free poles only (``2 n_free + 2 n + nb``).
    ``span``: the lines' first and last frequency that normalise the background's ``x`` (default ``f``'s); ``const``:
    :func:`_constants` of these lines (the same values, computed once per fit)."""
    npole = sig0.size
    if const is None:
        const = _constants(f, fs, th.shape[1] - 4 * npole, sig0, om0, model, span,
                           np.ones(npole, dtype=bool) if fixed is None else fixed[0])
    if tie is not None:
        phi, phu, phv = _tied_phase(th, npole, sig0, om0, tie)
        amp, th = th[:, 2 * npole:3 * npole].copy(), th.copy()
        th[:, 2 * npole:3 * npole], th[:, 3 * npole:4 * npole] = amp * np.cos(phi), amp * np.sin(phi)
    fi, fx, nf, B, nk = const["fi"], const["fx"], const["fi"].size, th.shape[0], f.size
    Ca, Cb, d = _terms(f, fs, th if fixed is None else th[:, const["take"]], nf, sig0[fi], om0[fi], deriv,
                       model != "sampled", const["zz"])
    J = np.empty((B, (2 * nf if deriv else 0) + 2 * npole + th.shape[1] - 4 * npole, nk))
    L = J[:, 2 * nf:] if deriv else J            # the linear parameters' basis: Ca, Cb of every pole, background
    L[:, fi], L[:, npole + fi], L[:, 2 * npole:] = Ca, Cb, const["X"]
    if fixed is not None:
        L[:, fx], L[:, npole + fx] = fixed[1], fixed[2]
    S = (th[:, None, 2 * npole:3 * npole] @ L[:, :npole] + th[:, None, 3 * npole:4 * npole] @ L[:, npole:2 * npole])
    S = S[:, 0] + th[:, 4 * npole:] @ const["X"]
    if not deriv:
        return S
    J[:, :nf], J[:, nf:2 * nf] = d
    if tie is not None:
        c, s = np.cos(phi)[:, :, None], np.sin(phi)[:, :, None]
        Ca, Cb = L[:, :npole], L[:, npole:2 * npole]
        turn = (amp[:, :, None] * (c * Cb - s * Ca))[:, fi]
        J[:, :nf] += turn * phu[:, fi, None]
        J[:, nf:2 * nf] += turn * phv[:, fi, None]
        L[:, :npole] = c * Ca + s * Cb
    return S, J


def tied_phase(lam: np.ndarray, kind: int) -> np.ndarray:
    """Phase [rad] of the residue ``C_r`` of a classical mode under a white load: ``(2 p - 1) arctan(sigma / omega)``.

    The correlation of the displacement of one mode, ``R(tau) ~ e^{-sigma tau} (cos omega tau + sigma / omega
    sin omega tau)`` (``tau >= 0``), is ``C e^{lambda tau} + conj`` with ``C ~ 1 - i sigma / omega``; the ``p``-th
    derivative (``p`` = 0, 1, 2: displacement, velocity, acceleration) has ``R_p = (-1)^p R^{(2p)}``, so
    ``C_p = (-1)^p lambda^{2p} C``: phase ``(2 p - 1) arctan(sigma / omega)`` (mod 2 pi). The same ``C`` holds for
    the sampled correlation (``tau = k dt``). Modes whose loads are correlated add, at each pole, the cross terms
    of the other modes, of any phase: they vanish on a projection that nulls those modes.
    """
    lam = np.asarray(lam, dtype=complex)
    return (2 * int(kind) - 1) * np.arctan(np.abs(lam.real) / lam.imag)


def _powers(x, nb):
    """Background basis ``1, x, x^2 ..`` (``nb`` terms, ``(nb, nk)``) on the normalised frequency ``x``."""
    return np.stack([x ** j for j in range(nb)], axis=0)


def _background(f, fs, x, nb, sig0, om0, image):
    """Background basis (``nb`` rows, ``(nb, nk)``): ``1, x, x^2 ..`` and, with ``image``, last the
    continuous-time terms (:func:`_terms`) of the mirror image ``-sigma + i (omega_s - omega)`` of the start
    pole nearest the Nyquist frequency, with a free residue: the alias band folded onto the window when the
    record has one (the sampled process), nothing behind an ideal anti-alias filter; smooth in the window
    (the other images are farther and smoother: the polynomial takes them), its pole is not fitted."""
    if not image:
        return _powers(x, nb)
    k = int(np.argmax(om0))
    Ca, Cb, _ = _terms(f, fs, np.zeros((1, 4)), 1, sig0[k:k + 1], 2 * np.pi * fs - om0[k:k + 1], False, True)
    return np.concatenate([_powers(x, nb - 2), Ca[0], Cb[0]], axis=0)


def _init_linear(f, fs, P, sig0, om0, nb, lin_cols, model="sampled", tie=None, span=None, rw=None):
    """Residues and background for the start poles: iteratively re-weighted least squares on ``P``
    (only the linear parameters ``lin_cols``, indices from ``2 npole``; the others stay 0; ``rw``: the square
    roots of the lines in each bin of ``f``, default 1)."""
    B, nk = P.shape
    npole = sig0.size
    th = np.zeros((B, 4 * npole + nb))
    Ca, Cb, _ = _terms(f, fs, th, npole, sig0, om0, False, model != "sampled")
    if tie is not None:
        phi = _tied_phase(th, npole, sig0, om0, tie)[0][:, :, None]
        Ca = np.cos(phi) * Ca + np.sin(phi) * Cb
    X = _background(f, fs, _xgrid(f, span), nb, sig0, om0, model == "image")
    C = np.concatenate([Ca, Cb, np.broadcast_to(X, (B,) + X.shape)], axis=1)[:, lin_cols - 2 * npole]   # (B, L, nk)
    pm = P.mean(axis=1, keepdims=True) if rw is None else (P @ rw ** 2 / np.sum(rw ** 2))[:, None]
    rw = np.ones(nk) if rw is None else rw
    W = np.broadcast_to(rw, (B, nk))
    for _ in range(3):
        A = C * W[:, None, :]
        sc = np.sqrt(np.sum(A ** 2, axis=2, keepdims=True)) + 1e-300
        A = A / sc
        G = A @ A.transpose(0, 2, 1) + 1e-12 * np.eye(A.shape[1])
        lin = np.linalg.solve(G, A @ (P * W)[:, :, None])[:, :, 0] / sc[:, :, 0]
        S = (lin[:, None, :] @ C)[:, 0]
        W = rw / np.maximum(S, 0.05 * pm)
    lin[:, int(np.flatnonzero(lin_cols == 4 * npole)[0])] += np.maximum(0.0, 0.05 * pm[:, 0] - S.min(axis=1))
    th[:, lin_cols] = lin                                                     # (R_0 raised: S > 0 everywhere)
    return th


def fit_window(f: np.ndarray, P: np.ndarray, fs: float, lam0: np.ndarray, background: int = 2,
               max_iter: int = 100, free: np.ndarray | None = None, diag: dict | None = None,
               model: str = "sampled", real: np.ndarray | None = None, init: np.ndarray | None = None,
               kind: int | None = None, edges: np.ndarray | None = None):
    """Whittle fit of the modal spectrum with poles ``lam0`` [rad/s] to periodograms ``P (B, nk)`` on lines ``f``.

    ``free`` (n,) marks the poles that are fitted (default all); the others keep ``lam0`` (their
    residues are still fitted: a neighbouring mode whose peak the window only touches). ``real`` (n,)
    marks the poles whose residue is held real (``Im C_r = 0``, see :func:`real_residues`).
    Returns ``(lam (B, n), sigma_std (B, n), omega_std (B, n), converged (B,))`` with the
    Fisher-information standard errors [1/s, rad/s] (NaN for the fixed poles). A ``diag`` dict receives
    ``ratio = P / S`` of the final model (B, nk): exponential with mean 1 on every line if the model holds, and
    ``nll`` (B,), the negative log-likelihood of ``P / mean(P)``. ``model``: ``"sampled"`` (the aliased spectrum
    of the module docstring), ``"continuous"`` (the continuous-time spectrum, :func:`_terms`: a record behind an
    ideal anti-alias filter) or ``"image"`` (continuous, plus the mirror image of the pole nearest Nyquist as free
    background, :func:`_background`: right for both). ``init`` (B, 4 n + nb): a start for the parameters (``diag``
    receives the final ones as ``theta``) instead of the linear least-squares one. ``kind`` (0, 1, 2): every
    residue's phase is tied to its pole for a displacement, velocity or acceleration response
    (:func:`tied_phase`; one real amplitude per pole, ``real`` ignored). ``edges``
    (:func:`fsikit.oma.fitting.line_bins`): the likelihood of the bins' mean periodograms (Gamma with as many degrees
    of freedom as lines) at their centres; ``ratio`` and ``nll`` are still those of every line.
    """
    P = np.atleast_2d(np.asarray(P, dtype=float))
    lam0 = np.atleast_1d(np.asarray(lam0, dtype=complex))
    sig0, om0 = np.abs(lam0.real), lam0.imag
    n = lam0.size
    scale = P.mean(axis=1, keepdims=True)
    Pn = P / scale
    lines, span, rw = (f, Pn), (f[0], f[-1]), None
    if edges is not None and edges.size - 1 < f.size:
        m = np.diff(edges).astype(float)
        f, Pn, rw = np.add.reduceat(f, edges[:-1]) / m, np.add.reduceat(Pn, edges[:-1], axis=1) / m, np.sqrt(m)
    real = np.zeros(n, dtype=bool) if real is None else np.asarray(real, dtype=bool)
    tie = None if kind is None else 2.0 * int(kind) - 1.0
    if tie is not None:
        real = np.ones(n, dtype=bool)           # one real amplitude per pole, its phase tied to the pole
    nb = background + (2 if model == "image" else 0)
    lin_cols = np.concatenate([np.arange(2 * n, 3 * n), 3 * n + np.flatnonzero(~real), np.arange(4 * n, 4 * n + nb)])
    th = (_init_linear(f, fs, Pn, sig0, om0, nb, lin_cols, model, tie, span, rw) if init is None
          else np.array(init, dtype=float))
    free = np.ones(n, dtype=bool) if free is None else np.asarray(free, dtype=bool)
    cols = np.concatenate([np.flatnonzero(free), n + np.flatnonzero(free), lin_cols])
    bad = None if init is None else ~np.all(_evaluate(f, fs, th, sig0, om0, model=model, tie=tie, span=span) > 0, 1)
    if bad is not None and bad.any():               # a start off the model's positive cone: the linear one
        th[bad] = _init_linear(f, fs, Pn[bad], sig0, om0, nb, lin_cols, model, tie, span, rw)
    held = _fixed_terms(f, fs, th, free, sig0, om0, model) if not free.all() else None
    const = _constants(f, fs, nb, sig0, om0, model, span, free)
    nf = int(free.sum())
    jcols = cols if held is None else np.concatenate([np.arange(2 * nf), lin_cols - 2 * n + 2 * nf])

    fixed, nll_of, score_of = _objective(f, fs, Pn, rw, sig0, om0, (model, tie, span), const, held, free, jcols)
    th, nll, converged = fitting.minimise(nll_of, score_of, th, cols, n, max_iter, stall_rel=1e-6)
    if diag is not None:
        S = _evaluate(lines[0], fs, th, sig0, om0, model=model, tie=tie, span=span,
                      fixed=fixed(np.arange(th.shape[0])) if rw is None else None)
        diag["ratio"], diag["theta"] = lines[1] / S, th
        diag["nll"] = nll if rw is None else _nll(S, lines[1])
    F = score_of(th, np.arange(th.shape[0]))[1]
    sig = sig0 * np.exp(th[:, :n])
    om = om0 + th[:, n:2 * n] * sig0
    s_std, w_std = fitting.pole_stds(F, cols, th.shape[1], sig, sig0, n)
    return -sig + 1j * om, s_std, w_std, converged


def _objective(f, fs, Pn, rw, sig0, om0, how, const, held, free, jcols):
    """:func:`fit_window`'s ``(fixed, nll_of, score_of)``; ``nll_of`` keeps ``S`` and its Jacobian for the score."""
    model, tie, span = how
    cache: dict = {}

    def fixed(rows):            # rows: sorted distinct rows of the batch (all of them: no copy)
        if held is None:
            return None
        return (free, held[0], held[1]) if len(rows) == Pn.shape[0] else (free, held[0][rows], held[1][rows])

    def spectrum(theta, rows):
        return _evaluate(f, fs, theta, sig0, om0, True, model, tie, fixed(rows), span, const)

    def nll_of(theta, rows):
        St, Jt = spectrum(theta, rows)
        cache.update(theta=np.array(theta), rows=np.array(rows), S=St, J=Jt)
        return _nll(St, Pn if len(rows) == Pn.shape[0] else Pn[rows], rw)

    def score_of(theta, rows):
        c, St = cache, None
        k = np.minimum(np.searchsorted(c["rows"], rows), c["rows"].size - 1) if c else None
        if k is not None and (c["rows"][k] == rows).all() and (c["theta"][k] == theta).all():
            St, Jt = (c["S"], c["J"]) if k.size == c["rows"].size else (c["S"][k], c["J"][k])
        c.clear()                                       # Jt is scaled in place below
        if St is None:
            St, Jt = spectrum(theta, rows)
        Wj = Jt if jcols.size == Jt.shape[1] else Jt[:, jcols]                  # (k, m, nk), then / S in place
        Wj /= St[:, None, :] if rw is None else St[:, None, :] / rw
        r = (St - Pn[rows]) / St if rw is None else (St - Pn[rows]) / St * rw
        return (Wj @ r[:, :, None])[:, :, 0], Wj @ Wj.transpose(0, 2, 1)

    return fixed, nll_of, score_of


def _nll(S, Pn, rw=None):
    """Whittle negative log-likelihood of each row of ``Pn`` (B, nk) under the spectra ``S`` (``inf`` where a line
    has ``S <= 0``); ``rw``: square roots of the lines in each bin (the bins' mean periodograms)."""
    pos = S.min(axis=1) > 0
    Ss = S if pos.all() else np.where(S > 0, S, 1.0)
    t = np.log(Ss)
    t += Pn / Ss
    return np.where(pos, np.sum(t, axis=1) if rw is None else t @ rw ** 2, np.inf)


def real_residues(lam: np.ndarray, T: float, tol: float = 0.1) -> np.ndarray:
    """Poles ``lam`` [rad/s] whose residue the fit holds real on a record of ``T`` [s]: ``Im C_r = 0``.

    The imaginary part of an isolated mode's residue (the dispersive, antisymmetric part of its peak)
    is ``O(zeta) Re C_r`` for displacement, velocity and acceleration alike (the conjugate pole; a
    white load), and it moves the fitted frequency by ``O(zeta^2 omega)``. Fitted free, it costs
    efficiency: +7 % in the frequency's Fisher error on the virtual S15 records (zeta 3.5e-5), 2.86e-6
    against 2.67e-6 relative. Held at 0, it biases the frequency by ``16.5 zeta^(3/2) sqrt(omega T)`` of its
    Fisher error (measured on the exact displacement and acceleration spectra of the module docstring,
    zeta 2e-3 .. 0.02); a residue is held real where that is below ``tol`` (0.1: zeta^(3/2) sqrt(omega T)
    <= 0.006, i.e. only very lightly damped modes: S15's are at 0.09 of the bound, a 0.6 % mode at
    0.75 Hz over 1200 s at 6x it).
    """
    lam = np.asarray(lam, dtype=complex)
    w = np.abs(lam)
    z = np.abs(lam.real) / np.maximum(w, 1e-300)
    return 16.5 * z ** 1.5 * np.sqrt(w * T) <= tol


def window_lines(f: np.ndarray, lam: complex, halfwidth: float, limits=None, others=()) -> slice:
    """Lines of the sorted grid ``f`` [Hz] within ``halfwidth`` half-power bandwidths (``2 sigma``) of ``lam``,
    but not beyond the nearest of the ``others`` poles on either side (their peaks close the window)."""
    w0, bw = lam.imag / (2 * np.pi), halfwidth * abs(lam.real) / np.pi
    lo, hi = w0 - bw, w0 + bw
    fo = np.asarray([o.imag / (2 * np.pi) for o in others if o != lam])
    if fo.size:
        lo = max(lo, fo[fo < w0].max(initial=-np.inf))
        hi = min(hi, fo[fo > w0].min(initial=np.inf))
    if limits is not None:
        lo, hi = max(lo, limits[0]), min(hi, limits[1])
    return slice(int(np.searchsorted(f, max(lo, 1e-300))), int(np.searchsorted(f, hi, side="right")))


def whittle_poles(f: np.ndarray, P: np.ndarray, lam0: np.ndarray, fs: float, halfwidth: float = 25.0,
                  limits: tuple[float, float] | None = None, targets=None, background: int = 2,
                  own_rows: bool = False, passes: int = 2, hold: np.ndarray | None = None,
                  kind: int | None = None, joint: bool | None = None, diag: dict | None = None,
                  bin_fraction: float | None = None):
    """Refine poles ``lam0`` [rad/s] (window-free, i.e. corrected) on periodograms ``P`` ((B,) nf) on lines ``f``.

    One fit per target pole (default all) over its window (``+- halfwidth`` half-power bandwidths,
    inside ``limits`` [Hz] if given, closed by the peaks of the neighbouring poles), with every pole
    of ``lam0`` within 3 bandwidths of the window (the neighbours' poles fixed, their residues
    fitted), all rows of ``P`` in one batch (``own_rows``: row ``r`` of ``P`` belongs to pole ``r``
    only, e.g. its projection of the channels). Returns ``(lam, sigma_std,
    omega_std, ok)``, each ``(B, n)``: a fit is not ok (start kept, NaN errors) when the window holds
    too few lines, it did not converge, or the decay rate ended more than 5x away from its start or
    the frequency outside the window. With ``passes`` > 1 the first pass fixes the neighbours' poles
    at their starts and the last one fits them too, from the previous pass's estimates (a good start
    for every pole, and a Fisher error that includes the neighbours' uncertainty). ``hold (n, n)``:
    ``hold[r, s]`` keeps neighbour ``s`` fixed in the fit of ``r`` in every pass (a neighbour the rows of
    ``r`` do not see, e.g. nulled by a modal filter: its pole is not identifiable there, and its peak
    does not close the window: it stays in the model with its pole at the previous pass's estimate).
    ``kind`` (0, 1, 2): the residues' phases are tied to their poles (:func:`tied_phase`) for a displacement,
    velocity or acceleration response. ``joint`` (default ``passes > 1``): the last pass fits the neighbours'
    poles too. A ``diag`` dict receives ``nll`` (B, n), each target's negative log-likelihood in its window (NaN
    where not fitted), ``lines`` (n, 2), the first and past-the-last line of each target's window (-1: none:
    likelihoods compare between models on the same lines only) and ``phases`` (n,), the residue phases a tie
    would fix in each window (its poles whose residue is not held real). ``bin_fraction``: the likelihood's bins of
    lines (:func:`fsikit.oma.fitting.line_bins`, default its ``BIN_FRACTION``; 0: every line).
    """
    lam0 = np.atleast_1d(np.asarray(lam0, dtype=complex))
    hold = np.zeros((lam0.size, lam0.size), dtype=bool) if hold is None else np.asarray(hold, dtype=bool)
    joint = passes > 1 if joint is None else bool(joint)
    if passes > 1:
        lam0 = _first_pass(f, np.atleast_2d(P), lam0, fs, (halfwidth, limits, background, own_rows, bin_fraction),
                           targets, passes - 1, hold, kind)
    f = np.asarray(f, dtype=float)
    P = np.atleast_2d(np.asarray(P, dtype=float))
    lam0 = np.atleast_1d(np.asarray(lam0, dtype=complex))
    B, n = P.shape[0], lam0.size
    out, s_std, w_std = np.broadcast_to(lam0, (B, n)).copy(), np.full((B, n), np.nan), np.full((B, n), np.nan)
    good, nll, span, phases = np.zeros((B, n), bool), np.full((B, n), np.nan), np.full((n, 2), -1), np.zeros(n, int)
    for r0 in (range(n) if targets is None else targets):
        sl = window_lines(f, lam0[r0], halfwidth, limits, lam0[~hold[r0]])
        rows = np.array([r0]) if own_rows else np.arange(B)
        fit = (fs, lam0, r0, background, joint, hold[r0], kind, bin_fraction)
        res = _fit_target(f[sl], P[rows, sl], *fit, want=diag is not None or hold[r0].any())
        if res is not None and hold[r0].any():
            cut = fitting.misfit_cut(f[sl], res[2], lam0[r0].imag / (2 * np.pi))
            if cut is not None:         # an unmodelled peak (an undetected mode) in the opened window: leave it out
                sl = slice(sl.start + cut.start, sl.start + cut.stop)
                res = _fit_target(f[sl], P[rows, sl], *fit, want=diag is not None)
        if res is None:
            continue
        fk, (lam, ss, ws, conv), k = f[sl], res[0], res[1]
        nll[rows, r0], span[r0], phases[r0] = res[3], (sl.start, sl.stop), res[4]
        ok = fitting.accept(lam[:, k], lam0[r0], ss[:, k], ws[:, k], conv, fk[0], fk[-1])
        out[rows[ok], r0], s_std[rows[ok], r0], w_std[rows[ok], r0] = lam[ok, k], ss[ok, k], ws[ok, k]
        good[rows, r0] = ok
    if diag is not None:
        diag["nll"], diag["lines"], diag["phases"] = nll, span, phases
    return out, s_std, w_std, good


def _first_pass(f, P, lam0, fs, common, targets, passes, hold, kind):
    """The start of :func:`whittle_poles`' next pass: each pole's estimate from the first row whose fit was ok in
    the previous pass (``lam0`` where none). Rows that every target shares (not ``own_rows``) are independent fits:
    with a single previous pass, rows 0, 1, 2 are fitted one by one, each only for the targets the rows before it
    missed, then the others."""
    halfwidth, limits, background, own_rows, bin_fraction = common
    tg = np.arange(lam0.size) if targets is None else np.asarray(targets, dtype=int)
    B = P.shape[0]
    chunks = [np.arange(B)] if own_rows or passes > 1 else [np.arange(k, k + 1) for k in range(min(B, 3))] + [
        np.arange(3, B)]
    best = lam0.copy()
    for rows in chunks:
        if rows.size and tg.size:
            lam, _, _, good = whittle_poles(f, P[rows], lam0, fs, halfwidth, limits, tg, background, own_rows,
                                            passes, hold, kind, bin_fraction=bin_fraction)
            ok = good.any(axis=0)
            best[ok] = lam[np.argmax(good, axis=0), np.arange(lam0.size)][ok]
            tg = tg[~ok[tg]]
    return best


def _fit_target(fk, P, fs, lam0, r0, background, joint, hold_r, kind=None, bin_fraction=None, want=True):
    """One window's fit for target ``r0``: ``((lam, s, w, conv), k, ratio, nll, phases)`` (``k`` its column,
    ``phases`` its poles whose residue is not held real) or None (``want=False``: ``ratio`` None, ``nll`` NaN).

    Near the Nyquist frequency (``MIRROR_BANDWIDTHS``) the sampled and the continuous-time model are both fitted
    and each row keeps the likelier (same lines, same parameters): a sampled record or an anti-alias filtered one."""
    if fk.size < 12:
        return None
    near = np.abs(lam0.real) * 6
    inside = np.union1d(np.flatnonzero((lam0.imag >= 2 * np.pi * fk[0] - near)
                                       & (lam0.imag <= 2 * np.pi * fk[-1] + near)), [r0])
    if fk.size < 8 * (4 * inside.size + background):
        return None
    fi = lam0[inside].imag / (2 * np.pi)
    seen = (fi >= fk[0]) & (fi <= fk[-1])          # a neighbour's pole is fitted only with its peak inside
    free = (inside == r0) | (joint & ~hold_r[inside] & seen)
    real = real_residues(lam0[inside], 1.0 / (fk[1] - fk[0]))
    edges = fitting.line_bins(fk, lam0[inside], bin_fraction)
    best: list | None = None
    models = ("sampled", "continuous") if near_nyquist(lam0[r0], fs) else ("sampled",)
    for model in models:
        diag: dict | None = {} if want or len(models) > 1 else None
        fit = fit_window(fk, P, fs, lam0[inside], background, free=free, diag=diag, model=model, real=real,
                         kind=kind, edges=edges)
        if best is None or diag is None:
            best = [fit, None, np.full(P.shape[0], np.nan)] if diag is None else [fit, diag["ratio"], diag["nll"]]
            continue
        better = diag["nll"] < best[2]        # the model the record follows (sampled, or anti-alias filtered)
        best[0] = tuple(np.where(better[:, None] if o.ndim == 2 else better, o, b) for o, b in zip(fit, best[0]))
        best[1] = np.where(better[:, None], diag["ratio"], best[1])
        best[2] = np.where(better, diag["nll"], best[2])
    assert best is not None                   # the "sampled" model is always fitted
    return best[0], int(np.flatnonzero(inside == r0)[0]), best[1], best[2], int(np.count_nonzero(~real))


def significance(f: np.ndarray, P: np.ndarray, lam: np.ndarray, fs: float, halfwidth: float = 25.0,
                 limits: tuple[float, float] | None = None, hold: np.ndarray | None = None,
                 background: int = 2, kind: int | None = None, test: np.ndarray | None = None) -> np.ndarray:
    """Likelihood-ratio statistic of every pole of ``lam`` [rad/s] in its own Whittle window: ``(n,)``.

    Row ``r`` of ``P`` (``(n, nf)`` on lines ``f`` [Hz]) is pole ``r``'s periodogram (its projection of the
    channels); its window is that of :func:`whittle_poles` but not closed by the other poles' peaks (they are
    fitted: do they explain the window without pole ``r``?). ``2 (NLL_without - NLL_with)``: the Whittle negative
    log-likelihoods of the window's modal model (residues and background fitted, and the poles of the other
    modes with their peak in the window) without and with pole ``r`` (held at ``lam[r]``, the fit with it
    started from the fit without it, so the statistic is >= 0). If the pole is not in the record (only noise and
    the other poles' peaks) the statistic is asymptotically chi-square (Wilks) with the degrees of freedom of its
    residue, 1-2, or, the pole's place being chosen as the best one, up to 3-4
    (:func:`fsikit.oma.identify.significant`). ``inf``: window too short to test, a fit failed, or
    a neighbour fitted without pole ``r`` moved within one decay rate of it (took its peak: the same mode). Near
    the Nyquist frequency both likelihoods are the better of the sampled and the continuous-time model (as in the
    fit; a pole alone in its window there is tested against the background alone). ``test`` (n,): the poles tested
    (default all; each pole's test is its own: the others are ``inf``, untested).
    """
    lam = np.atleast_1d(np.asarray(lam, dtype=complex))
    n, out = lam.size, np.full(lam.size, np.inf)
    hold = np.zeros((n, n), dtype=bool) if hold is None else np.asarray(hold, dtype=bool)
    for r in (range(n) if test is None else np.flatnonzero(test)):
        sl = window_lines(f, lam[r], halfwidth, limits)       # not closed by the neighbours' peaks: fitted with
        fk = f[sl]
        if fk.size < 12:
            continue
        near = np.abs(lam.real) * 6
        inside = np.union1d(np.flatnonzero((lam.imag >= 2 * np.pi * fk[0] - near)
                                           & (lam.imag <= 2 * np.pi * fk[-1] + near)), [r])
        pairs = [_without_with(fk, P[r:r + 1, sl], fs, lam, r, inside, hold[r], background, model, kind)
                 for model in (("sampled", "continuous") if near_nyquist(lam[r], fs) else ("sampled",))]
        nll = [min(p[j] for p in pairs) for j in (0, 1)] if all(len(p) == 2 for p in pairs) else [np.nan]
        out[r] = 2.0 * (nll[0] - nll[1]) if len(nll) == 2 and np.all(np.isfinite(nll)) else np.inf
    return out


def _without_with(fk, P, fs, lam, r, inside, hold_r, background, model, kind):
    """Negative log-likelihoods of the window's model without and with pole ``r`` (``[nan]``: a neighbour fitted
    without it moved onto it)."""
    nll, init = [], None
    edges = fitting.line_bins(fk, lam[inside])      # the same bins with and without pole r
    for sub in (inside[inside != r], inside):       # without, then with pole r started from the fit without
        d: dict = {}
        fi = lam[sub].imag / (2 * np.pi)            # the other poles with their peak in the window are fitted
        free = (sub != r) & ~hold_r[sub] & (fi >= fk[0]) & (fi <= fk[-1])
        moved = fit_window(fk, P, fs, lam[sub], background, free=free, diag=d, model=model, init=init,
                           real=real_residues(lam[sub], 1.0 / (fk[1] - fk[0])), kind=kind, edges=edges)[0][0]
        if init is None and np.any(np.abs(moved - lam[r]) < np.maximum(-moved.real, -lam[r].real)):
            return [np.nan]             # a neighbour moved onto pole r (the same mode): no model without it
        nll.append(float(d["nll"][0]))
        k = int(np.searchsorted(sub, r))            # pole r's column in the model with it: zero residue
        th = d["theta"]
        init = np.insert(th[:, :4 * sub.size].reshape(1, 4, sub.size), k, 0.0, axis=2).reshape(1, -1)
        init = np.concatenate([init, th[:, 4 * sub.size:]], axis=1)
    return nll
