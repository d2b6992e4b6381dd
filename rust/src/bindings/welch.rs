//! Bindings of Welch's estimate: the one-shot function over rows, the state that a streamed
//! run feeds chunk by chunk, and the power cepstrum of the spectrum it ends with.

use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

use super::spectral::{detrend_from, scaling_from, shaped, signals, window_values};
use super::{detached, to_py_err};
use crate::error::GearError;
use crate::spectral::cepstrum::power_cepstrum_of_spectrum as cepstrum_kernel;
use crate::spectral::welch::{welch as welch_kernel, Average, WelchOptions, WelchState as State};

fn average_from(name: &str) -> Result<Average, GearError> {
    match name {
        "mean" => Ok(Average::Mean),
        "median" => Ok(Average::Median),
        other => Err(GearError::invalid(
            "average",
            format!("'mean' or 'median', got {other:?}"),
        )),
    }
}

/// welch(x, fs, window, nperseg, noverlap, nfft, detrend, scaling, average) -> (rows, nfft // 2 + 1)
///
/// Welch estimates of the rows of `x`, as `scipy.signal.welch` (segments of nperseg samples
/// every nperseg - noverlap, each detrended, windowed and zero-padded to nfft).
///
/// >>> welch(np.ones((1, 8)), 1.0, None, 4, 2, None, "none", "spectrum", "mean")[0, 0]
/// 1.0
#[pyfunction]
#[pyo3(signature = (x, fs, window, nperseg, noverlap, nfft, detrend, scaling, average))]
#[allow(clippy::too_many_arguments)]
pub fn welch<'py>(
    py: Python<'py>,
    x: PyReadonlyArray2<'py, f64>,
    fs: f64,
    window: Option<PyReadonlyArray1<'py, f64>>,
    nperseg: usize,
    noverlap: usize,
    nfft: Option<usize>,
    detrend: &str,
    scaling: &str,
    average: &str,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (x, rows, n) = signals(&x)?;
    let window = window_values(&window)?;
    let (detrend, scaling, average) = (detrend_from(detrend), scaling_from(scaling), average_from(average));
    let out = detached(py, move || {
        let options = WelchOptions {
            fs,
            nperseg,
            noverlap,
            nfft,
            window: window.as_deref(),
            detrend: detrend?,
            scaling: scaling?,
            average: average?,
        };
        let values = welch_kernel(&x, n, &options)?;
        shaped(rows, nfft.unwrap_or(nperseg) / 2 + 1, values)
    })?;
    Ok(out.into_pyarray(py))
}

/// WelchState(fs, window, nperseg, noverlap, nfft, detrend, scaling, average)
///
/// A Welch estimate fed in chunks: `update(x)` adds samples, `estimate()` is the one-sided
/// estimate so far (the same numbers as `welch` of the concatenated chunks, to the bit).
///
/// >>> s = WelchState(1.0, None, 4, 2, None, "none", "spectrum", "mean")
/// >>> s.update(np.ones(5)); s.update(np.ones(3)); s.segments
/// 3
#[pyclass(module = "gearcore._gearcore")]
pub struct WelchState(State);

#[pymethods]
impl WelchState {
    #[new]
    #[pyo3(signature = (fs, window, nperseg, noverlap, nfft, detrend, scaling, average))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        fs: f64,
        window: Option<PyReadonlyArray1<'_, f64>>,
        nperseg: usize,
        noverlap: usize,
        nfft: Option<usize>,
        detrend: &str,
        scaling: &str,
        average: &str,
    ) -> PyResult<Self> {
        let window = window_values(&window)?;
        let options = WelchOptions {
            fs,
            nperseg,
            noverlap,
            nfft,
            window: window.as_deref(),
            detrend: detrend_from(detrend).map_err(to_py_err)?,
            scaling: scaling_from(scaling).map_err(to_py_err)?,
            average: average_from(average).map_err(to_py_err)?,
        };
        State::new(&options).map(WelchState).map_err(to_py_err)
    }

    /// Add the next samples (a 1-D float64 array, copied before the GIL is released).
    fn update(&mut self, py: Python<'_>, x: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        let samples = x.as_slice()?.to_vec();
        let state = &mut self.0;
        detached(py, move || state.update(&samples))
    }

    /// The one-sided estimate so far (zeros before the first complete segment).
    fn estimate<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.0.estimate().map_err(to_py_err)?.into_pyarray(py))
    }

    /// Forget every sample, keeping the settings.
    fn reset(&mut self) {
        self.0.reset();
    }

    /// Segments averaged so far.
    #[getter]
    fn segments(&self) -> usize {
        self.0.segments()
    }
}

/// power_cepstrum_of_spectrum(pxx, nfft, floor) -> (nfft,)
///
/// The power cepstrum IDFT{ln S} of a one-sided spectrum of an nfft-point transform (a Welch
/// estimate): S two-sided, its DC bin its neighbour's, floored at floor * max S.
///
/// >>> power_cepstrum_of_spectrum(np.ones(3), 4, 1e-16)
#[pyfunction]
#[pyo3(signature = (pxx, nfft, floor))]
pub fn power_cepstrum_of_spectrum<'py>(
    py: Python<'py>,
    pxx: PyReadonlyArray1<'py, f64>,
    nfft: usize,
    floor: f64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let pxx = pxx.as_slice()?.to_vec();
    let out = detached(py, move || cepstrum_kernel(&pxx, nfft, floor))?;
    Ok(out.into_pyarray(py))
}
