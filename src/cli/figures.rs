//! `pdamp figures SWEEPDIR`: the paper's Figs. 2–8 from a sweep; `pdamp figures sweep.json`:
//! Fig. 2 alone from a collected sweep (as committed under `reference/paper/`).

use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// A sweep directory (from `pdamp sweep`), or a collected `sweep.json` (Fig. 2 only).
    pub sweep: PathBuf,
    /// Where the figures go [default: SWEEPDIR/figures, or beside the .json].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// SVG only (no PNG beside each SVG).
    #[arg(long)]
    pub svg_only: bool,
}

pub fn main(a: Args) -> Result<i32, String> {
    if a.sweep.is_file() {
        let out = a.out.unwrap_or_else(|| {
            a.sweep
                .parent()
                .map_or_else(|| PathBuf::from("."), |p| p.to_path_buf())
        });
        let p = crate::study::figures::draw_frf(&a.sweep, &out, !a.svg_only)?;
        println!(
            "pdamp figures: Fig. 2 of {} in {}",
            a.sweep.display(),
            p.display()
        );
        return Ok(0);
    }
    let out = a.out.unwrap_or_else(|| a.sweep.join("figures"));
    let (files, absent) = crate::study::figures::draw(&a.sweep, &out, !a.svg_only)?;
    for f in &files {
        println!("  {}", f.display());
    }
    for f in &absent {
        println!("  no detail figure at {f} Hz: not in the sweep");
    }
    if !absent.is_empty() {
        println!("  (add the missing frequencies to the sweep with --freqs)");
    }
    println!("pdamp figures: {} files in {}", files.len(), out.display());
    Ok(0)
}
