//! `absrp-sweep merge DIRS... --out DIR`: the kind in the first shard's `shard.json` picks
//! the job whose merge ([`crate::driver::merge`]) joins them.

use crate::shard::SHARD_FILE;
use crate::sweep_shard::SWEEP_SHARD;
use crate::JobError;
use std::path::{Path, PathBuf};

/// `absrp-sweep merge DIRS...`: the shard kind of the first directory picks the merge.
pub fn merge_any(dirs: &[PathBuf], out: &Path) -> Result<String, JobError> {
    let first = dirs
        .first()
        .ok_or_else(|| JobError::input("merge needs at least one shard directory"))?;
    let p = first.join(SHARD_FILE);
    let text = crate::read_text(&p)?;
    let kind = serde_json::from_str::<serde_json::Value>(&text)
        .ok()
        .and_then(|v| v.get("kind").and_then(|k| k.as_str()).map(String::from))
        .ok_or_else(|| JobError::input(format!("{}: not a shard file (no kind)", p.display())))?;
    match kind.as_str() {
        SWEEP_SHARD => crate::sweep::merge_sweep(dirs, out),
        crate::mc::MC_SHARD => crate::mc::merge_mc(dirs, out),
        crate::explore::EXPLORE_SHARD => crate::explore::merge_explore(dirs, out),
        k => Err(JobError::input(format!(
            "{}: a {k} shard; absrp-sweep merge joins {SWEEP_SHARD}, {} and {} shards \
             (map shards: absrp-map merge)",
            p.display(),
            crate::mc::MC_SHARD,
            crate::explore::EXPLORE_SHARD
        ))),
    }
}
