"""The spectral matrix of :mod:`fsikit.oma.joint`'s model on a set of lines, with its derivatives.

``S(omega) = sum_r psi_r psi_r^T s_r(omega) + B + diag(b x)`` (classical modes under uncorrelated white modal
loads, white or smooth noise; with ``cross``, the pairs' correlated-load terms and the modes' residue phases):
:class:`SpectralModel` evaluates it and its derivatives in every parameter, batched over lines; :func:`modal` is each
mode's ``s_r`` (displacement, velocity or acceleration response, optionally aliased over :data:`ALIASES` images).
"""

from __future__ import annotations

import numpy as np

__all__ = ["ALIASES", "SpectralModel", "modal"]

ALIASES = 4


def _aliases(w, fs, sig, om, p, aliased):
    """For each alias ``m`` (``-ALIASES..ALIASES`` when ``aliased``, else 0): ``(wm, a, D, wm^{2p} / D)`` with
    ``wm = omega + 2 pi m fs`` (K, 1), ``a = sigma^2 + omega_r^2 - wm^2`` and ``D = a^2 + 4 sigma^2 wm^2`` (K, n)."""
    for m in (range(-ALIASES, ALIASES + 1) if aliased else (0,)):
        wm = (w + m * 2 * np.pi * fs)[:, None]
        a = sig ** 2 + om ** 2 - wm ** 2
        D = a ** 2 + 4 * sig ** 2 * wm ** 2
        yield wm, a, D, wm ** (2 * p) / D


def modal(w, fs, sig, om, p, aliased):
    """``s (K, n)`` of the module docstring (unnormalised) and its derivatives in sigma and omega [rad/s]."""
    s = np.zeros((w.size, sig.size))
    dsig, dom = np.zeros_like(s), np.zeros_like(s)
    for wm, a, D, t in _aliases(w, fs, sig, om, p, aliased):
        s += t
        dsig -= t * (4 * a * sig + 8 * sig * wm ** 2) / D
        dom -= t * 4 * a * om / D
    return s, dsig, dom


def _dispersive(w, fs, sig, om, p, aliased):
    """``t (K, n) = omega^{2p} a / |D|^2`` (``a = sigma^2 + omega_r^2 - omega^2``, ``D`` of :func:`modal`) and its
    derivatives in sigma and omega: the odd part a free residue phase adds to a mode's spectrum (a record's
    aliased or held response, ``|h + c|^2 = |h|^2 + 2 Re h c^*`` with ``c`` smooth: an exact zero-order-hold
    discretisation, an anti-alias filter)."""
    t = np.zeros((w.size, sig.size))
    dsig, dom = np.zeros_like(t), np.zeros_like(t)
    for wm, a, D, u in _aliases(w, fs, sig, om, p, aliased):
        t += u * a
        dsig += u * (2 * sig - a * (4 * a * sig + 8 * sig * wm ** 2) / D)
        dom += u * (2 * om - a * 4 * a * om / D)
    return t, dsig, dom


def _cross(w, fs, sig, om, p, aliased, pairs):
    """``x (K, m) = Re h_r h_s^*`` of the modes' pairs ``pairs (m, 2)`` (unnormalised, as :func:`modal`) and its
    derivatives in ``sigma_r, omega_r, sigma_s, omega_s``: the cross spectrum of two modes under correlated loads."""
    r, q = pairs[:, 0], pairs[:, 1]
    x = np.zeros((w.size, r.size))
    d = [np.zeros_like(x) for _ in range(4)]
    for m in (range(-ALIASES, ALIASES + 1) if aliased else (0,)):
        wm = (w + m * 2 * np.pi * fs)[:, None]
        a = sig ** 2 + om ** 2 - wm ** 2
        b = 2 * sig * wm
        D = a ** 2 + b ** 2
        ar, br, Dr, aq, bq, Dq = a[:, r], b[:, r], D[:, r], a[:, q], b[:, q], D[:, q]
        wp = wm ** (2 * p) / (Dr * Dq)
        N = ar * aq + br * bq
        x += wp * N
        for k, (i, aa, DD, ao, bo) in enumerate(((r, ar, Dr, aq, bq), (q, aq, Dq, ar, br))):
            dD_sig = 4 * aa * sig[i] + 8 * sig[i] * wm ** 2
            d[2 * k] += wp * (2 * sig[i] * ao + 2 * wm * bo - N * dD_sig / DD)
            d[2 * k + 1] += wp * (2 * om[i] * ao - N * 4 * aa * om[i] / DD)
    return x, d


class SpectralModel:
    """The spectral matrix of the module docstring on lines ``w`` [rad/s] for parameters ``theta``:
    ``u, v`` (the poles ``lam0`` moved: ``sigma = sigma_0 e^u``, ``omega = omega_0 + v sigma_0``), the shapes
    ``psi (n, c)``, the amplitudes ``q`` of the modes outside the lines (poles ``lam_out``, unit shapes
    ``dir_out`` fixed: their tails), the background ``B`` (upper triangle), the slopes ``b`` and, with ``cross``,
    every pair's load correlation ``rho_rs``: the term ``rho_rs Re(h_r h_s^*) (psi_r psi_s^T + psi_s psi_r^T)``
    of two modes driven by correlated modal loads (forces at the channels: ``Phi^T f``), of the order of the
    modes' own terms where two modes share a peak (:mod:`fsikit.oma.pairfit`)."""

    def __init__(self, w, fs, lam0, p, aliased, nch, lam_out=(), dir_out=None, full=True, span=None, weight=None,
                 cross=False):
        self.w, self.fs, self.p, self.aliased, self.c = w, fs, p, aliased, nch
        self.m = np.ones(w.size) if weight is None else np.asarray(weight, dtype=float)   # lines in each bin
        self.sig0, self.om0, self.n = np.abs(lam0.real), lam0.imag, lam0.size
        peak = modal(self.om0, fs, self.sig0, self.om0, p, aliased)[0]
        self.norm = 1.0 / np.diag(peak)                         # s_r0: each start pole's peak
        lo, hi = (w[0], w[-1]) if span is None else span
        self.x = (w - 0.5 * (lo + hi)) / max(0.5 * (hi - lo), 1e-300)
        self.iu = np.triu_indices(nch) if full else (np.arange(nch), np.arange(nch))
        lam_out = np.asarray(lam_out, dtype=complex)
        self.no = lam_out.size
        if self.no:
            sg, om = np.abs(lam_out.real), lam_out.imag
            self.s_out = modal(w, fs, sg, om, p, aliased)[0] / np.diag(modal(om, fs, sg, om, p, aliased)[0])
            self.outer_out = dir_out[:, :, None] * dir_out[:, None, :]
            self.dir_out = dir_out
        n, no = self.n, self.no
        every = np.array(np.triu_indices(n + no, 1)).T.reshape(-1, 2)      # fitted and outside modes, every pair
        self.pairs = every if cross else np.zeros((0, 2), dtype=int)
        if cross:
            self.sig_out, self.om_out = np.abs(lam_out.real), lam_out.imag
            nout = 1.0 / np.diag(modal(self.om_out, fs, self.sig_out, self.om_out, p, aliased)[0]) if no else []
            na = np.concatenate([self.norm, nout])
            self.xnorm = np.sqrt(na[self.pairs[:, 0]] * na[self.pairs[:, 1]])
            self.knorm = self.norm / (2 * self.sig0 * self.om0)
        self.off = np.cumsum([0, n, n, n * nch, no, self.iu[0].size, nch, len(self.pairs), n if cross else 0])
        self.size = int(self.off[-1])
        self.memo: dict = {}                                    # S^-1 of the last likelihoods (fsikit.oma.joint)

    def split(self, th):
        """``(u, v, psi (n, c), q (n_out,), B (c, c) constant background, slope (c,) of its diagonal)``."""
        o, c = self.off, self.c
        B = np.zeros((c, c))
        B[self.iu] = th[o[4]:o[5]]
        return (th[o[0]:o[1]], th[o[1]:o[2]], th[o[2]:o[3]].reshape(self.n, c), th[o[3]:o[4]],
                B + np.triu(B, 1).T, th[o[5]:o[6]])

    def poles(self, th):
        u, v = th[:self.n], th[self.n:2 * self.n]
        return self.sig0 * np.exp(u), self.om0 + v * self.sig0

    def spectra(self, th, sl, deriv):
        """``S (K, c, c)`` on the lines ``sl`` and, with ``deriv``, ``dS (K, P, c, c)``."""
        n, c, o = self.n, self.c, self.off
        u, v, psi, q, B, slope = self.split(th)
        sig, om = self.poles(th)
        s, dsig, dom = (t * self.norm for t in modal(self.w[sl], self.fs, sig, om, self.p, self.aliased))
        outer = psi[:, :, None] * psi[:, None, :]                               # (n, c, c)
        S = np.einsum("kr,rab->kab", s, outer) + B
        if self.no:
            S += np.einsum("kr,r,rab->kab", self.s_out[sl], q, self.outer_out)
        S[:, np.arange(c), np.arange(c)] += self.x[sl, None] * slope
        cross = o[8] > o[7]
        if not deriv:
            return S + _cross_terms(self, th, sl, sig, om, psi, outer, None) if cross else S
        K = s.shape[0]
        dS = np.zeros((K, self.size, c, c))
        dS[:, o[0]:o[1]] = (dsig * sig)[:, :, None, None] * outer[None]
        dS[:, o[1]:o[2]] = (dom * self.sig0)[:, :, None, None] * outer[None]
        eye = np.eye(c)
        dpsi = eye[None, :, :, None] * psi[:, None, None, :] + psi[:, None, :, None] * eye[None, :, None, :]
        dS[:, o[2]:o[3]] = (s[:, :, None, None, None] * dpsi[None]).reshape(K, n * c, c, c)
        if self.no:
            dS[:, o[3]:o[4]] = self.s_out[sl][:, :, None, None] * self.outer_out[None]
        for j, (a, b) in enumerate(zip(*self.iu)):
            dS[:, o[4] + j, a, b] = dS[:, o[4] + j, b, a] = 1.0
        dS[:, o[5] + np.arange(c), np.arange(c), np.arange(c)] = self.x[sl, None]
        if cross:
            S += _cross_terms(self, th, sl, sig, om, psi, outer, dS)
        return S, dS


def _cross_terms(self, th, sl, sig, om, psi, outer, dS):
    """The terms of ``cross`` (:class:`SpectralModel`) on the lines ``sl``: every pair's correlated-load term (the
    fitted modes between themselves and with the modes outside the lines, of fixed poles and directions) and every
    fitted mode's odd (residue phase) term (returned); with ``dS`` their derivatives are added to it in place."""
    n, c, o = self.n, self.c, self.off
    rho, kap = th[o[6]:o[7]], th[o[7]:o[8]]
    sa = np.concatenate([sig, self.sig_out]) if self.no else sig
    oa = np.concatenate([om, self.om_out]) if self.no else om
    pa = np.concatenate([psi, self.dir_out]) if self.no else psi
    x, dx = _cross(self.w[sl], self.fs, sa, oa, self.p, self.aliased, self.pairs)
    x, dx = x * self.xnorm, [d * self.xnorm for d in dx]
    P = pa[self.pairs[:, 0], :, None] * pa[self.pairs[:, 1], None, :]
    P = P + P.transpose(0, 2, 1)                                                # (m, c, c)
    t, tsig, tom = (a * self.knorm for a in _dispersive(self.w[sl], self.fs, sig, om, self.p, self.aliased))
    term = ((x * rho) @ P.reshape(-1, c * c) + (t * kap) @ outer.reshape(n, c * c)).reshape(-1, c, c)
    if dS is None:
        return term
    K, eye = t.shape[0], np.eye(c)
    dpsi = eye[None, :, :, None] * psi[:, None, None, :] + psi[:, None, :, None] * eye[None, :, None, :]
    dS[:, o[7]:o[8]] = t[:, :, None, None] * outer[None]
    dS[:, o[0]:o[1]] += (kap * tsig * sig)[:, :, None, None] * outer[None]
    dS[:, o[1]:o[2]] += (kap * tom * self.sig0)[:, :, None, None] * outer[None]
    dS[:, o[2]:o[3]] += ((t * kap)[:, :, None, None, None] * dpsi[None]).reshape(K, n * c, c, c)
    dS[:, o[6]:o[7]] = x[:, :, None, None] * P[None]
    pr = self.pairs
    i = np.concatenate([pr[:, 0], pr[:, 1]])                   # each pair's two members, and the other's direction
    j, other = np.tile(np.arange(pr.shape[0]), 2), np.concatenate([pa[pr[:, 1]], pa[pr[:, 0]]])
    fit = i < n                                                 # a mode outside the lines: pole and direction fixed
    i, j, other = i[fit], j[fit], other[fit]
    H = np.zeros((i.size, n))
    H[np.arange(i.size), i] = rho[j]                            # (member, mode): its pair's rho
    dsig = np.concatenate([dx[0], dx[2]], axis=1)[:, fit] * sig[i]
    dom = np.concatenate([dx[1], dx[3]], axis=1)[:, fit] * self.sig0[i]
    Z = np.concatenate([dsig[:, None, :] * H.T[None], dom[:, None, :] * H.T[None]], axis=1)   # (K, 2n, members)
    dS[:, o[0]:o[2]] += (Z.reshape(-1, i.size) @ P[j].reshape(i.size, c * c)).reshape(K, 2 * n, c, c)
    Oi = (x[:, j] @ (H[:, :, None] * other[:, None, :]).reshape(i.size, n * c)).reshape(K, n, 1, c)
    D, a = dS[:, o[2]:o[3]].reshape(K, n, c, c, c), np.arange(c)  # (k, mode, a, ., .): e_a O^T + O e_a^T
    D[:, :, a, a, :] += Oi
    D[:, :, a, :, a] += Oi[None, :, :, 0]
    return term
