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
//! The acceleration a1 satisfies the equation of motion at the step's end with that time's k
//! (`m a1 + c1 v1 + k1 u1 = F1`, expand u1 and v1), so it is not state: the scheme is the
//! trapezoidal rule of the linear time-varying system, second order while k is smooth, and a
//! step is an affine map of (u, v) whose coefficients depend on k at its two ends only
//! ([`Law::step`]). They are formed off the chain that carries the state from step to step
//! (the division among them), which then costs two dependent multiply-adds per step. At a
//! breakpoint the step that ends there uses the left limit of k (the old segment) and the next
//! one starts from the right limit: the jump costs no order. The state being (u, v) alone, a
//! run cut into chunks is one run bit for bit, except where the steps are taken one by one
//! under a constant load (too few substeps for the tables below): that loop carries its
//! acceleration, which a chunk recomputes from the equation of motion, equal to rounding.
//!
//! Under a constant load the `substeps` steps from one output sample to the next (a stride)
//! are a map that depends only on where the stride starts within its segment, `tau = t / T_e -
//! n`, and on the segment's pair curves, the same in every cycle. [`StrideTable`] composes the
//! steps once per pair of curves (a pass over one segment) into the stride maps at nodes
//! `tau_i` a few steps apart and interpolates between them by cubics (Lagrange, 4 nodes), so a
//! stride costs one interpolated map however many steps it stands for; the `q`-step blocks
//! between nodes are interpolated likewise for the strides a breakpoint cuts. The maps are smooth in
//! tau as k is ([`strides`]), and the nodes lie 1/64 of the curves' sample spacing apart (or one step): the tests bound the
//! difference from the steps at 2e-13 of the static deflection. Strides that
//! hold a breakpoint, and runs under a sampled load, take the steps one by one.

use super::contact::{self, largest_certified, Backlash, SegmentBounds, APART, DRIVE};
use super::sdof::{Sdof, SdofOutput, SdofState};
use super::{cpu_has_fma, drive, Fused, Grid, MulAdd, Plain, Recorder, Scheme, Stepper};
use crate::error::{check_positive, GearError, Result};
use crate::force::Force;
use crate::mesh_stiffness::Timeline;
use crate::tabulated_mesh::{SegmentCurves, TabulatedMesh};
use std::collections::HashMap;

mod strides;

use strides::{Law, StridePlan, StrideTable, StrideTables, LONG};

/// A contact-loss run inside a call (contact.rs): the backlash, the contact state now, and
/// where the samples' states go (empty: not wanted).
struct Parting<'o> {
    backlash: Backlash,
    state: i8,
    out: &'o mut [i8],
}

struct SmoothStepper<'s, 'o> {
    system: &'s Sdof<'s>,
    mesh: &'s TabulatedMesh,
    law: Law,
    h: f64,
    dtau: f64,
    substeps: u64,
    segment: u64,
    curves: SegmentCurves,
    u: f64,
    v: f64,
    /// The stiffness at the current time, in the segment in force.
    k: f64,
    tables: Option<StrideTables>,
    fused: bool,
    out: SdofOutput<'o>,
    /// None: the paper's linear contact (the mesh may pull).
    parting: Option<Parting<'o>>,
    /// With contact loss: the stiffness bounds of the segments' pair curves met so far.
    bounds: HashMap<(usize, Option<usize>), SegmentBounds>,
    /// The current segment's bounds and the largest `V` certified for a whole stride (None:
    /// not yet needed in this segment).
    certificate: Option<(SegmentBounds, f64)>,
}

impl SmoothStepper<'_, '_> {
    /// Regular steps from internal step `from` to `to` within the current segment.
    #[inline(always)]
    fn steps(&mut self, grid: &Grid, from: u64, to: u64) {
        let (mesh, curves, law, h) = (self.mesh, self.curves, self.law, self.h);
        let origin = mesh.phase(curves, 0.0);
        let (mut u, mut v, mut k0) = (self.u, self.v, self.k);
        match self.system.force {
            // The local cubic steps evenly in position: a constant speed only.
            Force::Constant(f) if mesh.uniform_speed() => {
                let f = f[0];
                let mut s0 = from;
                while s0 < to {
                    let (c, steps) = mesh.local_cubic(curves, s0 as f64 * self.dtau + origin, self.dtau, to - s0);
                    for j in 1..=steps {
                        let x = j as f64;
                        let k1 = ((c[0] * x + c[1]) * x + c[2]) * x + c[3];
                        (u, v) = law.step(h, k0, k1, f, f).apply(u, v);
                        k0 = k1;
                    }
                    s0 += steps;
                }
            }
            force => {
                let mut f0 = force.scalar(grid.time(from));
                for s in from + 1..=to {
                    let t = grid.time(s);
                    let (k1, f1) = (mesh.stiffness_of(curves, t), force.scalar(t));
                    (u, v) = law.step(h, k0, k1, f0, f1).apply(u, v);
                    (k0, f0) = (k1, f1);
                }
            }
        }
        (self.u, self.v, self.k) = (u, v, k0);
    }

    /// The steps from `from` to `to` under the constant load `f`, each sample between them
    /// recorded as it is passed: the textbook step (fewer operations than the map of
    /// [`Law::step`] where each step has its own), its acceleration carried within the loop,
    /// k recorded as the local cubic gives it (the mesh's lookup to rounding).
    fn every_step(&mut self, f: f64, from: u64, to: u64, recorder: &mut Recorder) {
        if self.fused {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `fused` is set only where the CPU reports FMA.
            unsafe {
                every_step_fma(self, f, from, to, recorder)
            }
            #[cfg(not(target_arch = "x86_64"))]
            unreachable!()
        } else {
            every_step::<Plain>(self, f, from, to, recorder)
        }
    }

    /// The table of the current segment's curves, built when first needed; None where the
    /// segment is too short for one or the run has none.
    fn table(&mut self) -> Option<&StrideTable> {
        let (mesh, curves) = (self.mesh, self.curves);
        self.tables
            .as_mut()?
            .get_or_build(TabulatedMesh::pairs(curves), |law, plan| {
                StrideTable::build(law, mesh, curves, plan)
            })
    }

    /// The steps from `from` to `to` (fewer than a stride), as interpolated runs of [`LONG`]
    /// blocks and blocks of `q` steps where the segment has a table, then the rest one by one.
    fn part_of_stride(&mut self, grid: &Grid, from: u64, to: u64) {
        // Blocks of a step or three cost more interpolated than stepped.
        let q = match self.tables.as_ref() {
            Some(tables) if tables.plan.q >= 4 => tables.plan.q,
            _ => u64::MAX,
        };
        let mut p = from;
        if to - from >= q {
            let (mesh, curves) = (self.mesh, self.curves);
            let (mut u, mut v) = (self.u, self.v);
            if let Some(table) = self.table() {
                let long = LONG as u64 * q;
                while p + long <= to {
                    let Some(map) = table.long_block(mesh.phase(curves, grid.time(p))) else {
                        break;
                    };
                    (u, v) = map.apply(u, v);
                    p += long;
                }
                while p + q <= to {
                    (u, v) = table.block(mesh.phase(curves, grid.time(p))).apply(u, v);
                    p += q;
                }
            }
            if p > from {
                (self.u, self.v) = (u, v);
                self.k = mesh.stiffness_of(curves, grid.time(p));
            }
        }
        self.steps(grid, p, to);
    }

    /// The steps from `p` to `stop` (a stride, or the part of one a breakpoint or the window's
    /// end cuts) as the linear run takes them: one tabulated map for a whole stride, else
    /// blocks and steps.
    fn linear_stride(&mut self, grid: &Grid, p: u64, stop: u64) {
        let stride = if stop - p == self.substeps {
            let (mesh, curves, t) = (self.mesh, self.curves, grid.time(p));
            self.table().map(|table| table.stride(mesh.phase(curves, t)))
        } else {
            None
        };
        match stride {
            Some(map) => {
                (self.u, self.v) = map.apply(self.u, self.v);
                self.k = self.mesh.stiffness_of(self.curves, grid.time(stop));
            }
            None => self.part_of_stride(grid, p, stop),
        }
    }

    /// The stiffness bounds of the current segment's pair curves (computed once per pair).
    fn segment_bounds(&mut self) -> SegmentBounds {
        let (mesh, curves) = (self.mesh, self.curves);
        *self
            .bounds
            .entry(TabulatedMesh::pairs(curves))
            .or_insert_with(|| contact::segment_bounds(mesh, curves))
    }

    /// Whether the teeth, in drive contact now under a constant load, stay in contact for the
    /// next `span` s of the current segment: a bound on `V = m v^2 + (k q - F)^2 / k`, which
    /// the flow changes by `dV/dt = -2 c v^2 + k' (q^2 - (F/k)^2)`, so that with
    /// `W = sqrt(V)`, `W' <= a W + b` (`a = |k'| / 2 k_min`, `b = F |k'| / k_min^1.5`).
    /// Parting needs `k q - F = -F`, so `V >= F^2 / k_max`: a bound below that (with a margin
    /// for Newmark's error about the flow) certifies the span.
    fn keeps_contact(&mut self, span: f64) -> bool {
        let Force::Constant(f) = self.system.force else {
            return false;
        };
        let f = f[0];
        if self.contact_state() != DRIVE || !(f > 0.0) || !(self.k > 0.0) {
            return false;
        }
        let stride = self.substeps as f64 * self.h;
        let (bounds, stride_limit) = match self.certificate {
            Some(certificate) => certificate,
            None => {
                let bounds = self.segment_bounds();
                let certificate = (bounds, largest_certified(bounds, f, stride));
                self.certificate = Some(certificate);
                certificate
            }
        };
        let limit = if span == stride {
            stride_limit
        } else {
            largest_certified(bounds, f, span)
        };
        let e = self.k * self.u - f;
        self.law.mass * self.v * self.v + e * e / self.k < limit
    }

    fn contact_state(&self) -> i8 {
        self.parting.as_ref().map_or(DRIVE, |p| p.state)
    }

    fn gap(&self) -> f64 {
        self.parting.as_ref().map_or(f64::INFINITY, |p| p.backlash.gap())
    }

    /// One step of `len` s from `(u, v)` in contact state `state`, the stiffness going from
    /// `k0` to `k1` and the load from `f0` to `f1`: in drive contact the linear step, on the
    /// back flanks the same under `F - k B` (the mesh force `k (q + B) + c q'`), apart free
    /// flight (no mesh stiffness, no mesh damping).
    #[allow(clippy::too_many_arguments)]
    fn mode_step(&self, state: i8, len: f64, k0: f64, k1: f64, (u, v): (f64, f64), f0: f64, f1: f64) -> (f64, f64) {
        if !(len > 0.0) {
            return (u, v);
        }
        match state {
            DRIVE => self.law.step(len, k0, k1, f0, f1).apply(u, v),
            APART => contact::free_flight(self.law.mass, len, u, v, f0, f1),
            _ => {
                let gap = self.gap();
                self.law.step(len, k0, k1, f0 - k0 * gap, f1 - k1 * gap).apply(u, v)
            }
        }
    }

    /// The step from `t0` to `t1` (the state at `t0`, the load going from `f0` to `f1`) with
    /// teeth that part: taken in the contact state in force and, where its end lies past a
    /// boundary (q through 0 or -B), cut at the root of the cubic Hermite interpolant of its
    /// end states, the state put on the boundary, and the rest taken in the new contact state
    /// (and checked again). The stiffness at a cut is the mesh's at that time.
    fn checked_step(&mut self, t0: f64, t1: f64, f0: f64, f1: f64) {
        let (mesh, curves) = (self.mesh, self.curves);
        let len = t1 - t0;
        let (k0, k1) = (self.k, mesh.stiffness_of(curves, t1));
        let gap = self.gap();
        let k_at = |s: f64| {
            if s <= 0.0 {
                k0
            } else if s >= len {
                k1
            } else {
                mesh.stiffness_of(curves, t0 + s)
            }
        };
        let force_at = |s: f64| if s >= len { f1 } else { f0 + (f1 - f0) * (s / len) };
        let mut state = self.contact_state();
        let (mut done, mut from) = (0.0, (self.u, self.v));
        let mut end = self.mode_step(state, len, k0, k1, from, f0, f1);
        for _ in 0..contact::MAX_EVENTS_PER_STEP {
            let Some((s, boundary, next)) = contact::crossing(state, gap, len - done, from, end) else {
                break;
            };
            let (ka, kb) = (k_at(done), k_at(done + s));
            let (fa, fb) = (force_at(done), force_at(done + s));
            let (_, v) = self.mode_step(state, s, ka, kb, from, fa, fb);
            from = (boundary, v);
            (state, done) = (next, done + s);
            end = self.mode_step(state, len - done, kb, k1, from, fb, f1);
        }
        (self.u, self.v, self.k) = (end.0, end.1, k1);
        if let Some(parting) = &mut self.parting {
            parting.state = state;
        }
    }

    /// The regular steps from `from` to `to` with teeth that part: every step checked, the
    /// samples between recorded. The stride tables assume linear contact and are not used.
    fn parting_steps(&mut self, grid: &Grid, from: u64, to: u64, recorder: &mut Recorder) {
        let force = self.system.force;
        let mut f0 = force.scalar(grid.time(from));
        for s in from + 1..=to {
            let (t0, t1) = (grid.time(s - 1), grid.time(s));
            let f1 = force.scalar(t1);
            self.checked_step(t0, t1, f0, f1);
            f0 = f1;
            if s < to && recorder.next_before(to) == Some(s) {
                self.record(recorder.index, t1);
                recorder.advance(1);
            }
        }
    }

    fn check_stiffness(&self, t: f64) -> Result<()> {
        let k = self.k;
        if !(k.is_finite() && k >= 0.0) {
            return Err(GearError::invalid(
                "stiffness",
                format!("finite values >= 0, got {k} at t = {t} s"),
            ));
        }
        Ok(())
    }
}

/// The loop of [`SmoothStepper::every_step`]: k from the local cubic of the pair curves, the
/// reciprocal of the effective mass off the chain that carries (u, v, a).
#[inline(always)]
fn every_step<A: MulAdd>(stepper: &mut SmoothStepper, f: f64, from: u64, to: u64, recorder: &mut Recorder) {
    let (mesh, curves, law, h, dtau) = (stepper.mesh, stepper.curves, stepper.law, stepper.h, stepper.dtau);
    let origin = mesh.phase(curves, 0.0);
    let (mut u, mut v, mut k1) = (stepper.u, stepper.v, stepper.k);
    let mut a = law.acceleration(k1, u, v, f);
    let Law {
        mass: m,
        damping,
        gamma,
        beta,
    } = law;
    let (hh, gh) = (h * h, gamma * h);
    let (bhh, cu, cv) = (beta * hh, hh * (0.5 - beta), h * (1.0 - gamma));
    // D = m + gamma h c(k) + beta h^2 k = d0 + d1 k.
    let (d0, d1) = (m + gh * damping.constant, gh * damping.proportional + bhh);
    let out = &mut stepper.out;
    let mut next = recorder.next_before(to).unwrap_or(u64::MAX);
    let mut s0 = from;
    while s0 < to {
        let (c, steps) = mesh.local_cubic(curves, s0 as f64 * dtau + origin, dtau, to - s0);
        for j in 1..=steps {
            let x = j as f64;
            k1 = A::mul_add(A::mul_add(A::mul_add(c[0], x, c[1]), x, c[2]), x, c[3]);
            let c1 = damping.at(k1);
            let r = 1.0 / A::mul_add(d1, k1, d0);
            let u_pred = A::mul_add(cu, a, A::mul_add(h, v, u));
            let v_pred = A::mul_add(cv, a, v);
            a = A::mul_add(-k1, u_pred, A::mul_add(-c1, v_pred, f)) * r;
            u = A::mul_add(bhh, a, u_pred);
            v = A::mul_add(gh, a, v_pred);
            if s0 + j == next {
                let i = recorder.index;
                for (slice, value) in [(&mut *out.u, u), (&mut *out.v, v), (&mut *out.a, a), (&mut *out.k, k1)] {
                    if let Some(x) = slice.get_mut(i) {
                        *x = value;
                    }
                }
                recorder.advance(1);
                next = recorder.next_before(to).unwrap_or(u64::MAX);
            }
        }
        s0 += steps;
    }
    (stepper.u, stepper.v, stepper.k) = (u, v, k1);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "fma")]
unsafe fn every_step_fma(stepper: &mut SmoothStepper, f: f64, from: u64, to: u64, recorder: &mut Recorder) {
    every_step::<Fused>(stepper, f, from, to, recorder)
}

impl Stepper for SmoothStepper<'_, '_> {
    fn set_stiffness(&mut self, _k: f64, t: f64) -> Result<()> {
        self.segment += 1;
        self.certificate = None;
        self.curves = self.mesh.segment_curves(self.segment);
        self.k = self.mesh.stiffness_of(self.curves, t);
        self.check_stiffness(t)
    }

    fn regular_steps(&mut self, grid: &Grid, from: u64, to: u64, recorder: &mut Recorder) {
        if self.parting.is_some() && self.tables.is_none() {
            self.parting_steps(grid, from, to, recorder);
            return;
        }
        if self.tables.is_none() {
            if let (Force::Constant(f), true) = (self.system.force, self.mesh.uniform_speed()) {
                self.every_step(f[0], from, to, recorder);
                return;
            }
            for s in from + 1..=to {
                self.steps(grid, s - 1, s);
                if s < to && recorder.next_before(to) == Some(s) {
                    self.record(recorder.index, grid.time(s));
                    recorder.advance(1);
                }
            }
            return;
        }
        let sub = self.substeps;
        let mut p = from;
        while p < to {
            // Samples lie on the multiples of `substeps` (the run starts on one).
            let stop = ((p / sub + 1) * sub).min(to);
            if self.parting.is_none() || self.keeps_contact((stop - p) as f64 * self.h) {
                self.linear_stride(grid, p, stop);
            } else {
                self.parting_steps(grid, p, stop, recorder);
            }
            p = stop;
            if p < to && recorder.next_before(to) == Some(p) {
                self.record(recorder.index, grid.time(p));
                recorder.advance(1);
            }
        }
    }

    fn step_between(&mut self, t0: f64, t1: f64) -> Result<()> {
        let force = self.system.force;
        if self.parting.is_some() {
            self.checked_step(t0, t1, force.scalar(t0), force.scalar(t1));
            return Ok(());
        }
        let k1 = self.mesh.stiffness_of(self.curves, t1);
        let map = self.law.step(t1 - t0, self.k, k1, force.scalar(t0), force.scalar(t1));
        (self.u, self.v) = map.apply(self.u, self.v);
        self.k = k1;
        Ok(())
    }

    fn record(&mut self, index: usize, t: f64) {
        // k as the mesh gives it at t (the steps may have followed its local cubic, equal to
        // rounding), the value every integrator of this mesh records.
        let k = self.mesh.stiffness_of(self.curves, t);
        let f = self.system.force.scalar(t);
        // The acceleration of the mesh force in force: none apart, k (q + B) + c q' on the
        // back flanks.
        let a = match self.contact_state() {
            DRIVE => self.law.acceleration(k, self.u, self.v, f),
            APART => f / self.law.mass,
            _ => self.law.acceleration(k, self.u + self.gap(), self.v, f),
        };
        if let Some(parting) = &mut self.parting {
            if let Some(x) = parting.out.get_mut(index) {
                *x = parting.state;
            }
        }
        for (slice, value) in [
            (&mut *self.out.u, self.u),
            (&mut *self.out.v, self.v),
            (&mut *self.out.a, a),
            (&mut *self.out.k, k),
        ] {
            if let Some(x) = slice.get_mut(index) {
                *x = value;
            }
        }
    }
}

/// Integrate `system` over `n_out` output samples from `state` (advanced to the end), with
/// the stiffness of `mesh` followed within each segment. Samples as in
/// [`super::sdof::integrate`]: the start state and every `grid.substeps()` steps after it; a
/// run cut into chunks gives the numbers of one run, bit for bit where strides are tabulated
/// (module notes).
pub fn integrate(
    system: &Sdof,
    scheme: Scheme,
    mesh: &TabulatedMesh,
    grid: &Grid,
    state: &mut SdofState,
    n_out: usize,
    out: SdofOutput,
) -> Result<()> {
    integrate_with(system, scheme, mesh, grid, state, n_out, out, true)
}

/// [`integrate`], with the strides tabulated (where they pay) or stepped one by one.
#[allow(clippy::too_many_arguments)]
pub(crate) fn integrate_with(
    system: &Sdof,
    scheme: Scheme,
    mesh: &TabulatedMesh,
    grid: &Grid,
    state: &mut SdofState,
    n_out: usize,
    out: SdofOutput,
    tabulate: bool,
) -> Result<()> {
    integrate_inner(system, scheme, mesh, grid, state, n_out, out, tabulate, None).map(|_| ())
}

/// [`integrate`] with teeth that part (contact.rs): `contact` is the contact state at the
/// start (see [`Backlash::state_of`]), advanced to the end; `states` (empty, or one per
/// sample) receives the state of every sample. A stride (or the part of one within a segment)
/// that is certified to stay in drive contact ([`SmoothStepper::keeps_contact`]) is taken as
/// the linear run takes it, tables and all; the others step by step, each step checked for
/// events. The acceleration recorded is that of the mesh force in force. The state is (u, v)
/// and the contact state, and the certificate a function of it, so a run cut into chunks is
/// one run bit for bit.
#[allow(clippy::too_many_arguments)]
pub fn integrate_contact(
    system: &Sdof,
    scheme: Scheme,
    mesh: &TabulatedMesh,
    grid: &Grid,
    state: &mut SdofState,
    contact: &mut i8,
    backlash: Backlash,
    n_out: usize,
    out: SdofOutput,
    states: &mut [i8],
) -> Result<()> {
    contact::check_run(*contact, states, n_out)?;
    let parting = Parting {
        backlash,
        state: *contact,
        out: states,
    };
    *contact = integrate_inner(system, scheme, mesh, grid, state, n_out, out, true, Some(parting))?;
    Ok(())
}

/// The run of [`integrate_with`], with contact loss when `parting` is given; returns the
/// contact state at the end (drive contact without it).
#[allow(clippy::too_many_arguments)]
fn integrate_inner(
    system: &Sdof,
    scheme: Scheme,
    mesh: &TabulatedMesh,
    grid: &Grid,
    state: &mut SdofState,
    n_out: usize,
    out: SdofOutput,
    tabulate: bool,
    parting: Option<Parting>,
) -> Result<i8> {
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
    let curves = mesh.segment_curves(position.segment);
    let Scheme { gamma, beta } = scheme;
    let law = Law {
        mass: system.mass,
        damping: system.damping,
        gamma,
        beta,
    };
    let tables = match system.force {
        // A stride's map is a function of its start position only while the position advances
        // evenly, at a constant speed; at a speed that varies every step is taken.
        Force::Constant(f) if tabulate && mesh.uniform_speed() => StridePlan::new(mesh, grid, f[0]).map(|plan| {
            let kept = mesh.kept().take::<StrideTables>();
            kept.filter(|t| t.plan == plan && t.law == law)
                .unwrap_or_else(|| StrideTables::new(plan, law))
        }),
        _ => None,
    };
    let mut stepper = SmoothStepper {
        system,
        mesh,
        law,
        h: grid.step_length(),
        dtau: grid.step_length() / mesh.mesh_period(),
        substeps: grid.substeps(),
        segment: position.segment,
        curves,
        u: state.u,
        v: state.v,
        k: mesh.stiffness_of(curves, t0),
        tables,
        fused: cpu_has_fma(),
        out,
        parting,
        bounds: HashMap::new(),
        certificate: None,
    };
    stepper.check_stiffness(t0)?;
    drive(&mut stepper, mesh, grid, &mut position, n_out)?;
    if let Some(tables) = stepper.tables.take() {
        mesh.kept().put(tables);
    }
    *state = SdofState {
        position,
        u: stepper.u,
        v: stepper.v,
    };
    Ok(stepper.contact_state())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::force::Force;
    use crate::mesh_stiffness::RectangularMesh;
    use crate::newmark::contact::BACK;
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
        let grid = Grid::new(20_000.0, 100).unwrap();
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
        // The state is (u, v) alone, and a stride is tabulated or stepped by where it lies.
        assert_eq!(whole, parts);
        // Stepped one by one (too few substeps for tables) the loop carries its acceleration,
        // which a chunk's start recomputes from the equation of motion: equal to rounding.
        let grid = Grid::new(200_000.0, 4).unwrap();
        let whole = run(&mesh, grid, 3000);
        let mut state = SdofState::new(&mesh, &grid, 0, F / mesh.stiffness_in(0, 0.0), 0.0).unwrap();
        let mut parts = vec![0.0; 3000];
        for (a, b) in [(0usize, 1113usize), (1113, 1114), (1114, 3000)] {
            let out = SdofOutput {
                u: &mut parts[a..b],
                ..Default::default()
            };
            integrate(&system, Scheme::default(), &mesh, &grid, &mut state, b - a, out).unwrap();
        }
        for (x, y) in whole.iter().zip(&parts) {
            assert!((x - y).abs() < 1e-12 * F / 3e7, "{x} vs {y}");
        }
    }

    /// The run of `mesh` from the static state, with its strides tabulated or stepped.
    fn run_with(mesh: &TabulatedMesh, grid: Grid, n_out: usize, tabulate: bool) -> Vec<f64> {
        let force = [F];
        let system = system(&force);
        let k0 = mesh.stiffness_in(0, 0.0);
        let mut state = SdofState::new(mesh, &grid, 0, F / k0, 0.0).unwrap();
        let mut q = vec![0.0; n_out];
        let out = SdofOutput {
            u: &mut q,
            ..Default::default()
        };
        integrate_with(
            &system,
            Scheme::default(),
            mesh,
            &grid,
            &mut state,
            n_out,
            out,
            tabulate,
        )
        .unwrap();
        q
    }

    fn largest_difference(a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
    }

    #[test]
    fn tabulated_strides_are_the_steps_they_stand_for() {
        let eps = 1.656;
        // A healthy mesh, and one with a weakened pinion tooth: its pairs have their own tables.
        let mut curves = arched(eps, 257);
        curves.extend(arched(eps, 257).iter().map(|k| 0.7 * k));
        let mut pinion = vec![0; 22];
        pinion[3] = 1;
        let meshes = [
            TabulatedMesh::new(eps, TE, 257, arched(eps, 257), vec![0], vec![0]).unwrap(),
            TabulatedMesh::new(eps, TE, 257, curves, pinion, vec![0; 44]).unwrap(),
        ];
        let scale = F / 4.98e7;
        for mesh in &meshes {
            // The defaults of simulate (a mesh period of 99.2 samples), a grid on which it is a
            // whole number of samples, and a coarse one.
            for (fs, substeps) in [(20_000.0, 570), (100.0 / TE, 189), (10_000.0, 400)] {
                let grid = Grid::new(fs, substeps).unwrap();
                assert!(StridePlan::new(mesh, &grid, F).is_some());
                let n_out = (30.0 * TE * fs) as usize;
                let stepped = run_with(mesh, grid, n_out, false);
                let tabulated = run_with(mesh, grid, n_out, true);
                let error = largest_difference(&stepped, &tabulated) / scale;
                eprintln!("fs {fs} substeps {substeps}: {error:e}");
                assert!(
                    error < 2e-13,
                    "fs {fs}, substeps {substeps}: {error:e} of the static deflection"
                );
            }
        }
    }

    /// The run of `mesh` with contact loss from the static state kicked by `kick` times
    /// `F / k0 * omega` (the teeth part at once), tabulated or stepped: (q, contact states).
    fn parting_run(mesh: &TabulatedMesh, grid: Grid, n_out: usize, tabulate: bool, gap: f64) -> (Vec<f64>, Vec<i8>) {
        let force = [F];
        let system = system(&force);
        let k0 = mesh.stiffness_in(0, 0.0);
        let v0 = -3.0 * F / k0 * (k0 / M).sqrt();
        let mut state = SdofState::new(mesh, &grid, 0, F / k0, v0).unwrap();
        let (mut q, mut states) = (vec![0.0; n_out], vec![0i8; n_out]);
        let parting = Parting {
            backlash: Backlash::new(gap).unwrap(),
            state: DRIVE,
            out: &mut states,
        };
        let out = SdofOutput {
            u: &mut q,
            ..Default::default()
        };
        integrate_inner(
            &system,
            Scheme::default(),
            mesh,
            &grid,
            &mut state,
            n_out,
            out,
            tabulate,
            Some(parting),
        )
        .unwrap();
        (q, states)
    }

    #[test]
    fn constant_curves_with_contact_loss_reproduce_the_rectangular_integrator() {
        let eps = 1.66;
        let mesh = TabulatedMesh::new(eps, TE, 8, vec![3e7; 8], vec![0], vec![0]).unwrap();
        let rect = RectangularMesh::healthy(6e7, 3e7, eps, TE).unwrap();
        let grid = Grid::new(20_000.0, 50).unwrap();
        let n_out = 400;
        for gap in [f64::INFINITY, 0.5 * F / 6e7] {
            let (smooth, smooth_states) = parting_run(&mesh, grid, n_out, true, gap);
            let force = [F];
            let v0 = -3.0 * F / 6e7 * (6e7 / M).sqrt();
            let mut state = SdofState::new(&rect, &grid, 0, F / 6e7, v0).unwrap();
            let (mut q, mut states, mut contact) = (vec![0.0; n_out], vec![0i8; n_out], DRIVE);
            sdof::integrate_contact(
                &system(&force),
                Scheme::default(),
                &rect,
                &grid,
                &mut state,
                &mut contact,
                Backlash::new(gap).unwrap(),
                n_out,
                SdofOutput {
                    u: &mut q,
                    ..Default::default()
                },
                &mut states,
            )
            .unwrap();
            assert!(states.contains(&APART), "the teeth never parted");
            assert!(gap.is_infinite() || states.contains(&BACK), "no back contact");
            let scale = F / 4.98e7;
            let error = largest_difference(&smooth, &q) / scale;
            assert!(error < 1e-9, "gap {gap}: error {error} of the static deflection");
            assert_eq!(smooth_states, states);
        }
    }

    #[test]
    fn certified_strides_are_the_checked_steps_they_stand_for() {
        // Certified strides take the tables; a run stepped throughout checks every step: the
        // same contact states (a certified stride that parted would differ) and q to rounding.
        let eps = 1.656;
        let mesh = TabulatedMesh::new(eps, TE, 257, arched(eps, 257), vec![0], vec![0]).unwrap();
        let grid = Grid::new(20_000.0, 570).unwrap();
        let n_out = 600;
        for gap in [f64::INFINITY, 0.5 * F / 4e7] {
            let (tabulated, tabulated_states) = parting_run(&mesh, grid, n_out, true, gap);
            let (stepped, stepped_states) = parting_run(&mesh, grid, n_out, false, gap);
            assert!(stepped_states.contains(&APART));
            assert_eq!(tabulated_states, stepped_states);
            let error = largest_difference(&tabulated, &stepped) / (F / 4.98e7);
            assert!(error < 1e-10, "gap {gap}: {error:e} of the static deflection");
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
