//! Memory for the kernels' output arrays.
//!
//! A long run's cost is as much in writing its fresh output as in its arithmetic: each new page
//! is faulted in and zeroed by the operating system on first write. Here large outputs get
//! huge pages (one fault per 2 MiB instead of 512) and, once freed, are kept for the next
//! outputs, which then meet no fault at all.

use std::ffi::c_void;
use std::sync::Mutex;

use numpy::ndarray::{Dimension, IntoDimension};
use numpy::npyffi::{get_type_object, NpyTypes, PyArrayObject, NPY_ARRAY_WRITEABLE};
use numpy::{Element, PyArray, PyArray1, PyArrayDescrMethods, ToNpyDims, PY_ARRAY_API};
use pyo3::prelude::*;

/// Array elements that every bit pattern makes a valid value of, so that an array of them can
/// start from whatever bytes its memory holds.
///
/// # Safety
/// Implement it only for types without invalid bit patterns (no bool, no enums, no pointers).
pub(crate) unsafe trait AnyBits: Element {}
// SAFETY: every 8 bytes are an f64, every 16 two of them.
unsafe impl AnyBits for f64 {}
unsafe impl AnyBits for numpy::Complex64 {}

/// An uninitialised array (float64 or complex128) for a kernel's output, or a MemoryError.
///
/// On Linux, large arrays get memory of their own ([`OutputMemory`]): aligned so that huge
/// pages cover all of it but the last partial 2 MiB (numpy's allocator asks for huge pages
/// too, but its memory starts anywhere within one, so up to 2 MiB at each end fall back to
/// 4 KiB pages), and kept for the next arrays when freed, so that a run repeated at one size
/// writes memory already faulted in. Smaller arrays, and all of them elsewhere, come from
/// numpy (`numpy.empty`).
/// Either way the memory holds whatever bytes were there (a freed array's values, or zeros):
/// every caller's kernel, and every caller of [`empty`], writes every element before the
/// array reaches a user (tests/dynamics/test_outputs_written.py), and after an error the array is
/// dropped unread.
pub(crate) fn output_array<'py, T: AnyBits, I: IntoDimension>(
    py: Python<'py>,
    dims: I,
) -> PyResult<Bound<'py, PyArray<T, I::Dim>>>
where
    I::Dim: ToNpyDims,
{
    let mut dims = dims.into_dimension();
    let bytes = dims.size_checked().and_then(|n| n.checked_mul(size_of::<T>()));
    let memory = bytes
        .filter(|&b| b >= OutputMemory::MIN_BYTES)
        .and_then(OutputMemory::new);
    let Some(memory) = memory else {
        // SAFETY: the arguments are those of `PyArray::new`, whose only failure, a null pointer,
        // becomes the Python error that numpy set. The memory holds whatever bytes numpy's
        // allocator left there, a valid T whatever they are, and the kernels only write it.
        return unsafe {
            let ptr = PY_ARRAY_API.PyArray_Empty(
                py,
                dims.ndim_cint(),
                dims.as_dims_ptr(),
                T::get_dtype(py).into_dtype_ptr(),
                0,
            );
            Ok(Bound::from_owned_ptr_or_err(py, ptr)?.cast_into_unchecked())
        };
    };
    let data = memory.start as *mut c_void;
    let owner = Bound::new(py, memory)?;
    // SAFETY: an array of `dims` T in C order over `data`, which holds at least that many bytes
    // (mapped for them; zeros or a freed array's values, valid T either way) and stays mapped while
    // `owner` lives; the array's base takes the reference to `owner`, so it lives as long as
    // the array. A null array is numpy's error, with `owner` (and the mapping) dropped.
    unsafe {
        let ptr = PY_ARRAY_API.PyArray_NewFromDescr(
            py,
            get_type_object(py, NpyTypes::PyArray_Type),
            T::get_dtype(py).into_dtype_ptr(),
            dims.ndim_cint(),
            dims.as_dims_ptr(),
            std::ptr::null_mut(),
            data,
            NPY_ARRAY_WRITEABLE,
            std::ptr::null_mut(),
        );
        let array = Bound::from_owned_ptr_or_err(py, ptr)?;
        // Steals the reference even when it fails (then the array, not yet owning anything,
        // is dropped with the error).
        if PY_ARRAY_API.PyArray_SetBaseObject(py, ptr as *mut PyArrayObject, owner.into_ptr()) < 0 {
            return Err(PyErr::fetch(py));
        }
        Ok(array.cast_into_unchecked())
    }
}

/// empty(n) -> float64 array of n values, uninitialised
///
/// An array from [`output_array`], for the Python layer's own large outputs (a simulation's
/// record, assembled from the kernel's chunks), which must write every value.
#[pyfunction]
pub fn empty(py: Python<'_>, n: usize) -> PyResult<Bound<'_, PyArray1<f64>>> {
    output_array(py, n)
}

/// The memory of a large output array (its `base`): an anonymous mapping that starts on a
/// 2 MiB boundary, advised for huge pages. When the array is freed the mapping is kept for the
/// next array of its size ([`KEPT`]), or unmapped.
#[pyclass(frozen, module = "gearcore._gearcore")]
pub(crate) struct OutputMemory {
    start: usize,
    len: usize,
}

/// Mappings of freed output arrays, oldest first, for the next arrays of their sizes: memory
/// written again costs no fault and no zeroing, which for fresh memory take as long as a
/// 10^6-step run's arithmetic (24 MB: 1.5 ms). At most [`KEPT_BYTES`] in all, as glibc keeps
/// up to 64 MiB of freed heap for reuse; numpy's own recycling of large arrays depends on what
/// else the process allocated in between.
static KEPT: Mutex<Vec<(usize, usize)>> = Mutex::new(Vec::new());
const KEPT_BYTES: usize = 64 << 20;

impl OutputMemory {
    /// From one huge page up; below it numpy's recycled memory serves as well.
    const MIN_BYTES: usize = HUGE_PAGE;

    /// Memory for at least `bytes`: a kept mapping that fits it (wasting at most a quarter of
    /// it), else a new one; None when the system refuses it (the caller then asks numpy, whose
    /// MemoryError names the size).
    fn new(bytes: usize) -> Option<OutputMemory> {
        let len = bytes.checked_next_multiple_of(page_size())?;
        Self::reuse(len).or_else(|| Self::map(len))
    }

    /// The most recently freed mapping that fits (its pages the likeliest still in cache).
    /// Never waits: the lock is only ever held briefly, with the GIL, and a child forked while
    /// another thread held it must not hang on it.
    fn reuse(len: usize) -> Option<OutputMemory> {
        let mut kept = KEPT.try_lock().ok()?;
        let index = kept
            .iter()
            .rposition(|&(_, kept_len)| kept_len >= len && kept_len - len <= len / 4)?;
        let (start, len) = kept.remove(index);
        Some(OutputMemory { start, len })
    }

    #[cfg(target_os = "linux")]
    fn map(len: usize) -> Option<OutputMemory> {
        // Reserve a huge page more than needed, then give back what lies outside the aligned part.
        let reserve = len.checked_add(HUGE_PAGE)?;
        // SAFETY: a new private anonymous mapping, shared with nothing; the munmaps return its
        // parts outside [start, start + len), which nothing refers to.
        unsafe {
            let base = libc::mmap(
                std::ptr::null_mut(),
                reserve,
                libc::PROT_READ | libc::PROT_WRITE,
                libc::MAP_PRIVATE | libc::MAP_ANONYMOUS,
                -1,
                0,
            );
            if base == libc::MAP_FAILED {
                return None;
            }
            let base = base as usize;
            let start = base.next_multiple_of(HUGE_PAGE);
            let (head, tail) = (start - base, base + reserve - (start + len));
            if head > 0 {
                libc::munmap(base as *mut c_void, head);
            }
            if tail > 0 {
                libc::munmap((start + len) as *mut c_void, tail);
            }
            // Without it (THP off, or "never") the pages are small: slower, not wrong.
            libc::madvise(start as *mut c_void, len, libc::MADV_HUGEPAGE);
            Some(OutputMemory { start, len })
        }
    }

    #[cfg(not(target_os = "linux"))]
    fn map(_len: usize) -> Option<OutputMemory> {
        None
    }
}

impl Drop for OutputMemory {
    fn drop(&mut self) {
        let Ok(mut kept) = KEPT.try_lock() else {
            return unmap(self.start, self.len);
        };
        if self.len > KEPT_BYTES {
            drop(kept);
            return unmap(self.start, self.len);
        }
        let mut total = self.len + kept.iter().map(|&(_, len)| len).sum::<usize>();
        let mut evicted = 0;
        while total > KEPT_BYTES {
            total -= kept[evicted].1;
            evicted += 1;
        }
        let evicted: Vec<_> = kept.drain(..evicted).collect();
        kept.push((self.start, self.len));
        drop(kept);
        for (start, len) in evicted {
            unmap(start, len);
        }
    }
}

/// Return a mapping made by [`OutputMemory::map`], whose array has been freed.
fn unmap(start: usize, len: usize) {
    #[cfg(target_os = "linux")]
    // SAFETY: nothing refers to the mapping any more: its array is freed and it is not kept.
    unsafe {
        libc::munmap(start as *mut c_void, len);
    }
}

/// The size of a transparent huge page on x86-64 and on 4 KiB-page arm64 (elsewhere the
/// alignment is merely unneeded).
const HUGE_PAGE: usize = 2 << 20;

pub(crate) fn page_size() -> usize {
    #[cfg(target_os = "linux")]
    // SAFETY: sysconf reads a constant of the system.
    let size = unsafe { libc::sysconf(libc::_SC_PAGESIZE) };
    #[cfg(not(target_os = "linux"))]
    let size = 4096;
    usize::try_from(size).unwrap_or(4096).max(1)
}
