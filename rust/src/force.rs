//! The external load of a system: constant, or sampled on a uniform grid and interpolated.
//!
//! A sampled load holds `dim` values per sample (row-major, sample `i` at time `i * interval`)
//! and is linear between samples. Times within rounding of a sample read that sample exactly,
//! so a load given at every internal step is applied as given.
//!
//! A sampled load may hold a window of the samples only: `first` is the index of its first
//! sample. The index and weight are computed from the global position `t / interval` and only
//! then shifted by `first`, so a run cut into chunks, each given the window it covers, reads
//! bit for bit the loads of one run given all the samples (long runs keep constant memory).

use crate::error::{check_finite, check_positive, GearError, Result};

#[derive(Debug, Clone, Copy)]
pub enum Force<'a> {
    /// The same load at all times (`dim` values).
    Constant(&'a [f64]),
    /// Samples every `interval` s; `values` starts with sample `first` (at `first * interval` s).
    Sampled {
        interval: f64,
        first: u64,
        values: &'a [f64],
    },
}

impl<'a> Force<'a> {
    /// Checks the values and that a sampled load covers `[t_start, t_end]`.
    pub fn validate(&self, dim: usize, t_start: f64, t_end: f64) -> Result<()> {
        match *self {
            Force::Constant(values) => {
                if values.len() != dim {
                    return Err(GearError::invalid(
                        "force",
                        format!("{dim} values, got {}", values.len()),
                    ));
                }
                check_finite("force", values)
            }
            Force::Sampled {
                interval,
                first,
                values,
            } => {
                check_positive("force interval", interval)?;
                if dim == 0 || values.len() % dim != 0 || values.is_empty() {
                    return Err(GearError::invalid("force", format!("samples of {dim} values each")));
                }
                check_finite("force", values)?;
                let begins = first as f64 * interval;
                if begins > t_start * (1.0 + 1e-12) {
                    return Err(GearError::invalid(
                        "force",
                        format!("samples from t = {t_start} s at most, got samples from {begins} s"),
                    ));
                }
                let covered = (first as f64 + (values.len() / dim - 1) as f64) * interval;
                if covered < t_end * (1.0 - 1e-12) {
                    return Err(GearError::invalid(
                        "force",
                        format!("samples up to t = {t_end} s at least, got samples up to {covered} s"),
                    ));
                }
                Ok(())
            }
        }
    }

    /// The load at time `t` into `out` (`dim` values).
    pub fn eval(&self, t: f64, out: &mut [f64]) {
        match *self {
            Force::Constant(values) => out.copy_from_slice(values),
            Force::Sampled {
                interval,
                first,
                values,
            } => {
                let dim = out.len();
                let (i, w) = sample_weight(t / interval, first, values.len() / dim);
                let lo = &values[i * dim..(i + 1) * dim];
                if w == 0.0 {
                    out.copy_from_slice(lo);
                } else {
                    let hi = &values[(i + 1) * dim..(i + 2) * dim];
                    for ((o, a), b) in out.iter_mut().zip(lo).zip(hi) {
                        *o = a + w * (b - a);
                    }
                }
            }
        }
    }

    /// The load of a one-DOF system at time `t`.
    pub fn scalar(&self, t: f64) -> f64 {
        let mut f = [0.0];
        self.eval(t, &mut f);
        f[0]
    }

    pub fn is_constant(&self) -> bool {
        matches!(self, Force::Constant(_))
    }
}

/// Index into the `n` samples held (the first being global sample `first`) and interpolation
/// weight at global fractional position `x`. The rounding decisions use `x` itself, so they do
/// not depend on the window.
fn sample_weight(x: f64, first: u64, n: usize) -> (usize, f64) {
    let first = first as f64;
    let nearest = x.round();
    if (x - nearest).abs() <= 1e-9 + 1e-14 * x.abs() {
        return (((nearest.max(0.0) - first).max(0.0) as usize).min(n - 1), 0.0);
    }
    let below = x.floor().max(0.0);
    let i = (below - first).max(0.0) as usize;
    if i + 1 >= n {
        return (n - 1, 0.0);
    }
    (i, x - below)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sampled_force_is_exact_on_samples_and_linear_between() {
        let values = [0.0, 10.0, 30.0];
        let f = Force::Sampled {
            interval: 0.1,
            first: 0,
            values: &values,
        };
        assert_eq!(f.scalar(0.1), 10.0);
        assert_eq!(f.scalar(3.0 * 0.1), 30.0);
        assert!((f.scalar(0.15) - 20.0).abs() < 1e-12);
        assert!(f.validate(1, 0.0, 0.2).is_ok());
        assert!(f.validate(1, 0.0, 0.3).is_err());
    }

    #[test]
    fn a_window_of_samples_reads_the_same_loads_as_all_of_them() {
        let all: Vec<f64> = (0..1000).map(|i| (i as f64 * 0.37).sin()).collect();
        let whole = Force::Sampled {
            interval: 1e-3,
            first: 0,
            values: &all,
        };
        let window = Force::Sampled {
            interval: 1e-3,
            first: 400,
            values: &all[400..520],
        };
        assert!(window.validate(1, 0.4, 0.519).is_ok());
        assert!(window.validate(1, 0.39, 0.5).is_err());
        assert!(window.validate(1, 0.45, 0.52).is_err());
        for step in 0..=11_900 {
            let t = 0.4 + step as f64 * 1e-5;
            assert_eq!(window.scalar(t).to_bits(), whole.scalar(t).to_bits(), "t = {t}");
        }
    }

    #[test]
    fn vector_force_interpolates_each_component() {
        let values = [0.0, 1.0, 2.0, 3.0];
        let f = Force::Sampled {
            interval: 1.0,
            first: 0,
            values: &values,
        };
        let mut out = [0.0; 2];
        f.eval(0.5, &mut out);
        assert_eq!(out, [1.0, 2.0]);
        assert!(f.validate(3, 0.0, 1.0).is_err());
    }
}
