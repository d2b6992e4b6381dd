//! Teeth that part in an N-DOF model: the rank-one mesh term of `q = d^T u` switched with the
//! contact state (the law is in newmark/contact.rs). In drive contact a step is the level's;
//! apart it is the system's without its mesh term; on the back flanks the level's under the
//! load `f - k B d` (since `k (q + B) d = k d d^T u + k B d`). Every internal step is taken
//! on its own and checked: where q ends past a boundary, the event time is the root of the
//! cubic Hermite interpolant of q over the step (Newmark) or of the exact partial steps
//! (bisection on their matrix exponentials), the step is taken again to it, u is moved along d
//! onto the boundary, and the rest of the step is taken in the new state. A segment entered in
//! drive contact whose energy bound keeps q > 0 for ever (`drive_lasts`) runs the linear
//! kernel's composed maps instead; the decision is carried between calls.

use std::collections::HashMap;

use faer::Mat;

use super::hot_loop::{affine, write_sample};
use super::level::Level;
use super::{short_step, solve, Ndof, NdofStepper};
use crate::error::{GearError, Result};
use crate::force::Force;
use crate::newmark::contact::{crossed, hermite, holding_side, Backlash, APART, BACK, DRIVE, MAX_EVENTS_PER_STEP};
use crate::newmark::{Fused, Grid, Method, Plain, Recorder};

/// A contact-loss run inside a call.
pub(crate) struct ContactRun<'o> {
    backlash: Backlash,
    pub(super) state: i8,
    pub(super) out: &'o mut [i8],
    /// M^-1 d: the back flanks' load -k B d in the acceleration.
    minv_d: Vec<f64>,
    /// The acceleration's load part in the contact state of a sample.
    minv_f_state: Vec<f64>,
    apart: Option<Level>,
    back: HashMap<u64, Level>,
    start: Vec<f64>,
    trial: Vec<f64>,
    /// A failure inside regular steps (which cannot return one), reported at the end.
    pub(super) failed: Option<GearError>,
    /// Whether the segment in force is certified to stay in drive contact (decided on entering
    /// it, carried between calls so that chunks do not change the decision).
    pub(super) certified: bool,
    /// Set once the call's first stiffness is in force: later ones are segment entries.
    pub(super) started: bool,
}

impl<'o> ContactRun<'o> {
    pub(super) fn new(
        system: &Ndof,
        mass: &Mat<f64>,
        backlash: Backlash,
        (state, certified): (i8, bool),
        out: &'o mut [i8],
    ) -> Self {
        let mut minv_d = system.mesh_direction().to_vec();
        solve(mass.as_ref(), &mut minv_d);
        let n = system.n;
        ContactRun {
            backlash,
            state,
            out,
            minv_d,
            minv_f_state: vec![0.0; n],
            apart: None,
            back: HashMap::new(),
            start: vec![0.0; 2 * n],
            trial: vec![0.0; 2 * n],
            failed: None,
            certified,
            started: false,
        }
    }
}

/// The level of contact state `state` (built by `prepare_contact_levels`).
fn level_for<'a>(stepper_levels: &'a [Level], level: usize, contact: &'a ContactRun, state: i8) -> &'a Level {
    let drive = &stepper_levels[level];
    match state {
        APART => contact.apart.as_ref().unwrap_or(drive),
        BACK => contact.back.get(&drive.k.to_bits()).unwrap_or(drive),
        _ => drive,
    }
}

impl<'s> NdofStepper<'s, '_> {
    fn q_of(&self, x: &[f64]) -> (f64, f64) {
        let (n, d) = (self.system.n, self.system.mesh_direction());
        let q = d.iter().zip(&x[..n]).map(|(a, b)| a * b).sum();
        let dq = d.iter().zip(&x[n..]).map(|(a, b)| a * b).sum();
        (q, dq)
    }

    fn gap(&self) -> f64 {
        self.contact.as_ref().map_or(f64::INFINITY, |c| c.backlash.gap())
    }

    /// The system, mesh stiffness and damping, and load shift `k B` of contact state `state`.
    fn mode(&self, state: i8) -> (Ndof<'s>, f64, f64, f64) {
        let level = &self.levels.levels[self.level];
        match state {
            APART => (
                Ndof {
                    mesh: None,
                    ..*self.system
                },
                0.0,
                0.0,
                0.0,
            ),
            BACK => (*self.system, level.k, level.c, level.k * self.gap()),
            _ => (*self.system, level.k, level.c, 0.0),
        }
    }

    /// Whether the drive contact of the state now lasts for ever at the level in force: where
    /// the energy `(u - u_s)^T K (u - u_s) + v^T M v` about the equilibrium cannot grow (the
    /// exact flow, Newmark's trapezoidal rule) and bounds `k (q - q_s)^2` (K = k d d^T and C =
    /// c d d^T, the mesh alone, with the load f = lambda d along it, as in the torsional
    /// model), `|q - q_s| <= sqrt(E / k)`; certified when that stays below q_s = lambda / k.
    fn drive_lasts(&self) -> bool {
        let system = self.system;
        let decays = matches!(self.method, Method::Exact) || self.method == Method::Newmark(Default::default());
        let only_mesh = system.stiffness.iter().chain(system.damping).all(|&x| x == 0.0);
        let (Force::Constant(f), true, true) = (system.force, decays, only_mesh) else {
            return false;
        };
        let (n, d) = (system.n, system.mesh_direction());
        let dd: f64 = d.iter().map(|x| x * x).sum();
        let lambda = f.iter().zip(d).map(|(a, b)| a * b).sum::<f64>() / dd;
        let along = f
            .iter()
            .zip(d)
            .all(|(fi, di)| (fi - lambda * di).abs() <= 1e-12 * fi.abs().max(lambda.abs()));
        let k = self.levels.levels[self.level].k;
        if !(along && k > 0.0) {
            return false;
        }
        let q_static = lambda / k;
        let (q, _) = self.q_of(&self.x);
        let v = &self.x[n..];
        let kinetic: f64 = (0..n)
            .map(|i| v[i] * (0..n).map(|j| system.mass[i * n + j] * v[j]).sum::<f64>())
            .sum();
        let energy = k * (q - q_static) * (q - q_static) + kinetic;
        let bound = q_static * (1.0 - 1e-6);
        q_static > 0.0 && energy / k < bound * bound
    }

    /// On entering a segment: its certificate (the call's first stiffness keeps the one carried).
    pub(super) fn certify_segment(&mut self) {
        let entering = self.contact.as_ref().is_some_and(|c| c.started);
        if entering {
            let certified = self.contact.as_ref().is_some_and(|c| c.state == DRIVE) && self.drive_lasts();
            if let Some(contact) = &mut self.contact {
                contact.certified = certified;
            }
        }
    }

    /// The levels of the states apart and on the back flanks at the stiffness in force.
    pub(super) fn prepare_contact_levels(&mut self) -> Result<()> {
        let Some(contact) = &mut self.contact else {
            return Ok(());
        };
        let constant = match self.system.force {
            Force::Constant(f) => Some(f),
            Force::Sampled { .. } => None,
        };
        if contact.apart.is_none() {
            let free = Ndof {
                mesh: None,
                ..*self.system
            };
            contact.apart = Some(Level::new(&free, self.method, &self.mass, 0.0, self.h, constant)?);
        }
        let k = self.levels.levels[self.level].k;
        let gap = contact.backlash.gap();
        if gap.is_finite() && !contact.back.contains_key(&k.to_bits()) {
            let shifted: Option<Vec<f64>> = constant.map(|f| {
                let d = self.system.mesh_direction();
                f.iter().zip(d).map(|(fi, di)| fi - k * gap * di).collect()
            });
            let level = Level::new(self.system, self.method, &self.mass, k, self.h, shifted.as_deref())?;
            contact.back.insert(k.to_bits(), level);
        }
        Ok(())
    }

    /// The loads at t0 and t1 less `shift d`, into f0 and f1.
    fn mode_loads(&mut self, shift: f64, t0: f64, t1: f64) {
        self.system.force.eval(t0, &mut self.f0);
        self.system.force.eval(t1, &mut self.f1);
        if shift != 0.0 {
            for (i, di) in self.system.mesh_direction().iter().enumerate() {
                self.f0[i] -= shift * di;
                self.f1[i] -= shift * di;
            }
        }
    }

    /// A step of any length from t0 to t1 in contact state `state`, on `x` in place.
    fn mode_step(&mut self, state: i8, t0: f64, t1: f64, x: &mut [f64]) -> Result<()> {
        if !(t1 > t0) {
            return Ok(());
        }
        let (system, k, c, shift) = self.mode(state);
        self.mode_loads(shift, t0, t1);
        let (method, mass, short) = (self.method, &self.mass, &mut self.short);
        short_step(&system, method, mass, short, (k, c, t1 - t0), x, &self.f0, &self.f1)
    }

    /// A regular step from t0 to t1 in contact state `state` by its level's map, on `x`.
    fn mode_regular_step(&mut self, state: i8, t0: f64, t1: f64, x: &mut [f64]) {
        let d = 2 * self.system.n;
        let constant = self.system.force.is_constant();
        if !constant {
            let shift = self.mode(state).3;
            self.mode_loads(shift, t0, t1);
        }
        let Some(contact) = &self.contact else {
            return;
        };
        let level = level_for(&self.levels.levels, self.level, contact, state);
        let scratch = &mut self.scratch;
        if constant {
            scratch.load.copy_from_slice(&level.constant_load);
        } else {
            scratch.load.fill(0.0);
            for i in 0..self.system.n {
                for r in 0..d {
                    scratch.load[r] += level.load0[i * d + r] * self.f0[i] + level.load1[i * d + r] * self.f1[i];
                }
            }
        }
        affine::<Plain, 0, 0>(d, d, &level.map, x, &scratch.load, &mut scratch.next, &mut scratch.odd);
        for (xi, dxi) in x.iter_mut().zip(&scratch.next) {
            *xi += dxi;
        }
    }

    /// One step from t0 to t1 (a regular one by the level's map, else a short step of its own
    /// length), cut at its contact events.
    pub(super) fn contact_step(&mut self, t0: f64, t1: f64, regular: bool) -> Result<()> {
        let Some(contact) = &mut self.contact else {
            return Ok(());
        };
        let (mut start, mut trial) = (std::mem::take(&mut contact.start), std::mem::take(&mut contact.trial));
        let mut x = std::mem::take(&mut self.x);
        let result = self.contact_step_from(t0, t1, regular, &mut x, &mut start, &mut trial);
        self.x = x;
        if let Some(contact) = &mut self.contact {
            (contact.start, contact.trial) = (start, trial);
        }
        result
    }

    fn contact_step_from(
        &mut self,
        t0: f64,
        t1: f64,
        regular: bool,
        x: &mut [f64],
        start: &mut [f64],
        trial: &mut [f64],
    ) -> Result<()> {
        let (n, gap) = (self.system.n, self.gap());
        let mut state = self.contact.as_ref().map_or(DRIVE, |c| c.state);
        let mut t = t0;
        start.copy_from_slice(x);
        if regular {
            self.mode_regular_step(state, t0, t1, x);
        } else {
            self.mode_step(state, t0, t1, x)?;
        }
        for _ in 0..MAX_EVENTS_PER_STEP {
            let ((q0, dq0), (q1, dq1)) = (self.q_of(start), self.q_of(x));
            let len = t1 - t;
            let mut by = len;
            let mut event = crossed(state, gap, q1);
            if event.is_none() && self.method == Method::Exact {
                // A dip through the boundary and back inside a (long) exact step: the extrema of
                // the Hermite cubic of q guess where, the exact partial step decides.
                if let Some(s) = hermite_extrema(len, (q0, dq0), (q1, dq1))
                    .into_iter()
                    .flatten()
                    .find(|&s| crossed(state, gap, hermite(len, (q0, dq0), (q1, dq1), s)).is_some())
                {
                    trial.copy_from_slice(start);
                    self.mode_step(state, t, t + s, trial)?;
                    event = crossed(state, gap, self.q_of(trial).0);
                    by = s;
                }
            }
            let Some((boundary, next)) = event else {
                break;
            };
            let sign = holding_side(state, next);
            let (mut a, mut b) = (0.0, by);
            for _ in 0..80 {
                let mid = 0.5 * (a + b);
                if !(mid > a && mid < b) {
                    break;
                }
                let q = match self.method {
                    Method::Newmark(_) => hermite(len, (q0, dq0), (q1, dq1), mid),
                    Method::Exact => {
                        trial.copy_from_slice(start);
                        self.mode_step(state, t, t + mid, trial)?;
                        self.q_of(trial).0
                    }
                };
                if sign * (q - boundary) >= 0.0 {
                    a = mid;
                } else {
                    b = mid;
                }
            }
            let s = 0.5 * (a + b);
            x.copy_from_slice(start);
            self.mode_step(state, t, t + s, x)?;
            // Onto the boundary along d, the direction in which q moves fastest.
            let d = self.system.mesh_direction();
            let (q, _) = self.q_of(x);
            let dd: f64 = d.iter().map(|di| di * di).sum();
            for i in 0..n {
                x[i] += (boundary - q) * d[i] / dd;
            }
            (state, t) = (next, t + s);
            start.copy_from_slice(x);
            self.mode_step(state, t, t1, x)?;
        }
        if let Some(contact) = &mut self.contact {
            contact.state = state;
        }
        Ok(())
    }

    /// The regular steps from `from` to `to`, one at a time with their events, recording the
    /// samples strictly between.
    pub(super) fn contact_regular_steps(&mut self, grid: &Grid, from: u64, to: u64, recorder: &mut Recorder) {
        for s in from..to {
            if let Err(error) = self.contact_step(grid.time(s), grid.time(s + 1), true) {
                if let Some(contact) = &mut self.contact {
                    contact.failed.get_or_insert(error);
                }
            }
            if s + 1 < to && recorder.next_before(to) == Some(s + 1) {
                self.contact_record(recorder.index, grid.time(s + 1));
                recorder.advance(1);
            }
        }
    }

    /// Record sample `index` in the contact state in force: its acceleration is that of the
    /// mesh force of the state; k is the mesh stiffness k(t) whatever the state.
    pub(super) fn contact_record(&mut self, index: usize, t: f64) {
        self.update_accel_load(t);
        let n = self.system.n;
        let gap = self.gap();
        let Some(contact) = &mut self.contact else {
            return;
        };
        let drive_k = self.levels.levels[self.level].k;
        let state = contact.state;
        let shift = if state == BACK { drive_k * gap } else { 0.0 };
        for i in 0..n {
            contact.minv_f_state[i] = self.minv_f[i] - shift * contact.minv_d[i];
        }
        let level = level_for(&self.levels.levels, self.level, contact, state);
        let minv_f = &contact.minv_f_state;
        if self.fused {
            write_sample::<Fused, 0, 0>(n, level, &self.x, minv_f, &mut self.scratch, &mut self.out, index);
        } else {
            write_sample::<Plain, 0, 0>(n, level, &self.x, minv_f, &mut self.scratch, &mut self.out, index);
        }
        if let Some(k) = self.out.k.get_mut(index) {
            *k = drive_k;
        }
        if let Some(x) = contact.out.get_mut(index) {
            *x = state;
        }
    }
}

/// The times in (0, h) where the cubic Hermite interpolant of (q0, q0') to (q1, q1') over h
/// has a zero derivative, earliest first.
fn hermite_extrema(h: f64, (q0, v0): (f64, f64), (q1, v1): (f64, f64)) -> [Option<f64>; 2] {
    // d/dtau of the interpolant on tau in [0, 1]: a tau^2 + b tau + c.
    let (a, b, c) = (
        6.0 * (q0 - q1) + 3.0 * h * (v0 + v1),
        6.0 * (q1 - q0) - h * (4.0 * v0 + 2.0 * v1),
        h * v0,
    );
    let inside = |tau: f64| (tau > 0.0 && tau < 1.0).then_some(tau * h);
    if a == 0.0 {
        return [if b != 0.0 { inside(-c / b) } else { None }, None];
    }
    let disc = b * b - 4.0 * a * c;
    if !(disc >= 0.0) {
        return [None, None];
    }
    let root = disc.sqrt();
    // The root that subtracts no nearly equal numbers, and its partner from the product.
    let big = -0.5 * (b + b.signum() * root);
    let (r1, r2) = (big / a, if big != 0.0 { c / big } else { 0.0 });
    let (lo, hi) = if r1 < r2 { (r1, r2) } else { (r2, r1) };
    [inside(lo), inside(hi)]
}
