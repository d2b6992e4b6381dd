//! Physics verification of the Newmark kernels against independent references.
//!
//! References, none of them the code under test:
//! * the closed-form damped oscillator `x'' + 2 zeta w x' + w^2 x = 0`:
//!   `x(t) = e^{-s t} (x0 cos(wd t) + (v0 + s x0) / wd sin(wd t))`,
//!   `v(t) = e^{-s t} (v0 cos(wd t) - (w^2 x0 + s v0) / wd sin(wd t))`, `s = zeta w`,
//!   `wd = w sqrt(1 - zeta^2)`, applied around the static offset `F / k`;
//! * for the paper's rectangular mesh stiffness, that closed form propagated exactly across
//!   each constant segment (breakpoints `n T_e` and `(n + eps - 1) T_e` from integer cycle
//!   counts), which is the exact solution of the piecewise-linear ODE (docs/theory.md section 4);
//! * for N DOF with constant matrices, the modal solution of a fixed-fixed chain of three
//!   equal masses (modes `sin(i j pi / 4)`, `w_j^2 = (k/m) (2 - 2 cos(j pi / 4))`) with
//!   Rayleigh damping, which decouples the modes.
//!
//! Chunking and the 2-DOF/SDOF comparison compare runs of the code with each other, as they
//! must (bit identity, agreement to rounding).

use gearcore::force::Force;
use gearcore::mesh_stiffness::{ConstantStiffness, RectangularMesh, Timeline};
use gearcore::newmark::ndof::{self, MeshCoupling, Ndof, NdofOutput, NdofState};
use gearcore::newmark::sdof::{self, Damping, Sdof, SdofOutput, SdofState};
use gearcore::newmark::{Grid, Position, Scheme};

// The paper's case (docs/theory.md section 1 and 3).
const TE: f64 = 60.0 / (22.0 * 550.0);
const EPS: f64 = 1.66;
const K_MAX: f64 = 6e7;
const K_MIN: f64 = 3e7;
const K_M: f64 = 4.98e7;
const M_E: f64 = 0.10745;
const F: f64 = 967.0;
const ZETA: f64 = 0.05;
const J1: f64 = 5.7403e-5;
const J2: f64 = 9.1845e-4;
const R1: f64 = 0.020673;
const R2: f64 = 0.041346;

fn mu() -> f64 {
    2.0 * ZETA * (M_E / K_M).sqrt()
}

fn paper_mesh() -> RectangularMesh {
    RectangularMesh::healthy(K_MAX, K_MIN, EPS, TE).unwrap()
}

/// Free vibration of `x'' + 2 zeta w x' + w^2 x = 0` over `t` from (x0, v0); underdamped or
/// undamped. Returns (x, v).
fn free(x0: f64, v0: f64, w: f64, zeta: f64, t: f64) -> (f64, f64) {
    assert!(zeta < 1.0);
    let s = zeta * w;
    let wd = w * (1.0 - zeta * zeta).sqrt();
    let (sn, cs) = (wd * t).sin_cos();
    let e = (-s * t).exp();
    (
        e * (x0 * cs + (v0 + s * x0) / wd * sn),
        e * (v0 * cs - (w * w * x0 + s * v0) / wd * sn),
    )
}

/// Exact (u, v) of `m u'' + c u' + k u = f` with constant coefficients after time `t`.
fn exact_constant(m: f64, c: f64, k: f64, f: f64, u0: f64, v0: f64, t: f64) -> (f64, f64) {
    let w = (k / m).sqrt();
    let zeta = c / (2.0 * (k * m).sqrt());
    let (x, v) = free(u0 - f / k, v0, w, zeta, t);
    (x + f / k, v)
}

/// Start of segment j of the paper's wave, from the integer cycle count.
fn breakpoint(j: u64) -> f64 {
    let n = (j / 2) as f64;
    if j % 2 == 0 {
        n * TE
    } else {
        (n + (EPS - 1.0)) * TE
    }
}

/// The exact solution of `m q'' + mu k(t) q' + k(t) q = F` for the healthy rectangular wave,
/// at sorted `times`, from (u0, v0) at t = 0, propagated in closed form segment by segment.
fn exact_paper(mu: f64, u0: f64, v0: f64, times: &[f64]) -> Vec<(f64, f64)> {
    let level = |j: u64| if j % 2 == 0 { K_MAX } else { K_MIN };
    let (mut j, mut t_j, mut u_j, mut v_j) = (0u64, 0.0, u0, v0);
    let mut out = Vec::with_capacity(times.len());
    for &t in times {
        while breakpoint(j + 1) <= t {
            let k = level(j);
            let end = breakpoint(j + 1);
            (u_j, v_j) = exact_constant(M_E, mu * k, k, F, u_j, v_j, end - t_j);
            j += 1;
            t_j = end;
        }
        let k = level(j);
        out.push(exact_constant(M_E, mu * k, k, F, u_j, v_j, t - t_j));
    }
    out
}

struct Run {
    u: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    k: Vec<f64>,
    state: SdofState,
}

fn run_sdof<T: Timeline>(system: &Sdof, timeline: &T, grid: &Grid, state: SdofState, n_out: usize) -> Run {
    let (mut u, mut v, mut a, mut k) = (vec![0.0; n_out], vec![0.0; n_out], vec![0.0; n_out], vec![0.0; n_out]);
    let mut state = state;
    let out = SdofOutput {
        u: &mut u,
        v: &mut v,
        a: &mut a,
        k: &mut k,
    };
    sdof::integrate(system, Scheme::default(), timeline, grid, &mut state, n_out, out).unwrap();
    Run { u, v, a, k, state }
}

fn order(e_coarse: f64, e_fine: f64, ratio: f64) -> f64 {
    (e_coarse / e_fine).ln() / ratio.ln()
}

// ---------------------------------------------------------------------------------------------
// SDOF closed forms with constant stiffness

/// Max errors of u (relative to `u_scale`) and v (relative to `v_scale`) against the closed
/// form, at `substeps` internal steps per sample.
fn constant_stiffness_errors(c: f64, f: f64, u0: f64, v0: f64, substeps: u64) -> (f64, f64, f64) {
    let (m, k) = (2.0, 8.0e4); // w = 200 rad/s, period 31.4 ms
    let fs = 1000.0;
    let n_out = 200; // 0.2 s, 6.4 periods
    let stiffness = ConstantStiffness(k);
    let grid = Grid::new(fs, substeps).unwrap();
    let force = [f];
    let system = Sdof {
        mass: m,
        damping: Damping::new(c, 0.0).unwrap(),
        force: Force::Constant(&force),
    };
    let state = SdofState::new(&stiffness, &grid, 0, u0, v0).unwrap();
    let run = run_sdof(&system, &stiffness, &grid, state, n_out);
    let scale_u = (u0 - f / k).abs().max(1e-300);
    let scale_v = scale_u * (k / m).sqrt();
    let (mut eu, mut ev, mut ea) = (0.0f64, 0.0f64, 0.0f64);
    for i in 0..n_out {
        let t = i as f64 / fs;
        let (u, v) = exact_constant(m, c, k, f, u0, v0, t);
        let a = (f - c * v - k * u) / m;
        eu = eu.max((run.u[i] - u).abs() / scale_u);
        ev = ev.max((run.v[i] - v).abs() / scale_v);
        ea = ea.max((run.a[i] - a).abs() / (scale_v * (k / m).sqrt()));
        assert_eq!(run.k[i], k);
    }
    (eu, ev, ea)
}

fn assert_second_order(label: &str, errors: &[(u64, f64)]) {
    for w in errors.windows(2) {
        let ((s0, e0), (s1, e1)) = (w[0], w[1]);
        let p = order(e0, e1, s1 as f64 / s0 as f64);
        println!("{label}: substeps {s0} -> {s1}: error {e0:.3e} -> {e1:.3e}, order {p:.3}");
        assert!(
            (1.9..2.1).contains(&p),
            "{label}: observed order {p} between substeps {s0} and {s1}"
        );
    }
}

#[test]
fn free_damped_vibration_matches_the_closed_form_to_second_order() {
    let (m, k) = (2.0f64, 8.0e4f64);
    let c = 2.0 * 0.02 * (k * m).sqrt(); // zeta = 0.02
    let mut eu = vec![];
    let mut ev = vec![];
    for substeps in [4u64, 8, 16, 32] {
        let (u, v, a) = constant_stiffness_errors(c, 0.0, 1e-3, 0.05, substeps);
        eu.push((substeps, u));
        ev.push((substeps, v));
        // At 32 steps per 1 ms sample, w h = 6.25e-3: the phase error after 6 periods is ~1e-4.
        if substeps == 32 {
            assert!(u < 2e-4 && v < 2e-4 && a < 2e-4, "errors u {u:.2e} v {v:.2e} a {a:.2e}");
        }
    }
    assert_second_order("free damped u", &eu);
    assert_second_order("free damped v", &ev);
}

#[test]
fn constant_load_step_response_with_damping_matches_the_closed_form_to_second_order() {
    let (m, k) = (2.0f64, 8.0e4f64);
    let c = 2.0 * 0.1 * (k * m).sqrt(); // zeta = 0.1
    let f = 50.0;
    let mut eu = vec![];
    for substeps in [4u64, 8, 16, 32] {
        let (u, v, _) = constant_stiffness_errors(c, f, 0.0, 0.0, substeps);
        eu.push((substeps, u.max(v)));
    }
    assert_second_order("step response", &eu);
    // The run settles on the static deflection F / k.
    let stiffness = ConstantStiffness(k);
    let grid = Grid::new(1000.0, 8).unwrap();
    let force = [f];
    let system = Sdof {
        mass: m,
        damping: Damping::new(c, 0.0).unwrap(),
        force: Force::Constant(&force),
    };
    let run = run_sdof(
        &system,
        &stiffness,
        &grid,
        SdofState::new(&stiffness, &grid, 0, 0.0, 0.0).unwrap(),
        2000,
    );
    assert!((run.u[1999] - f / k).abs() < 1e-9 * f / k);
}

#[test]
fn undamped_free_vibration_keeps_its_energy_to_rounding() {
    // Average acceleration conserves m v^2 + k u^2 exactly for a linear undamped system.
    let (m, k) = (0.10745f64, 6e7f64);
    let stiffness = ConstantStiffness(k);
    let grid = Grid::new(20_000.0, 7).unwrap();
    let force = [0.0];
    let system = Sdof {
        mass: m,
        damping: Damping::new(0.0, 0.0).unwrap(),
        force: Force::Constant(&force),
    };
    let run = run_sdof(
        &system,
        &stiffness,
        &grid,
        SdofState::new(&stiffness, &grid, 0, 1e-5, 0.3).unwrap(),
        20_000,
    );
    let e0 = 0.5 * m * 0.3f64.powi(2) + 0.5 * k * 1e-10;
    let drift = run
        .u
        .iter()
        .zip(&run.v)
        .map(|(u, v)| ((0.5 * m * v * v + 0.5 * k * u * u) - e0).abs() / e0)
        .fold(0.0, f64::max);
    assert!(drift < 1e-11, "relative energy drift {drift:.3e}");
}

// ---------------------------------------------------------------------------------------------
// The paper's rectangular stiffness: second order with a step that does not divide T_e

/// Max |q - q_exact| / (F / k_m) over `duration` at output rate `fs`, `substeps` per sample.
fn paper_error(fs: f64, substeps: u64, duration: f64) -> f64 {
    let mesh = paper_mesh();
    let grid = Grid::new(fs, substeps).unwrap();
    let force = [F];
    let system = Sdof {
        mass: M_E,
        damping: Damping::new(0.0, mu()).unwrap(),
        force: Force::Constant(&force),
    };
    let n_out = (duration * fs).round() as usize;
    let u0 = F / K_MAX; // k(0+) = k_max
    let run = run_sdof(
        &system,
        &mesh,
        &grid,
        SdofState::new(&mesh, &grid, 0, u0, 0.0).unwrap(),
        n_out,
    );
    let times: Vec<f64> = (0..n_out).map(|i| grid.time(i as u64 * substeps)).collect();
    let exact = exact_paper(mu(), u0, 0.0, &times);
    let static_deflection = F / K_M;
    run.u
        .iter()
        .zip(&exact)
        .map(|(q, (qe, _))| (q - qe).abs())
        .fold(0.0, f64::max)
        / static_deflection
}

#[test]
fn paper_case_converges_at_second_order_against_the_exact_piecewise_solution() {
    let fs = 20_000.0; // T_e fs = 99.17: no step count divides the mesh period
    let duration = 0.1; // 20 mesh periods, through the start-up transient
    let mut errors = vec![];
    for substeps in [2u64, 10, 40, 160] {
        let steps_per_period = TE * fs * substeps as f64;
        assert!((steps_per_period - steps_per_period.round()).abs() > 0.05);
        let e = paper_error(fs, substeps, duration);
        println!("paper case: {steps_per_period:.1} steps per mesh period: max error {e:.3e} of F/k_m");
        errors.push((substeps, e));
    }
    for w in errors.windows(2) {
        let ((s0, e0), (s1, e1)) = (w[0], w[1]);
        let p = order(e0, e1, s1 as f64 / s0 as f64);
        println!("paper case: order between {s0} and {s1} substeps: {p:.3}");
        assert!(
            (1.8..2.3).contains(&p),
            "observed order {p} between substeps {s0} and {s1}"
        );
    }
    // docs/theory.md section 4: 2.3e-1, 9.7e-3, 6.1e-4 at 200, 1000, 4000 steps per mesh period.
    let (e200, e1000, e4000) = (errors[0].1, errors[1].1, errors[2].1);
    assert!(e200 < 0.4, "{e200}");
    assert!(e1000 < 1.5e-2, "{e1000}");
    assert!(e4000 < 1e-3, "{e4000}");
}

#[test]
fn breakpoints_within_rounding_of_grid_points_cause_no_glitch() {
    // (a) fs = 20 kHz: 121 T_e = 0.6000000000000001 s against the sample at 0.6 s.
    assert_ne!(121.0 * TE, 0.6);
    assert!((121.0 * TE - 0.6).abs() < 1e-15);
    let e = paper_error(20_000.0, 20, 0.65);
    println!("fs 20 kHz x 20, 0.65 s: max error {e:.3e}");
    assert!(e < 5e-3, "max error {e} of the static deflection (a glitch is ~1.5)");
    // (b) a grid of T_e / 1000: every breakpoint falls on a grid point up to rounding.
    let fs = 50.0 / TE;
    let e = paper_error(fs, 20, 0.3);
    println!("grid T_e/1000, 0.3 s: max error {e:.3e}");
    assert!(e < 2e-2, "max error {e} of the static deflection");
}

#[test]
fn accuracy_is_second_order_on_the_acceleration_too() {
    // The recorded acceleration after each jump is the consistent one, (F - c v - k u) / m,
    // compared with the exact one at the same sample.
    let fs = 20_000.0;
    let mesh = paper_mesh();
    let mut errors = vec![];
    for substeps in [10u64, 40] {
        let grid = Grid::new(fs, substeps).unwrap();
        let force = [F];
        let system = Sdof {
            mass: M_E,
            damping: Damping::new(0.0, mu()).unwrap(),
            force: Force::Constant(&force),
        };
        let n_out = 1000;
        let run = run_sdof(
            &system,
            &mesh,
            &grid,
            SdofState::new(&mesh, &grid, 0, F / K_MAX, 0.0).unwrap(),
            n_out,
        );
        let times: Vec<f64> = (0..n_out).map(|i| grid.time(i as u64 * substeps)).collect();
        let exact = exact_paper(mu(), F / K_MAX, 0.0, &times);
        let mut e = 0.0f64;
        for (i, &t) in times.iter().enumerate() {
            let x = t / TE;
            let k = if x - x.floor() < EPS - 1.0 { K_MAX } else { K_MIN };
            assert_eq!(run.k[i], k, "stiffness at t = {t}");
            let (q, v) = exact[i];
            let a = (F - mu() * k * v - k * q) / M_E;
            e = e.max((run.a[i] - a).abs());
        }
        errors.push((substeps, e / (F / M_E)));
    }
    let p = order(errors[0].1, errors[1].1, 4.0);
    println!("acceleration errors {errors:?}, order {p:.3}");
    assert!(p > 1.8, "order {p}");
}

// ---------------------------------------------------------------------------------------------
// Chunked runs are bit-identical to one run

/// Output sample indices just before, on and after the samples nearest to breakpoints.
fn boundaries_near_breakpoints(fs: f64, n_out: usize) -> Vec<usize> {
    let mut cuts = vec![];
    for j in [1u64, 2, 3, 40, 41, 121 * 2, 121 * 2 + 1] {
        let x = (breakpoint(j) * fs).round() as usize;
        for c in [x.saturating_sub(1), x, x + 1] {
            if c > 0 && c < n_out {
                cuts.push(c);
            }
        }
    }
    cuts.extend([12_000, 12_001, 11_999, 5_555, 7]);
    cuts.retain(|&c| c > 0 && c < n_out);
    cuts.sort();
    cuts.dedup();
    cuts
}

#[test]
fn sdof_run_in_chunks_is_bit_identical_to_one_run() {
    let fs = 20_000.0;
    let substeps = 3;
    let n_out = 13_000; // 0.65 s, through 121 T_e ~ 0.6 s
    let mesh = paper_mesh();
    let grid = Grid::new(fs, substeps).unwrap();
    let force = [F];
    let system = Sdof {
        mass: M_E,
        damping: Damping::new(0.0, mu()).unwrap(),
        force: Force::Constant(&force),
    };
    let start = SdofState::new(&mesh, &grid, 0, F / K_MAX, 0.0).unwrap();
    let whole = run_sdof(&system, &mesh, &grid, start, n_out);

    let cuts = boundaries_near_breakpoints(fs, n_out);
    let mut state = start;
    let (mut u, mut v, mut a, mut k) = (vec![], vec![], vec![], vec![]);
    let mut from = 0;
    for &to in cuts.iter().chain([n_out].iter()) {
        let part = run_sdof(&system, &mesh, &grid, state, to - from);
        u.extend(part.u);
        v.extend(part.v);
        a.extend(part.a);
        k.extend(part.k);
        // A state rebuilt from (step, u, v) alone continues the same way.
        let rebuilt = SdofState::new(&mesh, &grid, part.state.position.step, part.state.u, part.state.v).unwrap();
        assert_eq!(rebuilt, part.state, "rebuilt state at sample {to}");
        assert_eq!(
            part.state.position,
            Position::at_step(&mesh, &grid, to as u64 * substeps).unwrap()
        );
        state = part.state;
        from = to;
    }
    let bits = |x: &[f64]| x.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&u), bits(&whole.u));
    assert_eq!(bits(&v), bits(&whole.v));
    assert_eq!(bits(&a), bits(&whole.a));
    assert_eq!(bits(&k), bits(&whole.k));
    assert_eq!(state, whole.state);
}

#[test]
fn sdof_chunks_on_a_grid_of_te_over_n_are_bit_identical() {
    // Breakpoints on grid points up to rounding, chunk boundaries on them.
    let fs = 50.0 / TE; // 50 samples per mesh period, 33 at the single-contact start
    let substeps = 20;
    let mesh = paper_mesh();
    let grid = Grid::new(fs, substeps).unwrap();
    let force = [F];
    let system = Sdof {
        mass: M_E,
        damping: Damping::new(0.0, mu()).unwrap(),
        force: Force::Constant(&force),
    };
    let start = SdofState::new(&mesh, &grid, 0, F / K_MAX, 0.0).unwrap();
    let n_out = 3000;
    let whole = run_sdof(&system, &mesh, &grid, start, n_out);
    let mut state = start;
    let mut u = vec![];
    let mut from = 0;
    for to in [33usize, 50, 83, 100, 101, 999, 1000, 1033, 2500, n_out] {
        let part = run_sdof(&system, &mesh, &grid, state, to - from);
        u.extend(part.u);
        state = part.state;
        from = to;
    }
    assert!(u.iter().zip(&whole.u).all(|(a, b)| a.to_bits() == b.to_bits()));
    assert_eq!(state, whole.state);
}

fn torsional_system<'a>(direction: &'a [f64], force: &'a [f64], zeros: &'a [f64], mass: &'a [f64]) -> Ndof<'a> {
    Ndof {
        n: 2,
        mass,
        damping: zeros,
        stiffness: zeros,
        mesh: Some(MeshCoupling {
            direction,
            damping: Damping::new(0.0, mu()).unwrap(),
        }),
        force: Force::Constant(force),
    }
}

struct NRun {
    u: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    k: Vec<f64>,
    state: NdofState,
}

fn run_ndof<T: Timeline>(system: &Ndof, timeline: &T, grid: &Grid, state: NdofState, n_out: usize) -> NRun {
    let n = system.n;
    let (mut u, mut v, mut a, mut k) = (
        vec![0.0; n_out * n],
        vec![0.0; n_out * n],
        vec![0.0; n_out * n],
        vec![0.0; n_out],
    );
    let mut state = state;
    let out = NdofOutput {
        u: &mut u,
        v: &mut v,
        a: &mut a,
        k: &mut k,
    };
    ndof::integrate(system, Scheme::default(), timeline, grid, &mut state, n_out, out).unwrap();
    NRun { u, v, a, k, state }
}

/// T1 = F r1 on the pinion and T2 = T1 r2 / r1 on the wheel: the rigid-body mode is not forced
/// and the elastic mode sees m_e (r1 T1 / J1 + r2 T2 / J2) = T1 / r1 = F.
fn torsional_load() -> [f64; 2] {
    let t1 = F * R1;
    [t1, t1 * R2 / R1]
}

/// The elastic mode shape M^-1 d scaled to q = d^T theta = q0: the rigid-body mode at rest.
fn torsional_start(q0: f64) -> Vec<f64> {
    let m_e = J1 * J2 / (J1 * R2 * R2 + J2 * R1 * R1);
    vec![q0 * m_e * R1 / J1, q0 * m_e * R2 / J2]
}

#[test]
fn ndof_run_in_chunks_is_bit_identical_to_one_run() {
    let fs = 20_000.0;
    let substeps = 3;
    let n_out = 12_500;
    let mesh = paper_mesh();
    let grid = Grid::new(fs, substeps).unwrap();
    let (direction, force, zeros, mass) = ([R1, R2], torsional_load(), [0.0; 4], [J1, 0.0, 0.0, J2]);
    let system = torsional_system(&direction, &force, &zeros, &mass);
    let start = NdofState::new(&system, &mesh, &grid, 0, torsional_start(F / K_MAX), vec![0.0; 2]).unwrap();
    let whole = run_ndof(&system, &mesh, &grid, start.clone(), n_out);
    let mut state = start;
    let (mut u, mut v, mut a, mut k) = (vec![], vec![], vec![], vec![]);
    let mut from = 0;
    for &to in boundaries_near_breakpoints(fs, n_out).iter().chain([n_out].iter()) {
        let part = run_ndof(&system, &mesh, &grid, state, to - from);
        u.extend(part.u);
        v.extend(part.v);
        a.extend(part.a);
        k.extend(part.k);
        state = part.state;
        from = to;
    }
    let bits = |x: &[f64]| x.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&u), bits(&whole.u));
    assert_eq!(bits(&v), bits(&whole.v));
    assert_eq!(bits(&a), bits(&whole.a));
    assert_eq!(bits(&k), bits(&whole.k));
    assert_eq!(state, whole.state);
}

// ---------------------------------------------------------------------------------------------
// N DOF

#[test]
fn torsional_two_dof_gives_the_elastic_mode_of_the_sdof_to_rounding() {
    let fs = 20_000.0;
    let substeps = 9;
    let n_out = 4000; // 0.2 s
    let mesh = paper_mesh();
    let grid = Grid::new(fs, substeps).unwrap();
    let m_e = J1 * J2 / (J1 * R2 * R2 + J2 * R1 * R1);
    assert!((m_e - M_E).abs() < 1e-4 * M_E, "m_e = {m_e}");

    let (direction, force, zeros, mass) = ([R1, R2], torsional_load(), [0.0; 4], [J1, 0.0, 0.0, J2]);
    let system = torsional_system(&direction, &force, &zeros, &mass);
    let q0 = F / K_MAX;
    let two = run_ndof(
        &system,
        &mesh,
        &grid,
        NdofState::new(&system, &mesh, &grid, 0, torsional_start(q0), vec![0.0; 2]).unwrap(),
        n_out,
    );

    let f_elastic = m_e * (R1 * force[0] / J1 + R2 * force[1] / J2);
    assert!((f_elastic - F).abs() < 1e-12 * F);
    let f_arr = [f_elastic];
    let one_system = Sdof {
        mass: m_e,
        damping: Damping::new(0.0, mu()).unwrap(),
        force: Force::Constant(&f_arr),
    };
    let one = run_sdof(
        &one_system,
        &mesh,
        &grid,
        SdofState::new(&mesh, &grid, 0, q0, 0.0).unwrap(),
        n_out,
    );

    let scale = F / K_M;
    let (mut eq, mut ev, mut ea, mut rigid) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let w0 = (K_M / m_e).sqrt();
    for i in 0..n_out {
        let (t1, t2) = (two.u[2 * i], two.u[2 * i + 1]);
        let q = R1 * t1 + R2 * t2;
        let v = R1 * two.v[2 * i] + R2 * two.v[2 * i + 1];
        let a = R1 * two.a[2 * i] + R2 * two.a[2 * i + 1];
        eq = eq.max((q - one.u[i]).abs() / scale);
        ev = ev.max((v - one.v[i]).abs() / (scale * w0));
        ea = ea.max((a - one.a[i]).abs() / (scale * w0 * w0));
        assert_eq!(two.k[i], one.k[i]);
        // The rigid-body coordinate (M-orthogonal to the elastic mode): J1 t1 / r1 - J2 t2 / r2.
        rigid = rigid.max((J1 * t1 / R1 - J2 * t2 / R2).abs() / (J1 * t1 / R1).abs());
    }
    println!("2-DOF vs SDOF: q {eq:.2e}, v {ev:.2e}, a {ea:.2e} (scaled); rigid-body drift {rigid:.2e}");
    assert!(
        eq < 1e-10 && ev < 1e-10 && ea < 1e-10,
        "q {eq:.2e} v {ev:.2e} a {ea:.2e}"
    );
    // A load balanced to rounding (T2 = T1 r2 / r1 in floating point) forces the free rigid-body
    // mode by ~1e-16 of the torque: a drift of ~1e-8 of the elastic angle after 0.2 s, growing
    // as t^2. Bounded here only to catch a real forcing of that mode.
    assert!(rigid < 1e-7, "rigid-body mode moved by {rigid:.2e}");
}

/// The fixed-fixed chain of three masses m with springs k: modes phi_j(i) = sin(i j pi / 4)
/// (normalised), w_j^2 = (k / m)(2 - 2 cos(j pi / 4)); Rayleigh damping C = a M + b K.
struct Chain {
    m: f64,
    k: f64,
    a: f64,
    b: f64,
    f: [f64; 3],
}

impl Chain {
    fn mode(&self, j: usize) -> ([f64; 3], f64, f64) {
        let jj = (j + 1) as f64;
        let phi = [1.0, 2.0, 3.0].map(|i: f64| (i * jj * std::f64::consts::PI / 4.0).sin() / 2f64.sqrt());
        let w2 = self.k / self.m * (2.0 - 2.0 * (jj * std::f64::consts::PI / 4.0).cos());
        let w = w2.sqrt();
        let zeta = (self.a + self.b * w2) / (2.0 * w);
        (phi, w, zeta)
    }

    fn exact(&self, u0: [f64; 3], v0: [f64; 3], t: f64) -> ([f64; 3], [f64; 3]) {
        let (mut u, mut v) = ([0.0; 3], [0.0; 3]);
        for j in 0..3 {
            let (phi, w, zeta) = self.mode(j);
            let dot = |x: &[f64; 3]| (0..3).map(|i| phi[i] * x[i]).sum::<f64>();
            let static_eta = dot(&self.f) / (self.m * w * w);
            let (x, xv) = free(dot(&u0) - static_eta, dot(&v0), w, zeta, t);
            for i in 0..3 {
                u[i] += phi[i] * (x + static_eta);
                v[i] += phi[i] * xv;
            }
        }
        (u, v)
    }
}

fn chain_errors(chain: &Chain, split_mesh: bool, substeps: u64) -> f64 {
    let (m, k) = (chain.m, chain.k);
    let mass = [m, 0.0, 0.0, 0.0, m, 0.0, 0.0, 0.0, m];
    let kfull = [2.0 * k, -k, 0.0, -k, 2.0 * k, -k, 0.0, -k, 2.0 * k];
    // Optionally the spring between masses 1 and 2 enters as the "mesh" term k d d^T.
    let k0: [f64; 9] = if split_mesh {
        [k, 0.0, 0.0, 0.0, k, -k, 0.0, -k, 2.0 * k]
    } else {
        kfull
    };
    let c0: Vec<f64> = (0..9).map(|i| chain.a * mass[i] + chain.b * k0[i]).collect();
    let direction = [1.0, -1.0, 0.0];
    let system = Ndof {
        n: 3,
        mass: &mass,
        damping: &c0,
        stiffness: &k0,
        mesh: if split_mesh {
            Some(MeshCoupling {
                direction: &direction,
                damping: Damping::new(0.0, chain.b).unwrap(),
            })
        } else {
            None
        },
        force: Force::Constant(&chain.f),
    };
    let timeline = ConstantStiffness(if split_mesh { k } else { 0.0 });
    let fs = 500.0;
    let grid = Grid::new(fs, substeps).unwrap();
    let (u0, v0) = ([1e-3, -2e-3, 5e-4], [0.0, 0.1, -0.05]);
    let n_out = 250;
    let run = run_ndof(
        &system,
        &timeline,
        &grid,
        NdofState::new(&system, &timeline, &grid, 0, u0.to_vec(), v0.to_vec()).unwrap(),
        n_out,
    );
    let mut e = 0.0f64;
    for s in 0..n_out {
        let (u, _v) = chain.exact(u0, v0, s as f64 / fs);
        for (i, ui) in u.iter().enumerate() {
            e = e.max((run.u[3 * s + i] - ui).abs());
        }
    }
    e / 2e-3
}

#[test]
fn three_dof_chain_with_constant_matrices_matches_its_modal_solution() {
    // w_1 = 100 sqrt(2 - sqrt 2) = 76.5 rad/s ... w_3 = 184.8 rad/s.
    let chain = Chain {
        m: 1.5,
        k: 1.5e4,
        a: 0.8,
        b: 2e-4,
        f: [3.0, 0.0, -1.0],
    };
    for split in [false, true] {
        let errors: Vec<(u64, f64)> = [4u64, 8, 16]
            .iter()
            .map(|&s| (s, chain_errors(&chain, split, s)))
            .collect();
        println!("chain (mesh term: {split}): {errors:?}");
        assert!(errors[2].1 < 1e-3, "{errors:?}");
        assert_second_order(if split { "chain with mesh term" } else { "chain" }, &errors);
    }
}

#[test]
fn chain_modal_reference_is_consistent() {
    // The reference itself: modes are orthonormal and satisfy K phi = w^2 M phi.
    let chain = Chain {
        m: 1.5,
        k: 1.5e4,
        a: 0.0,
        b: 0.0,
        f: [0.0; 3],
    };
    let k = chain.k;
    let kfull = [[2.0 * k, -k, 0.0], [-k, 2.0 * k, -k], [0.0, -k, 2.0 * k]];
    for j in 0..3 {
        let (phi, w, _) = chain.mode(j);
        for i in 0..3 {
            let kphi: f64 = (0..3).map(|l| kfull[i][l] * phi[l]).sum();
            assert!((kphi - w * w * chain.m * phi[i]).abs() < 1e-9 * k);
        }
        let (pj, _, _) = chain.mode((j + 1) % 3);
        let dot: f64 = (0..3).map(|i| phi[i] * pj[i]).sum();
        assert!(dot.abs() < 1e-14);
        let norm: f64 = phi.iter().map(|x| x * x).sum();
        assert!((norm - 1.0).abs() < 1e-14);
    }
}
