//! The one-sided periodogram, with `scipy.signal.periodogram`'s conventions.
//!
//! For a segment `x_j` (j < m, the first `m = min(n, nfft)` samples of the signal), the trend
//! `d_j` (mean, least-squares line or nothing) and a window `w_j`:
//!
//! ```text
//! X_k = sum_{j<m} w_j (x_j - d_j) exp(-2 pi i j k / nfft),       k = 0 ..= nfft / 2
//! S_k = g_k |X_k|^2 / (fs sum w^2)    (density, units^2/Hz)
//! S_k = g_k |X_k|^2 / (sum w)^2       (spectrum, units^2)
//! ```
//!
//! with `g_k = 2` for the bins that stand for a pair of frequencies +-f and `g_k = 1` for DC
//! and, when `nfft` is even, the Nyquist bin. Frequencies are `f_k = k fs / nfft`.

use rustfft::num_complex::Complex64;

use super::plans::{self, try_complex_zeros};
use super::{check_batch, check_window, prepare, scale_factor, Detrend, Scaling};
use crate::error::{check_positive, try_zeros, GearError, Result};

/// What a periodogram needs besides the signal.
#[derive(Debug, Clone, Copy)]
pub struct PeriodogramOptions<'a> {
    /// Sampling rate, Hz.
    pub fs: f64,
    /// One weight per sample of the segment (`min(n, nfft)` values); `None` is the boxcar.
    pub window: Option<&'a [f64]>,
    pub detrend: Detrend,
    pub scaling: Scaling,
    /// Transform length: zero-pads when longer than the signal, truncates it when shorter
    /// (as scipy does). `None` is the signal's length.
    pub nfft: Option<usize>,
}

/// Number of one-sided bins of an `nfft`-point transform.
pub fn one_sided_bins(nfft: usize) -> usize {
    nfft / 2 + 1
}

/// Periodograms of `x.len() / n` signals of `n` samples each: `rows * (nfft / 2 + 1)` values.
pub fn periodogram(x: &[f64], n: usize, options: &PeriodogramOptions) -> Result<Vec<f64>> {
    let rows = check_batch(x, n, 1)?;
    check_positive("fs", options.fs)?;
    let nfft = options.nfft.unwrap_or(n);
    if nfft == 0 {
        return Err(GearError::invalid("nfft", "a transform length >= 1"));
    }
    let segment = n.min(nfft);
    check_window(options.window, segment)?;
    let scale = scale_factor(options.scaling, options.window, segment, options.fs)?;
    let bins = one_sided_bins(nfft);
    // Buffers first: an nfft too large for memory is a MemoryError here, whereas the plan's
    // twiddle tables are allocated infallibly (an abort).
    let mut out = try_zeros(
        rows.checked_mul(bins)
            .ok_or(GearError::OutOfMemory { bytes: u128::MAX })?,
    )?;
    let mut buffer = try_zeros(nfft)?;
    let mut spectrum = try_complex_zeros(bins)?;
    let plan = plans::real_forward(nfft)?;
    let mut scratch: Vec<Complex64> = Vec::new();
    for (signal, row) in x.chunks_exact(n).zip(out.chunks_exact_mut(bins)) {
        buffer[..segment].copy_from_slice(&signal[..segment]);
        prepare(&mut buffer[..segment], options.detrend, options.window);
        // The transform overwrites its input: the zero padding must be restored every time.
        buffer[segment..].iter_mut().for_each(|v| *v = 0.0);
        plans::rfft(plan.as_ref(), &mut buffer, &mut spectrum, &mut scratch)?;
        for (s, z) in row.iter_mut().zip(&spectrum) {
            *s = scale * z.norm_sqr();
        }
        fold_one_sided(row, nfft);
    }
    Ok(out)
}

/// Double the bins of a one-sided spectrum of an `nfft`-point transform that stand for the
/// pair of frequencies +-f: all but DC and, for even `nfft`, the Nyquist bin, which have no
/// mirror frequency.
pub(crate) fn fold_one_sided(row: &mut [f64], nfft: usize) {
    scale_paired(row, nfft, 2.0);
}

/// The inverse of [`fold_one_sided`]: a one-sided spectrum back to the two-sided one's bins.
pub(crate) fn unfold_one_sided(row: &mut [f64], nfft: usize) {
    scale_paired(row, nfft, 0.5);
}

fn scale_paired(row: &mut [f64], nfft: usize, factor: f64) {
    let paired = if nfft % 2 == 0 {
        row.len().saturating_sub(1)
    } else {
        row.len()
    };
    row.iter_mut().take(paired).skip(1).for_each(|s| *s *= factor);
}
