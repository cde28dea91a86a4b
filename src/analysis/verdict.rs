//! The regime decided on evidence that survives the grains' noise (issue 35, item 4): the
//! collective twin growth law ([`crate::analysis::fsle`]), when a simulator made twins, and the
//! record's witnesses — the surrogate test of determinism, the 0-1 test's K and the section's
//! spread against the whole motion's ([`crate::study::witnesses`]).
//!
//! The rule, in order:
//! - twins exponential: **chaotic** if the section is deterministic and not regular by the
//!   0-1 test (or untested); if the surrogates find no determinism, or the section is
//!   deterministic and regular (K < 0.2), **undecided**, the conflict named;
//! - twins saturating (the collective motion returns to its orbit, held at the noise level):
//!   **periodic**, whatever the section's blur is made of (no determinism in it only says the
//!   blur is noise) — unless the section is deterministic and not regular by the 0-1 test
//!   (K ≥ 0.2): a stable orbit's section is a point blurred by noise, so a structured,
//!   irregular one conflicts with the twins' held separation, and the verdict is
//!   **undecided**, the conflict named, with what the record alone says (the DEM at 10.5, 11
//!   and 13 Hz: twins levelled at 0.15–0.17 of the spread, 12–16× their noise floor, at
//!   13 Hz at both δ₀ of the scan, against K = 0.8–1.0 and, at 13 Hz, a stretching return
//!   map);
//! - twins diffusive (a phase wandering, no exponential growth): **quasi-periodic** if the
//!   section is deterministic and regular by the 0-1 test (K < 0.5), **grain noise** if not
//!   deterministic, else undecided;
//! - no twins, or undecided twins: the witnesses alone can say periodic (a constant
//!   section), grain noise (no determinism), or, for a deterministic section, regular (K < 0.2)
//!   — made **periodic** when the section's correlation dimension is a set of points
//!   (D2 < [`POINTS_BELOW`]) and **quasi-periodic** when it is a closed curve above the noise
//!   scale (|D2 − 1| < [`CURVE_WITHIN`], a flat plateau) — or **chaotic** when it is not
//!   regular and the prediction error grows with the horizon (more than [`GROWING`] a period,
//!   from e(1) < 0.5: the record forgets at an exponential rate) or when the section is a thin
//!   arc whose return map stretches (both its exponents above [`MAP_STRETCHES`], its
//!   cross-validated error below [`MAP_EXPLAINS`]: [`crate::analysis::return_map`]); a
//!   deterministic, non-regular section with neither stays undecided, the conflict named.
//!
//! The thresholds were set on the known systems of `tests/witnesses_scales.rs` (chaos grows
//! at 0.38–0.5 a sample, a torus with up to 5 % noise at |g| < 0.01; Hénon reads 1.17, a curve
//! with 1 % noise 1.02, noise in m = 3 about 2.9), not on the paper's data.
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
/// A section whose correlation dimension is below this is a set of points (period k).
pub const POINTS_BELOW: f64 = 0.25;
/// A section whose correlation dimension is within this of 1, on a plateau flatter than
/// [`FLAT_PLATEAU`], is a closed curve (a torus' section).
pub const CURVE_WITHIN: f64 = 0.25;
pub const FLAT_PLATEAU: f64 = 0.3;
/// A prediction error growing faster than this a period (ln e per horizon) forgets its
/// start: chaos in a deterministic record.
pub const GROWING: f64 = 0.1;
/// A thin arc's return map stretches when both its exponents (along the data and iterated)
/// exceed this a period, and explains the motion when its cross-validated error is below
/// [`MAP_EXPLAINS`] (the logistic map: 0.56–0.75 and 0.007–0.09; a contracting map with
/// noise: −0.72 and 0.89).
pub const MAP_STRETCHES: f64 = 0.1;
pub const MAP_EXPLAINS: f64 = 0.5;

/// What the paper, reading the section by eye, would have called a [`DecidedRegime::GrainNoise`]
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
    /// The section's correlation dimension and its plateau's spread (max − min), `None` when
    /// there is no plateau or it could not be computed.
    pub dimension: Option<(f64, f64)>,
    /// The prediction error's e(1) and its growth a period, `None` when not computed; the
    /// growth is `None` when fewer than two horizons are below saturation.
    pub prediction: Option<(f64, Option<f64>)>,
    /// The return map along a thin-arc section: its exponent along the data and iterated
    /// alone (per period) and its cross-validated error; `None` when the section is not a
    /// thin arc.
    pub return_map: Option<(f64, f64, f64)>,
}

/// The decided regime.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DecidedRegime {
    Periodic,
    QuasiPeriodic,
    /// Periodic or quasi-periodic: the witnesses alone cannot say which.
    Regular,
    Chaotic,
    GrainNoise,
    Undecided,
}

impl DecidedRegime {
    pub fn name(&self) -> &'static str {
        match self {
            DecidedRegime::Periodic => "periodic",
            DecidedRegime::QuasiPeriodic => "quasi-periodic",
            DecidedRegime::Regular => "regular",
            DecidedRegime::Chaotic => "chaotic",
            DecidedRegime::GrainNoise => "grain noise",
            DecidedRegime::Undecided => "undecided",
        }
    }
}

/// A regime and why.
#[derive(Clone, Debug, PartialEq)]
pub struct Decision {
    pub regime: DecidedRegime,
    pub reason: String,
}

fn decided(regime: DecidedRegime, reason: impl Into<String>) -> Decision {
    Decision {
        regime,
        reason: reason.into(),
    }
}

/// The regime from the twins' growth law (if any) and the witnesses; see the module's doc.
pub fn decide(twins: Option<&GrowthLaw>, w: &WitnessEvidence) -> Decision {
    let constant = w.k.is_none() && w.deterministic.is_none();
    match twins {
        Some(GrowthLaw::Exponential { lambda, stderr, .. }) => match (w.deterministic, w.k) {
            // The record says regular: the twins' growth may be the transient crossings of a
            // separation that oscillates along a torus or a cycle (fsle's failure modes).
            (Some(true), Some(k)) if k < 0.2 => decided(
                DecidedRegime::Undecided,
                format!(
                    "twins grow exponentially ({lambda:.2} ± {stderr:.2} 1/s) but the section is \
                     deterministic and regular (K = {k:.2}{})",
                    w.dimension
                        .map_or(String::new(), |(d, _)| format!(", D2 = {d:.2}"))
                ),
            ),
            (Some(false), _) => decided(
                DecidedRegime::Undecided,
                format!(
                    "twins grow exponentially ({lambda:.2} ± {stderr:.2} 1/s) but the section \
                     shows no determinism"
                ),
            ),
            _ => decided(
                DecidedRegime::Chaotic,
                format!("collective exponent {lambda:.2} ± {stderr:.2} 1/s; section deterministic"),
            ),
        },
        // Held twins against a structured, irregular section: not a blurred point, a conflict.
        Some(GrowthLaw::Saturating { level })
            if w.deterministic == Some(true) && w.k.is_some_and(|k| k >= 0.2) =>
        {
            let alone = from_witnesses(w, constant);
            decided(
                DecidedRegime::Undecided,
                format!(
                    "twins saturate at {} of the spread but the section is \
                     deterministic and not regular; the record alone: {} ({})",
                    of_the_spread(*level, 1),
                    alone.regime.name(),
                    alone.reason.replace(" (no twins)", "")
                ),
            )
        }
        // The collective orbit returns to itself, held at the noise level: periodic, whatever
        // the blur of its section is made of (the surrogates then only say it is noise).
        Some(GrowthLaw::Saturating { level }) => decided(
            DecidedRegime::Periodic,
            format!(
                "twins saturate at {} of the spread; section {}",
                of_the_spread(*level, 1),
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
                DecidedRegime::GrainNoise,
                format!("twins diffuse (λ ∝ δ^{slope:.1}); the section shows no determinism"),
            ),
            (Some(true), Some(k)) if k < 0.5 => decided(
                DecidedRegime::QuasiPeriodic,
                format!("twins diffuse (λ ∝ δ^{slope:.1}); section deterministic, K = {k:.2}"),
            ),
            _ => decided(
                DecidedRegime::Undecided,
                format!(
                    "twins diffuse (λ ∝ δ^{slope:.1}) but the section is not regular (K = {})",
                    w.k.map_or("—".into(), |k| format!("{k:.2}"))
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

/// A fraction of the attractor's spread to three decimals, or in scientific notation with
/// `digits` after the point below 1e-3, so that a level of 9e-10 (5.5 Hz's twins) does not
/// print as "0.000". Exactly 0 prints as "0.000". The twins' description and the verdict's
/// reason both print with it, so that one level reads the same in both.
pub fn of_the_spread(level: f64, digits: usize) -> String {
    if level == 0.0 || level.abs() >= 1e-3 {
        format!("{level:.3}")
    } else {
        format!("{level:.digits$e}")
    }
}

fn from_witnesses(w: &WitnessEvidence, constant: bool) -> Decision {
    if constant {
        return decided(
            DecidedRegime::Periodic,
            "the section is a fixed point to round-off",
        );
    }
    match (w.deterministic, w.k) {
        (Some(false), _) => decided(
            DecidedRegime::GrainNoise,
            format!(
                "no determinism in the section (spread {:.1e} of the motion)",
                w.section_spread
            ),
        ),
        (Some(true), Some(k)) if k < 0.2 => match w.dimension {
            Some((d2, _)) if d2 < POINTS_BELOW => decided(
                DecidedRegime::Periodic,
                format!("section deterministic, K = {k:.2}, a set of points (D2 = {d2:.2})"),
            ),
            Some((d2, spread)) if (d2 - 1.0).abs() < CURVE_WITHIN && spread < FLAT_PLATEAU => {
                decided(
                    DecidedRegime::QuasiPeriodic,
                    format!("section deterministic, K = {k:.2}, a closed curve (D2 = {d2:.2})"),
                )
            }
            _ => decided(
                DecidedRegime::Regular,
                format!(
                    "section deterministic, K = {k:.2}; D2 {} neither points nor a curve",
                    w.dimension
                        .map_or("without a plateau".into(), |(d, _)| format!("{d:.2}"))
                ),
            ),
        },
        (Some(true), Some(k)) => match (w.return_map, w.prediction) {
            (Some((data, iterated, cv)), _)
                if data > MAP_STRETCHES && iterated > MAP_STRETCHES && cv < MAP_EXPLAINS =>
            {
                decided(
                    DecidedRegime::Chaotic,
                    format!(
                        "section deterministic, K = {k:.2}, a thin arc whose return map \
                         stretches ({data:.2} along the data, {iterated:.2} iterated, a period; \
                         cv {cv:.2}) (no twins)"
                    ),
                )
            }
            (_, Some((e1, Some(g)))) if g > GROWING && e1 < 0.5 => decided(
                DecidedRegime::Chaotic,
                format!(
                    "section deterministic, K = {k:.2}, its prediction error grows {g:.2} a \
                     period from e(1) = {e1:.2} (no twins)"
                ),
            ),
            _ => decided(
                DecidedRegime::Undecided,
                format!(
                    "section deterministic and not regular (K = {k:.2}) but its prediction \
                     error does not grow ({}) and no stretching return map: neither chaos nor \
                     a torus shown",
                    w.prediction
                        .map_or("not computed".into(), |(e1, g)| format!(
                            "e(1) = {e1:.2}, growth {}",
                            g.map_or("—".into(), |g| format!("{g:+.2}"))
                        ))
                ),
            ),
        },
        _ => decided(
            DecidedRegime::Undecided,
            "the witnesses could not be computed",
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper's eye reading of a grain-noise section: tight (below [`TIGHT_SECTION`] of the
    /// motion) periodic, broad chaotic, the bound itself broad.
    #[test]
    fn the_paper_would_have_read_a_tight_cloud_as_periodic_and_a_broad_one_as_chaotic() {
        assert_eq!(paper_reading(0.01), "periodic");
        assert_eq!(paper_reading(TIGHT_SECTION), "chaotic");
        assert_eq!(paper_reading(0.4), "chaotic");
    }

    /// Each threshold of the rule at its own value: K = 0.2 is not regular, K = 0.5 not
    /// regular enough for a torus under diffusing twins, D2 = [`POINTS_BELOW`] not a set of
    /// points, |D2 − 1| = [`CURVE_WITHIN`] or a plateau of [`FLAT_PLATEAU`] not a curve, a
    /// deterministic irregular section chaotic only strictly past each bound of its return map
    /// and its prediction error; a section with K but no surrogate test is not a fixed point
    /// (only both missing are).
    #[test]
    fn each_threshold_belongs_to_the_side_its_doc_gives_it() {
        let exp = GrowthLaw::Exponential {
            lambda: 2.0,
            stderr: 0.5,
            slope: -0.5,
        };
        let dif = GrowthLaw::Diffusive { slope: -2.0 };
        let k = |k| WitnessEvidence { k: Some(k), ..DET };
        let dimension = |d2, plateau| WitnessEvidence {
            dimension: Some((d2, plateau)),
            ..DET
        };
        let irregular = |return_map, prediction| WitnessEvidence {
            k: Some(0.99),
            return_map,
            prediction,
            ..DET
        };
        use DecidedRegime::*;
        for (law, w, want) in [
            (Some(&exp), k(0.2), Chaotic),
            (Some(&dif), k(0.5), Undecided),
            (None, k(0.2), Undecided),
            (None, k(0.19), Regular),
            (None, dimension(POINTS_BELOW, 0.1), Regular),
            (None, dimension(1.0 + CURVE_WITHIN, 0.1), Regular),
            (None, dimension(1.05, FLAT_PLATEAU), Regular),
            (
                None,
                irregular(Some((MAP_STRETCHES, 0.6, 0.1)), None),
                Undecided,
            ),
            (
                None,
                irregular(Some((0.6, MAP_STRETCHES, 0.1)), None),
                Undecided,
            ),
            (
                None,
                irregular(Some((0.6, 0.6, MAP_EXPLAINS)), None),
                Undecided,
            ),
            (None, irregular(None, Some((0.2, Some(GROWING)))), Undecided),
            (None, irregular(None, Some((0.5, Some(0.3)))), Undecided),
            (
                None,
                WitnessEvidence {
                    deterministic: None,
                    ..k(0.05)
                },
                Undecided,
            ),
        ] {
            let d = decide(law, &w);
            assert_eq!(d.regime, want, "{law:?} {w:?}: {}", d.reason);
        }
    }

    /// The names the witness table and the sweep print.
    #[test]
    fn each_regime_has_its_printed_name() {
        use DecidedRegime::*;
        let names: Vec<_> = [
            Periodic,
            QuasiPeriodic,
            Regular,
            Chaotic,
            GrainNoise,
            Undecided,
        ]
        .iter()
        .map(|r| r.name())
        .collect();
        assert_eq!(
            names,
            [
                "periodic",
                "quasi-periodic",
                "regular",
                "chaotic",
                "grain noise",
                "undecided"
            ]
        );
    }

    /// The one rule both the verdict and the twins' description print a level with: three
    /// decimals from 1e-3 up and at exactly 0, e-notation with the digits asked for below.
    #[test]
    fn a_level_of_the_spread_prints_with_three_decimals_or_in_e_notation_below_a_thousandth() {
        assert_eq!(of_the_spread(0.0, 1), "0.000");
        assert_eq!(of_the_spread(0.0123, 2), "0.012");
        assert_eq!(of_the_spread(1e-3, 2), "0.001");
        assert_eq!(of_the_spread(9e-10, 1), "9.0e-10");
        assert_eq!(of_the_spread(1.6e-13, 2), "1.60e-13");
    }

    const DET: WitnessEvidence = WitnessEvidence {
        deterministic: Some(true),
        k: Some(0.05),
        section_spread: 0.2,
        dimension: Some((1.6, 0.5)),
        prediction: Some((0.05, Some(0.0))),
        return_map: None,
    };
    const NOISE: WitnessEvidence = WitnessEvidence {
        deterministic: Some(false),
        k: Some(0.99),
        section_spread: 0.01,
        dimension: Some((2.9, 0.1)),
        prediction: Some((1.05, None)),
        return_map: None,
    };

    #[test]
    fn a_level_far_below_the_spread_is_printed_with_its_digits() {
        let tiny = GrowthLaw::Saturating { level: 8.9e-10 };
        let d = decide(Some(&tiny), &DET);
        assert!(
            d.reason.starts_with("twins saturate at 8.9e-10 of"),
            "{}",
            d.reason
        );
        let small = GrowthLaw::Saturating { level: 0.0142 };
        let d = decide(Some(&small), &DET);
        assert!(
            d.reason.starts_with("twins saturate at 0.014 of"),
            "{}",
            d.reason
        );
    }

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
        let forgetting = WitnessEvidence {
            prediction: Some((0.2, Some(0.3))),
            ..chaotic_w
        };
        let curve = WitnessEvidence {
            dimension: Some((1.05, 0.1)),
            ..DET
        };
        let thick_curve = WitnessEvidence {
            dimension: Some((1.05, 0.4)),
            ..DET
        };
        let points = WitnessEvidence {
            dimension: Some((0.05, 0.1)),
            ..DET
        };
        for (law, w, want) in [
            (Some(&exp), chaotic_w, DecidedRegime::Chaotic),
            // Exponential twins against a regular section: a conflict, named.
            (Some(&exp), DET, DecidedRegime::Undecided),
            (Some(&exp), NOISE, DecidedRegime::Undecided),
            (Some(&sat), DET, DecidedRegime::Periodic),
            (Some(&sat), NOISE, DecidedRegime::Periodic),
            // Saturating twins against a section that forgets or stretches: a conflict, named.
            (Some(&sat), forgetting, DecidedRegime::Undecided),
            (
                Some(&sat),
                WitnessEvidence {
                    return_map: Some((0.6, 0.55, 0.1)),
                    ..chaotic_w
                },
                DecidedRegime::Undecided,
            ),
            // A deterministic, irregular section conflicts with held twins even without chaos.
            (Some(&sat), chaotic_w, DecidedRegime::Undecided),
            // A regular deterministic section (K < 0.2, D2 points or not) agrees with them.
            (Some(&sat), points, DecidedRegime::Periodic),
            (Some(&dif), DET, DecidedRegime::QuasiPeriodic),
            (Some(&dif), NOISE, DecidedRegime::GrainNoise),
            (Some(&dif), chaotic_w, DecidedRegime::Undecided),
            (None, DET, DecidedRegime::Regular),
            (None, NOISE, DecidedRegime::GrainNoise),
            (None, chaotic_w, DecidedRegime::Undecided),
            (None, forgetting, DecidedRegime::Chaotic),
            (None, curve, DecidedRegime::QuasiPeriodic),
            (None, thick_curve, DecidedRegime::Regular),
            (None, points, DecidedRegime::Periodic),
            (
                None,
                WitnessEvidence {
                    return_map: Some((0.6, 0.55, 0.1)),
                    ..chaotic_w
                },
                DecidedRegime::Chaotic,
            ),
            // A map that explains nothing (noise spreading the points) decides nothing.
            (
                None,
                WitnessEvidence {
                    return_map: Some((0.6, 0.55, 0.9)),
                    ..chaotic_w
                },
                DecidedRegime::Undecided,
            ),
            (
                None,
                WitnessEvidence {
                    return_map: Some((-0.7, -0.7, 0.1)),
                    ..chaotic_w
                },
                DecidedRegime::Undecided,
            ),
            // A growing prediction error in a regular (K < 0.2) section does not make chaos.
            (
                None,
                WitnessEvidence {
                    prediction: Some((0.2, Some(0.3))),
                    ..DET
                },
                DecidedRegime::Regular,
            ),
            (
                Some(&GrowthLaw::Undecided {
                    reason: "few thresholds".into(),
                }),
                forgetting,
                DecidedRegime::Chaotic,
            ),
        ] {
            assert_eq!(decide(law, &w).regime, want, "{law:?} with {w:?}");
        }
        let fixed = WitnessEvidence {
            deterministic: None,
            k: None,
            section_spread: 1e-12,
            dimension: None,
            prediction: None,
            return_map: None,
        };
        assert_eq!(decide(None, &fixed).regime, DecidedRegime::Periodic);
        assert_eq!(decide(Some(&sat), &fixed).regime, DecidedRegime::Periodic);
    }
}
