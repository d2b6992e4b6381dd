//! FFT plans, built once per length and shared by all threads.
//!
//! Planning a length costs about as much as several transforms of it (twiddle tables, and for
//! lengths with large prime factors a Rader or Bluestein inner plan), so plans are kept in a
//! small least-recently-used cache per kind. The cache is bounded on purpose: a plan holds
//! twiddle tables of the order of its length (about 130 MB for 2^24 points), and a long
//! session that analyses records of many lengths must not keep all of them alive. Each miss
//! builds its plan with a fresh `FftPlanner`, which is dropped afterwards, for the same reason
//! (the planner caches every sub-plan it ever made).
//!
//! A plan is an `Arc` to immutable tables: after the lookup, transforms run without the lock.

use std::sync::{Arc, Mutex, OnceLock};

use realfft::{ComplexToReal, ComplexToRealEven, ComplexToRealOdd, RealToComplex, RealToComplexEven, RealToComplexOdd};
use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};

use super::radix2_split::Twiddles;
use crate::error::{GearError, Result};

/// Plans kept per kind; a batch of analyses of one record uses one or two lengths.
const CAPACITY: usize = 8;

struct Lru<T: ?Sized> {
    entries: Vec<(usize, Arc<T>)>,
}

impl<T: ?Sized> Lru<T> {
    const fn new() -> Self {
        Lru { entries: Vec::new() }
    }

    fn get_or_insert(&mut self, len: usize, build: impl FnOnce() -> Arc<T>) -> Arc<T> {
        if let Some(i) = self.entries.iter().position(|(l, _)| *l == len) {
            let entry = self.entries.remove(i);
            let plan = Arc::clone(&entry.1);
            self.entries.push(entry);
            return plan;
        }
        if self.entries.len() >= CAPACITY {
            self.entries.remove(0);
        }
        let plan = build();
        self.entries.push((len, Arc::clone(&plan)));
        plan
    }
}

type Cache<T> = OnceLock<Mutex<Lru<T>>>;

static REAL_FORWARD: Cache<dyn RealToComplex<f64>> = OnceLock::new();
static REAL_INVERSE: Cache<dyn ComplexToReal<f64>> = OnceLock::new();
static FORWARD: Cache<dyn Fft<f64>> = OnceLock::new();
static INVERSE: Cache<dyn Fft<f64>> = OnceLock::new();
static TWIDDLES: Cache<Twiddles> = OnceLock::new();

fn lookup<T: ?Sized>(cache: &'static Cache<T>, len: usize, build: impl FnOnce() -> Arc<T>) -> Result<Arc<T>> {
    if len == 0 {
        return Err(GearError::invalid("n", "a transform length >= 1"));
    }
    let mutex = cache.get_or_init(|| Mutex::new(Lru::new()));
    // A poisoned lock only means another thread panicked while planning; the cache itself is
    // a list of complete entries and stays usable.
    let mut guard = mutex.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    Ok(guard.get_or_insert(len, build))
}

/// Real-input forward transform of `len` samples to `len / 2 + 1` bins.
pub fn real_forward(len: usize) -> Result<Arc<dyn RealToComplex<f64>>> {
    lookup(&REAL_FORWARD, len, || {
        let mut planner = FftPlanner::new();
        if len % 2 == 0 {
            Arc::new(RealToComplexEven::new(len, &mut planner))
        } else {
            Arc::new(RealToComplexOdd::new(len, &mut planner))
        }
    })
}

/// Inverse of [`real_forward`] (unnormalised: the result is `len` times the signal).
pub fn real_inverse(len: usize) -> Result<Arc<dyn ComplexToReal<f64>>> {
    lookup(&REAL_INVERSE, len, || {
        let mut planner = FftPlanner::new();
        if len % 2 == 0 {
            Arc::new(ComplexToRealEven::new(len, &mut planner))
        } else {
            Arc::new(ComplexToRealOdd::new(len, &mut planner))
        }
    })
}

/// Complex forward transform of `len` points.
pub fn forward(len: usize) -> Result<Arc<dyn Fft<f64>>> {
    lookup(&FORWARD, len, || FftPlanner::new().plan_fft_forward(len))
}

/// Complex inverse transform of `len` points (unnormalised).
pub fn inverse(len: usize) -> Result<Arc<dyn Fft<f64>>> {
    lookup(&INVERSE, len, || FftPlanner::new().plan_fft_inverse(len))
}

/// The twiddle factors of the radix-2 step of a transform of `len` points.
pub fn twiddles(len: usize) -> Result<Arc<Twiddles>> {
    lookup(&TWIDDLES, len, || Arc::new(Twiddles::new(len)))
}

/// realfft only fails on buffer lengths, which the callers size from the plan: reaching this
/// is a bug, reported as an error rather than a panic.
pub(crate) fn fft_error(err: realfft::FftError) -> GearError {
    GearError::Solver(format!("internal error in a real FFT ({err}); please report it"))
}

/// Forward real transform of `input` (overwritten) into `output`, with a reusable scratch.
pub(crate) fn rfft(
    plan: &dyn RealToComplex<f64>,
    input: &mut [f64],
    output: &mut [Complex64],
    scratch: &mut Vec<Complex64>,
) -> Result<()> {
    scratch.resize(plan.get_scratch_len(), Complex64::new(0.0, 0.0));
    plan.process_with_scratch(input, output, scratch).map_err(fft_error)
}

/// Inverse real transform of the bins `input` (overwritten) into `output`, unnormalised. The
/// imaginary parts of the DC bin and (even lengths) the Nyquist bin must be zero for a real
/// signal; they are set to zero here, so a rounding residue there is not an error.
pub(crate) fn irfft(
    plan: &dyn ComplexToReal<f64>,
    input: &mut [Complex64],
    output: &mut [f64],
    scratch: &mut Vec<Complex64>,
) -> Result<()> {
    if let Some(first) = input.first_mut() {
        first.im = 0.0;
    }
    if plan.len() % 2 == 0 {
        if let Some(last) = input.last_mut() {
            last.im = 0.0;
        }
    }
    scratch.resize(plan.get_scratch_len(), Complex64::new(0.0, 0.0));
    plan.process_with_scratch(input, output, scratch).map_err(fft_error)
}

/// In-place complex transform with a reusable scratch.
pub(crate) fn fft(plan: &dyn Fft<f64>, buffer: &mut [Complex64], scratch: &mut Vec<Complex64>) -> Result<()> {
    if buffer.len() != plan.len() {
        return Err(GearError::Solver(format!(
            "internal error: FFT of {} points given {} (please report it)",
            plan.len(),
            buffer.len()
        )));
    }
    scratch.resize(plan.get_inplace_scratch_len(), Complex64::new(0.0, 0.0));
    plan.process_with_scratch(buffer, scratch);
    Ok(())
}

/// A zero-filled complex vector, or `OutOfMemory` instead of an abort.
pub fn try_complex_zeros(len: usize) -> Result<Vec<Complex64>> {
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| GearError::OutOfMemory {
        bytes: len as u128 * 16,
    })?;
    v.resize(len, Complex64::new(0.0, 0.0));
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    // The cache itself, not the shared statics, which tests running in parallel also fill.
    #[test]
    fn plans_are_built_once_per_length_and_the_least_recent_goes_first() {
        let mut cache = Lru::<usize>::new();
        let mut built = 0;
        let mut get = |cache: &mut Lru<usize>, len: usize| {
            cache.get_or_insert(len, || {
                built += 1;
                Arc::new(len)
            })
        };
        let a = get(&mut cache, 4096);
        let b = get(&mut cache, 4096);
        assert!(Arc::ptr_eq(&a, &b));
        for len in 1..CAPACITY {
            get(&mut cache, len);
        }
        get(&mut cache, 4096); // the most recent again
        get(&mut cache, 9999); // evicts length 1, the least recent
        let c = get(&mut cache, 4096);
        assert!(Arc::ptr_eq(&a, &c));
        get(&mut cache, 1);
        assert_eq!(built, CAPACITY + 2);
    }
}
