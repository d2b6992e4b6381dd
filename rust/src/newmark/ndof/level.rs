//! One stiffness level of the piecewise-constant N-DOF integrator: its regular step as an affine
//! map of x = (u, v), built by stepping unit vectors (Newmark) or from the matrix exponential
//! (exact), and the acceleration-form step that builds it.

use std::sync::OnceLock;

use faer::dyn_stack::MemStack;
use faer::{Mat, MatMut, MatRef};

use super::cholesky::{factor_in_place, factor_scratch, not_positive_definite, solve, Solve};
use super::Ndof;
use crate::error::Result;
use crate::matrix_exponential::expm;
use crate::newmark::{Method, Scheme};

/// Work space of one acceleration-form step: the predicted state and the new acceleration.
pub(super) struct StepWork {
    pub(super) pred: Vec<f64>,
    pub(super) a1: Vec<f64>,
}

impl StepWork {
    pub(super) fn new(n: usize) -> Self {
        StepWork {
            pred: vec![0.0; 2 * n],
            a1: vec![0.0; n],
        }
    }
}

/// One acceleration-form step of length `h` from x = (u, v) with acceleration a to the end
/// load `f1`, with the factor of that step's effective matrix; writes the increment x1 - x,
/// formed from the scheme's terms rather than as a difference, so it keeps its precision.
#[allow(clippy::too_many_arguments)]
pub(super) fn step_increment(
    system: &Ndof,
    scheme: Scheme,
    factor: MatRef<f64>,
    k: f64,
    c: f64,
    h: f64,
    x: &[f64],
    a: &[f64],
    f1: &[f64],
    dx: &mut [f64],
    work: &mut StepWork,
    solve: Solve,
) {
    predict(scheme, h, x, a, dx, &mut work.pred);
    let (u_pred, v_pred) = work.pred.split_at(system.n);
    work.a1.copy_from_slice(f1);
    system.residual(k, c, u_pred, v_pred, &mut work.a1);
    solve(factor, &mut work.a1);
    correct(scheme, h, &work.a1, dx);
}

/// The first half of [`step_increment`]: the increment without the end acceleration, and the
/// predicted state `x + dx` at which that acceleration is taken.
fn predict(scheme: Scheme, h: f64, x: &[f64], a: &[f64], dx: &mut [f64], pred: &mut [f64]) {
    let n = a.len();
    let Scheme { gamma, beta } = scheme;
    for i in 0..n {
        dx[i] = h * x[n + i] + h * h * (0.5 - beta) * a[i];
        dx[n + i] = h * (1.0 - gamma) * a[i];
        pred[i] = x[i] + dx[i];
        pred[n + i] = x[n + i] + dx[n + i];
    }
}

/// The second half of [`step_increment`]: the end acceleration `a1`'s share of the increment.
fn correct(scheme: Scheme, h: f64, a1: &[f64], dx: &mut [f64]) {
    let n = a1.len();
    for i in 0..n {
        dx[i] += scheme.beta * h * h * a1[i];
        dx[n + i] += scheme.gamma * h * a1[i];
    }
}

/// The acceleration of equilibrium `M^-1 (f - C v - K u)` at mesh stiffness k, into `a`.
#[allow(clippy::too_many_arguments)]
pub(super) fn equilibrium_acceleration(
    system: &Ndof,
    mass: MatRef<f64>,
    k: f64,
    c: f64,
    x: &[f64],
    f: &[f64],
    a: &mut [f64],
    solve: Solve,
) {
    let (u, v) = x.split_at(system.n);
    a.copy_from_slice(f);
    system.residual(k, c, u, v, a);
    solve(mass, a);
}

/// One stiffness level: its regular step as `x1 = x + map x + load0 f0 + load1 f1` and the
/// acceleration as `a = accel x + M^-1 f`. Matrices are column-major. The map holds the step's
/// increment, `P - I`: stored as P, its rounding would push the free rigid-body mode of a
/// torsional model systematically, by 1e-16 of the whole state at every step.
pub(super) struct Level {
    pub(super) k: f64,
    pub(super) c: f64,
    pub(super) map: Vec<f64>,
    pub(super) load0: Vec<f64>,
    pub(super) load1: Vec<f64>,
    pub(super) accel: Vec<f64>,
    /// `load0 f + load1 f` under a constant load.
    pub(super) constant_load: Vec<f64>,
    /// Under a constant load, the `stride` steps from one output sample to the next as one
    /// increment (built by [`Level::build_jump_once`] when a run first needs it).
    jump: OnceLock<Jump>,
}

/// The increment `x1 = x + map x + load` of several steps under a constant load.
pub(super) struct Jump {
    pub(super) map: Vec<f64>,
    pub(super) load: Vec<f64>,
}

impl Level {
    pub(super) fn new(
        system: &Ndof,
        method: Method,
        mass: &Mat<f64>,
        k: f64,
        h: f64,
        constant: Option<&[f64]>,
    ) -> Result<Self> {
        match method {
            Method::Newmark(scheme) => Self::newmark(system, scheme, mass, k, h, constant),
            Method::Exact => Ok(Self::exact(system, mass, k, h, constant)),
        }
    }

    /// The jump from one output sample to the next, if built.
    pub(super) fn jump(&self) -> Option<&Jump> {
        self.jump.get()
    }

    /// Build the jump over `stride` steps under the constant load `f`, unless it is built: the
    /// first time a run needs it, so that a level that never spans a whole stride costs nothing
    /// more (a thread that finds another building it waits for that one). Newmark's
    /// takes `stride` products of 2n x 2n matrices: at 189 substeps 0.04 ms for two DOF and
    /// 5 ms for 32 (as long as 18 strides stepped), once per level of a run (see `NdofLevels`).
    pub(super) fn build_jump_once(
        &self,
        system: &Ndof,
        method: Method,
        mass: &Mat<f64>,
        h: f64,
        f: &[f64],
        stride: u64,
    ) {
        self.jump.get_or_init(|| {
            let (map, load) = match method {
                _ if stride == 1 => (self.map.clone(), self.constant_load.clone()),
                Method::Newmark(_) => repeated_increment(2 * system.n, &self.map, &self.constant_load, stride),
                // Exact over any interval: one exponential, accurate to rounding however long.
                Method::Exact => {
                    let interval = Self::exact(system, mass, self.k, h * stride as f64, Some(f));
                    (interval.map, interval.constant_load)
                }
            };
            Jump { map, load }
        });
    }

    /// The exact step of `x' = A x + G f` with `A = [[0, I], [-M^-1 K, -M^-1 C]]` and
    /// `G = [[0], [M^-1]]`, for a load linear over the step: from Van Loan's block exponential
    /// `exp([[A, G, 0], [0, 0, I], [0, 0, 0]] h) = [[Phi, Gamma0, h Gamma1], ...]`,
    /// `x1 = Phi x + Gamma0 f0 + Gamma1 (f1 - f0)`.
    pub(super) fn exact(system: &Ndof, mass: &Mat<f64>, k: f64, h: f64, constant: Option<&[f64]>) -> Self {
        let (n, d) = (system.n, 2 * system.n);
        let c = system.mesh_damping(k);
        // -M^-1 K and -M^-1 C, column by column.
        let mut accel = vec![0.0; n * d];
        let zero = vec![0.0; n];
        for j in 0..d {
            let mut unit = vec![0.0; d];
            unit[j] = 1.0;
            equilibrium_acceleration(
                system,
                mass.as_ref(),
                k,
                c,
                &unit,
                &zero,
                &mut accel[j * n..(j + 1) * n],
                solve,
            );
        }
        let mut minv = Mat::<f64>::identity(n, n);
        for j in 0..n {
            let mut col: Vec<f64> = (0..n).map(|i| minv[(i, j)]).collect();
            solve(mass.as_ref(), &mut col);
            for i in 0..n {
                minv[(i, j)] = col[i];
            }
        }
        let size = 2 * d;
        // Balanced by the similarity D = diag(w, .., w, 1, ..): in rad and rad/s the blocks
        // differ by w^2 ~ k / m ~ 1e9, and the squaring phase would amplify that imbalance.
        let w = accel[..n * n]
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()))
            .sqrt()
            .max(1.0 / h);
        let scale = |i: usize| if i < n { w } else { 1.0 };
        let z = Mat::from_fn(size, size, |i, j| {
            let value = if i < n {
                if j >= n && j < d && j - n == i {
                    1.0
                } else {
                    0.0
                }
            } else if i < d {
                if j < d {
                    accel[j * n + (i - n)]
                } else if j < d + n {
                    minv[(i - n, j - d)]
                } else {
                    0.0
                }
            } else if i < d + n && j >= d + n && j - (d + n) == i - d {
                1.0
            } else {
                0.0
            };
            value * h * scale(i) / scale(j)
        });
        let balanced = expm(&z);
        let e = Mat::from_fn(size, size, |i, j| balanced[(i, j)] * scale(j) / scale(i));
        let mut map = Vec::with_capacity(d * d);
        for j in 0..d {
            map.extend((0..d).map(|i| e[(i, j)] - if i == j { 1.0 } else { 0.0 }));
        }
        let (mut load0, mut load1) = (Vec::with_capacity(d * n), Vec::with_capacity(d * n));
        for j in 0..n {
            let gamma1 = (0..d).map(|i| e[(i, d + n + j)] / h);
            let gamma0 = (0..d).map(|i| e[(i, d + j)]);
            let g1: Vec<f64> = gamma1.collect();
            load0.extend(gamma0.zip(&g1).map(|(g0, g1)| g0 - g1));
            load1.extend_from_slice(&g1);
        }
        let mut constant_load = vec![0.0; d];
        if let Some(f) = constant {
            for (j, fj) in f.iter().enumerate() {
                for r in 0..d {
                    constant_load[r] += e[(r, d + j)] * fj;
                }
            }
        }
        Level {
            k,
            c,
            map,
            load0,
            load1,
            accel,
            constant_load,
            jump: OnceLock::new(),
        }
    }

    /// The map from one step of each of: the unit states `e_j` without load (`map`, `accel`),
    /// the origin under a unit load at the start (`load0`) and at the end (`load1`), and the
    /// origin under the actual constant load. Each is the textbook step of [`step_increment`],
    /// its `d + 2n` columns (one more under a constant load) taken together through the two solves (one factor call each:
    /// called per column, faer's dispatch cost more than the level's arithmetic).
    fn newmark(
        system: &Ndof,
        scheme: Scheme,
        mass: &Mat<f64>,
        k: f64,
        h: f64,
        constant: Option<&[f64]>,
    ) -> Result<Self> {
        let (n, d) = (system.n, 2 * system.n);
        let c = system.mesh_damping(k);
        let mut factor = Mat::zeros(n, n);
        system.effective_matrix(scheme, k, c, h, factor.as_mut());
        factor_in_place(factor.as_mut(), MemStack::new(&mut factor_scratch(n)))
            .map_err(|_| not_positive_definite(k, h))?;
        // Columns: the d unit states, n start loads, n end loads, the constant load (if any).
        // The actual load is stepped at once rather than summed from unit loads: a balanced
        // load (T1 / r1 = T2 / r2) then stays balanced to rounding, as in the textbook step.
        let columns = d + 2 * n + usize::from(constant.is_some());
        // The start loads, then the accelerations of equilibrium M^-1 (f0 - C v - K u); the end
        // loads, then the end accelerations S^-1 (f1 - C v~ - K u~).
        let (mut a, mut a1) = (vec![0.0; n * columns], vec![0.0; n * columns]);
        for i in 0..n {
            a[(d + i) * n + i] = 1.0;
            a1[(d + n + i) * n + i] = 1.0;
        }
        if let Some(f) = constant {
            a[(columns - 1) * n..].copy_from_slice(f);
            a1[(columns - 1) * n..].copy_from_slice(f);
        }
        let start_state = |j: usize, x: &mut [f64]| {
            x.fill(0.0);
            if j < d {
                x[j] = 1.0;
            }
        };
        let mut x = vec![0.0; d];
        for (j, aj) in a.chunks_exact_mut(n).enumerate().take(d) {
            start_state(j, &mut x);
            system.residual(k, c, &x[..n], &x[n..], aj);
        }
        solve(mass.as_ref(), &mut a);
        let (mut dx, mut pred) = (vec![0.0; d * columns], vec![0.0; d]);
        for (j, (dxj, a1j)) in dx.chunks_exact_mut(d).zip(a1.chunks_exact_mut(n)).enumerate() {
            start_state(j, &mut x);
            predict(scheme, h, &x, &a[j * n..(j + 1) * n], dxj, &mut pred);
            system.residual(k, c, &pred[..n], &pred[n..], a1j);
        }
        solve(factor.as_ref(), &mut a1);
        for (dxj, a1j) in dx.chunks_exact_mut(d).zip(a1.chunks_exact(n)) {
            correct(scheme, h, a1j, dxj);
        }
        let constant_load = match constant {
            Some(_) => dx[(columns - 1) * d..].to_vec(),
            None => vec![0.0; d],
        };
        Ok(Level {
            k,
            c,
            map: dx[..d * d].to_vec(),
            load0: dx[d * d..d * (d + n)].to_vec(),
            load1: dx[d * (d + n)..d * (d + 2 * n)].to_vec(),
            accel: a[..n * d].to_vec(),
            constant_load,
            jump: OnceLock::new(),
        })
    }
}

/// The increment `x1 = x + map x + load` (map d x d, column-major) `times` in a row (>= 1) as
/// one increment `(J, b)`, composed one step at a time: `(J, b)` then the step `(D, l)` is
/// `(J + (D + D J), b + (l + D b))`. Each composed entry is kept as a sum of two floats
/// (Knuth's two-sum), so that the jump is rounded once, not once per step: its rounding is
/// the same at every sample and pushes the free rigid-body mode of a torsional model
/// coherently, where the steps' roundings average out (repeated squaring would also double
/// the error at each squaring).
fn repeated_increment(d: usize, map: &[f64], load: &[f64], times: u64) -> (Vec<f64>, Vec<f64>) {
    let (step, step_load) = (
        Mat::from_fn(d, d, |i, j| map[j * d + i]),
        Mat::from_fn(d, 1, |i, _| load[i]),
    );
    let (mut jump, mut jump_load) = (step.clone(), step_load.clone());
    let (mut jump_low, mut load_low) = (Mat::<f64>::zeros(d, d), Mat::<f64>::zeros(d, 1));
    for _ in 1..times {
        let load_increment = &step_load + &step * &jump_load;
        let map_increment = &step + &step * &jump;
        add_two_sum(jump_load.as_mut(), load_low.as_mut(), load_increment.as_ref());
        add_two_sum(jump.as_mut(), jump_low.as_mut(), map_increment.as_ref());
    }
    let map = (0..d)
        .flat_map(|j| (0..d).map(move |i| (i, j)))
        .map(|(i, j)| jump[(i, j)] + jump_low[(i, j)]);
    (
        map.collect(),
        (0..d).map(|i| jump_load[(i, 0)] + load_low[(i, 0)]).collect(),
    )
}

/// `high + low += x` entry by entry, the rounding error of each addition collected in `low`.
fn add_two_sum(mut high: MatMut<f64>, mut low: MatMut<f64>, x: MatRef<f64>) {
    for j in 0..x.ncols() {
        for i in 0..x.nrows() {
            let (a, b) = (high[(i, j)], x[(i, j)]);
            let sum = a + b;
            let b_part = sum - a;
            low[(i, j)] += (a - (sum - b_part)) + (b - b_part);
            high[(i, j)] = sum;
        }
    }
}
