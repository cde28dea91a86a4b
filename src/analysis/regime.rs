//! The regime of a driven response (issue 6, item 3): periodic (period-k), quasi-periodic,
//! chaotic, or undecided, from three independent pieces of evidence, each from issue 3's
//! methods: the stroboscopic Poincaré section, the spectrum's peaks, and Kantz's maximal
//! Lyapunov exponent.
//!
//! The rule, in order:
//! 1. chaotic: a positive exponent, and a section that is not period-k;
//! 2. period-k: a period-k section, no positive exponent, and no incommensurate spectral peak;
//! 3. quasi-periodic: a closed-curve section, no positive exponent (an incommensurate peak is
//!    reported as support, not required: a torus close to locking may show none);
//! 4. period-1 from the spectrum alone: a section too short to decide, no positive exponent,
//!    and every peak the fundamental or a harmonic;
//! 5. otherwise undecided, with the conflict named.
//!
//! A positive exponent with a period-k section, or a cloud with no positive exponent, is a
//! conflict: more data, not a guess, settles it.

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

/// The regime and the evidence it rests on, in words.
pub fn classify(section: &SectionVerdict, peaks: &[Peak], mle: Verdict) -> (Regime, String) {
    let incommensurate = peaks
        .iter()
        .filter(|p| matches!(p.kind, PeakKind::Incommensurate))
        .count();
    let harmonic_only = !peaks.is_empty()
        && peaks
            .iter()
            .all(|p| matches!(p.kind, PeakKind::Fundamental | PeakKind::Harmonic { .. }));
    let positive = mle == Verdict::PositiveExponent;
    let sec = match section {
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
        SectionVerdict::Cloud { dimension } => format!("section a cloud (D = {dimension:.2})"),
        SectionVerdict::Undecided { reason } => format!("section undecided ({reason})"),
    };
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
    (regime, evidence)
}
