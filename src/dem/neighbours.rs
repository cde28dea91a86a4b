//! Neighbour search: a Verlet list with a skin, built with a cell grid (SPEC §3).
//!
//! The list holds every pair closer than 2R + skin when it was built; it stays valid until
//! some sphere has moved more than skin/2 since, because then no pair outside the list can
//! have come into contact. Brute force ([`brute_force_pairs`]) is the reference in the tests.
//! The same list keeps the (sphere, wall) candidates closer than R + skin in the frame of the
//! box, valid until a sphere has moved skin/2 relative to the box.

use crate::dem::walls::{BoxWalls, Wall};
use crate::dem::Vec3;

/// Skin of the Verlet list as a fraction of R. Measured with `pdamp bench`: 0.05 R beats 0.1 R and
/// 0.2 R on both the settled and the shaken bed (fewer listed pairs out of contact).
pub const SKIN_FRACTION: f64 = 0.05;

pub struct NeighbourList {
    /// Pair cut-off at build time, 2R + skin, m.
    cutoff: f64,
    /// Largest displacement since the last build before a rebuild is due, skin/2, m.
    trigger: f64,
    pairs: Vec<(u32, u32)>,
    walls: Vec<(u32, Wall)>,
    reference: Vec<Vec3>,
    /// Box floor height at the last build, m.
    reference_floor: f64,
    radius: f64,
    cell_head: Vec<u32>,
    cell_next: Vec<u32>,
    builds: u64,
}

const EMPTY: u32 = u32::MAX;

/// What the displacement check found.
pub enum ListStatus {
    Valid,
    Rebuilt,
    /// Particle index whose position is not finite.
    NonFinite(usize),
}

impl NeighbourList {
    pub fn new(radius: f64, skin: f64, n: usize) -> Self {
        NeighbourList {
            cutoff: 2.0 * radius + skin,
            trigger: 0.5 * skin,
            pairs: Vec::with_capacity(8 * n),
            walls: Vec::with_capacity(2 * n),
            reference: vec![Vec3::zeros(); n],
            reference_floor: 0.0,
            radius,
            cell_head: Vec::new(),
            cell_next: vec![EMPTY; n],
            builds: 0,
        }
    }

    pub fn pairs(&self) -> &[(u32, u32)] {
        &self.pairs
    }

    /// (sphere, wall) candidates: every wall within R + skin of the centre at the last build.
    pub fn wall_candidates(&self) -> &[(u32, Wall)] {
        &self.walls
    }

    pub fn builds(&self) -> u64 {
        self.builds
    }

    /// Rebuild the list if any sphere moved more than skin/2 since the last build, in the lab
    /// frame (pairs) or relative to the box (walls). A non-finite position is reported
    /// instead (the likely cause of a blow-up).
    pub fn update(&mut self, x: &[Vec3], walls: &BoxWalls, floor_z: f64) -> ListStatus {
        let t2 = self.trigger * self.trigger;
        let box_shift = Vec3::new(0.0, 0.0, floor_z - self.reference_floor);
        let mut stale = self.builds == 0;
        for (i, (p, r)) in x.iter().zip(&self.reference).enumerate() {
            let d = p - r;
            let lab = d.norm_squared();
            if !lab.is_finite() {
                return ListStatus::NonFinite(i);
            }
            stale |= lab > t2 || (d - box_shift).norm_squared() > t2;
        }
        if stale {
            self.rebuild(x, walls, floor_z);
            ListStatus::Rebuilt
        } else {
            ListStatus::Valid
        }
    }

    /// Build the list now with a cell grid of cell size ≥ cut-off.
    pub fn rebuild(&mut self, x: &[Vec3], walls: &BoxWalls, floor_z: f64) {
        self.builds += 1;
        self.pairs.clear();
        self.walls.clear();
        self.reference.clear();
        self.reference.extend_from_slice(x);
        self.reference_floor = floor_z;
        let reach = self.radius + 2.0 * self.trigger;
        for (i, p) in x.iter().enumerate() {
            for (wall, distance, _) in walls.distances(p, floor_z) {
                if distance < reach {
                    self.walls.push((i as u32, wall));
                }
            }
        }
        if x.len() < 2 {
            return;
        }
        let mut lo = x[0];
        let mut hi = x[0];
        for p in x {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let c = self.cutoff;
        let dims = [0, 1, 2].map(|k| (((hi[k] - lo[k]) / c).floor() as usize + 1).max(1));
        let ncell = dims[0] * dims[1] * dims[2];
        self.cell_head.clear();
        self.cell_head.resize(ncell, EMPTY);
        self.cell_next.resize(x.len(), EMPTY);
        let cell_of = |p: &Vec3| -> [usize; 3] {
            [0, 1, 2].map(|k| (((p[k] - lo[k]) / c) as usize).min(dims[k] - 1))
        };
        for (i, p) in x.iter().enumerate() {
            let [a, b, d] = cell_of(p);
            let id = (d * dims[1] + b) * dims[0] + a;
            self.cell_next[i] = self.cell_head[id];
            self.cell_head[id] = i as u32;
        }
        let c2 = c * c;
        for (i, p) in x.iter().enumerate() {
            let [a, b, d] = cell_of(p);
            for dz in d.saturating_sub(1)..=(d + 1).min(dims[2] - 1) {
                for dy in b.saturating_sub(1)..=(b + 1).min(dims[1] - 1) {
                    for dx in a.saturating_sub(1)..=(a + 1).min(dims[0] - 1) {
                        let mut j = self.cell_head[(dz * dims[1] + dy) * dims[0] + dx];
                        while j != EMPTY {
                            // Each pair once, with i < j.
                            if (j as usize) > i && (x[j as usize] - p).norm_squared() < c2 {
                                self.pairs.push((i as u32, j));
                            }
                            j = self.cell_next[j as usize];
                        }
                    }
                }
            }
        }
        // A fixed order keeps the force sums, and so the run, bit-reproducible.
        self.pairs.sort_unstable();
    }
}

/// All pairs i < j closer than `cutoff`, by brute force: the reference for the tests.
pub fn brute_force_pairs(x: &[Vec3], cutoff: f64) -> Vec<(u32, u32)> {
    let mut out = Vec::new();
    for i in 0..x.len() {
        for j in i + 1..x.len() {
            if (x[i] - x[j]).norm() < cutoff {
                out.push((i as u32, j as u32));
            }
        }
    }
    out
}
