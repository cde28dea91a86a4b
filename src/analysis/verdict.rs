//! The regime decided on evidence that survives the grains' noise (issue 35, item 4): the
//! collective twin growth law ([`crate::analysis::fsle`]), when a simulator made twins, and the
//! record's witnesses — the surrogate test of determinism, the 0-1 test's K and the section's
//! spread against the whole motion's ([`crate::study::witnesses`]).
//!
//! The rule, in order:
//! - twins exponential: **chaotic** if the section is deterministic (or untested); if the
//!   surrogates find no determinism, **undecided**, the conflict named;
//! - twins saturating (the collective motion returns to its orbit, held at the noise level):
//!   **periodic**, whatever the section's blur is made of (no determinism in it only says the
//!   blur is noise);
//! - twins diffusive (a phase wandering, no exponential growth): **quasi-periodic** if the
//!   section is deterministic and regular by the 0-1 test (K < 0.5), **grain noise** if not
//!   deterministic, else undecided;
//! - no twins, or undecided twins: the witnesses alone can say periodic (a constant
//!   section), grain noise (no determinism) or regular (deterministic, K < 0.2); a deterministic,
//!   non-regular section without a twin exponent stays undecided (its exponent needs twins or a
//!   return-map exponent, which pdamp does not compute yet).
//!
//! **Grain noise** is the new class: motion whose section shows no deterministic structure
//! (the surrogates are not rejected) and whose twins, where there are any, show no stable orbit
//! (no saturation) either: the grains' own randomness is all the record can be shown to hold.
//! The paper, reading a Poincaré section by eye, would have called it periodic when the cloud
//! is small against the motion and chaotic when it is not (a broad cloud and a broadband
//! spectrum, as at 21 Hz).

use crate::analysis::fsle::GrowthLaw;

/// The section's spread against the whole motion's below this: the blur of a fixed point.
pub const TIGHT_SECTION: f64 = 0.05;

/// What the paper, reading the section by eye, would have called a [`Regime::GrainNoise`]
/// motion whose section spreads over `section_spread` of the motion: a tight cloud periodic,
/// a broad one chaotic.
pub fn paper_reading(section_spread: f64) -> &'static str {
    if section_spread < TIGHT_SECTION {
        "periodic"
    } else {
        "chaotic"
    }
}

/// What the record's witnesses said.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WitnessEvidence {
    /// Surrogate test: `Some(true)` determinism shown at 5 %, `Some(false)` not shown, `None`
    /// not run (a constant section).
    pub deterministic: Option<bool>,
    /// 0-1 test K, `None` for a constant section.
    pub k: Option<f64>,
    /// Section spread over motion spread.
    pub section_spread: f64,
}

/// The decided regime.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Regime {
    Periodic,
    QuasiPeriodic,
    /// Periodic or quasi-periodic: the witnesses alone cannot say which.
    Regular,
    Chaotic,
    GrainNoise,
    Undecided,
}

impl Regime {
    pub fn name(&self) -> &'static str {
        match self {
            Regime::Periodic => "periodic",
            Regime::QuasiPeriodic => "quasi-periodic",
            Regime::Regular => "regular",
            Regime::Chaotic => "chaotic",
            Regime::GrainNoise => "grain noise",
            Regime::Undecided => "undecided",
        }
    }
}

/// A regime and why.
#[derive(Clone, Debug, PartialEq)]
pub struct Decision {
    pub regime: Regime,
    pub reason: String,
}

fn decided(regime: Regime, reason: impl Into<String>) -> Decision {
    Decision {
        regime,
        reason: reason.into(),
    }
}

/// The regime from the twins' growth law (if any) and the witnesses; see the module's doc.
pub fn decide(twins: Option<&GrowthLaw>, w: &WitnessEvidence) -> Decision {
    let constant = w.k.is_none() && w.deterministic.is_none();
    match twins {
        Some(GrowthLaw::Exponential { lambda, stderr, .. }) => match w.deterministic {
            Some(false) => decided(
                Regime::Undecided,
                format!(
                    "twins grow exponentially ({lambda:.2} ± {stderr:.2} 1/s) but the section \
                     shows no determinism"
                ),
            ),
            _ => decided(
                Regime::Chaotic,
                format!("collective exponent {lambda:.2} ± {stderr:.2} 1/s; section deterministic"),
            ),
        },
        // The collective orbit returns to itself, held at the noise level: periodic, whatever
        // the blur of its section is made of (the surrogates then only say it is noise).
        Some(GrowthLaw::Saturating { level }) => decided(
            Regime::Periodic,
            format!(
                "twins saturate at {level:.3} of the spread; section {}",
                match (constant, w.deterministic) {
                    (true, _) => "a fixed point".to_string(),
                    (_, Some(false)) => format!(
                        "blurred by noise (spread {:.1e} of the motion, no determinism)",
                        w.section_spread
                    ),
                    _ => "deterministic".to_string(),
                }
            ),
        ),
        Some(GrowthLaw::Diffusive { slope }) => match (w.deterministic, w.k) {
            (Some(false), _) => decided(
                Regime::GrainNoise,
                format!("twins diffuse (λ ∝ δ^{slope:.1}); the section shows no determinism"),
            ),
            (Some(true), Some(k)) if k < 0.5 => decided(
                Regime::QuasiPeriodic,
                format!("twins diffuse (λ ∝ δ^{slope:.1}); section deterministic, K = {k:.2}"),
            ),
            _ => decided(
                Regime::Undecided,
                format!(
                    "twins diffuse (λ ∝ δ^{slope:.1}) but the section is not regular (K = {:?})",
                    w.k
                ),
            ),
        },
        Some(GrowthLaw::Undecided { reason }) => {
            let mut d = from_witnesses(w, constant);
            d.reason = format!("twins undecided ({reason}); {}", d.reason);
            d
        }
        None => from_witnesses(w, constant),
    }
}

fn from_witnesses(w: &WitnessEvidence, constant: bool) -> Decision {
    if constant {
        return decided(
            Regime::Periodic,
            "the section is a fixed point to round-off",
        );
    }
    match (w.deterministic, w.k) {
        (Some(false), _) => decided(
            Regime::GrainNoise,
            format!(
                "no determinism in the section (spread {:.1e} of the motion)",
                w.section_spread
            ),
        ),
        (Some(true), Some(k)) if k < 0.2 => decided(
            Regime::Regular,
            format!("section deterministic, K = {k:.2}"),
        ),
        (Some(true), Some(k)) => decided(
            Regime::Undecided,
            format!(
                "section deterministic and not regular (K = {k:.2}); no exponent without twins"
            ),
        ),
        _ => decided(Regime::Undecided, "the witnesses could not be computed"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DET: WitnessEvidence = WitnessEvidence {
        deterministic: Some(true),
        k: Some(0.05),
        section_spread: 0.2,
    };
    const NOISE: WitnessEvidence = WitnessEvidence {
        deterministic: Some(false),
        k: Some(0.99),
        section_spread: 0.01,
    };

    #[test]
    fn each_growth_law_with_each_witness_gives_its_regime() {
        let exp = GrowthLaw::Exponential {
            lambda: 2.0,
            stderr: 0.5,
            slope: -0.5,
        };
        let sat = GrowthLaw::Saturating { level: 0.01 };
        let dif = GrowthLaw::Diffusive { slope: -2.0 };
        let chaotic_w = WitnessEvidence {
            k: Some(0.99),
            ..DET
        };
        for (law, w, want) in [
            (Some(&exp), chaotic_w, Regime::Chaotic),
            (Some(&exp), NOISE, Regime::Undecided),
            (Some(&sat), DET, Regime::Periodic),
            (Some(&sat), NOISE, Regime::Periodic),
            (Some(&dif), DET, Regime::QuasiPeriodic),
            (Some(&dif), NOISE, Regime::GrainNoise),
            (Some(&dif), chaotic_w, Regime::Undecided),
            (None, DET, Regime::Regular),
            (None, NOISE, Regime::GrainNoise),
            (None, chaotic_w, Regime::Undecided),
        ] {
            assert_eq!(decide(law, &w).regime, want, "{law:?} with {w:?}");
        }
        let fixed = WitnessEvidence {
            deterministic: None,
            k: None,
            section_spread: 1e-12,
        };
        assert_eq!(decide(None, &fixed).regime, Regime::Periodic);
        assert_eq!(decide(Some(&sat), &fixed).regime, Regime::Periodic);
    }
}
