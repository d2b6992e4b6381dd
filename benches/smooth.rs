//! Cost per internal step of the smooth-stiffness integrators (`newmark::smooth` for one DOF,
//! `newmark::smooth_ndof` for the 2-DOF torsional model, the tabulated potential-energy mesh)
//! next to the piecewise-constant fast paths on the same grid: each group runs both, so the
//! rows read as a ratio. `cargo bench --bench smooth`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use gearcore::force::Force;
use gearcore::mesh_stiffness::RectangularMesh;
use gearcore::newmark::ndof::{self, NdofOutput, NdofState};
use gearcore::newmark::sdof::{self, Damping, Sdof, SdofOutput, SdofState};
use gearcore::newmark::{smooth, smooth_ndof, Grid, Scheme};
use gearcore::tabulated_mesh::TabulatedMesh;

mod paper_case;
use paper_case::{mu, Torsional, F, FS, M_E, TE};

/// A pair stiffness that rises and falls over its contact (N/m), sampled at `samples` points.
fn arched(samples: usize) -> Vec<f64> {
    (0..samples)
        .map(|i| 2.2e7 + 1.8e7 * (std::f64::consts::PI * i as f64 / (samples - 1) as f64).sin())
        .collect()
}

/// The cracked-tooth tabulated mesh (pinion tooth 3 at 70 %) and the healthy rectangular wave.
fn meshes() -> (TabulatedMesh, RectangularMesh) {
    let eps = 1.656;
    let mut pinion = vec![0usize; 22];
    pinion[3] = 1;
    let mut curves = arched(401);
    curves.extend(arched(401).iter().map(|k| 0.7 * k));
    (
        TabulatedMesh::new(eps, TE, 401, curves, pinion, vec![0; 44]).unwrap(),
        RectangularMesh::healthy(6e7, 3e7, eps, TE).unwrap(),
    )
}

fn smooth_vs_piecewise(c: &mut Criterion) {
    let mut group = c.benchmark_group("sdof_smooth_vs_piecewise");
    group.sample_size(10);
    let force = [F];
    let system = Sdof {
        mass: M_E,
        damping: Damping::new(0.0, mu()).unwrap(),
        force: Force::Constant(&force),
    };
    let grid = Grid::new(FS, 1).unwrap();
    let (tabulated, rectangular) = meshes();
    let n = 1_000_000usize;
    let (mut u, mut v, mut a) = (vec![1.0; n], vec![1.0; n], vec![1.0; n]);
    group.throughput(Throughput::Elements(n as u64));
    group.bench_with_input(BenchmarkId::new("smooth", n), &n, |b, &n| {
        b.iter(|| {
            let mut state = SdofState::new(&tabulated, &grid, 0, F / 6e7, 0.0).unwrap();
            let out = SdofOutput {
                u: &mut u,
                v: &mut v,
                a: &mut a,
                k: &mut [],
            };
            smooth::integrate(&system, Scheme::default(), &tabulated, &grid, &mut state, n, out).unwrap();
            state
        })
    });
    group.bench_with_input(BenchmarkId::new("piecewise", n), &n, |b, &n| {
        b.iter(|| {
            let mut state = SdofState::new(&rectangular, &grid, 0, F / 6e7, 0.0).unwrap();
            let out = SdofOutput {
                u: &mut u,
                v: &mut v,
                a: &mut a,
                k: &mut [],
            };
            sdof::integrate(&system, Scheme::default(), &rectangular, &grid, &mut state, n, out).unwrap();
            state
        })
    });
    group.finish();
}

/// The paper's torsional model (docs/theory.md section 3): pinion and wheel discs, the mesh between.
fn torsional_smooth_vs_piecewise(c: &mut Criterion) {
    let mut group = c.benchmark_group("torsional_2dof_smooth_vs_piecewise");
    group.sample_size(10);
    let model = Torsional::new();
    let system = model.system();
    let grid = Grid::new(FS, 1).unwrap();
    let (tabulated, rectangular) = meshes();
    let n = 1_000_000usize;
    let theta0 = model.static_angles();
    let (mut u, mut v, mut a) = (vec![1.0; 2 * n], vec![1.0; 2 * n], vec![1.0; 2 * n]);
    group.throughput(Throughput::Elements(n as u64));
    group.bench_with_input(BenchmarkId::new("smooth", n), &n, |b, &n| {
        b.iter(|| {
            let mut state =
                smooth_ndof::initial_state(&system, &tabulated, &grid, 0, theta0.clone(), vec![0.0; 2]).unwrap();
            let out = NdofOutput {
                u: &mut u,
                v: &mut v,
                a: &mut a,
                k: &mut [],
            };
            smooth_ndof::integrate(&system, Scheme::default(), &tabulated, &grid, &mut state, n, out).unwrap();
            state
        })
    });
    group.bench_with_input(BenchmarkId::new("piecewise", n), &n, |b, &n| {
        b.iter(|| {
            let mut state = NdofState::new(&system, &rectangular, &grid, 0, theta0.clone(), vec![0.0; 2]).unwrap();
            let out = NdofOutput {
                u: &mut u,
                v: &mut v,
                a: &mut a,
                k: &mut [],
            };
            ndof::integrate(&system, Scheme::default(), &rectangular, &grid, &mut state, n, out).unwrap();
            state
        })
    });
    group.finish();
}

criterion_group!(benches, smooth_vs_piecewise, torsional_smooth_vs_piecewise);
criterion_main!(benches);
