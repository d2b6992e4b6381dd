//! Zoom spectrum: the DFT on a fine grid of frequencies in a band, by the chirp-z transform.
//!
//! ```text
//! Z_k = sum_{j<n} x_j exp(-2 pi i j f_k / fs),    f_k = f_lo + k (f_hi - f_lo) / m,  k < m
//! ```
//!
//! (with `endpoint`, the step is `(f_hi - f_lo) / (m - 1)` and f_hi is the last point), the
//! convention of `scipy.signal.zoom_fft`. Bluestein's identity `j k = (j^2 + k^2 - (k - j)^2) / 2`
//! turns the sum into a convolution with a chirp, done by FFTs of a length `L >= n + m - 1`
//! with only factors 2, 3 and 5, so the cost is O(L log L) for any band and resolution.
//!
//! The chirp phases are `pi s j^2 / m` with `j^2` exact in float64 (j < 2^26): their error is
//! one rounding of a phase that grows like j^2, as in scipy, about 1e-12 rad for 10^5 samples.

use rustfft::num_complex::Complex64;

use super::check_batch;
use super::plans::{self, try_complex_zeros};
use crate::error::{check_positive, GearError, Result};

use std::f64::consts::PI;

/// The band and grid of a zoom spectrum.
#[derive(Debug, Clone, Copy)]
pub struct ZoomOptions {
    /// Sampling rate, Hz.
    pub fs: f64,
    /// First frequency, Hz.
    pub f_lo: f64,
    /// End of the band, Hz (excluded unless `endpoint`).
    pub f_hi: f64,
    /// Number of frequencies.
    pub m: usize,
    pub endpoint: bool,
}

/// The smallest 2^a 3^b 5^c >= len: the lengths RustFFT transforms fastest.
fn fast_length(len: usize) -> usize {
    let mut best = len.next_power_of_two();
    let mut p5 = 1usize;
    while p5 < best {
        let mut p35 = p5;
        while p35 < best {
            let mut p = p35;
            while p < len {
                p *= 2;
            }
            best = best.min(p);
            p35 *= 3;
        }
        p5 *= 5;
    }
    best
}

/// Zoom spectra of `x.len() / n` signals of `n` samples: `rows * m` complex values.
pub fn zoom_fft(x: &[f64], n: usize, options: &ZoomOptions) -> Result<Vec<Complex64>> {
    let rows = check_batch(x, n, 1)?;
    check_positive("fs", options.fs)?;
    let ZoomOptions {
        fs,
        f_lo,
        f_hi,
        m,
        endpoint,
    } = *options;
    if !f_lo.is_finite() || !f_hi.is_finite() || f_lo >= f_hi {
        return Err(GearError::invalid(
            "f_lo",
            format!("finite band edges with f_lo < f_hi, got [{f_lo}, {f_hi}]"),
        ));
    }
    if m < 1 || (endpoint && m < 2) {
        return Err(GearError::invalid(
            "n",
            format!("at least {} frequencies, got {m}", if endpoint { 2 } else { 1 }),
        ));
    }
    // scipy's `scale`: the band in units of fs, stretched when the end point is included.
    let span = if endpoint {
        (f_hi - f_lo) * m as f64 / (fs * (m - 1) as f64)
    } else {
        (f_hi - f_lo) / fs
    };
    let len = n
        .checked_add(m - 1)
        .ok_or(GearError::OutOfMemory { bytes: u128::MAX })?;
    if len > 1 << 26 {
        // Beyond this j^2 is no longer exact in float64 and the chirp loses its phase.
        return Err(GearError::invalid("n", format!("len(x) + n - 1 <= 2^26, got {len}")));
    }
    let size = fast_length(len);
    let (forward, inverse) = (plans::forward(size)?, plans::inverse(size)?);
    // chirp_j = exp(-i pi s j^2 / m), for j < max(n, m).
    let chirp: Vec<Complex64> = (0..n.max(m))
        .map(|j| {
            let jj = (j as f64) * (j as f64);
            Complex64::from_polar(1.0, -PI * span * jj / m as f64)
        })
        .collect();
    // The kernel conj(chirp) at lags -(n-1) ..= m-1, wrapped around the circle, transformed
    // once for all signals.
    let mut kernel = try_complex_zeros(size)?;
    let mut scratch = Vec::new();
    for (k, c) in chirp.iter().take(m).enumerate() {
        kernel[k] = c.conj();
    }
    for (j, c) in chirp.iter().enumerate().take(n).skip(1) {
        kernel[size - j] = c.conj();
    }
    plans::fft(forward.as_ref(), &mut kernel, &mut scratch)?;

    let mut out = try_complex_zeros(rows.checked_mul(m).ok_or(GearError::OutOfMemory { bytes: u128::MAX })?)?;
    let mut buffer = try_complex_zeros(size)?;
    let start = -2.0 * PI * f_lo / fs;
    for (signal, row) in x.chunks_exact(n).zip(out.chunks_exact_mut(m)) {
        for (j, (b, (v, c))) in buffer.iter_mut().zip(signal.iter().zip(&chirp)).enumerate() {
            // x_j a^-j chirp_j, with a = exp(2 pi i f_lo / fs).
            *b = Complex64::from_polar(*v, start * j as f64) * c;
        }
        buffer[n..].iter_mut().for_each(|b| *b = Complex64::new(0.0, 0.0));
        plans::fft(forward.as_ref(), &mut buffer, &mut scratch)?;
        buffer.iter_mut().zip(&kernel).for_each(|(b, k)| *b *= k);
        plans::fft(inverse.as_ref(), &mut buffer, &mut scratch)?;
        let norm = 1.0 / size as f64;
        for ((z, b), c) in row.iter_mut().zip(&buffer).zip(&chirp) {
            *z = b * c * norm;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::fast_length;

    #[test]
    fn fast_lengths_are_smooth_and_minimal() {
        for len in 1..2000usize {
            let l = fast_length(len);
            let mut r = l;
            for p in [2, 3, 5] {
                while r % p == 0 {
                    r /= p;
                }
            }
            assert_eq!(r, 1, "{l} has a factor other than 2, 3, 5");
            assert!(l >= len);
            assert!((len..l).all(|c| {
                let mut r = c;
                for p in [2, 3, 5] {
                    while r % p == 0 {
                        r /= p;
                    }
                }
                r != 1
            }));
        }
    }
}
