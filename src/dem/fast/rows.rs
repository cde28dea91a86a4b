//! Rows: one aligned (x, y, z, 0) word a grain, the only copy of each per-grain vector.

use super::*;

/// One grain's vector (x, y, z, 0) in one aligned 256-bit word: the AVX2 kernel and the
/// compaction load a pair's two rows with two loads instead of six gathers (Zen 3 gathers
/// cost several µops a lane), and the per-grain passes update a grain with one instruction.
/// The fourth lane stays 0: it starts 0 and every update adds or scales zeros there.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(32))]
pub(super) struct P4(pub(super) [f64; 4]);

impl P4 {
    #[inline(always)]
    pub(super) fn vec3(self) -> Vec3 {
        Vec3::new(self.0[0], self.0[1], self.0[2])
    }
}

/// A per-grain vector quantity (position, velocity, spin, force, torque), one [`P4`] row a
/// grain in slot order: the only copy, read by the kernel and written by the passes (two
/// layouts of the same state cost a packing pass and twice the cache, BENCHMARKS
/// "2026-12-22").
#[derive(Clone, Debug, Default)]
pub(super) struct Rows(pub(super) Vec<P4>);

impl Rows {
    pub(super) fn zeros(n: usize) -> Rows {
        Rows(vec![P4::default(); n])
    }

    pub(super) fn from_vecs(rows: impl Iterator<Item = Vec3>) -> Rows {
        Rows(rows.map(|p| P4([p.x, p.y, p.z, 0.0])).collect())
    }

    #[inline(always)]
    pub(super) fn get(&self, i: usize) -> Vec3 {
        self.0[i].vec3()
    }

    #[inline(always)]
    pub(super) fn add(&mut self, i: usize, v: Vec3) {
        let r = &mut self.0[i].0;
        r[0] += v.x;
        r[1] += v.y;
        r[2] += v.z;
    }

    pub(super) fn fill(&mut self, row: P4) {
        self.0.fill(row);
    }

    /// Rearrange so that new slot k holds old slot `order[k]`.
    pub(super) fn permute(&mut self, order: &[u32], scratch: &mut Vec<P4>) {
        scratch.clear();
        scratch.extend(order.iter().map(|&o| self.0[o as usize]));
        std::mem::swap(&mut self.0, scratch);
    }
}
