"""Poly-reference least-squares complex-frequency-domain estimator (pLSCF, "PolyMAX").

Thesis §I.4.2 (after Eq. (I.50)); Peeters, Van der Auweraer, Guillaume & Leuridan, Shock
Vib. 11 (2004) 395-409; Guillaume et al., Proc. IMAC 21 (2003).

Model (right matrix fraction, one row per output ``o``)::

    H_o(w) = B_o(w) A(w)^-1,   B_o = sum_j Omega_j(w) beta_oj,   A = sum_j Omega_j(w) alpha_j

with ``H`` the ``(nf, l, m)`` half spectra (Eq. (I.50)) or FRFs, ``alpha_j`` ``m x m``. The
linearised least-squares problem is reduced to the denominator only (the "reduced normal
equations" ``M = sum_o T_o - S_o^H R_o^-1 S_o``), solved with ``alpha_n = I``; the poles
are the eigenvalues of the block companion matrix of ``A`` and the first block of its
eigenvectors gives the participation vectors.

Basis. The band ``[f_lo, f_hi]`` is mapped onto most of the unit circle,
``Omega_j = z^j``, ``z = exp(i (w - w_c) dt')``, ``dt' = frac pi / (w_hi - w_c)`` with
complex coefficients. This keeps the normal equations well conditioned to high orders on a
narrow band (a ``z = exp(i w / fs)`` basis on a 12-18 kHz slice of a 51.2 kHz record is a
Vandermonde matrix on a short arc); poles map back as ``lambda = ln(z)/dt' + i w_c`` [rad/s].
All orders come from one set of normal matrices: their entries depend on ``k - j`` only
(``sum_f d_f z_f^(k-j)``), so the order-``n`` matrices are leading blocks of the order-``nmax``
ones.

Exponential window. A lag window ``w(t) = exp(-beta t)`` turns every correlation term
``exp(lambda t)`` into ``exp((lambda - beta) t)``: the identified pole is
``lambda_w = lambda - beta``, i.e. ``sigma_w = sigma + beta`` with ``sigma = -Re lambda`` in
1/s (rad/s). The correction is therefore ``lambda = lambda_w + beta``, and in terms of damping
ratio ``zeta = zeta_w - beta / |lambda|`` to first order -- *not* ``zeta_w - beta`` (which
mixes 1/s with a ratio) nor ``zeta_w - beta/(2 pi f)`` applied to the ratio in Hz units
(:func:`correct_exponential_window`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from fsikit.errors import InputError

__all__ = ["Pole", "StabCriteria", "Stabilisation", "lscf_poles", "stabilisation", "select_physical",
           "correct_exponential_window", "pole_to_modal", "plot_stabilisation", "split_poles",
           "lscf_poles_auto", "frequency_unit", "NormalBlocks", "normal_blocks", "auto_blocks"]


def pole_to_modal(lam: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Natural frequency [Hz] ``|lambda| / 2 pi`` and damping ratio ``-Re lambda / |lambda|``."""
    lam = np.asarray(lam, dtype=complex)
    wn = np.abs(lam)
    return wn / (2 * np.pi), -lam.real / wn


def correct_exponential_window(lam_w: np.ndarray, beta: float) -> np.ndarray:
    """Remove the decay ``beta`` [1/s] that ``w(t) = exp(-beta t)`` added: ``lambda = lambda_w + beta``."""
    return np.asarray(lam_w, dtype=complex) + beta


@dataclass(frozen=True)
class Pole:
    """One identified pole. ``lam`` as identified (window included), ``lam_c`` corrected [rad/s]."""

    order: int
    lam: complex
    lam_c: complex
    f_hz: float
    damping: float
    participation: np.ndarray = field(repr=False)
    status: str = "o"

    @property
    def q(self) -> float:
        return 1.0 / (2.0 * self.damping) if self.damping > 0 else float("inf")


@dataclass(frozen=True)
class StabCriteria:
    """Stabilisation criteria between consecutive orders (defaults as in modal-test software).

    ``df``: relative frequency change (1 %); ``dd``: relative damping change (5 %); ``dv``:
    1 - MAC of the participation vectors (2 %). ``zeta_max``: poles with larger damping are
    never physical (default 0.1); ``edge``: fraction of the band at each end where poles are
    discarded (2 %).
    """

    df: float = 0.01
    dd: float = 0.05
    dv: float = 0.02
    zeta_max: float = 0.1
    edge: float = 0.02


def _mac_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """MAC of each row of ``a`` with the same row of ``b`` (k, m) (0 where a vector is zero)."""
    den = np.sum((np.conj(a) * a).real, axis=1) * np.sum((np.conj(b) * b).real, axis=1)
    num = np.abs(np.sum(np.conj(a) * b, axis=1)) ** 2
    return np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)


def _toeplitz_sums(theta: np.ndarray, D: np.ndarray, nmax: int) -> np.ndarray:
    """``c[p + nmax, :] = sum_f D[f, :] exp(i p theta_f)`` for ``p = -nmax .. nmax``."""
    p = np.arange(-nmax, nmax + 1)
    Z = np.exp(1j * np.outer(p, theta))
    return Z @ D


def _normal_blocks(theta: np.ndarray, H: np.ndarray, nmax: int, weights: np.ndarray | None):
    """Toeplitz generators of R, S_o, T_o at order ``nmax`` (see module docstring)."""
    nf, l, m = H.shape
    w2 = np.ones(nf) if weights is None else np.asarray(weights, dtype=float) ** 2
    cols = [w2[:, None]]
    cols.append((w2[:, None, None] * H).reshape(nf, l * m))
    cols.append((w2[:, None, None, None] * np.conj(H)[:, :, :, None] * H[:, :, None, :]).reshape(nf, l * m * m))
    c = _toeplitz_sums(theta, np.concatenate(cols, axis=1), nmax)
    cR = c[:, 0]
    cS = c[:, 1:1 + l * m].reshape(-1, l, m)
    cT = c[:, 1 + l * m:].reshape(-1, l, m, m)
    return cR, cS, cT



def _orders_and_circle(f: np.ndarray, orders, band, frac: float):
    """Sorted model orders (checked against the number of lines), the band ``(lo, hi)`` [Hz] and
    its map onto the unit circle: ``theta = (omega - omega_c) dt'``, ``dt' = frac pi / half-width``."""
    orders = sorted({int(n) for n in orders if int(n) >= 1})
    if not orders:
        raise InputError("need at least one model order >= 1", field="--max-order")
    nmax = orders[-1]
    if f.size < 2 * (nmax + 1):
        raise InputError(f"{f.size} frequency lines are too few for model order {nmax}", field="--max-order")
    lo, hi = (f[0], f[-1]) if band is None else band
    wc, wh = np.pi * (lo + hi), np.pi * (hi - lo)
    dtp = frac * np.pi / wh
    return orders, nmax, (lo, hi), wc, dtp, (2 * np.pi * f - wc) * dtp


def _band_poles(n: int, z: np.ndarray, lam: np.ndarray, band: tuple[float, float], beta: float,
                vectors: np.ndarray) -> list:
    """Stable poles (|z| < 1) of order ``n`` inside ``band`` [Hz], corrected for the exponential
    window (``beta`` [1/s]); column ``i`` of ``vectors`` is eigenvalue ``i``'s participation vector."""
    lo, hi = band
    ok = (np.abs(z) < 1.0) & np.isfinite(lam) & (lam.imag > 0)
    ok &= (lam.imag / (2 * np.pi) > lo) & (lam.imag / (2 * np.pi) < hi)
    idx = np.flatnonzero(ok)
    lcs = correct_exponential_window(lam[idx], beta)
    fcs, zcs = pole_to_modal(lcs)
    return [Pole(n, complex(lam[i]), complex(lc), float(fc), float(zc), vectors[:, i])
            for i, lc, fc, zc in zip(idx, lcs, fcs, zcs)]

@dataclass(frozen=True)
class NormalBlocks:
    """The Toeplitz generators of pLSCF's normal matrices (module docstring) up to order ``nmax``, and the band's
    map onto the unit circle: every order ``n <= nmax`` reads its matrices from them. ``c``: ``(cR, cS, cT)`` of
    :func:`normal_blocks` (``(2 nmax + 1,)``, ``(2 nmax + 1, l, m)``, ``(2 nmax + 1, l, m, m)``), or the columns of
    :func:`auto_blocks` (one per spectrum). ``band`` [Hz], ``wc`` [rad/s], ``dtp`` [s]."""

    c: tuple
    nmax: int
    band: tuple[float, float]
    wc: float
    dtp: float


def _generator_order(f: np.ndarray, orders, band, frac: float, generators: int | None):
    orders, nmax, band_, wc, dtp, theta = _orders_and_circle(f, orders, band, frac)
    if generators is not None:
        nmax = max(nmax, int(generators))
        if f.size < 2 * (nmax + 1):
            raise InputError(f"{f.size} frequency lines are too few for model order {nmax}", field="--max-order")
    return nmax, band_, wc, dtp, theta


def _orders_within(orders, g: NormalBlocks) -> list[int]:
    """The model orders ``orders`` sorted, each read from the generators ``g`` (of at least their order)."""
    out = sorted({int(n) for n in orders if int(n) >= 1})
    if not out or out[-1] > g.nmax:
        raise InputError(f"model orders up to {out[-1] if out else 0} need generators of at least that order",
                         field="--max-order")
    return out


def normal_blocks(f: np.ndarray, H: np.ndarray, orders: Sequence[int] | np.ndarray,
                  band: tuple[float, float] | None = None, weights: np.ndarray | None = None, frac: float = 0.8,
                  generators: int | None = None) -> NormalBlocks:
    """The generators :func:`lscf_poles` reads the matrices of ``orders`` from (its parameters): of the largest of
    ``orders`` and ``generators``, of the spectra scaled to unit RMS (the poles do not depend on the scale)."""
    f = np.asarray(f, dtype=float)
    H = np.asarray(H, dtype=complex)
    H = H[:, None, None] if H.ndim == 1 else H[:, :, None] if H.ndim == 2 else H
    nmax, band_, wc, dtp, theta = _generator_order(f, orders, band, frac, generators)
    scale = np.sqrt(np.mean(np.abs(H) ** 2))
    if not np.isfinite(scale) or scale == 0:
        raise InputError("spectra are zero or not finite in the band", field="--band")
    return NormalBlocks(_normal_blocks(theta, H / scale, nmax, weights), nmax, band_, wc, dtp)


def auto_blocks(f: np.ndarray, Hs: np.ndarray, orders: Sequence[int] | np.ndarray,
                band: tuple[float, float] | None = None, frac: float = 0.8,
                generators: int | None = None) -> NormalBlocks:
    """:func:`normal_blocks` of each of the ``nb`` single-output single-reference spectra ``Hs (nf, nb)`` (unit
    weights), from one matrix product: ``c = (cR (P,), cS (P, nb), cT (P, nb))`` for :func:`lscf_poles_auto`."""
    f = np.asarray(f, dtype=float)
    Hs = np.asarray(Hs, dtype=complex).reshape(f.size, -1)
    nf, nb = Hs.shape
    nmax, band_, wc, dtp, theta = _generator_order(f, orders, band, frac, generators)
    scale = np.sqrt(np.mean(np.abs(Hs) ** 2, axis=0))
    if not np.all(np.isfinite(scale)) or np.any(scale == 0):
        raise InputError("spectra are zero or not finite in the band", field="--band")
    Hn = Hs / scale
    c = _toeplitz_sums(theta, np.concatenate([np.ones((nf, 1)), Hn, np.abs(Hn) ** 2], axis=1), nmax)
    return NormalBlocks((c[:, 0], c[:, 1:1 + nb], c[:, 1 + nb:]), nmax, band_, wc, dtp)


def lscf_poles(f: np.ndarray, H: np.ndarray, orders: Sequence[int] | np.ndarray,
               band: tuple[float, float] | None = None, beta: float = 0.0, weights: np.ndarray | None = None,
               frac: float = 0.8, progress=lambda x: x, generators: int | None = None,
               blocks: NormalBlocks | None = None) -> dict[int, list[Pole]]:
    """pLSCF poles at each model order.

    Parameters
    ----------
    f : (nf,) Hz, equally or unequally spaced, inside the fitted band.
    H : (nf, l, m) half spectra (Eq. (I.50)) or FRFs (outputs x references).
    orders : model orders ``n`` (each gives ``n m`` poles before filtering).
    band : (f_lo, f_hi) Hz; default the span of ``f``.
    beta : exponential-window decay rate [1/s] to correct (0 for none).
    weights : (nf,) optional frequency weighting (unity by default).
    generators : the order of the Toeplitz generators (default: the largest of ``orders``; at least that): a
        run that grows its maximum order gives every call the final cap, so that each order's poles are computed
        once, the same in every call.
    blocks : the normal equations' generators of these spectra (:func:`normal_blocks`, the same ``band``,
        ``weights``, ``frac``, of an order at least the largest of ``orders``), computed once for every call of a
        growing maximum order; ``f``, ``H``, ``band``, ``weights``, ``frac`` and ``generators`` are then not used.

    Returns ``{order: [Pole, ...]}`` with poles inside the band, ``Re lambda < 0``, sorted by
    frequency; ``f_hz``/``damping`` are the window-corrected values.
    """
    g = normal_blocks(f, H, orders, band, weights, frac, generators) if blocks is None else blocks
    orders = _orders_within(orders, g)
    (cR, cS, cT), (lo, hi), wc, dtp, p0 = g.c, g.band, g.wc, g.dtp, g.nmax   # p0: lag 0 in the generators
    l, m = cS.shape[1:]
    out: dict[int, list[Pole]] = {}
    for n in progress(orders):
        j = np.arange(n + 1)
        D = j[None, :] - j[:, None] + p0          # index of (k - j)
        R = cR[D]                                  # (n+1, n+1) Hermitian Toeplitz
        S = -cS[D]                                 # (n+1, n+1, l, m): S_o[j, k*m + r]
        T = cT[D]                                  # (n+1, n+1, l, m, m): T_o[j*m+r1, k*m+r2]
        S = np.moveaxis(S, 2, 0).reshape(l, n + 1, (n + 1) * m)
        T = np.moveaxis(T, 2, 0).transpose(0, 1, 3, 2, 4).reshape(l, (n + 1) * m, (n + 1) * m)
        RiS = np.linalg.solve(R, S.transpose(1, 0, 2).reshape(n + 1, l * (n + 1) * m))
        RiS = RiS.reshape(n + 1, l, (n + 1) * m).transpose(1, 0, 2)
        M = T.sum(axis=0) - np.conj(S).reshape(l * (n + 1), (n + 1) * m).T @ RiS.reshape(l * (n + 1), (n + 1) * m)
        k = n * m
        try:
            alow = -np.linalg.solve(M[:k, :k], M[:k, k:])
        except np.linalg.LinAlgError:
            alow = -np.linalg.lstsq(M[:k, :k], M[:k, k:], rcond=None)[0]
        C = np.zeros((k, k), dtype=complex)
        if n > 1:
            C[: k - m, m:] = np.eye(k - m)
        C[k - m:, :] = -np.concatenate([alow[i * m:(i + 1) * m].T for i in range(n)], axis=1)
        if m == 1:
            z = np.linalg.eigvals(C)
            V = np.ones((1, z.size), dtype=complex)
        else:
            z, V = np.linalg.eig(C)
        with np.errstate(divide="ignore", invalid="ignore"):
            s = np.log(z) / dtp
        lam = s + 1j * wc
        poles = _band_poles(n, z, lam, (lo, hi), beta, V[:m] / np.linalg.norm(V[:m], axis=0))
        poles.sort(key=lambda p: p.f_hz)
        out[n] = poles
    return out


def lscf_poles_auto(f: np.ndarray, Hs: np.ndarray, orders: Sequence[int] | np.ndarray,
                    band: tuple[float, float] | None = None, beta: float = 0.0, frac: float = 0.8,
                    generators: int | None = None, blocks: NormalBlocks | None = None,
                    columns: Sequence[int] | None = None) -> list[dict[int, list[Pole]]]:
    """:func:`lscf_poles` on each of ``nb`` single-output single-reference spectra ``Hs (nf, nb)`` at once.

    The same poles as ``[lscf_poles(f, Hs[:, b], ...) for b]`` (unit weights): the generators of
    all spectra come from one matrix product, ``R`` is shared, and every order's reduced normal
    equations, companion matrices and eigenvalues are solved as one batch (the per-point table).
    ``generators``: as in :func:`lscf_poles`. ``blocks``: the spectra's generators (:func:`auto_blocks`, computed
    once for a growing maximum order; ``Hs``, ``band``, ``frac``, ``generators`` then unused), of which the spectra
    ``columns`` (default all) are fitted.
    """
    g = auto_blocks(f, Hs, orders, band, frac, generators) if blocks is None else blocks
    cols = np.arange(g.c[1].shape[1]) if columns is None else np.asarray(columns, dtype=int)
    cR, cS, cT = g.c[0], g.c[1][:, cols], g.c[2][:, cols]
    orders = _orders_within(orders, g)
    nmax, (lo, hi), wc, dtp, nb = g.nmax, g.band, g.wc, g.dtp, cols.size
    out: list[dict[int, list[Pole]]] = [{} for _ in range(nb)]
    for n in orders:
        j = np.arange(n + 1)
        D = j[None, :] - j[:, None] + nmax
        R = cR[D]
        S = -np.moveaxis(cS[D], 2, 0)                # (nb, n+1, n+1)
        T = np.moveaxis(cT[D], 2, 0)
        RiS = np.linalg.solve(R, S.transpose(1, 0, 2).reshape(n + 1, nb * (n + 1)))
        RiS = RiS.reshape(n + 1, nb, n + 1).transpose(1, 0, 2)
        M = T - np.conj(S).transpose(0, 2, 1) @ RiS
        alow = -np.linalg.solve(M[:, :n, :n], M[:, :n, n:])[:, :, 0]     # (nb, n)
        C = np.zeros((nb, n, n), dtype=complex)
        if n > 1:
            C[:, : n - 1, 1:] = np.eye(n - 1)
        C[:, n - 1, :] = -alow
        zs = np.linalg.eigvals(C)
        with np.errstate(divide="ignore", invalid="ignore"):
            lams = np.log(zs) / dtp + 1j * wc
        for b in range(nb):
            z, lam = zs[b], lams[b]
            poles = _band_poles(n, z, lam, (lo, hi), beta, np.ones((1, z.size), dtype=complex))
            poles.sort(key=lambda p: p.f_hz)
            out[b][n] = poles
    return out


@dataclass(frozen=True)
class Stabilisation:
    """Poles of every order with their stability status, and the band they were fitted on."""

    poles: dict[int, list[Pole]]
    band: tuple[float, float]
    criteria: StabCriteria

    def stable(self, status: str = "s") -> list[Pole]:
        return [p for ps in self.poles.values() for p in ps if p.status == status]


def stabilisation(poles: dict[int, list[Pole]], band: tuple[float, float],
                  criteria: StabCriteria = StabCriteria(), known: Stabilisation | None = None) -> Stabilisation:
    """Label each pole against the nearest pole of the previous order.

    Status: ``o`` new, ``f`` frequency stable, ``d`` frequency and damping, ``v`` frequency and
    participation vector, ``s`` all three (criteria in :class:`StabCriteria`, computed on the
    identified, uncorrected poles, window correction being a common shift). ``known``: a stabilisation of the same
    poles at fewer orders (the same criteria): its labels of the orders both share from the first on are reused
    (a maximum order that grows labels only its new orders).
    """
    orders = sorted(poles)
    out: dict[int, list[Pole]] = {}
    prev: list[Pole] = []
    kn = sorted(known.poles) if known is not None and known.criteria == criteria else []
    reuse = bool(kn)
    for j, n in enumerate(orders):
        cur = poles[n]
        if reuse and known is not None and j < len(kn) and kn[j] == n:
            out[n] = prev = known.poles[n]
            continue
        reuse = False
        st = np.full(len(cur), "o")
        if prev and cur:                     # each pole against the previous order's pole nearest in frequency
            lp = np.array([q.lam for q in prev])
            lc = np.array([p.lam for p in cur])
            i = np.argmin(np.abs(lp.imag[None, :] - lc.imag[:, None]), axis=1)
            f1, z1 = pole_to_modal(lc)
            f0, z0 = pole_to_modal(lp[i])
            okf = np.abs(f1 - f0) <= criteria.df * f0
            okd = np.abs(z1 - z0) <= criteria.dd * np.abs(z0)
            okv = okf & (1.0 - _mac_rows(np.array([p.participation for p in cur]),
                                         np.array([prev[k].participation for k in i])) <= criteria.dv)
            st = np.where(okf, np.where(okd & okv, "s", np.where(okd, "d", np.where(okv, "v", "f"))), "o")
        labelled = [Pole(p.order, p.lam, p.lam_c, p.f_hz, p.damping, p.participation, str(t)) for p, t in zip(cur, st)]
        out[n] = labelled
        prev = labelled
    return Stabilisation(out, band, criteria)


def _pole_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``|lambda_a - lambda_b| / min(sigma_a, sigma_b)``: pole distance in units of decay rate."""
    sig = np.minimum(-a.real[:, None], -b.real[None, :])
    return np.abs(a[:, None] - b[None, :]) / np.maximum(sig, 1e-300)


def split_poles(stab: Stabilisation, cand: list[Pole], split: float) -> np.ndarray:
    """True for a candidate that shares its peak with another pole of the same order.

    A pole ``p`` is *split* when another pole of its order (any status, inside the band) lies
    within ``split * sigma_p`` of it (``|lambda_o - lambda_p| < split * (-Re lambda_p)``): the
    model then describes one resonance with two poles -- typically the physical pole and a
    broad spurious one fitting the random error of the correlogram estimate -- and the
    physical pole's damping depends on how the two share the peak, so it is not a converged
    estimate of the mode.
    """
    out = np.zeros(len(cand), dtype=bool)
    by_order: dict[int, list[int]] = {}
    for i, p in enumerate(cand):
        by_order.setdefault(p.order, []).append(i)
    for n, idx in by_order.items():              # every candidate of an order against the order's other poles
        lo = np.array([q.lam for q in stab.poles.get(n, [])], dtype=complex)
        lc = np.array([cand[i].lam for i in idx], dtype=complex)
        if lo.size:
            hit = (np.abs(lo[None, :] - lc[:, None]) < split * -lc.real[:, None]) & (lo[None, :] != lc[:, None])
            out[idx] = hit.any(axis=1)
    return out


def select_physical(stab: Stabilisation, min_fraction: float = 0.25, min_count: int = 3,
                    radius: float = 0.5, split: float = 4.0, statuses: tuple[str, ...] = ("s",),
                    edges: tuple[float | None, float | None] | None = None) -> list[Pole]:
    """Automatic selection of physical poles by clustering the stable poles.

    Candidates: stable (``s``) poles with ``0 < zeta < zeta_max`` away from the band edges.
    Two poles are neighbours when ``|lambda_1 - lambda_2| < radius * min(sigma_1, sigma_2)``
    (a distance in units of the pole's own decay rate, so that a lightly damped mode and a
    noise pole one bandwidth away are told apart, which a 1 % frequency tolerance cannot do).
    Greedily, the candidate with most neighbours from other orders seeds a cluster (its
    nearest neighbour of each order); a cluster counts as a physical mode when it spans at
    least ``max(min_count, min_fraction * n_orders)`` orders. Returned per cluster: a pole whose
    ``lam``/``lam_c`` are the cluster medians (real and imaginary parts separately), with the
    seed's participation vector; ``order`` is the number of orders in the cluster. Of two
    clusters closer than ``2 radius`` decay rates only the larger is kept.

    The medians are taken over the cluster members that are not *split* (:func:`split_poles`,
    another pole of the same order within ``split`` decay rates: an over-modelled peak whose
    physical pole is not converged); only when every member is split are all of them used.
    The whole cluster still decides whether the mode is physical. ``split=0`` turns this off.
    On the virtual S15 record at orders 8-64 the QEPAS peak is shared by the physical pole and
    a broad companion at most orders; the median over all members scattered 2.4x the
    finite-record limit over seeds (-26 % on seed 1), the median over unsplit members
    reaches it (docs/oma.md). ``edges``: the margins [Hz] at the low and high band edge (``None``: the
    criteria's ``edge`` fraction of the band). ``statuses``: the stabilisation labels that make a candidate
    (``("s", "v")`` also takes poles stable in frequency and vector but not in damping, as the
    heavily damped modes of noisy records are when a final estimator fits the damping anyway).
    """
    c = stab.criteria
    lo, hi = stab.band
    e = c.edge * (hi - lo)
    e_lo, e_hi = [e if x is None else x for x in (edges or (None, None))]
    cand = [p for st in statuses for p in stab.stable(st)
            if 0 < pole_to_modal(p.lam)[1] < c.zeta_max and lo + e_lo < p.f_hz < hi - e_hi]
    if not cand:
        return []
    lam = np.array([p.lam for p in cand])
    order = np.array([p.order for p in cand])
    near = _pole_distance(lam, lam) < radius
    near &= order[:, None] != order[None, :]
    need = max(min_count, int(np.ceil(min_fraction * len(stab.poles))))
    is_split = split_poles(stab, cand, split) if split > 0 else np.zeros(len(cand), dtype=bool)
    free = np.ones(len(cand), dtype=bool)
    chosen = []
    while free.any():
        counts = np.where(free, (near & free[None, :]).sum(axis=1), -1)
        seed = int(np.argmax(counts))
        members = [seed]
        d = _pole_distance(lam[seed:seed + 1], lam)[0]
        nb = np.flatnonzero(near[seed] & free)
        nb = nb[np.lexsort((d[nb], order[nb]))]         # by order, then distance (a tie: the first index)
        members += nb[np.r_[True, order[nb][1:] != order[nb][:-1]]].tolist() if nb.size else []   # nearest per order
        free[members] = False
        free[seed] = False
        if len(members) < need:
            if counts[seed] + 1 < need:
                break
            continue
        use = [i for i in members if not is_split[i]] or members
        lw = np.median(lam[use].real) + 1j * np.median(lam[use].imag)
        lcs = np.array([cand[i].lam_c for i in use])
        lc = np.median(lcs.real) + 1j * np.median(lcs.imag)
        fc, zc = pole_to_modal(lc)
        chosen.append(Pole(len(members), complex(lw), complex(lc), float(fc), float(zc),
                           cand[seed].participation, "s"))
    # a noise pole splitting off a physical one leaves a second, smaller cluster next to it:
    # of clusters closer than ``2 radius`` decay rates keep the one spanning more orders
    chosen.sort(key=lambda p: -p.order)
    kept: list[Pole] = []
    for p in chosen:
        if all(_pole_distance(np.array([p.lam]), np.array([q.lam]))[0, 0] >= 2 * radius for q in kept):
            kept.append(p)
    kept.sort(key=lambda p: p.f_hz)
    return kept


def frequency_unit(band: tuple[float, float]) -> tuple[float, str]:
    """Axis scale and unit for a band [Hz]: kHz when its upper edge is at least 2 kHz, else Hz."""
    return (1e3, "kHz") if band[1] >= 2000.0 else (1.0, "Hz")


def plot_stabilisation(stab: Stabilisation, f: np.ndarray, spectrum: np.ndarray, selected: Sequence[Pole] = (),
                       ax=None, title: str = "Stabilisation diagram (PolyMAX)"):
    """Stabilisation diagram over the spectrum amplitude (thesis Fig. I.17); Hz or kHz from the band."""
    import matplotlib.pyplot as plt

    if ax is None:
        fig, ax = plt.subplots(figsize=(9, 5.2))
    else:
        fig = ax.figure
    sc, unit = frequency_unit(stab.band)
    style = {"o": ("o", "0.7", "new"), "f": ("^", "tab:blue", "f stable"), "d": ("d", "tab:orange", "f, ζ stable"),
             "v": ("v", "tab:purple", "f, vector stable"), "s": ("s", "tab:red", "stable (s)")}
    for st, (mk, col, lab) in style.items():
        pts = [(p.lam.imag / (2 * np.pi), p.order) for ps in stab.poles.values() for p in ps if p.status == st]
        if pts:
            x, yv = zip(*pts)
            ax.scatter(np.array(x) / sc, yv, marker=mk, s=10 if st != "s" else 16, facecolors="none",
                       edgecolors=col, linewidths=0.8, label=lab)
    for p in selected:
        ax.axvline(p.f_hz / sc, color="k", lw=0.6, ls=":")
    ax.set_xlabel(f"frequency [{unit}]")
    ax.set_ylabel("model order")
    ax.set_xlim(stab.band[0] / sc, stab.band[1] / sc)
    ax2 = ax.twinx()
    ax2.semilogy(f / sc, np.abs(spectrum), color="k", lw=0.8)
    ax2.set_ylabel("|spectrum|")
    ax.set_title(title)
    # the legend in its own strip under the axes: it covers neither the title nor the poles and the spectrum
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", fontsize=7, ncol=5, frameon=False, bbox_to_anchor=(0.5, 0.0))
    fig.tight_layout(rect=(0.0, 0.07, 1.0, 1.0))
    return fig
