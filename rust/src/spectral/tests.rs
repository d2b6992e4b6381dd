//! Accuracy tests of the spectral kernels against an O(n^2) DFT, closed forms, and round trips.

use std::f64::consts::PI;

use rustfft::num_complex::Complex64;

use super::cepstrum::{self, Band, PowerCepstrumOptions, AMPLITUDE_FLOOR, POWER_FLOOR};
use super::spectrum::{periodogram, PeriodogramOptions};
use super::zoom::{zoom_fft, ZoomOptions};
use super::{plans, Detrend, Scaling};
use crate::error::GearError;

/// xorshift64*: a fixed-seed generator, so that every run tests the same signals.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
    fn signal(&mut self, n: usize) -> Vec<f64> {
        (0..n).map(|_| self.uniform()).collect()
    }
}

fn naive_dft(x: &[Complex64], sign: f64) -> Vec<Complex64> {
    let n = x.len();
    (0..n)
        .map(|k| {
            x.iter()
                .enumerate()
                .map(|(j, v)| v * Complex64::from_polar(1.0, sign * 2.0 * PI * ((j * k) % n) as f64 / n as f64))
                .sum()
        })
        .collect()
}

fn real(x: &[f64]) -> Vec<Complex64> {
    x.iter().map(|&v| Complex64::new(v, 0.0)).collect()
}

fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, v| m.max(v.abs()))
}

fn close(got: &[f64], want: &[f64], tol: f64) {
    assert_eq!(got.len(), want.len());
    let scale = max_abs(want).max(1e-300);
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= tol * scale,
            "index {i}: {g} against {w} (tolerance {tol} of {scale})"
        );
    }
}

#[test]
fn periodogram_matches_a_naive_dft() {
    let mut rng = Rng(0x5eed);
    for n in 1..40usize {
        let x = rng.signal(n);
        for nfft in [n, n + 3, n.div_ceil(2)] {
            let seg = n.min(nfft);
            let window: Vec<f64> = (0..seg)
                .map(|j| 0.5 - 0.5 * (2.0 * PI * j as f64 / seg as f64).cos() + 0.1)
                .collect();
            for (detrend, scaling) in [
                (Detrend::None, Scaling::Density),
                (Detrend::Constant, Scaling::Spectrum),
            ] {
                let options = PeriodogramOptions {
                    fs: 3.0,
                    window: Some(&window),
                    detrend,
                    scaling,
                    nfft: Some(nfft),
                };
                let got = periodogram(&x, n, &options).unwrap();
                let mean = if detrend == Detrend::Constant {
                    x[..seg].iter().sum::<f64>() / seg as f64
                } else {
                    0.0
                };
                let mut padded = vec![Complex64::new(0.0, 0.0); nfft];
                for j in 0..seg {
                    padded[j] = Complex64::new((x[j] - mean) * window[j], 0.0);
                }
                let spectrum = naive_dft(&padded, -1.0);
                let scale = match scaling {
                    Scaling::Density => 1.0 / (3.0 * window.iter().map(|w| w * w).sum::<f64>()),
                    Scaling::Spectrum => 1.0 / window.iter().sum::<f64>().powi(2),
                };
                let want: Vec<f64> = (0..=nfft / 2)
                    .map(|k| {
                        let edge = k == 0 || (nfft % 2 == 0 && k == nfft / 2);
                        spectrum[k].norm_sqr() * scale * if edge { 1.0 } else { 2.0 }
                    })
                    .collect();
                close(&got, &want, 1e-12);
            }
        }
    }
}

#[test]
fn linear_detrend_removes_a_line_exactly() {
    let n = 1001;
    let x: Vec<f64> = (0..n).map(|j| 3.0 - 0.25 * j as f64).collect();
    let options = PeriodogramOptions {
        fs: 1.0,
        window: None,
        detrend: Detrend::Linear,
        scaling: Scaling::Spectrum,
        nfft: None,
    };
    let s = periodogram(&x, n, &options).unwrap();
    assert!(max_abs(&s) < 1e-24, "{}", max_abs(&s));
}

/// The power cepstrum by an O(n^2) DFT, as docs/theory.md section 5 defines it.
fn naive_power_cepstrum(x: &[f64], options: &PowerCepstrumOptions) -> Vec<f64> {
    let n = x.len();
    let skip_dc = options.detrend == Detrend::Constant;
    let mean = if skip_dc { x.iter().sum::<f64>() / n as f64 } else { 0.0 };
    let centred: Vec<f64> = x.iter().map(|v| v - mean).collect();
    let spectrum = naive_dft(&real(&centred), -1.0);
    let factor = match options.scaling {
        Scaling::Density => 1.0 / (options.fs * n as f64),
        Scaling::Spectrum => 1.0 / (n as f64 * n as f64),
    };
    let first = usize::from(skip_dc);
    let peak = spectrum[first..].iter().map(|z| z.norm_sqr()).fold(0.0, f64::max);
    let mut log: Vec<Complex64> = spectrum
        .iter()
        .map(|z| Complex64::new((z.norm_sqr().max(peak * options.floor) * factor).ln(), 0.0))
        .collect();
    if skip_dc {
        log[0] = log[1];
    }
    naive_dft(&log, 1.0).iter().map(|z| z.re / n as f64).collect()
}

#[test]
fn power_cepstrum_matches_a_naive_dft_and_excludes_dc() {
    let mut rng = Rng(42);
    for n in 2..48usize {
        let x = rng.signal(n);
        let options = PowerCepstrumOptions {
            fs: 2.0,
            window: None,
            detrend: Detrend::Constant,
            scaling: Scaling::Density,
            floor: POWER_FLOOR,
        };
        let got = cepstrum::power_cepstrum(&x, n, &options, 1).unwrap();
        close(&got, &naive_power_cepstrum(&x, &options), 1e-11);
        // Lengths divisible by 4 take the radix-2 split; no detrend keeps the DC bin.
        let options = PowerCepstrumOptions {
            detrend: Detrend::None,
            scaling: Scaling::Spectrum,
            floor: 1e-3,
            ..options
        };
        let got = cepstrum::power_cepstrum(&x, n, &options, 1).unwrap();
        close(&got, &naive_power_cepstrum(&x, &options), 1e-11);
    }
}

#[test]
fn the_split_cepstrum_on_two_threads_matches_a_naive_dft_and_one_thread() {
    // Below the length at which the public function starts threads, so the split itself is
    // called; m = 1023 is odd, so the butterfly's halves differ in length.
    use super::cepstrum::LogRule;
    use super::radix2_split::{power_cepstrum_row, Plans, Twiddles};
    let mut rng = Rng(7);
    for n in [4 * 1023, 4096] {
        let x = rng.signal(n);
        let options = PowerCepstrumOptions {
            fs: 1.0,
            window: None,
            detrend: Detrend::Constant,
            scaling: Scaling::Spectrum,
            floor: POWER_FLOOR,
        };
        let want = naive_power_cepstrum(&x, &options);
        let (forward, inverse) = (plans::forward(n / 4).unwrap(), plans::inverse(n / 4).unwrap());
        let twiddles = Twiddles::new(n);
        let split = Plans {
            forward: forward.as_ref(),
            inverse: inverse.as_ref(),
            twiddles: &twiddles,
        };
        let rule = LogRule {
            ln_scale: -2.0 * (n as f64).ln(),
            skip_dc: true,
            floor: POWER_FLOOR,
        };
        let mean = x.iter().sum::<f64>() / n as f64;
        let run = |parallel: bool| {
            let mut row = x.clone();
            let mut work = vec![Complex64::new(0.0, 0.0); n / 2 + 1];
            power_cepstrum_row(&mut row, mean, &mut work, &split, &rule, parallel).unwrap();
            row
        };
        let (one, two) = (run(false), run(true));
        close(&two, &want, 1e-12);
        assert_eq!(one, two, "n = {n}: one thread and two differ");
    }
}

#[test]
fn long_power_cepstra_are_the_same_on_one_thread_and_two() {
    let mut rng = Rng(3);
    let n = 1 << 17;
    let x = rng.signal(3 * n);
    let options = PowerCepstrumOptions {
        fs: 1.0,
        window: None,
        detrend: Detrend::Linear,
        scaling: Scaling::Density,
        floor: POWER_FLOOR,
    };
    let one = cepstrum::power_cepstrum(&x, n, &options, 1).unwrap();
    let two = cepstrum::power_cepstrum(&x, n, &options, 2).unwrap();
    assert_eq!(one, two);
    // Each row is the cepstrum of its own signal.
    let second = cepstrum::power_cepstrum(&x[n..2 * n], n, &options, 2).unwrap();
    assert_eq!(&two[n..2 * n], &second[..]);
}

#[test]
fn single_echo_has_the_closed_form_cepstra() {
    // x = delta_0 + a delta_N: ln(1 + a z^-N) = sum_m (-1)^(m+1) a^m / m z^-mN, so the
    // complex cepstrum is (-1)^(m+1) a^m / m at mN, the power cepstrum that at +-mN, the real
    // cepstrum half of it (aliasing is a^(n/N), far below rounding).
    let (n, lag, a) = (1024usize, 8usize, 0.5f64);
    let mut x = vec![0.0; n];
    x[0] = 1.0;
    x[lag] = a;
    let coefficient = |j: usize| -> f64 {
        if j % lag != 0 || j == 0 {
            return 0.0;
        }
        let m = (j / lag) as i32;
        -(-a).powi(m) / m as f64
    };
    let options = PowerCepstrumOptions {
        fs: 1.0,
        window: None,
        detrend: Detrend::None,
        scaling: Scaling::Spectrum,
        floor: POWER_FLOOR,
    };
    let power = cepstrum::power_cepstrum(&x, n, &options, 1).unwrap();
    let rceps = cepstrum::real_cepstrum(&x, n, n, AMPLITUDE_FLOOR).unwrap();
    let (cceps, nd) = cepstrum::complex_cepstrum(&x, n, n, AMPLITUDE_FLOOR).unwrap();
    assert_eq!(nd, vec![0]);
    // The spectrum scaling 1 / n^2 only moves c_0, by its logarithm.
    assert!((power[0] + 2.0 * (n as f64).ln()).abs() < 1e-12);
    for j in 1..n {
        let even = coefficient(j) + coefficient(n - j);
        assert!((power[j] - even).abs() < 1e-13, "power cepstrum at {j}");
        assert!((rceps[j] - even / 2.0).abs() < 1e-13, "real cepstrum at {j}");
        assert!((cceps[j] - coefficient(j)).abs() < 1e-13, "complex cepstrum at {j}");
    }
}

#[test]
fn complex_cepstrum_round_trips_every_length_to_1000() {
    let mut rng = Rng(7);
    for n in 1..=1000usize {
        let mut x = rng.signal(n);
        x[0] += 0.5; // most signals with a positive sum; the sign case is tested below
        let sign = if x.iter().sum::<f64>() < 0.0 { -1.0 } else { 1.0 };
        let (c, nd) = cepstrum::complex_cepstrum(&x, n, n, AMPLITUDE_FLOOR).unwrap();
        let back = cepstrum::inverse_complex_cepstrum(&c, n, &nd).unwrap();
        let want: Vec<f64> = x.iter().map(|v| sign * v).collect();
        close(&back, &want, 1e-11);
    }
}

#[test]
fn complex_cepstrum_round_trips_a_large_prime_and_a_delayed_pulse() {
    let mut rng = Rng(99);
    let n = 100_003; // prime: Rader / Bluestein inside RustFFT
    let x: Vec<f64> = rng.signal(n).iter().map(|v| v + 0.01).collect();
    let (c, nd) = cepstrum::complex_cepstrum(&x, n, n, AMPLITUDE_FLOOR).unwrap();
    let back = cepstrum::inverse_complex_cepstrum(&c, n, &nd).unwrap();
    close(&back, &x, 1e-10);
    // A pulse delayed by d samples is the delay alone: nd = d and a zero cepstrum.
    for n in [9usize, 10] {
        let mut x = vec![0.0; n];
        x[3] = 2.0;
        let (c, nd) = cepstrum::complex_cepstrum(&x, n, n, AMPLITUDE_FLOOR).unwrap();
        assert_eq!(nd, vec![-3]); // MATLAB: the delay added to x, here an advance of 3
        assert!(max_abs(&c[1..]) < 1e-14, "{:?}", c);
        assert!((c[0] - 2f64.ln()).abs() < 1e-14);
    }
}

#[test]
fn negative_sum_gives_the_cepstrum_of_minus_x() {
    let mut rng = Rng(3);
    for n in [5usize, 64, 101] {
        let x: Vec<f64> = rng.signal(n).iter().map(|v| v - 0.6).collect();
        let minus: Vec<f64> = x.iter().map(|v| -v).collect();
        let (c, nd) = cepstrum::complex_cepstrum(&x, n, n, AMPLITUDE_FLOOR).unwrap();
        let (c_minus, nd_minus) = cepstrum::complex_cepstrum(&minus, n, n, AMPLITUDE_FLOOR).unwrap();
        assert_eq!(nd, nd_minus);
        close(&c, &c_minus, 1e-15);
    }
}

#[test]
fn unedited_cepstral_edit_returns_the_signal() {
    let mut rng = Rng(11);
    for n in (1..=1000usize).step_by(7).chain([65_537]) {
        let mut x = rng.signal(n);
        if n > 2 {
            x[n / 2] = 0.0;
        }
        let back = cepstrum::cepstral_edit(&x, n, 1.0, &[], None, AMPLITUDE_FLOOR).unwrap();
        close(&back, &x, 1e-11);
    }
}

#[test]
fn lifter_zeroes_both_halves_of_each_rahmonic() {
    let n = 100;
    let mut c = vec![1.0; 2 * n];
    let band = Band {
        period: 10.0,
        count: 3,
        width: 2.0,
    };
    cepstrum::lifter(&mut c, n, 1.0, &[band], None).unwrap();
    for row in c.chunks(n) {
        let zeroed: Vec<usize> = (0..n).filter(|&j| row[j] == 0.0).collect();
        assert_eq!(
            zeroed,
            vec![9, 10, 11, 19, 20, 21, 29, 30, 31, 69, 70, 71, 79, 80, 81, 89, 90, 91]
        );
    }
    // A zero width still removes the nearest coefficient; a short-pass lifter keeps the start.
    let mut c = vec![1.0; n];
    cepstrum::lifter(
        &mut c,
        n,
        0.5,
        &[Band {
            period: 3.1,
            count: 1,
            width: 0.0,
        }],
        Some(20.0),
    )
    .unwrap();
    let zeroed: Vec<usize> = (0..n).filter(|&j| c[j] == 0.0).collect();
    assert_eq!(
        zeroed,
        vec![6, 41, 42, 43, 44, 45, 46, 47, 48, 49, 50, 51, 52, 53, 54, 55, 56, 57, 58, 59, 94]
    );
}

#[test]
fn zoom_matches_a_direct_sum() {
    let mut rng = Rng(5);
    for (n, m, endpoint) in [
        (1usize, 1usize, false),
        (37, 11, false),
        (128, 300, true),
        (1000, 64, false),
    ] {
        let x = rng.signal(n);
        let (fs, f_lo, f_hi) = (200.0, 17.3, 61.9);
        let got = zoom_fft(
            &x,
            n,
            &ZoomOptions {
                fs,
                f_lo,
                f_hi,
                m,
                endpoint,
            },
        )
        .unwrap();
        let step = (f_hi - f_lo) / if endpoint { (m - 1) as f64 } else { m as f64 };
        let scale = x.iter().map(|v| v.abs()).sum::<f64>();
        for (k, z) in got.iter().enumerate() {
            let f = f_lo + k as f64 * step;
            let want: Complex64 = x
                .iter()
                .enumerate()
                .map(|(j, v)| Complex64::from_polar(*v, -2.0 * PI * f * j as f64 / fs))
                .sum();
            assert!((z - want).norm() < 1e-11 * scale, "n {n} bin {k}: {z} against {want}");
        }
    }
}

#[test]
fn bad_input_is_an_error_naming_the_parameter() {
    let name = |r: Result<Vec<f64>, GearError>| match r {
        Err(GearError::InvalidArgument { name, .. }) => name,
        other => panic!("expected InvalidArgument, got {other:?}"),
    };
    let p = PeriodogramOptions {
        fs: 1.0,
        window: None,
        detrend: Detrend::Constant,
        scaling: Scaling::Density,
        nfft: None,
    };
    assert_eq!(name(periodogram(&[1.0, f64::NAN], 2, &p)), "x");
    assert_eq!(name(periodogram(&[], 0, &p)), "x");
    assert_eq!(name(periodogram(&[1.0, 2.0, 3.0], 2, &p)), "x");
    assert_eq!(
        name(periodogram(
            &[1.0, 2.0],
            2,
            &PeriodogramOptions {
                window: Some(&[1.0]),
                ..p
            }
        )),
        "window"
    );
    assert_eq!(
        name(periodogram(&[1.0, 2.0], 2, &PeriodogramOptions { fs: -1.0, ..p })),
        "fs"
    );
    assert_eq!(
        name(periodogram(&[1.0, 2.0], 2, &PeriodogramOptions { nfft: Some(0), ..p })),
        "nfft"
    );
    let c = PowerCepstrumOptions {
        fs: 1.0,
        window: None,
        detrend: Detrend::Constant,
        scaling: Scaling::Density,
        floor: POWER_FLOOR,
    };
    assert_eq!(name(cepstrum::power_cepstrum(&[4.0; 16], 16, &c, 1)), "x");
    assert_eq!(name(cepstrum::power_cepstrum(&[4.0], 1, &c, 1)), "x");
    assert_eq!(name(cepstrum::power_cepstrum(&[1.0, f64::INFINITY], 2, &c, 1)), "x");
    // In place, for lengths divisible by 4 with the mean removed, the values are checked by
    // the sum that gives the mean: any value not finite, and finite values whose sum is not.
    let in_place = |x: &[f64]| {
        let (mut x, mut work) = (x.to_vec(), vec![Complex64::new(0.0, 0.0); 5]);
        cepstrum::power_cepstrum_in_place(&mut x, 8, &c, &mut work, 1).map(|()| x)
    };
    let (inf, nan) = (f64::INFINITY, f64::NAN);
    let cases = [
        ([nan, 1.0], "got NaN at index 6"),
        ([inf, 1.0], "got inf at index 6"),
        ([inf, -inf], "got inf at index 6"),
        ([f64::MAX, f64::MAX], "overflows"),
    ];
    for (bad, says) in cases {
        let x = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, bad[0], bad[1]];
        match in_place(&x) {
            Err(GearError::InvalidArgument { name, expected }) => {
                assert!(name == "x" && expected.contains(says), "{bad:?}: {name}: {expected}")
            }
            other => panic!("{bad:?}: expected InvalidArgument, got {other:?}"),
        }
    }
    assert!(in_place(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 9.0]).is_ok());
    assert_eq!(
        name(cepstrum::power_cepstrum(
            &[1.0, 2.0],
            2,
            &PowerCepstrumOptions { floor: 0.0, ..c },
            1
        )),
        "floor"
    );
    assert_eq!(
        name(cepstrum::power_cepstrum(&[1.0, 2.0, 3.0, 5.0], 4, &c, 0)),
        "threads"
    );
    assert_eq!(name(cepstrum::real_cepstrum(&[0.0; 8], 8, 8, AMPLITUDE_FLOOR)), "x");
    assert_eq!(name(cepstrum::inverse_complex_cepstrum(&[1.0; 4], 4, &[0, 0])), "nd");
    assert_eq!(name(cepstrum::inverse_complex_cepstrum(&[800.0; 4], 4, &[0])), "c");
    let z = ZoomOptions {
        fs: 1.0,
        f_lo: 0.3,
        f_hi: 0.2,
        m: 4,
        endpoint: false,
    };
    assert!(matches!(zoom_fft(&[1.0; 8], 8, &z), Err(GearError::InvalidArgument { ref name, .. }) if name == "f_lo"));
    let z = ZoomOptions {
        f_lo: 0.1,
        endpoint: true,
        m: 1,
        ..z
    };
    assert!(matches!(zoom_fft(&[1.0; 8], 8, &z), Err(GearError::InvalidArgument { ref name, .. }) if name == "n"));
}

#[test]
fn a_plan_of_no_points_is_refused() {
    assert!(plans::real_forward(0).is_err());
}

/// The partial sums cover every value once, whatever the length (integers, so that every
/// order of summation gives the exact sum).
#[test]
fn sum_adds_every_value_once() {
    for len in 0..40usize {
        let x: Vec<f64> = (0..len).map(|i| (i * i % 13) as f64 - 6.0).collect();
        let exact: i64 = (0..len as i64).map(|i| i * i % 13 - 6).sum();
        assert_eq!(super::sum(&x), exact as f64, "length {len}");
    }
}

#[test]
fn quefrencies_are_the_sample_index_divided_by_fs() {
    for n in [0, 1, 3, 4, 5, 1001] {
        for fs in [1.0, 3.0, 20_000.0, 0.1] {
            let mut tau = vec![f64::NAN; n];
            cepstrum::quefrencies(&mut tau, fs);
            for (j, t) in tau.iter().enumerate() {
                assert_eq!(t.to_bits(), (j as f64 / fs).to_bits(), "n {n}, fs {fs}, j {j}");
            }
        }
    }
    // A delay of a whole number of samples reads exactly: 2000 samples at 20 kHz are 0.1 s.
    let mut tau = vec![0.0; 2001];
    cepstrum::quefrencies(&mut tau, 20_000.0);
    assert_eq!(tau[2000], 0.1);
}
