//! The matrix exponential by scaling and squaring with the degree-13 Pade approximant
//! (Higham, "The scaling and squaring method for the matrix exponential revisited", SIAM J.
//! Matrix Anal. Appl. 26 (2005) 1179-1193, algorithm 2.3 with its theta_13 and coefficients),
//! the method of scipy.linalg.expm and MATLAB's expm. Used by the exact propagator of N-DOF
//! models, where it is computed once per (stiffness level, step length).

use faer::linalg::solvers::Solve;
use faer::Mat;

/// Pade coefficients b_0..b_13 of Higham (2005), table 2.3.
const B: [f64; 14] = [
    64764752532480000.0,
    32382376266240000.0,
    7771770303897600.0,
    1187353796428800.0,
    129060195264000.0,
    10559470521600.0,
    670442572800.0,
    33522128640.0,
    1323241920.0,
    40840800.0,
    960960.0,
    16380.0,
    182.0,
    1.0,
];

/// Largest 1-norm for which the degree-13 approximant meets unit roundoff.
const THETA_13: f64 = 5.371920351148152;

/// The operator 1-norm, the largest absolute column sum.
fn norm_1(a: &Mat<f64>) -> f64 {
    (0..a.ncols())
        .map(|j| (0..a.nrows()).map(|i| a[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// e^A of a square matrix with finite entries.
pub fn expm(a: &Mat<f64>) -> Mat<f64> {
    let n = a.nrows();
    let norm = norm_1(a);
    // A / 2^s has a 1-norm of at most theta_13.
    let s = if norm > THETA_13 {
        (norm / THETA_13).log2().ceil() as i32
    } else {
        0
    };
    let scaled = a * faer::Scale(0.5f64.powi(s));
    let identity = Mat::<f64>::identity(n, n);
    let a2 = &scaled * &scaled;
    let a4 = &a2 * &a2;
    let a6 = &a2 * &a4;
    let u_inner = &a6 * (&a6 * faer::Scale(B[13]) + &a4 * faer::Scale(B[11]) + &a2 * faer::Scale(B[9]))
        + &a6 * faer::Scale(B[7])
        + &a4 * faer::Scale(B[5])
        + &a2 * faer::Scale(B[3])
        + &identity * faer::Scale(B[1]);
    let u = &scaled * &u_inner;
    let v = &a6 * (&a6 * faer::Scale(B[12]) + &a4 * faer::Scale(B[10]) + &a2 * faer::Scale(B[8]))
        + &a6 * faer::Scale(B[6])
        + &a4 * faer::Scale(B[4])
        + &a2 * faer::Scale(B[2])
        + &identity * faer::Scale(B[0]);
    // r = (V - U)^-1 (V + U), then square s times.
    let p = &v + &u;
    let q = &v - &u;
    let mut r = q.partial_piv_lu().solve(&p);
    for _ in 0..s {
        r = &r * &r;
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exponential_of_a_rotation_generator_and_of_a_diagonal() {
        let theta = 2.5f64;
        let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 1) => -theta,
            (1, 0) => theta,
            _ => 0.0,
        });
        let e = expm(&a);
        let expected = [[theta.cos(), -theta.sin()], [theta.sin(), theta.cos()]];
        for i in 0..2 {
            for j in 0..2 {
                assert!((e[(i, j)] - expected[i][j]).abs() < 1e-14, "{i}{j}");
            }
        }
        let d = Mat::from_fn(3, 3, |i, j| if i == j { [-30.0, 0.5, 7.0][i] } else { 0.0 });
        let e = expm(&d);
        for (i, x) in [-30.0f64, 0.5, 7.0].iter().enumerate() {
            assert!((e[(i, i)] - x.exp()).abs() < 1e-13 * x.exp(), "{i}");
        }
    }

    #[test]
    fn a_nilpotent_block_gives_the_polynomial() {
        // exp([[0, 1], [0, 0]] t) = [[1, t], [0, 1]].
        let a = Mat::from_fn(2, 2, |i, j| if (i, j) == (0, 1) { 40.0 } else { 0.0 });
        let e = expm(&a);
        assert!((e[(0, 1)] - 40.0).abs() < 1e-12 && (e[(0, 0)] - 1.0).abs() < 1e-14 && e[(1, 0)].abs() < 1e-14);
    }
}
