//! N degrees of freedom: `M u'' + C(t) u' + K(t) u = f(t)`, with the mesh entering as a rank-one
//! term on top of constant matrices: `K(t) = K0 + k(t) d d^T`, `C(t) = C0 + c(k(t)) d d^T`,
//! where `d` is the mesh direction (for the paper's torsional model `d = (r1, r2)`, so that
//! `d^T u = r1 theta1 + r2 theta2` is the transmission error).
//!
//! Each step solves `(M + gamma h C + beta h^2 K) a1 = f1 - C v~ - K u~` (see the module
//! above). That matrix is symmetric positive definite; its Cholesky factor is computed once per
//! stiffness level for the regular step (faer) and reused by triangular solves, which allocate
//! nothing. The short steps that end on breakpoints factor their own. The acceleration is part
//! of the state, so a run cut into chunks repeats one run bit for bit.

use std::collections::HashMap;

use faer::linalg::triangular_solve::{solve_lower_triangular_in_place, solve_upper_triangular_in_place};
use faer::{Mat, MatMut, Par, Side};

use super::sdof::Damping;
use super::{drive, Grid, Position, Recorder, Scheme, Stepper};
use crate::error::{check_finite, GearError, Result};
use crate::force::Force;
use crate::mesh_stiffness::Timeline;

/// The mesh's rank-one coupling: direction `d` (m, per unit of the coordinates) and the damping
/// law of the mesh as a function of its stiffness.
#[derive(Debug, Clone, Copy)]
pub struct MeshCoupling<'a> {
    pub direction: &'a [f64],
    pub damping: Damping,
}

/// The system. Matrices are dense, row-major, `n x n`.
#[derive(Debug, Clone, Copy)]
pub struct Ndof<'a> {
    pub n: usize,
    pub mass: &'a [f64],
    pub damping: &'a [f64],
    pub stiffness: &'a [f64],
    pub mesh: Option<MeshCoupling<'a>>,
    pub force: Force<'a>,
}

impl Ndof<'_> {
    fn validate(&self) -> Result<()> {
        let n = self.n;
        if n == 0 {
            return Err(GearError::invalid("m", "a square matrix with at least one row"));
        }
        for (name, matrix) in [("m", self.mass), ("c", self.damping), ("k", self.stiffness)] {
            if matrix.len() != n * n {
                return Err(GearError::invalid(name, format!("a {n} x {n} matrix, got {} values", matrix.len())));
            }
            check_finite(name, matrix)?;
            let scale = matrix.iter().fold(0.0f64, |s, x| s.max(x.abs()));
            for i in 0..n {
                for j in 0..i {
                    if (matrix[i * n + j] - matrix[j * n + i]).abs() > 1e-12 * scale {
                        return Err(GearError::invalid(name, format!("a symmetric matrix, but [{i}, {j}] != [{j}, {i}]")));
                    }
                }
            }
        }
        if let Some(mesh) = &self.mesh {
            if mesh.direction.len() != n {
                return Err(GearError::invalid("mesh direction", format!("{n} values")));
            }
            check_finite("mesh direction", mesh.direction)?;
        }
        Ok(())
    }

    fn mesh_direction(&self) -> &[f64] {
        self.mesh.as_ref().map_or(&[], |m| m.direction)
    }

    fn mesh_damping(&self, k: f64) -> f64 {
        self.mesh.as_ref().map_or(0.0, |m| m.damping.at(k))
    }

    /// `M + gamma h C + beta h^2 K` at mesh stiffness `k` (mesh damping `c`), factored.
    fn factor_effective(&self, scheme: Scheme, k: f64, c: f64, h: f64) -> Result<Mat<f64>> {
        let (n, d) = (self.n, self.mesh_direction());
        let (wc, wk) = (scheme.gamma * h, scheme.beta * h * h);
        let s = Mat::from_fn(n, n, |i, j| {
            let mesh = if d.is_empty() { 0.0 } else { d[i] * d[j] * (wc * c + wk * k) };
            self.mass[i * n + j] + wc * self.damping[i * n + j] + wk * self.stiffness[i * n + j] + mesh
        });
        cholesky(&s).map_err(|_| {
            GearError::Solver(format!(
                "the effective stiffness M + gamma h C + beta h^2 K is not positive definite \
                 (mesh stiffness {k} N/m, step {h} s): check that M is positive definite and C, K \
                 positive semi-definite"
            ))
        })
    }

    /// `r = f - C v - K u` at mesh stiffness `k` (mesh damping `c`).
    fn residual(&self, k: f64, c: f64, u: &[f64], v: &[f64], r: &mut [f64]) {
        let n = self.n;
        for (i, ri) in r.iter_mut().enumerate() {
            let row = i * n..(i + 1) * n;
            let cv: f64 = self.damping[row.clone()].iter().zip(v).map(|(a, b)| a * b).sum();
            let ku: f64 = self.stiffness[row].iter().zip(u).map(|(a, b)| a * b).sum();
            *ri -= cv + ku;
        }
        let d = self.mesh_direction();
        if !d.is_empty() {
            let dv: f64 = d.iter().zip(v).map(|(a, b)| a * b).sum();
            let du: f64 = d.iter().zip(u).map(|(a, b)| a * b).sum();
            let w = c * dv + k * du;
            for (ri, di) in r.iter_mut().zip(d) {
                *ri -= w * di;
            }
        }
    }
}

fn cholesky(s: &Mat<f64>) -> std::result::Result<Mat<f64>, ()> {
    s.llt(Side::Lower).map(|llt| llt.L().to_owned()).map_err(|_| ())
}

/// Solve `L L^T x = r` in place.
fn solve(l: &Mat<f64>, r: &mut [f64]) {
    let n = r.len();
    let mut rhs = MatMut::from_column_major_slice_mut(r, n, 1);
    solve_lower_triangular_in_place(l.as_ref(), rhs.as_mut(), Par::Seq);
    solve_upper_triangular_in_place(l.transpose(), rhs.as_mut(), Par::Seq);
}

/// The state of a run: position, displacement, velocity and acceleration (one value per DOF).
#[derive(Debug, Clone, PartialEq)]
pub struct NdofState {
    pub position: Position,
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    pub a: Vec<f64>,
}

impl NdofState {
    /// The state at internal step `step` with displacement `u`, velocity `v`, and the
    /// acceleration that the equation of motion gives there.
    pub fn new<T: Timeline>(system: &Ndof, timeline: &T, grid: &Grid, step: u64, u: Vec<f64>, v: Vec<f64>) -> Result<Self> {
        system.validate()?;
        for (name, x) in [("u0", &u), ("v0", &v)] {
            if x.len() != system.n {
                return Err(GearError::invalid(name, format!("{} values, got {}", system.n, x.len())));
            }
            check_finite(name, x)?;
        }
        let position = Position::at_step(timeline, grid, step);
        let t = grid.time(step);
        system.force.validate(system.n, t)?;
        let k = timeline.segment_stiffness(position.segment);
        let mass = mass_factor(system)?;
        let mut a = vec![0.0; system.n];
        system.force.eval(t, &mut a);
        system.residual(k, system.mesh_damping(k), &u, &v, &mut a);
        solve(&mass, &mut a);
        Ok(NdofState { position, u, v, a })
    }
}

fn mass_factor(system: &Ndof) -> Result<Mat<f64>> {
    let n = system.n;
    cholesky(&Mat::from_fn(n, n, |i, j| system.mass[i * n + j]))
        .map_err(|_| GearError::invalid("m", "a symmetric positive definite mass matrix"))
}

/// Where the samples go: each slice is empty (not wanted) or holds `n_out` rows of `n` values
/// (`k`: one value per sample).
#[derive(Debug, Default)]
pub struct NdofOutput<'o> {
    pub u: &'o mut [f64],
    pub v: &'o mut [f64],
    pub a: &'o mut [f64],
    pub k: &'o mut [f64],
}

struct Level {
    k: f64,
    c: f64,
    factor: Mat<f64>,
}

struct NdofStepper<'s, 'o> {
    system: &'s Ndof<'s>,
    scheme: Scheme,
    h: f64,
    state: NdofState,
    mass: Mat<f64>,
    levels: Vec<Level>,
    level_of: HashMap<u64, usize>,
    level: usize,
    u_pred: Vec<f64>,
    v_pred: Vec<f64>,
    out: NdofOutput<'o>,
}

impl NdofStepper<'_, '_> {
    /// One step of length `h` to time `t1`; `factor` is that of the step's effective matrix.
    fn step(&mut self, h: f64, t1: f64, factor: Option<&Mat<f64>>) {
        let Scheme { gamma, beta } = self.scheme;
        let Level { k, c, .. } = self.levels[self.level];
        let s = &mut self.state;
        for i in 0..self.system.n {
            self.u_pred[i] = s.u[i] + h * s.v[i] + h * h * (0.5 - beta) * s.a[i];
            self.v_pred[i] = s.v[i] + h * (1.0 - gamma) * s.a[i];
        }
        self.system.force.eval(t1, &mut s.a);
        self.system.residual(k, c, &self.u_pred, &self.v_pred, &mut s.a);
        solve(factor.unwrap_or(&self.levels[self.level].factor), &mut s.a);
        for i in 0..self.system.n {
            s.u[i] = self.u_pred[i] + beta * h * h * s.a[i];
            s.v[i] = self.v_pred[i] + gamma * h * s.a[i];
        }
    }
}

impl Stepper for NdofStepper<'_, '_> {
    fn set_stiffness(&mut self, k: f64, t: f64) -> Result<()> {
        if !(k.is_finite() && k >= 0.0) {
            return Err(GearError::invalid("stiffness", format!("finite values >= 0, got {k}")));
        }
        self.level = match self.level_of.get(&k.to_bits()) {
            Some(&level) => level,
            None => {
                let c = self.system.mesh_damping(k);
                let factor = self.system.factor_effective(self.scheme, k, c, self.h)?;
                self.levels.push(Level { k, c, factor });
                self.level_of.insert(k.to_bits(), self.levels.len() - 1);
                self.levels.len() - 1
            }
        };
        let c = self.levels[self.level].c;
        let s = &mut self.state;
        self.system.force.eval(t, &mut s.a);
        self.system.residual(k, c, &s.u, &s.v, &mut s.a);
        solve(&self.mass, &mut s.a);
        Ok(())
    }

    fn regular_steps(&mut self, grid: &Grid, from: u64, to: u64, recorder: &mut Recorder) {
        for s in from + 1..=to {
            self.step(self.h, grid.time(s), None);
            if s < to && recorder.next_before(to) == Some(s) {
                self.record(recorder.index, grid.time(s));
                recorder.advance(1);
            }
        }
    }

    fn step_between(&mut self, t0: f64, t1: f64) -> Result<()> {
        let Level { k, c, .. } = self.levels[self.level];
        let factor = self.system.factor_effective(self.scheme, k, c, t1 - t0)?;
        self.step(t1 - t0, t1, Some(&factor));
        Ok(())
    }

    fn record(&mut self, index: usize, _t: f64) {
        let n = self.system.n;
        let rows = index * n..(index + 1) * n;
        let s = &self.state;
        for (slice, values) in [(&mut *self.out.u, &s.u), (&mut *self.out.v, &s.v), (&mut *self.out.a, &s.a)] {
            if !slice.is_empty() {
                slice[rows.clone()].copy_from_slice(values);
            }
        }
        if !self.out.k.is_empty() {
            self.out.k[index] = self.levels[self.level].k;
        }
    }
}

/// Integrate `system` over `n_out` output samples from `state`, which is advanced to the end
/// (same conventions as [`super::sdof::integrate`]). Without a mesh coupling the timeline's
/// stiffness is ignored.
pub fn integrate<T: Timeline>(
    system: &Ndof,
    scheme: Scheme,
    timeline: &T,
    grid: &Grid,
    state: &mut NdofState,
    n_out: usize,
    out: NdofOutput,
) -> Result<()> {
    system.validate()?;
    let n = system.n;
    for (name, slice, width) in [("u", &out.u, n), ("v", &out.v, n), ("a", &out.a, n), ("k", &out.k, 1)] {
        if !slice.is_empty() && slice.len() != n_out * width {
            return Err(GearError::invalid(format!("output {name}"), format!("{n_out} x {width} values or none")));
        }
    }
    if state.u.len() != n || state.v.len() != n || state.a.len() != n {
        return Err(GearError::invalid("state", format!("{n} values per vector")));
    }
    let t_end = grid.time(state.position.step + n_out as u64 * grid.substeps());
    system.force.validate(n, t_end)?;
    let position = state.position;
    let k0 = timeline.segment_stiffness(position.segment);
    let c0 = system.mesh_damping(k0);
    let mut stepper = NdofStepper {
        system,
        scheme,
        h: grid.step_length(),
        state: state.clone(),
        mass: mass_factor(system)?,
        levels: vec![Level { k: k0, c: c0, factor: system.factor_effective(scheme, k0, c0, grid.step_length())? }],
        level_of: HashMap::from([(k0.to_bits(), 0)]),
        level: 0,
        u_pred: vec![0.0; n],
        v_pred: vec![0.0; n],
        out,
    };
    let mut position = position;
    drive(&mut stepper, timeline, grid, &mut position, n_out)?;
    *state = stepper.state;
    state.position = position;
    Ok(())
}
