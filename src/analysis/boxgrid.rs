//! TISEAN's box-assisted neighbour search (Hegger, Kantz & Schreiber 1999), kept in box
//! order: points keyed by two coordinates are put in square boxes of side ε, box indices
//! wrapped modulo G = 1024. Every point within ε of a query in both coordinates lies in the
//! 3×3 boxes around the query's box, so a search there followed by the full distance test is
//! exact; wrapping only adds candidates that the distance test rejects. Boxes of side ε/r
//! searched (2r+1)² at a time do the same with fewer candidates ((2r+1)²/r² box areas of ε²
//! instead of 9).
//!
//! Unlike TISEAN's linked lists the points are sorted by box (and by index within a box), so
//! the three boxes of a row of the 3×3 are one contiguous run: a search reads a few
//! contiguous stretches, and a caller can keep its coordinates in the same order
//! ([`BoxGrid::gather`]) and test candidates in vectorised passes.

use std::ops::Range;

/// Boxes per axis, G (TISEAN's `false_nearest` uses 1024, `lyap_k` 128).
pub const BOXES: usize = 1024;
const MASK: usize = BOXES - 1;

pub struct BoxGrid {
    eps: f64,
    /// Points of box c are `order[start[c]..start[c + 1]]`, ascending.
    start: Vec<u32>,
    order: Vec<u32>,
}

/// TISEAN's box index of a coordinate (rescaled data ≥ 0): `(long)(a/ε) & (G − 1)`.
#[inline]
pub fn box_index(a: f64, eps: f64) -> usize {
    ((a / eps) as i64 as usize) & MASK
}

impl BoxGrid {
    /// Points 0..count in boxes of side `eps` by their keys (a, b).
    pub fn new(eps: f64, count: usize, key: impl Fn(usize) -> (f64, f64)) -> BoxGrid {
        let cell = |j: usize| {
            let (a, b) = key(j);
            box_index(a, eps) * BOXES + box_index(b, eps)
        };
        let cells: Vec<u32> = (0..count).map(|j| cell(j) as u32).collect();
        let mut start = vec![0u32; BOXES * BOXES + 1];
        for &c in &cells {
            start[c as usize + 1] += 1;
        }
        for c in 0..BOXES * BOXES {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut order = vec![0u32; count];
        for (j, &c) in cells.iter().enumerate() {
            order[fill[c as usize] as usize] = j as u32;
            fill[c as usize] += 1;
        }
        BoxGrid { eps, start, order }
    }

    /// The stored points in box order: position p holds point `order()[p]`.
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// `f(j)` for every stored point, in box order (a column for vectorised candidate tests).
    pub fn gather(&self, f: impl Fn(usize) -> f64) -> Vec<f64> {
        self.order.iter().map(|&j| f(j as usize)).collect()
    }

    /// The positions (into [`BoxGrid::order`]) of the points in the (2r+1)² boxes around
    /// key (a, b), r = `reach` ≤ [`MAX_REACH`]: one range per row of boxes, more where a row
    /// wraps. With boxes of side ε/r these hold every point within ε in both keys.
    #[inline]
    pub fn near(&self, a: f64, b: f64, reach: usize) -> Near {
        debug_assert!((1..=MAX_REACH).contains(&reach));
        let (x, y) = (box_index(a, self.eps), box_index(b, self.eps));
        let mut near = Near {
            ranges: std::array::from_fn(|_| 0..0),
            len: 0,
        };
        let at = |xx: usize, yy: usize| self.start[xx * BOXES + yy] as usize;
        let end = |xx: usize, yy: usize| self.start[xx * BOXES + yy + 1] as usize;
        for dx in 0..=2 * reach {
            let xx = (x + BOXES - reach + dx) & MASK;
            if y >= reach && y + reach <= MASK {
                near.push(at(xx, y - reach)..end(xx, y + reach));
            } else {
                for dy in 0..=2 * reach {
                    let yy = (y + BOXES - reach + dy) & MASK;
                    near.push(at(xx, yy)..end(xx, yy));
                }
            }
        }
        near
    }
}

/// The largest `reach` of [`BoxGrid::near`].
pub const MAX_REACH: usize = 3;

/// Ranges of positions from [`BoxGrid::near`].
pub struct Near {
    ranges: [Range<usize>; (2 * MAX_REACH + 1) * (2 * MAX_REACH + 1)],
    len: usize,
}

impl Near {
    #[inline]
    fn push(&mut self, r: Range<usize>) {
        self.ranges[self.len] = r;
        self.len += 1;
    }

    pub fn ranges(&self) -> &[Range<usize>] {
        &self.ranges[..self.len]
    }
}

#[cfg(test)]
mod tests {
    //! The box grid's two promises, on random points of the unit square (rescaled data) at
    //! sides small enough that the indices wrap: the boxes around a query hold every point
    //! within ε of it in both keys, and only points of those boxes (by cyclic box distance),
    //! each once; and the points are stored by box, ascending within a box. Catches a wrong
    //! box index, a lost or doubled range, a range of the wrong boxes, and a broken sort.
    use super::*;
    use proptest::prelude::*;

    /// The cyclic distance between two box indices.
    fn cyclic(p: usize, q: usize) -> usize {
        let d = p.abs_diff(q);
        d.min(BOXES - d)
    }

    proptest! {
        #[test]
        fn the_boxes_around_a_query_hold_its_neighbours_and_only_those(
            points in prop::collection::vec((0.0f64..=1.0, 0.0f64..=1.0), 1..200),
            queries in prop::collection::vec((0.0f64..=1.0, 0.0f64..=1.0), 1..8),
            eps in prop::sample::select(vec![0.5, 0.05, 3e-3, 1.5e-3]),
            reach in 1usize..=MAX_REACH,
        ) {
            let side = eps / reach as f64;
            let grid = BoxGrid::new(side, points.len(), |j| points[j]);
            // Stored by box, ascending within a box: a permutation of the points.
            let cell = |j: usize| {
                let (a, b) = points[j];
                box_index(a, side) * BOXES + box_index(b, side)
            };
            let keys: Vec<(usize, u32)> = grid.order().iter().map(|&j| (cell(j as usize), j)).collect();
            prop_assert!(keys.windows(2).all(|w| w[0] < w[1]), "not in box order");
            prop_assert_eq!(keys.len(), points.len());
            for &(a, b) in &queries {
                let mut found = vec![false; points.len()];
                for r in grid.near(a, b, reach).ranges() {
                    for &j in &grid.order()[r.clone()] {
                        let j = j as usize;
                        prop_assert!(!found[j], "point {} returned twice", j);
                        found[j] = true;
                        let (aj, bj) = points[j];
                        prop_assert!(cyclic(box_index(aj, side), box_index(a, side)) <= reach);
                        prop_assert!(cyclic(box_index(bj, side), box_index(b, side)) <= reach);
                    }
                }
                for (j, &(aj, bj)) in points.iter().enumerate() {
                    if (aj - a).abs() < eps && (bj - b).abs() < eps {
                        prop_assert!(found[j], "point {} within ε not returned", j);
                    }
                }
            }
        }
    }

    #[test]
    fn tiseans_box_index() {
        // (long)(a/ε) & (G − 1): truncation, then the wrap at G = 1024.
        assert_eq!(box_index(0.35, 0.1), 3);
        assert_eq!(box_index(0.0, 0.1), 0);
        assert_eq!(box_index(1.0, 1.0 / 1100.0), 1100 - BOXES);
    }
}
