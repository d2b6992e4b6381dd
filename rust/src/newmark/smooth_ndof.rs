//! N degrees of freedom under a mesh stiffness that varies within each segment and jumps between
//! segments (the tabulated potential-energy mesh):
//!
//! ```text
//! M u'' + (C0 + c(k(t)) d d^T) u' + (K0 + k(t) d d^T) u = f(t)
//! ```
//!
//! the system of [`super::ndof`], whose piecewise-constant integrator builds one affine map per
//! stiffness level. Here k changes at every step, so each step is the predictor-corrector
//! Newmark step itself, with k and c taken at the step's end within the segment in force (as
//! for one DOF in [`super::smooth`]):
//!
//! ```text
//! k1 = k_j(t + h),  c1 = c(k1),  w = gamma h c1 + beta h^2 k1
//! u~ = u + h v + h^2 (1/2 - beta) a        v~ = v + h (1 - gamma) a
//! (S0 + w d d^T) a1 = r,  r = f1 - C0 v~ - K0 u~ - (c1 d^T v~ + k1 d^T u~) d
//! u1 = u~ + beta h^2 a1                    v1 = v~ + gamma h a1
//! ```
//!
//! with `S0 = M + gamma h C0 + beta h^2 K0`, which does not depend on k: it is factored (faer
//! Cholesky, `S0 = L L^T`) once per step length, with `z = S0^-1 d`. The rank-one mesh term is
//! then solved by Sherman-Morrison, `(S0 + w d d^T)^-1 = G - g z z^T` with `G = S0^-1` and
//! `g = w / (1 + w d^T z)`. S0 is positive definite when M is (C0 and K0 semi-definite), so
//! `d^T z >= 0` and `1 + w d^T z >= 1`: the update never divides by a small number.
//!
//! The step is written so that little of it waits for the previous one. With
//! `m = c1 d^T v~ + k1 d^T u~` (the mesh force of the predictor), `p = G C0 v~ + G K0 u~` and
//! `y = G f1`, `G r = y - p - z m` and `z^T r = d^T y - d^T p - (d^T z) m`, so
//!
//! ```text
//! a1 = y - p - z s,   s = m / (1 + w d^T z) + g (d^T y - d^T p)
//! ```
//!
//! k1, c1, w, g and the load's `y` (one pair of triangular solves, or none under a constant
//! load, whose `G f` is kept with the factor) depend on the time only; what depends on the
//! state is the predictor, two matrix-vector products with `G C0` and `G K0` (kept with the
//! factor; none for the torsional model, which has neither) and O(N) more, with no division and
//! no allocation. The regular steps have one length (one factor for the run); the short steps
//! before and after a breakpoint refactor a second, preallocated factor at their own length,
//! in place.
//!
//! The acceleration is carried from step to step: it satisfies the equation of motion at the
//! step's start with that time's k, which makes the scheme the trapezoidal rule of the linear
//! time-varying system, second order while k is smooth. At a breakpoint the step that ends there
//! uses the left limit of k, and the acceleration is recomputed with the right limit,
//! `a = M^-1 (f - C v - K u)`, so the jump costs no order. The carried acceleration is part of
//! the state ([`NdofState::a`]): a run cut into calls continues from it and gives the numbers of
//! one run bit for bit.
//!
//! Projected on the mesh direction (`q = d^T u`), with `1 / m_e = d^T M^-1 d` and no K0, C0 (the
//! paper's torsional model), every line above is the one-DOF step of [`super::smooth`] for
//! `m_e q'' + c(k) q' + k q = m_e d^T M^-1 f`: the two integrators give the same q to rounding.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::Mat;

use super::contact::{self, largest_certified, segment_bounds, Backlash, SegmentBounds, APART, BACK, DRIVE};
use super::ndof::solve;
use super::ndof::{
    equilibrium, factor_in_place, factor_scratch, mass_factor, MeshCoupling, Ndof, NdofOutput, NdofState,
};
use super::{drive, Grid, Recorder, Scheme, Stepper};
use crate::error::{check_finite, GearError, Result};
use crate::force::Force;
use crate::tabulated_mesh::{SegmentCurves, TabulatedMesh};
use std::collections::HashMap;

/// `S0 = M + gamma h C0 + beta h^2 K0 = L L^T` for one step length h, and what a step needs of
/// `G = S0^-1`: `z = G d`, `G C0`, `G K0` and, under a constant load, `G f`.
struct Factor {
    h: f64,
    /// L, row-major `n x n`; only the strict lower triangle is read.
    l: Vec<f64>,
    /// `1 / L_ii`: the solves multiply instead of dividing.
    inv_diag: Vec<f64>,
    z: Vec<f64>,
    /// `d^T z`.
    dz: f64,
    /// `G C0` and `G K0`, row-major `n x n` (left at zero when C0 or K0 is).
    gc: Vec<f64>,
    gk: Vec<f64>,
    /// `G f` and `d^T G f` under a constant load f.
    gf: Vec<f64>,
    dgf: f64,
}

impl Factor {
    fn empty(n: usize) -> Self {
        Factor {
            h: f64::NAN,
            l: vec![0.0; n * n],
            inv_diag: vec![0.0; n],
            z: vec![0.0; n],
            dz: 0.0,
            gc: vec![0.0; n * n],
            gk: vec![0.0; n * n],
            gf: vec![0.0; n],
            dgf: 0.0,
        }
    }

    /// Solve `L L^T x = r` in place. `N` is the size when fixed at compile time (0: `n`).
    #[inline(always)]
    fn solve<const N: usize>(&self, n: usize, r: &mut [f64]) {
        let n = if N == 0 { n } else { N };
        let (l, inv, r) = (&self.l[..n * n], &self.inv_diag[..n], &mut r[..n]);
        for i in 0..n {
            let mut s = r[i];
            for j in 0..i {
                s -= l[i * n + j] * r[j];
            }
            r[i] = s * inv[i];
        }
        for i in (0..n).rev() {
            let mut s = r[i];
            for j in i + 1..n {
                s -= l[j * n + i] * r[j];
            }
            r[i] = s * inv[i];
        }
    }
}

/// The workspace of faer's in-place Cholesky and of the solves for G's products, allocated once
/// per run.
struct Factoring {
    work: Mat<f64>,
    buffer: MemBuffer,
    column: Vec<f64>,
}

impl Factoring {
    fn new(n: usize) -> Self {
        Factoring {
            work: Mat::zeros(n, n),
            buffer: factor_scratch(n),
            column: vec![0.0; n],
        }
    }

    /// Factor `S0` at step length `h` into `factor`, with G's products, allocating nothing.
    fn factor(&mut self, model: &Model, h: f64, factor: &mut Factor) -> Result<()> {
        let system = model.system;
        let n = system.n;
        // S0 is the effective matrix without the mesh term (mesh stiffness and damping 0).
        system.effective_matrix(model.scheme, 0.0, 0.0, h, self.work.as_mut());
        factor_in_place(self.work.as_mut(), MemStack::new(&mut self.buffer)).map_err(|_| {
            GearError::Solver(format!(
                "M + gamma h C + beta h^2 K is not positive definite (step {h} s): check that M is \
                 positive definite and C, K positive semi-definite"
            ))
        })?;
        for i in 0..n {
            factor.inv_diag[i] = 1.0 / self.work[(i, i)];
            for j in 0..i {
                factor.l[i * n + j] = self.work[(i, j)];
            }
        }
        let d = model.direction;
        let column = &mut self.column;
        column.copy_from_slice(d);
        factor.solve::<0>(n, column);
        factor.z.copy_from_slice(column);
        factor.dz = dot(d, column);
        // Taken out of the factor while its solves fill them (moved, not reallocated).
        let (mut gc, mut gk) = (std::mem::take(&mut factor.gc), std::mem::take(&mut factor.gk));
        for (wanted, matrix, product) in [
            (model.has_c0, system.damping, &mut gc),
            (model.has_k0, system.stiffness, &mut gk),
        ] {
            if !wanted {
                continue;
            }
            for j in 0..n {
                for (i, x) in column.iter_mut().enumerate() {
                    *x = matrix[i * n + j];
                }
                factor.solve::<0>(n, column);
                for (i, x) in column.iter().enumerate() {
                    product[i * n + j] = *x;
                }
            }
        }
        (factor.gc, factor.gk) = (gc, gk);
        if let Force::Constant(f) = system.force {
            column.copy_from_slice(f);
            factor.solve::<0>(n, column);
            factor.gf.copy_from_slice(column);
            factor.dgf = dot(d, column);
        }
        factor.h = h;
        Ok(())
    }
}

#[inline(always)]
fn dot(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(a, b)| a * b).sum()
}

/// What a step reads and never changes.
struct Model<'s> {
    system: &'s Ndof<'s>,
    direction: &'s [f64],
    coupling: MeshCoupling<'s>,
    mesh: &'s TabulatedMesh,
    scheme: Scheme,
    /// Whether C0 and K0 have a nonzero entry: the torsional model has neither, and its step
    /// then skips two matrix-vector products.
    has_c0: bool,
    has_k0: bool,
}

/// What a step changes: the segment in force, k at the current time, (u, v, a) and scratch.
struct Motion {
    segment: u64,
    curves: SegmentCurves,
    k: f64,
    u: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    u_pred: Vec<f64>,
    v_pred: Vec<f64>,
    /// `G (C0 v~ + K0 u~)` and the load's `G f1`.
    p: Vec<f64>,
    y: Vec<f64>,
}

/// One step of length `h` to time `t1` with `factor` (of that length). `N` fixes the DOF count
/// at compile time (0: runtime), which unrolls the loops for the small models.
#[inline(always)]
fn step<const N: usize>(model: &Model, factor: &Factor, motion: &mut Motion, t1: f64, h: f64, mode: MeshMode) {
    let system = model.system;
    let n = if N == 0 { system.n } else { N };
    let Scheme { gamma, beta } = model.scheme;
    let hh = h * h;
    let d = &model.direction[..n];
    let z = &factor.z[..n];
    // What the time alone sets: the mesh's k, c and Sherman-Morrison weights, the load's G f1.
    let k_mesh = model.mesh.stiffness_of(motion.curves, t1);
    // Apart the mesh term is gone: no stiffness, no damping.
    let k = if mode.apart { 0.0 } else { k_mesh };
    let c = if mode.apart { 0.0 } else { model.coupling.damping.at(k) };
    let w = gamma * h * c + beta * hh * k;
    let inv = 1.0 / (1.0 + w * factor.dz);
    let g = w * inv;
    let (y, dy) = match system.force {
        Force::Constant(_) => (&factor.gf[..n], factor.dgf),
        Force::Sampled { .. } => {
            let y = &mut motion.y[..n];
            system.force.eval(t1, y);
            factor.solve::<N>(n, y);
            (&*y, dot(d, y))
        }
    };
    // What waits for the previous step.
    let (u, v, a) = (&mut motion.u[..n], &mut motion.v[..n], &mut motion.a[..n]);
    let (u_pred, v_pred, p) = (&mut motion.u_pred[..n], &mut motion.v_pred[..n], &mut motion.p[..n]);
    let (mut du, mut dv) = (0.0, 0.0);
    for i in 0..n {
        u_pred[i] = u[i] + h * v[i] + hh * (0.5 - beta) * a[i];
        v_pred[i] = v[i] + h * (1.0 - gamma) * a[i];
        du += d[i] * u_pred[i];
        dv += d[i] * v_pred[i];
    }
    // On the back flanks the mesh force is k (q + B) + c q'.
    let m = if mode.shift == 0.0 {
        c * dv + k * du
    } else {
        c * dv + k * (du + mode.shift)
    };
    let mut dp = 0.0;
    if model.has_c0 || model.has_k0 {
        let (gc, gk) = (&factor.gc[..n * n], &factor.gk[..n * n]);
        for i in 0..n {
            let mut x = 0.0;
            if model.has_k0 {
                x += (0..n).map(|j| gk[i * n + j] * u_pred[j]).sum::<f64>();
            }
            if model.has_c0 {
                x += (0..n).map(|j| gc[i * n + j] * v_pred[j]).sum::<f64>();
            }
            p[i] = x;
            dp += d[i] * x;
        }
    } else {
        p.fill(0.0);
    }
    // a1 = (G - g z z^T) (f1 - C0 v~ - K0 u~ - m d) = y - p - z s.
    let s = m * inv + g * (dy - dp);
    for i in 0..n {
        let a1 = y[i] - p[i] - s * z[i];
        u[i] = u_pred[i] + beta * hh * a1;
        v[i] = v_pred[i] + gamma * h * a1;
        a[i] = a1;
    }
    motion.k = k_mesh;
}

/// The mesh term a step takes: in drive contact the whole of it (`shift` 0), apart none, on
/// the back flanks `k (q + B) + c q'` (`shift` B).
#[derive(Debug, Clone, Copy)]
struct MeshMode {
    apart: bool,
    shift: f64,
}

impl MeshMode {
    const DRIVE: MeshMode = MeshMode {
        apart: false,
        shift: 0.0,
    };

    fn of(state: i8, gap: f64) -> Self {
        match state {
            DRIVE => Self::DRIVE,
            APART => MeshMode {
                apart: true,
                shift: 0.0,
            },
            _ => MeshMode {
                apart: false,
                shift: gap,
            },
        }
    }
}

/// A contact-loss run inside a call (contact.rs): the backlash, the contact state now, where
/// the samples' states go (empty: not wanted), and the state at the start of a step (to take
/// it again to an event).
struct Parting<'o> {
    backlash: Backlash,
    state: i8,
    out: &'o mut [i8],
    u0: Vec<f64>,
    v0: Vec<f64>,
    a0: Vec<f64>,
}

/// lambda where the stiffness and damping are the mesh's alone and the load is a constant
/// `lambda d` (the torsional model), else None.
fn load_along_mesh(system: &Ndof) -> Option<f64> {
    let only_mesh = system.stiffness.iter().chain(system.damping).all(|&x| x == 0.0);
    let Force::Constant(f) = system.force else {
        return None;
    };
    let d = system.mesh.as_ref()?.direction;
    let dd = dot(d, d);
    let lambda = dot(f, d) / dd;
    let along = f
        .iter()
        .zip(d)
        .all(|(fi, di)| (fi - lambda * di).abs() <= 1e-12 * fi.abs().max(lambda.abs()));
    (only_mesh && along && lambda > 0.0 && dd > 0.0).then_some(lambda)
}

/// The mesh stiffness of segment `segment` at `t`, checked (a table cannot give NaN, but the
/// message then names the place).
fn checked_stiffness(mesh: &TabulatedMesh, curves: SegmentCurves, t: f64) -> Result<f64> {
    let k = mesh.stiffness_of(curves, t);
    if !(k.is_finite() && k >= 0.0) {
        return Err(GearError::invalid(
            "stiffness",
            format!("finite values >= 0, got {k} at t = {t} s"),
        ));
    }
    Ok(k)
}

/// `a = M^-1 (f(t) - C v - K u)` at mesh stiffness k, into `a`.
fn coupling_of<'a>(system: &Ndof<'a>) -> Result<MeshCoupling<'a>> {
    system.mesh.ok_or_else(|| {
        GearError::invalid(
            "mesh_direction",
            "the mesh direction d (n values): a mesh stiffness needs the mesh term",
        )
    })
}

/// The state at internal step `step` with displacement `u`, velocity `v`, and the acceleration
/// of the equation of motion there, with the smooth stiffness at that time (not the level at the
/// segment's start, which [`NdofState::new`] would take).
pub fn initial_state(
    system: &Ndof,
    mesh: &TabulatedMesh,
    grid: &Grid,
    step: u64,
    u: Vec<f64>,
    v: Vec<f64>,
) -> Result<NdofState> {
    coupling_of(system)?;
    NdofState::with_stiffness(system, mesh, grid, step, u, v, |position, t| {
        checked_stiffness(mesh, mesh.segment_curves(position.segment), t)
    })
}

struct SmoothNdofStepper<'s, 'o> {
    model: Model<'s>,
    mass: Mat<f64>,
    motion: Motion,
    regular: Factor,
    short: Factor,
    factoring: Factoring,
    out: NdofOutput<'o>,
    /// None: the paper's linear contact (the mesh may pull).
    parting: Option<Parting<'o>>,
    /// The first error of the regular steps (which cannot return one).
    failure: Option<GearError>,
    /// With contact loss, where the stiffness and damping are the mesh's alone and the load a
    /// constant `lambda d` (the torsional model): lambda, N (None: no stride is certified).
    lambda: Option<f64>,
    /// The stiffness bounds of the segments' pair curves met so far, and the current
    /// segment's with the largest `V` certified for a whole stride.
    bounds: HashMap<(usize, Option<usize>), SegmentBounds>,
    certificate: Option<(SegmentBounds, f64)>,
}

impl SmoothNdofStepper<'_, '_> {
    fn contact_state(&self) -> i8 {
        self.parting.as_ref().map_or(DRIVE, |p| p.state)
    }

    fn gap(&self) -> f64 {
        self.parting.as_ref().map_or(f64::INFINITY, |p| p.backlash.gap())
    }

    /// `q = d^T u` and `q' = d^T v` now.
    fn q(&self) -> (f64, f64) {
        let d = self.model.direction;
        (dot(d, &self.motion.u), dot(d, &self.motion.v))
    }

    /// The acceleration of the equation of motion at `t` in contact state `state`, the mesh
    /// stiffness `motion.k`: `a = M^-1 (f - C0 v - K0 u - f_mesh d)`.
    fn mode_equilibrium(&mut self, state: i8, t: f64) {
        let system = self.model.system;
        let motion = &mut self.motion;
        let (k, c) = match state {
            APART => (0.0, 0.0),
            _ => (motion.k, self.model.coupling.damping.at(motion.k)),
        };
        system.force.eval(t, &mut motion.a);
        system.residual(k, c, &motion.u, &motion.v, &mut motion.a);
        if state == BACK {
            let kb = k * self.parting.as_ref().map_or(0.0, |p| p.backlash.gap());
            for (a, d) in motion.a.iter_mut().zip(self.model.direction) {
                *a -= kb * d;
            }
        }
        solve(self.mass.as_ref(), &mut motion.a);
    }

    /// One step of `h` s to `t1` in contact state `state`: with the regular factor where
    /// `regular`, else the short one refactored to `h` if need be.
    fn mode_step<const N: usize>(&mut self, state: i8, t1: f64, h: f64, regular: bool) -> Result<()> {
        let mode = MeshMode::of(state, self.gap());
        if regular {
            step::<N>(&self.model, &self.regular, &mut self.motion, t1, h, mode);
        } else {
            if h != self.short.h {
                self.factoring.factor(&self.model, h, &mut self.short)?;
            }
            step::<0>(&self.model, &self.short, &mut self.motion, t1, h, mode);
        }
        Ok(())
    }

    /// The step from `t0` to `t1` with teeth that part (contact.rs): taken in the contact
    /// state in force and, where q = d^T u ends past 0 or -B, cut at the root of the cubic
    /// Hermite interpolant of q over the step: the step taken again to that time, the
    /// displacement moved along d onto the boundary, the acceleration that of the new state,
    /// the rest of the step taken in it (and checked again).
    /// `h` is the step's length as the linear run takes it (the grid's step length for a
    /// regular step, not `t1 - t0`, which differs from it by rounding).
    fn contact_step<const N: usize>(&mut self, t0: f64, t1: f64, h: f64, regular: bool) -> Result<()> {
        let gap = self.gap();
        let Some(parting) = self.parting.as_mut() else {
            return Ok(());
        };
        let mut state = parting.state;
        parting.u0.copy_from_slice(&self.motion.u);
        parting.v0.copy_from_slice(&self.motion.v);
        parting.a0.copy_from_slice(&self.motion.a);
        let (mut from_t, mut from) = (t0, self.q());
        self.mode_step::<N>(state, t1, h, regular)?;
        for _ in 0..contact::MAX_EVENTS_PER_STEP {
            let end = self.q();
            let Some((s, boundary, next)) = contact::crossing(state, gap, t1 - from_t, from, end) else {
                break;
            };
            // Back to the start of this (part of the) step, then to the event.
            if let Some(parting) = self.parting.as_ref() {
                self.motion.u.copy_from_slice(&parting.u0);
                self.motion.v.copy_from_slice(&parting.v0);
                self.motion.a.copy_from_slice(&parting.a0);
            }
            let t_event = from_t + s;
            if s > 0.0 {
                self.mode_step::<0>(state, t_event, s, false)?;
            }
            let d = self.model.direction;
            let dd = dot(d, d);
            let shift = (boundary - dot(d, &self.motion.u)) / dd;
            for (u, di) in self.motion.u.iter_mut().zip(d) {
                *u += shift * di;
            }
            self.motion.k = self.model.mesh.stiffness_of(self.motion.curves, t_event);
            state = next;
            self.mode_equilibrium(state, t_event);
            from_t = t_event;
            from = (boundary, dot(d, &self.motion.v));
            if let Some(parting) = self.parting.as_mut() {
                parting.u0.copy_from_slice(&self.motion.u);
                parting.v0.copy_from_slice(&self.motion.v);
                parting.a0.copy_from_slice(&self.motion.a);
            }
            if t1 - from_t > 0.0 {
                self.mode_step::<0>(state, t1, t1 - from_t, false)?;
            } else {
                self.motion.k = self.model.mesh.stiffness_of(self.motion.curves, t1);
            }
        }
        if let Some(parting) = self.parting.as_mut() {
            parting.state = state;
        }
        Ok(())
    }

    /// Whether the teeth, in drive contact now, stay in contact for the next `span` s of the
    /// segment: the bound of the elastic mode (smooth.rs, `keeps_contact`) with `v^T M v` for
    /// `m v^2` (the mesh alone and the load along d: the same `dV/dt`, with lambda for F).
    fn keeps_contact(&mut self, span: f64, stride: f64) -> bool {
        let Some(lambda) = self.lambda else {
            return false;
        };
        let k = self.motion.k;
        if self.contact_state() != DRIVE || !(k > 0.0) {
            return false;
        }
        let (bounds, stride_limit) = match self.certificate {
            Some(certificate) => certificate,
            None => {
                let (mesh, curves) = (self.model.mesh, self.motion.curves);
                let bounds = *self
                    .bounds
                    .entry(TabulatedMesh::pairs(curves))
                    .or_insert_with(|| segment_bounds(mesh, curves));
                let certificate = (bounds, largest_certified(bounds, lambda, stride));
                self.certificate = Some(certificate);
                certificate
            }
        };
        let limit = if span == stride {
            stride_limit
        } else {
            largest_certified(bounds, lambda, span)
        };
        let (system, v) = (self.model.system, &self.motion.v);
        let n = system.n;
        let kinetic: f64 = (0..n)
            .map(|i| v[i] * (0..n).map(|j| system.mass[i * n + j] * v[j]).sum::<f64>())
            .sum();
        let e = k * dot(self.model.direction, &self.motion.u) - lambda;
        kinetic + e * e / k < limit
    }

    /// The regular steps from `from` to `to` with teeth that part: a stride certified to stay
    /// in drive contact as the linear run takes it, the others each step checked (the same
    /// arithmetic where nothing parts).
    fn parting_regular_steps<const N: usize>(
        &mut self,
        grid: &Grid,
        from: u64,
        to: u64,
        recorder: &mut Recorder,
    ) -> Result<()> {
        let (sub, h) = (grid.substeps(), grid.step_length());
        let mut p = from;
        while p < to {
            // Samples lie on the multiples of `substeps`: none strictly inside a piece.
            let stop = ((p / sub + 1) * sub).min(to);
            if self.keeps_contact((stop - p) as f64 * h, sub as f64 * h) {
                self.regular_steps_sized::<N>(grid, p, stop, recorder);
            } else {
                self.contact_regular_steps::<N>(grid, p, stop, recorder)?;
            }
            p = stop;
            if p < to && recorder.next_before(to) == Some(p) {
                self.record_sized::<N>(recorder.index);
                recorder.advance(1);
            }
        }
        Ok(())
    }

    /// The regular steps from `from` to `to` with teeth that part, each step checked.
    fn contact_regular_steps<const N: usize>(
        &mut self,
        grid: &Grid,
        from: u64,
        to: u64,
        recorder: &mut Recorder,
    ) -> Result<()> {
        for s in from + 1..=to {
            self.contact_step::<N>(grid.time(s - 1), grid.time(s), grid.step_length(), true)?;
            if s < to && recorder.next_before(to) == Some(s) {
                self.record_sized::<N>(recorder.index);
                recorder.advance(1);
            }
        }
        Ok(())
    }

    fn regular_steps_sized<const N: usize>(&mut self, grid: &Grid, from: u64, to: u64, recorder: &mut Recorder) {
        let h = grid.step_length();
        for s in from + 1..=to {
            let t = grid.time(s);
            step::<N>(&self.model, &self.regular, &mut self.motion, t, h, MeshMode::DRIVE);
            if s < to && recorder.next_before(to) == Some(s) {
                self.record_sized::<N>(recorder.index);
                recorder.advance(1);
            }
        }
    }

    /// Write sample `index`: rows of (u, v, a) and k. With N fixed the rows are a few moves,
    /// not calls to memcpy (a seventh of the step's time when every step is a sample).
    #[inline(always)]
    fn record_sized<const N: usize>(&mut self, index: usize) {
        let n = if N == 0 { self.model.system.n } else { N };
        let motion = &self.motion;
        for (slice, values) in [
            (&mut *self.out.u, &motion.u),
            (&mut *self.out.v, &motion.v),
            (&mut *self.out.a, &motion.a),
        ] {
            if let Some(row) = slice.get_mut(index * n..(index + 1) * n) {
                for (x, value) in row.iter_mut().zip(&values[..n]) {
                    *x = *value;
                }
            }
        }
        if let Some(k) = self.out.k.get_mut(index) {
            *k = motion.k;
        }
        if let Some(parting) = &mut self.parting {
            if let Some(x) = parting.out.get_mut(index) {
                *x = parting.state;
            }
        }
    }
}

impl Stepper for SmoothNdofStepper<'_, '_> {
    /// The stepper counts segments itself: [`drive`] enters them one by one, in order.
    fn set_stiffness(&mut self, _k: f64, t: f64) -> Result<()> {
        let motion = &mut self.motion;
        motion.segment += 1;
        motion.curves = self.model.mesh.segment_curves(motion.segment);
        motion.k = checked_stiffness(self.model.mesh, motion.curves, t)?;
        self.certificate = None;
        if self.parting.is_some() {
            self.mode_equilibrium(self.contact_state(), t);
            return Ok(());
        }
        equilibrium(
            self.model.system,
            &self.mass,
            motion.k,
            t,
            &motion.u,
            &motion.v,
            &mut motion.a,
        );
        Ok(())
    }

    fn regular_steps(&mut self, grid: &Grid, from: u64, to: u64, recorder: &mut Recorder) {
        if self.parting.is_some() {
            // A refactoring at an event's length can fail only where S0 is not positive
            // definite (it is at h): kept, and returned at the end of the call.
            let run = match self.model.system.n {
                1 => self.parting_regular_steps::<1>(grid, from, to, recorder),
                2 => self.parting_regular_steps::<2>(grid, from, to, recorder),
                3 => self.parting_regular_steps::<3>(grid, from, to, recorder),
                4 => self.parting_regular_steps::<4>(grid, from, to, recorder),
                _ => self.parting_regular_steps::<0>(grid, from, to, recorder),
            };
            if let Err(error) = run {
                self.failure.get_or_insert(error);
            }
            return;
        }
        match self.model.system.n {
            1 => self.regular_steps_sized::<1>(grid, from, to, recorder),
            2 => self.regular_steps_sized::<2>(grid, from, to, recorder),
            3 => self.regular_steps_sized::<3>(grid, from, to, recorder),
            4 => self.regular_steps_sized::<4>(grid, from, to, recorder),
            _ => self.regular_steps_sized::<0>(grid, from, to, recorder),
        }
    }

    fn step_between(&mut self, t0: f64, t1: f64) -> Result<()> {
        let h = t1 - t0;
        if self.parting.is_some() {
            return self.contact_step::<0>(t0, t1, h, false);
        }
        if h != self.short.h {
            self.factoring.factor(&self.model, h, &mut self.short)?;
        }
        step::<0>(&self.model, &self.short, &mut self.motion, t1, h, MeshMode::DRIVE);
        Ok(())
    }

    fn record(&mut self, index: usize, _t: f64) {
        self.record_sized::<0>(index);
    }
}

/// Integrate `system` over `n_out` output samples from `state` (advanced to the end), with the
/// stiffness of `mesh` followed within each segment. Samples as in [`super::ndof::integrate`]:
/// the start state and every `grid.substeps()` steps after it, (u, v, a) as rows of n values.
/// `state.a` must be the acceleration of the equation of motion ([`initial_state`] gives it) or
/// the one a previous call returned: the run continues from it, bit for bit.
pub fn integrate(
    system: &Ndof,
    scheme: Scheme,
    mesh: &TabulatedMesh,
    grid: &Grid,
    state: &mut NdofState,
    n_out: usize,
    out: NdofOutput,
) -> Result<()> {
    integrate_inner(system, scheme, mesh, grid, state, n_out, out, None).map(|_| ())
}

/// [`integrate`] with teeth that part (contact.rs): `contact` is the contact state at the
/// start (that of `d^T u`, see [`Backlash::state_of`]), advanced to the end; `states` (empty,
/// or one per sample) receives the state of every sample. Every step is checked for events
/// (the smooth N-DOF stepper takes every step anyway). `state.a` must be the acceleration of
/// the equation of motion in the start's contact state. The state is (u, v, a) and the
/// contact state, so a run cut into calls is one run bit for bit.
#[allow(clippy::too_many_arguments)]
pub fn integrate_contact(
    system: &Ndof,
    scheme: Scheme,
    mesh: &TabulatedMesh,
    grid: &Grid,
    state: &mut NdofState,
    contact: &mut i8,
    backlash: Backlash,
    n_out: usize,
    out: NdofOutput,
    states: &mut [i8],
) -> Result<()> {
    contact::check_run(*contact, states, n_out)?;
    let n = system.n;
    let parting = Parting {
        backlash,
        state: *contact,
        out: states,
        u0: vec![0.0; n],
        v0: vec![0.0; n],
        a0: vec![0.0; n],
    };
    *contact = integrate_inner(system, scheme, mesh, grid, state, n_out, out, Some(parting))?;
    Ok(())
}

/// The run of [`integrate`], with contact loss when `parting` is given; returns the contact
/// state at the end (drive contact without it).
#[allow(clippy::too_many_arguments)]
fn integrate_inner(
    system: &Ndof,
    scheme: Scheme,
    mesh: &TabulatedMesh,
    grid: &Grid,
    state: &mut NdofState,
    n_out: usize,
    out: NdofOutput,
    parting: Option<Parting>,
) -> Result<i8> {
    system.validate()?;
    let coupling = coupling_of(system)?;
    let n = system.n;
    for (name, slice, width) in [("u", &out.u, n), ("v", &out.v, n), ("a", &out.a, n), ("k", &out.k, 1)] {
        if !slice.is_empty() && slice.len() != n_out * width {
            return Err(GearError::invalid(
                format!("output {name}"),
                format!("{n_out} x {width} values or none"),
            ));
        }
    }
    for (name, x) in [("u", &state.u), ("v", &state.v), ("a", &state.a)] {
        if x.len() != n {
            return Err(GearError::invalid("state", format!("{n} values of {name}")));
        }
        check_finite("state", x)?;
    }
    let t0 = grid.time(state.position.step);
    let t_end = grid.time(state.position.step + n_out as u64 * grid.substeps());
    system.force.validate(n, t0, t_end)?;
    let model = Model {
        system,
        direction: coupling.direction,
        coupling,
        mesh,
        scheme,
        has_c0: system.damping.iter().any(|x| *x != 0.0),
        has_k0: system.stiffness.iter().any(|x| *x != 0.0),
    };
    let mut factoring = Factoring::new(n);
    let mut regular = Factor::empty(n);
    factoring.factor(&model, grid.step_length(), &mut regular)?;
    let mut position = state.position;
    let mut stepper = SmoothNdofStepper {
        mass: mass_factor(system)?,
        motion: Motion {
            segment: position.segment,
            curves: mesh.segment_curves(position.segment),
            k: checked_stiffness(mesh, mesh.segment_curves(position.segment), t0)?,
            u: state.u.clone(),
            v: state.v.clone(),
            a: state.a.clone(),
            u_pred: vec![0.0; n],
            v_pred: vec![0.0; n],
            p: vec![0.0; n],
            y: vec![0.0; n],
        },
        model,
        regular,
        short: Factor::empty(n),
        factoring,
        out,
        lambda: parting.as_ref().and_then(|_| load_along_mesh(system)),
        parting,
        failure: None,
        bounds: HashMap::new(),
        certificate: None,
    };
    drive(&mut stepper, mesh, grid, &mut position, n_out)?;
    if let Some(error) = stepper.failure.take() {
        return Err(error);
    }
    let contact = stepper.contact_state();
    let motion = stepper.motion;
    *state = NdofState {
        position,
        u: motion.u,
        v: motion.v,
        a: motion.a,
    };
    Ok(contact)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::force::Force;
    use crate::mesh_stiffness::{RectangularMesh, Timeline};
    use crate::newmark::contact::{Backlash, APART, BACK, DRIVE};
    use crate::newmark::ndof;
    use crate::newmark::sdof::{Damping, Sdof, SdofOutput, SdofState};
    use crate::newmark::smooth;

    const TE: f64 = 60.0 / (22.0 * 550.0);
    // The paper's pair (docs/theory.md section 1): base radii, disc inertias, 20 N m on the pinion.
    const R1: f64 = 0.020673;
    const R2: f64 = 0.041346;
    const J1: f64 = 5.7403e-5;
    const J2: f64 = 9.1845e-4;
    const T1: f64 = 20.0;

    fn m_e() -> f64 {
        J1 * J2 / (J1 * R2 * R2 + J2 * R1 * R1)
    }

    fn mu() -> f64 {
        2.0 * 0.05 * (m_e() / 4.98e7).sqrt()
    }

    /// A pair curve like the potential-energy one: stiffest near the pitch point.
    fn arched(eps: f64, samples: usize, scale: f64) -> Vec<f64> {
        (0..samples)
            .map(|i| {
                let s = eps * i as f64 / (samples - 1) as f64;
                scale * (2.2e7 + 1.8e7 * (std::f64::consts::PI * s / eps).sin())
            })
            .collect()
    }

    /// The arched mesh with pinion tooth 3 at 70 %.
    fn cracked_mesh() -> TabulatedMesh {
        let mut curves = arched(1.656, 101, 1.0);
        curves.extend(arched(1.656, 101, 0.7));
        let mut pinion = vec![0; 22];
        pinion[3] = 1;
        TabulatedMesh::new(1.656, TE, 101, curves, pinion, vec![0; 44]).unwrap()
    }

    /// A lumped torsional chain: `inertias` (kg m^2) joined by shafts (i, j, N m/rad, with
    /// damping 1e-5 s times their stiffness), the mesh between DOFs `pinion` and `pinion + 1`,
    /// T1 on DOF 0 and the balancing T1 r2 / r1 on the last DOF.
    struct Chain {
        n: usize,
        mass: Vec<f64>,
        damping: Vec<f64>,
        stiffness: Vec<f64>,
        direction: Vec<f64>,
        load: Vec<f64>,
        /// The load sampled every `SAMPLED` s instead, when not empty (rows of n values).
        sampled: Vec<f64>,
    }

    const SAMPLED: f64 = 1.0 / 20_000.0;

    fn chain(inertias: &[f64], shafts: &[(usize, usize, f64)], pinion: usize) -> Chain {
        let n = inertias.len();
        let mut mass = vec![0.0; n * n];
        let mut stiffness = vec![0.0; n * n];
        for (i, j) in inertias.iter().enumerate() {
            mass[i * n + i] = *j;
        }
        for &(i, j, ks) in shafts {
            stiffness[i * n + i] += ks;
            stiffness[j * n + j] += ks;
            stiffness[i * n + j] -= ks;
            stiffness[j * n + i] -= ks;
        }
        let damping = stiffness.iter().map(|k| 1e-5 * k).collect();
        let mut direction = vec![0.0; n];
        direction[pinion] = R1;
        direction[pinion + 1] = R2;
        let mut load = vec![0.0; n];
        load[0] = T1;
        load[n - 1] = T1 * R2 / R1;
        Chain {
            n,
            mass,
            damping,
            stiffness,
            direction,
            load,
            sampled: vec![],
        }
    }

    fn torsional() -> Chain {
        chain(&[J1, J2], &[], 0)
    }

    impl Chain {
        /// The load scaled by 1 + 0.3 sin(2 pi 730 t), sampled at 20 kHz over `samples`.
        fn with_fluctuating_load(mut self, samples: usize) -> Self {
            let load = std::mem::take(&mut self.load);
            self.sampled = (0..samples)
                .flat_map(|i| {
                    let scale = 1.0 + 0.3 * (2.0 * std::f64::consts::PI * 730.0 * i as f64 * SAMPLED).sin();
                    load.iter().map(move |f| f * scale)
                })
                .collect();
            self.load = load;
            self
        }

        fn system(&self) -> Ndof<'_> {
            Ndof {
                n: self.n,
                mass: &self.mass,
                damping: &self.damping,
                stiffness: &self.stiffness,
                mesh: Some(MeshCoupling {
                    direction: &self.direction,
                    damping: Damping::new(0.0, mu()).unwrap(),
                }),
                force: if self.sampled.is_empty() {
                    Force::Constant(&self.load)
                } else {
                    Force::Sampled {
                        interval: SAMPLED,
                        first: 0,
                        values: &self.sampled,
                    }
                },
            }
        }
    }

    /// The recorded (u, v, a, k) of a smooth run from rest at t = 0.
    fn run(chain: &Chain, mesh: &TabulatedMesh, grid: Grid, n_out: usize) -> [Vec<f64>; 4] {
        let system = chain.system();
        let mut state = initial_state(&system, mesh, &grid, 0, vec![0.0; chain.n], vec![0.0; chain.n]).unwrap();
        let [mut u, mut v, mut a] = [0; 3].map(|_| vec![0.0; n_out * chain.n]);
        let mut k = vec![0.0; n_out];
        let out = NdofOutput {
            u: &mut u,
            v: &mut v,
            a: &mut a,
            k: &mut k,
        };
        integrate(&system, Scheme::default(), mesh, &grid, &mut state, n_out, out).unwrap();
        [u, v, a, k]
    }

    fn largest_difference(x: &[f64], y: &[f64]) -> f64 {
        x.iter().zip(y).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max)
    }

    fn largest(x: &[f64]) -> f64 {
        x.iter().fold(0.0f64, |m, a| m.max(a.abs()))
    }

    /// Flat pair curves make the smooth mesh the rectangular wave (3e7 / 6e7 N/m); the
    /// piecewise-constant integrator (one full Cholesky factor per level, the step as an affine
    /// map) then gives the same motion: an independent check of the Sherman-Morrison step, of
    /// the short steps at the breakpoints and of the restarts, on the 2-DOF torsional model, a
    /// 4-DOF chain with shafts (C0, K0 != 0) and a 5-DOF one (the runtime-size path), under a
    /// constant and a sampled load.
    #[test]
    fn constant_curves_reproduce_the_rectangular_integrator() {
        let eps = 1.656;
        let flat = TabulatedMesh::new(eps, TE, 8, vec![3e7; 8], vec![0], vec![0]).unwrap();
        let rect = RectangularMesh::healthy(6e7, 3e7, eps, TE).unwrap();
        let grid = Grid::new(20_000.0, 50).unwrap();
        let n_out = 1000;
        let four = || chain(&[2e-3, J1, J2, 5e-3], &[(0, 1, 2e4), (2, 3, 5e4)], 1);
        let models = [
            torsional(),
            torsional().with_fluctuating_load(n_out + 1),
            four(),
            four().with_fluctuating_load(n_out + 1),
            chain(&[2e-3, J1, J2, 1e-3, 5e-3], &[(0, 1, 2e4), (2, 3, 5e4), (3, 4, 3e4)], 1),
        ];
        for chain in &models {
            let [u, v, a, k] = run(chain, &flat, grid, n_out);
            let system = chain.system();
            let zero = vec![0.0; chain.n];
            let mut state = NdofState::new(&system, &rect, &grid, 0, zero.clone(), zero).unwrap();
            let [mut ur, mut vr, mut ar] = [0; 3].map(|_| vec![0.0; n_out * chain.n]);
            let mut kr = vec![0.0; n_out];
            let out = NdofOutput {
                u: &mut ur,
                v: &mut vr,
                a: &mut ar,
                k: &mut kr,
            };
            ndof::integrate(&system, Scheme::default(), &rect, &grid, &mut state, n_out, out).unwrap();
            for (name, x, y) in [("u", &u, &ur), ("v", &v, &vr), ("a", &a, &ar)] {
                let error = largest_difference(x, y) / largest(y);
                assert!(error < 1e-9, "{} DOF, {name}: relative error {error}", chain.n);
            }
            assert_eq!(k, kr, "{} DOF", chain.n);
        }
    }

    /// The torsional model's transmission error q = r1 theta1 + r2 theta2 is the elastic mode
    /// of the one-DOF smooth integrator (docs/theory.md section 3): in exact arithmetic every step is
    /// the same (module doc), so the two differ by rounding only.
    #[test]
    fn the_torsional_model_gives_the_elastic_mode_of_the_one_dof_integrator() {
        let mesh = cracked_mesh();
        let grid = Grid::new(20_000.0, 50).unwrap();
        let n_out = 3000; // 0.15 s, 150 000 steps: past the cracked tooth's mesh, 1.4 revolutions
        let model = torsional();
        let f = T1 / R1;
        let q0 = f / mesh.stiffness_in(0, 0.0);
        let system = model.system();
        // On the elastic mode shape M^-1 d, as simulate() starts.
        let theta0 = vec![q0 * m_e() * R1 / J1, q0 * m_e() * R2 / J2];
        let mut state = initial_state(&system, &mesh, &grid, 0, theta0, vec![0.0; 2]).unwrap();
        let mut angles = vec![0.0; 2 * n_out];
        let out = NdofOutput {
            u: &mut angles,
            ..Default::default()
        };
        integrate(&system, Scheme::default(), &mesh, &grid, &mut state, n_out, out).unwrap();

        let force = [f];
        let elastic = Sdof {
            mass: m_e(),
            damping: Damping::new(0.0, mu()).unwrap(),
            force: Force::Constant(&force),
        };
        let mut one = SdofState::new(&mesh, &grid, 0, q0, 0.0).unwrap();
        let mut q = vec![0.0; n_out];
        let out = SdofOutput {
            u: &mut q,
            ..Default::default()
        };
        // The one-DOF steps one by one, as this integrator does (not its tabulated strides).
        smooth::integrate_with(&elastic, Scheme::default(), &mesh, &grid, &mut one, n_out, out, false).unwrap();
        let scale = f / 4.98e7;
        let error = (0..n_out)
            .map(|i| (R1 * angles[2 * i] + R2 * angles[2 * i + 1] - q[i]).abs())
            .fold(0.0, f64::max)
            / scale;
        // Rounding only: about 1e-16 of the state per step over 1.5e5 steps would be 1.5e-11
        // if it added up; it mostly cancels (measured 1.2e-14). A wrong step is off by far more
        // (a 0.1 % error in the Sherman-Morrison denominator: 5.8e-9).
        assert!(error < 1e-12, "error {error} of the static deflection");
        assert!(largest(&q) > 0.5 * scale, "a response to compare");
    }

    #[test]
    fn converges_at_second_order_with_breakpoints_off_the_grid() {
        let mesh = cracked_mesh();
        let model = chain(&[2e-3, J1, J2, 5e-3], &[(0, 1, 2e4), (2, 3, 5e4)], 1);
        let n_out = 400; // 20 ms at 20 kHz: four mesh periods
        let reference = run(&model, &mesh, Grid::new(20_000.0, 2560).unwrap(), n_out)[0].clone();
        let scale = largest(&reference);
        let errors: Vec<f64> = [20u64, 40, 80]
            .iter()
            .map(|&substeps| {
                let u = &run(&model, &mesh, Grid::new(20_000.0, substeps).unwrap(), n_out)[0];
                largest_difference(u, &reference) / scale
            })
            .collect();
        for pair in errors.windows(2) {
            let order = (pair[0] / pair[1]).log2();
            assert!((1.8..2.2).contains(&order), "errors {errors:?}");
        }
    }

    /// Cut into calls, with the state (and its carried acceleration) passed on, a run is one
    /// run bit for bit, also where a call ends on a breakpoint: on a grid of exactly 100 steps
    /// per mesh period the breakpoint n T_e falls on the sample that ends the first call.
    #[test]
    fn a_run_cut_into_calls_is_one_run_bit_for_bit() {
        let mesh = cracked_mesh();
        let model = torsional();
        let system = model.system();
        for (grid, cuts, on_breakpoint) in [
            (Grid::new(20_000.0, 37).unwrap(), [113usize, 114], false),
            (Grid::new(100.0 / TE, 3).unwrap(), [100, 101], true),
        ] {
            let first_end = (cuts[0] as u64 * grid.substeps()) as f64;
            let at_breakpoint = (mesh.segment_start(2) * grid.rate() - first_end).abs() <= super::super::MERGE;
            assert_eq!(at_breakpoint, on_breakpoint);
            let n_out = 300;
            let whole = run(&model, &mesh, grid, n_out);
            let mut state = initial_state(&system, &mesh, &grid, 0, vec![0.0; 2], vec![0.0; 2]).unwrap();
            let [mut u, mut v, mut a] = [0; 3].map(|_| vec![0.0; 2 * n_out]);
            let mut k = vec![0.0; n_out];
            for (s, e) in [(0, cuts[0]), (cuts[0], cuts[1]), (cuts[1], n_out)] {
                let out = NdofOutput {
                    u: &mut u[2 * s..2 * e],
                    v: &mut v[2 * s..2 * e],
                    a: &mut a[2 * s..2 * e],
                    k: &mut k[s..e],
                };
                integrate(&system, Scheme::default(), &mesh, &grid, &mut state, e - s, out).unwrap();
            }
            for (name, x, y) in [
                ("u", &u, &whole[0]),
                ("v", &v, &whole[1]),
                ("a", &a, &whole[2]),
                ("k", &k, &whole[3]),
            ] {
                let same = x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits());
                assert!(same, "{name} differs");
            }
        }
    }

    /// The torsional run with contact loss from q0 on the elastic mode shape with q' = `kick`
    /// (m/s), in calls cut at `cuts`: (q = d^T u per sample, contact states).
    fn run_contact(
        mesh: &TabulatedMesh,
        grid: Grid,
        n_out: usize,
        gap: f64,
        kick: f64,
        cuts: &[usize],
    ) -> (Vec<f64>, Vec<i8>) {
        let model = torsional();
        let system = model.system();
        let q0 = T1 / R1 / mesh.stiffness_in(0, 0.0);
        let u0 = vec![q0 * m_e() * R1 / J1, q0 * m_e() * R2 / J2];
        let v0 = vec![kick * m_e() * R1 / J1, kick * m_e() * R2 / J2];
        let mut state = initial_state(&system, mesh, &grid, 0, u0, v0).unwrap();
        let (mut u, mut states) = (vec![0.0; 2 * n_out], vec![0i8; n_out]);
        let mut contact = DRIVE;
        let mut edges = vec![0];
        edges.extend_from_slice(cuts);
        edges.push(n_out);
        for w in edges.windows(2) {
            let (a, b) = (w[0], w[1]);
            let out = NdofOutput {
                u: &mut u[2 * a..2 * b],
                ..Default::default()
            };
            let backlash = Backlash::new(gap).unwrap();
            integrate_contact(
                &system,
                Scheme::default(),
                mesh,
                &grid,
                &mut state,
                &mut contact,
                backlash,
                b - a,
                out,
                &mut states[a..b],
            )
            .unwrap();
        }
        let q = (0..n_out).map(|i| R1 * u[2 * i] + R2 * u[2 * i + 1]).collect();
        (q, states)
    }

    #[test]
    fn teeth_that_never_part_give_the_linear_run_bit_for_bit() {
        let mesh = cracked_mesh();
        let grid = Grid::new(20_000.0, 37).unwrap();
        let n_out = 600;
        let model = torsional();
        let system = model.system();
        let q0 = T1 / R1 / mesh.stiffness_in(0, 0.0);
        let theta0 = vec![q0 * m_e() * R1 / J1, q0 * m_e() * R2 / J2];
        let mut state = initial_state(&system, &mesh, &grid, 0, theta0, vec![0.0; 2]).unwrap();
        let mut angles = vec![0.0; 2 * n_out];
        let out = NdofOutput {
            u: &mut angles,
            ..Default::default()
        };
        integrate(&system, Scheme::default(), &mesh, &grid, &mut state, n_out, out).unwrap();
        let linear: Vec<f64> = (0..n_out)
            .map(|i| R1 * angles[2 * i] + R2 * angles[2 * i + 1])
            .collect();
        let (parting, states) = run_contact(&mesh, grid, n_out, f64::INFINITY, 0.0, &[]);
        assert!(states.iter().all(|&s| s == DRIVE));
        assert!(parting.iter().zip(&linear).all(|(p, q)| p.to_bits() == q.to_bits()));
    }

    #[test]
    fn contact_loss_gives_the_elastic_mode_of_the_one_dof_integrator_and_chunks_are_one_run() {
        let mesh = cracked_mesh();
        let grid = Grid::new(20_000.0, 50).unwrap();
        let n_out = 600;
        let f = T1 / R1;
        let q0 = f / mesh.stiffness_in(0, 0.0);
        let kick = -3.0 * q0 * (4.98e7 / m_e()).sqrt(); // the teeth part at once
        for gap in [f64::INFINITY, 0.5 * q0] {
            let (q, states) = run_contact(&mesh, grid, n_out, gap, kick, &[]);
            assert!(states.contains(&APART), "the teeth never parted");
            assert!(gap.is_infinite() || states.contains(&BACK), "no back contact");
            let force = [f];
            let elastic = Sdof {
                mass: m_e(),
                damping: Damping::new(0.0, mu()).unwrap(),
                force: Force::Constant(&force),
            };
            let mut one = SdofState::new(&mesh, &grid, 0, q0, kick).unwrap();
            let (mut q1, mut states1, mut contact) = (vec![0.0; n_out], vec![0i8; n_out], DRIVE);
            let out = SdofOutput {
                u: &mut q1,
                ..Default::default()
            };
            let backlash = Backlash::new(gap).unwrap();
            smooth::integrate_contact(
                &elastic,
                Scheme::default(),
                &mesh,
                &grid,
                &mut one,
                &mut contact,
                backlash,
                n_out,
                out,
                &mut states1,
            )
            .unwrap();
            let scale = f / 4.98e7;
            let error = largest_difference(&q, &q1) / scale;
            assert!(error < 1e-9, "gap {gap}: {error:e} of the static deflection");
            assert_eq!(states, states1);
            // Cut into calls, one on a sample just before an event.
            let first_apart = states.iter().position(|&s| s == APART).unwrap();
            let (parts, part_states) = run_contact(&mesh, grid, n_out, gap, kick, &[first_apart - 1, first_apart, 301]);
            assert!(
                parts.iter().zip(&q).all(|(p, x)| p.to_bits() == x.to_bits()),
                "gap {gap}: chunks differ"
            );
            assert_eq!(part_states, states);
        }
    }

    #[test]
    fn bad_input_is_named() {
        let mesh = cracked_mesh();
        let grid = Grid::new(20_000.0, 4).unwrap();
        let model = torsional();
        let mut system = model.system();
        let mut state = initial_state(&system, &mesh, &grid, 0, vec![0.0; 2], vec![0.0; 2]).unwrap();
        let name_of = |err: GearError| match err {
            GearError::InvalidArgument { name, .. } => name,
            other => panic!("not an argument error: {other:?}"),
        };
        let mut u = vec![0.0; 3];
        let out = NdofOutput {
            u: &mut u,
            ..Default::default()
        };
        let err = integrate(&system, Scheme::default(), &mesh, &grid, &mut state, 10, out).unwrap_err();
        assert_eq!(name_of(err), "output u");
        let mut short = state.clone();
        short.a.pop();
        let err = integrate(
            &system,
            Scheme::default(),
            &mesh,
            &grid,
            &mut short,
            1,
            NdofOutput::default(),
        );
        assert_eq!(name_of(err.unwrap_err()), "state");
        let err = initial_state(&system, &mesh, &grid, 0, vec![0.0; 3], vec![0.0; 2]).unwrap_err();
        assert_eq!(name_of(err), "u0");
        system.mesh = None;
        let err = integrate(
            &system,
            Scheme::default(),
            &mesh,
            &grid,
            &mut state,
            1,
            NdofOutput::default(),
        );
        assert_eq!(name_of(err.unwrap_err()), "mesh_direction");
        // An indefinite K0 (a negative shaft) cannot be factored: a solver error, no panic.
        let bad = chain(&[J1, J2, 1e-3], &[(1, 2, -1e9)], 0);
        let system = bad.system();
        let mut state = initial_state(&system, &mesh, &grid, 0, vec![0.0; 3], vec![0.0; 3]).unwrap();
        let err = integrate(
            &system,
            Scheme::default(),
            &mesh,
            &grid,
            &mut state,
            1,
            NdofOutput::default(),
        );
        assert!(matches!(err, Err(GearError::Solver(_))), "{err:?}");
    }
}
