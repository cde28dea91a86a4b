//! The compact record of a driven run (issue 16, item 1): exactly what the steady-state
//! analysis ([`crate::analysis::response`]) and the paper's figures read, accumulated online
//! from the output samples in constant memory, so that a 196.83-s run keeps a few MB instead
//! of a 350-MB series.
//!
//! From each output sample (the columns of `series.csv` in [`Row`]) it keeps:
//! - per forcing period p (the samples with p ≤ t f < p + 1, [`Period`]): the sums of the
//!   least-squares fit a + b cos ωt + c sin ωt of the box position z and of the grains' force
//!   on the box ([`FitSums`]: the fit over any run of whole periods is the sum of theirs), the
//!   extremes of z, z_com and v_com, the impacts on floor and ceiling that begin in it (bursts of
//!   contact after a quarter period without, `response::impacts`), the ledger's grain
//!   dissipation at its first sample, and the stroboscopic section (z_com, v_com) at the
//!   [`SECTION_PHASES`] phases t = (p + q/8)/f, interpolated between the two samples around it
//!   as `poincare::section` does (cubic Hermite);
//! - z_com at every `stride`-th sample, [`SAMPLES_PER_PERIOD`] per forcing period (the
//!   analysis' resampling for the spectrum, MI, FNN and Kantz, and the attractor figure),
//!   rounded to 9 significant digits (5e-10 of the value: far below the bed's fluctuations
//!   and the smallest Kantz ε), which is what makes the record small; the box's z is not
//!   resampled (format 3: nothing reads it, and it made the 21-Hz record 4.5 MB);
//! - the last [`TAIL_PERIODS`] periods at full resolution (Fig. 3 (a)); its last row is the
//!   run's last sample.
//!
//! The same [`Recorder`] is fed online by the run driver and offline from a `series.csv`
//! ([`Record::compact`]); a series' values round-trip through its text exactly, so the two
//! records are equal and so are their analyses (`tests/record.rs`).

use crate::analysis::amplitude::FitSums;
use crate::analysis::poincare::interpolate;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// Resampling of z_com, points per forcing period.
pub const SAMPLES_PER_PERIOD: f64 = 40.0;
/// Phases of the stroboscopic section per period.
pub const SECTION_PHASES: usize = 8;
/// Periods kept at full resolution at the end of the run.
pub const TAIL_PERIODS: f64 = 4.0;

/// One output sample: the columns of `series.csv` that the record reads (SI units).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Row {
    pub t: f64,
    pub z: f64,
    pub z_com: f64,
    pub v_com: f64,
    pub z_low: f64,
    pub z_high: f64,
    pub f_part: f64,
    pub floor_contacts: f64,
    pub ceiling_contacts: f64,
    /// Energy the grains dissipated since t = 0 (normal + friction), J.
    pub grain_dissipated_j: f64,
}

impl Row {
    pub const COLUMNS: [&'static str; 10] = [
        "t",
        "z",
        "z_com",
        "v_com",
        "z_low",
        "z_high",
        "f_part",
        "floor_contacts",
        "ceiling_contacts",
        "grain_dissipated_j",
    ];

    pub fn values(&self) -> [f64; 10] {
        [
            self.t,
            self.z,
            self.z_com,
            self.v_com,
            self.z_low,
            self.z_high,
            self.f_part,
            self.floor_contacts,
            self.ceiling_contacts,
            self.grain_dissipated_j,
        ]
    }

    pub fn from_values(v: &[f64]) -> Row {
        Row {
            t: v[0],
            z: v[1],
            z_com: v[2],
            v_com: v[3],
            z_low: v[4],
            z_high: v[5],
            f_part: v[6],
            floor_contacts: v[7],
            ceiling_contacts: v[8],
            grain_dissipated_j: v[9],
        }
    }
}

/// One forcing period of the record.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Period {
    /// p: the period's samples have p ≤ t f < p + 1.
    pub index: u64,
    /// Index (from 0 at t = 0) and time of its first output sample.
    pub first_sample: u64,
    pub t_first_s: f64,
    /// Grain dissipation since t = 0 at its first sample, J.
    pub dissipated_first_j: f64,
    /// Fit sums of z (m) and of the grains' force on the box f_part (N).
    pub z: FitSums,
    pub f_part: FitSums,
    pub z_min: f64,
    pub z_max: f64,
    pub z_com_min: f64,
    pub z_com_max: f64,
    pub v_com_min: f64,
    pub v_com_max: f64,
    pub floor_impacts: u32,
    pub ceiling_impacts: u32,
    /// (z_com, v_com) at t = (p + q/8)/f for q = 0…7; NaN where the run ended first (null
    /// in a checkpoint's JSON, which has no NaN).
    #[serde(with = "nan_as_null")]
    pub section: [(f64, f64); SECTION_PHASES],
}

mod nan_as_null {
    use super::SECTION_PHASES;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    type Points = [(f64, f64); SECTION_PHASES];

    pub fn serialize<S: Serializer>(p: &Points, s: S) -> Result<S::Ok, S::Error> {
        let v: Vec<Option<(f64, f64)>> = p
            .iter()
            .map(|&(z, w)| (z.is_finite() && w.is_finite()).then_some((z, w)))
            .collect();
        v.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Points, D::Error> {
        let v = Vec::<Option<(f64, f64)>>::deserialize(d)?;
        if v.len() != SECTION_PHASES {
            return Err(serde::de::Error::custom(format!(
                "{} section points, a period has {SECTION_PHASES}",
                v.len()
            )));
        }
        let mut p = [(f64::NAN, f64::NAN); SECTION_PHASES];
        for (q, x) in v.into_iter().enumerate() {
            if let Some(x) = x {
                p[q] = x;
            }
        }
        Ok(p)
    }
}

impl Period {
    fn new(index: u64, first_sample: u64, row: &Row) -> Period {
        Period {
            index,
            first_sample,
            t_first_s: row.t,
            dissipated_first_j: row.grain_dissipated_j,
            z: FitSums::default(),
            f_part: FitSums::default(),
            z_min: f64::INFINITY,
            z_max: f64::NEG_INFINITY,
            z_com_min: f64::INFINITY,
            z_com_max: f64::NEG_INFINITY,
            v_com_min: f64::INFINITY,
            v_com_max: f64::NEG_INFINITY,
            floor_impacts: 0,
            ceiling_impacts: 0,
            section: [(f64::NAN, f64::NAN); SECTION_PHASES],
        }
    }

    /// Column names of [`Period::values`] (the header of `record-periods.csv`).
    pub fn columns() -> Vec<String> {
        let mut c: Vec<String> = [
            "period",
            "first_sample",
            "t_first",
            "grain_dissipated_first_j",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        // The fit's basis sums are the same for z and f_part (the same sample times).
        for s in ["n", "c", "s", "cc", "cs", "ss"] {
            c.push(format!("sum_{s}"));
        }
        for x in ["z", "f_part"] {
            for s in ["x", "xc", "xs"] {
                c.push(format!("{x}_sum_{s}"));
            }
        }
        for s in [
            "z_min",
            "z_max",
            "z_com_min",
            "z_com_max",
            "v_com_min",
            "v_com_max",
            "floor_impacts",
            "ceiling_impacts",
        ] {
            c.push(s.into());
        }
        for q in 0..SECTION_PHASES {
            c.push(format!("z_com_phase{q}"));
            c.push(format!("v_com_phase{q}"));
        }
        c
    }

    pub fn values(&self) -> Vec<f64> {
        let mut v = vec![
            self.index as f64,
            self.first_sample as f64,
            self.t_first_s,
            self.dissipated_first_j,
        ];
        let b = &self.z;
        v.extend([b.n, b.c, b.s, b.cc, b.cs, b.ss]);
        for s in [&self.z, &self.f_part] {
            v.extend([s.x, s.xc, s.xs]);
        }
        v.extend([
            self.z_min,
            self.z_max,
            self.z_com_min,
            self.z_com_max,
            self.v_com_min,
            self.v_com_max,
            self.floor_impacts as f64,
            self.ceiling_impacts as f64,
        ]);
        for (z, w) in self.section {
            v.extend([z, w]);
        }
        v
    }

    /// The period from the values of one row (as many as [`Period::columns`]).
    pub fn from_values(v: &[f64]) -> Period {
        let sums = |k: usize| FitSums {
            n: v[4],
            c: v[5],
            s: v[6],
            cc: v[7],
            cs: v[8],
            ss: v[9],
            x: v[k],
            xc: v[k + 1],
            xs: v[k + 2],
        };
        let mut section = [(f64::NAN, f64::NAN); SECTION_PHASES];
        for (q, s) in section.iter_mut().enumerate() {
            *s = (v[24 + 2 * q], v[25 + 2 * q]);
        }
        Period {
            index: v[0] as u64,
            first_sample: v[1] as u64,
            t_first_s: v[2],
            dissipated_first_j: v[3],
            z: sums(10),
            f_part: sums(13),
            z_min: v[16],
            z_max: v[17],
            z_com_min: v[18],
            z_com_max: v[19],
            v_com_min: v[20],
            v_com_max: v[21],
            floor_impacts: v[22] as u32,
            ceiling_impacts: v[23] as u32,
            section,
        }
    }
}

/// What the recorder hands out as it goes: written to the record's files by the run driver,
/// collected by [`Record::compact`].
#[derive(Clone, Debug, PartialEq)]
pub enum Emitted {
    Period(Box<Period>),
    /// z_com at one resampled output sample (every `stride`-th, 9 significant digits). Its
    /// time is not kept: the k-th is at t = k · stride · output_interval_s
    /// ([`Record::resampled_interval_s`]), which would otherwise be a third of the record.
    /// The box's z is not resampled: the periods keep its harmonics and extremes, the tail
    /// keeps it whole, and nothing the analysis or the figures read needs more (format 3).
    Resampled(f64),
}

/// The online accumulator of a record. Serialisable: a checkpoint carries it, and a resumed
/// run continues it bit-identically.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Recorder {
    pub frequency_hz: f64,
    pub output_interval_s: f64,
    /// Every `stride`-th output sample is resampled.
    pub stride: u64,
    /// Samples without contact before a contact counts as a new impact (a quarter period).
    pub quiet: u64,
    /// Index of the next output sample.
    next_sample: u64,
    current: Option<Period>,
    previous: Option<Row>,
    /// Per phase, the next period whose section point is due.
    next_section: [u64; SECTION_PHASES],
    /// Section points computed but belonging to a period not yet started: (p, q, z, v).
    pending: Vec<(u64, usize, f64, f64)>,
    floor_zeros: u64,
    ceiling_zeros: u64,
    tail: VecDeque<Row>,
}

impl Recorder {
    /// A recorder of a run forced at `frequency_hz` and sampled every `output_interval_s`.
    pub fn new(frequency_hz: f64, output_interval_s: f64) -> Recorder {
        let per_period = 1.0 / (frequency_hz * output_interval_s);
        let quiet = ((0.25 * per_period).round() as u64).max(1);
        Recorder {
            frequency_hz,
            output_interval_s,
            stride: ((per_period / SAMPLES_PER_PERIOD).round() as u64).max(1),
            quiet,
            next_sample: 0,
            current: None,
            previous: None,
            next_section: [0; SECTION_PHASES],
            pending: Vec::new(),
            floor_zeros: quiet,
            ceiling_zeros: quiet,
            tail: VecDeque::new(),
        }
    }

    /// How many resampled points it has handed out: one at every `stride`-th sample from the
    /// first.
    pub fn resampled_rows(&self) -> u64 {
        self.next_sample.div_ceil(self.stride)
    }

    /// The section time of phase q in period m, as `poincare::section` computes it.
    fn section_time(&self, m: u64, q: usize) -> f64 {
        let f = self.frequency_hz;
        (q as f64 / SECTION_PHASES as f64) / f + m as f64 * (1.0 / f)
    }

    /// Take the next output sample.
    pub fn push(&mut self, row: &Row, out: &mut impl FnMut(Emitted)) {
        let f = self.frequency_hz;
        // Section points due by this sample, between the previous sample and this one.
        for q in 0..SECTION_PHASES {
            loop {
                let m = self.next_section[q];
                let ts = self.section_time(m, q);
                if ts > row.t {
                    break;
                }
                let point = match &self.previous {
                    Some(a) => interpolate(
                        (a.t, a.z_com, Some(a.v_com)),
                        (row.t, row.z_com, Some(row.v_com)),
                        ts,
                    ),
                    // Only t = 0 itself can be due at the first sample.
                    None => (row.z_com, row.v_com),
                };
                self.pending.push((m, q, point.0, point.1));
                self.next_section[q] = m + 1;
            }
        }
        let p = (row.t * f).floor().max(0.0) as u64;
        if self.current.as_ref().is_none_or(|c| p > c.index) {
            if let Some(done) = self.current.take() {
                out(Emitted::Period(Box::new(self.with_section(done))));
            }
            self.current = Some(Period::new(p, self.next_sample, row));
        }
        let floor = impact(&mut self.floor_zeros, row.floor_contacts, self.quiet);
        let ceiling = impact(&mut self.ceiling_zeros, row.ceiling_contacts, self.quiet);
        let c = self.current.as_mut().expect("started above");
        let phase = 2.0 * std::f64::consts::PI * f * row.t;
        c.z.add(phase, row.z);
        c.f_part.add(phase, row.f_part);
        c.z_min = c.z_min.min(row.z);
        c.z_max = c.z_max.max(row.z);
        c.z_com_min = c.z_com_min.min(row.z_com);
        c.z_com_max = c.z_com_max.max(row.z_com);
        c.v_com_min = c.v_com_min.min(row.v_com);
        c.v_com_max = c.v_com_max.max(row.v_com);
        c.floor_impacts += floor as u32;
        c.ceiling_impacts += ceiling as u32;
        if self.next_sample.is_multiple_of(self.stride) {
            out(Emitted::Resampled(nine_digits(row.z_com)));
        }
        self.tail.push_back(*row);
        let keep_from = row.t - TAIL_PERIODS / f;
        while self.tail.front().is_some_and(|r| r.t < keep_from) {
            self.tail.pop_front();
        }
        self.previous = Some(*row);
        self.next_sample += 1;
    }

    /// The period with the section points that belong to it.
    fn with_section(&mut self, mut p: Period) -> Period {
        let index = p.index;
        self.pending.retain(|&(m, q, z, v)| {
            if m == index {
                p.section[q] = (z, v);
            }
            // Points of periods without a sample (an output interval longer than a period)
            // have nowhere to go; only later periods' points wait.
            m > index
        });
        p
    }

    /// End of the run: the last (partial) period, and the full-resolution tail.
    pub fn finish(mut self, out: &mut impl FnMut(Emitted)) -> Vec<Row> {
        if let Some(last) = self.current.take() {
            out(Emitted::Period(Box::new(self.with_section(last))));
        }
        self.tail.into_iter().collect()
    }
}

/// Whether a wall contact count `c` begins an impact: contact after at least `quiet` samples
/// without (the rule of `response::impacts`), with the run of samples without contact in `zeros`.
pub fn impact(zeros: &mut u64, c: f64, quiet: u64) -> bool {
    if c == 0.0 {
        *zeros += 1;
        false
    } else {
        let new = *zeros >= quiet;
        *zeros = 0;
        new
    }
}

/// `x` rounded to 9 significant digits, as the record's text holds it.
pub fn nine_digits(x: f64) -> f64 {
    if !x.is_finite() {
        return x;
    }
    format!("{x:.8e}")
        .parse()
        .expect("a formatted number parses")
}

/// A run's compact record, whole.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    pub frequency_hz: f64,
    pub output_interval_s: f64,
    pub stride: u64,
    pub quiet: u64,
    /// Every period of the run in order; the last may be partial.
    pub periods: Vec<Period>,
    /// z_com at every `stride`-th output sample ([`Emitted::Resampled`]).
    pub z_com_resampled: Vec<f64>,
    /// The last [`TAIL_PERIODS`] periods at full resolution, ending with the run's last sample.
    pub tail: Vec<Row>,
}

/// The section points (z_com, v_com) of `periods` at phase q (t = (p + q/8)/f), of every
/// `every`-th period by index; points the run ended before are left out.
pub fn section_points(periods: &[Period], q: usize, every: u64) -> (Vec<f64>, Vec<f64>) {
    periods
        .iter()
        .filter(|p| p.index % every.max(1) == 0)
        .map(|p| p.section[q])
        .filter(|(z, v)| z.is_finite() && v.is_finite())
        .unzip()
}

impl Record {
    /// z_com resampled ([`SAMPLES_PER_PERIOD`] per period) from output sample `first_sample`
    /// on: the series the spectrum, the embedding and the attractor figure read.
    pub fn z_com_from(&self, first_sample: u64) -> Vec<f64> {
        let r0 = (first_sample.div_ceil(self.stride) as usize).min(self.z_com_resampled.len());
        self.z_com_resampled[r0..].to_vec()
    }

    /// Time between two resampled points, s.
    pub fn resampled_interval_s(&self) -> f64 {
        self.output_interval_s * self.stride as f64
    }

    /// The record of the samples `rows` (in order, from t = 0, every `output_interval_s`).
    pub fn compact(
        frequency_hz: f64,
        output_interval_s: f64,
        rows: impl IntoIterator<Item = Row>,
    ) -> Record {
        let mut recorder = Recorder::new(frequency_hz, output_interval_s);
        let (stride, quiet) = (recorder.stride, recorder.quiet);
        let mut periods = Vec::new();
        let mut z_com_resampled = Vec::new();
        let mut take = |e: Emitted| match e {
            Emitted::Period(p) => periods.push(*p),
            Emitted::Resampled(z_com) => z_com_resampled.push(z_com),
        };
        for row in rows {
            recorder.push(&row, &mut take);
        }
        let tail = recorder.finish(&mut take);
        Record {
            frequency_hz,
            output_interval_s,
            stride,
            quiet,
            periods,
            z_com_resampled,
            tail,
        }
    }
}

#[cfg(test)]
mod tests {
    //! The recorder on a run whose every kept number is known: 2 Hz forcing sampled 203 times
    //! a period (so no section time falls on a sample), z = sin ωt, z_com = 0.1 + cos ωt with
    //! v_com its derivative, f_part = 3 + 2 cos ωt, floor contacts in three bursts and one on the lid. Each
    //! period's fit sums give the known harmonics, its extremes lie within one sample of the
    //! known ones, its section points are the known (z_com, v_com) at t = (p + q/8)/f, its
    //! impacts are the bursts after a quiet quarter period; the resampling, the tail and the
    //! partial last period are where the module doc puts them. Catches a period started at
    //! the wrong sample, a sum or extreme of the wrong column, a section point of the wrong
    //! time or period, an impact rule off by one, a wrong stride, and a tail of the wrong
    //! length.
    use super::*;
    use std::f64::consts::PI;

    const F: f64 = 2.0;
    const PER_PERIOD: u64 = 203;
    const OMEGA: f64 = 2.0 * PI * F;
    /// The output interval, s.
    const DT: f64 = 1.0 / (F * PER_PERIOD as f64);

    fn row(k: u64) -> Row {
        let t = k as f64 / (F * PER_PERIOD as f64);
        let floor = [(10..20), (40..45), (150..160)]
            .iter()
            .any(|r| r.contains(&k)) as u64 as f64;
        Row {
            t,
            z: (OMEGA * t).sin(),
            z_com: 0.1 + (OMEGA * t).cos(),
            v_com: -OMEGA * (OMEGA * t).sin(),
            f_part: 3.0 + 2.0 * (OMEGA * t).cos(),
            floor_contacts: floor,
            // One burst against the lid, in period 1.
            ceiling_contacts: (300..305).contains(&k) as u64 as f64,
            grain_dissipated_j: 1e-3 * k as f64,
            ..Default::default()
        }
    }

    #[test]
    fn a_run_whose_record_is_known() {
        // Six whole periods and 50 samples of a seventh.
        let n = 6 * PER_PERIOD + 50;
        let rec = Record::compact(F, DT, (0..n).map(row));
        // 203 samples a period: a resampling stride of round(203/40) = 5, impacts after
        // round(203/4) = 51 quiet samples.
        assert_eq!((rec.stride, rec.quiet), (5, 51));
        assert_eq!(rec.periods.len(), 7);
        for (p, period) in rec.periods.iter().enumerate() {
            let first = p as u64 * PER_PERIOD;
            assert_eq!((period.index, period.first_sample), (p as u64, first));
            assert_eq!(period.t_first_s, row(first).t);
            assert_eq!(period.dissipated_first_j, row(first).grain_dissipated_j);
            let samples = if p < 6 { PER_PERIOD } else { 50 };
            assert_eq!(period.z.n, samples as f64, "period {p}");
            if p < 6 {
                // z = sin ωt = cos(ωt − π/2) and f_part = 3 + 2 cos ωt, fitted exactly.
                let (a, phase) = period.z.first_harmonic().unwrap();
                assert!((a - 1.0).abs() < 1e-9 && (phase + PI / 2.0).abs() < 1e-9);
                let (mean, b, c) = period.f_part.solve().unwrap();
                assert!((mean - 3.0).abs() < 1e-9 && (b - 2.0).abs() < 1e-9 && c.abs() < 1e-9);
                // Extremes of the samples, within one sample's step of ±1 (and 0.1 ± 1).
                let near = |got: f64, want: f64| (got - want).abs() < 1e-3;
                assert!(near(period.z_max, 1.0) && near(period.z_min, -1.0));
                assert!(near(period.z_com_max, 1.1) && near(period.z_com_min, -0.9));
                assert!(near(period.v_com_max / OMEGA, 1.0));
                assert!(near(period.v_com_min / OMEGA, -1.0));
                // The section at t = (p + q/8)/f: z_com = 0.1 + cos(2πq/8), interpolated.
                for (q, &(z, v)) in period.section.iter().enumerate() {
                    let phase = 2.0 * PI * q as f64 / SECTION_PHASES as f64;
                    assert!((z - (0.1 + phase.cos())).abs() < 1e-7, "p {p} q {q}: {z}");
                    assert!(
                        (v + OMEGA * phase.sin()).abs() < 1e-5 * OMEGA,
                        "p {p} q {q}: {v}"
                    );
                }
            }
            // The bursts at samples 10 and 150 begin impacts; the one at 40 follows 20 quiet
            // samples only (< 51) and does not.
            let floor = if p == 0 { 2 } else { 0 };
            let ceiling = if p == 1 { 1 } else { 0 };
            assert_eq!(
                (period.floor_impacts, period.ceiling_impacts),
                (floor, ceiling)
            );
        }
        // The seventh period's section points at q/8 of a period ≥ 50 samples in are not
        // reached (q ≥ 2: 2/8 · 203 > 50); q = 0 and 1 are.
        let last = &rec.periods[6].section;
        assert!(last[0].0.is_finite() && last[1].0.is_finite());
        assert!(last[2..].iter().all(|(z, v)| z.is_nan() && v.is_nan()));
        // Every fifth sample's z_com, to nine digits.
        assert_eq!(rec.z_com_resampled.len() as u64, n.div_ceil(5));
        for (i, &z) in rec.z_com_resampled.iter().enumerate() {
            assert_eq!(z, nine_digits(row(5 * i as u64).z_com), "resampled {i}");
        }
        assert_eq!(rec.resampled_interval_s(), 5.0 * DT);
        assert_eq!(rec.z_com_from(11), rec.z_com_resampled[3..].to_vec());
        // The tail: the samples of the last 4 periods, ending with the last sample.
        let last_row = row(n - 1);
        assert_eq!(*rec.tail.last().unwrap(), last_row);
        let first_kept = rec.tail[0].t;
        assert!(first_kept >= last_row.t - 4.0 / F);
        assert!(row(n - rec.tail.len() as u64 - 1).t < last_row.t - 4.0 / F);
        // Section points of every second period at phase 0: periods 0, 2, 4 and 6.
        let (z, _) = section_points(&rec.periods, 0, 2);
        assert_eq!(z.len(), 4);
    }

    #[test]
    fn an_impact_begins_after_the_quiet_samples() {
        let mut zeros = 3;
        // Three samples without contact before: a new impact; then contact goes on.
        assert!(impact(&mut zeros, 1.0, 3));
        assert!(!impact(&mut zeros, 2.0, 3));
        // Two quiet samples are fewer than three: not new.
        assert!(!impact(&mut zeros, 0.0, 3) && !impact(&mut zeros, 0.0, 3));
        assert!(!impact(&mut zeros, 1.0, 3));
        for _ in 0..3 {
            assert!(!impact(&mut zeros, 0.0, 3));
        }
        assert_eq!(zeros, 3);
        assert!(impact(&mut zeros, 1.0, 3));
    }

    #[test]
    fn nine_significant_digits() {
        assert_eq!(nine_digits(1.234_567_891_23), 1.234_567_89);
        assert_eq!(nine_digits(-9.876_543_216e-7), -9.876_543_22e-7);
        assert!(nine_digits(f64::NAN).is_nan());
        assert_eq!(nine_digits(f64::INFINITY), f64::INFINITY);
    }

    /// A row's and a period's values go out in the order of their columns and come back as
    /// themselves: each field distinct, so a field written to another column or read from
    /// one shows.
    #[test]
    fn rows_and_periods_round_trip_through_their_values() {
        let r = Row {
            t: 1.0,
            z: 2.0,
            z_com: 3.0,
            v_com: 4.0,
            z_low: 5.0,
            z_high: 6.0,
            f_part: 7.0,
            floor_contacts: 8.0,
            ceiling_contacts: 9.0,
            grain_dissipated_j: 10.0,
        };
        let v = r.values();
        assert_eq!(v, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0]);
        assert_eq!(Row::COLUMNS[2], "z_com");
        assert_eq!(Row::from_values(&v), r);
        let rec = Record::compact(F, DT, (0..2 * PER_PERIOD).map(row));
        let p = &rec.periods[1];
        let values = p.values();
        assert_eq!(values.len(), Period::columns().len());
        let back = Period::from_values(&values);
        assert_eq!(back.values(), values);
        assert_eq!(
            (back.index, back.first_sample, back.floor_impacts),
            (1, PER_PERIOD, 0)
        );
        assert_eq!(back.z, p.z);
        assert_eq!(back.f_part, p.f_part);
        assert_eq!(back.section, p.section);
        assert_eq!(
            values[Period::columns()
                .iter()
                .position(|c| c == "z_com_max")
                .unwrap()],
            p.z_com_max
        );
    }

    /// A period's section survives a checkpoint's JSON: the points the run reached as
    /// themselves, those it did not (NaN, or a point with one NaN coordinate) as null and back
    /// as NaN; a section of the wrong length is refused. Catches the null rule applied to the
    /// wrong points and a length check of the wrong sense.
    #[test]
    fn a_partial_section_round_trips_through_json() {
        let rec = Record::compact(F, DT, (0..PER_PERIOD + 50).map(row));
        let mut p = rec.periods[1].clone();
        p.section[1].1 = f64::NAN;
        let text = serde_json::to_string(&p).unwrap();
        let back: Period = serde_json::from_str(&text).unwrap();
        assert!(back.section[0].0.is_finite() && back.section[0] == p.section[0]);
        assert!(back.section[1].0.is_nan() && back.section[1].1.is_nan());
        assert!(back.section[2..]
            .iter()
            .all(|(z, v)| z.is_nan() && v.is_nan()));
        let nulls = text.matches("null").count();
        assert_eq!(nulls, SECTION_PHASES - 1, "{text}");
        let short = text.replacen("null,", "", 1);
        let e = serde_json::from_str::<Period>(&short)
            .unwrap_err()
            .to_string();
        assert!(e.contains("7 section points"), "{e}");
    }

    /// The recorder's count of resampled points is the number it handed out, after each
    /// sample (an upgraded record finds the checkpoint's place in `record-resampled.csv` by it),
    /// and the section points it holds back are only those of the period under way (a closed
    /// period's kept would grow a checkpoint by a period's points every period).
    #[test]
    fn the_resampled_count_is_what_was_handed_out() {
        let mut recorder = Recorder::new(F, DT);
        let mut handed = 0u64;
        for k in 0..(PER_PERIOD + 7) {
            recorder.push(&row(k), &mut |e| {
                if let Emitted::Resampled(_) = e {
                    handed += 1;
                }
            });
            assert_eq!(recorder.resampled_rows(), handed, "after sample {k}");
            // Only points of a period not yet closed wait (at most a period's worth).
            assert!(recorder.pending.len() <= SECTION_PHASES, "after sample {k}");
        }
        assert_eq!(handed, (PER_PERIOD + 7).div_ceil(5));
    }

    /// A section time that falls on a sample is taken at that sample, so a run that ends on
    /// one keeps its point: 2 Hz sampled 400 times a second puts phase 1/8 of period 0 at
    /// sample 25 exactly (t = 0.0625 s in binary). Catches the due test `ts > t` turned into
    /// `ts ≥ t`, which waits for a sample after it that a run ending there never has.
    #[test]
    fn a_section_time_on_the_last_sample_is_kept() {
        let rows = (0..=25).map(|k| {
            let t = k as f64 / 400.0;
            Row {
                t,
                z_com: 1.0 + t,
                v_com: 1.0,
                ..Default::default()
            }
        });
        let rec = Record::compact(2.0, 1.0 / 400.0, rows);
        assert_eq!(rec.periods.len(), 1);
        let (z, v) = rec.periods[0].section[1];
        assert!(
            (z - 1.0625).abs() < 1e-15 && (v - 1.0).abs() < 1e-12,
            "{z} {v}"
        );
        assert!(rec.periods[0].section[2].0.is_nan());
    }
}
