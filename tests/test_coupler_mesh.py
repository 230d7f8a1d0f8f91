"""Particles to cells: Cartesian index arithmetic, the general polyMesh locator, decomposition."""
import subprocess
from pathlib import Path

import numpy as np
import pytest

from coupler.mesh import CartesianMesh, PolyMesh, cell_to_rank, load_mesh

ROOT = Path(__file__).resolve().parents[1]

CONTROL = """FoamFile { version 2.0; format ascii; class dictionary; object controlDict; }
application demfoamSolver; startFrom startTime; startTime 0; stopAt endTime; endTime 1;
deltaT 1; writeControl timeStep; writeInterval 1; writeFormat ascii; writePrecision 17;
"""


def _foam(case, *cmd):
    subprocess.run(["bash", "-c", f"source {ROOT}/scripts/foam_env.sh && " + " ".join(cmd) + f" -case {case}"],
                   check=True, capture_output=True, timeout=60)


def _block_case(tmp, verts, shape, grading=(1, 1, 1), decompose=None):
    (tmp / "system").mkdir(parents=True)
    (tmp / "system/controlDict").write_text(CONTROL)
    vs = " ".join(f"({float(x)!r} {float(y)!r} {float(z)!r})" for x, y, z in verts)
    (tmp / "system/blockMeshDict").write_text(
        "FoamFile { version 2.0; format ascii; class dictionary; object blockMeshDict; }\n"
        f"convertToMeters 1; vertices ({vs});\n"
        f"blocks (hex (0 1 2 3 4 5 6 7) ({shape[0]} {shape[1]} {shape[2]}) simpleGrading ({grading[0]} {grading[1]} {grading[2]}));\n"
        "boundary (walls { type wall; faces ((0 3 2 1) (4 5 6 7) (0 1 5 4) (2 3 7 6) (0 4 7 3) (1 2 6 5)); });\n")
    _foam(tmp, "blockMesh")
    if decompose:
        (tmp / "system/decomposeParDict").write_text(
            "FoamFile { version 2.0; format ascii; class dictionary; object decomposeParDict; }\n"
            f"numberOfSubdomains {int(np.prod(decompose))}; method simple;\n"
            f"coeffs {{ n ({decompose[0]} {decompose[1]} {decompose[2]}); }}\n")
        _foam(tmp, "decomposePar", "-force")
    return tmp


def _box_verts(lo, hi):
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    return [tuple(np.where([(b >> a) & 1 for a in range(3)], hi, lo)) for b in (0, 1, 3, 2, 4, 5, 7, 6)]


def test_cartesian_locate_matches_index_formula_and_rejects_outside():
    m = CartesianMesh([0, -1e-3, 2e-3], [2e-3, 1e-3, 12e-3], [10, 7, 50])
    rng = np.random.default_rng(1)
    x = rng.uniform(m.lo, m.hi, (5000, 3))
    ijk = np.floor((x - m.lo) / m.h).astype(int)
    assert np.array_equal(m.locate(x), ijk[:, 0] + 10 * (ijk[:, 1] + 7 * ijk[:, 2]))
    assert np.allclose(m.cell_centres[m.locate(x)], m.lo + (ijk + 0.5) * m.h, rtol=0, atol=1e-12 * m.h.min())
    out = np.array([[-1e-9, 0, 5e-3], [1e-3, 1.0000001e-3, 5e-3], [np.nan, 0, 5e-3]])
    assert np.all(m.locate(out) == -1)
    assert m.locate([[2e-3, 1e-3, 12e-3]])[0] == m.n_cells - 1   # far corner belongs to the last cell
    with pytest.raises(ValueError, match="hi"):
        CartesianMesh([0, 0, 0], [1, 0, 1], [1, 1, 1])


def test_uniform_blockmesh_is_read_as_cartesian_in_openfoam_order(tmp_path):
    case = _block_case(tmp_path / "box", _box_verts([0, 0, 0], [2e-3, 2e-3, 10e-3]), (4, 5, 6))
    m = load_mesh(case)
    assert isinstance(m, CartesianMesh) and tuple(m.shape) == (4, 5, 6)
    poly = PolyMesh.read(case)
    assert np.allclose(poly.cell_centres, m.cell_centres, rtol=0, atol=1e-12 * m.h.min())
    x = np.random.default_rng(2).uniform(m.lo, m.hi, (3000, 3))
    assert np.array_equal(poly.locate(x), m.locate(x))
    mb = CartesianMesh.from_blockmesh_dict(case)
    assert np.array_equal(mb.shape, m.shape) and np.allclose(mb.hi, m.hi)


def test_general_locator_on_skewed_graded_block(tmp_path):
    # an affine (sheared) block with geometric grading: exact answer from the inverse map
    A = np.array([[1.0, 0.3, 0.0], [0.0, 1.0, 0.0], [0.2, -0.25, 1.0]]) * 1e-3
    unit = np.array(_box_verts([0, 0, 0], [1, 1, 1]))
    case = _block_case(tmp_path / "skew", unit @ A.T, (6, 5, 7), grading=(3, 1, 0.4))
    m = load_mesh(case)
    assert isinstance(m, PolyMesh) and m.n_cells == 210
    assert np.isclose(m.cell_volumes.sum(), abs(np.linalg.det(A)), rtol=1e-12)
    ref_pts = m.points @ np.linalg.inv(A).T
    lines = [np.unique(np.round(ref_pts[:, a], 12)) for a in range(3)]
    rng = np.random.default_rng(3)
    s = rng.uniform(0.001, 0.999, (4000, 3))
    x = s @ A.T
    ijk = np.stack([np.searchsorted(lines[a], s[:, a]) - 1 for a in range(3)], axis=1)
    expect = ijk[:, 0] + 6 * (ijk[:, 1] + 5 * ijk[:, 2])
    got = m.locate(x)
    assert np.array_equal(got, expect)
    # moving particles: the hint path must give the same cells as a fresh search
    x2 = ((s + rng.normal(0, 0.02, s.shape)).clip(0.001, 0.999)) @ A.T
    assert np.array_equal(m.locate(x2, hint=got), m.locate(x2))
    assert np.all(m.locate(np.array([[2e-3, 0, 0], [-1e-4, 5e-4, 5e-4]])) == -1)


def test_cell_to_rank_from_decomposition(tmp_path):
    case = _block_case(tmp_path / "dec", _box_verts([0, 0, 0], [1e-3, 1e-3, 4e-3]), (4, 2, 6), decompose=(1, 1, 2))
    rank = cell_to_rank(case)
    m = load_mesh(case)
    _, _, k = m.ijk(np.arange(m.n_cells))
    assert np.array_equal(rank, (k >= 3).astype(int))  # simple split along z into halves
