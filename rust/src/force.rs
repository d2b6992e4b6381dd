//! The external load of a system: constant, or sampled on a uniform grid and interpolated.
//!
//! A sampled load holds `dim` values per sample (row-major, sample `i` at time `i * interval`)
//! and is linear between samples. Times within rounding of a sample read that sample exactly,
//! so a load given at every internal step is applied as given.

use crate::error::{check_finite, check_positive, GearError, Result};

#[derive(Debug, Clone, Copy)]
pub enum Force<'a> {
    /// The same load at all times (`dim` values).
    Constant(&'a [f64]),
    /// Samples every `interval` s from t = 0.
    Sampled { interval: f64, values: &'a [f64] },
}

impl<'a> Force<'a> {
    /// Checks the values and that a sampled load covers `[0, t_end]`.
    pub fn validate(&self, dim: usize, t_end: f64) -> Result<()> {
        match *self {
            Force::Constant(values) => {
                if values.len() != dim {
                    return Err(GearError::invalid("force", format!("{dim} values, got {}", values.len())));
                }
                check_finite("force", values)
            }
            Force::Sampled { interval, values } => {
                check_positive("force interval", interval)?;
                if dim == 0 || values.len() % dim != 0 || values.is_empty() {
                    return Err(GearError::invalid("force", format!("samples of {dim} values each")));
                }
                check_finite("force", values)?;
                let covered = (values.len() / dim - 1) as f64 * interval;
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
            Force::Sampled { interval, values } => {
                let dim = out.len();
                let (i, w) = sample_weight(t / interval, values.len() / dim);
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

/// Sample index and interpolation weight at fractional position `x` among `n` samples.
fn sample_weight(x: f64, n: usize) -> (usize, f64) {
    let nearest = x.round();
    if (x - nearest).abs() <= 1e-9 + 1e-14 * x.abs() {
        return ((nearest.max(0.0) as usize).min(n - 1), 0.0);
    }
    let i = x.floor().max(0.0) as usize;
    if i + 1 >= n {
        return (n - 1, 0.0);
    }
    (i, x - i as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sampled_force_is_exact_on_samples_and_linear_between() {
        let values = [0.0, 10.0, 30.0];
        let f = Force::Sampled { interval: 0.1, values: &values };
        assert_eq!(f.scalar(0.1), 10.0);
        assert_eq!(f.scalar(3.0 * 0.1), 30.0);
        assert!((f.scalar(0.15) - 20.0).abs() < 1e-12);
        assert!(f.validate(1, 0.2).is_ok());
        assert!(f.validate(1, 0.3).is_err());
    }

    #[test]
    fn vector_force_interpolates_each_component() {
        let values = [0.0, 1.0, 2.0, 3.0];
        let f = Force::Sampled { interval: 1.0, values: &values };
        let mut out = [0.0; 2];
        f.eval(0.5, &mut out);
        assert_eq!(out, [1.0, 2.0]);
        assert!(f.validate(3, 1.0).is_err());
    }
}
