//! A long one-DOF run on several threads, by overlapped blocks.
//!
//! The output is cut into one block per thread. Block 0 starts from the true state; each later
//! block starts `overlap` samples early from the quasi-static state `u = F / k, v = 0` and
//! discards what it computes before its own first sample. The start state's influence decays
//! at the rate of the one-period map's Floquet multipliers, and never slower than the slowest
//! damped level (see [`overlap_samples`]), so the overlap makes each block agree with the
//! serial run to [`TOLERANCE`] of the response (a test checks 1e-12).
//! Without enough damping for that, or with too few samples per thread, the run is serial.
//! Unlike chunking, the result is not bit-identical to the serial run.

use super::periodic::periodic_state;
use super::sdof::{integrate, Method, Sdof, SdofOutput, SdofState};
use super::Grid;
use crate::error::{GearError, Result};
use crate::mesh_stiffness::Timeline;

/// What is left of a start state's error after the overlap, relative to it.
pub const TOLERANCE: f64 = 1e-14;

/// Output samples of overlap needed for [`TOLERANCE`], or None without the damping for it.
///
/// Two bounds, the smaller wins: the slowest damped level, `exp(-sigma_low t)`, which holds for
/// any load; and, under a constant load, the Floquet multipliers of the pattern's period
/// (`periodic::periodic_state`), which measure the decay the stiffness pattern actually gives
/// (with proportional damping about the mean-stiffness rate, faster than the slowest level's),
/// plus one period of margin for the transient's growth within a period.
pub fn overlap_samples<T: Timeline>(system: &Sdof, timeline: &T, grid: &Grid) -> Option<usize> {
    let sigma = system.damping.at(timeline.lowest_stiffness()) / (2.0 * system.mass);
    if !(sigma > 0.0) {
        return None;
    }
    let mut seconds = (1.0 / TOLERANCE).ln() / sigma;
    if let Ok(state) = periodic_state(system, timeline) {
        let period = timeline.segment_start(timeline.period_segments());
        if state.spectral_radius > 0.0 && period.is_finite() {
            let periods = TOLERANCE.ln() / state.spectral_radius.ln();
            seconds = seconds.min((periods.ceil() + 1.0) * period);
        }
    }
    let samples = (seconds * grid.rate() / grid.substeps() as f64).ceil();
    (samples.is_finite() && samples < usize::MAX as f64).then_some(samples as usize)
}

/// Like [`integrate`], on up to `threads` threads. Returns the number of threads used.
#[allow(clippy::too_many_arguments)]
pub fn integrate_overlapped<T: Timeline + Sync>(
    system: &Sdof,
    method: impl Into<Method>,
    timeline: &T,
    grid: &Grid,
    state: &mut SdofState,
    n_out: usize,
    out: SdofOutput,
    threads: usize,
) -> Result<usize> {
    let method = method.into();
    if threads == 0 {
        return Err(GearError::invalid("threads", "an integer >= 1"));
    }
    let block = n_out.div_ceil(threads.max(1));
    let overlap = overlap_samples(system, timeline, grid);
    let serial = match overlap {
        None => true,
        // Parallel only pays when the overlap is small against the block.
        Some(overlap) => threads == 1 || overlap >= block / 2,
    };
    if serial {
        integrate(system, method, timeline, grid, state, n_out, out)?;
        return Ok(1);
    }
    let overlap = overlap.unwrap_or(0) as u64;
    let substeps = grid.substeps();
    let first_sample = state.position.step / substeps;
    // The quasi-static start `u = F / k, v = 0` some samples before sample `start` of this run,
    // integrated up to it: a block's start state, within TOLERANCE of the serial run's.
    let warm_start = |start: usize| -> Result<SdofState> {
        let sample = (first_sample + start as u64).saturating_sub(overlap).max(first_sample);
        let step = sample * substeps;
        let k = timeline.segment_stiffness(timeline.segment_at(grid.time(step)));
        let u = system.force.scalar(grid.time(step)) / k;
        let mut warm = SdofState::new(timeline, grid, step, u, 0.0)?;
        let warm_up = (first_sample + start as u64 - sample) as usize;
        integrate(
            system,
            method,
            timeline,
            grid,
            &mut warm,
            warm_up,
            SdofOutput::default(),
        )?;
        Ok(warm)
    };
    let mut blocks = Vec::new();
    let mut rest = out;
    let mut start = 0;
    while start < n_out {
        let len = block.min(n_out - start);
        let (head, tail) = split(rest, len);
        blocks.push((start, len, head));
        rest = tail;
        start += len;
    }
    let results: Vec<Result<SdofState>> = std::thread::scope(|scope| {
        let handles: Vec<_> = blocks
            .into_iter()
            .map(|(start, len, out)| {
                let true_start = *state;
                let warm_start = &warm_start;
                scope.spawn(move || {
                    let mut block_state = if start == 0 { true_start } else { warm_start(start)? };
                    integrate(system, method, timeline, grid, &mut block_state, len, out)?;
                    Ok(block_state)
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err(GearError::Solver("a block's thread panicked".into())))
            })
            .collect()
    });
    let mut last = None;
    for result in results {
        last = Some(result?);
    }
    *state = last.expect("at least one block");
    Ok(threads)
}

/// The first `len` samples of each wanted output, and the rest.
fn split(out: SdofOutput<'_>, len: usize) -> (SdofOutput<'_>, SdofOutput<'_>) {
    let (u, u_rest) = cut(out.u, len);
    let (v, v_rest) = cut(out.v, len);
    let (a, a_rest) = cut(out.a, len);
    let (k, k_rest) = cut(out.k, len);
    (
        SdofOutput { u, v, a, k },
        SdofOutput {
            u: u_rest,
            v: v_rest,
            a: a_rest,
            k: k_rest,
        },
    )
}

/// An output not wanted (empty) stays empty on both sides.
fn cut(slice: &mut [f64], len: usize) -> (&mut [f64], &mut [f64]) {
    if slice.is_empty() {
        slice.split_at_mut(0)
    } else {
        slice.split_at_mut(len)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::force::Force;
    use crate::mesh_stiffness::RectangularMesh;
    use crate::newmark::sdof::Damping;
    use crate::newmark::Scheme;

    #[test]
    fn two_threads_reproduce_the_serial_run_to_1e_12() {
        let te = 60.0 / (22.0 * 550.0);
        let mut pinion = vec![1.0; 22];
        pinion[4] = 0.7;
        let mesh = RectangularMesh::new(6e7, 3e7, 1.66, te, pinion, vec![1.0; 44]).unwrap();
        let force = [967.0];
        let m = 0.10745;
        let system = Sdof {
            mass: m,
            damping: Damping::new(0.0, 0.1 * (m / 4.98e7f64).sqrt()).unwrap(),
            force: Force::Constant(&force),
        };
        let grid = Grid::new(20_000.0, 20).unwrap();
        let n = 40_000;
        let start = SdofState::new(&mesh, &grid, 0, 967.0 / 6e7, 0.0).unwrap();
        let run = |threads| {
            let (mut u, mut a) = (vec![0.0; n], vec![0.0; n]);
            let mut state = start;
            let used = integrate_overlapped(
                &system,
                Scheme::default(),
                &mesh,
                &grid,
                &mut state,
                n,
                SdofOutput {
                    u: &mut u,
                    a: &mut a,
                    ..Default::default()
                },
                threads,
            )
            .unwrap();
            (u, a, state, used)
        };
        let (u1, a1, s1, used1) = run(1);
        let (u2, a2, s2, used2) = run(2);
        assert_eq!((used1, used2), (1, 2));
        let rel = |x: &[f64], y: &[f64]| {
            let scale = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            x.iter().zip(y).fold(0.0f64, |m, (p, q)| m.max((p - q).abs())) / scale
        };
        assert!(rel(&u1, &u2) < 1e-12, "u: {}", rel(&u1, &u2));
        assert!(rel(&a1, &a2) < 1e-12, "a: {}", rel(&a1, &a2));
        assert_eq!(s1.position, s2.position);
        assert!((s1.u - s2.u).abs() < 1e-12 * u1.iter().fold(0.0f64, |m, v| m.max(v.abs())));
    }

    #[test]
    fn without_damping_the_run_stays_serial() {
        let mesh = RectangularMesh::healthy(6e7, 3e7, 1.66, 5e-3).unwrap();
        let force = [967.0];
        let system = Sdof {
            mass: 0.1,
            damping: Damping::new(0.0, 0.0).unwrap(),
            force: Force::Constant(&force),
        };
        let grid = Grid::new(20_000.0, 4).unwrap();
        let mut state = SdofState::new(&mesh, &grid, 0, 967.0 / 6e7, 0.0).unwrap();
        assert_eq!(overlap_samples(&system, &mesh, &grid), None);
        let used = integrate_overlapped(
            &system,
            Scheme::default(),
            &mesh,
            &grid,
            &mut state,
            1000,
            SdofOutput::default(),
            2,
        )
        .unwrap();
        assert_eq!(used, 1);
    }
}
