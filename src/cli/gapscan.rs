//! `pdamp gap-scan`: the damper at one frequency for a range of box heights.

use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Scene file (TOML). Default: the bundled paper scene.
    pub scene: Option<PathBuf>,
    /// Excitation frequency, Hz.
    #[arg(long, default_value_t = 14.5)]
    pub freq: f64,
    /// Box heights FROM:TO:N, m (both ends included).
    #[arg(long, default_value = "0.06:0.18:7")]
    pub lz: String,
    /// Simulated time per height, s [default: the scene's run.duration_s].
    #[arg(long)]
    pub duration: Option<f64>,
    /// Start of the steady-state window, s [default: duration/3].
    #[arg(long)]
    pub transient: Option<f64>,
    /// Time step, s [default: the scene's run.dt_s].
    #[arg(long)]
    pub dt: Option<f64>,
    /// Heights run at once [default: all cores].
    #[arg(long)]
    pub jobs: Option<usize>,
    #[arg(long, default_value = "pdamp-out/gap-scan")]
    pub out: PathBuf,
    /// Settled-bed cache directory [default: $PDAMP_CACHE or .pdamp-cache].
    #[arg(long)]
    pub cache: Option<PathBuf>,
    /// Redraw the figure of the scan in DIR from its gap-scan.json, and stop.
    #[arg(long, value_name = "DIR")]
    pub replot: Option<std::path::PathBuf>,
    /// SVG only (no PNG beside the SVG).
    #[arg(long)]
    pub svg_only: bool,
}

pub fn main(a: Args) -> Result<i32, String> {
    if let Some(dir) = &a.replot {
        crate::study::gapscan::replot(dir, !a.svg_only)?;
        println!(
            "pdamp gap-scan --replot: figure redrawn in {}",
            dir.display()
        );
        return Ok(0);
    }
    let mut scene = super::load_scene(a.scene.as_deref())?;
    if let Some(d) = a.duration {
        scene.run.duration_s = d;
    }
    if let Some(dt) = a.dt {
        scene.run.dt_s = dt;
    }
    scene.excitation.frequency_hz = a.freq;
    super::admit(
        &scene,
        None,
        crate::study::admit::Checks {
            duration: true,
            force: false,
        },
    )?;
    let heights = crate::study::gapscan::parse_heights(&a.lz)?;
    let transient = a.transient.unwrap_or(scene.run.duration_s / 3.0);
    crate::analysis::response::check_window(
        a.freq,
        scene.run.duration_s,
        transient,
        scene.run.output_interval_s,
    )?;
    let jobs = a
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let cache = a
        .cache
        .clone()
        .unwrap_or_else(crate::io::cache::default_dir);
    std::fs::create_dir_all(&a.out)
        .map_err(|e| format!("cannot create {}: {e}", a.out.display()))?;
    eprintln!(
        "pdamp gap-scan: {} heights {}–{} m at {} Hz, {} s each (each settles its own bed), {} jobs",
        heights.len(),
        heights[0],
        heights[heights.len() - 1],
        a.freq,
        scene.run.duration_s,
        jobs
    );
    let mut bar = crate::io::progress::StudyProgress::new("gap-scan", 0);
    let results = crate::study::gapscan::run(
        &scene,
        a.freq,
        &heights,
        transient,
        jobs,
        &a.out,
        &cache,
        &super::INTERRUPTED,
        |lz, r, done| {
            bar.update(done, &[]);
            bar.println(&match r {
                Ok(row) => format!(
                    "pdamp gap-scan: Lz = {lz:.4} m (gap {:.1} mm): X = {:.2} mm, P = {:.3} W, {}",
                    row.gap_m * 1e3,
                    row.response.x_first_harmonic_m * 1e3,
                    row.response.grain_power_w,
                    row.response.regime
                ),
                Err(e) => format!("pdamp gap-scan: Lz = {lz:.4} m FAILED: {e}"),
            })
        },
    );
    bar.finish();
    let rows: Vec<_> = results
        .iter()
        .filter_map(|r| r.as_ref().ok().cloned())
        .collect();
    crate::study::gapscan::write(&a.out, &scene, a.freq, &rows, !a.svg_only)?;
    if let Some(b) = rows.iter().min_by(|x, y| {
        x.response
            .x_first_harmonic_m
            .total_cmp(&y.response.x_first_harmonic_m)
    }) {
        println!(
            "pdamp gap-scan: smallest X = {:.2} mm at Lz = {:.4} m (gap {:.1} mm); results in {}/gap-scan.csv, .json, .svg",
            b.response.x_first_harmonic_m * 1e3,
            b.lz_m,
            b.gap_m * 1e3,
            a.out.display()
        );
    }
    let failed = results.len() - rows.len();
    if failed > 0 {
        eprintln!("pdamp gap-scan: INCOMPLETE: {failed} heights failed; rerun to retry them");
        return Ok(1);
    }
    Ok(0)
}
