//! The enclosure: six flat walls of a rectangular box, x ∈ [0, Lx], y ∈ [0, Ly],
//! z ∈ [z_b, z_b + Lz], moving rigidly along z with the primary mass (SPEC §2).

use crate::dem::Vec3;

/// One of the six walls, named for the side it closes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wall {
    Floor,
    Ceiling,
    XLow,
    XHigh,
    YLow,
    YHigh,
}

impl Wall {
    pub fn name(self) -> &'static str {
        match self {
            Wall::Floor => "floor",
            Wall::Ceiling => "ceiling",
            Wall::XLow => "x-low wall",
            Wall::XHigh => "x-high wall",
            Wall::YLow => "y-low wall",
            Wall::YHigh => "y-high wall",
        }
    }
}

/// Box dimensions, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxWalls {
    pub lx: f64,
    pub ly: f64,
    pub lz: f64,
}

impl BoxWalls {
    /// Distance from the centre `x` to one wall plane and the unit normal pointing into the
    /// box, for a box whose floor is at height `floor_z`.
    #[inline(always)]
    pub fn distance(&self, wall: Wall, x: &Vec3, floor_z: f64) -> (f64, Vec3) {
        match wall {
            Wall::Floor => (x.z - floor_z, Vec3::new(0.0, 0.0, 1.0)),
            Wall::Ceiling => (floor_z + self.lz - x.z, Vec3::new(0.0, 0.0, -1.0)),
            Wall::XLow => (x.x, Vec3::new(1.0, 0.0, 0.0)),
            Wall::XHigh => (self.lx - x.x, Vec3::new(-1.0, 0.0, 0.0)),
            Wall::YLow => (x.y, Vec3::new(0.0, 1.0, 0.0)),
            Wall::YHigh => (self.ly - x.y, Vec3::new(0.0, -1.0, 0.0)),
        }
    }

    /// One wall as a coordinate axis, the sign of its normal along it (into the box) and its
    /// plane's position on it, for a box whose floor is at `floor_z`: [`BoxWalls::distance`]
    /// is x_axis − plane for a normal of sign +1 and plane − x_axis for −1, the same values.
    #[inline(always)]
    pub fn plane(&self, wall: Wall, floor_z: f64) -> (usize, f64, f64) {
        match wall {
            Wall::Floor => (2, 1.0, floor_z),
            Wall::Ceiling => (2, -1.0, floor_z + self.lz),
            Wall::XLow => (0, 1.0, 0.0),
            Wall::XHigh => (0, -1.0, self.lx),
            Wall::YLow => (1, 1.0, 0.0),
            Wall::YHigh => (1, -1.0, self.ly),
        }
    }

    /// Distance from the centre `x` to each wall plane and the unit normal pointing into the
    /// box, for a box whose floor is at height `floor_z`.
    #[inline(always)]
    pub fn distances(&self, x: &Vec3, floor_z: f64) -> [(Wall, f64, Vec3); 6] {
        [
            (Wall::Floor, x.z - floor_z, Vec3::new(0.0, 0.0, 1.0)),
            (
                Wall::Ceiling,
                floor_z + self.lz - x.z,
                Vec3::new(0.0, 0.0, -1.0),
            ),
            (Wall::XLow, x.x, Vec3::new(1.0, 0.0, 0.0)),
            (Wall::XHigh, self.lx - x.x, Vec3::new(-1.0, 0.0, 0.0)),
            (Wall::YLow, x.y, Vec3::new(0.0, 1.0, 0.0)),
            (Wall::YHigh, self.ly - x.y, Vec3::new(0.0, -1.0, 0.0)),
        ]
    }
}
