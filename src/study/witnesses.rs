//! The time-series witnesses of a run's record (issue 35, item 3): the 0-1 test, the
//! surrogate test of determinism, the correlation dimension's plateau over scales and the
//! prediction error's growth with the horizon, on the stroboscopic z_com (the record's section at phase 0,
//! one point a forcing period, so not oversampled), after the transient. The methods and
//! their failure modes are in [`crate::analysis::zero_one`], [`crate::analysis::surrogate`],
//! [`crate::analysis::correlation`] and [`crate::analysis::predictability`]; this reads the
//! record and calls them.

use crate::analysis::correlation::{local_slopes, plateau, Plateau};
use crate::analysis::predictability::error_curve;
use crate::analysis::return_map::{return_map, ReturnMap, ReturnMapError};
use crate::analysis::surrogate::{surrogate_test, SurrogateResult, SurrogateTest};
use crate::analysis::zero_one::zero_one_k;
use crate::analysis::AnalysisError;
use crate::study::error::Error;
use std::path::Path;

/// Values of c the 0-1 test takes the median over.
pub const ZERO_ONE_CS: usize = 100;
/// Delay embedding of the section for the correlation sum and the prediction error (one
/// point a period, so delay 1; m = 3 unfolds a section curve and shows noise as 3).
pub const SECTION_M: usize = 3;
/// Horizons (periods) of the prediction error curve.
pub const HORIZONS: usize = 8;

/// The witnesses of one record.
#[derive(Clone, Debug)]
pub struct Witnesses {
    pub frequency_hz: f64,
    /// Section points used (periods after the transient).
    pub points: usize,
    /// The section's spread against the whole motion's: the standard deviation of the
    /// stroboscopic z_com over that of z_com at every resampled instant, both after the
    /// transient. ≪ 1: a fixed point (period 1) blurred by the grains' noise, whatever the
    /// tests say of the blur; ~ 1: the section fills the motion's range.
    pub section_spread: f64,
    /// K of the 0-1 test (Err: why it could not be computed, e.g. a constant section).
    pub k: Result<f64, AnalysisError>,
    pub surrogates: Result<SurrogateResult, AnalysisError>,
    /// The correlation dimension's plateau on the section (None: no flat window).
    pub dimension: Result<Option<Plateau>, AnalysisError>,
    /// The prediction error e(h) of the section at h = 1..=[`HORIZONS`] periods.
    pub prediction: Result<Vec<f64>, AnalysisError>,
    /// The return map along the section (z_com, v_com), where it is a thin arc.
    pub return_map: Result<ReturnMap, ReturnMapError>,
}

/// The stroboscopic z_com of the record in `dir`, from `transient_s` on.
pub fn section_series(dir: &Path, transient_s: f64) -> Result<(f64, Vec<f64>), Error> {
    let (f, z, _) = section(dir, transient_s)?;
    Ok((f, z))
}

/// The section (z_com, v_com) at phase 0 of the record in `dir`, from `transient_s` on.
pub fn section(dir: &Path, transient_s: f64) -> Result<(f64, Vec<f64>, Vec<f64>), Error> {
    let rec = crate::io::record::read(dir)?;
    let (z, v) = crate::analysis::record::section_points(&rec.periods, 0, 1);
    let first = (transient_s * rec.frequency_hz).ceil() as usize;
    if z.len() <= first {
        return Err(Error::option(
            "--transient",
            format!(
                "{}: {} section points, none after the transient {transient_s} s",
                dir.display(),
                z.len()
            ),
        ));
    }
    Ok((rec.frequency_hz, z[first..].to_vec(), v[first..].to_vec()))
}

/// Both witnesses on the record in `dir`.
pub fn of_record(dir: &Path, transient_s: f64) -> Result<Witnesses, Error> {
    let (f, z, v) = section(dir, transient_s)?;
    let rec = crate::io::record::read(dir)?;
    let dt = rec.output_interval_s * rec.stride as f64;
    let first = (transient_s / dt).ceil() as usize;
    let whole = rec.z_com_resampled.get(first..).unwrap_or(&[]);
    Ok(Witnesses {
        frequency_hz: f,
        points: z.len(),
        section_spread: std_dev(&z) / std_dev(whole),
        k: zero_one_k(&z, ZERO_ONE_CS, 1),
        surrogates: surrogate_test(&z, &SurrogateTest::default()),
        dimension: local_slopes(&z, SECTION_M, 1, 0, 10).map(|s| plateau(&s)),
        prediction: error_curve(&z, SECTION_M, 1, 5, HORIZONS),
        return_map: return_map(&z, &v),
    })
}

fn std_dev(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / n).sqrt()
}

impl Witnesses {
    /// What [`crate::analysis::verdict::decide`] reads of the witnesses.
    pub fn evidence(&self) -> crate::analysis::verdict::WitnessEvidence {
        crate::analysis::verdict::WitnessEvidence {
            deterministic: self.surrogates.as_ref().ok().map(|r| r.deterministic),
            k: self.k.as_ref().ok().copied(),
            section_spread: self.section_spread,
            dimension: self
                .dimension
                .as_ref()
                .ok()
                .and_then(|p| p.as_ref().map(|p| (p.dimension, p.spread))),
            prediction: self
                .prediction
                .as_ref()
                .ok()
                .map(|e| (e[0], crate::analysis::predictability::growth(e))),
            return_map: self
                .return_map
                .as_ref()
                .ok()
                .map(|r| (r.exponent_data, r.exponent_iterated, r.cv_error)),
        }
    }
}

/// The regime of a record from its witnesses `w` and, when `twins_root` holds a finished
/// `pdamp twins` result for its frequency (`f-FREQ/twins.json`), its twins' growth law.
pub fn decide(
    w: &Witnesses,
    twins_root: Option<&Path>,
) -> Result<crate::analysis::verdict::Decision, Error> {
    let law = match twins_root.map(|root| root.join(format!("f-{}", w.frequency_hz))) {
        Some(dir) if dir.join("twins.json").exists() => {
            Some(crate::study::twins::read_growth_law(&dir)?)
        }
        _ => None,
    };
    Ok(crate::analysis::verdict::decide(
        law.as_ref(),
        &w.evidence(),
    ))
}
