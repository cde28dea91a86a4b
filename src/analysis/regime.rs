//! The regime of a driven response (issue 6, item 3): periodic (period-k), quasi-periodic,
//! chaotic, or undecided, from three independent pieces of evidence, each from issue 3's
//! methods: the stroboscopic Poincaré section, the spectrum's peaks, and Kantz's maximal
//! Lyapunov exponent.
//!
//! The rule, in order:
//! 1. chaotic: a positive exponent, and a section that is not period-k;
//! 2. period-k: a period-k section, no positive exponent, and no incommensurate spectral peak;
//! 3. quasi-periodic: a closed-curve section, no positive exponent (an incommensurate peak is
//!    reported as support, not required: a torus close to locking may show none); an open
//!    curve (an arc, a folded curve: a strange attractor's section) without a positive
//!    exponent is a conflict, undecided, not quasi-periodicity (issue 16, item 4);
//! 4. period-1 from the spectrum alone: a section too short to decide, no positive exponent,
//!    and every peak the fundamental or a harmonic;
//! 5. otherwise undecided, with the conflict named.
//!
//! A positive exponent with a period-k section, or a cloud with no positive exponent, is a
//! conflict: more data, not a guess, settles it.
//!
//! No verdict without enough data (issue 17, item 4): each verdict needs a minimum number of
//! forcing periods in the window, the smallest at which its known system in `tests/regime.rs`
//! is classified right (`smallest_windows` there): period-k [`MIN_PERIODS_PERIODIC`] (a
//! period-2 signal and Ueda's chaotic Duffing both read as period-1 with 4 periods), quasi-
//! periodic [`MIN_PERIODS_QUASI_PERIODIC`] (the torus of `systems::quasi_periodic` closes its
//! section curve from 155), chaotic [`MIN_PERIODS_CHAOTIC`] (Ueda's attractor, 100 samples a
//! period, gives a positive exponent from 520). A window of n samples at interval δt covers
//! n δt f periods. Below it the regime is undecided, "too short".

use crate::analysis::lyapunov::Verdict;
use crate::analysis::poincare::SectionVerdict;
use crate::analysis::spectrum::{Peak, PeakKind};
use serde::Serialize;
use std::fmt;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Regime {
    Periodic { period: usize },
    QuasiPeriodic,
    Chaotic,
    Undecided,
}

impl fmt::Display for Regime {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Regime::Periodic { period } => write!(f, "period-{period}"),
            Regime::QuasiPeriodic => f.write_str("quasi-periodic"),
            Regime::Chaotic => f.write_str("chaotic"),
            Regime::Undecided => f.write_str("undecided"),
        }
    }
}

/// Forcing periods a period-k verdict needs in the window (module doc); the spectrum names
/// its peaks from the same length on.
pub const MIN_PERIODS_PERIODIC: f64 = crate::analysis::spectrum::MIN_PERIODS_FOR_PEAK_KINDS;
/// Forcing periods a quasi-periodic verdict needs (module doc).
pub const MIN_PERIODS_QUASI_PERIODIC: f64 = 155.0;
/// Forcing periods a chaotic verdict needs (module doc).
pub const MIN_PERIODS_CHAOTIC: f64 = 520.0;

/// The forcing periods a verdict needs in its window (0 for undecided).
pub fn periods_needed(r: &Regime) -> f64 {
    match r {
        Regime::Periodic { .. } => MIN_PERIODS_PERIODIC,
        Regime::QuasiPeriodic => MIN_PERIODS_QUASI_PERIODIC,
        Regime::Chaotic => MIN_PERIODS_CHAOTIC,
        Regime::Undecided => 0.0,
    }
}

/// The regime of a window covering `periods` forcing periods (n δt f for n samples) and the
/// evidence it rests on, in words.
pub fn classify(
    section: &SectionVerdict,
    peaks: &[Peak],
    mle: Verdict,
    periods: f64,
) -> (Regime, String) {
    let incommensurate = peaks
        .iter()
        .filter(|p| matches!(p.kind, PeakKind::Incommensurate))
        .count();
    let harmonic_only = !peaks.is_empty()
        && peaks
            .iter()
            .all(|p| matches!(p.kind, PeakKind::Fundamental | PeakKind::Harmonic { .. }));
    let positive = mle == Verdict::PositiveExponent;
    let sec = describe_section(section);
    let evidence = format!(
        "{sec}; MLE: {}; {} spectral peaks, {incommensurate} incommensurate",
        mle.describe(),
        peaks.len()
    );
    let regime = match section {
        SectionVerdict::Periodic { .. } if positive => Regime::Undecided,
        _ if positive => Regime::Chaotic,
        SectionVerdict::Periodic { period, .. } if incommensurate == 0 => {
            Regime::Periodic { period: *period }
        }
        SectionVerdict::ClosedCurve { .. } => Regime::QuasiPeriodic,
        SectionVerdict::Undecided { .. } if harmonic_only => Regime::Periodic { period: 1 },
        _ => Regime::Undecided,
    };
    let needs = periods_needed(&regime);
    // Relative slack for the round-off of n δt f at exactly the minimum.
    if periods < needs * (1.0 - 1e-9) {
        return (
            Regime::Undecided,
            format!(
                "too short: {periods:.1} periods in the window, {regime} needs {needs}; {evidence}"
            ),
        );
    }
    (regime, evidence)
}

/// A section's verdict in words (the evidence column).
pub fn describe_section(section: &SectionVerdict) -> String {
    match section {
        SectionVerdict::Periodic { period, jitter } if *jitter > 0.0 => {
            format!(
                "section period-{period} (jitter {:.1} % of the range)",
                100.0 * jitter
            )
        }
        SectionVerdict::Periodic { period, .. } => format!("section period-{period}"),
        SectionVerdict::ClosedCurve { dimension } => {
            format!("section a closed curve (D = {dimension:.2})")
        }
        SectionVerdict::OpenCurve {
            dimension,
            hole,
            scattered,
        } => format!(
            "section an open curve (D = {dimension:.2}, encloses no hole: largest {:.1} % of \
             its box; {scattered} scattered points)",
            100.0 * hole
        ),
        SectionVerdict::Cloud { dimension } => format!("section a cloud (D = {dimension:.2})"),
        SectionVerdict::Undecided { reason } => format!("section undecided ({reason})"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn peak(kind: PeakKind) -> Peak {
        Peak {
            frequency_hz: 10.0,
            amplitude: 1.0,
            kind,
        }
    }

    /// The rule of the module's doc, step by step, with a window long enough for any
    /// verdict: a positive exponent makes a non-periodic section chaotic and conflicts with
    /// a periodic one; a periodic section is period-k only without an incommensurate peak; a
    /// section too short to decide is period-1 only when every peak (at least one) is the
    /// fundamental or a harmonic.
    #[test]
    fn each_step_of_the_rule_gives_its_regime() {
        use PeakKind::*;
        use SectionVerdict as S;
        let (pos, none) = (Verdict::PositiveExponent, Verdict::NoPositiveExponent);
        let two = S::Periodic {
            period: 2,
            jitter: 0.0,
        };
        let curve = S::ClosedCurve { dimension: 1.0 };
        let cloud = S::Cloud { dimension: 2.5 };
        let short = || S::Undecided {
            reason: "too few points".into(),
        };
        let harmonics = [peak(Fundamental), peak(Harmonic { k: 2 })];
        let odd = [peak(Fundamental), peak(Incommensurate)];
        let long = 1e4;
        for (section, peaks, mle, want) in [
            (&two, &harmonics[..], pos, Regime::Undecided),
            (&cloud, &harmonics[..], pos, Regime::Chaotic),
            (&two, &harmonics[..], none, Regime::Periodic { period: 2 }),
            (&two, &odd[..], none, Regime::Undecided),
            (&curve, &odd[..], none, Regime::QuasiPeriodic),
            (
                &short(),
                &harmonics[..],
                none,
                Regime::Periodic { period: 1 },
            ),
            (
                &short(),
                &harmonics[..1],
                none,
                Regime::Periodic { period: 1 },
            ),
            (&short(), &odd[..], none, Regime::Undecided),
            (&short(), &[][..], none, Regime::Undecided),
            (&cloud, &harmonics[..], none, Regime::Undecided),
        ] {
            let (got, why) = classify(section, peaks, mle, long);
            assert_eq!(got, want, "{section:?} {peaks:?} {mle:?}: {why}");
        }
    }

    /// Each verdict needs its own number of forcing periods in the window, and one just
    /// short of it is undecided, "too short".
    #[test]
    fn each_verdict_needs_its_own_window() {
        let two = SectionVerdict::Periodic {
            period: 2,
            jitter: 0.0,
        };
        let curve = SectionVerdict::ClosedCurve { dimension: 1.0 };
        let cloud = SectionVerdict::Cloud { dimension: 2.5 };
        let none = Verdict::NoPositiveExponent;
        for (section, mle, needs) in [
            (&two, none, MIN_PERIODS_PERIODIC),
            (&curve, none, MIN_PERIODS_QUASI_PERIODIC),
            (&cloud, Verdict::PositiveExponent, MIN_PERIODS_CHAOTIC),
        ] {
            // At the minimum, and at the minimum less the round-off slack of n δt f.
            for periods in [needs, needs * (1.0 - 1e-9)] {
                let (at, _) = classify(section, &[], mle, periods);
                assert_ne!(at, Regime::Undecided, "{section:?} at {periods} periods");
            }
            let (below, why) = classify(section, &[], mle, 0.99 * needs);
            assert_eq!(below, Regime::Undecided, "{section:?}");
            assert!(why.starts_with("too short"), "{why}");
        }
        assert_eq!(periods_needed(&Regime::Undecided), 0.0);
    }

    /// A periodic section's jitter is named only when there is some.
    #[test]
    fn a_periodic_section_names_its_jitter_only_when_it_has_one() {
        let exact = SectionVerdict::Periodic {
            period: 2,
            jitter: 0.0,
        };
        assert_eq!(describe_section(&exact), "section period-2");
        let blurred = SectionVerdict::Periodic {
            period: 2,
            jitter: 0.012,
        };
        assert_eq!(
            describe_section(&blurred),
            "section period-2 (jitter 1.2 % of the range)"
        );
    }

    /// The words the sweep's table and `pdamp run` print for each regime.
    #[test]
    fn each_regime_prints_its_name() {
        let printed: Vec<String> = [
            Regime::Periodic { period: 3 },
            Regime::QuasiPeriodic,
            Regime::Chaotic,
            Regime::Undecided,
        ]
        .iter()
        .map(|r| r.to_string())
        .collect();
        assert_eq!(
            printed,
            ["period-3", "quasi-periodic", "chaotic", "undecided"]
        );
    }
}
