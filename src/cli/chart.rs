//! `pdamp chart`: speed against accuracy for every integrator variant (issue 7).

use crate::accuracy::Variant;
use crate::study::chart::{chart, write, ChartOptions};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Scene file (TOML) with the material and contact law. Default: the bundled paper scene.
    pub scene: Option<PathBuf>,
    /// The CI version: 60 grains, a factor-2 ladder, short driven runs, no regime runs
    /// (about a minute). The full chart takes about an hour on two cores.
    #[arg(long)]
    pub quick: bool,
    /// Where chart.csv, costs.csv, instability.csv, chart.md and chart.svg/png go
    /// [default: pdamp-out/chart, or pdamp-out/chart-quick].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Where the driven runs keep their directories; a rerun reuses what is finished
    /// [default: OUT/runs].
    #[arg(long)]
    pub work: Option<PathBuf>,
    /// Runs at once [default: all cores]. Costs are measured before, one at a time.
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Settled-bed cache directory [default: $PDAMP_CACHE or .pdamp-cache].
    #[arg(long)]
    pub cache: Option<PathBuf>,
    /// Engines to chart: the reference's three integrator variants, the fast engine's one, or
    /// both; verlet-predicted (the reference at the paper's δt, the baseline of every cost and
    /// of the regime runs) is always charted.
    #[arg(long, value_delimiter = ',', default_values = ["reference", "fast"])]
    pub engine: Vec<crate::scene::EngineKind>,
    /// Only redraw the figure and the tables of the chart in DIR from its chart.json.
    #[arg(long, value_name = "DIR")]
    pub replot: Option<PathBuf>,
}

pub fn main(a: Args) -> Result<i32, String> {
    if let Some(dir) = &a.replot {
        let c = crate::study::chart::read(dir)?;
        write(&c, dir)?;
        println!(
            "pdamp chart --replot: {} points; files rewritten in {}/",
            c.points.len(),
            dir.display()
        );
        return Ok(0);
    }
    let scene = super::load_scene(a.scene.as_deref())?;
    let out = a.out.unwrap_or_else(|| {
        PathBuf::from(if a.quick {
            "pdamp-out/chart-quick"
        } else {
            "pdamp-out/chart"
        })
    });
    let o = ChartOptions {
        quick: a.quick,
        work_dir: a.work.unwrap_or_else(|| out.join("runs")),
        out_dir: out.clone(),
        cache_dir: a.cache.unwrap_or_else(crate::io::cache::default_dir),
        jobs: a
            .jobs
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())),
        show_progress: true,
        variants: Variant::of_engines(&a.engine),
    };
    let c = chart(&scene, &o, &super::INTERRUPTED)?;
    write(&c, &out)?;
    for i in &c.instability {
        let v = i.variant;
        println!(
            "{:>17}: stable to {}, fails at {} ({}); bound {:.3e} s, allowed {:.3e} s",
            v.name(),
            i.last_stable_dt_s
                .map_or("—".into(), |d| format!("{d:.3e} s")),
            i.failed_at_dt_s
                .map_or("—".into(), |d| format!("{d:.3e} s")),
            i.how,
            i.bound_dt_s,
            i.allowed_dt_s
        );
    }
    for (obs, v, q) in &c.orders {
        println!("  order {q:5.2}  {obs} ({})", v.name());
    }
    println!(
        "pdamp chart: {} points in {:.0} s; results in {}/ (chart.csv, costs.csv, instability.csv, chart.md, chart.svg)",
        c.points.len(),
        c.wall_s,
        out.display()
    );
    Ok(0)
}
