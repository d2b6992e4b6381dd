//! Teeth that part: the elastic mode's mesh force with backlash B along the line of action.
//!
//! ```text
//! f(q, q', t) = k(t) q + c(t) q'          q > 0          drive flanks in contact  (state  1)
//!             = 0                          -B <= q <= 0   teeth apart              (state  0)
//!             = k(t) (q + B) + c(t) q'     q < -B         back flanks in contact   (state -1)
//! ```
//!
//! B may be infinite (contact loss, no back contact). Between events (q through 0 or -B) and
//! stiffness breakpoints the system is linear with constant coefficients: in contact the
//! level's map under the load F (drive) or F - k B (back); apart, free flight under F,
//! `q(s) = q0 + v0 s + F s^2 / 2m`, which both methods integrate exactly (Newmark with k = c = 0
//! is the exact parabola). An event is located inside the step and the step is cut there:
//! - exact method: the root of the closed-form response of the step (bisection on the exact
//!   map of the partial step), including a dip through the boundary and back inside one step
//!   (the first extremum of the damped oscillation, known in closed form, brackets it);
//! - Newmark: the root of the cubic Hermite interpolant of the step's end states, then the
//!   step is taken again to that time, the state put on the boundary, and the rest of the step
//!   taken in the new contact state.
//!
//! A window of regular steps in drive contact needs no checks when it is certified: the
//! iterates of the level's map (or the exact flow) about its fixed point `F / k` are a damped
//! oscillation `x(s) = rho^s (A cos theta s + B sin theta s)` (s in steps), whose minimum over
//! all s >= 0 is `min(x(0), x(s*))` at the first minimum s* (closed form). If `F / k` plus that
//! minimum stays above a margin, no sample of the level can part, however long the window.
//! The certified windows take the linear kernel's own steps, so a run whose teeth never part
//! gives the linear run bit for bit.

use crate::error::{GearError, Result};
use crate::tabulated_mesh::{SegmentCurves, TabulatedMesh};
use std::f64::consts::PI;

/// Contact states, as `result.contact` records them.
pub const DRIVE: i8 = 1;
pub const APART: i8 = 0;
pub const BACK: i8 = -1;

/// Events handled within one step at most: beyond, the step's end is accepted (a grazing
/// contact chattering at rounding level).
pub(crate) const MAX_EVENTS_PER_STEP: usize = 8;

/// The total backlash along the line of action, m: > 0, or infinite (no back contact).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Backlash(f64);

impl Backlash {
    pub fn new(gap: f64) -> Result<Self> {
        if gap > 0.0 {
            Ok(Backlash(gap))
        } else {
            Err(GearError::invalid(
                "backlash",
                format!("a positive gap in m along the line of action, or infinity, got {gap}"),
            ))
        }
    }

    pub fn gap(&self) -> f64 {
        self.0
    }

    /// The contact state in which a displacement `q` (m) lies.
    pub fn state_of(&self, q: f64) -> i8 {
        if q > 0.0 {
            DRIVE
        } else if q >= -self.0 {
            APART
        } else {
            BACK
        }
    }
}

/// Checks the contact arguments of a run with teeth that part: `contact`, the state at the
/// start, one of the three; `states`, empty or one per output sample.
pub(crate) fn check_run(contact: i8, states: &[i8], n_out: usize) -> Result<()> {
    if !states.is_empty() && states.len() != n_out {
        return Err(GearError::invalid("contact", format!("{n_out} samples or none")));
    }
    if ![DRIVE, APART, BACK].contains(&contact) {
        return Err(GearError::invalid("contact", format!("1, 0 or -1, got {contact}")));
    }
    Ok(())
}

/// The boundary a displacement `q` reached from `state` lies beyond, and the state there:
/// `None` while `q` is still in `state`.
pub(crate) fn crossed(state: i8, gap: f64, q: f64) -> Option<(f64, i8)> {
    match state {
        DRIVE => (q < 0.0).then_some((0.0, APART)),
        APART if q > 0.0 => Some((0.0, DRIVE)),
        APART => (q < -gap).then_some((-gap, BACK)),
        _ => (q > -gap).then_some((-gap, APART)),
    }
}

/// The sign of `q - boundary` where `state` holds, for a crossing into `next`: +1 for a fall
/// (drive to apart, apart to back contact), -1 for a rise, so that `sign (q - boundary) >= 0`
/// while the state holds.
pub(crate) fn holding_side(state: i8, next: i8) -> f64 {
    if next < state {
        1.0
    } else {
        -1.0
    }
}

/// The first flank event of a step of length `h` that left `state` at `from` and ended at
/// `end` ((q, q') each): `(s, boundary, next)`, the time into the step where the step's Hermite
/// interpolant reaches the state's boundary q, and the state beyond it; `None` while the step
/// stays in `state` or only grazes its boundary within rounding.
pub(crate) fn crossing(state: i8, gap: f64, h: f64, from: (f64, f64), end: (f64, f64)) -> Option<(f64, f64, i8)> {
    let (boundary, next) = crossed(state, gap, end.0)?;
    let sign = holding_side(state, next);
    let g = |s: f64| sign * (hermite(h, from, end, s) - boundary);
    if !(g(h) < 0.0 && g(0.0) >= 0.0) {
        return None;
    }
    Some((bisect(g, h).min(h), boundary, next))
}

/// Free flight over `h` s from (u, v) under a load going linearly from f0 to f1 (N) on mass m:
/// exact, and what Newmark gives for k = c = 0 when the load is constant.
pub(crate) fn free_flight(m: f64, h: f64, u: f64, v: f64, f0: f64, f1: f64) -> (f64, f64) {
    let (a0, a1) = (f0 / m, f1 / m);
    (u + h * v + h * h * (a0 / 3.0 + a1 / 6.0), v + h * 0.5 * (a0 + a1))
}

/// The cubic Hermite interpolant of a step of length `h` from (u0, v0) to (u1, v1), at `s`.
pub(crate) fn hermite(h: f64, (u0, v0): (f64, f64), (u1, v1): (f64, f64), s: f64) -> f64 {
    let t = s / h;
    let (t2, t3) = (t * t, t * t * t);
    (2.0 * t3 - 3.0 * t2 + 1.0) * u0 + (t3 - 2.0 * t2 + t) * h * v0 + (3.0 * t2 - 2.0 * t3) * u1 + (t3 - t2) * h * v1
}

/// A root of `g` in (0, hi] where `g(0) >= 0 > g(hi)`, by bisection to rounding.
pub(crate) fn bisect(g: impl Fn(f64) -> f64, hi: f64) -> f64 {
    let (mut a, mut b) = (0.0, hi);
    for _ in 0..80 {
        let mid = 0.5 * (a + b);
        if !(mid > a && mid < b) {
            break;
        }
        if g(mid) >= 0.0 {
            a = mid;
        } else {
            b = mid;
        }
    }
    0.5 * (a + b)
}

/// The damped oscillation of a constant-coefficient level about its fixed point, in steps s:
/// `x(s) = rho^s (A cos theta s + B sin theta s)`, A = x0, B = b_x x0 + b_v v0.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Oscillation {
    ln_rho: f64,
    theta: f64,
    /// `atan(ln rho / theta)`: the extrema lie where `theta s - phi = psi + n pi`.
    psi: f64,
    cos_psi: f64,
    b_x: f64,
    b_v: f64,
}

impl Oscillation {
    fn from_parts(ln_rho: f64, theta: f64, b_x: f64, b_v: f64) -> Option<Self> {
        let psi = (ln_rho / theta).atan();
        let all = [ln_rho, theta, b_x, b_v, psi];
        (theta > 0.0 && ln_rho <= 0.0 && all.iter().all(|x| x.is_finite())).then_some(Oscillation {
            ln_rho,
            theta,
            psi,
            cos_psi: psi.cos(),
            b_x,
            b_v,
        })
    }

    /// The iterates of the homogeneous map `[[uu, uv], [vu, vv]]`, if its eigenvalues are a
    /// complex pair inside the unit circle (a 2 x 2 map's iterates are then exactly this form).
    pub fn of_map(uu: f64, uv: f64, vu: f64, vv: f64) -> Option<Self> {
        let (trace, det) = (uu + vv, uu * vv - uv * vu);
        if !(det > 0.0 && trace * trace < 4.0 * det) {
            return None;
        }
        let rho = det.sqrt();
        let theta = (0.5 * trace / rho).clamp(-1.0, 1.0).acos();
        let sin = theta.sin();
        Self::from_parts(rho.ln(), theta, (uu / rho - theta.cos()) / sin, uv / (rho * sin))
    }

    /// The exact flow of `m x'' + c x' + k x = 0` in units of steps of h, if under-damped.
    pub fn exact(m: f64, c: f64, k: f64, h: f64) -> Option<Self> {
        let sigma = c / (2.0 * m);
        let d = k / m - sigma * sigma;
        if !(d > 0.0) {
            return None;
        }
        let wd = d.sqrt();
        // x(t) = e^(-sigma t) (x0 cos wd t + (v0 + sigma x0) / wd sin wd t), t = s h.
        Self::from_parts(-sigma * h, wd * h, sigma / wd, 1.0 / wd)
    }

    fn amplitude_phase(&self, x0: f64, v0: f64) -> (f64, f64) {
        let b = self.b_x * x0 + self.b_v * v0;
        (x0.hypot(b), b.atan2(x0))
    }

    /// The first minimum over s >= 0 (s in steps, its value), 0 or later.
    pub fn first_minimum(&self, x0: f64, v0: f64) -> (f64, f64) {
        let (r, phi) = self.amplitude_phase(x0, v0);
        let s = (phi + self.psi + PI).rem_euclid(2.0 * PI) / self.theta;
        (s, -r * self.cos_psi * (s * self.ln_rho).exp())
    }

    /// The first maximum over s >= 0 (s in steps, its value).
    pub fn first_maximum(&self, x0: f64, v0: f64) -> (f64, f64) {
        let (r, phi) = self.amplitude_phase(x0, v0);
        let s = (phi + self.psi).rem_euclid(2.0 * PI) / self.theta;
        (s, r * self.cos_psi * (s * self.ln_rho).exp())
    }

    /// The lowest value over all s >= 0: the envelope decays, so the first minimum is the
    /// deepest, unless the start is lower still.
    pub fn lowest(&self, x0: f64, v0: f64) -> f64 {
        x0.min(self.first_minimum(x0, v0).1)
    }
}

/// Bounds of a segment's stiffness over its phase range: `k_min <= k(t) <= k_max` and
/// `|k'(t)| <= k_rate` (N/m/s), from a dense scan widened by safety factors.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SegmentBounds {
    pub k_min: f64,
    pub k_max: f64,
    pub k_rate: f64,
}

/// Points of the scan over a segment's phase range (some 20 per interval of the curves).
pub(crate) const BOUND_SCAN: usize = 1024;
/// The fraction of the load that the bound of the elastic force's deviation must stay below
/// for a stride to be certified: room for Newmark's error about the exact flow it bounds.
pub(crate) const CERTIFY_MARGIN: f64 = 0.99;

/// The bounds of the stiffness of a segment with pair curves `curves` (a dense scan over its
/// phase range, widened: the scan may miss the extremes between its points).
pub(crate) fn segment_bounds(mesh: &TabulatedMesh, curves: SegmentCurves) -> SegmentBounds {
    let (lo, hi) = mesh.phase_range(curves);
    let dtau = (hi - lo) / BOUND_SCAN as f64;
    let k: Vec<f64> = (0..=BOUND_SCAN)
        .map(|i| mesh.stiffness_at_phase(curves, lo + i as f64 * dtau))
        .collect();
    let (k_min, k_max) = k
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
    let slope = k.windows(2).map(|w| (w[1] - w[0]).abs()).fold(0.0, f64::max) / dtau;
    SegmentBounds {
        k_min: 0.9 * k_min,
        k_max: 1.1 * k_max,
        k_rate: 1.5 * slope / mesh.mesh_period(),
    }
}

/// The largest `V = m v^2 + (k q - F)^2 / k` at the start of a span of `span` s under the
/// load `f` whose bound (`keeps_contact` in smooth.rs) stays below the margin: with
/// `W(t) <= (W0 + b/a) e^(a t) - b/a`, `k_max W^2 < (margin F)^2` at the span's end. 0 (none
/// certified) where the bounds give no room.
pub(crate) fn largest_certified(bounds: SegmentBounds, f: f64, span: f64) -> f64 {
    let SegmentBounds { k_min, k_max, k_rate } = bounds;
    if !(k_min > 0.0 && k_max.is_finite() && k_rate.is_finite()) {
        return 0.0;
    }
    let a = 0.5 * k_rate / k_min;
    let b = f * k_rate / (k_min * k_min.sqrt());
    let w_end = CERTIFY_MARGIN * f / k_max.sqrt();
    let w0 = if a * span > 0.0 {
        let growth = (a * span).exp();
        (w_end + b / a) / growth - b / a
    } else {
        w_end
    };
    if w0 > 0.0 {
        w0 * w0
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The closed-form extrema against a dense scan of x(s).
    #[test]
    fn first_extrema_are_those_of_a_dense_scan() {
        let (m, k, h) = (0.10745f64, 5e7f64, 1e-6f64);
        for zeta in [0.0, 0.05, 0.3] {
            let c = zeta * 2.0 * (k * m).sqrt();
            let osc = Oscillation::exact(m, c, k, h).unwrap();
            let sigma = c / (2.0 * m);
            let wd = (k / m - sigma * sigma).sqrt();
            for (x0, v0) in [(1e-5, 0.0), (-1e-5, 0.2), (3e-6, -0.5), (0.0, 0.1)] {
                let x = |s: f64| {
                    let t = s * h;
                    (-sigma * t).exp() * (x0 * (wd * t).cos() + (v0 + sigma * x0) / wd * (wd * t).sin())
                };
                let period = 2.0 * PI / (wd * h);
                let scan: Vec<(f64, f64)> = (0..=200_000)
                    .map(|i| i as f64 * 1.5 * period / 200_000.0)
                    .map(|s| (s, x(s)))
                    .collect();
                let low = scan
                    .iter()
                    .cloned()
                    .fold((0.0, f64::INFINITY), |p, q| if q.1 < p.1 { q } else { p });
                let (s_min, x_min) = osc.first_minimum(x0, v0);
                let scale = x0.abs() + v0.abs() / wd;
                // The first minimum is the lowest point over 1.5 periods unless the start is.
                assert!(
                    (osc.lowest(x0, v0) - low.1).abs() < 1e-8 * scale,
                    "zeta {zeta}: {x_min} vs {low:?}"
                );
                assert!((x(s_min) - x_min).abs() < 1e-12 * scale);
                let (s_max, x_max) = osc.first_maximum(x0, v0);
                assert!((x(s_max) - x_max).abs() < 1e-12 * scale);
                let high = scan
                    .iter()
                    .filter(|p| p.0 <= period)
                    .fold(f64::NEG_INFINITY, |p, q| p.max(q.1));
                assert!(x_max.max(x0) >= high - 1e-8 * scale);
            }
        }
    }

    /// A Newmark map's iterates are the damped oscillation of `of_map`.
    #[test]
    fn map_iterates_follow_the_oscillation() {
        let (m, c, k, h) = (0.10745, 100.0, 5e7, 2e-6);
        let (uu, uv, vu, vv) = {
            let col = |u, v| super::super::sdof::newmark_step(Default::default(), m, c, k, h, u, v, 0.0, 0.0);
            let (a, b) = col(1.0, 0.0);
            let (p, q) = col(0.0, 1.0);
            (a, p, b, q)
        };
        let osc = Oscillation::of_map(uu, uv, vu, vv).unwrap();
        let (mut x, mut v) = (1e-5, -0.3);
        let (x0, v0) = (x, v);
        let (r, phi) = osc.amplitude_phase(x0, v0);
        for n in 0..2000 {
            let s = n as f64;
            let predicted = r * (s * osc.ln_rho).exp() * (osc.theta * s - phi).cos();
            assert!((predicted - x).abs() < 1e-12 * 1e-5, "step {n}: {predicted} vs {x}");
            (x, v) = (uu * x + uv * v, vu * x + vv * v);
        }
    }

    #[test]
    fn backlash_must_be_a_positive_gap() {
        for bad in [0.0, -1e-5, f64::NAN, f64::NEG_INFINITY] {
            assert!(
                matches!(Backlash::new(bad), Err(GearError::InvalidArgument { ref name, .. }) if name == "backlash")
            );
        }
        let b = Backlash::new(1e-5).unwrap();
        assert_eq!(
            [b.state_of(1e-9), b.state_of(0.0), b.state_of(-1e-5), b.state_of(-2e-5)],
            [1, 0, 0, -1]
        );
        assert_eq!(Backlash::new(f64::INFINITY).unwrap().state_of(-1e300), APART);
    }

    #[test]
    fn a_run_needs_a_known_start_state_and_one_state_per_sample() {
        assert!(check_run(DRIVE, &[], 10).is_ok() && check_run(BACK, &[0; 10], 10).is_ok());
        for (state, states) in [(2, &[][..]), (APART, &[0; 9][..])] {
            assert!(
                matches!(check_run(state, states, 10), Err(GearError::InvalidArgument { ref name, .. }) if name == "contact")
            );
        }
    }

    #[test]
    fn a_crossing_is_found_where_the_step_reaches_its_boundary() {
        // Steps of 2 along straight lines q = q0 + v s (the Hermite interpolant is exact), gap 0.5.
        let line = |q0: f64, v: f64| ((q0, v), (q0 + 2.0 * v, v));
        for (state, (q0, v), at, boundary, beyond) in [
            (DRIVE, (1.0, -1.0), 1.0, 0.0, APART),
            (APART, (-0.25, 1.0), 0.25, 0.0, DRIVE),
            (APART, (0.0, -1.0), 0.5, -0.5, BACK),
            (BACK, (-1.0, 1.0), 0.5, -0.5, APART),
        ] {
            let (from, end) = line(q0, v);
            let (s, b, next) = crossing(state, 0.5, 2.0, from, end).unwrap();
            assert!(
                (s - at).abs() < 1e-15 && b == boundary && next == beyond,
                "{state}: {s} {b} {next}"
            );
        }
        // Each state's own range holds it: q = 0 is still apart, -gap too.
        assert_eq!(
            [
                crossed(DRIVE, 0.5, 1e-9),
                crossed(APART, 0.5, 0.0),
                crossed(APART, 0.5, -0.5),
                crossed(BACK, 0.5, -0.6)
            ],
            [None; 4]
        );
        // None for a step that stays in its state, or that starts beyond it by rounding.
        let (from, end) = line(1.0, -0.25);
        assert!(crossing(DRIVE, 0.5, 2.0, from, end).is_none());
        assert!(crossing(DRIVE, 0.5, 2.0, (-1e-20, 0.0), (-1.0, 0.0)).is_none());
    }

    #[test]
    fn free_flight_is_the_parabola_and_hermite_reproduces_cubics() {
        let (u, v) = free_flight(2.0, 0.1, 1.0, -3.0, 4.0, 4.0);
        assert!((u - (1.0 - 0.3 + 0.5 * 2.0 * 0.01)).abs() < 1e-15 && (v - (-3.0 + 0.2)).abs() < 1e-15);
        let p = |s: f64| 1.0 - 2.0 * s + 0.5 * s * s + 3.0 * s * s * s;
        let dp = |s: f64| -2.0 + s + 9.0 * s * s;
        let h = 0.7;
        assert!((hermite(h, (p(0.0), dp(0.0)), (p(h), dp(h)), 0.3) - p(0.3)).abs() < 1e-14);
        let root = bisect(|s| 0.25 - s * s, 1.0);
        assert!((root - 0.5).abs() < 1e-15);
    }
}
