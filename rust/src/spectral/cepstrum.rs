//! Cepstra: the inverse DFT of a logarithm of a spectrum (natural log throughout).
//!
//! ```text
//! power cepstrum    c_j = (1/n) sum_k ln(S_k) exp(2 pi i j k / n)      S the two-sided periodogram
//! real cepstrum     c_j = (1/n) sum_k ln|X_k| exp(2 pi i j k / n)      MATLAB rceps
//! complex cepstrum  c_j = (1/n) sum_k (ln|X_k| + i phi_k) exp(...)     MATLAB cceps
//! ```
//!
//! `j / fs` is the quefrency in seconds. A periodic component of period T (a gear's rotation,
//! the mesh) puts a family of peaks ("rahmonics") at multiples of T.
//!
//! Logarithm floor: a bin below `floor` times the largest bin (of S for the power cepstrum, of
//! |X| for the others) is raised to that level, so that an exact zero (a sine on a bin, a
//! zero-padded pulse) gives a finite cepstrum; the bins that matter are untouched.
//!
//! Power cepstrum and the removed mean (docs/theory.md section 5): once the mean is removed (any
//! detrend), the DC bin of S is rounding noise (for `gearcore.simulate`'s 2 s record, density
//! scaling: ln S_0 = -95 against a median of -42) and would shift every coefficient by
//! (ln S_0 - ln S_1) / n; it takes the
//! value of its neighbour S_1 instead, so the result does not depend on rounding. The window
//! multiplies the signal before the transform, which changes every coefficient; the scaling
//! (density or spectrum, and fs) multiplies S by a constant, which only adds its logarithm to
//! c_0.
//!
//! Complex cepstrum: the phase is unwrapped (numpy's rule: jumps larger than pi are taken as
//! 2 pi wraps) and the linear phase 2 pi nd k / n of an `nd`-sample circular delay is removed,
//! `nd` being the winding number of the phase around the unit circle. For even n that is
//! MATLAB's `nd = round(phi_{n/2} / pi)`, and the results agree; for odd n MATLAB's rule
//! removes a phase that is not that of a whole delay, and its round trip is not exact, so the
//! winding number is used for every n. A signal with a negative sum has the phase pi at DC,
//! which no real cepstrum can carry: its cepstrum is that of -x and the inverse returns -x
//! (MATLAB's cceps cannot carry the sign either; its round trip fails on such signals).

use rustfft::num_complex::Complex64;

use super::plans::{self, try_complex_zeros};
use super::radix2_split;
use super::{check_batch, check_shape, check_window, finite_sum, prepare, scale_factor, Detrend, Scaling};
use crate::error::{check_finite, check_non_negative, check_positive, try_zeros, GearError, Result};

use std::f64::consts::{PI, TAU};

/// Default floor of the power cepstrum, a fraction of the largest bin of S: 160 dB below the
/// peak. Measured on `gearcore.simulate` (paper's case, 2 s at 20 kHz) the weakest bin of the
/// mean-removed spectrum is 10^-11.3 of the peak (healthy) and 10^-11.5 (cracked tooth), while
/// the rounding noise left at DC lies near 10^-31: the floor only touches rounding noise.
pub const POWER_FLOOR: f64 = 1e-16;

/// Default floor of the real and complex cepstra, a fraction of the largest |X_k|: the same
/// 160 dB below the peak, in amplitude.
pub const AMPLITUDE_FLOOR: f64 = 1e-8;

/// What a power cepstrum needs besides the signal.
#[derive(Debug, Clone, Copy)]
pub struct PowerCepstrumOptions<'a> {
    /// Sampling rate, Hz (it scales S, so it only moves c_0).
    pub fs: f64,
    /// One weight per sample, or `None` for no window.
    pub window: Option<&'a [f64]>,
    pub detrend: Detrend,
    pub scaling: Scaling,
    /// Bins of S below `floor * max S` are raised to it; 0 < floor < 1.
    pub floor: f64,
}

fn check_floor(floor: f64) -> Result<()> {
    if floor.is_finite() && floor > 0.0 && floor < 1.0 {
        Ok(())
    } else {
        Err(GearError::invalid(
            "floor",
            format!("a fraction of the peak in (0, 1), got {floor}"),
        ))
    }
}

fn total(rows: usize, len: usize) -> Result<usize> {
    rows.checked_mul(len).ok_or(GearError::OutOfMemory { bytes: u128::MAX })
}

/// How a power cepstrum's log spectrum is made from the power spectrum `S_k = |X_k|^2`, on
/// either path (one real transform, or [`radix2_split`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct LogRule {
    /// `ln` of the scaling factor of S (density or spectrum), added to every bin.
    pub ln_scale: f64,
    /// The DC bin takes its neighbour's value and is left out of the peak (mean removed).
    pub skip_dc: bool,
    /// The floor as a fraction of the peak of S.
    pub floor: f64,
}

impl LogRule {
    /// The log spectrum at a bin of power `s`, `level` being the floor from [`floor_level`].
    #[inline]
    pub(crate) fn log(&self, s: f64, level: f64) -> f64 {
        s.max(level).ln() + self.ln_scale
    }
}

/// The level below which a bin is floored, from the largest value of the bins considered.
pub(crate) fn floor_level(peak: f64, floor: f64) -> Result<f64> {
    if !peak.is_finite() {
        return Err(GearError::invalid(
            "x",
            "values small enough for their spectrum to be finite in float64",
        ));
    }
    if peak <= 0.0 {
        return Err(GearError::invalid(
            "x",
            "a signal that is not all zeros (after detrending): its logarithmic spectrum is undefined",
        ));
    }
    Ok(peak * floor)
}

/// Signals at least this long run on two threads when asked: below it the threads' start
/// costs more than they save.
const PARALLEL_MIN: usize = 1 << 17;

/// Power cepstra of `x.len() / n` signals of `n` samples: `rows * n` values, quefrency `j / fs`.
pub fn power_cepstrum(x: &[f64], n: usize, options: &PowerCepstrumOptions, threads: usize) -> Result<Vec<f64>> {
    check_batch(x, n, 1)?;
    let mut out = try_zeros(x.len())?;
    out.copy_from_slice(x);
    let mut spectrum = try_complex_zeros(n / 2 + 1)?;
    power_cepstrum_in_place(&mut out, n, options, &mut spectrum, threads)?;
    Ok(out)
}

/// The quefrency axis `tau[j] = j / fs` (s), divided as `numpy.arange(n) / fs` divides, so that
/// a delay of a whole number of samples reads as exactly as its sample count over fs.
pub fn quefrencies(tau: &mut [f64], fs: f64) {
    // j as a float carried along in lanes of four (exact below 2^53): before AVX-512 no vector
    // instruction converts 64-bit indices to floats.
    let mut j = [0.0, 1.0, 2.0, 3.0];
    let mut blocks = tau.chunks_exact_mut(4);
    for block in &mut blocks {
        for lane in 0..4 {
            block[lane] = j[lane] / fs;
            j[lane] += 4.0;
        }
    }
    for (t, j) in blocks.into_remainder().iter_mut().zip(j) {
        *t = j / fs;
    }
}

/// [`power_cepstrum`] in the signals' own buffer, with a work buffer of `n / 2 + 1` bins: the
/// caller chooses the memory (the Python binding's is aligned for huge pages, and recycled;
/// at 2^24 points the page faults of fresh 4 KiB pages cost a quarter of the transforms'
/// time).
///
/// `threads` > 1 runs each signal of a length divisible by 4 (and of at least 2^17 samples)
/// on two threads ([`radix2_split`]); the result is the same bit for bit.
pub fn power_cepstrum_in_place(
    x: &mut [f64],
    n: usize,
    options: &PowerCepstrumOptions,
    spectrum: &mut [Complex64],
    threads: usize,
) -> Result<()> {
    // With the mean removed the DC bin takes its neighbour's value, so there must be one.
    let min_len = if options.detrend == Detrend::None { 1 } else { 2 };
    check_shape(x, n, min_len)?;
    // The mean alone is removed in the split's first pass rather than in a pass of its own,
    // and summing each signal for it checks its values too.
    let mean_only = n % 4 == 0 && options.detrend == Detrend::Constant && options.window.is_none();
    let sums = if mean_only {
        let all: &[f64] = x;
        all.chunks_exact(n)
            .map(|row| finite_sum(row, all))
            .collect::<Result<Vec<f64>>>()?
    } else {
        check_finite("x", x)?;
        Vec::new()
    };
    check_positive("fs", options.fs)?;
    check_window(options.window, n)?;
    check_floor(options.floor)?;
    if threads == 0 {
        return Err(GearError::invalid("threads", "at least 1 thread, got 0"));
    }
    if spectrum.len() != n / 2 + 1 {
        return Err(GearError::invalid(
            "spectrum",
            format!("a work buffer of {} bins, got {}", n / 2 + 1, spectrum.len()),
        ));
    }
    let rule = LogRule {
        ln_scale: scale_factor(options.scaling, options.window, n, options.fs)?.ln(),
        skip_dc: options.detrend != Detrend::None,
        floor: options.floor,
    };
    if n % 4 == 0 {
        let (forward, inverse) = (plans::forward(n / 4)?, plans::inverse(n / 4)?);
        let twiddles = plans::twiddles(n)?;
        let split = radix2_split::Plans {
            forward: forward.as_ref(),
            inverse: inverse.as_ref(),
            twiddles: twiddles.as_ref(),
        };
        let parallel = threads > 1 && n >= PARALLEL_MIN;
        for (i, row) in x.chunks_exact_mut(n).enumerate() {
            let offset = if mean_only {
                sums[i] / n as f64
            } else {
                prepare(row, options.detrend, options.window);
                0.0
            };
            radix2_split::power_cepstrum_row(row, offset, spectrum, &split, &rule, parallel)?;
        }
        return Ok(());
    }
    let forward = plans::real_forward(n)?;
    let inverse = plans::real_inverse(n)?;
    let mut scratch = Vec::new();
    let norm = 1.0 / n as f64;
    for row in x.chunks_exact_mut(n) {
        prepare(row, options.detrend, options.window);
        plans::rfft(forward.as_ref(), row, spectrum, &mut scratch)?;
        let first = usize::from(rule.skip_dc);
        let peak = spectrum[first..].iter().map(|z| z.norm_sqr()).fold(0.0, f64::max);
        let level = floor_level(peak, rule.floor)?;
        for z in spectrum.iter_mut() {
            *z = Complex64::new(rule.log(z.norm_sqr(), level), 0.0);
        }
        if rule.skip_dc {
            spectrum[0] = spectrum[1];
        }
        plans::irfft(inverse.as_ref(), spectrum, row, &mut scratch)?;
        row.iter_mut().for_each(|v| *v *= norm);
    }
    Ok(())
}

/// Copy a signal into a transform buffer of `buffer.len()` points: truncated or zero-padded,
/// as MATLAB's `fft(x, n)`.
fn load(signal: &[f64], buffer: &mut [f64]) {
    let m = signal.len().min(buffer.len());
    buffer[..m].copy_from_slice(&signal[..m]);
    buffer[m..].iter_mut().for_each(|v| *v = 0.0);
}

/// Real cepstra (MATLAB `rceps`) of signals of `n` samples over `nfft` points: `rows * nfft`.
pub fn real_cepstrum(x: &[f64], n: usize, nfft: usize, floor: f64) -> Result<Vec<f64>> {
    let rows = check_batch(x, n, 1)?;
    check_floor(floor)?;
    // Buffers before plans, so that an nfft too large is a MemoryError (see `periodogram`).
    let mut out = try_zeros(total(rows, nfft)?)?;
    let mut spectrum = try_complex_zeros(nfft / 2 + 1)?;
    let forward = plans::real_forward(nfft)?;
    let inverse = plans::real_inverse(nfft)?;
    let mut scratch = Vec::new();
    for (signal, row) in x.chunks_exact(n).zip(out.chunks_exact_mut(nfft)) {
        load(signal, row);
        plans::rfft(forward.as_ref(), row, &mut spectrum, &mut scratch)?;
        let level = floor_level(spectrum.iter().map(|z| z.norm()).fold(0.0, f64::max), floor)?;
        for z in spectrum.iter_mut() {
            *z = Complex64::new(z.norm().max(level).ln(), 0.0);
        }
        plans::irfft(inverse.as_ref(), &mut spectrum, row, &mut scratch)?;
        let norm = 1.0 / nfft as f64;
        row.iter_mut().for_each(|v| *v *= norm);
    }
    Ok(out)
}

/// A phase step mapped into [-pi, pi] as numpy's `unwrap` does (steps of exactly +-pi kept).
fn wrap_step(d: f64) -> f64 {
    if d.abs() < PI {
        return d;
    }
    let wrapped = (d + PI).rem_euclid(TAU) - PI;
    if wrapped == -PI && d > 0.0 {
        PI
    } else {
        wrapped
    }
}

/// Complex cepstra (MATLAB `cceps`) over `nfft` points, and the removed delay `nd` of each.
pub fn complex_cepstrum(x: &[f64], n: usize, nfft: usize, floor: f64) -> Result<(Vec<f64>, Vec<i64>)> {
    let rows = check_batch(x, n, 1)?;
    check_floor(floor)?;
    let mut out = try_zeros(total(rows, nfft)?)?;
    let mut delays = Vec::with_capacity(rows);
    let bins = nfft / 2 + 1;
    let mut spectrum = try_complex_zeros(bins)?;
    let mut phase = try_zeros(bins)?;
    let forward = plans::real_forward(nfft)?;
    let inverse = plans::real_inverse(nfft)?;
    let mut scratch = Vec::new();
    for (signal, row) in x.chunks_exact(n).zip(out.chunks_exact_mut(nfft)) {
        load(signal, row);
        plans::rfft(forward.as_ref(), row, &mut spectrum, &mut scratch)?;
        let level = floor_level(spectrum.iter().map(|z| z.norm()).fold(0.0, f64::max), floor)?;
        if spectrum[0].re < 0.0 {
            // The sign cannot be carried (module doc): this is the cepstrum of -x.
            spectrum.iter_mut().for_each(|z| *z = -*z);
        }
        // Unwrap over the non-negative frequencies only: the others mirror them exactly, and
        // the inverse transform of a Hermitian spectrum needs no `real()` afterwards.
        let mut previous = 0.0;
        let mut unwrapped = 0.0;
        for (k, (p, z)) in phase.iter_mut().zip(&spectrum).enumerate() {
            let wrapped = if k == 0 { 0.0 } else { z.im.atan2(z.re) };
            unwrapped += if k == 0 { 0.0 } else { wrap_step(wrapped - previous) };
            previous = wrapped;
            *p = unwrapped;
        }
        // Winding of the phase once around the circle: the unwrapped phase at k and n - k sums
        // to it. For odd n the last step crosses from bin (n-1)/2 to its mirror (n+1)/2.
        let last = phase[bins - 1];
        let winding = if nfft % 2 == 0 {
            2.0 * last
        } else {
            2.0 * last + wrap_step(-2.0 * previous)
        };
        let nd = (winding / TAU).round();
        for (k, (z, p)) in spectrum.iter_mut().zip(&phase).enumerate() {
            let residual = p - TAU * nd * k as f64 / nfft as f64;
            *z = Complex64::new(z.norm().max(level).ln(), residual);
        }
        plans::irfft(inverse.as_ref(), &mut spectrum, row, &mut scratch)?;
        let norm = 1.0 / nfft as f64;
        row.iter_mut().for_each(|v| *v *= norm);
        delays.push(nd as i64);
    }
    Ok((out, delays))
}

/// Inverse of [`complex_cepstrum`] (MATLAB `icceps`): one delay per cepstrum of `n` values.
pub fn inverse_complex_cepstrum(c: &[f64], n: usize, nd: &[i64]) -> Result<Vec<f64>> {
    let rows = check_batch(c, n, 1).map_err(|e| rename(e, "c"))?;
    if nd.len() != rows {
        return Err(GearError::invalid(
            "nd",
            format!("one delay per cepstrum ({rows}), got {}", nd.len()),
        ));
    }
    let forward = plans::real_forward(n)?;
    let inverse = plans::real_inverse(n)?;
    let mut out = try_zeros(total(rows, n)?)?;
    let mut spectrum = try_complex_zeros(n / 2 + 1)?;
    let mut scratch = Vec::new();
    for ((cepstrum, row), &delay) in c.chunks_exact(n).zip(out.chunks_exact_mut(n)).zip(nd) {
        row.copy_from_slice(cepstrum);
        plans::rfft(forward.as_ref(), row, &mut spectrum, &mut scratch)?;
        // The delay's phase, reduced modulo n first so that a large nd keeps its precision.
        let shift = delay.rem_euclid(n as i64) as f64;
        for (k, z) in spectrum.iter_mut().enumerate() {
            let phase = z.im + TAU * ((shift * k as f64) % n as f64) / n as f64;
            *z = Complex64::from_polar(z.re.exp(), phase);
        }
        plans::irfft(inverse.as_ref(), &mut spectrum, row, &mut scratch)?;
        let norm = 1.0 / n as f64;
        row.iter_mut().for_each(|v| *v *= norm);
        if !row.iter().all(|v| v.is_finite()) {
            return Err(GearError::invalid(
                "c",
                "a cepstrum whose spectrum exp(DFT(c)) is finite",
            ));
        }
    }
    Ok(out)
}

fn rename(err: GearError, name: &str) -> GearError {
    match err {
        GearError::InvalidArgument { expected, .. } => GearError::invalid(name, expected),
        other => other,
    }
}

/// A family of cepstral peaks to remove: the multiples `j * period`, j = 1 ..= count, each
/// over `width` (full width, same unit as the quefrency step).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Band {
    pub period: f64,
    pub count: usize,
    pub width: f64,
}

/// Edit cepstra of `n` values at quefrency step `dt` in place. Quefrency j stands for
/// `min(j, n - j) dt` (the cepstrum of a real spectrum is symmetric, and editing both halves
/// keeps the edited log spectrum real). Each band zeroes the coefficients within `width / 2`
/// of each multiple of its period, and always the one nearest to it; `keep_below` zeroes all
/// above that quefrency (a short-pass lifter). c_0, the mean log level, is never removed.
pub fn lifter(c: &mut [f64], n: usize, dt: f64, bands: &[Band], keep_below: Option<f64>) -> Result<()> {
    check_batch(c, n, 1).map_err(|e| rename(e, "c"))?;
    check_positive("dt", dt)?;
    for band in bands {
        check_positive("period", band.period)?;
        check_non_negative("width", band.width)?;
        // Both bounds keep the work proportional to the cepstrum's length for any count: a
        // period below the step cannot be resolved, and notches wider than the period merge
        // into one band (a short-pass lifter does that).
        if band.period < dt * (1.0 - 1e-12) {
            return Err(GearError::invalid(
                "period",
                format!("a period of at least the quefrency step {dt}, got {}", band.period),
            ));
        }
        if band.width > band.period {
            return Err(GearError::invalid(
                "width",
                format!("a width of at most the period {}, got {}", band.period, band.width),
            ));
        }
    }
    if let Some(cut) = keep_below {
        check_non_negative("keep_below", cut)?;
    }
    let half = n / 2;
    let mut mask = vec![true; half + 1];
    for band in bands {
        for j in 1..=band.count {
            let centre = j as f64 * band.period / dt;
            let reach = band.width / 2.0 / dt;
            if centre - reach > half as f64 + 0.5 {
                break; // this and every further multiple lie beyond the longest quefrency
            }
            let nearest = centre.round();
            // A relative tolerance: a width of exactly k samples reaches the k-th sample.
            let lo = ((centre - reach) * (1.0 - 1e-12)).ceil().min(nearest);
            let hi = ((centre + reach) * (1.0 + 1e-12)).floor().max(nearest);
            let lo = lo.max(1.0) as usize;
            let hi = hi.min(half as f64) as usize;
            for m in mask.iter_mut().take(hi + 1).skip(lo) {
                *m = false;
            }
        }
    }
    if let Some(cut) = keep_below {
        for (j, m) in mask.iter_mut().enumerate().skip(1) {
            if j as f64 * dt > cut * (1.0 + 1e-12) {
                *m = false;
            }
        }
    }
    for row in c.chunks_exact_mut(n) {
        for (j, keep) in mask.iter().enumerate() {
            if !keep {
                row[j] = 0.0;
                row[n - j] = 0.0;
            }
        }
    }
    Ok(())
}

/// Cepstral editing: signals whose log amplitude spectrum has the real cepstrum liftered by
/// `bands` / `keep_below` (see [`lifter`]) and whose phase is that of `x`. Unedited, the
/// result is `x` to rounding (floored bins included: they keep their own amplitude).
pub fn cepstral_edit(
    x: &[f64],
    n: usize,
    dt: f64,
    bands: &[Band],
    keep_below: Option<f64>,
    floor: f64,
) -> Result<Vec<f64>> {
    let rows = check_batch(x, n, 1)?;
    check_floor(floor)?;
    let forward = plans::real_forward(n)?;
    let inverse = plans::real_inverse(n)?;
    let mut out = try_zeros(total(rows, n)?)?;
    let bins = n / 2 + 1;
    let mut spectrum = try_complex_zeros(bins)?;
    let mut log_amplitude = try_complex_zeros(bins)?;
    let mut cepstrum = try_zeros(n)?;
    let mut scratch = Vec::new();
    for (signal, row) in x.chunks_exact(n).zip(out.chunks_exact_mut(n)) {
        row.copy_from_slice(signal);
        plans::rfft(forward.as_ref(), row, &mut spectrum, &mut scratch)?;
        let level = floor_level(spectrum.iter().map(|z| z.norm()).fold(0.0, f64::max), floor)?;
        for (l, z) in log_amplitude.iter_mut().zip(spectrum.iter_mut()) {
            let amplitude = z.norm().max(level);
            *l = Complex64::new(amplitude.ln(), 0.0);
            *z /= amplitude; // the phase, with the amplitude that the edit scales
        }
        plans::irfft(inverse.as_ref(), &mut log_amplitude, &mut cepstrum, &mut scratch)?;
        let norm = 1.0 / n as f64;
        cepstrum.iter_mut().for_each(|v| *v *= norm);
        lifter(&mut cepstrum, n, dt, bands, keep_below)?;
        plans::rfft(forward.as_ref(), &mut cepstrum, &mut log_amplitude, &mut scratch)?;
        for (z, l) in spectrum.iter_mut().zip(&log_amplitude) {
            *z *= l.re.exp();
        }
        plans::irfft(inverse.as_ref(), &mut spectrum, row, &mut scratch)?;
        row.iter_mut().for_each(|v| *v *= norm);
    }
    Ok(out)
}

/// The power cepstrum of a one-sided power spectrum `pxx` of an `nfft`-point transform
/// (`nfft / 2 + 1` bins, `nfft >= 2`), as a Welch average gives it: `IDFT{ ln S }` of the
/// two-sided `S` (the doubled bins halved), the power cepstrum's rules applied (the DC bin,
/// rounding noise once each segment's mean is removed, takes its neighbour's value; bins below
/// `floor` times the peak are raised to it). A spectrum of zeros, which has no logarithm, gives
/// a cepstrum of zeros (that of a flat spectrum) rather than an error: an accumulator asked
/// for its cepstrum before any signal has reached it.
pub fn power_cepstrum_of_spectrum(pxx: &[f64], nfft: usize, floor: f64) -> Result<Vec<f64>> {
    if nfft < 2 || pxx.len() != nfft / 2 + 1 {
        return Err(GearError::invalid(
            "pxx",
            format!(
                "nfft // 2 + 1 = {} bins of an nfft >= 2, got {}",
                nfft / 2 + 1,
                pxx.len()
            ),
        ));
    }
    check_finite("pxx", pxx)?;
    if pxx.iter().any(|&s| s < 0.0) {
        return Err(GearError::invalid("pxx", "a power spectrum (values >= 0)"));
    }
    check_floor(floor)?;
    let mut out = try_zeros(nfft)?;
    let mut spectrum = try_complex_zeros(pxx.len())?;
    let mut two_sided = try_zeros(pxx.len())?;
    two_sided.copy_from_slice(pxx);
    super::spectrum::unfold_one_sided(&mut two_sided, nfft);
    two_sided[0] = two_sided[1];
    let peak = two_sided.iter().fold(0.0, |m: f64, &s| m.max(s));
    if peak == 0.0 {
        return Ok(out);
    }
    let level = floor_level(peak, floor)?;
    for (z, &s) in spectrum.iter_mut().zip(&two_sided) {
        *z = Complex64::new(s.max(level).ln(), 0.0);
    }
    let inverse = plans::real_inverse(nfft)?;
    plans::irfft(inverse.as_ref(), &mut spectrum, &mut out, &mut Vec::new())?;
    let norm = 1.0 / nfft as f64;
    out.iter_mut().for_each(|v| *v *= norm);
    Ok(out)
}
