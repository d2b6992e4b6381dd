//! Cost per internal step of the smooth-stiffness integrator (`newmark::smooth`, the tabulated
//! potential-energy mesh) next to the piecewise-constant fast path on the same grid: each
//! group runs both, so the rows read as a ratio. `cargo bench --bench smooth`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use gearcore::force::Force;
use gearcore::mesh_stiffness::RectangularMesh;
use gearcore::newmark::sdof::{self, Damping, Sdof, SdofOutput, SdofState};
use gearcore::newmark::{smooth, Grid, Scheme};
use gearcore::tabulated_mesh::TabulatedMesh;

const TE: f64 = 60.0 / (22.0 * 550.0);
const M_E: f64 = 0.10745;
const F: f64 = 967.0;
const FS: f64 = 2e6; // internal = output rate: every step kept

/// A pair stiffness that rises and falls over its contact (N/m), sampled at `samples` points.
fn arched(samples: usize) -> Vec<f64> {
    (0..samples)
        .map(|i| 2.2e7 + 1.8e7 * (std::f64::consts::PI * i as f64 / (samples - 1) as f64).sin())
        .collect()
}

fn smooth_vs_piecewise(c: &mut Criterion) {
    let mut group = c.benchmark_group("sdof_smooth_vs_piecewise");
    group.sample_size(10);
    let force = [F];
    let system = Sdof {
        mass: M_E,
        damping: Damping::new(0.0, 2.0 * 0.05 * (M_E / 4.98e7f64).sqrt()).unwrap(),
        force: Force::Constant(&force),
    };
    let grid = Grid::new(FS, 1).unwrap();
    let eps = 1.656;
    let mut pinion = vec![0usize; 22];
    pinion[3] = 1;
    let mut curves = arched(401);
    curves.extend(arched(401).iter().map(|k| 0.7 * k));
    let tabulated = TabulatedMesh::new(eps, TE, 401, curves, pinion, vec![0; 44]).unwrap();
    let rectangular = RectangularMesh::healthy(6e7, 3e7, eps, TE).unwrap();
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

criterion_group!(benches, smooth_vs_piecewise);
criterion_main!(benches);
