"""The compliance a crack adds to a loaded section, from its stress intensity factors.

A crack of depth a across a section releases, as it grows by da, the strain energy
G L da, with G = (K_I^2 + K_II^2) / E the energy release rate in plane stress and L the face
width (Irwin). Under a load F the complementary energy is C F^2 / 2, so the crack adds to the
compliance along F (Castigliano; the "local flexibility" of a cracked section,
Dimarogonas and Paipetis 1983)

    dC = (2 L / E) int_0^a (K_I^2 + K_II^2) / F^2 da.

The section is taken as a strip of width W with an edge crack of depth a, loaded by the bending
moment M, the normal force N (compression positive) and the shear force V that F puts on it.
Their stress intensity factors are those of the single edge-cracked strip, with xi = a / W:

    K_I  = sqrt(pi a) [6 M / (L W^2) f_b(xi) - N / (L W) f_t(xi)]
    K_II = sqrt(pi a) V / (L W) f_s(xi)

    f_b = 1.122 - 1.40 xi + 7.33 xi^2 - 13.08 xi^3 + 14.0 xi^4        pure bending
    f_t = 1.12 - 0.231 xi + 10.55 xi^2 - 21.72 xi^3 + 30.39 xi^4      tension
    f_s = (1.122 - 0.561 xi + 0.085 xi^2 + 0.180 xi^3) / sqrt(1 - xi)   shear

f_b and f_t are Brown and Srawley's (1966) fits of boundary-collocation solutions, within 0.5 %
for xi <= 0.6 (as tabulated by Tada, Paris and Irwin 2000); against a finite-element strip
(tests/reference/fem_strip.py) the compliances they give are within 0.6 % (bending) and 1.2 %
(tension), where the closed form often quoted for Tada's bending factor is 2-4 % low. f_s is the
shear factor used for cracked shafts by Dimarogonas and Papadopoulos 1983. Per unit load the
added compliance is a quadratic form in (M, N, V), whose coefficients depend on the crack alone:
:func:`edge_crack_flexibility` computes them once, and a contact position only multiplies them
out.
"""

from __future__ import annotations

import math

import numpy as np

#: The deepest crack the fits of f_b and f_t hold for, a / W.
MAX_RELATIVE_DEPTH = 0.6

#: Gauss-Legendre nodes in the crack depth: the integrands are polynomials in a, but for the
#: shear factor's 1 / sqrt(1 - xi), which is smooth for xi <= 0.6; 32 nodes give 1e-12.
_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(32)


def edge_crack_factors(xi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Geometry factors (f_b, f_t, f_s) of an edge crack of relative depth xi = a / W <= 0.6 in a
    strip (module notes): bending, tension and shear, dimensionless."""
    xi = np.asarray(xi, dtype=float)
    bending = 1.122 - 1.40 * xi + 7.33 * xi**2 - 13.08 * xi**3 + 14.0 * xi**4
    tension = 1.12 - 0.231 * xi + 10.55 * xi**2 - 21.72 * xi**3 + 30.39 * xi**4
    shear = (1.122 - 0.561 * xi + 0.085 * xi**2 + 0.180 * xi**3) / np.sqrt(1.0 - xi)
    return bending, tension, shear


def edge_crack_flexibility(depth: float, width: float, face_width: float, young_modulus: float) -> np.ndarray:
    """Coefficients (c_MM, c_MN, c_NN, c_VV) of the compliance an edge crack of ``depth`` (m) in
    a strip ``width`` (m) wide adds along a unit load that puts the moment M (m), normal force N
    and shear V on its section: ``c_MM M^2 + 2 c_MN M N + c_NN N^2 + c_VV V^2``, in m/N once
    multiplied out (c_MM in 1/(N m), c_MN in 1/N, c_NN and c_VV in m/N)."""
    if not 0.0 < depth <= MAX_RELATIVE_DEPTH * width:
        raise ValueError(
            f"depth: expected a crack depth in (0, {MAX_RELATIVE_DEPTH * width:.4e}] m, {MAX_RELATIVE_DEPTH} of the "
            f"section's width (where the fits hold), got {depth:.4e}"
        )
    a = depth / 2.0 * (_NODES + 1.0)
    da = depth / 2.0 * _WEIGHTS
    f_b, f_t, f_s = edge_crack_factors(a / width)
    # K per unit M, N and V, without the common sqrt(pi a).
    k_m = 6.0 / (face_width * width**2) * f_b
    k_n = -1.0 / (face_width * width) * f_t
    k_v = 1.0 / (face_width * width) * f_s
    weight = 2.0 * face_width / young_modulus * math.pi * a * da
    return np.array(
        [np.sum(weight * k_m * k_m), np.sum(weight * k_m * k_n), np.sum(weight * k_n * k_n), np.sum(weight * k_v * k_v)]
    )
