"""Void fraction eps [-] per cell from particle positions and radii, selected by name.

Models (``MODELS``):

``centre``
    The whole particle volume goes to the cell that holds its centre (any mesh).
``divided``
    Each sphere is cut into ``n_shells`` equal-volume shells x ``n_dirs`` equal-solid-angle
    sectors; each sub-volume (V_p / (n_shells n_dirs)) goes to the cell holding its point
    (any mesh).
``analytic``
    The exact sphere-box overlap volume with every cell of a CartesianMesh
    (coupler/kernels_overlap.py).

Solid volume is conserved exactly: sum_c (1 - eps_c) V_c equals the particle volume inside the
domain (per model: the volumes of the centres / sub-volume points / sphere parts inside the
mesh) to rounding, before clipping. Optional diffusion smoothing (``smoothing_length`` [m],
e.g. for cells smaller than ~3 d) moves solid volume between face neighbours in flux form, so
it conserves it too. Finally eps is clipped at ``eps_min``; every clipped cell is counted and the
solid volume removed by the clip is reported (``VoidFraction.n_clipped``, ``clipped_volume``).

Accumulation is sequential in particle order (np.bincount), so results do not depend on the
thread count.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from .kernels_overlap import cumulative_volume, sphere_box_volume
from .mesh import CartesianMesh

MODELS = ("centre", "divided", "analytic")
DEFAULT_EPS_MIN = 0.1


@dataclass
class VoidFraction:
    """Result of :func:`compute`.

    eps: ndarray(float, shape=(n_cells,)) [-] after smoothing and clipping, in [eps_min, 1].
    solid_volume: ndarray(float, shape=(n_cells,)) [m^3] after smoothing, before clipping.
    particle_volume_in_domain [m^3]: what sum(solid_volume) must equal.
    n_clipped: cells whose eps fell below eps_min; clipped_volume [m^3] the solid volume removed.
    weights: the per-particle cell weights of the model (:class:`ParticleWeights`).
    smoothing_length [m]: the diffusion length applied to the solid volume (0 = none).
    """

    eps: np.ndarray
    solid_volume: np.ndarray
    particle_volume_in_domain: float
    n_clipped: int
    clipped_volume: float
    eps_min: float
    model: str
    weights: "ParticleWeights | None" = None
    smoothing_length: float = 0.0

    @property
    def conservation_error(self) -> float:
        """|sum solid_volume - particle volume in domain| / particle volume in domain [-]."""
        ref = self.particle_volume_in_domain
        return abs(float(np.sum(self.solid_volume)) - ref) / ref if ref > 0 else 0.0


def sub_volume_points(n_shells: int = 3, n_dirs: int = 16) -> np.ndarray:
    """Unit-sphere representative points of equal-volume sub-volumes, ndarray(shape=(k,3)) [-].

    Shell s spans radii ((s/n)^(1/3), ((s+1)/n)^(1/3)); its points sit at the radius that
    halves its volume, in Fibonacci-lattice directions (equal solid angles) turned by the
    golden angle from shell to shell so the points of successive shells do not line up.
    """
    if n_shells < 1 or n_dirs < 1:
        raise ValueError(f"n_shells={n_shells}, n_dirs={n_dirs}: both must be >= 1")
    golden = math.pi * (3.0 - math.sqrt(5.0))
    k = np.arange(n_dirs)
    zc = 1.0 - (2.0 * k + 1.0) / n_dirs
    rr = np.sqrt(1.0 - zc * zc)
    pts = []
    for s in range(n_shells):
        r = (0.5 * (s / n_shells + (s + 1) / n_shells)) ** (1.0 / 3.0)
        phi = golden * k + s * golden
        pts.append(r * np.stack([rr * np.cos(phi), rr * np.sin(phi), zc], axis=1))
    return np.concatenate(pts)


@njit(cache=True)
def _axis_range(c, r, lo, h, n):
    i0 = int(math.floor((c - r - lo) / h))
    i1 = int(math.floor((c + r - lo) / h))
    return max(i0, 0), min(i1, n - 1)


@njit(cache=True, parallel=True)
def _analytic_kernel(x, r, lo, hi, h, n, m, cells, vols, vin):
    nx, ny = n[0], n[1]
    for p in prange(x.shape[0]):
        R = r[p]
        for q in range(m * m * m):
            cells[p, q] = -1
            vols[p, q] = 0.0
        i0, i1 = _axis_range(x[p, 0], R, lo[0], h[0], n[0])
        j0, j1 = _axis_range(x[p, 1], R, lo[1], h[1], n[1])
        k0, k1 = _axis_range(x[p, 2], R, lo[2], h[2], n[2])
        vin[p] = sphere_box_volume(x[p], R, lo, hi)
        if i1 < i0 or j1 < j0 or k1 < k0 or vin[p] == 0.0:
            continue
        if i0 == i1 and j0 == j1 and k0 == k1:
            cells[p, 0] = i0 + nx * (j0 + ny * k0)
            vols[p, 0] = vin[p]
            continue
        mi, mj, mk = i1 - i0 + 2, j1 - j0 + 2, k1 - k0 + 2
        # node offsets from the centre, clipped to [-R, R]; the outer nodes sit on the domain
        # bounds when the sphere sticks out, so the part outside is dropped
        cum = np.empty((mi, mj, mk))
        for a in range(mi):
            xa = min(max(lo[0] + (i0 + a) * h[0] - x[p, 0], -R), R)
            for b in range(mj):
                yb = min(max(lo[1] + (j0 + b) * h[1] - x[p, 1], -R), R)
                for c in range(mk):
                    zc = min(max(lo[2] + (k0 + c) * h[2] - x[p, 2], -R), R)
                    if xa == -R or yb == -R or zc == -R:
                        cum[a, b, c] = 0.0
                    else:
                        cum[a, b, c] = cumulative_volume(xa, yb, zc, R)
        q = 0
        for a in range(mi - 1):
            for b in range(mj - 1):
                for c in range(mk - 1):
                    v = (cum[a + 1, b + 1, c + 1] - cum[a, b + 1, c + 1] - cum[a + 1, b, c + 1]
                         + cum[a, b, c + 1] - cum[a + 1, b + 1, c] + cum[a, b + 1, c]
                         + cum[a + 1, b, c] - cum[a, b, c])
                    cells[p, q] = (i0 + a) + nx * ((j0 + b) + ny * (k0 + c))
                    vols[p, q] = v
                    q += 1


def analytic_overlaps(mesh: CartesianMesh, x, radius):
    """Per-particle cell overlaps: (cells (n,m^3) int64, -1 = unused; volumes (n,m^3) [m^3];
    sphere volume inside the box (n,) [m^3])."""
    if not isinstance(mesh, CartesianMesh):
        raise ValueError("void-fraction model 'analytic' needs a CartesianMesh (uniform box); "
                         "use 'divided' or 'centre' on a general mesh")
    x = np.ascontiguousarray(x, float)
    r = np.ascontiguousarray(radius, float)
    rmax = float(r.max()) if r.size else 0.0
    m = int(min(mesh.shape.max(), math.floor(2.0 * rmax / mesh.h.min()) + 2))
    cells = np.empty((x.shape[0], m**3), np.int64)
    vols = np.empty((x.shape[0], m**3))
    vin = np.empty(x.shape[0])
    _analytic_kernel(x, r, mesh.lo, mesh.hi, mesh.h, mesh.shape, m, cells, vols, vin)
    return cells, vols, vin


def _check_particles(x, radius):
    x = np.asarray(x, float).reshape(-1, 3)
    radius = np.broadcast_to(np.asarray(radius, float), (x.shape[0],)).copy()
    if not np.all(np.isfinite(x)):
        raise ValueError("particle positions x must be finite [m]")
    if not np.all((radius > 0) & np.isfinite(radius)):
        raise ValueError("particle radii must be finite and > 0 [m]")
    return x, radius


@dataclass
class ParticleWeights:
    """How each particle's volume is divided among cells, as flat entries: particle ``rows``
    (m,) int64, ``cells`` (m,) int64 and weights ``w`` (m,) [-] summing to 1 over each
    particle's entries (the part of the particle inside the mesh, renormalised). Particles with
    no entry lie wholly outside the mesh. The momentum exchange (coupler/exchange.py) uses the
    same weights, so a particle's drag goes where its volume goes."""

    rows: np.ndarray
    cells: np.ndarray
    w: np.ndarray
    n_particles: int

    @property
    def inside(self) -> np.ndarray:
        """(n,) bool: the particle has volume in the mesh."""
        m = np.zeros(self.n_particles, bool)
        m[self.rows] = True
        return m

    @classmethod
    def from_cells(cls, cells) -> "ParticleWeights":
        """Every particle wholly in one cell (-1: outside)."""
        c = np.asarray(cells, np.int64)
        ok = np.flatnonzero(c >= 0)
        return cls(rows=ok, cells=c[ok], w=np.ones(ok.size), n_particles=c.size)


def periodic_images(mesh, x, radius, periodic):
    """Copies of the spheres that cross a periodic boundary of the mesh, shifted by the period.

    periodic (3,) [m]: the period per axis (0 = not periodic), equal to the mesh's extent there
    (a cyclic fluid mesh). Returns (x (k,3), radius (k,), owner (k,)): every sphere followed by
    its images, owner the row of the sphere each one belongs to."""
    per = np.asarray(periodic, float).reshape(3)
    ext = np.asarray(mesh.hi, float) - np.asarray(mesh.lo, float)
    for a in range(3):
        if per[a] > 0 and abs(per[a] - ext[a]) > 1e-9 * ext[a]:
            raise ValueError(f"periodic length {per[a]} m along axis {a} differs from the fluid mesh's "
                             f"extent {ext[a]} m: a periodic void fraction needs the two to coincide")
    n = x.shape[0]
    lo, hi = np.asarray(mesh.lo, float), np.asarray(mesh.hi, float)
    below = (x - radius[:, None] < lo) & (per > 0)      # needs an image shifted by +L
    above = (x + radius[:, None] > hi) & (per > 0)      # by -L
    xs, rs, own = [x], [radius], [np.arange(n)]
    for combo in itertools.product((0, 1, -1), repeat=3):
        if combo == (0, 0, 0):
            continue
        ok = np.ones(n, bool)
        for a, sgn in enumerate(combo):
            if sgn == 1:
                ok &= below[:, a]
            elif sgn == -1:
                ok &= above[:, a]
        k = np.flatnonzero(ok)
        if k.size:
            xs.append(x[k] + np.asarray(combo, float) * per)
            rs.append(radius[k])
            own.append(k)
    return np.concatenate(xs), np.concatenate(rs), np.concatenate(own)


def _normalised(rows, cells, vols, n) -> ParticleWeights:
    # the 8-corner differences of the exact overlaps can be -1e-20 m^3 where a sphere barely
    # touches a cell: a weight must not be negative (it would make that cell's Ksl < 0)
    vols = np.maximum(vols, 0.0)
    tot = np.bincount(rows, vols, n)
    keep = (tot[rows] > 0) & (vols > 0)
    rows, cells, vols = rows[keep], cells[keep], vols[keep]
    return ParticleWeights(rows=rows, cells=cells, w=vols / tot[rows], n_particles=n)


def solid_volume(mesh, x, radius, model: str = "centre", cells=None, n_shells: int = 3, n_dirs: int = 16,
                 return_weights: bool = False, periodic=None):
    """Solid volume per cell (n_cells,) [m^3] and the particle volume inside the domain [m^3]
    (and, with ``return_weights``, the per-particle :class:`ParticleWeights`).

    x (n,3) [m], radius (n,) [m]; ``cells`` (n,) the particles' cells if already located;
    ``periodic`` (3,) [m]: periods of the axes along which the mesh is cyclic (0 = not), where a
    sphere's part beyond the boundary counts at the opposite side (not for ``centre``).
    """
    if model not in MODELS:
        raise ValueError(f"void-fraction model {model!r} unknown; allowed: {', '.join(MODELS)}")
    x, radius = _check_particles(x, radius)
    n = x.shape[0]
    owner = None
    if periodic is not None and np.any(np.asarray(periodic, float) > 0) and model != "centre":
        x, radius, owner = periodic_images(mesh, x, radius, periodic)
        cells = None
    vp = 4.0 / 3.0 * math.pi * radius**3
    nc = mesh.n_cells
    own = np.arange(x.shape[0]) if owner is None else owner
    if model == "centre":
        c = mesh.locate(x) if cells is None else np.asarray(cells, np.int64)
        ok = c >= 0
        out = np.bincount(c[ok], vp[ok], nc), float(np.sum(vp[ok]))
        wts = ParticleWeights.from_cells(c) if return_weights else None
    elif model == "divided":
        pts = sub_volume_points(n_shells, n_dirs)
        k = pts.shape[0]
        sub = (x[:, None, :] + radius[:, None, None] * pts[None]).reshape(-1, 3)
        hint = None if cells is None else np.repeat(np.asarray(cells, np.int64), k)
        c = mesh.locate(sub, hint=hint)
        w = np.repeat(vp / k, k)
        ok = c >= 0
        out = np.bincount(c[ok], w[ok], nc), float(np.sum(w[ok]))
        wts = (_normalised(np.repeat(own, k)[ok], c[ok], w[ok], n) if return_weights else None)
    else:
        cid, vol, vin = analytic_overlaps(mesh, x, radius)
        ok = cid >= 0
        out = np.bincount(cid[ok], vol[ok], nc), float(np.sum(vin))
        wts = None
        if return_weights:
            rows = np.broadcast_to(own[:, None], cid.shape)[ok]
            wts = _normalised(rows, cid[ok], vol[ok], n)
    return (*out, wts) if return_weights else out


@njit(cache=True)
def _diffuse(vs, vol, own, nei, coef, kappa, sweeps):
    flux = np.empty(own.shape[0])
    for _ in range(sweeps):
        for f in range(own.shape[0]):
            flux[f] = kappa * coef[f] * (vs[nei[f]] / vol[nei[f]] - vs[own[f]] / vol[own[f]])
        for f in range(own.shape[0]):
            vs[own[f]] += flux[f]
            vs[nei[f]] -= flux[f]


def smooth(mesh, vs, length: float) -> np.ndarray:
    """Diffuse solid volume ``vs`` (n_cells,) [m^3] over ``length`` [m] (Gaussian spread of
    standard deviation ``length`` per axis, D t = length^2 / 2), conserving sum(vs) to rounding.

    Explicit flux form between face neighbours with no flux through the boundary; each sweep
    uses kappa <= V / (2 sum_f A_f/delta_f), which keeps vs >= 0.
    """
    if not (length >= 0 and math.isfinite(length)):
        raise ValueError(f"smoothing_length = {length} must be finite and >= 0 [m]")
    vs = np.array(vs, float)
    if length == 0:
        return vs
    own, nei, coef = mesh.internal_faces()
    vol = np.asarray(mesh.cell_volumes, float)
    csum = np.bincount(own, coef, mesh.n_cells) + np.bincount(nei, coef, mesh.n_cells)
    kmax = 0.5 * float(np.min(vol / np.where(csum > 0, csum, np.inf)))
    total = 0.5 * length * length
    sweeps = max(1, int(math.ceil(total / kmax)))
    _diffuse(vs, vol, np.ascontiguousarray(own, np.int64), np.ascontiguousarray(nei, np.int64),
             np.ascontiguousarray(coef, float), total / sweeps, sweeps)
    return vs


def compute(mesh, x, radius, model: str = "centre", eps_min: float = DEFAULT_EPS_MIN,
            smoothing_length: float = 0.0, cells=None, periodic=None, **model_args) -> VoidFraction:
    """Void fraction of the particles (x (n,3) [m], radius (n,) [m]) on ``mesh``.

    eps_min [-] in (0, 1): the lower clip (default 0.1); smoothing_length [m] >= 0 (the
    smoothing does not cross periodic boundaries); periodic: see :func:`solid_volume`.
    """
    if not (0.0 < eps_min < 1.0):
        raise ValueError(f"eps_min = {eps_min} must lie in (0, 1)")
    vs, vin, wts = solid_volume(mesh, x, radius, model, cells=cells, return_weights=True, periodic=periodic,
                                **model_args)
    vs = smooth(mesh, vs, smoothing_length)
    vol = np.asarray(mesh.cell_volumes, float)
    eps = 1.0 - vs / vol
    low = eps < eps_min
    clipped = float(np.sum((eps_min - eps[low]) * vol[low]))
    eps = np.clip(eps, eps_min, 1.0)
    return VoidFraction(eps=eps, solid_volume=vs, particle_volume_in_domain=vin,
                        n_clipped=int(np.count_nonzero(low)), clipped_volume=clipped,
                        eps_min=float(eps_min), model=model, weights=wts,
                        smoothing_length=float(smoothing_length))
