//! Shards: a deterministic slice of a job's work (`--shard I/N`, or a Slurm array task), and
//! the self-describing partial results that `merge` joins into exactly what one unsharded run
//! writes.

use crate::JobError;
use serde::{Deserialize, Serialize};

/// One slice of N: work item k belongs to shard `index` when k mod N = index − 1 (round
/// robin, so every shard gets a similar mix of the work).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// 1-based.
    pub index: usize,
    pub count: usize,
}

/// Most shards a job may be cut into.
pub const MAX_SHARDS: usize = 100_000;

impl Shard {
    pub fn owns(&self, k: usize) -> bool {
        k % self.count == self.index - 1
    }

    fn new(index: usize, count: usize, what: &str) -> Result<Self, JobError> {
        if count == 0 || count > MAX_SHARDS || index == 0 || index > count {
            return Err(JobError::input(format!(
                "invalid {what} = {index}/{count}: needs 1 <= I <= N <= {MAX_SHARDS}"
            )));
        }
        Ok(Self { index, count })
    }

    /// `--shard I/N` when given; otherwise the Slurm array task this process runs as, if any
    /// (`SLURM_ARRAY_TASK_ID` − `SLURM_ARRAY_TASK_MIN` + 1 of `SLURM_ARRAY_TASK_COUNT`, or of
    /// `SLURM_ARRAY_TASK_MAX` − `SLURM_ARRAY_TASK_MIN` + 1); otherwise None (the whole job).
    pub fn from_flag_or_env(flag: Option<&str>) -> Result<Option<Self>, JobError> {
        if let Some(s) = flag {
            let bad = || {
                JobError::input(format!(
                    "invalid --shard = {s}: expected I/N with 1 <= I <= N, e.g. 2/8"
                ))
            };
            let (i, n) = s.split_once('/').ok_or_else(bad)?;
            let i: usize = i.trim().parse().map_err(|_| bad())?;
            let n: usize = n.trim().parse().map_err(|_| bad())?;
            return Self::new(i, n, "--shard").map(Some);
        }
        let var = |k: &str| std::env::var(k).ok().filter(|v| !v.is_empty());
        let Some(id) = var("SLURM_ARRAY_TASK_ID") else {
            return Ok(None);
        };
        let num = |k: &str, v: &str| -> Result<usize, JobError> {
            v.trim()
                .parse()
                .map_err(|_| JobError::input(format!("invalid {k} = {v}: expected a whole number")))
        };
        let id = num("SLURM_ARRAY_TASK_ID", &id)?;
        // Slurm sets SLURM_ARRAY_TASK_MIN in every array job; without it the array is taken
        // as numbered from 1 (--array=1-N, as the bundled templates submit)
        let min = match var("SLURM_ARRAY_TASK_MIN") {
            Some(v) => num("SLURM_ARRAY_TASK_MIN", &v)?,
            None if id == 0 => {
                return Err(JobError::input(
                    "SLURM_ARRAY_TASK_ID = 0 without SLURM_ARRAY_TASK_MIN: pass --shard I/N",
                ))
            }
            None => 1,
        };
        let count = match (var("SLURM_ARRAY_TASK_COUNT"), var("SLURM_ARRAY_TASK_MAX")) {
            (Some(c), _) => num("SLURM_ARRAY_TASK_COUNT", &c)?,
            (None, Some(max)) => (num("SLURM_ARRAY_TASK_MAX", &max)? + 1).saturating_sub(min),
            (None, None) => {
                return Err(JobError::input(
                    "SLURM_ARRAY_TASK_ID is set without SLURM_ARRAY_TASK_COUNT or \
                     SLURM_ARRAY_TASK_MAX: pass --shard I/N",
                ))
            }
        };
        if id < min {
            return Err(JobError::input(format!(
                "invalid SLURM_ARRAY_TASK_ID = {id}: below SLURM_ARRAY_TASK_MIN = {min}"
            )));
        }
        // arrays numbered from 0 (--array=0-7) or from 1 (--array=1-8)
        let index = id - min + 1;
        Self::new(index, count, "Slurm array task").map(Some)
    }
}

/// What a shard directory holds (`shard.json`): enough to check that shards belong together
/// and to write the merged outputs without the original config files.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardInfo {
    /// "absrp.mc.shard" or "absrp.maps.shard".
    pub kind: String,
    pub tool_version: String,
    /// FNV-1a of every input text, hex.
    pub config_hash: String,
    pub seed: u64,
    pub shard: Shard,
    /// Total work items of the whole job (runs, or O/F values).
    pub total: usize,
    /// The items this shard computed.
    pub covers: Vec<usize>,
    /// The inputs themselves (config and referenced texts), by role.
    pub inputs: std::collections::BTreeMap<String, String>,
    /// Job-specific extras (e.g. the nominal run), as text.
    pub extra: std::collections::BTreeMap<String, String>,
}

pub const SHARD_FILE: &str = "shard.json";

pub use crate::outset::inputs_hash;

/// Most work items a shard file may describe (a corrupt `total` must not allocate without
/// bound).
pub const MAX_ITEMS: usize = 100_000_000;

/// Read the shard directories' `shard.json` and check that they are one complete job of
/// `kind`: same tool version, inputs, seed and shard count, every item exactly once, each
/// shard's index and count in range, and the merge's output `merged_out` none of the shard
/// directories (it would overwrite a shard's data). The error lists what is missing or
/// duplicated.
pub fn read_shards(
    dirs: &[std::path::PathBuf],
    kind: &str,
    merged_out: &std::path::Path,
) -> Result<Vec<(std::path::PathBuf, ShardInfo)>, JobError> {
    if dirs.is_empty() {
        return Err(JobError::input("merge needs at least one shard directory"));
    }
    let same_dir =
        |a: &std::path::Path, b: &std::path::Path| match (a.canonicalize(), b.canonicalize()) {
            (Ok(a), Ok(b)) => a == b,
            _ => a == b,
        };
    let mut out = Vec::new();
    for d in dirs {
        if same_dir(d, merged_out) {
            return Err(JobError::input(format!(
                "--out {} is one of the shard directories: the merge would overwrite that \
                 shard's data; write it elsewhere",
                merged_out.display()
            )));
        }
        let p = d.join(SHARD_FILE);
        let text = crate::read_text(&p)?;
        let info: ShardInfo = serde_json::from_str(&text)
            .map_err(|e| JobError::input(format!("{}: not a shard file: {e}", p.display())))?;
        if info.kind != kind {
            return Err(JobError::input(format!(
                "{}: a {} shard, not {kind}",
                p.display(),
                info.kind
            )));
        }
        Shard::new(
            info.shard.index,
            info.shard.count,
            &format!("{}: shard", p.display()),
        )?;
        if info.total > MAX_ITEMS {
            return Err(JobError::input(format!(
                "{}: total = {} work items: needs <= {MAX_ITEMS} (a corrupt shard file)",
                p.display(),
                info.total
            )));
        }
        // every file of the shard as its run wrote it, shard.json included
        let m = crate::outset::verify(d)?;
        if m.job != info.kind
            || m.config_hash != info.config_hash
            || m.seed.unwrap_or(0) != info.seed
        {
            return Err(JobError::input(format!(
                "{}: says {} (inputs {}, seed {}); its manifest says {} (inputs {}, seed {}): \
                 the shard's files are not those of one run",
                p.display(),
                info.kind,
                info.config_hash,
                info.seed,
                crate::one_line(&m.job),
                crate::one_line(&m.config_hash),
                m.seed.map_or("none".into(), |s| s.to_string())
            )));
        }
        out.push((d.clone(), info));
    }
    let first = out[0].1.clone();
    for (d, s) in &out[1..] {
        let differs = |what: &str, a: &dyn std::fmt::Display, b: &dyn std::fmt::Display| {
            JobError::input(format!(
                "{}: {what} {b} differs from {}'s {a}: shards of different jobs",
                d.display(),
                out[0].0.display()
            ))
        };
        if s.tool_version != first.tool_version {
            return Err(differs(
                "tool version",
                &first.tool_version,
                &s.tool_version,
            ));
        }
        if s.config_hash != first.config_hash {
            return Err(differs("config hash", &first.config_hash, &s.config_hash));
        }
        if s.seed != first.seed {
            return Err(differs("seed", &first.seed, &s.seed));
        }
        if s.shard.count != first.shard.count || s.total != first.total {
            return Err(differs("shard count", &first.shard.count, &s.shard.count));
        }
    }
    let n = first.shard.count;
    let mut seen = vec![0usize; n];
    for (_, s) in &out {
        seen[s.shard.index - 1] += 1;
    }
    let missing: Vec<String> = (0..n)
        .filter(|&i| seen[i] == 0)
        .map(|i| format!("{}/{n}", i + 1))
        .collect();
    let dup: Vec<String> = (0..n)
        .filter(|&i| seen[i] > 1)
        .map(|i| format!("{}/{n}", i + 1))
        .collect();
    if !missing.is_empty() || !dup.is_empty() {
        return Err(JobError::input(format!(
            "incomplete shard set: missing [{}], duplicated [{}]",
            missing.join(", "),
            dup.join(", ")
        )));
    }
    let mut covered = vec![false; first.total];
    for (d, s) in &out {
        for &k in &s.covers {
            if k >= first.total || covered[k] || !s.shard.owns(k) {
                return Err(JobError::input(format!(
                    "{}: item {k} is outside the shard's slice or covered twice",
                    d.display()
                )));
            }
            covered[k] = true;
        }
    }
    if let Some(k) = covered.iter().position(|c| !c) {
        return Err(JobError::input(format!(
            "incomplete shard set: item {k} of {} is in no shard",
            first.total
        )));
    }
    out.sort_by_key(|(_, s)| s.shard.index);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_work_round_robin() {
        let n = 5;
        for total in [0usize, 1, 4, 5, 23] {
            let mut seen = vec![0; total];
            for i in 1..=n {
                let s = Shard { index: i, count: n };
                for (k, c) in seen.iter_mut().enumerate() {
                    if s.owns(k) {
                        *c += 1;
                    }
                }
            }
            assert!(seen.iter().all(|&c| c == 1), "{total}: {seen:?}");
        }
    }

    /// A shard set of `count` in a fresh directory under the system temp dir, the first
    /// shard's file edited by `edit`.
    fn shard_set(
        name: &str,
        count: usize,
        edit: impl Fn(&mut ShardInfo),
    ) -> Vec<std::path::PathBuf> {
        let root = std::env::temp_dir().join(format!("absrp-shard-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        (1..=count)
            .map(|i| {
                let d = root.join(format!("s{i}"));
                let set = crate::outset::OutputSet::begin(&d).unwrap();
                let shard = Shard { index: i, count };
                let mut info = ShardInfo {
                    kind: "absrp.mc.shard".into(),
                    tool_version: "1".into(),
                    config_hash: "0".into(),
                    seed: 1,
                    shard,
                    total: 6,
                    covers: (0..6).filter(|&k| shard.owns(k)).collect(),
                    inputs: Default::default(),
                    extra: Default::default(),
                };
                let set_info = crate::outset::SetInfo::new(
                    &info.kind,
                    info.config_hash.clone(),
                    Some(info.seed),
                );
                if i == 1 {
                    edit(&mut info);
                }
                std::fs::write(
                    set.dir().join(SHARD_FILE),
                    serde_json::to_string(&info).unwrap(),
                )
                .unwrap();
                std::fs::write(set.dir().join("runs.csv"), format!("run\n{i}\n")).unwrap();
                set.commit(set_info, &[]).unwrap();
                d
            })
            .collect()
    }

    #[test]
    fn corrupt_shard_files_and_an_output_over_a_shard_are_refused() {
        let out = std::env::temp_dir().join("absrp-shard-merged-nowhere");
        let dirs = shard_set("ok", 3, |_| {});
        assert_eq!(read_shards(&dirs, "absrp.mc.shard", &out).unwrap().len(), 3);
        // each of these used to index out of bounds (exit 101)
        for (name, index, count) in [("over", 4, 3), ("zero", 0, 3), ("nocount", 1, 0)] {
            let dirs = shard_set(name, 3, |i| i.shard = Shard { index, count });
            let e = read_shards(&dirs, "absrp.mc.shard", &out)
                .unwrap_err()
                .message;
            assert!(
                e.contains(&format!("shard = {index}/{count}")) && e.contains("1 <= I <= N"),
                "{e}"
            );
        }
        let dirs = shard_set("huge", 3, |i| i.total = usize::MAX);
        let e = read_shards(&dirs, "absrp.mc.shard", &out)
            .unwrap_err()
            .message;
        assert!(e.contains("total"), "{e}");
        let dirs = shard_set("self", 3, |_| {});
        let e = read_shards(&dirs, "absrp.mc.shard", &dirs[1])
            .unwrap_err()
            .message;
        assert!(e.contains("one of the shard directories"), "{e}");
    }

    #[test]
    fn shard_data_is_verified_against_its_manifest() {
        let out = std::env::temp_dir().join("absrp-shard-merged-nowhere");
        // a run's row edited after the shard was written
        let dirs = shard_set("edited", 2, |_| {});
        std::fs::write(dirs[1].join("runs.csv"), "run\n-5e9\n").unwrap();
        let e = read_shards(&dirs, "absrp.mc.shard", &out)
            .unwrap_err()
            .message;
        assert!(e.contains("runs.csv") && e.contains("changed"), "{e}");
        // a shard.json edited in range (another seed) no longer matches its manifest
        let dirs = shard_set("reseeded", 2, |i| i.seed = 2);
        let e = read_shards(&dirs, "absrp.mc.shard", &out)
            .unwrap_err()
            .message;
        assert!(e.contains("its manifest"), "{e}");
        // a shard directory without a manifest (killed before it was published) is refused
        let dirs = shard_set("unpublished", 2, |_| {});
        std::fs::remove_file(dirs[0].join(crate::outset::MANIFEST_FILE)).unwrap();
        let e = read_shards(&dirs, "absrp.mc.shard", &out)
            .unwrap_err()
            .message;
        assert!(e.contains("no manifest.json"), "{e}");
    }

    #[test]
    fn the_flag_parses_and_bad_ones_name_it() {
        let s = Shard::from_flag_or_env(Some("3/8")).unwrap().unwrap();
        assert_eq!((s.index, s.count), (3, 8));
        for bad in ["0/8", "9/8", "3", "a/b", "3/0", "-1/4"] {
            let e = Shard::from_flag_or_env(Some(bad)).unwrap_err().message;
            assert!(e.contains("--shard"), "{bad}: {e}");
        }
    }
}
