"""Finite-element reference for the compliance an edge crack adds to a strip: writes
tests/reference/fem_strip.json (the numbers tests/model/test_crack_strip_reference.py compares
``gearcore.model.crack_compliance.edge_crack_flexibility`` with).

    pip install scikit-fem gmsh                 # the [fem] extra
    python tests/reference/fem_strip.py         # about 4 minutes on one core (one process)

A strip of width W = 1, length 2 H (H = 4 W each side of the crack), E = 1, nu = 0.3, face width
L = 1, plane stress, has an edge crack of depth a = x W at mid-length, across its axis. Its ends
carry tractions, so the loads are self-equilibrated and the compliance is the work-conjugate one
that Castigliano's theorem (and so the module's energy-release integral) defines:

- pure bending M: the linear normal traction sigma = -12 M (y - W/2) / W^3 on each end section,
  tension at the cracked edge y = 0, so M opens the crack;
- pure tension T: the uniform traction T / W.

Tractions, not imposed rigid rotations of the end sections: the end sections are then free to
warp and to rotate, as in the handbook's strip (Tada's f_t is the one with the ends free to
rotate, "pin-loaded" far away), the uncracked strip is then exactly beam theory (rotation
M 2 H / (E I), elongation T 2 H / (E W L)), which checks the mesh, and the work u.f is the
conjugate displacement with no fit.

The crack plane x = 0 is a plane of symmetry of the strip and of both loads (mode I only), so
the main model is the half x in [0, H]: u_x = 0 on the ligament y in [a, W] of x = 0, the crack
face y in [0, a) free, u_y = 0 at the corner (0, W). The uncracked strip is the same mesh with
u_x = 0 on the whole of x = 0, so the mesh error away from the crack cancels in the difference.
Compliance of the whole strip = 2 u.f of the half. The gmsh mesh has the tip (0, a) as a
point, elements min(W / 250, a / 75) / level there growing to W / (10 level) at 0.5 W and beyond;
P2 triangles (scikit-fem). Level 2 is the W / 500 tip, W / 20 far mesh (smaller at the tip of
cracks shorter than W / 3, whose error scales with h_tip / a); levels 1, 2, 4 give the
convergence, and a Richardson extrapolation of the three with their own measured order.

As a check of the symmetry model, the whole strip x in [-H, H] with the crack as an embedded
line whose nodes (all but the tip) are doubled for the elements on one side (a zero-width slit)
is solved at level 2 for every x, and the uncracked strip on the same mesh without the slit.

Added compliances, per unit loads, in the units E = 1, W = 1, L = 1:
c_MM = added relative rotation of the end sections under M; c_TT = added elongation under T;
c_MT = added rotation under T = added elongation under M (reciprocity; both are computed).
The json also holds the factors F_b and F_t themselves, from the derivative of the compliances
in the crack depth (``factors``), to compare with the handbook fits point by point.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import gmsh_mesh  # next to this script, shared with the other reference
import numpy as np

E, NU, W, L = 1.0, 0.3, 1.0, 1.0
XS = (0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6)


def mesh(a, h_half, level, full=False):
    """skfem MeshTri of the half strip [0, H] x [0, W] with (0, a) a node (``full``: the whole
    strip [-H, H] x [0, W] with the crack (0, 0)-(0, a) an embedded line), and for ``full`` the
    crack's nodes in order from the mouth to the tip."""
    import gmsh

    # The tip's singular field leaves an energy error that scales with h_tip / a: the tip
    # elements are a / 75 for short cracks (a < W / 3), W / 250 for the others.
    h_tip, h_far = min(W / 250, a / 75) / level, W / (10 * level)
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("strip")
        g = gmsh.model.geo
        if full:
            corners = [(-h_half, 0), (0, 0), (h_half, 0), (h_half, W), (-h_half, W)]
        else:
            corners = [(0, 0), (h_half, 0), (h_half, W), (0, W), (0, a)]
        pts = [g.addPoint(x, y, 0) for x, y in corners]
        lines = [g.addLine(pts[i], pts[(i + 1) % len(pts)]) for i in range(len(pts))]
        surface = g.addPlaneSurface([g.addCurveLoop(lines)])
        if full:
            tip = g.addPoint(0, a, 0)
            crack_line = g.addLine(pts[1], tip)
        else:
            tip = pts[-1]
        g.synchronize()
        if full:
            gmsh.model.mesh.embed(1, [crack_line], 2, surface)
        field = gmsh.model.mesh.field
        distance = field.add("Distance")
        field.setNumbers(distance, "PointsList", [tip])
        size = field.add("Threshold")
        field.setNumber(size, "InField", distance)
        field.setNumber(size, "SizeMin", h_tip)
        field.setNumber(size, "SizeMax", h_far)
        field.setNumber(size, "DistMin", 0.0)
        field.setNumber(size, "DistMax", 0.5 * W)
        field.setAsBackgroundMesh(size)
        for name in ("Mesh.MeshSizeExtendFromBoundary", "Mesh.MeshSizeFromPoints", "Mesh.MeshSizeFromCurvature"):
            gmsh.option.setNumber(name, 0)
        gmsh.option.setNumber("Mesh.Algorithm", 6)
        gmsh.model.mesh.generate(2)
        return gmsh_mesh.generated(crack_line if full else None, (0.0, 0.0))
    finally:
        gmsh.finalize()


def _loads(basis, h_half):
    """Load vectors of the unit bending moment and the unit tension on the end sections x = +-H."""
    from skfem import FacetBasis, LinearForm, asm

    m = basis.mesh
    ends = m.facets_satisfying(lambda x: np.isclose(np.abs(x[0]), h_half))
    fb = FacetBasis(m, basis.elem, facets=ends, intorder=4)

    @LinearForm
    def bending(v, w):
        return np.sign(w.x[0]) * (-12.0 * (w.x[1] - W / 2) / W**3 / L) * v.value[0] * L

    @LinearForm
    def tension(v, w):
        return np.sign(w.x[0]) / (W * L) * v.value[0] * L

    return asm(bending, fb), asm(tension, fb)


def _solve(m, fixed, loads):
    """u.f work matrix [[M M, M T], [T M, T T]] of the unit loads, ``fixed`` dofs held at zero."""
    from scipy.sparse.linalg import splu
    from skfem import asm
    from skfem.models.elasticity import lame_parameters, linear_elasticity

    basis, fs = loads
    lam, mu = lame_parameters(E, NU)
    K = asm(linear_elasticity(2 * lam * mu / (lam + 2 * mu), mu), basis) * L
    free = np.setdiff1d(np.arange(basis.N), fixed)
    lu = splu(K[free][:, free].tocsc())
    u = [lu.solve(f[free]) for f in fs]
    return np.array([[f[free] @ ui for ui in u] for f in fs])


def half_model(a, h_half, level):
    """(uncracked, cracked) 2x2 compliance matrices of the whole strip from the half model."""
    from skfem import Basis, ElementTriP2, ElementVector

    m, _ = mesh(a, h_half, level)
    basis = Basis(m, ElementVector(ElementTriP2()))
    fs = _loads(basis, h_half)
    out = []
    for from_y in (0.0, a):
        # x = 0 facets whose midpoint is above ``from_y``: their ux dofs, the tip's included.
        sym = basis.get_dofs(lambda x, y0=from_y: np.isclose(x[0], 0) & (x[1] > y0))
        fixed = np.union1d(sym.all("u^1"), _node_dof(basis, 0, W, 1))
        out.append(2.0 * _solve(m, fixed, (basis, fs)))
    return out[0], out[1], basis.N


def _node_dof(basis, x, y, component):
    """The dof of displacement ``component`` (0: x, 1: y) at the mesh node (x, y)."""
    node = int(np.argmin(np.hypot(basis.mesh.p[0] - x, basis.mesh.p[1] - y)))
    return np.array([basis.nodal_dofs[component, node]])


def full_model(a, h_half, level):
    """(uncracked, cracked) 2x2 compliance matrices from the whole strip, the crack a slit."""
    from skfem import Basis, ElementTriP2, ElementVector

    m0, path = mesh(a, h_half, level, full=True)
    out = []
    for m in (m0, gmsh_mesh.slit(m0, path, ((0.0, 0.0), (0.0, a)))):
        basis = Basis(m, ElementVector(ElementTriP2()))
        fs = _loads(basis, h_half)
        # Rigid motions: (-H, W) held, and u_y at (H, W); the loads are self-equilibrated, so these
        # supports carry nothing.
        fixed = np.concatenate(
            [_node_dof(basis, -h_half, W, 0), _node_dof(basis, -h_half, W, 1), _node_dof(basis, h_half, W, 1)]
        )
        out.append(_solve(m, fixed, (basis, fs)))
    return out[0], out[1], basis.N


def _added(pair):
    healthy, cracked = pair[:2]
    d = cracked - healthy
    return dict(
        c_MM=d[0, 0], c_TT=d[1, 1], c_MT=d[0, 1], c_TM=d[1, 0], healthy_MM=healthy[0, 0], healthy_TT=healthy[1, 1]
    )


def _richardson(half, levels):
    """Extrapolation of the three levels (sizes in ratio ``levels``, the last two halving) with the
    order each quantity shows, h^p: the converged estimate, p, and the finest level's distance
    from the estimate (its error)."""
    coarse, middle, fine = (str(level) for level in levels)
    ratio = levels[2] / levels[1]
    out = {}
    for x in half[fine]:
        out[x] = {}
        for key in ("c_MM", "c_TT", "c_MT"):
            c1, c2, c3 = half[coarse][x][key], half[middle][x][key], half[fine][x][key]
            p = math.log(abs((c2 - c1) / (c3 - c2))) / math.log(ratio)
            limit = c3 + (c3 - c2) / (ratio**p - 1.0)
            out[x][key] = limit
            out[x][key + "_order"] = p
            out[x][key + "_finest_error"] = (c3 - limit) / limit
    return out


def factors(xs, h_half, levels, step=0.02):
    """The geometry factors themselves, F_b(x) and F_t(x), from the FEM: dC/da = (2 L / E) K^2 / F^2
    per unit load, so F_b^2 = E dc_MM/da / (2 L (6 / (L W^2))^2 pi a) and F_t^2 = E dc_TT/da /
    (2 L / (L W)^2 pi a), with dc/da the central difference of the extrapolated compliances at
    a (1 +- ``step``) (its truncation error is step^2 / 6 relative, 7e-5)."""
    out = {}
    for x in xs:
        cs = []
        for a in (x * W * (1 - step), x * W * (1 + step)):
            half = {str(level): {"a": _added(half_model(a, h_half, level)[:2])} for level in levels}
            cs.append(_richardson(half, levels)["a"])
        a, da = x * W, 2 * step * x * W
        d_mm, d_tt = ((cs[1][key] - cs[0][key]) / da for key in ("c_MM", "c_TT"))
        out[str(x)] = dict(
            F_b=math.sqrt(E * d_mm / (2 * L * (6 / (L * W**2)) ** 2 * math.pi * a)),
            F_t=math.sqrt(E * d_tt / (2 * L / (L * W) ** 2 * math.pi * a)),
        )
        print(f"factors x {x}: F_b {out[str(x)]['F_b']:.5f} F_t {out[str(x)]['F_t']:.5f}", flush=True)
    return out


def main(argv=None) -> None:
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--levels", default="1,2,4", help="refinement levels of the half model")
    parser.add_argument("--h", type=float, default=4.0, help="half length H / W")
    parser.add_argument("--h-check", type=float, default=6.0, help="longer half length for the check at level 2")
    parser.add_argument("--out", default=str(Path(__file__).with_name("fem_strip.json")))
    args = parser.parse_args(argv)
    levels = [int(s) for s in args.levels.split(",")]
    start = time.perf_counter()
    half = {}
    for level in levels:
        half[str(level)] = {}
        for x in XS:
            healthy, cracked, n = half_model(x * W, args.h * W, level)
            r = _added((healthy, cracked))
            half[str(level)][str(x)] = r
            print(
                f"half level {level} x {x}: {n} dofs, c_MM {r['c_MM']:.6e} c_TT {r['c_TT']:.6e} c_MT {r['c_MT']:.6e}"
                f" (healthy MM {healthy[0, 0]:.6f} vs {24 * args.h:.6f})",
                flush=True,
            )
    extrapolated = _richardson(half, levels) if len(levels) == 3 else None
    full = {}
    for x in XS:
        healthy, cracked, n = full_model(x * W, args.h * W, 2)
        r = _added((healthy, cracked))
        full[str(x)] = r
        print(
            f"full level 2 x {x}: {n} dofs, c_MM {r['c_MM']:.6e} c_TT {r['c_TT']:.6e} c_MT {r['c_MT']:.6e}", flush=True
        )
    longer = {}
    for x in (0.3, 0.6):
        healthy, cracked, n = half_model(x * W, args.h_check * W, 2)
        r = _added((healthy, cracked))
        longer[str(x)] = r
        print(
            f"half level 2 H {args.h_check} x {x}: c_MM {r['c_MM']:.6e} c_TT {r['c_TT']:.6e} c_MT {r['c_MT']:.6e}",
            flush=True,
        )
    factor = factors(XS, args.h * W, levels) if len(levels) == 3 else None
    elapsed = time.perf_counter() - start
    record = dict(
        strip=dict(width=W, face_width=L, young_modulus=E, poisson=NU, half_length=args.h * W, plane="stress"),
        relative_depths=list(XS),
        half_model=half,
        extrapolated=extrapolated,
        full_model_level2=full,
        factors=factor,
        longer_strip_level2=dict(half_length=args.h_check * W, results=longer),
        run_seconds=round(elapsed, 1),
        note="added compliance of an edge crack (depth x W) at mid-length of a strip, FEM plane stress, P2 on "
        "a gmsh mesh graded to the tip (W/(250 level) there, W/(10 level) far), end tractions: c_MM rotation per "
        "unit moment opening the crack, c_TT elongation per unit tension, c_MT rotation per unit tension (c_TM "
        "its reciprocal); the half model uses the crack plane's symmetry, the full model opens a slit; "
        "made by tests/reference/fem_strip.py",
    )
    Path(args.out).write_text(json.dumps(record, indent=1))
    print(f"{elapsed:.0f} s", flush=True)


if __name__ == "__main__":
    main()
