//! `pdamp upgrade`: run directories written by an older pdamp brought to the current record
//! format (`io::record::upgrade`), so that they read and resume.

use crate::io::record::{self, Upgraded};
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    /// Run directories (holding `record-resampled.csv`), or sweep directories, whose
    /// `f-*Hz` and `f-*Hz.partial` subdirectories are upgraded.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
}

/// The run directories in `dir`: itself if it holds a record, else its subdirectories that do.
fn run_dirs(dir: &Path) -> Result<Vec<PathBuf>, String> {
    if dir.join(record::RESAMPLED_FILE).exists() {
        return Ok(vec![dir.to_path_buf()]);
    }
    let entries = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut out: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join(record::RESAMPLED_FILE).exists())
        .collect();
    out.sort();
    if out.is_empty() {
        return Err(format!(
            "{}: neither a run directory with a compact record nor a sweep directory holding one",
            dir.display()
        ));
    }
    Ok(out)
}

pub fn main(a: Args) -> Result<i32, String> {
    for top in &a.dirs {
        for dir in run_dirs(top)? {
            let what = match record::upgrade(&dir)? {
                Upgraded::Current => "already current",
                Upgraded::Finished => "upgraded (finished run)",
                Upgraded::Partial => "upgraded (run in progress; its checkpoint updated)",
            };
            println!("{}: {what}", dir.display());
        }
    }
    Ok(0)
}
