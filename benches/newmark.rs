//! Criterion benchmarks of the Newmark kernels, every step's (u, v, a) kept in buffers that are
//! allocated (and touched) outside the timed loop. Throughput is in internal steps.
//!
//! `cargo bench --bench newmark`; the Python suite (`python benches/compare.py`) times the same
//! kernels through the bindings next to numba, numpy and scipy.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use gearcore::force::Force;
use gearcore::mesh_stiffness::{ConstantStiffness, RectangularMesh, Timeline};
use gearcore::newmark::ndof::{self, Ndof, NdofOutput, NdofState};
use gearcore::newmark::sdof::{self, Damping, Sdof, SdofOutput, SdofState};
use gearcore::newmark::{Grid, Scheme};

mod paper_case;
use paper_case::{mu, Torsional, F, FS, M_E, TE};

/// The rate of the Python comparison (benches/compare.py): about 100 steps per mesh period, so
/// the short steps at the two breakpoints of each period weigh in.
const FS_SAMPLED: f64 = 2e4;

fn meshes() -> [(&'static str, RectangularMesh); 2] {
    let mut pinion = vec![1.0; 22];
    pinion[0] = 0.7;
    [
        ("healthy", RectangularMesh::healthy(6e7, 3e7, 1.66, TE).unwrap()),
        (
            "localized",
            RectangularMesh::new(6e7, 3e7, 1.66, TE, pinion, vec![1.0; 44]).unwrap(),
        ),
    ]
}

fn sdof_piecewise(c: &mut Criterion) {
    let mut group = c.benchmark_group("sdof_piecewise");
    group.sample_size(10);
    let force = [F];
    let system = Sdof {
        mass: M_E,
        damping: Damping::new(0.0, mu()).unwrap(),
        force: Force::Constant(&force),
    };
    let cases = [
        (FS, 100_000usize),
        (FS, 1_000_000),
        (FS, 10_000_000),
        (FS_SAMPLED, 1_000_000),
    ];
    for (fs, n) in cases {
        let grid = Grid::new(fs, 1).unwrap();
        let mut buffers = [vec![1.0; n], vec![1.0; n], vec![1.0; n]];
        group.throughput(Throughput::Elements(n as u64));
        for (name, mesh) in meshes() {
            let id = format!("{name}/{} kHz", fs / 1e3);
            group.bench_with_input(BenchmarkId::new(id, n), &n, |b, &n| {
                b.iter(|| sdof_run(&system, &mesh, &grid, n, &mut buffers))
            });
        }
    }
    group.finish();
}

/// One one-DOF run of `n_out` samples from the static deflection, every sample's (u, v, a) kept.
fn sdof_run<T: Timeline>(
    system: &Sdof,
    timeline: &T,
    grid: &Grid,
    n_out: usize,
    buffers: &mut [Vec<f64>; 3],
) -> SdofState {
    let mut state = SdofState::new(timeline, grid, 0, F / 6e7, 0.0).unwrap();
    let [u, v, a] = buffers;
    let out = SdofOutput { u, v, a, k: &mut [] };
    sdof::integrate(system, Scheme::default(), timeline, grid, &mut state, n_out, out).unwrap();
    state
}

/// One N-DOF run of `n_out` samples from rest at `u0`, every sample kept: an iteration builds
/// the levels' maps it meets, as one call of the run's integrator does, and takes the steps.
fn ndof_run<T: Timeline>(
    system: &Ndof,
    timeline: &T,
    grid: &Grid,
    u0: &[f64],
    n_out: usize,
    buffers: &mut [Vec<f64>; 3],
) -> NdofState {
    let mut state = NdofState::new(system, timeline, grid, 0, u0.to_vec(), vec![0.0; system.n]).unwrap();
    let [u, v, a] = buffers;
    let out = NdofOutput { u, v, a, k: &mut [] };
    ndof::integrate(system, Scheme::default(), timeline, grid, &mut state, n_out, out).unwrap();
    state
}

fn torsional(c: &mut Criterion) {
    let mut group = c.benchmark_group("torsional_2dof");
    group.sample_size(10);
    let model = Torsional::new();
    let system = model.system();
    let [(_, mesh), _] = meshes();
    let n = 1_000_000;
    let mut buffers = [vec![1.0; 2 * n], vec![1.0; 2 * n], vec![1.0; 2 * n]];
    group.throughput(Throughput::Elements(n as u64));
    let start = vec![1e-5; 2];
    for fs in [FS, FS_SAMPLED] {
        let grid = Grid::new(fs, 1).unwrap();
        group.bench_function(BenchmarkId::new(format!("healthy/{} kHz", fs / 1e3), n), |b| {
            b.iter(|| ndof_run(&system, &mesh, &grid, &start, n, &mut buffers))
        });
    }
    group.finish();
}

/// A chain of `n` unit masses and springs, Rayleigh damped: constant matrices of any size.
fn chain(n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut k = vec![0.0; n * n];
    for i in 0..n {
        k[i * n + i] = 2e6;
        if i + 1 < n {
            k[i * n + i + 1] = -1e6;
            k[(i + 1) * n + i] = -1e6;
        }
    }
    let m: Vec<f64> = (0..n * n).map(|i| if i % (n + 1) == 0 { 1.0 } else { 0.0 }).collect();
    let c: Vec<f64> = k.iter().zip(&m).map(|(k, m)| 1e-5 * k + 1.0 * m).collect();
    (m, c, k, vec![1.0; n])
}

fn ndof_sizes(c: &mut Criterion) {
    let mut group = c.benchmark_group("ndof_chain");
    group.sample_size(10);
    let (n_steps, grid) = (100_000, Grid::new(FS, 1).unwrap());
    for n in [2usize, 8, 32] {
        let (m, damping, k, f) = chain(n);
        let system = Ndof {
            n,
            mass: &m,
            damping: &damping,
            stiffness: &k,
            mesh: None,
            force: Force::Constant(&f),
        };
        let mut buffers = [vec![1.0; n * n_steps], vec![1.0; n * n_steps], vec![1.0; n * n_steps]];
        let start = vec![1e-5; n];
        group.throughput(Throughput::Elements(n_steps as u64));
        group.bench_function(BenchmarkId::new("dof", n), |b| {
            b.iter(|| ndof_run(&system, &ConstantStiffness(0.0), &grid, &start, n_steps, &mut buffers))
        });
    }
    group.finish();
}

/// simulate()'s defaults: 20 kHz output, 189 internal steps per sample (the steps between two
/// samples compose into one map per level), 2 s of the paper's case. Throughput in internal
/// steps, as above.
fn decimated(c: &mut Criterion) {
    let mut group = c.benchmark_group("decimated");
    group.sample_size(10);
    let (substeps, n_out) = (189u64, 40_000usize);
    let grid = Grid::new(FS_SAMPLED, substeps).unwrap();
    group.throughput(Throughput::Elements(substeps * n_out as u64));
    let [(_, mesh), _] = meshes();
    let force = [F];
    let elastic = Sdof {
        mass: M_E,
        damping: Damping::new(0.0, mu()).unwrap(),
        force: Force::Constant(&force),
    };
    let mut buffers = [vec![1.0; n_out], vec![1.0; n_out], vec![1.0; n_out]];
    group.bench_function(BenchmarkId::new("sdof", n_out), |b| {
        b.iter(|| sdof_run(&elastic, &mesh, &grid, n_out, &mut buffers))
    });
    let model = Torsional::new();
    let (system, start) = (model.system(), model.static_angles());
    let mut buffers = [vec![1.0; 2 * n_out], vec![1.0; 2 * n_out], vec![1.0; 2 * n_out]];
    group.bench_function(BenchmarkId::new("torsional_2dof", n_out), |b| {
        b.iter(|| ndof_run(&system, &mesh, &grid, &start, n_out, &mut buffers))
    });
    group.finish();
}

criterion_group!(benches, sdof_piecewise, torsional, ndof_sizes, decimated);
criterion_main!(benches);
