//! Welch's averaged periodogram, with `scipy.signal.welch`'s conventions, one-shot or fed in
//! chunks.
//!
//! Segments of `nperseg` samples start every `step = nperseg - noverlap` samples; samples after
//! the last complete segment are not used (scipy's `padded=False, boundary=None`). Each
//! segment `x^(s)` is a periodogram of [`super::spectrum`]: trend removed, window `w`,
//! zero-padded to `nfft >= nperseg`, then
//!
//! ```text
//! P^(s)_k = g_k |X^(s)_k|^2 / (fs sum w^2)   (density)   or   g_k |X^(s)_k|^2 / (sum w)^2   (spectrum)
//! mean:    P_k = (1/M) sum_s P^(s)_k
//! median:  P_k = median_s P^(s)_k / b(M),   b(M) = 1 + sum_{i=1}^{(M-1)/2} (1/(2i+1) - 1/(2i))
//! ```
//!
//! (`g_k` = 2 but at DC and an even `nfft`'s Nyquist bin; `b(M)` is scipy's `_median_bias`,
//! the median of M chi^2_2 variables over their mean.)
//!
//! [`WelchState`] takes the signal as it comes: it keeps the start of the next segment that
//! is not complete yet and the running sum of `|X^(s)|^2` (the median keeps every segment's).
//! Segments are added in time order whatever the chunks, so the result does not depend on how
//! the signal was cut, to the bit; [`welch`] is one state fed the whole signal.

use std::sync::Arc;

use realfft::RealToComplex;
use rustfft::num_complex::Complex64;

use super::plans::{self, try_complex_zeros};
use super::spectrum::{fold_one_sided, one_sided_bins};
use super::{check_batch, check_window, prepare, scale_factor, Detrend, Scaling};
use crate::error::{check_finite, check_positive, try_zeros, GearError, Result};

/// How the segments' periodograms are combined.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Average {
    Mean,
    /// The median, divided by its bias for chi^2_2 bins (robust to transients; it keeps
    /// every segment's periodogram, `bins` floats per segment).
    Median,
}

/// What a Welch estimate needs besides the signal.
#[derive(Debug, Clone, Copy)]
pub struct WelchOptions<'a> {
    /// Sampling rate, Hz.
    pub fs: f64,
    /// Samples per segment, >= 1.
    pub nperseg: usize,
    /// Samples shared by consecutive segments, < nperseg.
    pub noverlap: usize,
    /// Transform length, >= nperseg (zero padding); `None` is nperseg.
    pub nfft: Option<usize>,
    /// One weight per sample of a segment; `None` is the boxcar.
    pub window: Option<&'a [f64]>,
    pub detrend: Detrend,
    pub scaling: Scaling,
    pub average: Average,
}

/// A Welch estimate under way: feed it samples with [`WelchState::update`], read it with
/// [`WelchState::estimate`] at any time.
pub struct WelchState {
    nperseg: usize,
    step: usize,
    nfft: usize,
    window: Option<Vec<f64>>,
    detrend: Detrend,
    average: Average,
    scale: f64,
    /// The samples from the start of the next segment on (fewer than nperseg).
    pending: Vec<f64>,
    /// Sum over the segments of |X_k|^2 (mean), or each segment's |X_k|^2 in turn (median).
    power: Vec<f64>,
    segments: usize,
    plan: Arc<dyn RealToComplex<f64>>,
    buffer: Vec<f64>,
    spectrum: Vec<Complex64>,
    scratch: Vec<Complex64>,
}

impl WelchState {
    pub fn new(options: &WelchOptions) -> Result<Self> {
        check_positive("fs", options.fs)?;
        let nperseg = options.nperseg;
        if nperseg == 0 {
            return Err(GearError::invalid("nperseg", "a segment of at least 1 sample, got 0"));
        }
        if options.noverlap >= nperseg {
            return Err(GearError::invalid(
                "noverlap",
                format!("a value < nperseg = {nperseg}, got {}", options.noverlap),
            ));
        }
        let nfft = options.nfft.unwrap_or(nperseg);
        if nfft < nperseg {
            return Err(GearError::invalid(
                "nfft",
                format!("a transform length >= nperseg = {nperseg}, got {nfft}"),
            ));
        }
        check_window(options.window, nperseg)?;
        let scale = scale_factor(options.scaling, options.window, nperseg, options.fs)?;
        let bins = one_sided_bins(nfft);
        // Buffers before the plan, whose tables are allocated infallibly (see `periodogram`).
        let power = try_zeros(if options.average == Average::Mean { bins } else { 0 })?;
        let buffer = try_zeros(nfft)?;
        let spectrum = try_complex_zeros(bins)?;
        let mut pending = Vec::new();
        pending.try_reserve_exact(nperseg).map_err(|_| GearError::OutOfMemory {
            bytes: nperseg as u128 * 8,
        })?;
        Ok(WelchState {
            nperseg,
            step: nperseg - options.noverlap,
            nfft,
            window: options.window.map(<[f64]>::to_vec),
            detrend: options.detrend,
            average: options.average,
            scale,
            pending,
            power,
            segments: 0,
            plan: plans::real_forward(nfft)?,
            buffer,
            spectrum,
            scratch: Vec::new(),
        })
    }

    /// Segments averaged so far.
    pub fn segments(&self) -> usize {
        self.segments
    }

    /// One-sided bins of the estimate, `nfft / 2 + 1`.
    pub fn bins(&self) -> usize {
        one_sided_bins(self.nfft)
    }

    /// Add the next samples of the signal (any number, none included).
    pub fn update(&mut self, x: &[f64]) -> Result<()> {
        check_finite("x", x)?;
        let held = self.pending.len();
        let available = held + x.len();
        if self.average == Average::Median {
            let more = (available + 1).saturating_sub(self.nperseg).div_ceil(self.step);
            let extra = more
                .checked_mul(self.bins())
                .ok_or(GearError::OutOfMemory { bytes: u128::MAX })?;
            self.power.try_reserve(extra).map_err(|_| GearError::OutOfMemory {
                bytes: extra as u128 * 8,
            })?;
        }
        // Segment starts count from the first pending sample: the signal seen as pending ++ x.
        let mut start = 0;
        while start + self.nperseg <= available {
            let n = self.nperseg;
            if start >= held {
                self.buffer[..n].copy_from_slice(&x[start - held..start - held + n]);
            } else {
                let head = held - start;
                self.buffer[..head].copy_from_slice(&self.pending[start..]);
                self.buffer[head..n].copy_from_slice(&x[..n - head]);
            }
            self.add_segment()?;
            start += self.step;
        }
        if start >= held {
            self.pending.clear();
            self.pending.extend_from_slice(&x[(start - held).min(x.len())..]);
        } else {
            self.pending.drain(..start);
            self.pending.extend_from_slice(x);
        }
        Ok(())
    }

    /// The periodogram's |X_k|^2 of the segment in `buffer[..nperseg]`.
    fn add_segment(&mut self) -> Result<()> {
        let n = self.nperseg;
        prepare(&mut self.buffer[..n], self.detrend, self.window.as_deref());
        // The transform overwrites its input: the zero padding is restored every time.
        self.buffer[n..].iter_mut().for_each(|v| *v = 0.0);
        plans::rfft(
            self.plan.as_ref(),
            &mut self.buffer,
            &mut self.spectrum,
            &mut self.scratch,
        )?;
        match self.average {
            Average::Mean => self
                .power
                .iter_mut()
                .zip(&self.spectrum)
                .for_each(|(p, z)| *p += z.norm_sqr()),
            Average::Median => self.power.extend(self.spectrum.iter().map(|z| z.norm_sqr())),
        }
        self.segments += 1;
        Ok(())
    }

    /// The one-sided estimate so far into `out` (`bins` values); zeros before the first
    /// complete segment.
    pub fn estimate_into(&self, out: &mut [f64]) -> Result<()> {
        let bins = self.bins();
        if out.len() != bins {
            return Err(GearError::Solver(format!(
                "internal error: a Welch estimate of {bins} bins written to {} (please report it)",
                out.len()
            )));
        }
        if self.segments == 0 {
            out.iter_mut().for_each(|v| *v = 0.0);
            return Ok(());
        }
        match self.average {
            Average::Mean => {
                let factor = self.scale / self.segments as f64;
                out.iter_mut().zip(&self.power).for_each(|(o, p)| *o = p * factor);
            }
            Average::Median => {
                let factor = self.scale / median_bias(self.segments);
                let mut column = try_zeros(self.segments)?;
                for (k, o) in out.iter_mut().enumerate() {
                    for (c, row) in column.iter_mut().zip(self.power.chunks_exact(bins)) {
                        *c = row[k];
                    }
                    *o = median(&mut column) * factor;
                }
            }
        }
        fold_one_sided(out, self.nfft);
        Ok(())
    }

    /// [`WelchState::estimate_into`] into a new vector.
    pub fn estimate(&self) -> Result<Vec<f64>> {
        let mut out = try_zeros(self.bins())?;
        self.estimate_into(&mut out)?;
        Ok(out)
    }
}

/// The median of values (reordered), the mean of the middle two for an even count, as numpy.
fn median(values: &mut [f64]) -> f64 {
    let m = values.len();
    let (_, &mut upper, _) = values.select_nth_unstable_by(m / 2, f64::total_cmp);
    if m % 2 == 1 {
        return upper;
    }
    // The lower middle is the largest of the half below the upper one.
    let lower = values[..m / 2].iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (lower + upper) / 2.0
}

/// scipy's `_median_bias`: the median of `m` chi^2_2 periodogram values over their mean.
fn median_bias(m: usize) -> f64 {
    1.0 + (1..=(m.saturating_sub(1)) / 2)
        .map(|i| 1.0 / (2 * i + 1) as f64 - 1.0 / (2 * i) as f64)
        .sum::<f64>()
}

/// Welch estimates of `x.len() / n` signals of `n >= nperseg` samples each:
/// `rows * (nfft / 2 + 1)` values.
pub fn welch(x: &[f64], n: usize, options: &WelchOptions) -> Result<Vec<f64>> {
    let rows = check_batch(x, n, options.nperseg.max(1))?;
    let mut state = WelchState::new(options)?;
    let bins = state.bins();
    let mut out = try_zeros(
        rows.checked_mul(bins)
            .ok_or(GearError::OutOfMemory { bytes: u128::MAX })?,
    )?;
    for (signal, row) in x.chunks_exact(n).zip(out.chunks_exact_mut(bins)) {
        state.reset();
        state.update(signal)?;
        state.estimate_into(row)?;
    }
    Ok(out)
}

impl WelchState {
    /// Back to no samples seen, keeping the settings, plan and buffers.
    pub fn reset(&mut self) {
        self.pending.clear();
        self.segments = 0;
        match self.average {
            Average::Mean => self.power.iter_mut().for_each(|p| *p = 0.0),
            Average::Median => self.power.clear(),
        }
    }
}
