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
    /// The six walls, in the order every wall loop takes them.
    pub const ALL: [Wall; 6] = [
        Wall::Floor,
        Wall::Ceiling,
        Wall::XLow,
        Wall::XHigh,
        Wall::YLow,
        Wall::YHigh,
    ];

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
    /// The box's geometry, its one table: a wall as the coordinate axis its normal lies on,
    /// the sign of that normal (into the box) and the plane's position on the axis, for a box
    /// whose floor is at height `floor_z`, m.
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

    /// Distance from a centre at `coord` on a wall's axis to its plane at `plane`, for the
    /// normal's `sign` ([`BoxWalls::plane`]): positive inside the box.
    #[inline(always)]
    pub fn distance_from_plane(sign: f64, coord: f64, plane: f64) -> f64 {
        if sign > 0.0 {
            coord - plane
        } else {
            plane - coord
        }
    }

    /// Distance from the centre `x` to one wall plane and the unit normal pointing into the
    /// box, for a box whose floor is at height `floor_z`.
    #[inline(always)]
    pub fn distance(&self, wall: Wall, x: &Vec3, floor_z: f64) -> (f64, Vec3) {
        let (axis, sign, plane) = self.plane(wall, floor_z);
        let mut normal = Vec3::zeros();
        normal[axis] = sign;
        (Self::distance_from_plane(sign, x[axis], plane), normal)
    }

    /// [`BoxWalls::distance`] to each wall, in the order of [`Wall::ALL`].
    #[inline(always)]
    pub fn distances(&self, x: &Vec3, floor_z: f64) -> [(Wall, f64, Vec3); 6] {
        Wall::ALL.map(|wall| {
            let (distance, normal) = self.distance(wall, x, floor_z);
            (wall, distance, normal)
        })
    }
}
