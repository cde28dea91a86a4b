//! The design step the paper took first (§1, §4): the gap. `pdamp gap-scan` runs the coupled
//! damper at one frequency for a range of box heights Lz, each from its own settled bed (the
//! fill depends on the box), through the sweep's machinery (one single-frequency sweep per Lz,
//! so every run is resumable and analysed alike), and reports against the gap Lz − bed top:
//! X, the grains' dissipated power, and their effective mass M_g = F̂/(ω²Ẑ).

use crate::analysis::response::Response;
use crate::io::plot::{save_panels, Figure};
use crate::scene::Scene;
use crate::study::error::Error;
use crate::study::sweep::{self, Outcome, Plan};
use serde::Serialize;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct GapRow {
    pub lz_m: f64,
    /// Lz minus the top of the settled bed, m.
    pub gap_m: f64,
    pub response: Response,
}

/// "0.06:0.2:8": N heights from FROM to TO, both included.
pub fn parse_heights(spec: &str) -> Result<Vec<f64>, Error> {
    let f: Vec<&str> = spec.split(':').collect();
    let message = || format!("--lz {spec:?}: expected FROM:TO:N, e.g. 0.06:0.2:8 (m, m, count)");
    let bad = || Error::option("--lz", message());
    if f.len() != 3 {
        return Err(bad());
    }
    let a: f64 = f[0].trim().parse().map_err(|_| bad())?;
    let b: f64 = f[1].trim().parse().map_err(|_| bad())?;
    let n: usize = f[2].trim().parse().map_err(|_| bad())?;
    if !(a.is_finite() && b.is_finite() && a > 0.0 && b >= a) || n == 0 || n > 1000 {
        return Err(Error::option(
            "--lz",
            format!("{}; need 0 < FROM ≤ TO and 1 ≤ N ≤ 1000", message()),
        ));
    }
    Ok(if n == 1 {
        vec![a]
    } else {
        (0..n)
            .map(|k| a + (b - a) * k as f64 / (n - 1) as f64)
            .collect()
    })
}

/// Run every height (skipping those already complete in `out`), `jobs` at a time;
/// `report(lz, row, fraction done)` hears each as it finishes, on the calling thread.
#[allow(clippy::too_many_arguments)]
pub fn run(
    scene: &Scene,
    f_hz: f64,
    heights: &[f64],
    transient_s: f64,
    jobs: usize,
    out: &Path,
    cache_dir: &Path,
    interrupt: &AtomicBool,
    mut report: impl FnMut(f64, &Result<GapRow, Error>, f64),
) -> Vec<Result<GapRow, Error>> {
    let mut finished = 0;
    let rows = crate::parallel::map(
        heights,
        jobs,
        interrupt,
        |task| {
            one(
                scene,
                f_hz,
                *task.item,
                transient_s,
                out,
                cache_dir,
                interrupt,
            )
        },
        |event| {
            if let crate::parallel::Event::Finished { index, result } = event {
                finished += 1;
                let fraction = finished as f64 / heights.len() as f64;
                match result {
                    Ok(r) => report(heights[index], r, fraction),
                    Err(p) => report(heights[index], &Err(Error::Bug(p.to_string())), fraction),
                }
            }
        },
    );
    rows.into_iter()
        .flatten()
        .map(|r| r.unwrap_or_else(|p| Err(Error::Bug(p.to_string()))))
        .collect()
}

fn one(
    scene: &Scene,
    f_hz: f64,
    lz: f64,
    transient_s: f64,
    out: &Path,
    cache_dir: &Path,
    interrupt: &AtomicBool,
) -> Result<GapRow, Error> {
    let at = |e: Error| e.context(format!("Lz = {lz} m"));
    let mut s = scene.clone();
    s.enclosure.lz_m = lz;
    s.excitation.frequency_hz = f_hz;
    s.validate().map_err(|e| at(e.into()))?;
    let dir = out.join(format!("lz-{lz:.5}m"));
    let plan = sweep::open(&dir, &Plan::new(&s, vec![f_hz], transient_s, None)?)?;
    let bed = sweep::bed(&plan, cache_dir, |_, _| !interrupt.load(Ordering::SeqCst))?;
    let response = match sweep::run_frequency(&plan, f_hz, &bed, &dir, interrupt, None) {
        Outcome::Done(r) => *r,
        Outcome::Skipped => sweep::read_analysis(&sweep::finished_dir(&dir, f_hz))?,
        Outcome::Failed(e) => return Err(at(e)),
        Outcome::Interrupted(e) => return Err(at(Error::Interrupted(e))),
        Outcome::Busy(e) => return Err(at(Error::Unavailable(e))),
    };
    Ok(GapRow {
        lz_m: lz,
        gap_m: lz - bed.report.top_m,
        response,
    })
}

/// gap-scan.csv, gap-scan.json and the figure (SVG, PNG beside it when `png`).
pub fn write(
    out: &Path,
    scene: &Scene,
    f_hz: f64,
    rows: &[GapRow],
    png: bool,
) -> Result<(), Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "lz_m",
        "gap_m",
        "x_first_harmonic_m",
        "x_half_pp_m",
        "grain_power_w",
        "grain_mass_re_kg",
        "grain_damping_n_s_m",
        "loss_factor",
        "floor_impacts_per_period",
        "ceiling_impacts_per_period",
        "regime",
        "steady",
    ])
    .expect("in memory");
    let omega = 2.0 * std::f64::consts::PI * f_hz;
    for r in rows {
        let q = &r.response;
        w.write_record([
            r.lz_m.to_string(),
            r.gap_m.to_string(),
            q.x_first_harmonic_m.to_string(),
            q.x_half_pp_m.to_string(),
            q.grain_power_w.to_string(),
            q.grain_mass_re_kg.to_string(),
            (-omega * q.grain_mass_im_kg).to_string(),
            q.loss_factor.to_string(),
            q.floor_impacts_per_period.to_string(),
            q.ceiling_impacts_per_period.to_string(),
            q.regime.to_string(),
            q.steady.to_string(),
        ])
        .expect("in memory");
    }
    let head = format!(
        "# pdamp {} gap scan at f = {f_hz} Hz of scene {}; SI units; `pdamp gap-scan`\n",
        env!("CARGO_PKG_VERSION"),
        scene.hash()
    );
    let body = String::from_utf8(w.into_inner().expect("in memory")).expect("utf-8");
    let csv = out.join("gap-scan.csv");
    crate::io::write_atomic(&csv, (head + &body).as_bytes())
        .map_err(Error::io("cannot write", &csv))?;
    let best = rows.iter().min_by(|a, b| {
        a.response
            .x_first_harmonic_m
            .total_cmp(&b.response.x_first_harmonic_m)
    });
    let json = serde_json::json!({
        "provenance": {"pdamp_version": env!("CARGO_PKG_VERSION"), "utc": crate::io::utc_now(), "scene_hash": scene.hash()},
        "frequency_hz": f_hz,
        "optimum_lz_m": best.map(|b| b.lz_m),
        "rows": rows,
    });
    let json_file = out.join("gap-scan.json");
    crate::io::write_atomic(
        &json_file,
        serde_json::to_string_pretty(&json)
            .expect("serialises")
            .as_bytes(),
    )
    .map_err(Error::io("cannot write", &json_file))?;
    Ok(save_panels(
        &figure(rows, f_hz),
        3,
        &out.join("gap-scan.svg"),
        png,
    )?)
}

/// Redraw `gap-scan.svg` (and `.png`) in `dir` from the `gap-scan.json` a scan wrote there.
pub fn replot(dir: &Path, png: bool) -> Result<(), Error> {
    #[derive(serde::Deserialize)]
    struct File {
        frequency_hz: f64,
        rows: Vec<GapRow>,
    }
    let path = dir.join("gap-scan.json");
    let text = std::fs::read_to_string(&path).map_err(Error::io("", &path))?;
    let f: File = serde_json::from_str(&text)
        .map_err(|e| Error::malformed(&path, format!("not a pdamp gap scan ({e})")))?;
    Ok(save_panels(
        &figure(&f.rows, f.frequency_hz),
        3,
        &dir.join("gap-scan.svg"),
        png,
    )?)
}

/// The gap scan's three panels: X, the grains' power, their effective mass, against the gap.
fn figure(rows: &[GapRow], f_hz: f64) -> Vec<Figure> {
    let mm = |f: &dyn Fn(&GapRow) -> f64| -> Vec<(f64, f64)> {
        rows.iter().map(|r| (1e3 * r.gap_m, f(r))).collect()
    };
    let a = Figure::new(
        &format!("box amplitude against the gap, f = {f_hz} Hz"),
        "gap Lz − bed top (mm)",
        "X (mm)",
    )
    .with_size(560.0, 400.0)
    .line(
        "first harmonic",
        mm(&|r| 1e3 * r.response.x_first_harmonic_m),
    )
    .scatter("", mm(&|r| 1e3 * r.response.x_first_harmonic_m));
    let b = Figure::new("grains' dissipated power", "gap Lz − bed top (mm)", "P (W)")
        .with_size(560.0, 400.0)
        .line("normal + friction", mm(&|r| r.response.grain_power_w));
    let c = Figure::new(
        "grains' effective mass M_g = F/(ω²Z)",
        "gap Lz − bed top (mm)",
        "kg",
    )
    .with_size(560.0, 400.0)
    .line("Re M_g", mm(&|r| r.response.grain_mass_re_kg))
    .line("−Im M_g", mm(&|r| -r.response.grain_mass_im_kg));
    vec![a, b, c]
}
