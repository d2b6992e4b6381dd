//! Welch's estimate and the cepstrum of a spectrum against naive references: an O(n^2) DFT
//! per segment, a sort for the median, a normal-equations line fit, fixed seeds.

use std::f64::consts::PI;

use rustfft::num_complex::Complex64;

use super::cepstrum::power_cepstrum_of_spectrum;
use super::welch::{welch, Average, WelchOptions, WelchState};
use super::{Detrend, Scaling};
use crate::error::GearError;

/// xorshift64*, as in the other spectral tests.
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
    fn below(&mut self, n: usize) -> usize {
        ((self.uniform() + 1.0) / 2.0 * n as f64) as usize % n
    }
}

fn naive_power(x: &[f64], nfft: usize) -> Vec<f64> {
    (0..=nfft / 2)
        .map(|k| {
            x.iter()
                .enumerate()
                .map(|(j, &v)| v * Complex64::from_polar(1.0, -2.0 * PI * ((j * k) % nfft) as f64 / nfft as f64))
                .sum::<Complex64>()
                .norm_sqr()
        })
        .collect()
}

/// The segment less its trend, fitted by the normal equations in the raw abscissa j.
fn naive_detrend(x: &[f64], detrend: Detrend) -> Vec<f64> {
    let n = x.len() as f64;
    match detrend {
        Detrend::None => x.to_vec(),
        Detrend::Constant => {
            let mean = x.iter().sum::<f64>() / n;
            x.iter().map(|v| v - mean).collect()
        }
        Detrend::Linear => {
            let (mut st, mut stt, mut sy, mut sty) = (0.0, 0.0, 0.0, 0.0);
            for (j, &v) in x.iter().enumerate() {
                let t = j as f64;
                st += t;
                stt += t * t;
                sy += v;
                sty += t * v;
            }
            let det = n * stt - st * st;
            let slope = if det > 0.0 { (n * sty - st * sy) / det } else { 0.0 };
            let intercept = (sy - slope * st) / n;
            x.iter()
                .enumerate()
                .map(|(j, v)| v - intercept - slope * j as f64)
                .collect()
        }
    }
}

fn naive_welch(x: &[f64], o: &WelchOptions) -> Vec<f64> {
    let nfft = o.nfft.unwrap_or(o.nperseg);
    let ones = vec![1.0; o.nperseg];
    let w = o.window.unwrap_or(&ones);
    let scale = match o.scaling {
        Scaling::Density => 1.0 / (o.fs * w.iter().map(|v| v * v).sum::<f64>()),
        Scaling::Spectrum => 1.0 / w.iter().sum::<f64>().powi(2),
    };
    let mut segments: Vec<Vec<f64>> = Vec::new();
    let mut start = 0;
    while start + o.nperseg <= x.len() {
        let seg: Vec<f64> = naive_detrend(&x[start..start + o.nperseg], o.detrend)
            .iter()
            .zip(w)
            .map(|(v, w)| v * w)
            .collect();
        let p = naive_power(&seg, nfft);
        segments.push(
            p.iter()
                .enumerate()
                .map(|(k, v)| {
                    let edge = k == 0 || (nfft % 2 == 0 && k == nfft / 2);
                    v * scale * if edge { 1.0 } else { 2.0 }
                })
                .collect(),
        );
        start += o.nperseg - o.noverlap;
    }
    let m = segments.len();
    (0..=nfft / 2)
        .map(|k| match o.average {
            Average::Mean => segments.iter().map(|s| s[k]).sum::<f64>() / m as f64,
            Average::Median => {
                let mut column: Vec<f64> = segments.iter().map(|s| s[k]).collect();
                column.sort_by(f64::total_cmp);
                let median = if m % 2 == 1 {
                    column[m / 2]
                } else {
                    (column[m / 2 - 1] + column[m / 2]) / 2.0
                };
                // scipy's _median_bias, summed as written there.
                let bias = 1.0
                    + (1..=(m - 1) / 2)
                        .map(|i| 1.0 / (2.0 * i as f64 + 1.0) - 1.0 / (2.0 * i as f64))
                        .sum::<f64>();
                median / bias
            }
        })
        .collect()
}

fn close(got: &[f64], want: &[f64], tol: f64) {
    assert_eq!(got.len(), want.len());
    let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!((g - w).abs() <= tol * scale, "bin {i}: {g} against {w}");
    }
}

fn hann(n: usize) -> Vec<f64> {
    (0..n)
        .map(|j| 0.5 - 0.5 * (2.0 * PI * j as f64 / n as f64).cos())
        .collect()
}

#[test]
fn welch_matches_a_naive_average_of_naive_periodograms() {
    let mut rng = Rng(0x3e1c4);
    for nperseg in [1usize, 2, 7, 16, 33] {
        for noverlap in [0, nperseg / 2, nperseg - 1] {
            for nfft in [nperseg, nperseg + 5] {
                let n = nperseg + rng.below(4 * nperseg + 3);
                let x = rng.signal(2 * n);
                let window = hann(nperseg);
                for (window, detrend, scaling, average) in [
                    (Some(&window[..]), Detrend::Constant, Scaling::Density, Average::Mean),
                    (None, Detrend::Linear, Scaling::Spectrum, Average::Median),
                    (Some(&window[..]), Detrend::None, Scaling::Spectrum, Average::Median),
                    (None, Detrend::None, Scaling::Density, Average::Mean),
                ] {
                    if window.is_some() && nperseg == 1 {
                        continue; // the periodic Hann of one sample is zero: no normalisation
                    }
                    let options = WelchOptions {
                        fs: 2.5,
                        nperseg,
                        noverlap,
                        nfft: Some(nfft),
                        window,
                        detrend,
                        scaling,
                        average,
                    };
                    let got = welch(&x, n, &options).unwrap();
                    let bins = nfft / 2 + 1;
                    for (row, signal) in got.chunks_exact(bins).zip(x.chunks_exact(n)) {
                        close(row, &naive_welch(signal, &options), 1e-12);
                    }
                }
            }
        }
    }
}

#[test]
fn chunks_of_any_length_give_the_one_shot_estimate_to_the_bit() {
    let mut rng = Rng(0xc4a2);
    let x = rng.signal(5000);
    let window = hann(256);
    for average in [Average::Mean, Average::Median] {
        let options = WelchOptions {
            fs: 1e3,
            nperseg: 256,
            noverlap: 100,
            nfft: None,
            window: Some(&window),
            detrend: Detrend::Constant,
            scaling: Scaling::Density,
            average,
        };
        let whole = welch(&x, x.len(), &options).unwrap();
        let mut state = WelchState::new(&options).unwrap();
        let mut start = 0;
        while start < x.len() {
            // Chunks from empty to longer than several segments.
            let len = rng.below(900).min(x.len() - start);
            state.update(&x[start..start + len]).unwrap();
            start += len;
        }
        assert_eq!(state.segments(), (5000 - 100) / 156);
        let chunked = state.estimate().unwrap();
        assert!(whole.iter().zip(&chunked).all(|(a, b)| a.to_bits() == b.to_bits()));
    }
}

#[test]
fn a_sine_reads_its_power_and_white_noise_its_variance_over_the_band() {
    // Spectrum scaling: a sine of amplitude A on a bin reads A^2 / 2 there.
    let (fs, n) = (1000.0, 200);
    let x: Vec<f64> = (0..4000)
        .map(|j| 3.0 * (2.0 * PI * 50.0 * j as f64 / fs).sin())
        .collect();
    let window = hann(n);
    let mut options = WelchOptions {
        fs,
        nperseg: n,
        noverlap: n / 2,
        nfft: None,
        window: Some(&window),
        detrend: Detrend::Constant,
        scaling: Scaling::Spectrum,
        average: Average::Mean,
    };
    let s = welch(&x, x.len(), &options).unwrap();
    assert!((s[10] - 4.5).abs() < 1e-12 * 4.5, "{}", s[10]);
    // Density scaling integrates to the variance: sum P df = A^2 / 2 (Parseval, Hann window).
    options.scaling = Scaling::Density;
    let p = welch(&x, x.len(), &options).unwrap();
    let total: f64 = p.iter().sum::<f64>() * fs / n as f64;
    assert!((total - 4.5).abs() < 1e-9, "{total}");
}

#[test]
fn before_a_whole_segment_the_estimate_is_zero_and_bad_settings_are_errors() {
    let options = WelchOptions {
        fs: 1.0,
        nperseg: 8,
        noverlap: 4,
        nfft: None,
        window: None,
        detrend: Detrend::Constant,
        scaling: Scaling::Density,
        average: Average::Mean,
    };
    let mut state = WelchState::new(&options).unwrap();
    state.update(&[1.0; 7]).unwrap();
    assert_eq!(state.segments(), 0);
    assert_eq!(state.estimate().unwrap(), vec![0.0; 5]);
    let name = |e: GearError| match e {
        GearError::InvalidArgument { name, .. } => name,
        other => panic!("{other:?}"),
    };
    assert_eq!(name(state.update(&[f64::NAN]).err().unwrap()), "x");
    let bad = |o: WelchOptions| name(WelchState::new(&o).err().unwrap());
    assert_eq!(bad(WelchOptions { noverlap: 8, ..options }), "noverlap");
    assert_eq!(
        bad(WelchOptions {
            nperseg: 0,
            noverlap: 0,
            ..options
        }),
        "nperseg"
    );
    assert_eq!(
        bad(WelchOptions {
            nfft: Some(7),
            ..options
        }),
        "nfft"
    );
    assert_eq!(bad(WelchOptions { fs: 0.0, ..options }), "fs");
    assert_eq!(
        bad(WelchOptions {
            window: Some(&[1.0; 3]),
            ..options
        }),
        "window"
    );
    assert_eq!(name(welch(&[0.0; 7], 7, &options).err().unwrap()), "x");
}

#[test]
fn the_cepstrum_of_a_spectrum_is_the_inverse_dft_of_its_two_sided_log() {
    let mut rng = Rng(0x7a11);
    for nfft in [2usize, 9, 64, 65] {
        let pxx: Vec<f64> = (0..=nfft / 2).map(|_| rng.uniform().abs() + 1e-3).collect();
        let got = power_cepstrum_of_spectrum(&pxx, nfft, 1e-16).unwrap();
        // The two-sided spectrum on the whole circle, DC taking bin 1's value.
        let two_sided: Vec<f64> = (0..nfft)
            .map(|k| {
                let k = k.min(nfft - k).max(1);
                let paired = !(nfft % 2 == 0 && k == nfft / 2);
                pxx[k] / if paired { 2.0 } else { 1.0 }
            })
            .collect();
        let want: Vec<f64> = (0..nfft)
            .map(|j| {
                two_sided
                    .iter()
                    .enumerate()
                    .map(|(k, s)| s.ln() * (2.0 * PI * ((j * k) % nfft) as f64 / nfft as f64).cos())
                    .sum::<f64>()
                    / nfft as f64
            })
            .collect();
        close(&got, &want, 1e-12);
    }
    // The floor, relative to the peak: a zero bin reads as floor * peak.
    let c = power_cepstrum_of_spectrum(&[0.0, 2.0, 0.0, 1.0], 6, 1e-4).unwrap();
    let logs = [
        1.0f64.ln(),
        1.0f64.ln(),
        1e-4f64.ln(),
        1.0f64.ln(),
        1e-4f64.ln(),
        1.0f64.ln(),
    ];
    assert!((c[0] - logs.iter().sum::<f64>() / 6.0).abs() < 1e-12);
    assert_eq!(power_cepstrum_of_spectrum(&[0.0; 5], 8, 1e-16).unwrap(), vec![0.0; 8]);
    assert!(power_cepstrum_of_spectrum(&[1.0; 4], 8, 1e-16).is_err());
    assert!(power_cepstrum_of_spectrum(&[1.0, -1.0, 1.0], 4, 1e-16).is_err());
}
