//! `pdamp figures SWEEPDIR`: the paper's Figs. 2–8 from a sweep.

use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// A sweep directory (from `pdamp sweep`).
    pub sweep: PathBuf,
    /// Where the figures go [default: SWEEPDIR/figures].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// SVG only (no PNG through rsvg-convert).
    #[arg(long)]
    pub svg_only: bool,
}

pub fn main(a: Args) -> Result<i32, String> {
    let out = a.out.unwrap_or_else(|| a.sweep.join("figures"));
    let (files, absent) = crate::io::figures::draw(&a.sweep, &out, !a.svg_only)?;
    for f in &files {
        println!("  {}", f.display());
    }
    if !absent.is_empty() {
        let list: Vec<String> = absent.iter().map(|f| format!("{f} Hz")).collect();
        println!(
            "  not in the sweep (no detail figure): {} — add them with --freqs",
            list.join(", ")
        );
    }
    println!("pdamp figures: {} files in {}", files.len(), out.display());
    Ok(0)
}
