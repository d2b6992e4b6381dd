//! One degree of freedom under a stiffness that varies within each segment and jumps between
//! segments (the tabulated potential-energy mesh): `m q'' + c(k(t)) q' + k(t) q = F(t)`.
//!
//! The `drive` loop is the one of the piecewise-constant integrator: it lands on every
//! breakpoint and output sample and tells the stepper when a new segment starts. Between
//! breakpoints each step of length h is the predictor-corrector Newmark step with k and c taken
//! at the step's end, within the segment in force:
//!
//! ```text
//! k1 = k_j(t + h),  c1 = c(k1)
//! u~ = u + h v + h^2 (1/2 - beta) a        v~ = v + h (1 - gamma) a
//! a1 = (F1 - c1 v~ - k1 u~) / (m + gamma h c1 + beta h^2 k1)
//! u1 = u~ + beta h^2 a1                    v1 = v~ + gamma h a1
//! ```
//!
//! one division per step. The acceleration is carried: it satisfies the equation of motion at
//! the step's start with that time's k, so the scheme is the trapezoidal rule of the linear
//! time-varying system, second order while k is smooth. At a breakpoint the step that ends
//! there uses the left limit of k (the old segment), and the acceleration is then recomputed
//! with the right limit, `a = (F - c v - k u) / m`: the jump costs no order.
//!
//! The stepper counts segments itself: `drive` calls `set_stiffness` once per segment entered,
//! in order, so the k it passes (the level at the segment's start) is not needed.

use super::sdof::{Sdof, SdofOutput, SdofState};
use super::{drive, Grid, Recorder, Scheme, Stepper};
use crate::error::{check_positive, GearError, Result};
use crate::tabulated_mesh::{SegmentCurves, TabulatedMesh};

struct SmoothStepper<'s, 'o> {
    system: &'s Sdof<'s>,
    mesh: &'s TabulatedMesh,
    scheme: Scheme,
    segment: u64,
    curves: SegmentCurves,
    u: f64,
    v: f64,
    a: f64,
    k: f64,
    out: SdofOutput<'o>,
}

impl SmoothStepper<'_, '_> {
    #[inline(always)]
    fn step_to(&mut self, t1: f64, h: f64) {
        let Scheme { gamma, beta } = self.scheme;
        let k = self.mesh.stiffness_of(self.curves, t1);
        let c = self.system.damping.at(k);
        let m = self.system.mass;
        let hh = h * h;
        let u_pred = self.u + h * self.v + hh * (0.5 - beta) * self.a;
        let v_pred = self.v + h * (1.0 - gamma) * self.a;
        let a = (self.system.force.scalar(t1) - c * v_pred - k * u_pred) / (m + gamma * h * c + beta * hh * k);
        self.u = u_pred + beta * hh * a;
        self.v = v_pred + gamma * h * a;
        self.a = a;
        self.k = k;
    }

    /// Take the stiffness of the current segment at `t` and the acceleration it implies.
    fn restart(&mut self, t: f64) -> Result<()> {
        let k = self.mesh.stiffness_of(self.curves, t);
        if !(k.is_finite() && k >= 0.0) {
            return Err(GearError::invalid(
                "stiffness",
                format!("finite values >= 0, got {k} at t = {t} s"),
            ));
        }
        self.k = k;
        self.a = (self.system.force.scalar(t) - self.system.damping.at(k) * self.v - k * self.u) / self.system.mass;
        Ok(())
    }
}

impl Stepper for SmoothStepper<'_, '_> {
    fn set_stiffness(&mut self, _k: f64, t: f64) -> Result<()> {
        self.segment += 1;
        self.curves = self.mesh.segment_curves(self.segment);
        self.restart(t)
    }

    fn regular_steps(&mut self, grid: &Grid, from: u64, to: u64, recorder: &mut Recorder) {
        let h = grid.step_length();
        for s in from + 1..=to {
            let t = grid.time(s);
            self.step_to(t, h);
            if s < to && recorder.next_before(to) == Some(s) {
                self.record(recorder.index, t);
                recorder.advance(1);
            }
        }
    }

    fn step_between(&mut self, t0: f64, t1: f64) -> Result<()> {
        self.step_to(t1, t1 - t0);
        Ok(())
    }

    fn record(&mut self, index: usize, _t: f64) {
        for (slice, value) in [
            (&mut *self.out.u, self.u),
            (&mut *self.out.v, self.v),
            (&mut *self.out.a, self.a),
            (&mut *self.out.k, self.k),
        ] {
            if let Some(x) = slice.get_mut(index) {
                *x = value;
            }
        }
    }
}

/// Integrate `system` over `n_out` output samples from `state` (advanced to the end), with
/// the stiffness of `mesh` followed within each segment. Samples as in
/// [`super::sdof::integrate`]: the start state and every `grid.substeps()` steps after it. A
/// run cut into chunks gives the numbers of one run to rounding, not bit for bit: each chunk
/// recomputes the acceleration from the equation of motion, which the carried one equals to
/// rounding ([`integrate_from`] carries it across calls instead).
pub fn integrate(
    system: &Sdof,
    scheme: Scheme,
    mesh: &TabulatedMesh,
    grid: &Grid,
    state: &mut SdofState,
    n_out: usize,
    out: SdofOutput,
) -> Result<()> {
    integrate_from(system, scheme, mesh, grid, state, None, n_out, out).map(|_| ())
}

/// [`integrate`] from the acceleration `a` that a previous call returned (None: that of the
/// equation of motion); returns the end acceleration, with which the next call continues the
/// run bit for bit.
#[allow(clippy::too_many_arguments)]
pub fn integrate_from(
    system: &Sdof,
    scheme: Scheme,
    mesh: &TabulatedMesh,
    grid: &Grid,
    state: &mut SdofState,
    a: Option<f64>,
    n_out: usize,
    out: SdofOutput,
) -> Result<f64> {
    check_positive("m", system.mass)?;
    for (name, slice) in [("u", &out.u), ("v", &out.v), ("a", &out.a), ("k", &out.k)] {
        if !slice.is_empty() && slice.len() != n_out {
            return Err(GearError::invalid(
                format!("output {name}"),
                format!("{n_out} samples or none"),
            ));
        }
    }
    let t0 = grid.time(state.position.step);
    let t_end = grid.time(state.position.step + n_out as u64 * grid.substeps());
    system.force.validate(1, t0, t_end)?;
    let mut position = state.position;
    let mut stepper = SmoothStepper {
        system,
        mesh,
        scheme,
        segment: position.segment,
        curves: mesh.segment_curves(position.segment),
        u: state.u,
        v: state.v,
        a: 0.0,
        k: 0.0,
        out,
    };
    stepper.restart(t0)?;
    if let Some(a) = a {
        if !a.is_finite() {
            return Err(GearError::invalid("a", format!("a finite acceleration, got {a}")));
        }
        stepper.a = a;
    }
    drive(&mut stepper, mesh, grid, &mut position, n_out)?;
    *state = SdofState {
        position,
        u: stepper.u,
        v: stepper.v,
    };
    Ok(stepper.a)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::force::Force;
    use crate::mesh_stiffness::RectangularMesh;
    use crate::newmark::sdof::{self, Damping};

    const TE: f64 = 60.0 / (22.0 * 550.0);
    const M: f64 = 0.10745;
    const F: f64 = 967.0;

    /// A pair curve like the potential-energy one: stiffest near the pitch point.
    fn arched(eps: f64, samples: usize) -> Vec<f64> {
        (0..samples)
            .map(|i| {
                let s = eps * i as f64 / (samples - 1) as f64;
                2.2e7 + 1.8e7 * (std::f64::consts::PI * s / eps).sin()
            })
            .collect()
    }

    fn system(force: &[f64]) -> Sdof<'_> {
        Sdof {
            mass: M,
            damping: Damping::new(0.0, 2.0 * 0.05 * (M / 4.98e7f64).sqrt()).unwrap(),
            force: Force::Constant(force),
        }
    }

    fn run(mesh: &TabulatedMesh, grid: Grid, n_out: usize) -> Vec<f64> {
        let force = [F];
        let system = system(&force);
        let k0 = mesh.stiffness_in(0, 0.0);
        let mut state = SdofState::new(mesh, &grid, 0, F / k0, 0.0).unwrap();
        let mut q = vec![0.0; n_out];
        integrate(
            &system,
            Scheme::default(),
            mesh,
            &grid,
            &mut state,
            n_out,
            SdofOutput {
                u: &mut q,
                ..Default::default()
            },
        )
        .unwrap();
        q
    }

    #[test]
    fn constant_curves_reproduce_the_rectangular_integrator() {
        let eps = 1.66;
        let mesh = TabulatedMesh::new(eps, TE, 8, vec![3e7; 8], vec![0], vec![0]).unwrap();
        let rect = RectangularMesh::healthy(6e7, 3e7, eps, TE).unwrap();
        let grid = Grid::new(20_000.0, 50).unwrap();
        let smooth = run(&mesh, grid, 2000);
        let force = [F];
        let mut state = SdofState::new(&rect, &grid, 0, F / 6e7, 0.0).unwrap();
        let mut q = vec![0.0; 2000];
        sdof::integrate(
            &system(&force),
            Scheme::default(),
            &rect,
            &grid,
            &mut state,
            2000,
            SdofOutput {
                u: &mut q,
                ..Default::default()
            },
        )
        .unwrap();
        let scale = F / 4.98e7;
        let error = smooth.iter().zip(&q).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / scale;
        assert!(error < 1e-9, "error {error} of the static deflection");
    }

    #[test]
    fn converges_at_second_order_with_breakpoints_off_the_grid() {
        let mesh = TabulatedMesh::new(1.656, TE, 101, arched(1.656, 101), vec![0], vec![0]).unwrap();
        let n_out = 400; // 20 ms at 20 kHz: four mesh periods
        let reference = run(&mesh, Grid::new(20_000.0, 2560).unwrap(), n_out);
        let scale = F / 4.98e7;
        let errors: Vec<f64> = [20u64, 40, 80]
            .iter()
            .map(|&substeps| {
                let q = run(&mesh, Grid::new(20_000.0, substeps).unwrap(), n_out);
                q.iter().zip(&reference).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / scale
            })
            .collect();
        for pair in errors.windows(2) {
            let order = (pair[0] / pair[1]).log2();
            assert!((1.8..2.2).contains(&order), "errors {errors:?}");
        }
    }

    #[test]
    fn a_run_cut_into_chunks_is_one_run() {
        let mesh = TabulatedMesh::new(1.656, TE, 101, arched(1.656, 101), vec![0], vec![0]).unwrap();
        let grid = Grid::new(20_000.0, 37).unwrap();
        let whole = run(&mesh, grid, 300);
        let force = [F];
        let system = system(&force);
        let mut state = SdofState::new(&mesh, &grid, 0, F / mesh.stiffness_in(0, 0.0), 0.0).unwrap();
        let mut parts = vec![0.0; 300];
        for (a, b) in [(0usize, 113usize), (113, 114), (114, 300)] {
            let out = SdofOutput {
                u: &mut parts[a..b],
                ..Default::default()
            };
            integrate(&system, Scheme::default(), &mesh, &grid, &mut state, b - a, out).unwrap();
        }
        // Each chunk restarts from the acceleration of the equation of motion, which the
        // carried one equals to rounding.
        for (x, y) in whole.iter().zip(&parts) {
            assert!((x - y).abs() < 1e-12 * F / 3e7, "{x} vs {y}");
        }
    }

    #[test]
    fn bad_outputs_are_named() {
        let mesh = TabulatedMesh::new(1.5, TE, 8, vec![3e7; 8], vec![0], vec![0]).unwrap();
        let grid = Grid::new(20_000.0, 4).unwrap();
        let force = [F];
        let mut state = SdofState::new(&mesh, &grid, 0, 0.0, 0.0).unwrap();
        let mut q = vec![0.0; 3];
        let err = integrate(
            &system(&force),
            Scheme::default(),
            &mesh,
            &grid,
            &mut state,
            10,
            SdofOutput {
                u: &mut q,
                ..Default::default()
            },
        )
        .unwrap_err();
        assert!(matches!(err, GearError::InvalidArgument { ref name, .. } if name == "output u"));
    }
}
