//! What a run records at each output sample (issue 2, item 8): box motion, the grains' centre
//! of mass and envelope, the force on the box and the energy ledger.

use crate::dem::ledger::{Balance, Energies, Flows};
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    /// t, s.
    pub t: f64,
    /// Base displacement u, m.
    pub u: f64,
    /// Box (floor) position z and velocity ż, m and m/s.
    pub z: f64,
    pub z_dot: f64,
    /// Centre of mass of the grains (lab frame) and its velocity, m and m/s.
    pub z_com: f64,
    pub v_com: f64,
    /// Lowest particle bottom and highest particle top (lab frame), m.
    pub z_low: f64,
    pub z_high: f64,
    /// z-force of the grains on the walls, N.
    pub f_part: f64,
    pub floor_contacts: u32,
    pub ceiling_contacts: u32,
    pub pair_contacts: u32,
    pub energies: Energies,
    pub flows: Flows,
    pub balance: Balance,
}

impl Sample {
    /// Column names of [`Sample::values`], in order (the CSV header).
    pub const COLUMNS: [&'static str; 25] = [
        "t",
        "u",
        "z",
        "z_dot",
        "z_com",
        "v_com",
        "z_com_rel",
        "z_low",
        "z_high",
        "f_part",
        "floor_contacts",
        "ceiling_contacts",
        "pair_contacts",
        "ke_trans",
        "ke_rot",
        "pe_grav",
        "e_elastic",
        "e_box_kin",
        "e_spring",
        "diss_normal",
        "diss_friction",
        "diss_damper",
        "work_base",
        "residual_j",
        "residual_rel",
    ];

    pub fn values(&self) -> [f64; 25] {
        let e = &self.energies;
        let f = &self.flows;
        [
            self.t,
            self.u,
            self.z,
            self.z_dot,
            self.z_com,
            self.v_com,
            self.z_com - self.z,
            self.z_low,
            self.z_high,
            self.f_part,
            self.floor_contacts as f64,
            self.ceiling_contacts as f64,
            self.pair_contacts as f64,
            e.kinetic_translational_j,
            e.kinetic_rotational_j,
            e.gravitational_j,
            e.elastic_j,
            e.box_kinetic_j,
            e.spring_j,
            f.normal_dissipated_j,
            f.friction_dissipated_j,
            f.damper_dissipated_j,
            f.base_work_j,
            self.balance.residual_j,
            self.balance.relative,
        ]
    }
}

/// Box extremes and grain dissipation over the second half of the run, seen every step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SecondHalf {
    from_step: u64,
    /// (lowest, highest) box z seen so far, m.
    extremes: Option<(f64, f64)>,
    dissipated_at_start: Option<(f64, f64)>,
}

impl SecondHalf {
    pub fn new(from_step: u64) -> Self {
        SecondHalf {
            from_step,
            extremes: None,
            dissipated_at_start: None,
        }
    }

    #[inline]
    /// The state after step `step`: box position z (m), ledger flows and time t (s).
    pub fn observe(&mut self, step: u64, z: f64, flows: &Flows, t: f64) {
        if step < self.from_step {
            return;
        }
        self.extremes = Some(match self.extremes {
            Some((lo, hi)) => (lo.min(z), hi.max(z)),
            None => (z, z),
        });
        if self.dissipated_at_start.is_none() {
            self.dissipated_at_start =
                Some((t, flows.normal_dissipated_j + flows.friction_dissipated_j));
        }
    }

    pub fn half_peak_to_peak(&self) -> f64 {
        self.extremes.map_or(f64::NAN, |(lo, hi)| 0.5 * (hi - lo))
    }

    /// Mean grain dissipation (W) from the start of the second half to time t with `flows`.
    pub fn grain_power(&self, t: f64, flows: &Flows) -> f64 {
        match self.dissipated_at_start {
            Some((t0, d0)) if t > t0 => {
                (flows.normal_dissipated_j + flows.friction_dissipated_j - d0) / (t - t0)
            }
            _ => f64::NAN,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The second half's mean grain power is NaN over no time, whatever the flows handed in:
    /// a run whose second half is one sample has no mean, not an infinite one.
    #[test]
    fn the_mean_grain_power_over_no_time_is_undefined() {
        let mut half = SecondHalf::new(3);
        let at = |normal_dissipated_j| Flows {
            normal_dissipated_j,
            ..Flows::default()
        };
        assert!(
            half.grain_power(1.0, &at(1.0)).is_nan(),
            "nothing observed yet"
        );
        half.observe(2, 0.0, &at(5.0), 0.5);
        assert!(
            half.grain_power(1.0, &at(1.0)).is_nan(),
            "step 2 is before the half"
        );
        half.observe(3, 0.0, &at(1.0), 1.0);
        assert!(
            half.grain_power(1.0, &at(2.0)).is_nan(),
            "no time has passed"
        );
        assert!(
            half.grain_power(0.5, &at(2.0)).is_nan(),
            "a time before the half"
        );
        assert_eq!(half.grain_power(1.5, &at(2.0)), 2.0);
    }

    /// Each column of `series.csv` holds the field its header names (`Sample::COLUMNS` against
    /// `Sample::values`): a sample with a different value in every field, read back by name.
    /// Catches a column dropped, swapped or zeroed, which the runs' own comparisons (both
    /// engines, the record against the series) write identically and so cannot see.
    #[test]
    fn each_column_holds_the_field_it_is_named_for() {
        let s = Sample {
            t: 1.0,
            u: 2.0,
            z: 3.0,
            z_dot: 4.0,
            z_com: 5.5,
            v_com: 6.0,
            z_low: 7.0,
            z_high: 8.0,
            f_part: 9.0,
            floor_contacts: 10,
            ceiling_contacts: 11,
            pair_contacts: 12,
            energies: Energies {
                kinetic_translational_j: 13.0,
                kinetic_rotational_j: 14.0,
                gravitational_j: 15.0,
                elastic_j: 16.0,
                box_kinetic_j: 17.0,
                spring_j: 18.0,
            },
            flows: Flows {
                normal_dissipated_j: 19.0,
                friction_dissipated_j: 20.0,
                damper_dissipated_j: 21.0,
                base_work_j: 22.0,
            },
            balance: Balance {
                residual_j: 23.0,
                scale_j: 99.0,
                relative: 24.0,
            },
        };
        let v = s.values();
        let column = |name: &str| {
            let i = Sample::COLUMNS.iter().position(|c| *c == name);
            v[i.unwrap_or_else(|| panic!("no column {name}"))]
        };
        let want = [
            ("t", 1.0),
            ("u", 2.0),
            ("z", 3.0),
            ("z_dot", 4.0),
            ("z_com", 5.5),
            ("v_com", 6.0),
            ("z_com_rel", 2.5), // z_com − z: the grains' height in the box's frame
            ("z_low", 7.0),
            ("z_high", 8.0),
            ("f_part", 9.0),
            ("floor_contacts", 10.0),
            ("ceiling_contacts", 11.0),
            ("pair_contacts", 12.0),
            ("ke_trans", 13.0),
            ("ke_rot", 14.0),
            ("pe_grav", 15.0),
            ("e_elastic", 16.0),
            ("e_box_kin", 17.0),
            ("e_spring", 18.0),
            ("diss_normal", 19.0),
            ("diss_friction", 20.0),
            ("diss_damper", 21.0),
            ("work_base", 22.0),
            ("residual_j", 23.0),
            ("residual_rel", 24.0),
        ];
        assert_eq!(want.len(), Sample::COLUMNS.len(), "every column is checked");
        for (name, value) in want {
            assert_eq!(column(name), value, "column {name}");
        }
    }
}
