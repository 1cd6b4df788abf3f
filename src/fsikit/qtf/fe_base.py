"""The fork's base from the plane-stress FE model: Timoshenko prongs on a Craig-Bampton base.

Why. The beam model of Eq. (I.1) (two Euler-Bernoulli beams B/2 wide joined by springs k) cannot
be predictive for a stubby fork: S15's base is wider than long (B = 6 mm, L_b = 3.6 mm) and its
prongs are short (L_p/b = 4.7, where Euler-Bernoulli is 15-27 % high on modes 2-3). With
``beam.theory = "timoshenko-fe-base"`` (the default when ``coupling.stiffness = "fe"``) each
family is a Timoshenko prong attached to the FE model of the base, with no coupling spring and
no fitted parameter.

Substructure. The plane-stress FE block (:mod:`fsikit.qtf.fe`: same material, mesh and mount)
of the base plus the first ``ROOT_OFFSET * b`` of each prong, where the prong's stress field is
already beam-like (Saint-Venant); each prong is cut there by a rigid section with the beam's
generalised coordinates ``q = (w, psi, u)`` (``u_x = w``, ``u_y = u - (x - a) psi``, a the
prong axis). Craig-Bampton reduction: static constraint modes for q, fixed-interface modes
(mass-normalised, ``Omega_n^2``) for the interior, so the base's dynamic stiffness is::

    D(s) = K_qq + s^2 M_qq - s^4 C diag(1 / (Omega_n^2 + s^2)) C^T

The mirror ``x -> -x`` splits the two interfaces: antisymmetric (QEPAS) family
``q_left = diag(-1, -1, 1) q_right``, symmetric ``diag(1, 1, -1)``; per prong
``K_f = E^T K E / 2``, ``C_f = E^T C / sqrt 2``. The prong (state ``(w, psi, M, V)``,
:func:`fsikit.qtf.stepped.timoshenko_transfer`) exerts ``(-V_0, M_0)`` on the base, and its axial
bar (free tip; ``EA``, ``rho A`` of each segment) the force ``N_0``. Condensing the axial and
modal unknowns gives the start columns ``y_0 = [I; Z(s)] (w, psi)`` of the transfer-matrix
solver; the characteristic function is the determinant of the whole (6 + n) system, entire in
s. Deflections at abscissae x < x_0 = L_b + ROOT_OFFSET b (inside the FE part) are those of
the interface, ``w(x_0)``, and loads there act at x_0 (reciprocal, so G_ij(x, xi) = G_ji(xi, x)).
No fluid load acts on the FE part.

Verified against the whole-fork FE (S15, first four modes of each family including the
prongs' axial mode, which this model has): within 0.05 % (tests/qtf/test_qtf_fe.py).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass

import numpy as np

from fsikit.errors import InputError

__all__ = ["ROOT_OFFSET", "N_BASE_MODES", "FeBase", "substructure", "start_columns", "characteristic",
           "shear_coefficient"]

CACHE_VERSION = 1
#: the FE part reaches this many root widths into each prong (the rigid interface section)
ROOT_OFFSET = 0.5
#: fixed-interface modes of the base kept (S15: the lowest at 427 kHz, 28x the QEPAS mode)
N_BASE_MODES = 24
_MIRROR = {"antisymmetric": np.diag([-1.0, -1.0, 1.0]), "symmetric": np.diag([1.0, 1.0, -1.0])}


def shear_coefficient(nu: float) -> float:
    """Cowper's (1966) shear coefficient of a rectangular section, ``10 (1 + nu) / (12 + 11 nu)``."""
    return 10 * (1 + nu) / (12 + 11 * nu)


@dataclass(frozen=True)
class FeBase:
    """Craig-Bampton base per family: ``K``, ``M`` (3, 3) [N/m, N, N m], ``C`` (3, n), ``w2`` (n,)
    [rad^2/s^2] (``family`` -> tuple), the interface abscissa ``x0`` [m] and the prongs' axial bars
    ``axial`` = ((length [m], EA [N], rho A [kg/m]), ...) root to tip."""

    x0: float
    families: dict
    axial: tuple[tuple[float, float, float], ...]

    def mats(self, family: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        K, M, C, w2 = self.families[family]
        return np.asarray(K), np.asarray(M), np.asarray(C).reshape(3, -1), np.asarray(w2)


def _axial(fb: FeBase, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(T[1, 0], T[1, 1]) of the prongs' axial transfer (u, N) root -> tip (entire in s)."""
    T = None
    for d, EA, rhoA in fb.axial:
        g2 = s * s * rhoA / EA
        z2 = g2 * d * d
        ch = np.cosh(np.sqrt(z2 + 0j))
        with np.errstate(all="ignore"):
            shg = np.where(np.abs(z2) < 1e-8, d * (1 + z2 / 6), np.sinh(np.sqrt(z2 + 0j)) / np.sqrt(z2 + 0j) * d)
        Tj = np.stack([np.stack([ch, shg / EA], -1), np.stack([EA * g2 * shg, ch], -1)], -2)
        T = Tj if T is None else Tj @ T
    return T[..., 1, 0], T[..., 1, 1]


def start_columns(fb: FeBase, family: str, s) -> np.ndarray:
    """Start columns (..., 4, 2) of the prong at x0: ``y_0 = [w, psi, M_0, V_0] = Y (w, psi)``.

    ``(-V_0, M_0) = D_2(s) (w, psi)``, D_2 the base's dynamic stiffness with the axial bar
    (``N_0 = -T10/T11 u``) and the interior modes condensed (Schur complement)."""
    s = np.asarray(s, dtype=complex)
    K, M, C, w2 = fb.mats(family)
    s2 = (s * s)[..., None, None]
    with np.errstate(all="ignore"):
        D = K + s2 * M - (s2 * s2) * np.einsum("in,...n,jn->...ij", C, 1.0 / (w2 + s2[..., 0, :1]), C)
    t10, t11 = _axial(fb, s)
    D = D.copy()
    D[..., 2, 2] = D[..., 2, 2] + t10 / t11
    D2 = D[..., :2, :2] - D[..., :2, 2:] * D[..., 2:, :2] / D[..., 2:, 2:]
    Y = np.zeros(s.shape + (4, 2), complex)
    Y[..., 0, 0] = Y[..., 1, 1] = 1.0
    Y[..., 2, :] = D2[..., 1, :]
    Y[..., 3, :] = -D2[..., 0, :]
    return Y


def characteristic(fb: FeBase, family: str, T: np.ndarray, s) -> np.ndarray:
    """Determinant of the coupled system (prong tip free, axial tip free, base equilibrium, base
    modes), entire in s; ``T`` (..., 4, 4) the prong's transfer x0 -> L. Unknowns
    ``(w, psi, u, M_0, V_0, N_0, eta)``; rows scaled to O(1)."""
    s = np.asarray(s, dtype=complex)
    K, M, C, w2 = fb.mats(family)
    n = w2.size
    s2 = s * s
    A = np.zeros(s.shape + (6 + n, 6 + n), complex)
    A[..., 0:2, 0:2] = T[..., 2:, 0:2]
    A[..., 0:2, 3:5] = T[..., 2:, 2:]
    t10, t11 = _axial(fb, s)
    A[..., 2, 2], A[..., 2, 5] = t10, t11
    k = np.abs(K).max()
    A[..., 3:6, 0:3] = (K + s2[..., None, None] * M) / k
    A[..., 3:6, 6:] = s2[..., None, None] * C / k
    A[..., 3, 4] += 1.0 / k
    A[..., 4, 3] -= 1.0 / k
    A[..., 5, 5] -= 1.0 / k
    A[..., 6:, 0:3] = s2[..., None, None] * C.T / w2[:, None]
    A[..., np.arange(6, 6 + n), np.arange(6, 6 + n)] = 1.0 + s2[..., None] / w2
    return np.linalg.det(A)


def _base_mesh(case, across: int):
    """The FE mesh of the base plus the first ROOT_OFFSET b of each prong (a cut of the fork's mesh)."""
    from skfem import MeshTri

    from fsikit.qtf.fe import CORNER, feature_size, grid_mesh, outline

    g = case.geometry
    ax, b = g.prong_spacing / 2 + g.prong_width / 2, g.prong_width
    yc = g.base_length + ROOT_OFFSET * b
    rects = outline(case) + [(sd * ax - b / 2, sd * ax + b / 2, g.base_length, yc) for sd in (-1.0, 1.0)]
    a = feature_size(case)
    m = grid_mesh(rects, a / across, CORNER * a)
    keep = m.p[1, m.t].mean(0) < yc
    used, inv = np.unique(m.t[:, keep], return_inverse=True)
    return MeshTri(np.ascontiguousarray(m.p[:, used]), inv.reshape(3, -1).astype(np.int64)), ax, yc


def _interface(basis, comp, ax: float, b: float, yc: float, tol: float):
    """Boundary dofs (both cuts) and R (nB, 6): their displacement for q = (w, psi, u) right, left."""
    loc = basis.doflocs
    idx, cols = [], []
    for j, side in enumerate((1.0, -1.0)):
        on = np.nonzero((np.abs(loc[1] - yc) < tol) & (np.abs(loc[0] - side * ax) <= b / 2 + tol))[0]
        idx.append(on)
        cols.append(j)
    B = np.concatenate(idx)
    R = np.zeros((B.size, 6))
    row = 0
    for j, on in zip(cols, idx):
        sl = slice(row, row + on.size)
        cx = comp[on] == 0
        R[sl, 3 * j] = cx
        R[sl, 3 * j + 1] = np.where(cx, 0.0, -(loc[0, on] - (1.0 if j == 0 else -1.0) * ax))
        R[sl, 3 * j + 2] = ~cx
        row += on.size
    return B, R


def _reduce(case, across: int) -> dict:
    """Craig-Bampton matrices of the base substructure, per family (JSON-ready lists)."""
    from scipy.sparse.linalg import eigsh, splu
    from threadpoolctl import threadpool_limits

    from fsikit.qtf.fe import _assemble, _clamp, _components, material_matrix

    g = case.geometry
    mesh, ax, yc = _base_mesh(case, across)
    Q, rho = material_matrix(case)
    basis, K, M = _assemble(mesh, Q, rho, g.thickness)
    fixed = basis.get_dofs(mesh.facets_satisfying(_clamp(case))).all()
    B, R = _interface(basis, _components(basis), ax, g.prong_width, yc, 1e-9 * case.length)
    interior = np.setdiff1d(np.arange(basis.N), np.concatenate([B, fixed]))
    K, M = K.tocsr(), M.tocsr()
    KII, MII = K[interior][:, interior].tocsc(), M[interior][:, interior].tocsc()
    KIB, MIB = K[interior][:, B] @ R, M[interior][:, B] @ R
    with threadpool_limits(1):
        Psi = -splu(KII).solve(KIB)                                  # constraint modes (interior part)
        w2, Phi = eigsh(KII, k=N_BASE_MODES, M=MII, sigma=0.0, which="LM", tol=1e-10)
    Kqq = R.T @ (K[B][:, B] @ R) + KIB.T @ Psi
    Mqq = R.T @ (M[B][:, B] @ R) + MIB.T @ Psi + Psi.T @ MIB + Psi.T @ (MII @ Psi)
    Cq = (MIB.T + (MII @ Psi).T) @ Phi                              # mass coupling q <-> base modes
    out = {}
    for fam, S in _MIRROR.items():
        E = np.vstack([np.eye(3), S])
        Cf = E.T @ Cq / np.sqrt(2)
        keep = np.abs(Cf).max(0) > 1e-9 * np.abs(Cf).max()           # the family's own base modes
        out[fam] = ((E.T @ Kqq @ E / 2).tolist(), (E.T @ Mqq @ E / 2).tolist(), Cf[:, keep].tolist(),
                    w2[keep].tolist())
    return {"families": out, "x0": yc, "dofs": int(basis.N)}


def substructure(case, across: int = 2) -> FeBase:
    """The FE base of a case (cached under ``$FSIKIT_CACHE/qtf_fe``, keyed like the FE modes)."""
    from fsikit.io.atomic import write_json
    from fsikit.qtf.fe import _key, cache_dir

    g = case.geometry
    first = g.segments()[0][0]
    if first <= ROOT_OFFSET * g.prong_width:
        raise InputError(f"the first prong segment ({first:g} m) must be longer than {ROOT_OFFSET:g} x its width "
                         "for the FE base (beam.theory)", field="geometry.sections")
    key = hashlib.sha256(f"base{CACHE_VERSION}-{ROOT_OFFSET}-{N_BASE_MODES}-{_key(case, 2 * across, 0)}".encode())
    path = cache_dir() / f"base_{key.hexdigest()[:32]}.json"
    data = None
    if path.exists():
        try:
            data = json.loads(path.read_text())
        except (OSError, ValueError):
            data = None
    if data is None:
        data = _reduce(case, 2 * across)
        try:
            write_json(path, data)
        except OSError:
            pass
    E, rho, h = case.material.youngs_modulus, case.material.density, g.thickness
    segs = g.segments()
    axial = [(d, E * h * w, rho * h * w) for d, w in segs]
    axial[0] = (segs[0][0] - ROOT_OFFSET * g.prong_width,) + axial[0][1:]
    fams = {f: tuple(v) for f, v in data["families"].items()}
    return FeBase(x0=float(data["x0"]), families=fams, axial=tuple(axial))
