//! The stride tables of [`super`]: under a constant load, the `substeps` steps from one
//! output sample to the next composed once per pair of curves at nodes a few steps apart and
//! interpolated between them (see the module notes of [`super`]).

use std::collections::HashMap;

use crate::newmark::sdof::Damping;
use crate::newmark::Grid;
use crate::tabulated_mesh::{SegmentCurves, TabulatedMesh};

/// An affine map of the state: `u1 = uu u + uv v + bu`, likewise v1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Map2 {
    pub(super) uu: f64,
    pub(super) uv: f64,
    pub(super) bu: f64,
    pub(super) vu: f64,
    pub(super) vv: f64,
    pub(super) bv: f64,
}

impl Map2 {
    pub(super) const IDENTITY: Map2 = Map2 {
        uu: 1.0,
        uv: 0.0,
        bu: 0.0,
        vu: 0.0,
        vv: 1.0,
        bv: 0.0,
    };

    #[inline(always)]
    pub(super) fn apply(&self, u: f64, v: f64) -> (f64, f64) {
        (
            self.uu * u + (self.uv * v + self.bu),
            self.vu * u + (self.vv * v + self.bv),
        )
    }

    /// `self` then `next`.
    #[inline(always)]
    pub(super) fn then(&self, next: &Map2) -> Map2 {
        let (bu, bv) = next.apply(self.bu, self.bv);
        Map2 {
            uu: next.uu * self.uu + next.uv * self.vu,
            uv: next.uu * self.uv + next.uv * self.vv,
            bu,
            vu: next.vu * self.uu + next.vv * self.vu,
            vv: next.vu * self.uv + next.vv * self.vv,
            bv,
        }
    }
}

/// The system and scheme constants a step needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Law {
    pub(super) mass: f64,
    pub(super) damping: Damping,
    pub(super) gamma: f64,
    pub(super) beta: f64,
}

impl Law {
    /// The Newmark step of length `h` from stiffness `k0` to `k1` and load `f0` to `f1` as a
    /// map of (u, v): the predictor from (u, v) and `a0 = (f0 - c0 v - k0 u) / m` to (u~, v~),
    /// then the corrector (module notes).
    #[inline(always)]
    pub(super) fn step(&self, h: f64, k0: f64, k1: f64, f0: f64, f1: f64) -> Map2 {
        let (gamma, beta, m) = (self.gamma, self.beta, self.mass);
        let (c0, c1) = (self.damping.at(k0), self.damping.at(k1));
        let hh = h * h;
        let (p, q) = (hh * (0.5 - beta) / m, h * (1.0 - gamma) / m);
        let (pu, pv, pf) = (1.0 - p * k0, h - p * c0, p * f0);
        let (qu, qv, qf) = (-q * k0, 1.0 - q * c0, q * f0);
        let r = 1.0 / (m + gamma * h * c1 + beta * hh * k1);
        let (e, g) = (beta * hh * r, gamma * h * r);
        let (cu, cv, cf) = (1.0 - e * k1, -e * c1, e * f1);
        let (du, dv, df) = (-g * k1, 1.0 - g * c1, g * f1);
        Map2 {
            uu: cu * pu + cv * qu,
            uv: cu * pv + cv * qv,
            bu: cu * pf + cv * qf + cf,
            vu: du * pu + dv * qu,
            vv: du * pv + dv * qv,
            bv: du * pf + dv * qf + df,
        }
    }

    /// The acceleration of the equation of motion, m/s^2.
    #[inline(always)]
    pub(super) fn acceleration(&self, k: f64, u: f64, v: f64, f: f64) -> f64 {
        (f - self.damping.at(k) * v - k * u) / self.mass
    }
}

/// How strides are tabulated for a run: the node spacing `q` steps, `r` blocks of it and `e`
/// more steps per stride (`substeps = r q + e`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct StridePlan {
    pub(super) force: f64,
    pub(super) h: f64,
    /// Position advanced per internal step, mesh periods.
    pub(super) dtau: f64,
    pub(super) substeps: u64,
    pub(super) r: u64,
    pub(super) q: u64,
    pub(super) e: u64,
}

/// Substeps below which a stride is cheaper stepped than interpolated with its table built.
pub(super) const MIN_TABULATED_SUBSTEPS: u64 = 16;
/// Node spacing in units of the curves' sample spacing.
pub(super) const NODE_SPACING: f64 = 1.0 / 64.0;
/// Blocks per stride beyond which a node spacing of a few steps does not pay.
pub(super) const MAX_BLOCKS: u64 = 1024;

impl StridePlan {
    /// The plan of a run under the constant load `force`, or None where tables do not pay.
    pub(super) fn new(mesh: &TabulatedMesh, grid: &Grid, force: f64) -> Option<Self> {
        let substeps = grid.substeps();
        let dtau = grid.step_length() / mesh.mesh_period();
        // Nodes 1/64 of the curves' sample spacing apart: the stride maps are as smooth as
        // the Catmull-Rom curves, whose cubics change at every sample, and the error of the
        // interpolation falls as the fourth power of the spacing (3e-9, 3e-11, 2e-12, 2e-13,
        // 2e-14 of the static deflection at 1/4 .. 1/64 in the test below; a cracked tooth
        // over 0.03 s from the static start, tests/dynamics/test_smooth_torsional.py, needed 1/64).
        // At most a stride apart: nodes a block of steps apart, `r >= 1` blocks per stride.
        let q = ((NODE_SPACING / mesh.samples_per_period() / dtau).floor() as u64).min(substeps);
        if q < 1 || substeps < MIN_TABULATED_SUBSTEPS {
            return None;
        }
        let (r, e) = (substeps / q, substeps % q);
        (r <= MAX_BLOCKS).then_some(StridePlan {
            force,
            h: grid.step_length(),
            dtau,
            substeps,
            r,
            q,
            e,
        })
    }
}

/// The stride maps of one segment's pair curves at nodes `tau0 + i q dtau`, every stride that
/// starts at a node and ends within the segment, and the maps of the `q`-step blocks from
/// the same nodes (the parts of strides cut by a breakpoint, a block at a time).
#[derive(Debug)]
pub(super) struct StrideTable {
    pub(super) tau0: f64,
    pub(super) inv_spacing: f64,
    pub(super) nodes: Vec<Map2>,
    pub(super) blocks: Vec<Map2>,
    /// Runs of [`LONG`] blocks from every node (empty when the segment is too short).
    pub(super) long_blocks: Vec<Map2>,
}

/// Blocks in a long run: a stride cut by a breakpoint takes them first, then single blocks.
pub(super) const LONG: usize = 16;

impl StrideTable {
    /// Steps once over the segment: blocks of `q` steps from each node and the first `e` steps
    /// of each block, then each node's stride as `r` blocks and `e` steps. None when the
    /// segment holds fewer than four strides.
    pub(super) fn build(
        law: &Law,
        mesh: &TabulatedMesh,
        curves: SegmentCurves,
        plan: &StridePlan,
    ) -> Option<StrideTable> {
        let StridePlan {
            force,
            h,
            dtau,
            substeps,
            r,
            q,
            e,
        } = *plan;
        let (lo, hi) = mesh.phase_range(curves);
        let spacing = q as f64 * dtau;
        let last = ((hi - lo - substeps as f64 * dtau) / spacing).floor();
        if !(last >= 3.0) {
            return None;
        }
        let last = last as usize;
        let n_blocks = last + r as usize;
        let (mut blocks, mut heads) = (Vec::with_capacity(n_blocks), Vec::with_capacity(n_blocks + 1));
        // A block's map is the steps applied to the unit states and to rest under the load:
        // three columns (u, v, a) stepped by the textbook step, each starting from the
        // acceleration of the equation of motion (half the work of composing step maps).
        let Law {
            mass: m,
            damping,
            gamma,
            beta,
        } = *law;
        let (hh, gh) = (h * h, gamma * h);
        let (bhh, cu, cv) = (beta * hh, hh * (0.5 - beta), h * (1.0 - gamma));
        let loads = [0.0, 0.0, force];
        let as_map = |c: &[[f64; 3]; 3]| Map2 {
            uu: c[0][0],
            vu: c[0][1],
            uv: c[1][0],
            vv: c[1][1],
            bu: c[2][0],
            bv: c[2][1],
        };
        let mut k0 = mesh.stiffness_at_phase(curves, lo);
        let mut step = 0u64;
        let (mut cubic, mut piece_start, mut piece_end) = ([0.0; 4], 0u64, 0u64);
        for j in 0..=n_blocks {
            let mut columns = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]];
            for (column, f) in columns.iter_mut().zip(loads) {
                column[2] = law.acceleration(k0, column[0], column[1], f);
            }
            let steps = if j < n_blocks { q } else { e };
            for i in 0..steps {
                if i == e {
                    heads.push(as_map(&columns));
                }
                if step == piece_end {
                    let (c, n) = mesh.local_cubic(curves, lo + step as f64 * dtau, dtau, u64::MAX);
                    (cubic, piece_start, piece_end) = (c, step, step + n);
                }
                step += 1;
                let x = (step - piece_start) as f64;
                let k1 = ((cubic[0] * x + cubic[1]) * x + cubic[2]) * x + cubic[3];
                let c1 = damping.at(k1);
                let r = 1.0 / (m + gh * c1 + bhh * k1);
                for (column, f) in columns.iter_mut().zip(loads) {
                    let [u, v, a] = *column;
                    let (u_pred, v_pred) = (u + h * v + cu * a, v + cv * a);
                    let a1 = (f - c1 * v_pred - k1 * u_pred) * r;
                    *column = [u_pred + bhh * a1, v_pred + gh * a1, a1];
                }
                k0 = k1;
            }
            if j < n_blocks {
                blocks.push(as_map(&columns));
            } else {
                heads.push(as_map(&columns));
            }
        }
        // Each node's r blocks by doubling: runs of 2^l blocks from every node, the runs of
        // r's binary digits composed in order (log2 r products per node, not r).
        let mut nodes = vec![Map2::IDENTITY; last + 1];
        let (mut runs, mut width, mut done, mut digits) = (blocks.clone(), 1usize, 0usize, r);
        let mut long_blocks = Vec::new();
        loop {
            if width == LONG {
                long_blocks = runs.clone();
            }
            if digits & 1 == 1 {
                for (i, node) in nodes.iter_mut().enumerate() {
                    *node = node.then(&runs[i + done]);
                }
                done += width;
            }
            digits >>= 1;
            if digits == 0 {
                break;
            }
            double(&mut runs, width);
            width *= 2;
        }
        // r < 16: the doubling stopped short of long runs; build them on.
        while width < LONG && runs.len() > width + 3 {
            double(&mut runs, width);
            width *= 2;
            if width == LONG {
                long_blocks = runs.clone();
            }
        }
        if long_blocks.len() < 4 {
            long_blocks.clear();
        }
        for (i, node) in nodes.iter_mut().enumerate() {
            *node = node.then(&heads[i + r as usize]);
        }
        Some(StrideTable {
            tau0: lo,
            inv_spacing: 1.0 / spacing,
            nodes,
            blocks,
            long_blocks,
        })
    }

    /// The stride that starts at position `tau`.
    #[inline]
    pub(super) fn stride(&self, tau: f64) -> Map2 {
        Self::interpolate(&self.nodes, (tau - self.tau0) * self.inv_spacing)
    }

    /// The block of `q` steps that starts at position `tau`.
    #[inline]
    pub(super) fn block(&self, tau: f64) -> Map2 {
        Self::interpolate(&self.blocks, (tau - self.tau0) * self.inv_spacing)
    }

    /// The run of [`LONG`] blocks that starts at position `tau`, if the table has them.
    #[inline]
    pub(super) fn long_block(&self, tau: f64) -> Option<Map2> {
        (!self.long_blocks.is_empty())
            .then(|| Self::interpolate(&self.long_blocks, (tau - self.tau0) * self.inv_spacing))
    }

    /// The map at `x` node spacings from the first node: the cubic through the four nodes
    /// around it (the first or last four near the segment's ends).
    #[inline]
    pub(super) fn interpolate(nodes: &[Map2], x: f64) -> Map2 {
        // Truncation is the floor here (x >= 1), without the library call of `floor`.
        let i = (x.max(1.0) as usize).min(nodes.len() - 3);
        let f = x - i as f64;
        let (fm, f1, f2) = (f + 1.0, f - 1.0, f - 2.0);
        let w = [
            -f * f1 * f2 / 6.0,
            0.5 * fm * f1 * f2,
            -0.5 * fm * f * f2,
            fm * f * f1 / 6.0,
        ];
        let n = &nodes[i - 1..i + 3];
        let mix = |g: fn(&Map2) -> f64| w[0] * g(&n[0]) + w[1] * g(&n[1]) + w[2] * g(&n[2]) + w[3] * g(&n[3]);
        Map2 {
            uu: mix(|m| m.uu),
            uv: mix(|m| m.uv),
            bu: mix(|m| m.bu),
            vu: mix(|m| m.vu),
            vv: mix(|m| m.vv),
            bv: mix(|m| m.bv),
        }
    }
}

/// Runs of `width` blocks from every node to runs of twice as many, in place: run `j` then run
/// `j + width`, the latter not yet overwritten as `j` rises (the same products as a new vector,
/// without allocating and faulting in one per doubling).
fn double(runs: &mut Vec<Map2>, width: usize) {
    let n = runs.len() - width;
    for j in 0..n {
        runs[j] = runs[j].then(&runs[j + width]);
    }
    runs.truncate(n);
}

/// The pair of curves a segment follows (its entering and leaving tooth pairs' classes).
type Pairs = (usize, Option<usize>);

/// The tables of a run, built when a stride first needs its segment's curves, and kept with
/// the mesh for the next call of the same system, scheme and grid.
pub(super) struct StrideTables {
    pub(super) plan: StridePlan,
    pub(super) law: Law,
    built: Vec<Option<StrideTable>>,
    index: HashMap<Pairs, usize>,
    /// The last lookup: consecutive strides mostly stay in one segment, and hashing the key
    /// at every stride cost 15 % of a run.
    last: Option<(Pairs, usize)>,
}

impl StrideTables {
    pub(super) fn new(plan: StridePlan, law: Law) -> Self {
        StrideTables {
            plan,
            law,
            built: Vec::new(),
            index: HashMap::new(),
            last: None,
        }
    }

    /// The table of the segment following `curves`, built by `build` when first asked for.
    pub(super) fn get_or_build(
        &mut self,
        pairs: Pairs,
        build: impl FnOnce(&Law, &StridePlan) -> Option<StrideTable>,
    ) -> Option<&StrideTable> {
        let i = match self.last {
            Some((last, i)) if last == pairs => i,
            _ => {
                let i = match self.index.get(&pairs) {
                    Some(&i) => i,
                    None => {
                        self.built.push(build(&self.law, &self.plan));
                        self.index.insert(pairs, self.built.len() - 1);
                        self.built.len() - 1
                    }
                };
                self.last = Some((pairs, i));
                i
            }
        };
        self.built[i].as_ref()
    }
}
