"""What the finite-element references (fem_tooth.py, fem_strip.py) share: the triangles gmsh has
just generated as a scikit-fem mesh, and a crack opened along a line of it."""

from __future__ import annotations

import numpy as np


def generated(crack_line=None, crack_start=None):
    """The current gmsh model's triangles as a skfem MeshTri, counter-clockwise and without the
    nodes no triangle uses (an arc's centre), and the nodes on the curve ``crack_line`` ordered
    from ``crack_start`` (None without a crack). Call between mesh.generate(2) and finalize()."""
    import gmsh
    from skfem import MeshTri

    tags, xyz, _ = gmsh.model.mesh.getNodes()
    index = np.zeros(int(tags.max()) + 1, dtype=int)
    index[tags.astype(int)] = np.arange(tags.size)
    p = xyz.reshape(-1, 3)[:, :2].T
    _, nodes = gmsh.model.mesh.getElementsByType(2)
    triangles = index[nodes.astype(int)].reshape(-1, 3).T
    path = None
    if crack_line is not None:
        on_crack, _, _ = gmsh.model.mesh.getNodes(1, crack_line, includeBoundary=True)
        path = index[on_crack.astype(int)]
        path = path[np.argsort(np.hypot(*(p[:, path] - np.asarray(crack_start, dtype=float)[:, None])))]
    # gmsh orients the triangles either way; skfem wants them counter-clockwise.
    x = p[:, triangles]
    clockwise = (x[0, 1] - x[0, 0]) * (x[1, 2] - x[1, 0]) - (x[0, 2] - x[0, 0]) * (x[1, 1] - x[1, 0]) < 0
    triangles[1:, clockwise] = triangles[2:0:-1, clockwise]
    used = np.unique(triangles)
    renumber = np.zeros(p.shape[1], dtype=int)
    renumber[used] = np.arange(used.size)
    return MeshTri(p[:, used], renumber[triangles]), None if path is None else renumber[path]


def slit(m, path, segment):
    """The mesh with the straight crack ``segment`` = (start, tip) opened: its nodes ``path``
    (from the start, all but the tip) doubled for the elements on its right-hand side, so the
    crack has zero width and two faces."""
    from skfem import MeshTri

    start, tip = (np.asarray(c, dtype=float) for c in segment)
    axis = tip - start
    p, t = m.p, m.t.copy()
    doubled = {int(node): p.shape[1] + i for i, node in enumerate(path[:-1])}
    touching = np.flatnonzero(np.isin(t, path[:-1]).any(axis=0))
    centroid = p[:, t[:, touching]].mean(axis=1) - start[:, None]
    side = axis[0] * centroid[1] - axis[1] * centroid[0]
    for element in touching[side < 0]:
        t[:, element] = [doubled.get(int(n), int(n)) for n in t[:, element]]
    return MeshTri(np.hstack([p, p[:, path[:-1]]]), t)
