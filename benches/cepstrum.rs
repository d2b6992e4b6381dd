//! Criterion benchmark of the power cepstrum (mean removed, no window, log of the power
//! spectrum, inverse real FFT) at 2^16, 2^20, 2^24 points and a large prime length, on one
//! thread and on two. Plans are
//! built in the warm-up and the buffers allocated outside the timed loop; each iteration copies
//! the signal into the work buffer, as the Python binding does. Throughput is in samples.
//!
//! `cargo bench --bench cepstrum`; `python benches/compare.py` puts the same transform next to
//! numpy.fft and scipy.fft.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use gearcore::spectral::cepstrum::{power_cepstrum_in_place, PowerCepstrumOptions, POWER_FLOOR};
use gearcore::spectral::{Detrend, Scaling};
use rustfft::num_complex::Complex64;

fn signal(n: usize) -> Vec<f64> {
    // A deterministic broadband signal (a linear congruential sequence), no crate needed.
    let mut state = 0x2545_f491_4f6c_dd1du64;
    (0..n)
        .map(|_| {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect()
}

fn power_cepstrum(c: &mut Criterion) {
    let mut group = c.benchmark_group("power_cepstrum");
    group.sample_size(10);
    let options = PowerCepstrumOptions {
        fs: 1.0,
        window: None,
        detrend: Detrend::Constant,
        scaling: Scaling::Spectrum,
        floor: POWER_FLOOR,
    };
    for n in [1usize << 16, 1 << 20, 1 << 24, 1_000_003] {
        let x = signal(n);
        let mut work = x.clone();
        let mut spectrum = vec![Complex64::new(0.0, 0.0); n / 2 + 1];
        group.throughput(Throughput::Elements(n as u64));
        for threads in [1, 2] {
            let id = BenchmarkId::new(format!("{threads} thread(s)"), n);
            group.bench_with_input(id, &n, |b, &n| {
                b.iter(|| {
                    work.copy_from_slice(&x);
                    power_cepstrum_in_place(&mut work, n, &options, &mut spectrum, threads).unwrap();
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, power_cepstrum);
criterion_main!(benches);
