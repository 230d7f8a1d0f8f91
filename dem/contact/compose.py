"""Composes the contact kernels of one scene into a generated, numba-cached Python module.

For the models (one law per slot) that a scene uses, this writes ``contact_<hash>.py`` holding
the parameter and history index constants, the source text of the used laws (copied with
``inspect.getsource`` and rewritten to index whole tables by row, see ``row_indexed``), one
``_model_<m>`` function per model, a ``contact_model`` dispatcher, the parallel pair and
wall force loops and ``advance`` (the steps), and serial twins of the step's loops that small
scenes run (``PARALLEL_LOOPS``). The hash covers the law modules' source, this
file and the model list, so an edited law gets a new file and a dry elastic scene never
compiles adhesion code. Existing files are never rewritten (numba's cache keys on the file's
modification time). See docs/contact-laws.md.
"""
from __future__ import annotations

import ast
import hashlib
import importlib.util
import inspect
import os
import re
import sys
import tempfile
import textwrap
from dataclasses import dataclass
from pathlib import Path

from dem.contact.registry import BUILTIN_PARAMS, ENGINE_HISTORY, SLOTS, ContactLaw, Model, get_law  # noqa: F401 (Model: compose.Model)
from dem.kernels import integrate as kint

TEMPLATE_VERSION = "4"
# Numba decorator of the law functions that read pp or h and of the glue: inlined into the
# force loops at numba IR level, so the loops make no out-of-line call with an array argument;
# division by zero gives inf/nan instead of keeping a raise path in the loop (the laws guard
# their divisions themselves).
_INLINE = '@njit(cache=True, inline="always", error_model="numpy")'
# scalar helpers (root finders and the like) stay out of line: they take no arrays, so a call
# costs no reference counting, and inlining their loops into a parallel loop makes numba's
# parfor pass slow (minutes) or fail (its reduction analysis)
_HELPER = '@njit(cache=True, error_model="numpy")'
# the row index that goes with each table a law reads: pp[P_x] becomes pp[_pr, P_x] and
# h[H_x] becomes h[_hr, H_x], so the loops pass whole tables and never make a row view (a view
# costs an atomic reference-count increment and decrement on the table, per pair and step)
_ROWS = {"pp": "_pr", "h": "_hr"}


class _RowIndex(ast.NodeTransformer):
    def __init__(self, rows: dict):
        self.rows = rows

    def visit_Subscript(self, node):
        self.generic_visit(node)
        if isinstance(node.value, ast.Name) and node.value.id in self.rows:
            node.slice = ast.Tuple([ast.Name(self.rows[node.value.id], ast.Load()), node.slice],
                                   ast.Load())
        return node

    def visit_Call(self, node):
        self.generic_visit(node)
        args = []
        for a in node.args:
            args.append(a)
            if isinstance(a, ast.Name) and a.id in self.rows:
                args.append(ast.Name(self.rows[a.id], ast.Load()))
        node.args = args
        return node


def row_indexed(src: str) -> tuple[str, bool]:
    """A law function's source with its row parameters pp and h turned into (table, row index)
    pairs (see _ROWS), and whether it has them (functions without are returned unchanged)."""
    tree = ast.parse(src)
    fn = tree.body[0]
    names = [a.arg for a in fn.args.args]
    rows = {k: v for k, v in _ROWS.items() if k in names}
    if not rows:
        return src, False
    if any(isinstance(n, (ast.For, ast.While)) for n in ast.walk(fn)):
        raise ValueError(f"law function {fn.name!r} reads pp or h and has a loop: it is inlined "
                         f"into the force loops, so move the iteration into a scalar helper")
    if fn.args.defaults or fn.args.kwonlyargs or fn.args.vararg or fn.args.kwarg:
        raise ValueError(f"law function {fn.name!r}: only plain positional parameters")
    for v in rows.values():
        if v in names or any(isinstance(n, ast.Name) and n.id == v for n in ast.walk(fn)):
            raise ValueError(f"law function {fn.name!r} uses the reserved name {v!r}")
    new_args = []
    for a in fn.args.args:
        new_args.append(a)
        if a.arg in rows:
            new_args.append(ast.arg(rows[a.arg]))
    fn.args.args = new_args
    fn.decorator_list = []
    tree = _RowIndex(rows).visit(tree)
    ast.fix_missing_locations(tree)
    return ast.unparse(tree) + "\n", True


@dataclass
class KernelModule:
    module: object
    models: tuple
    param_names: tuple
    history_names: tuple
    path: Path

    @property
    def n_params(self) -> int:
        return len(self.param_names)

    @property
    def width(self) -> int:
        return len(self.history_names)

    def pindex(self, name: str) -> int:
        return self.param_names.index(name)

    def hindex(self, name: str) -> int:
        return self.history_names.index(name)


def check_model(model: Model) -> dict[str, ContactLaw]:
    laws = model.laws()
    if laws["normal"].cohesive and not laws["tangential"].cohesive_ok:
        raise ValueError(f"tangential law {model.tangential!r} is not valid behind the cohesive "
                         f"normal law {model.normal!r}; choose a cohesive_ok tangential law")
    seen: dict[str, str] = {}
    for s, law in laws.items():
        for f in law.history:
            if f in ENGINE_HISTORY or (f in seen and seen[f] != law.name):
                raise ValueError(f"history field {f!r} of law {law.name!r} clashes")
            seen[f] = law.name
    return laws


def _union(items) -> tuple:
    out: list = []
    for it in items:
        if it not in out:
            out.append(it)
    return tuple(out)


def _law_functions(law: ContactLaw) -> list:
    fns = [law.kernel, *law.helpers]
    if law.energy is not None:
        fns.append(law.energy)
    if law.contact_time is not None:
        fns.append(law.contact_time)
    if law.step_pass is not None:
        fns.append(law.step_pass)
    return fns


def _kernel_dir() -> Path:
    env = os.environ.get("DEMFOAM_KERNEL_DIR")
    if env:
        return Path(env)
    repo = Path(__file__).resolve().parents[2]
    d = repo / "build" / "kernels"
    try:
        d.mkdir(parents=True, exist_ok=True)
        if os.access(d, os.W_OK):
            return d
    except OSError:
        pass
    return Path.home() / ".cache" / "demfoam" / "kernels"


def _model_source(m: int, laws: dict[str, ContactLaw], tang_fields: tuple) -> str:
    n, d, t, b = (laws[s] for s in SLOTS)
    zero_t = "\n".join(f"            h[_hr, H_{f}] = 0.0" for f in tang_fields) or "            pass"
    tc = (f"        if was == 0.0:\n"
          f"            tc = {n.contact_time.__name__}(vn, Rs, ms, pp, _pr)\n"
          if n.contact_time is not None else "")
    bridge = add_bridge = ""
    load = "fn"
    if b.name != "none":
        # the bridge adds a normal force and a tangential one (viscous, also outside contact);
        # it is evaluated before the tangential law because the force it transmits (the
        # capillary attraction, < 0) presses the solids together and so adds to the load that
        # friction acts on
        bridge = (f"    fb, fbx, fby, fbz, alive = {b.kernel.__name__}(alpha, vn, dsx, dsy, dsz, nx, "
                  f"ny, nz, R1, R2, Rs, ms, dt, touching, pp, _pr, h, _hr)\n")
        add_bridge = "    fn += fb\n    ftx += fbx\n    fty += fby\n    ftz += fbz\n"
        load = "fn - fb"
    energy = (f"    return {n.energy.__name__}(alpha, Rs, pp, _pr, h, _hr)" if n.energy is not None
              else "    return 0.0")
    return f'''
{_INLINE}
def _model_{m}({_ARGS}):
    was = h[_hr, H_touched]
    fn_el, kn, a, touching = {n.kernel.__name__}(alpha, vn, Rs, ms, pp, _pr, h, _hr)
    tc = math.inf
{bridge}    if touching:
        fn = {d.kernel.__name__}(fn_el, kn, a, alpha, vn, Rs, ms, pp, _pr, h, _hr)
        ftx, fty, ftz = {t.kernel.__name__}(dsx, dsy, dsz, nx, ny, nz, {load}, fn_el, a, Rs, ms,
                                            dt, pp, _pr, h, _hr)
{tc}        h[_hr, H_touched] = 1.0
    else:
        fn = fn_el
        ftx = 0.0
        fty = 0.0
        ftz = 0.0
        if was != 0.0:
{zero_t}
            h[_hr, H_touched] = 0.0
{add_bridge}    return fn, ftx, fty, ftz, tc


{_INLINE}
def _energy_{m}(alpha, Rs, pp, _pr, h, _hr):
{energy}
'''


_ARGS = "alpha, vn, dsx, dsy, dsz, nx, ny, nz, R1, R2, Rs, ms, dt, pp, _pr, h, _hr"
# the arguments of a law's step_pass (see ContactLaw.step_pass); liquid (n,) is the particles'
# carried liquid [m^3] (sim.state.liquid)
_PASS_ARGS = ("x, radius, material, per, p1, p2, ptr, idx, matpair, pair_params, hist, wp, ww, "
              "wptr, wall_point, wall_normal, wall_mat, whist, liquid")

_LOOPS = '''
@INLINE
def contact_model(model, alpha, vn, dsx, dsy, dsz, nx, ny, nz, R1, R2, Rs, ms, dt, pp, _pr, h,
                  _hr):
    """Force of one contact: pp[_pr] is its parameter row, h[_hr] its history row."""
{dispatch}


@INLINE
def contact_energy(model, alpha, Rs, pp, _pr, h, _hr):
{edispatch}


@INLINE
def _release(hist, out, live, k):
    """Pair k is out of reach: zero its buffer row and, if it was touching (or a bridge law
    keeps history), the engine's, tangential and bridge fields of its history row. The normal
    and damping laws' fields stay while the pair is listed: a plastic dent outlives the
    contact, and a law that must forget outside its reach (a JKR neck) resets itself when it
    sees the pair again. Done once, when the pair leaves: live[k] == 0 says it was done at an
    earlier step and nothing wrote either row since, so a pair that stays apart costs its
    distance test only (a rebuild starts every live[k] at 1)."""
    if live[k] != 0:
        if hist[k, H_touched] != 0.0 or STATEFUL:
{release}
        _zero_row(out, k)
        live[k] = 0


@INLINE
def _zero_row(out, k):
    out[k, BUF_FX] = 0.0
    out[k, BUF_FY] = 0.0
    out[k, BUF_FZ] = 0.0
    out[k, BUF_NFX] = 0.0
    out[k, BUF_NFY] = 0.0
    out[k, BUF_NFZ] = 0.0
    out[k, BUF_S] = 0.0


@INLINE
def _store(out, k, fn, ftx, fty, ftz, nx, ny, nz, s, tc):
    """Buffer row k: F on 1 = fn n + ft, n x ft, lever-arm factor s, shortest t_c seen."""
    out[k, BUF_FX] = fn * nx + ftx
    out[k, BUF_FY] = fn * ny + fty
    out[k, BUF_FZ] = fn * nz + ftz
    out[k, BUF_NFX] = ny * ftz - nz * fty
    out[k, BUF_NFY] = nz * ftx - nx * ftz
    out[k, BUF_NFZ] = nx * fty - ny * ftx
    out[k, BUF_S] = s
    if tc < out[k, BUF_TC]:
        out[k, BUF_TC] = tc


@njit(parallel=True, cache=True, error_model="numpy")
def pair_forces(x, v, omega, radius, mass, material, p1, p2, matpair, pair_params, pair_model,
                hist, out, live, slack, disp, per, dt):
    """Per-pair force buffers out[k] = (F on 1 (3), n x F_t (3), lever-arm factor s (arm_i =
    s r_i), shortest t_c estimate seen); live[k] = 0 while the pair is out of reach.

    slack[k] [m]: the pair's gap beyond its reach at the last rebuild, less a margin (-inf: not
    known); disp (n,) [m]: each particle's displacement since then. A released pair
    (live 0) whose two displacements have not used up its slack is still out of reach, which is
    all the full test below would find: it is skipped without reading either particle (the
    margin, 1e-9 of the contact distance, is far above the rounding of that test)."""
    for k in prange(p1.shape[0]):
        i = p1[k]
        j = p2[k]
        if live[k] == 0 and disp[i] + disp[j] < slack[k]:
            continue
        dx, dy, dz = min_image(x[i, 0] - x[j, 0], x[i, 1] - x[j, 1], x[i, 2] - x[j, 2], per)
        r1 = radius[i]
        r2 = radius[j]
        d = math.sqrt(dx * dx + dy * dy + dz * dz)
        alpha = r1 + r2 - d
        mp = matpair[material[i], material[j]]
        if alpha < -pair_params[mp, P_reach]:
            _release(hist, out, live, k)
            continue
        if d == 0.0:
            # coincident centres: no normal, no force; live stays as it is so that a later
            # release still sees the history
            _zero_row(out, k)
            continue
        nx = dx / d
        ny = dy / d
        nz = dz / d
        # lever arms to the contact point: s r1 and s r2 (the overlap shared in proportion)
        s = 1.0 - alpha / (r1 + r2)
        a1 = s * r1
        a2 = s * r2
        # contact-point velocity of 1 relative to 2: v1 + w1 x (-a1 n) - v2 - w2 x (a2 n)
        w1x = omega[i, 1] * nz - omega[i, 2] * ny
        w1y = omega[i, 2] * nx - omega[i, 0] * nz
        w1z = omega[i, 0] * ny - omega[i, 1] * nx
        w2x = omega[j, 1] * nz - omega[j, 2] * ny
        w2y = omega[j, 2] * nx - omega[j, 0] * nz
        w2z = omega[j, 0] * ny - omega[j, 1] * nx
        vrx = v[i, 0] - v[j, 0] - a1 * w1x - a2 * w2x
        vry = v[i, 1] - v[j, 1] - a1 * w1y - a2 * w2y
        vrz = v[i, 2] - v[j, 2] - a1 * w1z - a2 * w2z
        vn = -(vrx * nx + vry * ny + vrz * nz)
        Rs = r1 * r2 / (r1 + r2)
        ms = mass[i] * mass[j] / (mass[i] + mass[j])
        fn, ftx, fty, ftz, tc = contact_model(pair_model[mp], alpha, vn, (vrx + vn * nx) * dt,
                                              (vry + vn * ny) * dt, (vrz + vn * nz) * dt,
                                              nx, ny, nz, r1, r2, Rs, ms, dt, pair_params, mp,
                                              hist, k)
        _store(out, k, fn, ftx, fty, ftz, nx, ny, nz, s, tc)
        live[k] = 1


@njit(parallel=True, cache=True, error_model="numpy")
def wall_forces(x, v, omega, radius, mass, material, wp, ww, wall_point, wall_normal, wall_vel,
                wall_mat, matpair, pair_params, pair_model, hist, out, live, dt):
    """Particle-wall force buffers, same layout and live flags as pair_forces."""
    for k in prange(wp.shape[0]):
        i = wp[k]
        w = ww[k]
        nx = wall_normal[w, 0]
        ny = wall_normal[w, 1]
        nz = wall_normal[w, 2]
        d = ((x[i, 0] - wall_point[w, 0]) * nx + (x[i, 1] - wall_point[w, 1]) * ny
             + (x[i, 2] - wall_point[w, 2]) * nz)
        r1 = radius[i]
        alpha = r1 - d
        mp = matpair[material[i], wall_mat[w]]
        if alpha < -pair_params[mp, P_reach]:
            _release(hist, out, live, k)
            continue
        # lever arm to the contact point on the plane; a centre that has crossed the plane
        # (d < 0) gets none rather than a negative one, which would turn the torque around
        a1 = d if d > 0.0 else 0.0
        w1x = omega[i, 1] * nz - omega[i, 2] * ny
        w1y = omega[i, 2] * nx - omega[i, 0] * nz
        w1z = omega[i, 0] * ny - omega[i, 1] * nx
        vrx = v[i, 0] - wall_vel[w, 0] - a1 * w1x
        vry = v[i, 1] - wall_vel[w, 1] - a1 * w1y
        vrz = v[i, 2] - wall_vel[w, 2] - a1 * w1z
        vn = -(vrx * nx + vry * ny + vrz * nz)
        fn, ftx, fty, ftz, tc = contact_model(pair_model[mp], alpha, vn, (vrx + vn * nx) * dt,
                                              (vry + vn * ny) * dt, (vrz + vn * nz) * dt,
                                              nx, ny, nz, r1, math.inf, r1, mass[i], dt,
                                              pair_params, mp, hist, k)
        _store(out, k, fn, ftx, fty, ftz, nx, ny, nz, a1 / r1, tc)
        live[k] = 1


@njit(cache=True)
def advance(nsteps, stage, split, bodies, loads, motion, laws, pairs, walls):
    """Velocity-Verlet steps until nsteps are done or the neighbour list must be rebuilt.

    The groups are dem/kernels/args.py's namedtuples. stage 0 starts a step, stage 1 resumes
    one after a rebuild (drift already done). Returns (steps completed, code): code 1 =
    rebuild needed (re-enter with stage 1), code 2 = forces computed but the second kick left
    to the caller (split, for force callbacks)."""
    x, v, omega, force, torque, radius, mass, inertia, material, liquid = bodies
    beta, u, has_implicit, imp, ext, gravity = loads
    dt, x_build, lo, per, disp, limit, wall_travel, wall_speed = motion
    matpair, pair_params, pair_model = laws
    p1, p2, hist, out, live, slack, ptr, idx = pairs
    wp, ww, wall_point, wall_normal, wall_vel, wall_mat, whist, wout, wlive, wptr = walls
    h = 0.5 * dt
    done = 0
    while done < nsteps:
        if stage == 0:
            dmax = kick_drift(x, v, omega, force, torque, mass, inertia, beta, u, has_implicit, imp, h,
                              dt, x_build, lo, per, disp)
            for w in range(wall_point.shape[0]):
                for a in range(3):
                    wall_point[w, a] += dt * wall_vel[w, a]
            wall_travel[0] += dt * wall_speed
            # the largest displacement: sqrt is monotone and correctly rounded, so this is
            # sqrt of the largest squared one, bit for bit
            if dmax + wall_travel[0] > limit:
                return done, 1
        stage = 0
{step_pass}        pair_forces(x, v, omega, radius, mass, material, p1, p2, matpair, pair_params,
                    pair_model, hist, out, live, slack, disp, per, dt)
        wall_forces(x, v, omega, radius, mass, material, wp, ww, wall_point, wall_normal,
                    wall_vel, wall_mat, matpair, pair_params, pair_model, whist, wout, wlive, dt)
        if split:
            return done, 2
        # `not split` (a plain bool, True here) rather than the literal True: a literal would
        # compile a second specialisation of gather_kick
        gather_kick(force, torque, v, omega, mass, inertia, radius, ptr, idx, out, wptr, wout,
                    gravity, ext, beta, u, has_implicit, imp, h, not split)
        done += 1
    return done, 0


@njit(cache=True)
def pair_energy(x, radius, material, p1, p2, matpair, pair_params, pair_model, hist, per):
    """Sum of the normal elastic energies [J] of the listed pairs (serial: fixed order)."""
    e = 0.0
    for k in range(p1.shape[0]):
        i = p1[k]
        j = p2[k]
        dx, dy, dz = min_image(x[i, 0] - x[j, 0], x[i, 1] - x[j, 1], x[i, 2] - x[j, 2], per)
        r1 = radius[i]
        r2 = radius[j]
        alpha = r1 + r2 - math.sqrt(dx * dx + dy * dy + dz * dz)
        mp = matpair[material[i], material[j]]
        e += contact_energy(pair_model[mp], alpha, r1 * r2 / (r1 + r2), pair_params, mp, hist, k)
    return e


@njit(cache=True)
def wall_energy(x, radius, material, wp, ww, wall_point, wall_normal, wall_mat, matpair,
                pair_params, pair_model, hist):
    e = 0.0
    for k in range(wp.shape[0]):
        i = wp[k]
        w = ww[k]
        d = ((x[i, 0] - wall_point[w, 0]) * wall_normal[w, 0]
             + (x[i, 1] - wall_point[w, 1]) * wall_normal[w, 1]
             + (x[i, 2] - wall_point[w, 2]) * wall_normal[w, 2])
        mp = matpair[material[i], wall_mat[w]]
        e += contact_energy(pair_model[mp], radius[i] - d, radius[i], pair_params, mp, hist, k)
    return e
'''.replace("@INLINE", _INLINE)

_HEADER = '''"""Generated by dem/contact/compose.py - do not edit. Models: {models}."""
import math

import numpy as np
from numba import njit, prange

from dem.kernels.cube_root import cube_root
from dem.kernels.integrate import _kick_velocity, gather_kick, kick_drift
from dem.kernels.layout import BUF_FX, BUF_FY, BUF_FZ, BUF_NFX, BUF_NFY, BUF_NFZ, BUF_S, BUF_TC
from dem.kernels.neighbours import min_image

TINY = 1e-300
STATEFUL = {stateful}
{pconst}
{hconst}


@njit(cache=True, inline="always", error_model="numpy")
def tangent_project(vx, vy, vz, nx, ny, nz):
    """v without its component along n, rescaled to |v| (turns a spring into the new plane)."""
    vv = vx * vx + vy * vy + vz * vz
    if vv == 0.0:
        return 0.0, 0.0, 0.0
    c = vx * nx + vy * ny + vz * nz
    px = vx - c * nx
    py = vy - c * ny
    pz = vz - c * nz
    pp = px * px + py * py + pz * pz
    if pp <= TINY:
        return 0.0, 0.0, 0.0
    f = math.sqrt(vv / pp)
    return px * f, py * f, pz * f
'''

#: the parallel loops of a step, each with a serial twin ``<name>_serial`` in the generated
#: module (and ``advance_serial`` calling the twins): a prange loop's dispatch costs about 2 us
#: even on one thread, four of them per step, which is most of a small scene's step (two
#: spheres: 8 us per step, 0.85 us serial). Each item of these loops writes only its own
#: rows (the displacement maximum is a serial pass after the loop), so a twin gives the
#: same bits.
PARALLEL_LOOPS = ("kick_drift", "gather_kick", "pair_forces", "wall_forces")


def serial_twin(src: str, names=PARALLEL_LOOPS + ("advance",)) -> str:
    """``src`` (decorated function definitions) made serial: ``prange`` -> ``range``, every
    ``name(`` of ``names`` -> ``name_serial(``. The decorators keep ``parallel=True``: with no
    prange left nothing runs in parallel, but numba's parallel pipeline compiles these loops
    faster than the plain one (a 512-sphere lattice: 0.72x the parallel loops' speed without
    it, 1.14x with it; docs/benchmarks.md, dem-small-scene)."""
    out = src.replace("prange(", "range(")
    for n in names:
        out = re.sub(rf"\b{n}\(", f"{n}_serial(", out)
    return out


def _functions(src: str, names) -> str:
    """The decorated definitions of ``names`` cut out of module text ``src``."""
    lines = src.splitlines()
    out = []
    for node in ast.parse(src).body:
        if isinstance(node, ast.FunctionDef) and node.name in names:
            first = min([d.lineno for d in node.decorator_list] + [node.lineno])
            out.append("\n".join(lines[first - 1:node.end_lineno]))
    if len(out) != len(names):
        raise RuntimeError(f"serial twins: found {len(out)} of {names}")
    return "\n\n\n".join(out) + "\n"


_cache: dict[tuple, KernelModule] = {}


def build(models: list[Model]) -> KernelModule:
    """Generate (or reuse) and import the kernel module for ``models`` (order matters)."""
    models = tuple(models)
    if models in _cache:
        return _cache[models]
    all_laws = [check_model(m) for m in models]
    used: list[ContactLaw] = _union(law for laws in all_laws for law in laws.values())
    params = _union([*BUILTIN_PARAMS, *(p for law in used for p in law.params)])
    tang_fields = _union(f for law in used if law.slot == "tangential" for f in law.history)
    hist = _union([*ENGINE_HISTORY, *(f for law in used for f in law.history)])
    # the fields a pair's release zeroes (see _release): the engine's, tangential and bridge
    released = _union([*ENGINE_HISTORY, *(f for law in used if law.slot in ("tangential", "bridge")
                                          for f in law.history)])
    stateful = any(law.history for law in used if law.slot == "bridge")
    names: dict[str, tuple] = {}
    chunks = []
    h = hashlib.sha256()
    h.update(TEMPLATE_VERSION.encode())
    h.update(Path(__file__).read_bytes())
    for imported in ("integrate.py", "neighbours.py", "layout.py", "cube_root.py"):  # numba's cache does not follow imports
        h.update((Path(__file__).resolve().parents[1] / "kernels" / imported).read_bytes())
    for law in used:
        h.update(inspect.getsource(sys.modules[law.kernel.__module__]).encode())
        for fn in _law_functions(law):
            if fn.__name__ in names:
                # a helper shared by two laws (the same function object) is emitted once
                if names[fn.__name__][1] is not fn:
                    raise ValueError(f"kernel function name {fn.__name__!r} used by two laws "
                                     f"({names[fn.__name__][0]!r}, {law.name!r}); prefix it")
                continue
            names[fn.__name__] = (law.name, fn)
            src = textwrap.dedent(inspect.getsource(fn))
            h.update(src.encode())      # a helper may live in another law's module
            text, tables = row_indexed(src)
            chunks.append((_INLINE if tables else _HELPER) + "\n" + text)
    desc = [f"{m.normal}/{m.damping}/{m.tangential}/{m.bridge}" for m in models]
    h.update(repr(desc).encode())
    digest = h.hexdigest()[:16]
    pconst = "\n".join(f"P_{p} = {i}" for i, p in enumerate(params))
    hconst = "\n".join(f"H_{f} = {i}" for i, f in enumerate(hist))
    parts = [_HEADER.format(models=", ".join(desc), stateful=stateful, pconst=pconst,
                            hconst=hconst)]
    parts += ["\n" + c for c in chunks]
    for m, laws in enumerate(all_laws):
        parts.append(_model_source(m, laws, tang_fields))
    dispatch = "\n".join(
        f"    {'if' if m == 0 else 'elif'} model == {m}:\n        return _model_{m}({_ARGS})"
        for m in range(len(models) - 1))
    last = len(models) - 1
    tail = f"    return _model_{last}({_ARGS})"
    eargs = "alpha, Rs, pp, _pr, h, _hr"
    edispatch = "\n".join(
        f"    {'if' if m == 0 else 'elif'} model == {m}:\n        return _energy_{m}({eargs})"
        for m in range(len(models) - 1))
    etail = f"    return _energy_{last}({eargs})"
    release = "\n".join(f"            hist[k, H_{f}] = 0.0" for f in released)
    # after a rebuild too (stage 1): once per step, on the positions the forces will see
    step_pass = "".join(f"        {law.step_pass.__name__}({_PASS_ARGS})\n" for law in used
                        if law.step_pass is not None)
    loops = (_LOOPS.replace("{release}", release).replace("{step_pass}", step_pass)
             .replace("{dispatch}", (dispatch + "\n" if dispatch else "") + tail)
             .replace("{edispatch}", (edispatch + "\n" if edispatch else "") + etail))
    parts.append(loops)
    integ = textwrap.dedent(inspect.getsource(kint.kick_drift.py_func)) + "\n\n" + \
        textwrap.dedent(inspect.getsource(kint.gather_kick.py_func))
    parts.append("\n\n# -- serial twins (PARALLEL_LOOPS in dem/contact/compose.py)\n"
                 + serial_twin(integ) + "\n\n"
                 + serial_twin(_functions(loops, ("pair_forces", "wall_forces", "advance"))))
    source = "".join(parts)
    d = _kernel_dir()
    d.mkdir(parents=True, exist_ok=True)
    path = d / f"contact_{digest}.py"
    if not path.exists():
        fd, tmp = tempfile.mkstemp(dir=d, suffix=".tmp")
        with os.fdopen(fd, "w") as f:
            f.write(source)
        os.replace(tmp, path)
    modname = f"demfoam_contact_{digest}"
    if modname in sys.modules:
        mod = sys.modules[modname]
    else:
        spec = importlib.util.spec_from_file_location(modname, path)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[modname] = mod
        spec.loader.exec_module(mod)
    km = KernelModule(mod, models, params, hist, path)
    _cache[models] = km
    return km
