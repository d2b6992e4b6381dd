//! One degree of freedom: `m q'' + c(t) q' + k(t) q = F(t)`, the paper's elastic mode.
//!
//! With the stiffness level and the step length fixed, a Newmark step is an affine map of
//! (u, v): the acceleration at the start of a step is not free, it is the one that satisfies
//! the equation of motion there, `a = (F - c v - k u) / m`. The map's eight coefficients are
//! computed once per (level, step length) by applying the step of [`step`] to unit inputs, so
//! a regular step costs four multiply-adds instead of the textbook's chain of ten operations.
//! The `substeps` steps from one output sample to the next compose into one such map too,
//! built once per level when a run first needs it: between two breakpoints a sample costs one
//! map, however many internal steps it stands for. The acceleration is only formed where a
//! sample is recorded.

use std::collections::HashMap;

use super::contact::{self, Backlash, Oscillation, APART, BACK, DRIVE};
pub use super::Method;
use super::{cpu_has_fma, drive, Fused, Grid, MulAdd, Plain, Position, Recorder, Scheme, Stepper};
use crate::error::{check_non_negative, check_positive, GearError, Result};
use crate::force::Force;
use crate::mesh_stiffness::Timeline;

/// Damping `c(k) = constant + proportional * k`, in N s/m (proportional in s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Damping {
    pub constant: f64,
    pub proportional: f64,
}

impl Damping {
    pub fn new(constant: f64, proportional: f64) -> Result<Self> {
        check_non_negative("damping constant", constant)?;
        check_non_negative("damping proportional", proportional)?;
        Ok(Damping { constant, proportional })
    }

    pub fn at(&self, k: f64) -> f64 {
        self.constant + self.proportional * k
    }
}

/// The system: mass (kg), damping law and load (N).
#[derive(Debug, Clone, Copy)]
pub struct Sdof<'a> {
    pub mass: f64,
    pub damping: Damping,
    pub force: Force<'a>,
}

/// The state of a run: its position on the grid and the displacement (m) and velocity (m/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SdofState {
    pub position: Position,
    pub u: f64,
    pub v: f64,
}

impl SdofState {
    /// The state at internal step `step` with displacement `u` and velocity `v`.
    pub fn new<T: Timeline>(timeline: &T, grid: &Grid, step: u64, u: f64, v: f64) -> Result<Self> {
        crate::error::check_finite("u0", &[u])?;
        crate::error::check_finite("v0", &[v])?;
        Ok(SdofState {
            position: Position::at_step(timeline, grid, step)?,
            u,
            v,
        })
    }

    /// The acceleration that the equation of motion gives in this state, m/s^2.
    pub fn acceleration<T: Timeline>(&self, system: &Sdof, timeline: &T, grid: &Grid) -> f64 {
        let k = timeline.segment_stiffness(self.position.segment);
        let t = grid.time(self.position.step);
        (system.force.scalar(t) - system.damping.at(k) * self.v - k * self.u) / system.mass
    }
}

/// Where the samples go: each slice is empty (not wanted) or one value per output sample.
#[derive(Debug, Default)]
pub struct SdofOutput<'o> {
    pub u: &'o mut [f64],
    pub v: &'o mut [f64],
    pub a: &'o mut [f64],
    pub k: &'o mut [f64],
}

impl SdofOutput<'_> {
    fn check(&self, n_out: usize) -> Result<()> {
        for (name, slice) in [("u", &self.u), ("v", &self.v), ("a", &self.a), ("k", &self.k)] {
            if !slice.is_empty() && slice.len() != n_out {
                return Err(GearError::invalid(
                    format!("output {name}"),
                    format!("{n_out} samples or none"),
                ));
            }
        }
        Ok(())
    }
}

/// One Newmark step of length `h` from (u, v) under load `f0` to the end load `f1`, with
/// constant (m, c, k). Returns (u1, v1).
#[allow(clippy::too_many_arguments)]
pub fn newmark_step(scheme: Scheme, m: f64, c: f64, k: f64, h: f64, u: f64, v: f64, f0: f64, f1: f64) -> (f64, f64) {
    let Scheme { gamma, beta } = scheme;
    let a = (f0 - c * v - k * u) / m;
    let u_pred = u + h * v + h * h * (0.5 - beta) * a;
    let v_pred = v + h * (1.0 - gamma) * a;
    let a1 = (f1 - c * v_pred - k * u_pred) / (m + gamma * h * c + beta * h * h * k);
    (u_pred + beta * h * h * a1, v_pred + gamma * h * a1)
}

/// One step of either method (see [`Method`]).
#[allow(clippy::too_many_arguments)]
pub fn step(method: Method, m: f64, c: f64, k: f64, h: f64, u: f64, v: f64, f0: f64, f1: f64) -> (f64, f64) {
    match method {
        Method::Newmark(scheme) => newmark_step(scheme, m, c, k, h, u, v, f0, f1),
        Method::Exact => StepMap::exact(m, c, k, h).apply(u, v, f0, f1),
    }
}

/// A step as an affine map: `u1 = uu u + uv v + u_load F0 + u_ramp (F1 - F0)`, likewise v1.
/// The load enters as its start value and its change so that a constant load costs no
/// cancellation.
#[derive(Debug, Clone, Copy)]
pub(crate) struct StepMap {
    pub uu: f64,
    pub uv: f64,
    pub u_load: f64,
    pub u_ramp: f64,
    pub vu: f64,
    pub vv: f64,
    pub v_load: f64,
    pub v_ramp: f64,
}

impl StepMap {
    fn new(method: Method, m: f64, c: f64, k: f64, h: f64) -> Self {
        match method {
            Method::Exact => Self::exact(m, c, k, h),
            Method::Newmark(scheme) => {
                let column = |u, v, f0, f1| newmark_step(scheme, m, c, k, h, u, v, f0, f1);
                let (uu, vu) = column(1.0, 0.0, 0.0, 0.0);
                let (uv, vv) = column(0.0, 1.0, 0.0, 0.0);
                let (u_load, v_load) = column(0.0, 0.0, 1.0, 1.0);
                let (u_ramp, v_ramp) = column(0.0, 0.0, 0.0, 1.0);
                StepMap {
                    uu,
                    uv,
                    u_load,
                    u_ramp,
                    vu,
                    vv,
                    v_load,
                    v_ramp,
                }
            }
        }
    }

    /// The exact map of `m q'' + c q' + k q = F0 + (F1 - F0) s / h` over `0 <= s <= h`, k > 0:
    /// with `sigma = c / 2m` and `D = k/m - sigma^2`, the free response is
    /// `e^(-sigma h) [[C + sigma S, S], [-(k/m) S, C - sigma S]]` where `C = cos(sqrt(D) h)` and
    /// `S = sin(sqrt(D) h) / sqrt(D)` (cosh and sinh when over-damped, `1` and `h` when critical:
    /// one series covers the three near `D h^2 = 0`), and the particular solution of the ramp
    /// is `q = (F - c F') / k` with `F' = (F1 - F0) / h`.
    pub(crate) fn exact(m: f64, c: f64, k: f64, h: f64) -> Self {
        let sigma = c / (2.0 * m);
        let w2 = k / m;
        let z = (w2 - sigma * sigma) * h * h;
        // e^(-sigma h) C and e^(-sigma h) S, without overflow when heavily over-damped.
        let (ec, es) = if z < -1e-4 {
            let r = (-z).sqrt();
            let (p, q) = ((r - sigma * h).exp(), (-r - sigma * h).exp());
            (0.5 * (p + q), h * 0.5 * (p - q) / r)
        } else {
            let (cosine, sine_over) = if z > 1e-4 {
                let r = z.sqrt();
                (r.cos(), r.sin() / r)
            } else {
                (
                    1.0 - z / 2.0 * (1.0 - z / 12.0 * (1.0 - z / 30.0)),
                    1.0 - z / 6.0 * (1.0 - z / 20.0 * (1.0 - z / 42.0)),
                )
            };
            let e = (-sigma * h).exp();
            (e * cosine, e * h * sine_over)
        };
        let (uu, uv, vu, vv) = (ec + sigma * es, es, -w2 * es, ec - sigma * es);
        // The ramp's particular solution at s = 0 and s = h, per unit of F1 - F0.
        let (ramp_u0, ramp_v) = (-c / (h * k * k), 1.0 / (h * k));
        StepMap {
            uu,
            uv,
            vu,
            vv,
            u_load: (1.0 - uu) / k,
            v_load: -vu / k,
            u_ramp: (1.0 - uu) * ramp_u0 + (h - uv) * ramp_v,
            v_ramp: -vu * ramp_u0 + (1.0 - vv) * ramp_v,
        }
    }

    pub(crate) fn apply(&self, u: f64, v: f64, f0: f64, f1: f64) -> (f64, f64) {
        let df = f1 - f0;
        (
            self.uu * u + self.uv * v + (self.u_load * f0 + self.u_ramp * df),
            self.vu * u + self.vv * v + (self.v_load * f0 + self.v_ramp * df),
        )
    }
}

/// A regular step under a constant load, or `stride` of them composed:
/// `u1 = uu u + uv v + bu`, likewise v1.
#[derive(Debug, Clone, Copy)]
struct Affine {
    uu: f64,
    uv: f64,
    bu: f64,
    vu: f64,
    vv: f64,
    bv: f64,
}

impl Affine {
    /// The step of `map` under the constant load `f`.
    fn under_load(map: &StepMap, f: f64) -> Affine {
        Affine {
            uu: map.uu,
            uv: map.uv,
            bu: map.u_load * f,
            vu: map.vu,
            vv: map.vv,
            bv: map.v_load * f,
        }
    }

    #[inline(always)]
    fn apply<A: MulAdd>(&self, u: f64, v: f64) -> (f64, f64) {
        (
            A::mul_add(self.uu, u, A::mul_add(self.uv, v, self.bu)),
            A::mul_add(self.vu, u, A::mul_add(self.vv, v, self.bv)),
        )
    }

    /// `self` then `next`.
    fn then(&self, next: &Affine) -> Affine {
        let (bu, bv) = next.apply::<Plain>(self.bu, self.bv);
        Affine {
            uu: next.uu * self.uu + next.uv * self.vu,
            uv: next.uu * self.uv + next.uv * self.vv,
            bu,
            vu: next.vu * self.uu + next.vv * self.vu,
            vv: next.vu * self.uv + next.vv * self.vv,
            bv,
        }
    }

    /// `times` of `self` in a row (times >= 1), composed one at a time. Repeated squaring
    /// would take log2(times) products, but it doubles the map's rounding error at each
    /// squaring: undamped, the energy within a stiffness segment of the paper's case then
    /// wanders by 2.2e-11 of its scale against 4.5e-12 for the steps or this composition.
    fn repeated(&self, times: u64) -> Affine {
        (1..times).fold(*self, |map, _| map.then(self))
    }
}

/// What the hot loop needs of one stiffness level under a constant load F: the step, the
/// `stride` steps from one output sample to the next as one map once a run needs it (the
/// samples between two breakpoints then cost one map each, whatever the substeps), and the
/// acceleration `a = au u + av v + af` of the equation of motion.
#[derive(Debug, Clone, Copy)]
struct Level {
    k: f64,
    map: StepMap,
    step: Affine,
    jump: Option<Affine>,
    au: f64,
    av: f64,
    af: f64,
    /// With contact loss: the damped oscillation of the level's steps about F / k (None
    /// inside: not an oscillation), built when a contact run first needs it.
    oscillation: Option<Option<Oscillation>>,
}

impl Level {
    fn new(method: Method, system: &Sdof, k: f64, h: f64, constant_force: f64) -> Self {
        let m = system.mass;
        let c = system.damping.at(k);
        let map = StepMap::new(method, m, c, k, h);
        let f = constant_force;
        Level {
            k,
            map,
            step: Affine::under_load(&map, f),
            jump: None,
            au: -k / m,
            av: -c / m,
            af: f / m,
            oscillation: None,
        }
    }

    /// The oscillation of this level's steps (the exact flow for the exact method).
    fn build_oscillation(&self, method: Method, system: &Sdof, h: f64) -> Option<Oscillation> {
        match method {
            Method::Exact => Oscillation::exact(system.mass, system.damping.at(self.k), self.k, h),
            Method::Newmark(_) => Oscillation::of_map(self.step.uu, self.step.uv, self.step.vu, self.step.vv),
        }
    }

    /// `stride` steps as one map. Built when a run first needs it, at the cost of stepping
    /// `stride` times, so that a level that never spans a whole stride costs nothing more.
    fn stride_map(&self, method: Method, system: &Sdof, h: f64, constant_force: f64, stride: u64) -> Affine {
        match method {
            _ if stride == 1 => self.step,
            Method::Newmark(_) => self.step.repeated(stride),
            // Exact over any interval, accurate to rounding however long.
            Method::Exact => {
                let exact = StepMap::exact(system.mass, system.damping.at(self.k), self.k, h * stride as f64);
                Affine::under_load(&exact, constant_force)
            }
        }
    }

    /// Record sample `i`; `af` is F / m at its time (`self.af` under a constant load).
    #[inline(always)]
    fn write<A: MulAdd>(&self, out: &mut SdofOutput, i: usize, u: f64, v: f64, af: f64) {
        if let Some(x) = out.u.get_mut(i) {
            *x = u;
        }
        if let Some(x) = out.v.get_mut(i) {
            *x = v;
        }
        if let Some(x) = out.a.get_mut(i) {
            *x = A::mul_add(self.au, u, A::mul_add(self.av, v, af));
        }
        if let Some(x) = out.k.get_mut(i) {
            *x = self.k;
        }
    }
}

/// `records` blocks of `stride` regular steps under a constant load, each block's end
/// state written as sample `first + block`; then `tail` more steps. Returns the end (u, v).
/// Any run of `stride` steps here goes from one sample step to the next and is taken as one
/// map, `jump`: a run cut into chunks at a sample does the same, so the bits do not change.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn constant_load_steps<A: MulAdd>(
    level: &Level,
    jump: &Affine,
    mut state: (f64, f64),
    head: u64,
    stride: u64,
    records: usize,
    first: usize,
    tail: u64,
    out: &mut SdofOutput,
) -> (f64, f64) {
    let advance = |(mut u, mut v): (f64, f64), steps: u64| {
        if steps == stride {
            return jump.apply::<A>(u, v);
        }
        for _ in 0..steps {
            (u, v) = level.step.apply::<A>(u, v);
        }
        (u, v)
    };
    state = advance(state, head);
    if records > 0 {
        level.write::<A>(out, first, state.0, state.1, level.af);
    }
    for i in 1..records {
        state = jump.apply::<A>(state.0, state.1);
        level.write::<A>(out, first + i, state.0, state.1, level.af);
    }
    advance(state, tail)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "fma")]
#[allow(clippy::too_many_arguments)]
unsafe fn constant_load_steps_fma(
    level: &Level,
    jump: &Affine,
    state: (f64, f64),
    head: u64,
    stride: u64,
    records: usize,
    first: usize,
    tail: u64,
    out: &mut SdofOutput,
) -> (f64, f64) {
    constant_load_steps::<Fused>(level, jump, state, head, stride, records, first, tail, out)
}

/// The levels a run has met, by stiffness, kept from one call to the next by
/// `run::Integrator`: for the system, method, grid and constant load they were built with only
/// (hence crate-private).
#[derive(Default)]
pub(crate) struct SdofLevels(HashMap<u64, Level>);

/// A contact-loss run inside a call: the backlash, the contact state now, and where the
/// samples' states go (empty: not wanted).
struct ContactRun<'o> {
    backlash: Backlash,
    state: i8,
    out: &'o mut [i8],
}

struct SdofStepper<'s, 'o> {
    system: &'s Sdof<'s>,
    method: Method,
    h: f64,
    fused: bool,
    u: f64,
    v: f64,
    level: Level,
    levels: HashMap<u64, Level>,
    out: SdofOutput<'o>,
    /// None: the paper's linear contact (the mesh may pull).
    contact: Option<ContactRun<'o>>,
}

impl SdofStepper<'_, '_> {
    /// The load of a constant-load system (a sampled one never takes the constant path).
    fn constant_force(&self) -> f64 {
        match self.system.force {
            Force::Constant(f) => f[0],
            Force::Sampled { .. } => 0.0,
        }
    }

    fn c(&self) -> f64 {
        self.system.damping.at(self.level.k)
    }

    fn contact_state(&self) -> i8 {
        self.contact.as_ref().map_or(DRIVE, |c| c.state)
    }

    fn gap(&self) -> f64 {
        self.contact.as_ref().map_or(f64::INFINITY, |c| c.backlash.gap())
    }

    /// Whether the regular steps from the state, in drive contact under a constant load, stay
    /// in contact at every sample of the level however long (contact.rs): then they need no
    /// checks and are the linear kernel's steps.
    fn certified(&self) -> bool {
        let Force::Constant(f) = self.system.force else {
            return false;
        };
        let Some(Some(oscillation)) = self.level.oscillation else {
            return false;
        };
        let q_static = f[0] / self.level.k;
        let x = self.u - q_static;
        self.contact_state() == DRIVE
            && q_static > 0.0
            && (self.energy_keeps_contact(q_static, x, self.v)
                || q_static + oscillation.lowest(x, self.v) > 1e-6 * q_static)
    }

    /// The cheap test before the closed form: where the energy `k x^2 + m v^2` about the fixed
    /// point cannot grow (the exact flow, and the trapezoidal rule, Newmark's (1/2, 1/4), whose
    /// step changes it by `-2 h c v_mid^2`), `|x| <= sqrt(x0^2 + m v0^2 / k)` for ever, so an
    /// amplitude below `F / k` keeps the teeth in contact.
    fn energy_keeps_contact(&self, q_static: f64, x: f64, v: f64) -> bool {
        let decays = matches!(self.method, Method::Exact) || self.method == Method::Newmark(Scheme::default());
        let bound = q_static * (1.0 - 1e-6);
        decays && x * x + self.system.mass / self.level.k * v * v < bound * bound
    }

    /// One step of `len` s from `(u, v)` in contact state `state` under a load going from f0 to
    /// f1 (N): in drive contact the linear kernel's step (so that a run that never parts gives
    /// its bits), on the back flanks the same under F - k B, apart free flight.
    fn mode_step(&self, state: i8, len: f64, (u, v): (f64, f64), f0: f64, f1: f64) -> (f64, f64) {
        if !(len > 0.0) {
            return (u, v);
        }
        let (m, k, c) = (self.system.mass, self.level.k, self.c());
        match state {
            DRIVE => step(self.method, m, c, k, len, u, v, f0, f1),
            APART => contact::free_flight(m, len, u, v, f0, f1),
            _ => {
                let kb = k * self.gap();
                step(self.method, m, c, k, len, u, v, f0 - kb, f1 - kb)
            }
        }
    }

    /// The first event of a step of `len` s from `start` to `end` in contact state `state`:
    /// a time by which q has crossed (the step's end, or for closed forms the first extremum
    /// inside the step), the boundary crossed and the state beyond it. `load` is the constant
    /// load, if it is one (the closed-form checks of a dip inside the step need it).
    fn event_in_step(
        &self,
        state: i8,
        len: f64,
        start: (f64, f64),
        end: (f64, f64),
        load: Option<f64>,
    ) -> Option<(f64, f64, i8)> {
        let gap = self.gap();
        let exact = self.method == Method::Exact;
        let oscillation = self.level.oscillation.flatten().filter(|_| exact);
        let k = self.level.k;
        match state {
            DRIVE => {
                if end.0 < 0.0 {
                    return Some((len, 0.0, APART));
                }
                let (f, oscillation) = (load?, oscillation?);
                let q_static = f / k;
                if q_static > 0.0 && self.energy_keeps_contact(q_static, start.0 - q_static, start.1) {
                    return None;
                }
                let (s, x) = oscillation.first_minimum(start.0 - q_static, start.1);
                (s * self.h < len && q_static + x < 0.0).then_some((s * self.h, 0.0, APART))
            }
            APART => {
                if end.0 > 0.0 {
                    return Some((len, 0.0, DRIVE));
                }
                if end.0 < -gap {
                    return Some((len, -gap, BACK));
                }
                // The flight's vertex inside the step: through -B and back (a positive load),
                // or through 0 and back (a negative one).
                let f = load?;
                let m = self.system.mass;
                let s = -start.1 * m / f;
                let q = start.0 + start.1 * s + 0.5 * f / m * s * s;
                match () {
                    _ if !(s > 0.0 && s < len) => None,
                    _ if q < -gap => Some((s, -gap, BACK)),
                    _ if q > 0.0 => Some((s, 0.0, DRIVE)),
                    _ => None,
                }
            }
            _ => {
                if end.0 > -gap {
                    return Some((len, -gap, APART));
                }
                let (f, oscillation) = (load?, oscillation?);
                let q_static = f / k - gap;
                let (s, x) = oscillation.first_maximum(start.0 - q_static, start.1);
                (s * self.h < len && q_static + x > -gap).then_some((s * self.h, -gap, APART))
            }
        }
    }

    /// A step of `len` s from `start`, whose end in the current contact state is `end`, cut at
    /// its events (contact.rs); the contact state is left at the step's end. Returns the end.
    fn resolve_events(&mut self, len: f64, start: (f64, f64), mut end: (f64, f64), f0: f64, f1: f64) -> (f64, f64) {
        let constant = match self.system.force {
            Force::Constant(f) => Some(f[0]),
            Force::Sampled { .. } => None,
        };
        let force_at = |s: f64| if s >= len { f1 } else { f0 + (f1 - f0) * (s / len) };
        let (mut state, mut done, mut from) = (self.contact_state(), 0.0, start);
        for _ in 0..contact::MAX_EVENTS_PER_STEP {
            let rest = len - done;
            // Under a sampled load the closed-form extrema are those of the load at the start
            // of the (sub)step: a guess of the bracket, checked below on the true response.
            let load = constant.or(Some(force_at(done)));
            let Some((by, boundary, next)) = self.event_in_step(state, rest, from, end, load) else {
                break;
            };
            let sign = contact::holding_side(state, next);
            let fa = force_at(done);
            let q = |s: f64| match self.method {
                Method::Newmark(_) => contact::hermite(rest, from, end, s),
                Method::Exact => self.mode_step(state, s, from, fa, force_at(done + s)).0,
            };
            if !(sign * (q(by) - boundary) < 0.0) {
                break; // a graze within rounding of the boundary, or a guess that missed
            }
            let s = contact::bisect(|s| sign * (q(s) - boundary), by).min(rest);
            let (_, v) = self.mode_step(state, s, from, fa, force_at(done + s));
            from = (boundary, v);
            (state, done) = (next, done + s);
            end = self.mode_step(state, len - done, from, force_at(done), f1);
        }
        if let Some(contact) = &mut self.contact {
            contact.state = state;
        }
        end
    }

    /// The regular steps from `from` to `to` of a window that is not certified: each step
    /// checked for events. A stretch from one sample to the next is tried step by step and,
    /// when nothing parts, taken as the one composed map the linear kernel takes, so that the
    /// bits do not depend on which windows were certified (nor on chunks).
    fn checked_regular_steps<A: MulAdd>(&mut self, grid: &Grid, from: u64, to: u64, recorder: &mut Recorder) {
        let stride = recorder.substeps;
        let mut at = from;
        while at < to {
            let run_end = recorder.next_before(to).filter(|&next| next > at).unwrap_or(to);
            self.checked_run::<A>(grid, at, run_end - at, stride);
            at = run_end;
            if at < to {
                self.record(recorder.index, grid.time(at));
                recorder.advance(1);
            }
        }
    }

    fn checked_run<A: MulAdd>(&mut self, grid: &Grid, from: u64, n: u64, stride: u64) {
        let (h, force) = (self.h, self.system.force);
        let load = match force {
            Force::Constant(f) => Some(f[0]),
            Force::Sampled { .. } => None,
        };
        let mut done = 0;
        if let (Some(f), true, DRIVE) = (load, n == stride, self.contact_state()) {
            if self.level.jump.is_none() {
                self.level.jump = Some(self.level.stride_map(self.method, self.system, h, f, stride));
                self.levels.insert(self.level.k.to_bits(), self.level);
            }
            let mut trial = (self.u, self.v);
            while done < n {
                let next = self.level.step.apply::<A>(trial.0, trial.1);
                if self.event_in_step(DRIVE, h, trial, next, load).is_some() {
                    break;
                }
                (trial, done) = (next, done + 1);
            }
            if done == n {
                let jump = self.level.jump.unwrap_or(self.level.step);
                (self.u, self.v) = jump.apply::<A>(self.u, self.v);
                return;
            }
            (self.u, self.v) = trial;
        }
        for i in done..n {
            let (f0, f1) = (force.scalar(grid.time(from + i)), force.scalar(grid.time(from + i + 1)));
            let start = (self.u, self.v);
            let end = match (self.contact_state(), load) {
                (DRIVE, Some(_)) => self.level.step.apply::<A>(start.0, start.1),
                (DRIVE, None) => self.level.map.apply(start.0, start.1, f0, f1),
                (state, _) => self.mode_step(state, h, start, f0, f1),
            };
            (self.u, self.v) = self.resolve_events(h, start, end, f0, f1);
        }
    }
}

impl Stepper for SdofStepper<'_, '_> {
    fn set_stiffness(&mut self, k: f64, _t: f64) -> Result<()> {
        check_non_negative("stiffness", k)?;
        if self.method == Method::Exact && !(k > 0.0) {
            return Err(GearError::invalid(
                "stiffness",
                format!("values > 0 for the exact method, got {k}"),
            ));
        }
        let (method, h, f) = (self.method, self.h, self.constant_force());
        let system = self.system;
        self.level = *self
            .levels
            .entry(k.to_bits())
            .or_insert_with(|| Level::new(method, system, k, h, f));
        if self.contact.is_some() && self.level.oscillation.is_none() {
            self.level.oscillation = Some(self.level.build_oscillation(method, system, h));
            self.levels.insert(k.to_bits(), self.level);
        }
        Ok(())
    }

    fn regular_steps(&mut self, grid: &Grid, from: u64, to: u64, recorder: &mut Recorder) {
        if self.contact.is_some() && !self.certified() {
            if self.fused {
                self.checked_regular_steps::<Fused>(grid, from, to, recorder);
            } else {
                self.checked_regular_steps::<Plain>(grid, from, to, recorder);
            }
            return;
        }
        let force = self.system.force;
        if force.is_constant() {
            let records = recorder.count_before(to);
            let (head, tail) = match recorder.next_before(to) {
                None => (to - from, 0),
                Some(next) => {
                    let last = next + (records as u64 - 1) * recorder.substeps;
                    (next - from, to - last)
                }
            };
            let stride = recorder.substeps;
            if self.level.jump.is_none() && recorder.spans_a_stride(from, to) {
                let f = self.constant_force();
                self.level.jump = Some(self.level.stride_map(self.method, self.system, self.h, f, stride));
                self.levels.insert(self.level.k.to_bits(), self.level);
            }
            let state = (self.u, self.v);
            let (level, first) = (&self.level, recorder.index);
            // Unused unless the steps span a stride, and then the jump is built.
            let jump = &level.jump.unwrap_or(level.step);
            (self.u, self.v) = if self.fused {
                #[cfg(target_arch = "x86_64")]
                // SAFETY: `fused` is set only where the CPU reports FMA.
                unsafe {
                    constant_load_steps_fma(level, jump, state, head, stride, records, first, tail, &mut self.out)
                }
                #[cfg(not(target_arch = "x86_64"))]
                unreachable!()
            } else {
                constant_load_steps::<Plain>(level, jump, state, head, stride, records, first, tail, &mut self.out)
            };
            if let Some(contact) = &mut self.contact {
                if let Some(states) = contact.out.get_mut(first..first + records) {
                    states.fill(DRIVE);
                }
            }
            recorder.advance(records);
            return;
        }
        let map = self.level.map;
        let mut f0 = force.scalar(grid.time(from));
        for s in from + 1..=to {
            let f1 = force.scalar(grid.time(s));
            (self.u, self.v) = map.apply(self.u, self.v, f0, f1);
            f0 = f1;
            if s < to && recorder.next_before(to) == Some(s) {
                self.record(recorder.index, grid.time(s));
                recorder.advance(1);
            }
        }
    }

    fn step_between(&mut self, t0: f64, t1: f64) -> Result<()> {
        let force = &self.system.force;
        if self.contact.is_some() {
            let (f0, f1) = (force.scalar(t0), force.scalar(t1));
            let start = (self.u, self.v);
            let end = self.mode_step(self.contact_state(), t1 - t0, start, f0, f1);
            (self.u, self.v) = self.resolve_events(t1 - t0, start, end, f0, f1);
            return Ok(());
        }
        let (c, k) = (self.c(), self.level.k);
        (self.u, self.v) = step(
            self.method,
            self.system.mass,
            c,
            k,
            t1 - t0,
            self.u,
            self.v,
            force.scalar(t0),
            force.scalar(t1),
        );
        Ok(())
    }

    fn record(&mut self, index: usize, t: f64) {
        // The same arithmetic as the samples recorded in the fast loop, so that where a run is
        // cut into chunks does not change a bit (`mul_add` outside an `fma` function is the
        // correctly rounded library call, equal to the instruction).
        let af = match self.system.force {
            Force::Constant(_) => self.level.af,
            force => force.scalar(t) / self.system.mass,
        };
        let (u, v) = (self.u, self.v);
        if self.fused {
            self.level.write::<Fused>(&mut self.out, index, u, v, af);
        } else {
            self.level.write::<Plain>(&mut self.out, index, u, v, af);
        }
        if let Some(contact) = &mut self.contact {
            if let Some(x) = contact.out.get_mut(index) {
                *x = contact.state;
            }
            if contact.state != DRIVE {
                // The mesh force of the state: none apart, k (q + B) + c q' on the back flanks.
                let (m, k) = (self.system.mass, self.level.k);
                let c = self.system.damping.at(k);
                let mesh = if contact.state == APART {
                    0.0
                } else {
                    k * (u + contact.backlash.gap()) + c * v
                };
                if let Some(x) = self.out.a.get_mut(index) {
                    *x = af - mesh / m;
                }
            }
        }
    }
}

/// Integrate `system` over `n_out` output samples from `state`, which is advanced to the end.
///
/// The samples recorded are those at the start state and every `grid.substeps()` internal
/// steps after it; the end state is the first sample of the next call, so a run cut into
/// chunks gives the same numbers, bit for bit, as one run. `method` is a Newmark [`Scheme`]
/// or [`Method::Exact`].
pub fn integrate<T: Timeline>(
    system: &Sdof,
    method: impl Into<Method>,
    timeline: &T,
    grid: &Grid,
    state: &mut SdofState,
    n_out: usize,
    out: SdofOutput,
) -> Result<()> {
    integrate_with(
        system,
        method.into(),
        timeline,
        grid,
        state,
        n_out,
        out,
        &mut SdofLevels::default(),
    )
}

/// [`integrate`] with the levels of earlier calls of the same run, which it extends.
#[allow(clippy::too_many_arguments)]
pub(crate) fn integrate_with<T: Timeline>(
    system: &Sdof,
    method: Method,
    timeline: &T,
    grid: &Grid,
    state: &mut SdofState,
    n_out: usize,
    out: SdofOutput,
    levels: &mut SdofLevels,
) -> Result<()> {
    integrate_inner(system, method, timeline, grid, state, n_out, out, levels, None).map(|_| ())
}

/// [`integrate`] with teeth that part (contact.rs): `contact` is the contact state at the
/// start (see [`Backlash::state_of`]), advanced to the end; `states` (empty, or one per
/// sample) receives the state of every sample. The acceleration recorded is that of the mesh
/// force in force.
#[allow(clippy::too_many_arguments)]
pub fn integrate_contact<T: Timeline>(
    system: &Sdof,
    method: impl Into<Method>,
    timeline: &T,
    grid: &Grid,
    state: &mut SdofState,
    contact: &mut i8,
    backlash: Backlash,
    n_out: usize,
    out: SdofOutput,
    states: &mut [i8],
) -> Result<()> {
    let mut levels = SdofLevels::default();
    integrate_contact_with(
        system,
        method.into(),
        timeline,
        grid,
        state,
        contact,
        backlash,
        n_out,
        out,
        states,
        &mut levels,
    )
}

/// [`integrate_contact`] with the levels of earlier calls of the same run.
#[allow(clippy::too_many_arguments)]
pub(crate) fn integrate_contact_with<T: Timeline>(
    system: &Sdof,
    method: Method,
    timeline: &T,
    grid: &Grid,
    state: &mut SdofState,
    contact: &mut i8,
    backlash: Backlash,
    n_out: usize,
    out: SdofOutput,
    states: &mut [i8],
    levels: &mut SdofLevels,
) -> Result<()> {
    super::contact::check_run(*contact, states, n_out)?;
    let run = ContactRun {
        backlash,
        state: *contact,
        out: states,
    };
    *contact = integrate_inner(system, method, timeline, grid, state, n_out, out, levels, Some(run))?;
    Ok(())
}

/// The run of [`integrate_with`], with contact loss when `contact` is given; returns the
/// contact state at the end (drive contact without it).
#[allow(clippy::too_many_arguments)]
fn integrate_inner<T: Timeline>(
    system: &Sdof,
    method: Method,
    timeline: &T,
    grid: &Grid,
    state: &mut SdofState,
    n_out: usize,
    out: SdofOutput,
    levels: &mut SdofLevels,
    contact: Option<ContactRun>,
) -> Result<i8> {
    check_positive("m", system.mass)?;
    out.check(n_out)?;
    let t_end = grid.time(state.position.step + n_out as u64 * grid.substeps());
    system.force.validate(1, grid.time(state.position.step), t_end)?;
    let h = grid.step_length();
    let mut stepper = SdofStepper {
        system,
        method,
        h,
        fused: cpu_has_fma(),
        u: state.u,
        v: state.v,
        // A placeholder until `set_stiffness` below puts the first segment's level in force.
        level: Level::new(Scheme::default().into(), system, 0.0, h, 0.0),
        levels: std::mem::take(&mut levels.0),
        out,
        contact,
    };
    let t0 = grid.time(state.position.step);
    let mut position = state.position;
    let run = stepper
        .set_stiffness(timeline.segment_stiffness(state.position.segment), t0)
        .and_then(|()| drive(&mut stepper, timeline, grid, &mut position, n_out));
    levels.0 = std::mem::take(&mut stepper.levels);
    run?;
    *state = SdofState {
        position,
        u: stepper.u,
        v: stepper.v,
    };
    Ok(stepper.contact_state())
}

/// A stiffness that varies within each step (the Fourier series of the mesh): k and c are
/// evaluated at every step's end, and the acceleration is carried as state (taken from the
/// equation of motion at the start of each call: chunks equal one run to rounding; see
/// [`integrate_smooth_from`] for bit identity).
pub fn integrate_smooth(
    system: &Sdof,
    scheme: Scheme,
    stiffness: &dyn Fn(f64) -> f64,
    grid: &Grid,
    state: &mut SdofState,
    n_out: usize,
    out: SdofOutput,
) -> Result<()> {
    integrate_smooth_from(system, scheme, stiffness, grid, state, None, n_out, out).map(|_| ())
}

/// [`integrate_smooth`] from the acceleration `a` that a previous call returned (None: that of
/// the equation of motion); returns the end acceleration, with which the next call continues
/// the run bit for bit.
#[allow(clippy::too_many_arguments)]
pub fn integrate_smooth_from(
    system: &Sdof,
    scheme: Scheme,
    stiffness: &dyn Fn(f64) -> f64,
    grid: &Grid,
    state: &mut SdofState,
    a: Option<f64>,
    n_out: usize,
    out: SdofOutput,
) -> Result<f64> {
    check_positive("m", system.mass)?;
    state.position.check_on_output(grid)?;
    out.check(n_out)?;
    let start = state.position.step;
    let n_steps = n_out as u64 * grid.substeps();
    system.force.validate(1, grid.time(start), grid.time(start + n_steps))?;
    let Scheme { gamma, beta } = scheme;
    let (m, h) = (system.mass, grid.step_length());
    let (mut u, mut v) = (state.u, state.v);
    let mut t = grid.time(start);
    let mut k = stiffness(t);
    let mut c = system.damping.at(k);
    let mut a = a.unwrap_or_else(|| (system.force.scalar(t) - c * v - k * u) / m);
    if !a.is_finite() {
        return Err(GearError::invalid("a", format!("a finite acceleration, got {a}")));
    }
    for s in 0..=n_steps {
        if s % grid.substeps() == 0 && s < n_steps {
            let i = (s / grid.substeps()) as usize;
            for (slice, value) in [(&mut *out.u, u), (&mut *out.v, v), (&mut *out.a, a), (&mut *out.k, k)] {
                if !slice.is_empty() {
                    slice[i] = value;
                }
            }
        }
        if s == n_steps {
            break;
        }
        t = grid.time(start + s + 1);
        k = stiffness(t);
        if !(k.is_finite() && k >= 0.0) {
            return Err(GearError::invalid(
                "stiffness",
                format!("finite values >= 0, got {k} at t = {t} s"),
            ));
        }
        c = system.damping.at(k);
        let u_pred = u + h * v + h * h * (0.5 - beta) * a;
        let v_pred = v + h * (1.0 - gamma) * a;
        a = (system.force.scalar(t) - c * v_pred - k * u_pred) / (m + gamma * h * c + beta * h * h * k);
        u = u_pred + beta * h * h * a;
        v = v_pred + gamma * h * a;
    }
    state.position.step = start + n_steps;
    state.u = u;
    state.v = v;
    Ok(a)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh_stiffness::RectangularMesh;

    const TE: f64 = 60.0 / (22.0 * 550.0);
    const M: f64 = 0.10745;
    const F: f64 = 967.0;

    fn run(grid: Grid, n_out: usize) -> Vec<f64> {
        let mesh = RectangularMesh::healthy(6e7, 3e7, 1.66, TE).unwrap();
        let system = Sdof {
            mass: M,
            damping: Damping::new(0.0, 2.0 * 0.05 * (M / 4.98e7f64).sqrt()).unwrap(),
            force: Force::Constant(&[F]),
        };
        let mut state = SdofState::new(&mesh, &grid, 0, F / 6e7, 0.0).unwrap();
        let mut q = vec![0.0; n_out];
        let out = SdofOutput {
            u: &mut q,
            ..Default::default()
        };
        integrate(&system, Scheme::default(), &mesh, &grid, &mut state, n_out, out).unwrap();
        q
    }

    /// docs/theory.md section 4: on a grid of T_e / N the breakpoints n T_e fall within rounding of
    /// grid points, which makes steps a few ulps long; the displacement form then glitches by
    /// 1.5 static deflections. Here they merge with the grid point and nothing glitches.
    #[test]
    fn breakpoints_within_rounding_of_grid_points_cause_no_glitch() {
        let n_per_period = 2000.0;
        let fs = n_per_period / TE;
        let n_out = 40_000; // 20 mesh periods
        let coarse = run(Grid::new(fs, 1).unwrap(), n_out);
        let fine = run(Grid::new(fs, 16).unwrap(), n_out);
        let static_deflection = F / 4.98e7;
        let error = coarse.iter().zip(&fine).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / static_deflection;
        assert!(error < 1e-2, "error {error} of the static deflection");
        let peak = coarse.iter().fold(0.0f64, |p, q| p.max(q.abs())) / static_deflection;
        assert!(peak < 2.6, "peak {peak} static deflections");
    }

    /// A sample-to-sample stride taken as one composed map gives the samples that stepping
    /// gives (the same grid with every step recorded), to rounding: off-grid breakpoints, a
    /// cracked tooth's levels, both methods, 189 substeps as simulate's default.
    #[test]
    fn strides_as_one_map_equal_the_steps_they_compose() {
        let mut pinion = vec![1.0; 22];
        pinion[3] = 0.6;
        let mesh = RectangularMesh::new(6e7, 3e7, 1.66, TE, pinion, vec![1.0; 44]).unwrap();
        let system = Sdof {
            mass: M,
            damping: Damping::new(0.0, 2.0 * 0.05 * (M / 4.98e7f64).sqrt()).unwrap(),
            force: Force::Constant(&[F]),
        };
        let (fs, substeps, n_out) = (20_000.0, 189u64, 3000);
        for method in [Method::from(Scheme::default()), Method::Exact] {
            let run = |grid: Grid, n: usize| {
                let mut state = SdofState::new(&mesh, &grid, 0, F / 6e7, 0.0).unwrap();
                let (mut u, mut v, mut a) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
                let out = SdofOutput {
                    u: &mut u,
                    v: &mut v,
                    a: &mut a,
                    k: &mut [],
                };
                integrate(&system, method, &mesh, &grid, &mut state, n, out).unwrap();
                [u, v, a]
            };
            let strided = run(Grid::new(fs, substeps).unwrap(), n_out);
            let stepped = run(Grid::new(fs * substeps as f64, 1).unwrap(), n_out * substeps as usize);
            for (name, x, y) in [("u", 0, 0), ("v", 1, 1), ("a", 2, 2)].map(|(n, i, j)| (n, &strided[i], &stepped[j])) {
                let scale = y.iter().fold(0.0f64, |p, q| p.max(q.abs()));
                let error = x
                    .iter()
                    .zip(y.iter().step_by(substeps as usize))
                    .map(|(p, q)| (p - q).abs())
                    .fold(0.0, f64::max);
                assert!(error < 1e-12 * scale, "{method:?} {name}: {error:e} of {scale:e}");
            }
        }
    }

    #[test]
    fn the_step_map_equals_the_step_it_was_built_from() {
        let scheme = Scheme::default();
        let (c, k, h) = (3.0, 5e7, 1e-6);
        let map = StepMap::new(scheme.into(), M, c, k, h);
        let (u, v, f0, f1) = (1.5e-5, -0.02, 900.0, 1000.0);
        let (u1, v1) = newmark_step(scheme, M, c, k, h, u, v, f0, f1);
        let (mu, mv) = map.apply(u, v, f0, f1);
        assert!((mu - u1).abs() < 1e-14 * u1.abs() + 1e-20, "{mu} vs {u1}");
        assert!((mv - v1).abs() < 1e-12 * v1.abs() + 1e-16, "{mv} vs {v1}");
    }

    /// Free vibration from (u0, v0) by the textbook formulas of each damping regime.
    fn free_response(m: f64, c: f64, k: f64, t: f64, u0: f64, v0: f64) -> (f64, f64) {
        let (w, zeta) = ((k / m).sqrt(), c / (2.0 * (k * m).sqrt()));
        let s = zeta * w;
        if zeta < 1.0 {
            let wd = w * (1.0 - zeta * zeta).sqrt();
            let (a, b) = (u0, (v0 + s * u0) / wd);
            let e = (-s * t).exp();
            let u = e * (a * (wd * t).cos() + b * (wd * t).sin());
            let v = e * ((b * wd - s * a) * (wd * t).cos() - (a * wd + s * b) * (wd * t).sin());
            (u, v)
        } else if zeta > 1.0 {
            let r = w * (zeta * zeta - 1.0).sqrt();
            let (l1, l2) = (-s + r, -s - r);
            let b = (v0 - l1 * u0) / (l2 - l1);
            let a = u0 - b;
            (
                a * (l1 * t).exp() + b * (l2 * t).exp(),
                a * l1 * (l1 * t).exp() + b * l2 * (l2 * t).exp(),
            )
        } else {
            let e = (-w * t).exp();
            let b = v0 + w * u0;
            (e * (u0 + b * t), e * (b - w * (u0 + b * t)))
        }
    }

    #[test]
    fn exact_map_is_the_closed_form_in_every_damping_regime() {
        let (m, k) = (0.1f64, 5e7f64);
        let critical = 2.0 * (k * m).sqrt();
        for zeta in [0.0, 0.05, 0.5, 0.999, 1.0 - 1e-9, 1.0, 1.0 + 1e-9, 1.001, 2.0, 40.0] {
            let c = zeta * critical;
            for h in [1e-9, 1e-6, 5e-5, 1e-3] {
                let map = StepMap::exact(m, c, k, h);
                let (u0, v0) = (2e-5, -0.03);
                let (u, v) = map.apply(u0, v0, 0.0, 0.0);
                let (ue, ve) = free_response(m, c, k, h, u0, v0);
                let (scale_u, scale_v) = (
                    u0.abs() + v0.abs() / (k / m).sqrt(),
                    v0.abs() + u0.abs() * (k / m).sqrt(),
                );
                assert!((u - ue).abs() < 1e-9 * scale_u, "zeta {zeta} h {h}: u {u} vs {ue}");
                assert!((v - ve).abs() < 1e-9 * scale_v, "zeta {zeta} h {h}: v {v} vs {ve}");
            }
        }
    }

    #[test]
    fn exact_steps_compose_with_constant_and_ramped_loads() {
        let (m, c, k) = (0.10745, 139.0, 3e7);
        let (h, parts) = (1e-4, 64);
        let (f0, f1) = (900.0, 1100.0);
        let whole = StepMap::exact(m, c, k, h).apply(1e-5, 0.01, f0, f1);
        let small = StepMap::exact(m, c, k, h / parts as f64);
        let (mut u, mut v) = (1e-5, 0.01);
        for i in 0..parts {
            let (a, b) = (i as f64 / parts as f64, (i + 1) as f64 / parts as f64);
            (u, v) = small.apply(u, v, f0 + a * (f1 - f0), f0 + b * (f1 - f0));
        }
        assert!((u - whole.0).abs() < 1e-12 * whole.0.abs(), "{u} vs {}", whole.0);
        assert!((v - whole.1).abs() < 1e-10 * whole.1.abs(), "{v} vs {}", whole.1);
        // A constant load settles on F / k.
        let (u, _) = StepMap::exact(m, c, k, 10.0).apply(0.0, 0.0, 967.0, 967.0);
        assert!((u - 967.0 / k).abs() < 1e-15 * u);
    }

    #[test]
    fn newmark_converges_to_the_exact_method_at_second_order() {
        let exact = {
            let mesh = RectangularMesh::healthy(6e7, 3e7, 1.66, TE).unwrap();
            let system = Sdof {
                mass: M,
                damping: Damping::new(0.0, 2.0 * 0.05 * (M / 4.98e7f64).sqrt()).unwrap(),
                force: Force::Constant(&[F]),
            };
            let grid = Grid::new(20_000.0, 1).unwrap();
            let mut state = SdofState::new(&mesh, &grid, 0, F / 6e7, 0.0).unwrap();
            let mut q = vec![0.0; 2000];
            integrate(
                &system,
                Method::Exact,
                &mesh,
                &grid,
                &mut state,
                2000,
                SdofOutput {
                    u: &mut q,
                    ..Default::default()
                },
            )
            .unwrap();
            q
        };
        let static_deflection = F / 4.98e7;
        let errors: Vec<f64> = [20u64, 40, 80]
            .iter()
            .map(|&substeps| {
                let q = run(Grid::new(20_000.0, substeps).unwrap(), 2000);
                q.iter().zip(&exact).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / static_deflection
            })
            .collect();
        for pair in errors.windows(2) {
            let order = (pair[0] / pair[1]).log2();
            assert!((1.9..2.1).contains(&order), "errors {errors:?}");
        }
    }
}
