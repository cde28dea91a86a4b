//! What the cross-check cases share with their steady (chaotic) kind: a case made concrete
//! ([`Setup`]), the conventions pdamp runs it with, and the prescribed or coupled box motion of
//! a steady case ([`Shake`]) with its record interval.

use crate::dem::State;
use crate::scene::{DampingVelocity, LeverArm, Scene};

/// Steps per record. 200 steps (1.75e-5 s) is shorter than a contact (≥ 1.5e-5 s ... 5e-5 s),
/// so the block-mean force still resolves the impacts; both codes average over the same blocks.
pub const EVERY: u64 = 200;

/// The box motion of a steady case.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shake {
    pub frequency_hz: f64,
    /// z_box = A sin ωt (LIGGGHTS' `wiggle`; pdamp's prescribed motion with φ = −π/2), m;
    /// unused when coupled.
    pub amplitude_m: f64,
    /// The box is the coupled primary system (eq. 3; a proxy atom in LIGGGHTS, SPEC §4),
    /// whose base moves as u = U cos ωt.
    pub coupled: bool,
    /// Whether there are grains (the empty coupled box validates the proxy against eq. 4).
    pub grains: bool,
    /// Discarded before the statistics, s (whole periods).
    pub transient_s: f64,
    /// Length of the statistics window, s (whole periods).
    pub window_s: f64,
}

impl Shake {
    /// The window rule: a transient of whole periods covering at least 0.25 s, then whole
    /// periods covering about 0.7 s, at least 4.
    pub fn at(frequency_hz: f64, amplitude_m: f64) -> Shake {
        let period = 1.0 / frequency_hz;
        let transient = (0.25 * frequency_hz).ceil();
        let window = (0.7 * frequency_hz).round().max(4.0);
        Shake {
            frequency_hz,
            amplitude_m,
            coupled: false,
            grains: true,
            transient_s: transient * period,
            window_s: window * period,
        }
    }

    /// The coupled box: a transient of whole periods covering at least 1 s (the grains
    /// reshape the lumped start's motion; the empty system's own decay time is 2M/C =
    /// 0.62 s), then whole periods covering about 1 s. The empty box starts on eq. 4's steady
    /// state and needs no transient, but keeps the same windows.
    pub fn coupled(frequency_hz: f64, grains: bool) -> Shake {
        let period = 1.0 / frequency_hz;
        let transient = frequency_hz.ceil();
        Shake {
            frequency_hz,
            amplitude_m: 0.0,
            coupled: true,
            grains,
            transient_s: transient * period,
            window_s: frequency_hz.round().max(4.0) * period,
        }
    }

    pub fn omega(&self) -> f64 {
        2.0 * std::f64::consts::PI * self.frequency_hz
    }

    /// Box height and velocity at time t.
    pub fn box_at(&self, t: f64) -> (f64, f64) {
        let (s, c) = (self.omega() * t).sin_cos();
        (self.amplitude_m * s, self.amplitude_m * self.omega() * c)
    }
}

/// Which conventions pdamp runs with: its own, or LIGGGHTS' (half-step damping velocities,
/// lever arm R − α/2), to show that the remaining difference is round-off.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Conventions {
    Pdamp,
    Liggghts,
}

/// A case made concrete: scene, initial state, steps, and the dump interval.
pub struct Setup {
    pub scene: Scene,
    pub state: State,
    pub steps: u64,
    pub every: u64,
    /// Whether the box walls exist (pp collisions have none to touch; no mesh is written).
    pub walls: bool,
    /// The prescribed box motion of a steady case (its outputs are a [`crate::liggghts::steady::SteadyTrace`]).
    pub shake: Option<Shake>,
}

/// `scene` with the conventions `c` (LIGGGHTS': half-step damping velocity, lever arm R − α/2).
pub fn with_conventions(scene: &Scene, c: Conventions) -> Scene {
    let mut s = scene.clone();
    if c == Conventions::Liggghts {
        s.contact.damping_velocity = DampingVelocity::HalfStep;
        s.contact.lever_arm = LeverArm::RadiusMinusHalfOverlap;
    }
    s
}
