//! The power cepstrum of `n = 4m` samples through complex transforms of `m` points, two at a
//! time on two threads.
//!
//! RustFFT runs one transform on one thread, and realfft turns a real transform of n points
//! into a complex one of n/2. One more radix-2 step, done here, splits each of the cepstrum's
//! two transforms into two independent ones of m = n/4 points, which run at once; a transform
//! of m points also fits the caches better (one complex transform of 2^19 points 3.4 ms, two of
//! 2^18 points 1.3 ms each in series and 1.55 ms together on two threads, on the 2-core EPYC of
//! the README's table). With `w = exp(-2 pi i / n)` and `W = w^2`:
//!
//! ```text
//! forward   z_p = x_2p + i x_2p+1 (p < 2m);  E = FFT_m(z_2r),  O = FFT_m(z_2r+1)
//!           Z_k = E_k + W^k O_k,  Z_k+m = E_k - W^k O_k                         (k < m)
//!           X_k = (Z_k + conj Z_2m-k) / 2 - (i / 2) w^k (Z_k - conj Z_2m-k)     (k <= 2m)
//! inverse   L real and even (L_n-k = L_k), c_j = sum_k L_k w^-jk:
//!           Z'_k = (L_k + L_2m-k) + i conj(w^k) (L_k - L_2m-k)                  (k < 2m)
//!           E' = IFFT_m(Z'_2r),  O' = IFFT_m(Z'_2r+1)
//!           c_2p + i c_2p+1 = E'_p + W^-p O'_p,  c_2(p+m) + i c_2(p+m)+1 = E'_p - W^-p O'_p
//! ```
//!
//! Bins k and 2m - k have the same parity and need each other only, so the spectrum and the
//! log spectrum are split between the threads by parity: the even thread computes the even
//! bins and builds `Z'_2r`, the odd thread the odd ones; they meet for the peak of S (the
//! floor) and the DC bin's neighbour. Each result is computed by the same operations whether
//! one thread or two run them, so the two give the same numbers bit for bit.

use std::f64::consts::TAU;

use rustfft::num_complex::Complex64;
use rustfft::Fft;

use super::cepstrum::{floor_level, LogRule};
use crate::error::{GearError, Result};

/// `w^k = exp(-2 pi i k / n)` for `0 <= k <= n / 2`, as the product of two short tables
/// (`coarse[k >> bits] * fine[k & mask]`, about `2 sqrt(n / 2)` values): a full table would be
/// as large as the signal and its reads would compete with the data's for memory bandwidth.
#[derive(Debug)]
pub struct Twiddles {
    bits: u32,
    fine: Vec<Complex64>,
    coarse: Vec<Complex64>,
}

impl Twiddles {
    pub fn new(n: usize) -> Twiddles {
        let half = n / 2;
        let bits = (usize::BITS - half.leading_zeros()).div_ceil(2);
        let root = |k: usize| {
            let (sin, cos) = (-TAU * (k as f64 / n as f64)).sin_cos();
            Complex64::new(cos, sin)
        };
        Twiddles {
            bits,
            fine: (0..1usize << bits).map(root).collect(),
            coarse: (0..=half >> bits).map(|i| root(i << bits)).collect(),
        }
    }

    #[inline(always)]
    fn at(&self, k: usize) -> Complex64 {
        self.coarse[k >> self.bits] * self.fine[k & ((1 << self.bits) - 1)]
    }
}

/// The plans and twiddles of one length `n = 4m`.
pub(crate) struct Plans<'a> {
    pub forward: &'a dyn Fft<f64>,
    pub inverse: &'a dyn Fft<f64>,
    pub twiddles: &'a Twiddles,
}

/// Run `a` and `b`, on two threads if `parallel`. A panic in either is resumed here.
fn both<A: Send, B>(parallel: bool, a: impl FnOnce() -> A + Send, b: impl FnOnce() -> B) -> (A, B) {
    if !parallel {
        return (a(), b());
    }
    std::thread::scope(|scope| {
        let first = scope.spawn(a);
        let second = b();
        let first = first.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        (first, second)
    })
}

/// A float64 buffer seen as complex numbers, pairs of consecutive values.
fn as_complex(values: &mut [f64]) -> &mut [Complex64] {
    // SAFETY: Complex64 is `#[repr(C)]` with two f64 fields (num-complex documents the layout
    // as that of `[f64; 2]`), so it has f64's alignment and two values' size; the new slice
    // covers whole pairs of the old one and borrows it mutably for its lifetime.
    unsafe { std::slice::from_raw_parts_mut(values.as_mut_ptr().cast::<Complex64>(), values.len() / 2) }
}

/// A complex buffer seen as float64 values, real and imaginary parts in turn.
fn as_reals(values: &mut [Complex64]) -> &mut [f64] {
    // SAFETY: as in `as_complex`, the other way round.
    unsafe { std::slice::from_raw_parts_mut(values.as_mut_ptr().cast::<f64>(), values.len() * 2) }
}

/// The power cepstrum `c = IDFT{ln S}` of one prepared (detrended, windowed) signal `row` of
/// `n = 4m` samples less `offset` (the mean, when only that is removed), in place; `work`
/// holds at least `n / 2 + 1` bins. `parallel` runs the two halves of every pass on two
/// threads.
pub(crate) fn power_cepstrum_row(
    row: &mut [f64],
    offset: f64,
    work: &mut [Complex64],
    plans: &Plans,
    rule: &LogRule,
    parallel: bool,
) -> Result<()> {
    let n = row.len();
    let m = n / 4;
    if n % 4 != 0 || m == 0 || work.len() < 2 * m + 1 || plans.forward.len() != m || plans.inverse.len() != m {
        return Err(GearError::Solver(format!(
            "internal error: split transform of {n} points with plans of {} and {} and {} bins (please report it)",
            plans.forward.len(),
            plans.inverse.len(),
            work.len()
        )));
    }
    let tw = plans.twiddles;
    let z = as_complex(row); // 2m values

    // The signal's even and odd complex samples, less the offset, then their transforms E and
    // O, in z.
    {
        let (even, odd) = work[..2 * m].split_at_mut(m);
        let samples: &[Complex64] = z;
        let shift = Complex64::new(offset, offset);
        both(
            parallel,
            || gather(samples, 0, shift, even),
            || gather(samples, 1, shift, odd),
        );
        let (e, o) = z.split_at_mut(m);
        let forward = plans.forward;
        both(parallel, || transform(forward, even, e), || transform(forward, odd, o));
    }

    // S_k = |X_k|^2 by parity of k: even bins in s_even[k / 2] (m + 1 of them, k <= 2m),
    // odd bins in s_odd[k / 2] (m).
    let reals = as_reals(work);
    let (s_even, rest) = reals.split_at_mut(m + 1);
    let s_odd = &mut rest[..m];
    let (e, o): (&[Complex64], &[Complex64]) = z.split_at(m);
    let (peak_even, peak_odd) = both(
        parallel,
        || power_spectrum(0, e, o, tw, rule.skip_dc, s_even),
        || power_spectrum(1, e, o, tw, rule.skip_dc, s_odd),
    );
    let level = floor_level(peak_even.max(peak_odd), rule.floor)?;
    let dc = rule.skip_dc.then(|| rule.log(s_odd[0], level));

    // L in place of S, then Z'_k into z: even k in z[..m], odd k in z[m..]; then their
    // inverse transforms E' and O' into work, whose L is no longer needed.
    {
        let norm = 1.0 / n as f64;
        let (ze, zo) = z.split_at_mut(m);
        both(
            parallel,
            || inverse_input(0, s_even, rule, level, dc, norm, tw, ze),
            || inverse_input(1, s_odd, rule, level, None, norm, tw, zo),
        );
        let (even, odd) = work[..2 * m].split_at_mut(m);
        let inverse = plans.inverse;
        both(
            parallel,
            || transform(inverse, ze, even),
            || transform(inverse, zo, odd),
        );
    }

    // c_2p + i c_2p+1 = E'_p +- W^-p O'_p, the two halves of p < m on the two threads.
    let (e, o): (&[Complex64], &[Complex64]) = work[..2 * m].split_at(m);
    let (low, high) = z.split_at_mut(m);
    let half = m / 2;
    let (low_a, low_b) = low.split_at_mut(half);
    let (high_a, high_b) = high.split_at_mut(half);
    both(
        parallel,
        || butterfly(0, e, o, tw, low_a, high_a),
        || butterfly(half, e, o, tw, low_b, high_b),
    );
    Ok(())
}

/// `out[r] = samples[2 r + parity] - shift`.
fn gather(samples: &[Complex64], parity: usize, shift: Complex64, out: &mut [Complex64]) {
    for (v, pair) in out.iter_mut().zip(samples.chunks_exact(2)) {
        *v = pair[parity] - shift;
    }
}

fn transform(plan: &dyn Fft<f64>, input: &mut [Complex64], output: &mut [Complex64]) {
    // Zero for the lengths that matter (RustFFT's out-of-place radix kernels use the input as
    // scratch); Bluestein's and Rader's plans need some.
    let mut scratch = vec![Complex64::new(0.0, 0.0); plan.get_outofplace_scratch_len()];
    plan.process_outofplace_with_scratch(input, output, &mut scratch);
}

/// `S_k` and `S_2m-k` for the k of one parity up to m into `s[k / 2]` and `s[(2m - k) / 2]`,
/// from E (`e`) and O (`o`); returns the largest, the DC bin left out if `skip_dc`.
fn power_spectrum(parity: usize, e: &[Complex64], o: &[Complex64], tw: &Twiddles, skip_dc: bool, s: &mut [f64]) -> f64 {
    let m = e.len();
    // Z_k = E_k + W^k O_k (k < m) and Z_2m-k = E_m-k - W^(m-k) O_m-k = E_m-k + conj(W^k) O_m-k
    // (0 < k <= m); Z_2m = Z_0 and Z_m = E_0 - O_0.
    let bins = |k: usize, zk: Complex64, z_mirror: Complex64| {
        let zc = z_mirror.conj();
        let p = 0.5 * (zk + zc);
        let q = Complex64::new(0.5 * (zk.im - zc.im), -0.5 * (zk.re - zc.re)); // -i (zk - zc) / 2
        let wq = tw.at(k) * q;
        ((p + wq).norm_sqr(), (p - wq).norm_sqr())
    };
    let mut peak = 0.0f64;
    let mut record = |k: usize, (bin, mirror): (f64, f64)| {
        s[k / 2] = bin;
        s[(2 * m - k) / 2] = mirror;
        if (k > 0 || !skip_dc) && bin > peak {
            peak = bin;
        }
        if mirror > peak {
            peak = mirror;
        }
    };
    let mut k = parity;
    if k == 0 {
        record(0, bins(0, e[0] + o[0], e[0] + o[0]));
        k = 2;
    }
    while k < m {
        let w = tw.at(2 * k);
        let zk = e[k] + w * o[k];
        let z_mirror = e[m - k] + w.conj() * o[m - k];
        record(k, bins(k, zk, z_mirror));
        k += 2;
    }
    if k == m {
        let z = e[0] - o[0];
        record(m, bins(m, z, z));
    }
    peak
}

/// The log spectrum of one parity in place of `s` (its DC bin replaced by `dc` if given), then
/// `norm Z'_k` for those k into `out[k / 2]`.
#[allow(clippy::too_many_arguments)]
fn inverse_input(
    parity: usize,
    s: &mut [f64],
    rule: &LogRule,
    level: f64,
    dc: Option<f64>,
    norm: f64,
    tw: &Twiddles,
    out: &mut [Complex64],
) {
    s.iter_mut().for_each(|v| *v = rule.log(*v, level));
    if let Some(dc) = dc {
        s[0] = dc;
    }
    // With w^k = c + i s, D = L_k - L_2m-k and F = L_k + L_2m-k:
    // Z'_k = F + i conj(w^k) D = (F + s D) + i c D, Z'_2m-k = F + i w^k D = (F - s D) + i c D.
    let m = out.len();
    for k in (parity..=m).step_by(2) {
        let (l, mirror) = (s[k / 2], s[(2 * m - k) / 2]);
        let (sum, difference) = (norm * (l + mirror), norm * (l - mirror));
        let w = tw.at(k);
        out[k / 2] = Complex64::new(sum + w.im * difference, w.re * difference);
        // Z'_2m is not a bin (k = 0), and Z'_m is its own mirror.
        if k > 0 && 2 * k != 2 * m {
            out[(2 * m - k) / 2] = Complex64::new(sum - w.im * difference, w.re * difference);
        }
    }
}

/// `low[j] = E'_p + W^-p O'_p` and `high[j] = E'_p - W^-p O'_p` for `p = offset + j`.
fn butterfly(
    offset: usize,
    e: &[Complex64],
    o: &[Complex64],
    tw: &Twiddles,
    low: &mut [Complex64],
    high: &mut [Complex64],
) {
    for (j, (l, h)) in low.iter_mut().zip(high.iter_mut()).enumerate() {
        let p = offset + j;
        let t = tw.at(2 * p).conj() * o[p];
        *l = e[p] + t;
        *h = e[p] - t;
    }
}
