"""Particles to cells.

Two mesh classes with one interface (``n_cells``, ``cell_volumes`` [m^3], ``cell_centres`` [m],
``locate(x, hint=None) -> cells``, ``internal_faces()``):

* :class:`CartesianMesh` - a uniform box (one blockMesh block, simpleGrading 1 1 1): the cell
  of a point is O(1) index arithmetic, cell = i + nx (j + ny k), which is OpenFOAM's cell order
  for one hex block.
* :class:`PolyMesh` - any OpenFOAM polyMesh (read with foamlib). A cKDTree of cell centres is
  built once; a point is tested against its previous cell first (``hint``) and only points that
  left it are looked up again (nearest centres, then OpenFOAM's face-plane point-in-cell test).

:func:`load_mesh` returns a CartesianMesh when the polyMesh is a uniform box in blockMesh order
(checked cell by cell), otherwise a PolyMesh. :func:`cell_to_rank` reads the decomposition
(processorN/constant/polyMesh/cellProcAddressing).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from numba import njit


@njit(cache=True)
def _cartesian_locate(x, lo, h, n, out):
    for p in range(x.shape[0]):
        c = 0
        stride = 1
        inside = True
        for a in range(3):
            s = (x[p, a] - lo[a]) / h[a]
            if not (s >= 0.0 and s <= n[a]):  # also rejects NaN
                inside = False
                break
            i = int(math.floor(s))
            if i == n[a]:  # a point on the far face belongs to the last cell
                i = n[a] - 1
            c += i * stride
            stride *= n[a]
        out[p] = c if inside else -1


class CartesianMesh:
    """Uniform box mesh: ``lo``, ``hi`` (3,) [m], ``shape`` = (nx, ny, nz) cells."""

    def __init__(self, lo, hi, shape):
        self.lo = np.asarray(lo, float).reshape(3)
        self.hi = np.asarray(hi, float).reshape(3)
        self.shape = np.asarray(shape, np.int64).reshape(3)
        if not np.all(self.hi > self.lo):
            raise ValueError(f"mesh box: hi {self.hi} must exceed lo {self.lo} on every axis [m]")
        if not np.all(self.shape >= 1):
            raise ValueError(f"mesh shape {self.shape} must be >= 1 cell on every axis")
        self.h = (self.hi - self.lo) / self.shape
        self.n_cells = int(np.prod(self.shape))
        self.cell_volume = float(np.prod(self.h))
        self.cell_volumes = np.full(self.n_cells, self.cell_volume)

    @property
    def cell_centres(self) -> np.ndarray:
        """ndarray(float, shape=(n_cells,3)) [m] in OpenFOAM order (x fastest)."""
        i, j, k = self.ijk(np.arange(self.n_cells))
        return self.lo + (np.stack([i, j, k], axis=1) + 0.5) * self.h

    def ijk(self, cells):
        cells = np.asarray(cells, np.int64)
        nx, ny = int(self.shape[0]), int(self.shape[1])
        return cells % nx, (cells // nx) % ny, cells // (nx * ny)

    def index(self, i, j, k):
        return np.asarray(i) + self.shape[0] * (np.asarray(j) + self.shape[1] * np.asarray(k))

    def locate(self, x, hint=None) -> np.ndarray:
        """Cell of each point, ndarray(int64, shape=(n,)); -1 outside the box. ``hint`` unused."""
        x = np.ascontiguousarray(np.asarray(x, float).reshape(-1, 3))
        out = np.empty(x.shape[0], np.int64)
        _cartesian_locate(x, self.lo, self.h, self.shape, out)
        return out

    def internal_faces(self):
        """(owner, neighbour, coeff) of the internal faces; coeff = area / centre distance [m]."""
        idx = np.arange(self.n_cells).reshape(tuple(self.shape[::-1]))  # [k, j, i]
        own, nei, coef = [], [], []
        for axis, h in zip((2, 1, 0), self.h):  # array axis 2 is x
            a = np.moveaxis(idx, axis, 0)
            own.append(a[:-1].ravel())
            nei.append(a[1:].ravel())
            area = self.cell_volume / h
            coef.append(np.full(own[-1].size, area / h))
        return np.concatenate(own), np.concatenate(nei), np.concatenate(coef)

    @classmethod
    def from_blockmesh_dict(cls, path) -> "CartesianMesh":
        """Read a one-block, axis-aligned, uniformly graded ``system/blockMeshDict``."""
        import foamlib

        path = Path(path)
        if path.is_dir():
            path = path / "system" / "blockMeshDict"
        d = foamlib.FoamFile(path)
        scale = float(d.get("convertToMeters", d.get("scale", 1.0)))
        verts = np.asarray(d["vertices"], float) * scale
        blocks = d["blocks"]
        # foamlib gives ["hex", [8 labels], [nx, ny, nz], "simpleGrading", [1, 1, 1]]
        if blocks[0] != "hex" or len(blocks) != 5:
            raise ValueError(f"{path}: expected exactly one hex block, got {blocks!r}")
        labels, shape, grading = blocks[1], blocks[2], blocks[4]
        if np.any(np.asarray(grading, float) != 1.0):
            raise ValueError(f"{path}: grading {grading} is not uniform; use PolyMesh")
        corners = verts[np.asarray(labels, int)]
        lo, hi = corners.min(axis=0), corners.max(axis=0)
        box = np.array([[lo, hi][(b >> a) & 1][a] for b in (0, 1, 3, 2, 4, 5, 7, 6) for a in range(3)])
        if not np.allclose(corners, box.reshape(8, 3), rtol=0, atol=1e-12 * np.abs(hi - lo).max()):
            raise ValueError(f"{path}: the block is not an axis-aligned box in blockMesh vertex order")
        return cls(lo, hi, shape)


@njit(cache=True)
def _in_cell(pt, c, cell_off, cell_faces, face_c, face_s, owner):
    # OpenFOAM's face-plane test: inside when the point is behind every face plane of the cell.
    for q in range(cell_off[c], cell_off[c + 1]):
        f = cell_faces[q]
        d = ((pt[0] - face_c[f, 0]) * face_s[f, 0] + (pt[1] - face_c[f, 1]) * face_s[f, 1]
             + (pt[2] - face_c[f, 2]) * face_s[f, 2])
        if owner[f] != c:
            d = -d
        if d > 0.0:
            return False
    return True


@njit(cache=True)
def _check_hints(x, hint, cell_off, cell_faces, face_c, face_s, owner, out):
    for p in range(x.shape[0]):
        c = hint[p]
        out[p] = c if (c >= 0 and _in_cell(x[p], c, cell_off, cell_faces, face_c, face_s, owner)) else -1


@njit(cache=True)
def _pick_candidate(x, cand, cell_off, cell_faces, face_c, face_s, owner, out):
    for p in range(x.shape[0]):
        out[p] = -1
        for q in range(cand.shape[1]):
            c = cand[p, q]
            if c >= 0 and _in_cell(x[p], c, cell_off, cell_faces, face_c, face_s, owner):
                out[p] = c
                break


class PolyMesh:
    """A general OpenFOAM polyMesh: ``points``, ``faces`` (list of int arrays), ``owner``,
    ``neighbour`` (OpenFOAM's arrays). Cell centres and volumes follow OpenFOAM's
    face-pyramid decomposition."""

    def __init__(self, points, faces, owner, neighbour):
        self.points = np.asarray(points, float)
        self.owner = np.asarray(owner, np.int64)
        self.neighbour = np.asarray(neighbour, np.int64)
        self.n_cells = int(max(self.owner.max(), self.neighbour.max() if self.neighbour.size else -1) + 1)
        self.face_centres, self.face_areas = _face_geometry(self.points, faces)
        nf = self.owner.size
        cells_of_face = np.concatenate([self.owner, self.neighbour])
        face_ids = np.concatenate([np.arange(nf), np.arange(self.neighbour.size)])
        order = np.argsort(cells_of_face, kind="stable")
        self._cell_faces = face_ids[order].astype(np.int64)
        self._cell_off = np.zeros(self.n_cells + 1, np.int64)
        np.cumsum(np.bincount(cells_of_face, minlength=self.n_cells), out=self._cell_off[1:])
        self.cell_centres, self.cell_volumes = self._cell_geometry()
        from scipy.spatial import cKDTree

        self._tree = cKDTree(self.cell_centres)

    @classmethod
    def read(cls, case, region_path="constant/polyMesh") -> "PolyMesh":
        import foamlib

        base = Path(case) / region_path
        if not (base / "owner").exists():
            raise FileNotFoundError(f"no polyMesh in {base} (run blockMesh first)")
        arr = {n: foamlib.FoamFile(base / n)[None] for n in ("points", "faces", "owner", "neighbour")}
        return cls(arr["points"], arr["faces"], arr["owner"], arr["neighbour"])

    def _cell_geometry(self):
        fc, fa = self.face_centres, self.face_areas
        est = np.zeros((self.n_cells, 3))
        cnt = np.bincount(np.concatenate([self.owner, self.neighbour]), minlength=self.n_cells)
        for a in range(3):
            est[:, a] = (np.bincount(self.owner, fc[:, a], self.n_cells)
                         + np.bincount(self.neighbour, fc[:, a][: self.neighbour.size], self.n_cells)) / cnt
        vol = np.zeros(self.n_cells)
        cen = np.zeros((self.n_cells, 3))
        nn = self.neighbour.size
        for cells, sign, sl in ((self.owner, 1.0, slice(None)), (self.neighbour, -1.0, slice(0, nn))):
            pv = sign * np.einsum("ij,ij->i", fa[sl], fc[sl] - est[cells]) / 3.0  # pyramid volumes
            pc = 0.75 * fc[sl] + 0.25 * est[cells]
            vol += np.bincount(cells, pv, self.n_cells)
            for a in range(3):
                cen[:, a] += np.bincount(cells, pv * pc[:, a], self.n_cells)
        return cen / vol[:, None], vol

    def locate(self, x, hint=None) -> np.ndarray:
        """Cell of each point, ndarray(int64, shape=(n,)); -1 outside the mesh.

        ``hint`` (n,) int: the previous cells; points still inside them skip the tree search.
        """
        x = np.ascontiguousarray(np.asarray(x, float).reshape(-1, 3))
        out = np.full(x.shape[0], -1, np.int64)
        args = (self._cell_off, self._cell_faces, self.face_centres, self.face_areas, self.owner)
        if hint is not None:
            _check_hints(x, np.ascontiguousarray(hint, np.int64), *args, out)
        todo = np.nonzero(out < 0)[0]
        for k in (8, 64):
            if todo.size == 0:
                break
            k = min(k, self.n_cells)
            ok = np.all(np.isfinite(x[todo]), axis=1)
            todo = todo[ok]
            _, cand = self._tree.query(x[todo], k=k)
            cand = np.asarray(cand, np.int64).reshape(todo.size, k)
            cand[cand >= self.n_cells] = -1
            res = np.empty(todo.size, np.int64)
            _pick_candidate(x[todo], cand, *args, res)
            out[todo] = res
            todo = todo[res < 0]
        return out

    def internal_faces(self):
        nn = self.neighbour.size
        own, nei = self.owner[:nn], self.neighbour
        area = np.linalg.norm(self.face_areas[:nn], axis=1)
        dist = np.linalg.norm(self.cell_centres[nei] - self.cell_centres[own], axis=1)
        return own, nei, area / dist


def _face_arrays(faces):
    """(offsets (nf+1,), labels) from foamlib's faces: a list of label arrays (ASCII faceList)
    or the (offsets, labels) pair of a binary faceCompactList."""
    if isinstance(faces, tuple) and len(faces) == 2:
        return np.asarray(faces[0], np.int64), np.asarray(faces[1], np.int64)
    sizes = np.fromiter((len(f) for f in faces), np.int64, len(faces))
    off = np.zeros(len(faces) + 1, np.int64)
    np.cumsum(sizes, out=off[1:])
    return off, np.concatenate([np.asarray(f, np.int64) for f in faces])


def _face_geometry(points, faces):
    """Face centres and area vectors [m], [m^2] as OpenFOAM computes them (triangle fan about
    the mean point, area-weighted centroids)."""
    off, flat = _face_arrays(faces)
    nf = off.size - 1
    fc = np.empty((nf, 3))
    fa = np.empty((nf, 3))
    sizes = np.diff(off)
    for m in np.unique(sizes):
        ids = np.nonzero(sizes == m)[0]
        verts = points[flat[off[ids][:, None] + np.arange(m)]]  # (k, m, 3)
        mid = verts.mean(axis=1)
        nxt = np.roll(verts, -1, axis=1)
        tri_n = np.cross(verts - mid[:, None], nxt - mid[:, None]) * 0.5  # (k, m, 3)
        tri_c = (verts + nxt + mid[:, None]) / 3.0
        area = tri_n.sum(axis=1)
        amag = np.linalg.norm(area, axis=1)
        w = np.einsum("kmj,kj->km", tri_n, area) / np.maximum(amag, 1e-300)[:, None]
        wsum = w.sum(axis=1)
        fc[ids] = np.einsum("km,kmj->kj", w, tri_c) / np.where(wsum > 0, wsum, 1.0)[:, None]
        fa[ids] = area
    return fc, fa


def load_mesh(case, prefer_cartesian: bool = True):
    """The mesh of an OpenFOAM case: a CartesianMesh when constant/polyMesh is a uniform box in
    blockMesh order (checked against every cell centre), else a PolyMesh."""
    poly = PolyMesh.read(case)
    if prefer_cartesian:
        cart = cartesian_if_uniform(poly)
        if cart is not None:
            return cart
    return poly


def cartesian_if_uniform(poly: PolyMesh):
    lo, hi = poly.points.min(axis=0), poly.points.max(axis=0)
    span = hi - lo
    shape = []
    for a in range(3):
        n = np.unique(np.round((poly.points[:, a] - lo[a]) / span[a] * 2**20)).size - 1
        shape.append(max(n, 1))
    if int(np.prod(shape)) != poly.n_cells:
        return None
    cart = CartesianMesh(lo, hi, shape)
    tol = 1e-5 * cart.h.min()  # meshes are often written with 6 significant digits
    if not np.allclose(cart.cell_centres, poly.cell_centres, rtol=0, atol=tol):
        return None
    if not np.allclose(poly.cell_volumes, cart.cell_volume, rtol=1e-4, atol=0):
        return None
    return cart


def cell_to_rank(case) -> np.ndarray:
    """Rank owning each global cell of a decomposed case, ndarray(int64, shape=(n_cells,)),
    from processorN/constant/polyMesh/cellProcAddressing."""
    import foamlib

    case = Path(case)
    procs = sorted((p for p in case.glob("processor*") if p.name[9:].isdigit()), key=lambda p: int(p.name[9:]))
    if not procs:
        raise FileNotFoundError(f"{case}: no processor* directories (run decomposePar)")
    addr = [np.asarray(foamlib.FoamFile(p / "constant/polyMesh/cellProcAddressing")[None], np.int64) for p in procs]
    n = sum(a.size for a in addr)
    rank = np.full(n, -1, np.int64)
    for r, a in enumerate(addr):
        rank[a] = r
    if np.any(rank < 0):
        raise ValueError(f"{case}: cellProcAddressing does not cover cells {np.nonzero(rank < 0)[0][:5]}")
    return rank
