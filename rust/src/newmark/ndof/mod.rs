//! N degrees of freedom: `M u'' + C(t) u' + K(t) u = f(t)`, with the mesh entering as a rank-one
//! term on top of constant matrices: `K(t) = K0 + k(t) d d^T`, `C(t) = C0 + c(k(t)) d d^T`,
//! where `d` is the mesh direction (for the paper's torsional model `d = (r1, r2)`, so that
//! `d^T u = r1 theta1 + r2 theta2` is the transmission error).
//!
//! A step solves `(M + gamma h C + beta h^2 K) a1 = f1 - C v~ - K u~` (see the module above);
//! that matrix is symmetric positive definite and faer factors it (Cholesky) once per stiffness
//! level. As for one DOF, the acceleration at the start of a step is the one of equilibrium,
//! `a = M^-1 (f - C v - K u)`, so a regular step is an affine map of x = (u, v):
//! `x1 = P x + Q0 f0 + Q1 f1`. P, Q0, Q1 are built once per level by stepping unit vectors with
//! the factor; a regular step is then one (2N x 2N) matrix-vector product that allocates
//! nothing and is unrolled for small N (the 2-DOF torsional model). The `substeps` steps from
//! one output sample to the next compose into one map of the same form, built once per level,
//! so that a decimated run costs one product per sample between breakpoints. The short steps
//! that end on breakpoints factor their own matrix, in preallocated space, and step directly.
//!
//! Here: the system, its state and output, the stepper and [`integrate`]; `level` builds the
//! maps, `hot_loop` runs them, `cholesky` holds the factorisations. A run cut into calls keeps
//! its levels in [`NdofLevels`] (`run::Integrator`), since building a level's maps costs far
//! more than a short call's steps: with its sample-to-sample jump, 0.1 ms a level for the
//! torsional model at 189 substeps (5 ms at 32 DOF), where 64 of its output samples cost
//! about 1 us.

mod cholesky;
mod contact;
mod hot_loop;
mod level;

use std::collections::HashMap;

pub(super) use cholesky::{factor_in_place, factor_scratch, solve};
use cholesky::{factor_small_in_place, not_positive_definite, solve_small, Solve, SMALL};
#[cfg(target_arch = "x86_64")]
use hot_loop::dispatch_constant_load_steps_fma;
use hot_loop::{affine, dispatch_constant_load_steps, write_sample, Scratch};
use level::{equilibrium_acceleration, step_increment, Level, StepWork};

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::{Mat, MatMut};

use super::sdof::Damping;
use super::{cpu_has_fma, drive, Fused, Grid, Method, Plain, Position, Recorder, Scheme, Stepper};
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
    pub(super) fn validate(&self) -> Result<()> {
        let n = self.n;
        if n == 0 {
            return Err(GearError::invalid("m", "a square matrix with at least one row"));
        }
        for (name, matrix) in [("m", self.mass), ("c", self.damping), ("k", self.stiffness)] {
            if matrix.len() != n * n {
                return Err(GearError::invalid(
                    name,
                    format!("a {n} x {n} matrix, got {} values", matrix.len()),
                ));
            }
            check_finite(name, matrix)?;
            let scale = matrix.iter().fold(0.0f64, |s, x| s.max(x.abs()));
            for i in 0..n {
                for j in 0..i {
                    if (matrix[i * n + j] - matrix[j * n + i]).abs() > 1e-12 * scale {
                        return Err(GearError::invalid(
                            name,
                            format!("a symmetric matrix, but [{i}, {j}] != [{j}, {i}]"),
                        ));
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

    pub(super) fn mesh_damping(&self, k: f64) -> f64 {
        self.mesh.as_ref().map_or(0.0, |m| m.damping.at(k))
    }

    /// `M + gamma h C + beta h^2 K` at mesh stiffness `k` (mesh damping `c`), into `s`.
    pub(super) fn effective_matrix(&self, scheme: Scheme, k: f64, c: f64, h: f64, mut s: MatMut<f64>) {
        let (n, d) = (self.n, self.mesh_direction());
        let (wc, wk) = (scheme.gamma * h, scheme.beta * h * h);
        for j in 0..n {
            for i in 0..n {
                let mesh = if d.is_empty() {
                    0.0
                } else {
                    d[i] * d[j] * (wc * c + wk * k)
                };
                s[(i, j)] = self.mass[i * n + j] + wc * self.damping[i * n + j] + wk * self.stiffness[i * n + j] + mesh;
            }
        }
    }

    /// `r = f - C v - K u` at mesh stiffness `k` (mesh damping `c`).
    pub(super) fn residual(&self, k: f64, c: f64, u: &[f64], v: &[f64], r: &mut [f64]) {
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
    pub fn new<T: Timeline>(
        system: &Ndof,
        timeline: &T,
        grid: &Grid,
        step: u64,
        u: Vec<f64>,
        v: Vec<f64>,
    ) -> Result<Self> {
        Self::with_stiffness(system, timeline, grid, step, u, v, |position, _| {
            Ok(timeline.segment_stiffness(position.segment))
        })
    }

    /// [`Self::new`] with the mesh stiffness at the start given by `stiffness(position, t)`.
    pub(super) fn with_stiffness<T: Timeline>(
        system: &Ndof,
        timeline: &T,
        grid: &Grid,
        step: u64,
        u: Vec<f64>,
        v: Vec<f64>,
        stiffness: impl FnOnce(Position, f64) -> Result<f64>,
    ) -> Result<Self> {
        system.validate()?;
        for (name, x) in [("u0", &u), ("v0", &v)] {
            if x.len() != system.n {
                return Err(GearError::invalid(
                    name,
                    format!("{} values, got {}", system.n, x.len()),
                ));
            }
            check_finite(name, x)?;
        }
        let position = Position::at_step(timeline, grid, step)?;
        let t = grid.time(step);
        system.force.validate(system.n, t, t)?;
        let k = stiffness(position, t)?;
        let mass = mass_factor(system)?;
        let mut a = vec![0.0; system.n];
        equilibrium(system, &mass, k, t, &u, &v, &mut a);
        Ok(NdofState { position, u, v, a })
    }
}

/// `a = M^-1 (f(t) - C v - K u)` at mesh stiffness k, with `mass` the factor of M.
pub(super) fn equilibrium(system: &Ndof, mass: &Mat<f64>, k: f64, t: f64, u: &[f64], v: &[f64], a: &mut [f64]) {
    system.force.eval(t, a);
    system.residual(k, system.mesh_damping(k), u, v, a);
    solve(mass.as_ref(), a);
}

pub(super) fn mass_factor(system: &Ndof) -> Result<Mat<f64>> {
    let n = system.n;
    let mut mass = Mat::from_fn(n, n, |i, j| system.mass[i * n + j]);
    factor_in_place(mass.as_mut(), MemStack::new(&mut factor_scratch(n)))
        .map_err(|_| GearError::invalid("m", "a symmetric positive definite mass matrix"))?;
    Ok(mass)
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

/// The levels a run has met, by stiffness, kept from one call to the next by
/// `run::Integrator`: for the system, method, grid and constant load they were built with only
/// (hence crate-private).
#[derive(Default)]
pub(crate) struct NdofLevels {
    levels: Vec<Level>,
    index_of: HashMap<u64, usize>,
}

struct NdofStepper<'s, 'o> {
    system: &'s Ndof<'s>,
    method: Method,
    h: f64,
    fused: bool,
    mass: Mat<f64>,
    /// x = (u, v).
    x: Vec<f64>,
    /// The levels met in this run, by stiffness.
    levels: NdofLevels,
    level: usize,
    /// M^-1 f: constant under a constant load, else updated where a sample is recorded.
    minv_f: Vec<f64>,
    /// The load at a step's start and end.
    f0: Vec<f64>,
    f1: Vec<f64>,
    scratch: Scratch,
    short: ShortStep,
    out: NdofOutput<'o>,
    /// None: the paper's linear contact.
    contact: Option<contact::ContactRun<'o>>,
}

/// Room for the steps that end on breakpoints, whose length is their own: their effective
/// matrix is built and factored here, so that they allocate nothing.
struct ShortStep {
    factor: Mat<f64>,
    stack: MemBuffer,
    a: Vec<f64>,
    dx: Vec<f64>,
    work: StepWork,
}

impl ShortStep {
    fn new(n: usize) -> Self {
        ShortStep {
            factor: Mat::zeros(n, n),
            stack: factor_scratch(n),
            a: vec![0.0; n],
            dx: vec![0.0; 2 * n],
            work: StepWork::new(n),
        }
    }
}

impl NdofStepper<'_, '_> {
    /// M^-1 f(t) into `minv_f`: the load part of the acceleration.
    fn update_accel_load(&mut self, t: f64) {
        if !self.system.force.is_constant() {
            self.system.force.eval(t, &mut self.minv_f);
            solve(self.mass.as_ref(), &mut self.minv_f);
        }
    }

    /// The state at the end of the run, with the acceleration as the samples give it.
    fn state_at(&mut self, position: Position, t: f64) -> NdofState {
        let n = self.system.n;
        self.update_accel_load(t);
        let level = &self.levels.levels[self.level];
        let s = &mut self.scratch;
        if self.fused {
            affine::<Fused, 0, 0>(n, 2 * n, &level.accel, &self.x, &self.minv_f, &mut s.a, &mut s.odd);
        } else {
            affine::<Plain, 0, 0>(n, 2 * n, &level.accel, &self.x, &self.minv_f, &mut s.a, &mut s.odd);
        }
        NdofState {
            position,
            u: self.x[..n].to_vec(),
            v: self.x[n..].to_vec(),
            a: s.a[..n].to_vec(),
        }
    }
}

impl Stepper for NdofStepper<'_, '_> {
    fn set_stiffness(&mut self, k: f64, _t: f64) -> Result<()> {
        if !(k.is_finite() && k >= 0.0) {
            return Err(GearError::invalid("stiffness", format!("finite values >= 0, got {k}")));
        }
        self.level = match self.levels.index_of.get(&k.to_bits()) {
            Some(&level) => level,
            None => {
                let constant = match self.system.force {
                    Force::Constant(f) => Some(f),
                    Force::Sampled { .. } => None,
                };
                let level = Level::new(self.system, self.method, &self.mass, k, self.h, constant)?;
                let levels = &mut self.levels;
                levels.levels.push(level);
                levels.index_of.insert(k.to_bits(), levels.levels.len() - 1);
                levels.levels.len() - 1
            }
        };
        self.certify_segment();
        self.prepare_contact_levels()
    }

    fn regular_steps(&mut self, grid: &Grid, from: u64, to: u64, recorder: &mut Recorder) {
        let first = recorder.index;
        if let Some(contact) = &self.contact {
            if !(contact.certified && contact.state == crate::newmark::contact::DRIVE) {
                self.contact_regular_steps(grid, from, to, recorder);
                return;
            }
        }
        self.linear_regular_steps(grid, from, to, recorder);
        // A certified window: the linear steps, in drive contact throughout.
        if let Some(contact) = &mut self.contact {
            if let Some(states) = contact.out.get_mut(first..recorder.index) {
                states.fill(super::contact::DRIVE);
            }
        }
    }
    fn step_between(&mut self, t0: f64, t1: f64) -> Result<()> {
        if self.contact.is_some() {
            return self.contact_step(t0, t1, false);
        }
        let (k, c, h) = (
            self.levels.levels[self.level].k,
            self.levels.levels[self.level].c,
            t1 - t0,
        );
        let system = self.system;
        system.force.eval(t0, &mut self.f0);
        system.force.eval(t1, &mut self.f1);
        let (f0, f1) = (&self.f0, &self.f1);
        short_step(
            system,
            self.method,
            &self.mass,
            &mut self.short,
            (k, c, h),
            &mut self.x,
            f0,
            f1,
        )
    }

    fn record(&mut self, index: usize, t: f64) {
        if self.contact.is_some() {
            self.contact_record(index, t);
            return;
        }
        // The same arithmetic as the fast loop's samples, so that chunking changes no bit.
        self.update_accel_load(t);
        let (n, level, minv_f) = (self.system.n, &self.levels.levels[self.level], &self.minv_f);
        if self.fused {
            write_sample::<Fused, 0, 0>(n, level, &self.x, minv_f, &mut self.scratch, &mut self.out, index);
        } else {
            write_sample::<Plain, 0, 0>(n, level, &self.x, minv_f, &mut self.scratch, &mut self.out, index);
        }
    }
}

impl NdofStepper<'_, '_> {
    fn linear_regular_steps(&mut self, grid: &Grid, from: u64, to: u64, recorder: &mut Recorder) {
        let n = self.system.n;
        if let Force::Constant(f) = self.system.force {
            let level = &self.levels.levels[self.level];
            if level.jump().is_none() && recorder.spans_a_stride(from, to) {
                level.build_jump_once(self.system, self.method, &self.mass, self.h, f, recorder.substeps);
            }
            let (x, minv_f, scratch, out) = (&mut self.x, &self.minv_f, &mut self.scratch, &mut self.out);
            if self.fused {
                #[cfg(target_arch = "x86_64")]
                // SAFETY: `fused` is set only where the CPU reports FMA.
                unsafe {
                    dispatch_constant_load_steps_fma(n, level, x, minv_f, scratch, out, from, to, recorder)
                }
            } else {
                dispatch_constant_load_steps::<Plain>(n, level, x, minv_f, scratch, out, from, to, recorder)
            }
            return;
        }
        let d = 2 * n;
        self.system.force.eval(grid.time(from), &mut self.f0);
        for s in from + 1..=to {
            self.system.force.eval(grid.time(s), &mut self.f1);
            let (f0, f1) = (&self.f0, &self.f1);
            let level = &self.levels.levels[self.level];
            let scratch = &mut self.scratch;
            scratch.load.fill(0.0);
            for i in 0..n {
                for r in 0..d {
                    scratch.load[r] += level.load0[i * d + r] * f0[i] + level.load1[i * d + r] * f1[i];
                }
            }
            affine::<Plain, 0, 0>(
                d,
                d,
                &level.map,
                &self.x,
                &scratch.load,
                &mut scratch.next,
                &mut scratch.odd,
            );
            for (xi, dxi) in self.x.iter_mut().zip(&scratch.next) {
                *xi += dxi;
            }
            std::mem::swap(&mut self.f0, &mut self.f1);
            if s < to && recorder.next_before(to) == Some(s) {
                self.record(recorder.index, grid.time(s));
                recorder.advance(1);
            }
        }
    }
}

/// One step of any length `h` from `x` (in place) with mesh stiffness k and damping c under
/// loads f0 to f1: Newmark with its own factorisation, or the exact map of that length.
#[allow(clippy::too_many_arguments)]
fn short_step(
    system: &Ndof,
    method: Method,
    mass: &Mat<f64>,
    short: &mut ShortStep,
    (k, c, h): (f64, f64, f64),
    x: &mut [f64],
    f0: &[f64],
    f1: &[f64],
) -> Result<()> {
    let d = 2 * system.n;
    match method {
        Method::Newmark(scheme) => {
            system.effective_matrix(scheme, k, c, h, short.factor.as_mut());
            let small = system.n <= SMALL;
            let factored = if small {
                factor_small_in_place(short.factor.as_mut())
            } else {
                factor_in_place(short.factor.as_mut(), MemStack::new(&mut short.stack))
            };
            factored.map_err(|_| not_positive_definite(k, h))?;
            let solve: Solve = if small { solve_small } else { solve };
            let (mass, factor) = (mass.as_ref(), short.factor.as_ref());
            equilibrium_acceleration(system, mass, k, c, x, f0, &mut short.a, solve);
            let (a, dx, work) = (&short.a, &mut short.dx, &mut short.work);
            step_increment(system, scheme, factor, k, c, h, x, a, f1, dx, work, solve);
        }
        Method::Exact => {
            // The exact map of an arbitrary length: a matrix exponential per short step,
            // the price of exactness (its allocations included).
            let level = Level::exact(system, mass, k, h, None);
            short.dx.fill(0.0);
            for (j, xj) in x.iter().enumerate() {
                for r in 0..d {
                    short.dx[r] += level.map[j * d + r] * xj;
                }
            }
            for i in 0..system.n {
                for r in 0..d {
                    short.dx[r] += level.load0[i * d + r] * f0[i] + level.load1[i * d + r] * f1[i];
                }
            }
        }
    }
    for (xi, dxi) in x.iter_mut().zip(&short.dx) {
        *xi += dxi;
    }
    Ok(())
}

/// Integrate `system` over `n_out` output samples from `state`, which is advanced to the end
/// (same conventions as [`super::sdof::integrate`]). Without a mesh coupling the timeline's
/// stiffness is ignored.
pub fn integrate<T: Timeline>(
    system: &Ndof,
    method: impl Into<Method>,
    timeline: &T,
    grid: &Grid,
    state: &mut NdofState,
    n_out: usize,
    out: NdofOutput,
) -> Result<()> {
    integrate_with(
        system,
        method.into(),
        timeline,
        grid,
        state,
        n_out,
        out,
        &mut NdofLevels::default(),
    )
}

/// [`integrate`] with the levels of earlier calls of the same run, which it extends.
#[allow(clippy::too_many_arguments)]
pub(crate) fn integrate_with<T: Timeline>(
    system: &Ndof,
    method: Method,
    timeline: &T,
    grid: &Grid,
    state: &mut NdofState,
    n_out: usize,
    out: NdofOutput,
    levels: &mut NdofLevels,
) -> Result<()> {
    integrate_inner(system, method, timeline, grid, state, n_out, out, levels, None).map(|_| ())
}

/// [`integrate_with`] with teeth that part (newmark/contact.rs), the mesh term switched with
/// the contact state of `q = d^T u`: `contact` is the state at the start, advanced to the end;
/// `states` (empty or one per sample) receives the state of every sample.
#[allow(clippy::too_many_arguments)]
pub(crate) fn integrate_contact_with<T: Timeline>(
    system: &Ndof,
    method: Method,
    timeline: &T,
    grid: &Grid,
    state: &mut NdofState,
    (contact, certified): (&mut i8, &mut bool),
    backlash: super::contact::Backlash,
    n_out: usize,
    out: NdofOutput,
    states: &mut [i8],
    levels: &mut NdofLevels,
) -> Result<()> {
    super::contact::check_run(*contact, states, n_out)?;
    if system.mesh.is_none() {
        return Err(GearError::invalid(
            "backlash",
            "None without a mesh term (mesh_direction)",
        ));
    }
    let mass = mass_factor(system)?;
    let mut run = contact::ContactRun::new(system, &mass, backlash, (*contact, *certified), states);
    // The run's very first segment is entered here, whatever the chunking.
    run.started = state.position.step == 0;
    (*contact, *certified) = integrate_inner(system, method, timeline, grid, state, n_out, out, levels, Some(run))?;
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn integrate_inner<'o, T: Timeline>(
    system: &Ndof,
    method: Method,
    timeline: &T,
    grid: &Grid,
    state: &mut NdofState,
    n_out: usize,
    out: NdofOutput<'o>,
    levels: &mut NdofLevels,
    contact: Option<contact::ContactRun<'o>>,
) -> Result<(i8, bool)> {
    system.validate()?;
    let n = system.n;
    for (name, slice, width) in [("u", &out.u, n), ("v", &out.v, n), ("a", &out.a, n), ("k", &out.k, 1)] {
        if !slice.is_empty() && slice.len() != n_out * width {
            return Err(GearError::invalid(
                format!("output {name}"),
                format!("{n_out} x {width} values or none"),
            ));
        }
    }
    if state.u.len() != n || state.v.len() != n || state.a.len() != n {
        return Err(GearError::invalid("state", format!("{n} values per vector")));
    }
    let t_end = grid.time(state.position.step + n_out as u64 * grid.substeps());
    system.force.validate(n, grid.time(state.position.step), t_end)?;
    let mass = mass_factor(system)?;
    let mut minv_f = vec![0.0; n];
    if let Force::Constant(f) = system.force {
        minv_f.copy_from_slice(f);
        solve(mass.as_ref(), &mut minv_f);
    }
    let scratch = Scratch {
        next: vec![0.0; 2 * n],
        odd: vec![0.0; 2 * n],
        load: vec![0.0; 2 * n],
        a: vec![0.0; n],
    };
    let mut stepper = NdofStepper {
        system,
        method,
        h: grid.step_length(),
        fused: cpu_has_fma(),
        mass,
        x: [state.u.as_slice(), state.v.as_slice()].concat(),
        levels: std::mem::take(levels),
        level: 0,
        minv_f,
        f0: vec![0.0; n],
        f1: vec![0.0; n],
        scratch,
        short: ShortStep::new(n),
        out,
        contact,
    };
    let mut position = state.position;
    let run = stepper
        .set_stiffness(timeline.segment_stiffness(position.segment), grid.time(position.step))
        .and_then(|()| {
            if let Some(contact) = &mut stepper.contact {
                contact.started = true;
            }
            drive(&mut stepper, timeline, grid, &mut position, n_out)
        });
    if run.is_ok() {
        *state = stepper.state_at(position, grid.time(position.step));
    }
    *levels = std::mem::take(&mut stepper.levels);
    if let Some(error) = stepper.contact.as_mut().and_then(|c| c.failed.take()) {
        return Err(error);
    }
    run.map(|()| {
        stepper
            .contact
            .as_ref()
            .map_or((super::contact::DRIVE, false), |c| (c.state, c.certified))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh_stiffness::RectangularMesh;
    use crate::newmark::sdof::{self, Sdof, SdofOutput, SdofState};

    const TE: f64 = 60.0 / (22.0 * 550.0);

    /// A sample-to-sample stride taken as one composed increment gives the samples that stepping
    /// gives (the same grid with every step recorded), to rounding: the torsional model (the
    /// fixed-size loop) and a five-disc drive line (any size), a cracked tooth's levels with
    /// breakpoints off the grid, both methods. The bound is 1e-11 of each quantity's peak: the
    /// free rigid-body angle of either run carries rounding drift of about 1e-12 of the angles
    /// over these 20 000 steps.
    #[test]
    fn strides_as_one_increment_equal_the_steps_they_compose() {
        let (r1, r2, j1, j2) = (0.020673, 0.041346, 5.7403e-5, 9.1845e-4);
        let mu = 2.0 * 0.05 * (0.10745 / 4.98e7f64).sqrt();
        let mut pinion = vec![1.0; 22];
        pinion[1] = 0.7;
        let mesh = RectangularMesh::new(6e7, 3e7, 1.66, TE, pinion, vec![1.0; 44]).unwrap();
        let torque = 20.0;
        // Motor, pinion | wheel, load, flywheel: shafts between, the mesh between 1 and 2.
        let (kp, kw, kf) = (2e4, 5e4, 3e4);
        #[rustfmt::skip]
        let line_k = [
            kp, -kp, 0.0, 0.0, 0.0,
            -kp, kp, 0.0, 0.0, 0.0,
            0.0, 0.0, kw, -kw, 0.0,
            0.0, 0.0, -kw, kw + kf, -kf,
            0.0, 0.0, 0.0, -kf, kf,
        ];
        let line_c = line_k.map(|k| 1e-5 * k);
        let line_m = {
            let mut m = [0.0; 25];
            for (i, j) in [1e-3, j1, j2, 2e-2, 5e-3].iter().enumerate() {
                m[6 * i] = *j;
            }
            m
        };
        let zeros = [0.0; 4];
        let (torsional_m, torsional_d, torsional_f) = ([j1, 0.0, 0.0, j2], [r1, r2], [torque, torque * r2 / r1]);
        let (line_d, line_f) = ([0.0, r1, r2, 0.0, 0.0], [torque, 0.0, 0.0, 0.0, torque * r2 / r1]);
        let mesh_damping = Damping::new(0.0, mu).unwrap();
        fn model<'a>(m: &'a [f64], c: &'a [f64], k: &'a [f64], d: &'a [f64], f: &'a [f64], mesh: Damping) -> Ndof<'a> {
            Ndof {
                n: d.len(),
                mass: m,
                damping: c,
                stiffness: k,
                mesh: Some(MeshCoupling {
                    direction: d,
                    damping: mesh,
                }),
                force: Force::Constant(f),
            }
        }
        let (fs, substeps, n_out) = (20_000.0, 50u64, 400);
        for system in [
            model(&torsional_m, &zeros, &zeros, &torsional_d, &torsional_f, mesh_damping),
            model(&line_m, &line_c, &line_k, &line_d, &line_f, mesh_damping),
        ] {
            let (n, mass) = (system.n, system.mass);
            for method in [Method::from(Scheme::default()), Method::Exact] {
                let run = |grid: Grid, samples: usize| {
                    let start = vec![1e-5; n];
                    let mut state = NdofState::new(&system, &mesh, &grid, 0, start, vec![0.0; n]).unwrap();
                    let [mut u, mut v, mut a] = [0; 3].map(|_| vec![0.0; n * samples]);
                    let out = NdofOutput {
                        u: &mut u,
                        v: &mut v,
                        a: &mut a,
                        k: &mut [],
                    };
                    integrate(&system, method, &mesh, &grid, &mut state, samples, out).unwrap();
                    [u, v, a]
                };
                let strided = run(Grid::new(fs, substeps).unwrap(), n_out);
                let stepped = run(Grid::new(fs * substeps as f64, 1).unwrap(), n_out * substeps as usize);
                for (name, x, y) in ["u", "v", "a"]
                    .iter()
                    .zip(&strided)
                    .zip(&stepped)
                    .map(|((n, x), y)| (n, x, y))
                {
                    let scale = y.iter().fold(0.0f64, |p, q| p.max(q.abs()));
                    let every = y.chunks(n).step_by(substeps as usize).flatten();
                    let error = x.iter().zip(every).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
                    assert!(
                        error < 1e-11 * scale,
                        "{n} DOF, {method:?}, {name}: {error:e} of {scale:e}"
                    );
                }
                // The rigid-body rotation (shafts untwisted, mesh unloaded) under a balanced load
                // from rest stays where it starts: its mass-weighted coordinate is constant.
                let rigid = if n == 2 {
                    vec![r2, -r1]
                } else {
                    vec![r2, r2, -r1, -r1, -r1]
                };
                let rotation = |u: &[f64]| (0..n).map(|i| rigid[i] * mass[i * n + i] * u[i]).sum::<f64>();
                let size = |u: &[f64]| (0..n).map(|i| (rigid[i] * mass[i * n + i] * u[i]).abs()).sum::<f64>();
                let u = &strided[0];
                let (first, scale) = (rotation(&u[..n]), u.chunks(n).map(size).fold(0.0, f64::max));
                let drift = u.chunks(n).map(|x| (rotation(x) - first).abs()).fold(0.0, f64::max);
                assert!(
                    drift < 1e-11 * scale,
                    "{n} DOF, {method:?}: rigid rotation drifts {drift:e} of {scale:e}"
                );
            }
        }
    }

    /// The torsional model's q by the matrix exponential equals the elastic mode's by the
    /// closed-form oscillator: two independent exact solutions of the same motion.
    #[test]
    fn exact_torsional_model_gives_the_exact_elastic_mode() {
        let (r1, r2, j1, j2) = (0.020673, 0.041346, 5.7403e-5, 9.1845e-4);
        let m_e = j1 * j2 / (j1 * r2 * r2 + j2 * r1 * r1);
        let mu = 2.0 * 0.05 * (m_e / 4.98e7f64).sqrt();
        let mut pinion = vec![1.0; 22];
        pinion[1] = 0.7;
        let mesh = RectangularMesh::new(6e7, 3e7, 1.66, TE, pinion, vec![1.0; 44]).unwrap();
        let grid = Grid::new(20_000.0, 1).unwrap();
        let n_out = 3000;
        let (mass, zeros, direction, load) = ([j1, 0.0, 0.0, j2], [0.0; 4], [r1, r2], [20.0, 20.0 * r2 / r1]);
        let system = Ndof {
            n: 2,
            mass: &mass,
            damping: &zeros,
            stiffness: &zeros,
            mesh: Some(MeshCoupling {
                direction: &direction,
                damping: Damping::new(0.0, mu).unwrap(),
            }),
            force: Force::Constant(&load),
        };
        let f = 20.0 / r1;
        let q0 = f / 6e7 * 0.85;
        let theta0 = vec![q0 * m_e * r1 / j1, q0 * m_e * r2 / j2];
        let mut state = NdofState::new(&system, &mesh, &grid, 0, theta0, vec![0.0; 2]).unwrap();
        let mut angles = vec![0.0; 2 * n_out];
        integrate(
            &system,
            Method::Exact,
            &mesh,
            &grid,
            &mut state,
            n_out,
            NdofOutput {
                u: &mut angles,
                ..Default::default()
            },
        )
        .unwrap();

        let force = [f];
        let elastic = Sdof {
            mass: m_e,
            damping: Damping::new(0.0, mu).unwrap(),
            force: Force::Constant(&force),
        };
        let mut one = SdofState::new(&mesh, &grid, 0, q0, 0.0).unwrap();
        let mut q = vec![0.0; n_out];
        sdof::integrate(
            &elastic,
            Method::Exact,
            &mesh,
            &grid,
            &mut one,
            n_out,
            SdofOutput {
                u: &mut q,
                ..Default::default()
            },
        )
        .unwrap();
        let scale = f / 4.98e7;
        for i in 0..n_out {
            let q2 = r1 * angles[2 * i] + r2 * angles[2 * i + 1];
            assert!((q2 - q[i]).abs() < 1e-11 * scale, "sample {i}: {q2} vs {}", q[i]);
        }
    }
}
