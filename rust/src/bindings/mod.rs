//! The Python extension `gearcore._gearcore`: the only place that names pyo3 and numpy.
//!
//! Each function borrows its arrays, calls a kernel with the GIL released, and moves the
//! result vectors into numpy arrays without copying. Validation is the kernels' job; here
//! `GearError` becomes one Python exception per kind (see [`to_py_err`]).

mod dynamics;
mod smooth;
mod spectral;

use std::panic::{catch_unwind, AssertUnwindSafe};

use numpy::ndarray::IntoDimension;
use numpy::{Element, PyArray, PyArrayDescrMethods, ToNpyDims, PY_ARRAY_API};
use pyo3::exceptions::{PyMemoryError, PyValueError};
use pyo3::prelude::*;

use crate::error::GearError;

pyo3::create_exception!(
    gearcore,
    SolverError,
    PyValueError,
    "A linear solve failed: an effective stiffness matrix that is not positive definite."
);

pub(crate) fn to_py_err(err: GearError) -> PyErr {
    match err {
        GearError::InvalidArgument { .. } => PyValueError::new_err(err.to_string()),
        GearError::OutOfMemory { .. } => PyMemoryError::new_err(err.to_string()),
        GearError::Solver(_) => SolverError::new_err(err.to_string()),
    }
}

/// Run `work` with the GIL released. A panic would be a bug in a kernel; it is reported as a
/// `SolverError` instead of a `PanicException`, which `except Exception` does not catch.
pub(crate) fn detached<T: Send>(py: Python<'_>, work: impl FnOnce() -> Result<T, GearError> + Send) -> PyResult<T> {
    py.detach(|| catch_unwind(AssertUnwindSafe(work)))
        .unwrap_or_else(|_| {
            Err(GearError::Solver(
                "internal error in a gearcore kernel (please report it)".into(),
            ))
        })
        .map_err(to_py_err)
}

/// An uninitialised float64 array allocated by numpy (`numpy.empty`), or numpy's MemoryError,
/// for a kernel's output. Kernels write it straight: numpy asks the kernel for huge pages on
/// large arrays, which makes writing fresh output memory about twice as fast as into 4 KiB
/// pages, and memory that the allocator recycles is not zeroed first (zeroing took a quarter
/// of a 10^6-step run). Every caller's kernel writes every element before the array is
/// returned (tests/test_outputs_written.py); after an error the array is dropped unread.
pub(crate) fn output_array<'py, I: IntoDimension>(
    py: Python<'py>,
    dims: I,
) -> PyResult<Bound<'py, PyArray<f64, I::Dim>>>
where
    I::Dim: ToNpyDims,
{
    let mut dims = dims.into_dimension();
    // SAFETY: the arguments are those of `PyArray::new`, whose only failure, a null pointer,
    // becomes the Python error that numpy set. The memory holds whatever bytes numpy's
    // allocator left there, each eight a valid f64, and the kernels only write it.
    unsafe {
        let ptr = PY_ARRAY_API.PyArray_Empty(
            py,
            dims.ndim_cint(),
            dims.as_dims_ptr(),
            f64::get_dtype(py).into_dtype_ptr(),
            0,
        );
        Ok(Bound::from_owned_ptr_or_err(py, ptr)?.cast_into_unchecked())
    }
}

/// The address ranges of fresh output arrays, whose pages a second thread faults in while a
/// kernel writes them. Writing fresh memory costs a page fault per page (the kernel zeroes
/// it), about as long as the arithmetic of the steps that fill it; populating the pages ahead
/// on the other core takes that off the writer's path. `MADV_POPULATE_WRITE` faults pages in
/// without touching their contents, so it cannot race with the writes.
pub(crate) struct FreshOutput(Vec<(usize, usize)>);

impl FreshOutput {
    /// Below this many bytes the thread costs more than it saves.
    const MIN_BYTES: usize = 8 << 20;
    const CHUNK: usize = 2 << 20;

    pub(crate) fn of(buffers: &[&[f64]]) -> Self {
        FreshOutput(
            buffers
                .iter()
                .map(|b| (b.as_ptr() as usize, std::mem::size_of_val(*b)))
                .collect(),
        )
    }

    fn worth_populating(&self) -> bool {
        let total: usize = self.0.iter().map(|(_, len)| len).sum();
        total >= Self::MIN_BYTES && cfg!(target_os = "linux")
    }

    /// Run `work`, a kernel on `threads` threads, while the pages are populated on a core it
    /// leaves free. Without a free core a third thread would slow the kernel's (by a quarter,
    /// two threads on two cores): see [`Self::for_the_kernel`].
    pub(crate) fn while_writing<T>(&self, threads: usize, work: impl FnOnce() -> T) -> T {
        if !self.worth_populating() || threads >= cores() {
            return work();
        }
        std::thread::scope(|scope| {
            scope.spawn(|| self.populate());
            work()
        })
    }

    /// Whether the kernel's own threads should populate the pages, `threads` of them taking
    /// all the cores (see `newmark::parallel::integrate_overlapped`).
    pub(crate) fn for_the_kernel(&self, threads: usize) -> bool {
        self.worth_populating() && threads > 1 && threads >= cores()
    }

    /// Chunk by chunk, every array at the same offset, in the order the kernel writes them.
    pub(crate) fn populate(&self) {
        let longest = self.0.iter().map(|(_, len)| *len).max().unwrap_or(0);
        for offset in (0..longest).step_by(Self::CHUNK) {
            for &(start, len) in &self.0 {
                if offset < len && !populate_range(start + offset, Self::CHUNK.min(len - offset)) {
                    return; // not supported here (Linux < 5.14): the writer faults its own pages
                }
            }
        }
    }
}

/// The cores this process may use, read once: `available_parallelism` reads the cgroup's files
/// on every call (tens of microseconds).
fn cores() -> usize {
    static CORES: std::sync::OnceLock<usize> = std::sync::OnceLock::new();
    *CORES.get_or_init(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// Fault in the whole pages inside `[start, start + len)` for writing; false if unsupported.
#[cfg(target_os = "linux")]
fn populate_range(start: usize, len: usize) -> bool {
    const PAGE: usize = 4096;
    let first = start.div_ceil(PAGE) * PAGE;
    let end = (start + len) / PAGE * PAGE;
    if end <= first {
        return true;
    }
    // SAFETY: madvise on pages of live allocations of ours; POPULATE_WRITE changes no contents.
    unsafe { libc::madvise(first as *mut libc::c_void, end - first, libc::MADV_POPULATE_WRITE) == 0 }
}

#[cfg(not(target_os = "linux"))]
fn populate_range(_start: usize, _len: usize) -> bool {
    false
}

#[pymodule]
mod _gearcore {
    #[pymodule_export]
    use super::dynamics::{integrate_ndof, integrate_sdof, periodic_state, FourierMesh, RectangularMesh};
    #[pymodule_export]
    use super::smooth::{integrate_ndof_smooth, integrate_sdof_smooth, TabulatedMesh};
    #[pymodule_export]
    use super::spectral::{
        cepstral_edit, complex_cepstrum, inverse_complex_cepstrum, lifter, periodogram, power_cepstrum, real_cepstrum,
        zoom_fft,
    };
    #[pymodule_export]
    use super::SolverError;
}
