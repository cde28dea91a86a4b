//! Files at the edge: time series, summaries, snapshots, the settled-state cache, progress,
//! and the readers of the analysis input.

pub mod cache;
pub mod progress;
pub mod run;
pub mod series;
pub mod snapshot;

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

/// Write a text file atomically: to a temporary name, flushed and synced, then renamed.
pub fn write_atomic(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    let tmp = path.with_extension("tmp-write");
    {
        let mut f = BufWriter::new(File::create(&tmp)?);
        f.write_all(contents)?;
        f.flush()?;
        f.get_ref().sync_all()?;
    }
    std::fs::rename(&tmp, path)
}
