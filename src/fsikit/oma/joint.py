"""Whittle maximum likelihood on the periodogram matrix of all channels, with the modal model of the spectrum.

The DFT vectors ``Y_k`` of a stationary Gaussian record at its resolution ``1/T`` are nearly independent,
complex Gaussian with the spectral matrix ``S(omega_k)`` as covariance (scaled as
:func:`fsikit.oma.whittle.periodogram`: ``E |Y_k|^2 = S``), so Whittle's likelihood of every channel at once is

    -log L = sum_k [ log det S_k + Y_k^H S_k^-1 Y_k ].

Model: classical (real) modes under uncorrelated white modal loads, seen through white or smooth noise,

    S(omega) = sum_r psi_r psi_r^T s_r(omega) + B + diag(b x),
    s_r(omega) = omega^{2p} / |(i omega - lambda_r)(i omega - conj lambda_r)|^2 / s_r0

(``p`` = 0, 1, 2 for a displacement, velocity or acceleration response, ``s_r0`` the start pole's peak
value; the shape ``psi_r`` carries the mode's amplitude). The background is a constant symmetric matrix ``B``
(the noise, and the modes outside the fitted lines: their tails, for an acceleration the constant
``psi psi^T`` of every mode far below) with a slope ``b`` of each channel's noise over the lines (``x``
normalised to -1 .. 1). ``aliased=True`` sums ``s_r`` over the images ``omega + m omega_s``, ``|m| <=`` :data:`ALIASES`
(the sampled process without an anti-alias filter; displacement and velocity only). This is the model of the
records' Cramer-Rao bound: a scalar projection of the channels (:mod:`fsikit.oma.whittle` on a modal filter)
reaches it for an isolated mode, but loses what the other channels know about the noise where modes overlap
(on the 60 %-noise frame: 4.5 % modes at 2.0-2.2 x the finite-record limit against a bound of 1.5).

Modes are fitted in clusters: those whose ``+- halfwidth`` half-power bandwidth windows overlap share one
fit over the union of their windows (their poles, shapes and the channels' noise free); Fisher scoring with
Levenberg-Marquardt damping, analytic derivatives, batched over lines. The inverse Fisher information gives
every pole's standard error with the shapes and the noise free. Cost per iteration ``lines x params^2 x
channels^2``: used up to :data:`MAX_CHANNELS` channels.
"""

from __future__ import annotations

import numpy as np

from fsikit.oma import fitting, whittle
from fsikit.oma.jointmodel import ALIASES, SpectralModel, modal

__all__ = ["MAX_CHANNELS", "ALIASES", "BIN_FRACTION", "bins", "clusters", "fit_cluster", "fit_matrix", "refine",
           "misfit"]

MAX_CHANNELS = 12
BIN_FRACTION = 0.05
NLL_TOL = 1e-3          # converged when a step lowers -log L by less (the poles then move < 0.05 of their std)
QUICK_ITER = 6          # iterations of each response's fit when the likeliest response is chosen
_CHUNK = 4096


def clusters(lam: np.ndarray, halfwidth: float, limits: tuple[float, float]) -> list[tuple[float, float, list]]:
    """Modes ``lam`` [rad/s] whose windows (``+- halfwidth`` half-power bandwidths ``sigma / pi`` [Hz], inside
    ``limits``) overlap: ``[(lo, hi, members)]`` [Hz], in frequency order."""
    f0, bw = lam.imag / (2 * np.pi), halfwidth * np.abs(lam.real) / np.pi
    lo, hi = np.maximum(f0 - bw, limits[0]), np.minimum(f0 + bw, limits[1])
    out: list = []
    for r in np.argsort(f0):
        if out and lo[r] <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], hi[r]), out[-1][2] + [int(r)])
        else:
            out.append((float(lo[r]), float(hi[r]), [int(r)]))
    return out


def bins(f: np.ndarray, poles: np.ndarray, fraction: float | None = None) -> np.ndarray:
    """Edges (indices into the lines ``f`` [Hz], resolution ``df``) of bins of adjacent lines over which the
    modal spectrum of ``poles`` [rad/s] changes little: each at most ``fraction`` (:data:`BIN_FRACTION`) of its
    distance to the nearest pole (``sqrt((f - f_r)^2 + (sigma_r / 2 pi)^2)``), at least one line. A bin's mean
    periodogram matrix is complex Wishart with as many degrees of freedom as lines, about the spectrum at its
    centre to ``O(fraction^2)``: near a peak every line stays, far from the poles hundreds share one bin."""
    fraction = BIN_FRACTION if fraction is None else fraction
    f = np.asarray(f, dtype=float)
    if f.size < 2 or fraction <= 0:
        return np.arange(f.size + 1)
    df = float(f[1] - f[0])
    f0, hw = poles.imag / (2 * np.pi), np.abs(poles.real) / (2 * np.pi)
    d = np.min(np.sqrt((f[:, None] - f0[None]) ** 2 + hw[None] ** 2), axis=1)
    width = np.maximum(1, np.floor(fraction * d / df)).astype(int)
    edges, k = [0], 0
    while k < f.size:
        w = int(width[k])
        k += int(min(w, width[k:k + w].min()))
        edges.append(min(k, f.size))
    return np.array(edges)


def _factors(S):
    """``(L, L^-1, S^-1)`` of the symmetric positive-definite ``S (K, c, c)``, ``S = L L^T``: the triangular inverse
    by forward substitution, row by row over every line at once (at 10 channels a third of the batched LU inverse's
    time); LinAlgError off the positive-definite cone."""
    L = np.linalg.cholesky(S)
    Li = _triangular_inverse(L)
    return L, Li, Li.transpose(0, 2, 1) @ Li


def _triangular_inverse(L):
    """``L^-1`` of the lower-triangular ``L (K, c, c)`` (:func:`_factors`)."""
    d = 1.0 / np.diagonal(L, axis1=1, axis2=2)
    Li = np.zeros_like(L)
    for i in range(L.shape[-1]):                  # channels, not lines: row i of L^-1 from the rows above
        Li[:, i, :i] = -np.einsum("kj,kjm->km", L[:, i, :i], Li[:, :i, :i]) * d[:, i, None]
        Li[:, i, i] = d[:, i]
    return Li


def _nll(model, th, I):
    """Negative log-likelihood (``inf`` off the positive-definite cone). Each chunk's Cholesky factor and ``S^-1``
    are kept for the score of the same parameters (:func:`_inverses`: a kept step's score follows its likelihood;
    ``S^-1`` the LU inverse, as the fits' paths have been: a fit on the edge of converging takes another path with
    the rounding of another inverse)."""
    total, inverses = 0.0, []
    for k0 in range(0, I.shape[0], _CHUNK):
        sl = slice(k0, k0 + _CHUNK)
        S = model.spectra(th, sl, False)
        try:
            L = np.linalg.cholesky(S)
        except np.linalg.LinAlgError:
            return np.inf
        m = model.m[sl]
        total += 2 * np.sum(m[:, None] * np.log(np.diagonal(L, axis1=1, axis2=2)))
        inverses.append((L, np.linalg.inv(S)))
        total += np.sum(m[:, None, None] * inverses[-1][1] * I[sl])
    model.memo = {**dict(list(model.memo.items())[-1:]), (th.tobytes(), id(I)): inverses}
    return float(total)


def _inverses(model, th, I):
    """``(L, S^-1)`` on every chunk of the lines: those :func:`_nll` kept for ``th``, else computed."""
    kept = model.memo.get((th.tobytes(), id(I)))
    if kept is not None:
        return kept
    out = []
    for k0 in range(0, I.shape[0], _CHUNK):
        S = model.spectra(th, slice(k0, k0 + _CHUNK), False)
        out.append((np.linalg.cholesky(S), np.linalg.inv(S)))
    return out


def misfit(model, th, I, scales=(16, 128, 1024), nsd: float = 6.0) -> bool:
    """Whether the fitted model misses spectral content (an undetected mode, a wrong response kind).

    Where the model holds, ``q_k = Y_k^H S_k^-1 Y_k`` is Gamma(c, 1) on every line (mean ``c``, variance ``c``),
    so its mean over ``m`` consecutive lines has the std ``sqrt(c / m)``; a run more than ``nsd`` of those above
    ``c``, at any of the ``scales``, is content the model lacks."""
    q = np.concatenate([np.einsum("kab,kba->k", _inverse(model.spectra(th, slice(k0, k0 + _CHUNK), False)),
                                  I[k0:k0 + _CHUNK]) for k0 in range(0, I.shape[0], _CHUNK)])
    return any(fitting.excess_runs(q, model.c, model.c, m, nsd).size for m in scales)


def _inverse(S):
    """``S^-1`` (:func:`_factors`; the LU inverse off the positive-definite cone)."""
    try:
        return _factors(S)[2]
    except np.linalg.LinAlgError:
        return np.linalg.inv(S)


def _score(model, th, I):
    """Gradient ``(P,)`` and Fisher information ``(P, P)`` of the negative log-likelihood,
    ``g_i = sum_k tr(G_k dS_i)``, ``G = m (S^-1 - S^-1 I S^-1)``, and ``F_ij = sum_k m tr(S^-1 dS_i S^-1 dS_j)``,
    from the structure of ``dS`` (never formed): the poles and the outside amplitudes move ``c_i(k) v v^T`` (``v``
    a shape), a shape component ``s_r (e_a psi_r^T + psi_r e_a^T)``, the background ``E_ab + E_ba`` (``E_aa``; the
    slopes ``x E_aa``), so every trace is a product of ``S^-1``, ``w_j = S^-1 v_j`` and ``alpha = V S^-1 V^T``
    (``lines x (modes channels)^2`` per evaluation instead of ``lines x params^2 x channels^2``)."""
    n, c, no, o = model.n, model.c, model.no, model.off
    psi, q = model.split(th)[2:4]
    sig, om = model.poles(th)
    vec = np.concatenate([psi, model.dir_out]) if no else psi                  # (nv, c): the shapes
    jv = np.concatenate([np.arange(n), np.arange(n), n + np.arange(no)]).astype(int)    # each type-1 param's vector
    i1 = np.concatenate([np.arange(o[0], o[2]), np.arange(o[3], o[4])]).astype(int)
    i2, iE = np.arange(o[2], o[3]), np.arange(o[4], o[6])
    ia = np.concatenate([model.iu[0], np.arange(c)])
    ib = np.concatenate([model.iu[1], np.arange(c)])
    nB = model.iu[0].size
    fE = np.where(ia == ib, 1.0, 2.0)
    gE = np.where(ia == ib, 0.5, 1.0)
    g, F = np.zeros(model.size), np.zeros((model.size, model.size))
    for k0, (_, Si) in zip(range(0, I.shape[0], _CHUNK), _inverses(model, th, I)):
        sl = slice(k0, k0 + _CHUNK)
        m = model.m[sl]
        G = (Si - Si @ I[sl] @ Si) * m[:, None, None]
        s, dsig, dom = (t * model.norm for t in modal(model.w[sl], model.fs, sig, om, model.p, model.aliased))
        K = s.shape[0]
        coef = np.concatenate([dsig * sig, dom * model.sig0] + ([model.s_out[sl]] if no else []), axis=1)
        eE = np.concatenate([np.ones((K, nB)), np.repeat(model.x[sl, None], c, axis=1)], axis=1)   # (K, nE)
        w = Si @ vec.T                                                          # (K, c, nv): w_j = S^-1 v_j
        alpha = vec @ w                                                         # (K, nv, nv)
        Gv = G @ vec.T                                                          # (K, c, nv)
        g[i1] += np.einsum("ki,ki->i", coef, np.einsum("ac,kac->kc", vec.T, Gv)[:, jv])
        g[i2] += 2 * np.einsum("kr,kar->ra", s, Gv[:, :, :n]).ravel()
        g[iE] += fE * np.einsum("kE,kE->E", eE, G[:, ia, ib])
        cm, sm = coef * m[:, None], s * m[:, None]
        al, wj, wr = alpha[:, jv][:, :, jv], w[:, :, jv], w[:, :, :n]
        n1, nE = jv.size, ia.size
        F11 = np.sum(cm[:, :, None] * coef[:, None, :] * al ** 2, axis=0)
        X = (cm[:, :, None] * s[:, None, :] * alpha[:, jv, :n]).transpose(1, 2, 0)          # (i, r, k)
        F12 = 2 * (X @ wj.transpose(2, 0, 1)).reshape(n1, n * c)                           # (i, r, a)
        Yr = (sm[:, :, None] * s[:, None, :] * alpha[:, :n, :n]).reshape(K, n * n)          # (k, (r, s))
        F22 = (Yr.T @ Si.reshape(K, c * c)).reshape(n, n, c, c).transpose(0, 2, 1, 3)       # (r, a, s, b)
        P1, P2 = (sm[:, None, :] * wr).reshape(K, c * n), (s[:, None, :] * wr).reshape(K, c * n)
        F22 = 2 * (F22 + (P1.T @ P2).reshape(c, n, c, n).transpose(1, 2, 3, 0)).reshape(n * c, n * c)
        # the background terms carry 1 (B) or x (slopes): sums over the lines weighted by x^0, x^1, x^2
        xp = model.x[sl][None, :] ** np.arange(3)[:, None]                               # (3, K)
        cls = (np.arange(nE) >= nB).astype(int)                                           # 0: B, 1: slope
        Wi = (cm[:, None, :] * wj).transpose(2, 1, 0)                                     # (i, a, k)
        A1 = np.stack([(Wi * xp[j]) @ wj.transpose(2, 0, 1) for j in (0, 1)])              # (j, i, a, b)
        F1E = fE * A1[cls, :, ia, ib].T
        Hr = (sm[:, None, :] * wr).reshape(K, c * n)                                      # (k, (b, r))
        H = np.stack([((Hr * xp[j][:, None]).T @ Si.reshape(K, c * c)).reshape(c, n, c, c) for j in (0, 1)])
        H = H.transpose(0, 2, 4, 3, 1)                                                    # (j, r, x, a, b)
        F2E = fE * (H[cls, :, :, ia, ib] + H[cls, :, :, ib, ia]).transpose(1, 2, 0).reshape(n * c, nE)
        Sm = (Si * m[:, None, None]).reshape(K, c * c)
        M = np.stack([((Sm * xp[j][:, None]).T @ Si.reshape(K, c * c)).reshape(c, c, c, c) for j in (0, 1, 2)])
        M = M.transpose(0, 1, 3, 2, 4)                                                    # (j, a, b, c, d)
        J = cls[:, None] + cls[None, :]
        FEE = gE[:, None] * fE[None, :] * (M[J, ia[:, None], ib[:, None], ia[None, :], ib[None, :]]
                                           + M[J, ib[:, None], ia[:, None], ia[None, :], ib[None, :]])
        for (ra, ca), blk in (((i1, i1), F11), ((i1, i2), F12), ((i2, i2), F22), ((i1, iE), F1E), ((i2, iE), F2E),
                              ((iE, iE), FEE)):
            F[np.ix_(ra, ca)] += blk
            if ra is not ca:
                F[np.ix_(ca, ra)] += blk.T
    return g, F


def _score_dense(model, th, I):
    """:func:`_score` from the derivatives ``dS`` formed (``lines x params^2 x channels^2``): the model with the
    load correlations of a pair, whose cross term the structured traces of :func:`_score` do not hold. With
    ``S = L L^T``, ``tr(S^-1 dS_i S^-1 dS_j) = <M_i, M_j>`` for the symmetric ``M_i = L^-1 dS_i L^-T``: on the
    upper triangles, ``M_i = K dS_i`` with ``K`` the Kronecker product of ``L^-1`` with itself folded onto the
    triangles (``T = c (c + 1) / 2`` of ``c^2`` entries), one ``T x T`` product per line, then one matrix product
    over the lines."""
    g, F = np.zeros(model.size), np.zeros((model.size, model.size))
    c = model.c
    iu = np.triu_indices(c)
    off = (iu[0] != iu[1]).astype(float)
    wt = np.sqrt(1.0 + off)
    factors = _inverses(model, th, I)
    for k0 in range(0, I.shape[0], _CHUNK // 8):
        sl, part = slice(k0, k0 + _CHUNK // 8), slice(k0 % _CHUNK, k0 % _CHUNK + _CHUNK // 8)
        dS = model.spectra(th, sl, True)[1]
        L, Si = (a[part] for a in factors[k0 // _CHUNK])
        Li = _triangular_inverse(L)
        m = model.m[sl]
        G = (Si - Si @ I[sl] @ Si) * m[:, None, None]
        K, P = dS.shape[0], dS.shape[1]
        g += np.einsum("kq,kpq->p", G.reshape(K, c * c), dS.reshape(K, P, c * c))
        La, Ld = Li[:, iu[0]], Li[:, iu[1]]                                      # (K, T, c): rows a, d of L^-1
        Kt = La[:, :, iu[0]] * Ld[:, :, iu[1]]                                   # (K, T, T): L^-1_ab L^-1_de
        Kt += La[:, :, iu[1]] * Ld[:, :, iu[0]] * off                            # + the (e, b) entry of dS
        Kt *= wt[None, :, None] * np.sqrt(m)[:, None, None]                      # symmetric M: one triangle
        Mt = (dS[:, :, iu[0], iu[1]] @ Kt.transpose(0, 2, 1)).transpose(1, 0, 2).reshape(P, -1)
        F += Mt @ Mt.T
    return g, F


def _lsq_levels(X: np.ndarray, b: np.ndarray, z: np.ndarray, zx: np.ndarray, diag: np.ndarray) -> np.ndarray:
    """Least squares of ``b (K, m)`` on the columns ``X (K, m, q)`` and, for every pair ``j``, its own level
    ``z[:, j]`` and (diagonal pairs only) its own slope ``zx[:, j]``: ``(q coefficients, m levels, slopes of the
    diagonal pairs)``. Each pair's own columns are projected out of its rows first (Frisch-Waugh-Lovell), so the
    one dense solve has ``q`` columns instead of ``q + m + c`` (the same solution; 10 channels: 75 -> 10 columns)."""
    K, m, q = X.shape
    d, o = np.flatnonzero(diag), np.flatnonzero(~diag)
    Xr, br = X.copy(), b.copy()
    u = z[:, o] / np.maximum(np.linalg.norm(z[:, o], axis=0), 1e-300)          # off-diagonal pairs: a level
    Xr[:, o] -= u[:, :, None] * np.einsum("kj,kjq->jq", u, X[:, o])[None]
    br[:, o] -= u * np.sum(u * b[:, o], axis=0)
    Qd, Rd = np.linalg.qr(np.stack([z[:, d], zx[:, d]], axis=-1).transpose(1, 0, 2))    # (nd, K, 2): level, slope
    Xd, bd = X[:, d].transpose(1, 0, 2), b[:, d].T[:, :, None]
    Xr[:, d] -= (Qd @ (Qd.transpose(0, 2, 1) @ Xd)).transpose(1, 0, 2)
    br[:, d] -= (Qd @ (Qd.transpose(0, 2, 1) @ bd))[:, :, 0].T
    M = Xr.reshape(-1, q)
    sc = np.linalg.norm(M, axis=0) + 1e-300
    main = np.linalg.lstsq(M / sc, br.ravel(), rcond=None)[0] / sc
    r = b - X @ main                                                           # (K, m): what the levels explain
    lev = np.zeros(m)
    lev[o] = np.sum(z[:, o] * r[:, o], axis=0) / np.maximum(np.sum(z[:, o] ** 2, axis=0), 1e-300)
    gd = np.linalg.solve(Rd, Qd.transpose(0, 2, 1) @ r[:, d].T[:, :, None])[:, :, 0]     # (nd, 2)
    lev[d] = gd[:, 0]
    return np.concatenate([main, lev, gd[:, 1]])


def _start(model, I, shapes):
    """Shapes ``shapes (n, c)`` (unit, real) scaled, the outside modes' amplitudes and the background fitted to
    ``I`` by reweighted least squares."""
    n, c, no, o = model.n, model.c, model.no, model.off
    th = np.zeros(model.size)
    s = modal(model.w, model.fs, model.sig0, model.om0, model.p, model.aliased)[0] * model.norm
    iu = model.iu
    m = iu[0].size
    diag = iu[0] == iu[1]
    A = np.zeros((s.shape[0], m, n + no + m + c))
    A[:, :, :n] = s[:, None, :] * (shapes[:, :, None] * shapes[:, None, :])[:, iu[0], iu[1]].T[None]
    if no:
        A[:, :, n:n + no] = model.s_out[:, None, :] * model.outer_out[:, iu[0], iu[1]].T[None]
    A[:, np.arange(m), n + no + np.arange(m)] = 1.0
    A[:, np.flatnonzero(diag), n + no + m + np.arange(c)] = model.x[:, None]
    data = I[:, iu[0], iu[1]]
    wgt = np.ones_like(data)
    for _ in range(3):
        coef = _lsq_levels(A[:, :, :n + no] * wgt[..., None], data * wgt, wgt, wgt * model.x[:, None], diag)
        d = np.maximum((A @ coef)[:, diag], 1e-3 * np.mean(data[:, diag]))        # (K, c): each S_aa
        wgt = 1.0 / np.sqrt(d[:, iu[0]] * d[:, iu[1]])          # std of I_ab ~ sqrt(S_aa S_bb)
    amp = np.maximum(coef[:n], 1e-6 * np.max(np.abs(coef[:n])) + 1e-300)
    th[o[2]:o[3]] = (np.sqrt(amp)[:, None] * shapes).ravel()
    th[o[3]:o[4]] = np.maximum(coef[n:n + no], 0.0)
    B = np.zeros((c, c))
    B[iu] = coef[n + no:n + no + m]
    B = B + np.triu(B, 1).T
    slope = coef[n + no + m:]
    floor = 0.5 * np.percentile(np.diagonal(I, axis1=1, axis2=2), 10, axis=0)  # each channel's level off the peaks
    low = np.diag(B) - np.abs(slope) < floor
    B[low, :], B[:, low] = 0.0, 0.0                  # a channel whose fitted level is below its floor: the floor
    B[np.arange(c), np.arange(c)] = np.where(low, floor + np.abs(slope), np.diag(B))
    if np.linalg.eigvalsh(B - np.diag(np.abs(slope))).min() <= 0:
        B = np.diag(np.diag(B))                      # an indefinite fitted background: its diagonal only
    th[o[4]:o[5]], th[o[5]:o[6]] = B[iu], slope
    return th


def fit_cluster(f: np.ndarray, Y: np.ndarray, fs: float, lam0: np.ndarray, shapes: np.ndarray, kind: int,
                aliased: bool = False, max_iter: int = 60, lam_out=(), shapes_out=None, cross: bool = False,
                full: bool = True):
    """Whittle fit of the module docstring's model to the DFT lines ``Y (c, K)`` on lines ``f`` [Hz].

    ``lam0 (n,)`` [rad/s] start poles, ``shapes (n, c)`` start shapes (real), ``kind`` the response's
    derivative order ``p``; ``lam_out``, ``shapes_out``: the modes outside the lines (fixed poles and shape
    directions, free amplitudes: their tails in the lines). Returns ``(lam (n,), sigma_std (n,), omega_std (n,),
    converged, nll, psi (n, c))`` with Fisher standard errors [1/s, rad/s]; not converged also when the fitted
    model misses content (:func:`misfit`). ``cross``: the modes' load correlations and residue phases free
    (:class:`fsikit.oma.jointmodel.SpectralModel`); ``full=False``: a diagonal background (each channel's own noise)."""
    Y = np.atleast_2d(Y)
    return fit_matrix(f, np.real(Y.T[:, :, None] * np.conj(Y.T[:, None, :])), fs, lam0, shapes, kind, aliased,
                      max_iter, lam_out, shapes_out, cross=cross, full=full)


def fit_matrix(f: np.ndarray, I: np.ndarray, fs: float, lam0: np.ndarray, shapes: np.ndarray, kind: int,
               aliased: bool = False, max_iter: int = 60, lam_out=(), shapes_out=None, bin_fraction=None,
               cross: bool = False, full: bool = True):
    """:func:`fit_cluster` on the real part of the periodogram matrix ``I (K, c, c)`` (``Re Y_k Y_k^H``, or
    any estimate of ``S`` with the same expectation) on equally spaced lines ``f``; the likelihood runs on bins
    of lines (:func:`bins`, ``bin_fraction``), the misfit test on every line."""
    pb = _problem(f, I, fs, lam0, shapes, kind, aliased, lam_out, shapes_out, bin_fraction, cross, full)
    return _solve(pb, max_iter)[0]


def _problem(f, I, fs, lam0, shapes, kind, aliased, lam_out, shapes_out, bin_fraction, cross, full, warm=None):
    """What :func:`fit_matrix` fits: ``(model on the bins, model on every line, binned I, I, start theta, scale,
    unit start shapes)``, ``I`` scaled to a unit mean of its diagonal; started from :func:`_start`, or from ``warm``
    (:func:`_linear` of a fit of the same modes on other lines: a record's for its blocks) where that is finite."""
    lam0 = np.atleast_1d(np.asarray(lam0, dtype=complex))
    scale2 = float(np.mean(np.diagonal(I, axis1=1, axis2=2)))
    I = np.asarray(I, dtype=float) / scale2
    nch = I.shape[1]
    unit = lambda v: v / np.maximum(np.linalg.norm(v, axis=1, keepdims=True), 1e-300)   # noqa: E731
    sh = unit(np.atleast_2d(np.asarray(shapes, dtype=float)))
    lam_out = np.atleast_1d(np.asarray(lam_out, dtype=complex))
    so = unit(np.asarray(shapes_out, dtype=float).reshape(lam_out.size, nch)) if lam_out.size else None
    f = np.asarray(f, dtype=float)
    w, span = 2 * np.pi * f, (2 * np.pi * f[0], 2 * np.pi * f[-1])
    fullm = SpectralModel(w, fs, lam0, int(kind), aliased, nch, lam_out, so, full=full, span=span, cross=cross)
    e = bins(f, np.concatenate([lam0, lam_out]), bin_fraction)
    cnt = np.diff(e)
    wb = np.add.reduceat(w, e[:-1]) / cnt
    Ib = np.add.reduceat(I, e[:-1], axis=0) / cnt[:, None, None]
    model = SpectralModel(wb, fs, lam0, int(kind), aliased, nch, lam_out, so, full=full, span=span, weight=cnt,
                   cross=cross)
    th = None if warm is None else _warm(model, warm, scale2)
    if th is None or not np.isfinite(_nll(model, th, Ib)):
        th = _start(model, Ib, sh)
    return model, fullm, Ib, I, th, np.sqrt(scale2), sh


def _linear(pb, th) -> tuple:
    """The linear parameters of the fit ``th`` of the problem ``pb`` (:func:`_problem`) in the data's units:
    ``(psi (n, c)`` at unit modal peak, the outside amplitudes, ``B``, slopes ``)``."""
    model, scale2 = pb[0], pb[5] ** 2
    psi, q, B, slope = model.split(th)[2:]
    return psi * pb[5] * np.sqrt(model.norm)[:, None], q * scale2, B * scale2, slope * scale2


def _warm(model, warm, scale2):
    """Start parameters of ``model`` (poles at its start) from the linear parameters ``warm`` (:func:`_linear`),
    data scaled by ``scale2``; None when they do not fit the model."""
    psi, q, B, slope = warm
    o, th = model.off, np.zeros(model.size)
    if psi.shape != (model.n, model.c) or q.size != model.no or model.off[8] > model.off[6]:
        return None
    th[o[2]:o[3]] = (psi / np.sqrt(scale2 * model.norm)[:, None]).ravel()
    th[o[3]:o[4]], th[o[4]:o[5]], th[o[5]:o[6]] = q / scale2, B[model.iu] / scale2, slope / scale2
    return th


def _solve(pb, max_iter, quick=False):
    """The fit of :func:`fit_matrix` of the problem ``pb`` (:func:`_problem`) and its parameters; ``quick``: its
    likelihood only (no misfit test, no errors: NaN)."""
    model, fullm, I, Ifull, th, scale, sh = pb
    scorer = _score_dense if model.off[8] > model.off[7] else _score
    cols = np.arange(model.size)

    def nll_of(theta, rows):
        return np.array([_nll(model, t, I) for t in theta])

    def score_of(theta, rows):
        g, F = zip(*(scorer(model, t, I) for t in theta))
        return np.array(g), np.array(F)

    bad = np.full(model.n, np.nan)
    if not np.isfinite(_nll(model, th, I)):
        return (-model.sig0 + 1j * model.om0, bad, bad, False, np.inf, sh), th
    ths, nlls, conv = fitting.minimise(nll_of, score_of, th[None], cols, model.n, max_iter, tol_abs=NLL_TOL,
                                       tol_rel=0.0, kept_only=True)
    th, nll = ths[0], float(nlls[0])
    sig, om = model.poles(th)
    if quick:
        return (-sig + 1j * om, bad, bad, bool(conv[0]), nll, model.split(th)[2] * scale), th
    converged = bool(conv[0]) and not misfit(fullm, th, Ifull)
    s_std, w_std = (a[0] for a in fitting.pole_stds(score_of(th[None], None)[1], cols, model.size, sig[None],
                                                     model.sig0[None], model.n))
    return (-sig + 1j * om, s_std, w_std, converged, nll, model.split(th)[2] * scale), th


def _cluster_lines(y, fs, lam0, halfwidth, limits, workers):
    """Every cluster with enough lines: ``[(members, lines f [Hz], DFT lines Y (c, K))]``, all channels' lines
    transformed at once (one FFT per channel for every cluster and every pass)."""
    N = y.shape[1]
    sets = []
    for lo, hi, members in clusters(lam0, halfwidth, limits):
        keep = np.arange(int(np.ceil(lo * N / fs)), int(np.floor(hi * N / fs)) + 1)
        keep = keep[(keep > 0) & (keep <= N // 2)]
        if keep.size >= 4 * (2 + y.shape[0]) * len(members):
            sets.append((np.array(members), keep))
    if not sets:
        return []
    every = np.unique(np.concatenate([k for _, k in sets]))
    Y = whittle.fft_lines(y, fs, every, workers)
    return [(m, keep * fs / N, Y[:, np.searchsorted(every, keep)]) for m, keep in sets]


def _cluster_fits(lines, fs, lam0, shapes, kinds, problems, max_iter=60, quick=False, starts=None):
    """Every cluster's fit (``lines``: :func:`_cluster_lines`) for every response kind:
    ``[(members, lines f, {kind: fit_cluster result})]``, ``quick`` ones (:func:`_solve`). ``problems``: each
    cluster's and kind's binned model, data and start (:func:`_problem`), kept for the next call; ``starts``:
    :func:`refine`'s."""
    out = []
    for c, (m, f, Y) in enumerate(lines):
        rest = np.setdiff1d(np.arange(lam0.size), m)
        fits: dict[int, tuple] = {}
        I = np.real(Y.T[:, :, None] * np.conj(Y.T[:, None, :]))
        for kind in kinds:
            for aliased in ((False, True) if whittle.near_nyquist(lam0[m], fs).any() and kind <= 1 else (False,)):
                key = (tuple(m), aliased)
                if (c, kind, aliased) not in problems:
                    warm = None if starts is None else starts.get(key)
                    problems[c, kind, aliased] = _problem(f, I, fs, lam0[m], shapes[m], kind, aliased, lam0[rest],
                                                          shapes[rest], None, False, True, warm)
                res, th = _solve(problems[c, kind, aliased], max_iter, quick)
                if starts is not None and not quick:
                    starts.setdefault(key, _linear(problems[c, kind, aliased], th))
                if kind not in fits or res[4] < fits[kind][4]:
                    fits[kind] = res
        out.append((m, f, fits))
    return out


def refine(y: np.ndarray, fs: float, lam0: np.ndarray, shapes: np.ndarray, kind, halfwidth: float,
           limits: tuple[float, float], workers: int | None = None, starts: dict | None = None):
    """Joint refinement of the poles ``lam0`` [rad/s] of record ``y (c, N)`` with start shapes ``shapes (n, c)``:
    ``(lam, sigma_std, omega_std, ok, psi, kind)``; a mode is not ok (start kept) when its cluster's fit did not
    converge, its decay rate moved more than 5x, its frequency left the fitted lines or it has no error.
    ``kind``: the response (0, 1, 2), or several, of which the one of least negative log-likelihood summed over
    the clusters after :data:`QUICK_ITER` iterations is kept (returned) and fitted to convergence. Near the
    Nyquist frequency (:func:`fsikit.oma.whittle.near_nyquist`) a displacement or velocity cluster is also
    fitted with the aliased model and the likelier one is kept. ``starts``: each cluster's fitted shapes, tail
    amplitudes and background, by its members: an entry there is a cluster's start (instead of least squares: a
    record's fit for the fits of its blocks, from its poles), one missing is added."""
    y = np.asarray(y, dtype=float)
    lam0 = np.atleast_1d(np.asarray(lam0, dtype=complex))
    kinds = [int(kind)] if np.ndim(kind) == 0 else [int(k) for k in kind]
    n = lam0.size
    out, s_std, w_std = lam0.copy(), np.full(n, np.nan), np.full(n, np.nan)
    ok, psi = np.zeros(n, dtype=bool), np.asarray(shapes, dtype=float).copy()
    if not 2 <= y.shape[0] <= MAX_CHANNELS or not n:
        return out, s_std, w_std, ok, psi, kinds[0]
    shapes = np.asarray(shapes, dtype=float)
    lines = _cluster_lines(y, fs, lam0, halfwidth, limits, workers)
    best, problems = kinds[0], dict[tuple, tuple]()
    if len(kinds) > 1:
        quick = _cluster_fits(lines, fs, lam0, shapes, kinds, problems, QUICK_ITER, True)
        total = {k: sum(c[2][k][4] for c in quick if all(np.isfinite(c[2][j][4]) for j in kinds)) for k in kinds}
        best = min(kinds, key=lambda k: total[k])
    fits = _cluster_fits(lines, fs, lam0, shapes, [best], problems, starts=starts)
    for m, f, res in fits:
        lam, ss, ws, conv, _, ps = res[best]
        good = fitting.accept(lam, lam0[m], ss, ws, conv, f[0], f[-1])
        out[m[good]], s_std[m[good]], w_std[m[good]], ok[m] = lam[good], ss[good], ws[good], good
        psi[m] = ps
    return out, s_std, w_std, ok, psi, best
