"""Finite-element reference for the tooth compliance of a spur gear: writes
tests/reference/fem_tooth*.json (the numbers tests/model/test_fem_reference.py compares with).

    pip install scikit-fem gmsh                               # the [fem] extra
    python tests/reference/fem_tooth.py                       # pinion, 45 deg: fem_tooth.json
    python tests/reference/fem_tooth.py --gear wheel --levels 1,2     # fem_tooth_wheel_45.json
    python tests/reference/fem_tooth.py --angle 30 --levels 1,2       # fem_tooth_pinion_30.json
    python tests/reference/fem_tooth.py --angle 60 --levels 1,2       # fem_tooth_pinion_60.json
    python tests/reference/fem_tooth.py --gear wheel --angle 30 --levels 1,2   # fem_tooth_wheel_30.json
    python tests/reference/fem_tooth.py --gear wheel --angle 60 --levels 1,2   # fem_tooth_wheel_60.json
    python tests/reference/fem_tooth.py --angle 35 --levels 1,2       # fem_tooth_pinion_35.json
    python tests/reference/fem_tooth.py --gear wheel --angle 50 --levels 1,2   # fem_tooth_wheel_50.json
    python tests/reference/fem_tooth.py --pair 17,80 --bore 0.014,0.04 --levels 1,2  # fem_tooth_z17_pinion_45.json
    python tests/reference/fem_tooth.py --pair 17,80 --bore 0.014,0.04 --gear wheel --levels 1,2
                                                              # fem_tooth_z80_wheel_45.json

The whole gear (a tooth of a ``gearcore.GearPair``'s pinion or wheel, the paper's by default,
and all its other teeth) is modelled in plane stress, clamped on its bore (20 mm by default),
with quadratic triangles (scikit-fem's ElementTriP2) on a gmsh mesh. The tooth is the one a
standard rack cutter leaves:

- an involute flank from the form circle to the tip;
- the trochoidal fillet that the cutter's tip round (radius rho = 0.25 m / (1 - sin alpha),
  the full round of a 0.25 m clearance) generates, from the form circle down to the root
  circle, with the parametric transition curve of Chen and Shao 2011;
- the root circle between the teeth.

A unit force per face width acts at the contact point on the tooth's flank, along the line of
action (normal to the involute). The deflection is read along the load, at the point where the
line of action crosses the tooth's centre line. That point is away from the load, so the
local (Hertzian) indentation is left out, which the potential-energy model adds as its own
term. The tooth compliance thus contains the bending, shear and axial parts and the body:
exactly the sum ``bending + shear + axial + fillet + crack`` of
``PotentialEnergyStiffness.components``, for the same tooth and contact.

A crack is a straight slit from the end of the loaded flank's fillet (where it meets the
involute), at ``--angle`` degrees to the centre line, towards it and the body, reaching a
fraction of the tooth's thickness there across the tooth (0.5: the centre line), the same
measure as ``ToothCrack.of_thickness``. It is a line of the mesh, its nodes doubled on one side,
so it has zero width and is exactly straight; the elements shrink towards its tip, where the
strain is singular (m / 100 at level 1). Level L divides every element size by L, so the
convergence can be read from the levels. The default run takes about 5 minutes.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import gmsh_mesh  # next to this script, shared with the other reference
import numpy as np

E, NU, WIDTH = 2.068e11, 0.3, 0.02
Z, MODULE, ALPHA = 22, 2e-3, math.radians(20.0)
BORE_DIAMETER = 0.02


def involute(a):
    return np.tan(a) - a


def profile(z=Z, m=MODULE, alpha=ALPHA, n_fillet=400, bore_diameter=BORE_DIAMETER):
    """The right half of the tooth as (r, half angle) tables: the fillet (transition curve)
    from the root circle to the form circle, then the involute to the tip; and the gear's tooth
    count and bore."""
    rp, rb, ra, rf = m * z / 2, m * z / 2 * math.cos(alpha), m * z / 2 + m, m * z / 2 - 1.25 * m
    rho = 0.25 * m / (1.0 - math.sin(alpha))
    a1 = 1.25 * m - rho
    b1 = math.pi * m / 4 + m * math.tan(alpha) + rho * math.cos(alpha)
    gamma = np.linspace(math.pi / 2, alpha, n_fillet)
    phi = (a1 / np.tan(gamma) + b1) / rp
    x = rp * np.sin(phi) - (a1 / np.sin(gamma) + rho) * np.cos(gamma - phi)
    y = rp * np.cos(phi) - (a1 / np.sin(gamma) + rho) * np.sin(gamma - phi)
    r_fil, t_fil = np.hypot(x, y), np.arctan2(x, y)
    r_form = r_fil[-1]
    half_base = math.pi / (2 * z) + involute(alpha)
    r_inv = np.linspace(max(r_form, rb), ra, 400)
    t_inv = half_base - involute(np.arccos(np.clip(rb / r_inv, -1, 1)))
    r = np.concatenate([r_fil, r_inv[1:]])
    t = np.concatenate([t_fil, t_inv[1:]])
    order = np.argsort(r)
    return dict(
        z=z,
        rf=rf,
        ra=ra,
        rb=rb,
        r=r[order],
        t=t[order],
        r_form=r_form,
        half_base=half_base,
        bore_diameter=bore_diameter,
    )


def mesh(geo, level=1, crack=None):
    """Triangles of the whole gear from gmsh, as a skfem MeshTri, and the nodes on the crack.

    The outline is each tooth's two flanks (polylines through the fillet and the involute), its
    tip land and the root land to the next tooth (arcs), and the bore circle. Element sizes come
    from a background field: m / (16 level) on the loaded tooth (tooth 0) and the rim under it,
    m / (2 level) elsewhere; a crack (``crack_segment``) is an embedded line from a node of the
    flank, with m / (32 level) along it and m / (100 level) at its tip, growing linearly away.
    Returns (mesh, crack_nodes), the crack's nodes in order from its start (None without one)."""
    import gmsh

    z, r, t, rf, ra, r_form = geo["z"], geo["r"], geo["t"], geo["rf"], geo["ra"], geo["r_form"]
    fillet = r <= r_form
    n_fillet, n_involute = 30, 30
    radii = np.concatenate(
        [
            np.interp(np.linspace(0, 1, n_fillet), np.linspace(0, 1, fillet.sum()), r[fillet]),
            np.linspace(r_form, ra, n_involute + 1)[1:],
        ]
    )
    half = np.interp(radii, r, t)
    pitch = 2 * math.pi / z
    h_tooth, h_far = MODULE / (16 * level), MODULE / (2 * level)
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("gear")
        g = gmsh.model.geo
        centre = g.addPoint(0, 0, 0)
        flanks, crack_start = [], None
        for k in range(z):
            left = [
                g.addPoint(rr * math.sin(k * pitch - a), rr * math.cos(k * pitch - a), 0) for rr, a in zip(radii, half)
            ]
            right = [
                g.addPoint(rr * math.sin(k * pitch + a), rr * math.cos(k * pitch + a), 0) for rr, a in zip(radii, half)
            ]
            flanks.append((left, right[::-1]))
            if k == 0:
                crack_start = right[n_fillet - 1]  # the fillet's upper end on the loaded flank
        lines = []
        for k, (left, right) in enumerate(flanks):
            lines += [g.addLine(a, b) for a, b in zip(left, left[1:])]
            lines.append(g.addCircleArc(left[-1], centre, right[0]))  # tip land
            lines += [g.addLine(a, b) for a, b in zip(right, right[1:])]
            lines.append(g.addCircleArc(right[-1], centre, flanks[(k + 1) % z][0][0]))  # root land
        r_int = geo["bore_diameter"] / 2
        bore = [g.addPoint(r_int * math.sin(a), r_int * math.cos(a), 0) for a in (0, 2 * math.pi / 3, 4 * math.pi / 3)]
        bore_arcs = [g.addCircleArc(bore[i], centre, bore[(i + 1) % 3]) for i in range(3)]
        surface = g.addPlaneSurface([g.addCurveLoop(lines), g.addCurveLoop(bore_arcs)])
        crack_line = None
        if crack is not None:
            tip = g.addPoint(crack[1][0], crack[1][1], 0)
            crack_line = g.addLine(crack_start, tip)
        g.synchronize()
        field = gmsh.model.mesh.field
        box = field.add("Box")
        for name, value in (
            ("VIn", h_tooth),
            ("VOut", h_far),
            ("XMin", -rf * math.sin(0.75 * pitch)),
            ("XMax", rf * math.sin(0.75 * pitch)),
            ("YMin", rf - 3 * MODULE),
            ("YMax", ra + MODULE),
            ("Thickness", 4 * MODULE),
        ):
            field.setNumber(box, name, value)
        sizes = [box]
        if crack is not None:
            gmsh.model.mesh.embed(1, [crack_line], 2, surface)
            for entity, kind, smallest, reach in (
                ([tip], "PointsList", MODULE / (100 * level), 4 * MODULE),
                ([crack_line], "CurvesList", MODULE / (32 * level), 2 * MODULE),
            ):
                distance = field.add("Distance")
                field.setNumbers(distance, kind, entity)
                field.setNumber(distance, "Sampling", 400)
                size = field.add("Threshold")
                field.setNumber(size, "InField", distance)
                field.setNumber(size, "SizeMin", smallest)
                field.setNumber(size, "SizeMax", h_far)
                field.setNumber(size, "DistMin", 0.0)
                field.setNumber(size, "DistMax", reach)
                sizes.append(size)
        smallest = field.add("Min")
        field.setNumbers(smallest, "FieldsList", sizes)
        field.setAsBackgroundMesh(smallest)
        for name in ("Mesh.MeshSizeExtendFromBoundary", "Mesh.MeshSizeFromPoints", "Mesh.MeshSizeFromCurvature"):
            gmsh.option.setNumber(name, 0)
        gmsh.option.setNumber("Mesh.Algorithm", 6)
        gmsh.model.mesh.generate(2)
        return gmsh_mesh.generated(crack_line, None if crack is None else crack[0])
    finally:
        gmsh.finalize()


def crack_segment(geo, fraction, angle=45.0):
    """(start, tip) of a straight crack from the end of the loaded flank's fillet (where it
    meets the involute), at ``angle`` degrees to the centre line, towards it and the body,
    reaching ``fraction`` of the tooth's thickness there across the tooth."""
    t_form = float(np.interp(geo["r_form"], geo["r"], geo["t"]))
    start = np.array([geo["r_form"] * math.sin(t_form), geo["r_form"] * math.cos(t_form)])
    nu = math.radians(angle)
    length = fraction * 2.0 * start[0] / math.sin(nu)
    return start, start + length * np.array([-math.sin(nu), -math.cos(nu)])


def compliance(geo, rolls, level=1, crack=None):
    """Tooth compliance (m/N, face width WIDTH) of tooth 0 for contacts at roll distances
    ``rolls`` (m) along its line of action from the base tangent point; ``crack``: a
    :func:`crack_segment` cut into the loaded flank's root."""
    from scipy.sparse.linalg import splu
    from skfem import Basis, ElementTriP2, ElementVector, asm
    from skfem.models.elasticity import lame_parameters, linear_elasticity

    m, path = mesh(geo, level, crack)
    if crack is not None:
        m = gmsh_mesh.slit(m, path, crack)
    basis = Basis(m, ElementVector(ElementTriP2()))
    lam, mu = lame_parameters(E, NU)
    lam_plane_stress = 2 * lam * mu / (lam + 2 * mu)
    K = asm(linear_elasticity(lam_plane_stress, mu), basis) * WIDTH
    bore = basis.get_dofs(lambda x: np.hypot(x[0], x[1]) < geo["bore_diameter"] / 2 * (1 + 1e-9)).all()
    free = np.setdiff1d(np.arange(basis.N), bore)
    lu = splu(K[free][:, free].tocsc())
    rb, half_base = geo["rb"], geo["half_base"]
    out = []
    for roll in rolls:
        phi = math.atan(roll / rb)
        r_c = rb / math.cos(phi)
        t_c = half_base - involute(phi)
        a1 = math.tan(phi) - half_base  # load angle to the normal of the centre line
        x_c, y_c = r_c * math.sin(t_c), r_c * math.cos(t_c)
        direction = np.array([-math.cos(a1), -math.sin(a1)])
        # The load moved 50 um along its own line, inside the polygonal flank (the chords of the
        # involute cut inside it by a few um): the line of action, and so the deflection read on
        # it, is unchanged. The deflection is read on the centre line.
        # Next to a crack's mouth that point may fall in the removed elements: then further in.
        read_at = np.array([[0.0], [y_c - x_c * math.tan(a1)]])
        f = np.zeros(basis.N)
        for inward in (5e-5, 1e-4, 2e-4, 4e-4):
            try:
                px, py = _probes(basis, np.array([[x_c], [y_c]]) + inward * direction[:, None])
                break
            except ValueError:  # outside the mesh
                continue
        else:
            raise ValueError(f"no point of the load's line inside the mesh near roll {roll}")
        f += direction[0] * px + direction[1] * py
        u = np.zeros(basis.N)
        u[free] = lu.solve(f[free])
        qx, qy = _probes(basis, read_at)
        out.append(float(direction[0] * (qx @ u) + direction[1] * (qy @ u)))
    return out, basis.N


def _probes(basis, point):
    """Rows that read the x and y displacement at a point, as dense vectors over the dofs."""
    probe = basis.probes(point)  # (2, N): the x and y components at the point
    probe = probe.toarray()
    return probe[0], probe[1]


FRACTIONS = (0.1, 0.2, 0.3, 0.4, 0.5)


def main(argv=None) -> None:
    import argparse

    import gearcore

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--gear", choices=("pinion", "wheel"), default="pinion", help="the tooth of the pair's pinion or wheel"
    )
    parser.add_argument("--pair", default="22,44", help="tooth counts z1,z2 of the GearPair (default the paper's)")
    parser.add_argument(
        "--bore", default=str(BORE_DIAMETER), help="bore diameter, m, where the gear is clamped (one, or pinion,wheel)"
    )
    parser.add_argument("--angle", type=float, default=45.0, help="crack angle to the centre line, degrees")
    parser.add_argument("--levels", default="1,2,3", help="refinement levels, comma-separated")
    parser.add_argument(
        "--out",
        help="output file (default fem_tooth.json, fem_tooth_<gear>_<angle>.json, or "
        "fem_tooth_z<z>_<gear>_<angle>.json for another pair; needed for the paper's pair on another bore)",
    )
    args = parser.parse_args(argv)
    z1, z2 = (int(x) for x in args.pair.split(","))
    paper = (z1, z2) == (22, 44)
    bores = [float(x) for x in args.bore.split(",")]
    if paper and set(bores) != {BORE_DIAMETER} and args.out is None:
        # The default names hold the pair, gear and angle: the committed references would be overwritten.
        parser.error("--out: needed for the paper's pair on a bore other than the default")
    pair_text = "GearPair()" if paper else f"GearPair(z1={z1}, z2={z2})"
    pair = gearcore.GearPair(z1=z1, z2=z2)
    z = pair.z1 if args.gear == "pinion" else pair.z2
    bore_diameter = bores[0] if len(bores) == 1 else bores
    geo = profile(z=z, bore_diameter=bores[-1] if args.gear == "wheel" else bores[0])
    model = gearcore.PotentialEnergyStiffness(pair, bore_diameter=bore_diameter)
    s = np.linspace(0.0, model.contact_ratio, 5)
    rolls = model.rolls(s)[0 if args.gear == "pinion" else 1]
    healthy, cracked = {}, {}
    levels = [int(x) for x in args.levels.split(",")]
    if min(levels) < 1:
        parser.error(f"--levels: expected refinement levels >= 1, got {args.levels}")
    for level in levels:
        c, n = compliance(geo, rolls, level)
        healthy[str(level)] = c
        print(f"level {level}: {n} dofs, compliance " + " ".join(f"{x:.4e}" for x in c), flush=True)
        cracked[str(level)] = {}
        for fraction in FRACTIONS:
            c, n = compliance(geo, rolls, level, crack_segment(geo, fraction, args.angle))
            cracked[str(level)][str(fraction)] = c
            ratio = np.array(healthy[str(level)]) / np.array(c)
            print(f"  crack {fraction}: {n} dofs, stiffness ratio " + " ".join(f"{x:.4f}" for x in ratio), flush=True)
    record = dict(
        gear=dict(z=z, module=MODULE, pressure_angle_deg=20.0, face_width=WIDTH, young_modulus=E, poisson=NU),
        gear_role=args.gear,
        pair=[z1, z2],
        bore_diameter=bore_diameter,
        positions=s.tolist(),
        rolls=rolls.tolist(),
        compliance=healthy,
        crack=dict(
            angle_deg=args.angle,
            start=crack_segment(geo, 0.1, args.angle)[0].tolist(),
            fractions=list(FRACTIONS),
            compliance=cracked,
        ),
        note=f"tooth compliance (m/N) of the {z}-tooth {args.gear} of {pair_text}, FEM plane stress, P2 on a "
        "gmsh mesh, clamped bore; deflection along the load on the centre line; cracks from the end of the "
        f"loaded flank's fillet at {args.angle:g} deg, reaching the given fraction of the thickness there; "
        "made by tests/reference/fem_tooth.py",
    )
    default = paper and args.gear == "pinion" and args.angle == 45.0
    tag = "" if paper else f"z{z}_"
    name = "fem_tooth.json" if default else f"fem_tooth_{tag}{args.gear}_{args.angle:g}.json"
    Path(args.out or Path(__file__).with_name(name)).write_text(json.dumps(record, indent=1))


if __name__ == "__main__":
    main()
