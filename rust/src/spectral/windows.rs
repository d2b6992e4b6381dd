//! The windows that the spectral functions name, in their periodic ("DFT-even") forms, as
//! `scipy.signal.get_window(name, n)` gives them (`fftbins=True`): the symmetric window of
//! `n + 1` points without its last point, so that its DFT has the window's own sidelobes.
//!
//! ```text
//! cosine sums   w_k = sum_j (-1)^j a_j cos(2 pi j k / n)                    k = 0 .. n-1
//!   hann      a = 0.5, 0.5                hamming   a = 0.54, 0.46
//!   blackman  a = 0.42, 0.50, 0.08        flattop   a = 0.21557895, 0.41663158, 0.277263158,
//!                                                       0.083578947, 0.006947368
//! kaiser        w_k = I0(beta sqrt(1 - (2k/n - 1)^2)) / I0(beta)
//! boxcar        w_k = 1
//! ```
//!
//! A window of one sample is `[1]` whatever its name (scipy's convention). The boxcar is
//! returned as `None`, which the kernels take as "no window" without a pass of multiplications.

use std::f64::consts::PI;

use crate::error::{check_non_negative, try_zeros, GearError, Result};

/// The names, as the Python API spells them (aliases of scipy's `get_window` included).
pub const NAMES: &[&str] = &[
    "hann",
    "hanning",
    "hamming",
    "blackman",
    "flattop",
    "boxcar",
    "rectangular",
    "rect",
    "ones",
    "kaiser",
];

/// Above this beta, I0(beta) overflows float64 (I0(713) ~ 1e308).
const KAISER_MAX_BETA: f64 = 700.0;

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Window {
    Boxcar,
    /// A cosine sum of the coefficients `a_j`.
    Cosine(&'static [f64]),
    Kaiser {
        beta: f64,
    },
}

impl Window {
    /// The window a name (and, for the Kaiser window alone, its `beta`) stands for.
    pub fn from_name(name: &str, beta: Option<f64>) -> Result<Window> {
        let lower = name.to_ascii_lowercase();
        let window = match (lower.as_str(), beta) {
            ("hann" | "hanning", None) => Window::Cosine(&[0.5, 0.5]),
            ("hamming", None) => Window::Cosine(&[0.54, 0.46]),
            ("blackman", None) => Window::Cosine(&[0.42, 0.50, 0.08]),
            ("flattop", None) => Window::Cosine(&[0.21557895, 0.41663158, 0.277263158, 0.083578947, 0.006947368]),
            ("boxcar" | "rectangular" | "rect" | "ones", None) => Window::Boxcar,
            ("kaiser", Some(beta)) => {
                check_non_negative("window", beta)?;
                if beta > KAISER_MAX_BETA {
                    return Err(GearError::invalid(
                        "window",
                        format!("a Kaiser beta <= {KAISER_MAX_BETA} (I0(beta) must be finite), got {beta}"),
                    ));
                }
                Window::Kaiser { beta }
            }
            _ => {
                let listed: Vec<String> = NAMES[..NAMES.len() - 1].iter().map(|n| format!("'{n}'")).collect();
                let given = match beta {
                    Some(b) => format!("({name:?}, {b})"),
                    None => format!("{name:?}"),
                };
                return Err(GearError::invalid(
                    "window",
                    format!(
                        "one of {}, ('kaiser', beta) or an array of weights, got {given}",
                        listed.join(", ")
                    ),
                ));
            }
        };
        Ok(window)
    }

    /// The `n` weights (`n >= 1`), or `None` for the boxcar.
    pub fn weights(&self, n: usize) -> Result<Option<Vec<f64>>> {
        if n == 0 {
            return Err(GearError::invalid("nperseg", "a window of at least 1 sample, got 0"));
        }
        if *self == Window::Boxcar {
            return Ok(None);
        }
        let mut w = try_zeros(n)?;
        if n == 1 {
            w[0] = 1.0;
            return Ok(Some(w));
        }
        let (alpha, norm) = (n as f64 / 2.0, self.kaiser_norm());
        for (k, v) in w.iter_mut().enumerate() {
            *v = match *self {
                Window::Boxcar => 1.0,
                Window::Cosine(a) => {
                    let phase = 2.0 * PI * k as f64 / n as f64;
                    let mut sign = 1.0;
                    let mut sum = 0.0;
                    for (j, coefficient) in a.iter().enumerate() {
                        sum += sign * coefficient * (j as f64 * phase).cos();
                        sign = -sign;
                    }
                    sum
                }
                Window::Kaiser { beta } => {
                    let r = (k as f64 - alpha) / alpha;
                    bessel_i0(beta * (1.0 - r * r).max(0.0).sqrt()) / norm
                }
            };
        }
        Ok(Some(w))
    }
}

impl Window {
    /// I0(beta), the Kaiser window's peak, computed once per window.
    fn kaiser_norm(&self) -> f64 {
        match *self {
            Window::Kaiser { beta } => bessel_i0(beta),
            _ => 1.0,
        }
    }
}

/// The modified Bessel function I0 by its power series `sum_k ((x/2)^k / k!)^2`: every term is
/// positive, so the sum is accurate to a few ulps for the arguments a Kaiser window takes.
fn bessel_i0(x: f64) -> f64 {
    let quarter_square = x * x / 4.0;
    let (mut term, mut sum) = (1.0f64, 1.0f64);
    for k in 1..1000 {
        term *= quarter_square / (k * k) as f64;
        sum += term;
        if term < sum * 1e-17 {
            break;
        }
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bessel_i0_has_its_tabulated_values() {
        // Abramowitz and Stegun table 9.8 and the closed form at 0.
        assert_eq!(bessel_i0(0.0), 1.0);
        for (x, want) in [
            (1.0, 1.266_065_877_752_008),
            (5.0, 27.239_871_823_604_44),
            (20.0, 4.355_828_255_955_353e7),
        ] {
            assert!((bessel_i0(x) - want).abs() < 1e-14 * want, "I0({x}) = {}", bessel_i0(x));
        }
    }

    #[test]
    fn windows_have_their_closed_forms() {
        let hann = Window::from_name("Hann", None).unwrap().weights(4).unwrap().unwrap();
        let want = [0.0, 0.5, 1.0, 0.5];
        assert!(hann.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-15), "{hann:?}");
        // Every periodic window peaks at 1 in its middle sample (flattop: the sum of a_j).
        for name in ["hamming", "blackman", "kaiser"] {
            let beta = (name == "kaiser").then_some(8.6);
            let w = Window::from_name(name, beta).unwrap().weights(64).unwrap().unwrap();
            assert!((w[32] - 1.0).abs() < 1e-15, "{name}: {}", w[32]);
            // Periodic: symmetric about the middle, w_k = w_{n-k}.
            assert!((1..64).all(|k| (w[k] - w[64 - k]).abs() < 1e-15), "{name}");
        }
        let kaiser = Window::from_name("kaiser", Some(3.0))
            .unwrap()
            .weights(8)
            .unwrap()
            .unwrap();
        assert!((kaiser[0] - 1.0 / bessel_i0(3.0)).abs() < 1e-16);
        assert_eq!(Window::from_name("ones", None).unwrap().weights(5).unwrap(), None);
        assert_eq!(
            Window::from_name("hann", None).unwrap().weights(1).unwrap(),
            Some(vec![1.0])
        );
    }

    #[test]
    fn unknown_names_and_bad_parameters_are_errors_naming_the_window() {
        for (name, beta) in [
            ("hanm", None),
            ("hann", Some(1.0)),
            ("kaiser", None),
            ("kaiser", Some(-1.0)),
        ] {
            let err = Window::from_name(name, beta).unwrap_err();
            assert!(err.to_string().starts_with("window: expected"), "{err}");
        }
        assert!(Window::from_name("kaiser", Some(701.0)).is_err());
    }
}
