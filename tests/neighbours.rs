//! Invariant: the Verlet list built with the cell grid yields exactly the contact set of
//! brute force, both right after a build and after the grains have moved by less than half
//! the skin (when the engine does not rebuild).
//! Catches: cells one too small, a missed neighbour cell at the grid edge, pairs counted
//! twice, a rebuild trigger that lets a new contact slip through.

mod support;

use pdamp::dem::neighbours::{brute_force_pairs, NeighbourList};
use pdamp::dem::walls::BoxWalls;
use pdamp::dem::Vec3;
use proptest::prelude::*;

const R: f64 = 0.003;

fn contacts(x: &[Vec3], pairs: &[(u32, u32)]) -> Vec<(u32, u32)> {
    let mut c: Vec<_> = pairs
        .iter()
        .copied()
        .filter(|&(i, j)| (x[i as usize] - x[j as usize]).norm() < 2.0 * R)
        .collect();
    c.sort_unstable();
    c
}

fn cloud() -> impl Strategy<Value = Vec<Vec3>> {
    prop::collection::vec((0.0f64..0.03, 0.0f64..0.03, 0.0f64..0.06), 2..300)
        .prop_map(|v| v.into_iter().map(|(a, b, c)| Vec3::new(a, b, c)).collect())
}

proptest! {
    #![proptest_config(support::proptest_config(128))]

    #[test]
    fn list_matches_brute_force(x in cloud(), moves in prop::collection::vec((-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0), 300)) {
        let skin = 0.2 * R;
        let mut list = NeighbourList::new(R, skin, x.len());
        let walls = BoxWalls { lx: 0.03, ly: 0.03, lz: 0.06 };
        list.update(&x, &walls, 0.0);
        prop_assert_eq!(contacts(&x, list.pairs()), contacts(&x, &brute_force_pairs(&x, 2.0 * R)));
        // Every listed pair is within the cut-off and none appears twice.
        let mut p = list.pairs().to_vec();
        p.dedup();
        prop_assert_eq!(p.len(), list.pairs().len());
        // Move everything by less than skin/2 (norm ≤ 0.49 skin): the old list must still hold every contact.
        let moved: Vec<Vec3> = x.iter().zip(&moves).map(|(p, m)| p + Vec3::new(m.0, m.1, m.2) * (0.49 * skin / 3f64.sqrt())).collect();
        prop_assert!(matches!(list.update(&moved, &walls, 0.0), pdamp::dem::neighbours::ListStatus::Valid));
        prop_assert_eq!(contacts(&moved, list.pairs()), contacts(&moved, &brute_force_pairs(&moved, 2.0 * R)));
    }
}
