//! The paper's gear pair (docs/theory.md sections 2-4) as the Criterion benchmarks build it, shared
//! by `benches/newmark.rs` and `benches/smooth.rs` (a folder, so that cargo does not take it
//! for a benchmark of its own). Each benchmark binary uses a part of it.
#![allow(dead_code)]

use gearcore::force::Force;
use gearcore::newmark::ndof::{MeshCoupling, Ndof};
use gearcore::newmark::sdof::Damping;

/// Mesh period at 550 rpm of the 22-tooth pinion, s.
pub const TE: f64 = 60.0 / (22.0 * 550.0);
/// Equivalent mass of the elastic mode, kg.
pub const M_E: f64 = 0.10745;
/// Static mesh force, N.
pub const F: f64 = 967.0;
/// Internal = output rate: every step kept, Hz.
pub const FS: f64 = 2e6;

/// Mesh damping proportional to the stiffness, 5 % of critical at the mean stiffness, s.
pub fn mu() -> f64 {
    2.0 * 0.05 * (M_E / 4.98e7f64).sqrt()
}

/// The 2-DOF torsional model's matrices: pinion and wheel discs, the mesh between.
pub struct Torsional {
    r1: f64,
    r2: f64,
    j1: f64,
    j2: f64,
    mass: [f64; 4],
    zeros: [f64; 4],
    direction: [f64; 2],
    torques: [f64; 2],
}

impl Torsional {
    pub fn new() -> Self {
        let (r1, r2, j1, j2) = (0.020673, 0.041346, 5.7403e-5, 9.1845e-4);
        Torsional {
            r1,
            r2,
            j1,
            j2,
            mass: [j1, 0.0, 0.0, j2],
            zeros: [0.0; 4],
            direction: [r1, r2],
            torques: [20.0, 20.0 * r2 / r1],
        }
    }

    /// The angles of the static deflection under `F` at the double-contact stiffness, rad.
    pub fn static_angles(&self) -> Vec<f64> {
        let q = F / 6e7;
        vec![q * M_E * self.r1 / self.j1, q * M_E * self.r2 / self.j2]
    }

    pub fn system(&self) -> Ndof<'_> {
        Ndof {
            n: 2,
            mass: &self.mass,
            damping: &self.zeros,
            stiffness: &self.zeros,
            mesh: Some(MeshCoupling {
                direction: &self.direction,
                damping: Damping::new(0.0, mu()).unwrap(),
            }),
            force: Force::Constant(&self.torques),
        }
    }
}
