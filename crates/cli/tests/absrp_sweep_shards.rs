//! End-to-end: `absrp-sweep run --shard I/N` (or a Slurm array task) and `absrp-sweep merge`
//! give the files of one unsharded sweep byte for byte, for N in {1, 2, 3, 7}; a shard that
//! is lost and run again merges the same; mixed, incomplete or corrupt shard sets are refused
//! with one line and nothing merged.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_absrp-sweep"))
}

/// A 14-design Latin hypercube of the two rocket architectures (blunt), some of which do not
/// close (shared with scripts/slurm/local_cluster_test.sh).
const LHS: &str = include_str!("data/sweep_small_lhs.toml");

fn sweep(cfg: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    bin()
        .args(["run", "--quiet", "--threads", "1", "--config"])
        .arg(cfg)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

fn merge(dirs: &[&Path], out: &Path) -> std::process::Output {
    bin()
        .arg("merge")
        .args(dirs)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

#[test]
fn sweep_shards_merge_into_the_unsharded_files() {
    let d = std::env::temp_dir().join(format!("absrp-sweep-shards-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let cfg = d.join("lhs.toml");
    std::fs::write(&cfg, LHS).unwrap();
    let whole = d.join("whole");
    common::assert_success(&sweep(&cfg, &whole, &[]));
    // the files the test compares: every file of the run (it has no wall-clock field)
    let n = common::file_names(&whole);
    for f in [
        "summary.csv",
        "convergence.csv",
        "sweep.mcap",
        "mass_breakdown_rocket_only_blunt.png",
        "best_rocket_only_blunt.csv",
        "best_rocket_impulsive_blunt_altitude_mach.png",
    ] {
        assert!(n.iter().any(|x| x == f), "{f} in {n:?}");
    }
    let summary = std::fs::read_to_string(whole.join("summary.csv")).unwrap();
    assert_eq!(summary.lines().count(), 15, "14 designs");
    assert!(summary.contains(",false,"), "some designs do not close");
    let shard_dirs = |count: usize| -> Vec<PathBuf> {
        (1..=count)
            .map(|i| {
                let dir = d.join(format!("n{count}/s{i}"));
                common::assert_success(&sweep(&cfg, &dir, &["--shard", &format!("{i}/{count}")]));
                dir
            })
            .collect()
    };
    for count in [1, 2, 3, 7] {
        let dirs = shard_dirs(count);
        let mut order: Vec<&Path> = dirs.iter().map(|p| p.as_path()).collect();
        order.reverse(); // the order of the directories does not matter
        let out = d.join(format!("merged{count}"));
        common::assert_success(&merge(&order, &out));
        common::assert_same_files(&whole, &out, &format!("{count} shards"));
    }
    // the maps step of a cluster pipeline: two tasks write one directory, the sweep reads it
    let maps = d.join("maps");
    for i in 1..=2 {
        let o = bin()
            .args(["maps", "--quiet", "--config"])
            .arg(&cfg)
            .arg("--out")
            .arg(&maps)
            .args(["--shard", &format!("{i}/2")])
            .output()
            .unwrap();
        common::assert_success(&o);
        assert!(String::from_utf8_lossy(&o.stdout).contains(" generated"));
    }
    // 10 rocket-impulsive designs, each with its own O/F; rocket-only needs no map
    assert_eq!(std::fs::read_dir(&maps).unwrap().count(), 10);
    let o = bin()
        .args(["maps", "--quiet", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&maps)
        .output()
        .unwrap();
    common::assert_success(&o);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("(0 generated, 10 already there)"), "{text}");
    let from_maps = d.join("from-maps");
    common::assert_success(&sweep(
        &cfg,
        &from_maps,
        &["--maps", maps.to_str().unwrap()],
    ));
    common::assert_same_files(&whole, &from_maps, "--maps");
    // shard 2 of 3 lost and run again, this time as Slurm array task 1 of --array=0-2
    let dirs: Vec<PathBuf> = (1..=3).map(|i| d.join(format!("n3/s{i}"))).collect();
    let before = std::fs::read(dirs[1].join("designs.cbor")).unwrap();
    std::fs::remove_dir_all(&dirs[1]).unwrap();
    let o = bin()
        .args(["run", "--quiet", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&dirs[1])
        .env("SLURM_ARRAY_TASK_ID", "1")
        .env("SLURM_ARRAY_TASK_MIN", "0")
        .env("SLURM_ARRAY_TASK_MAX", "2")
        .output()
        .unwrap();
    common::assert_success(&o);
    assert_eq!(before, std::fs::read(dirs[1].join("designs.cbor")).unwrap());
    let again = d.join("again");
    let ds: Vec<&Path> = dirs.iter().map(|p| p.as_path()).collect();
    common::assert_success(&merge(&ds, &again));
    common::assert_same_files(&whole, &again, "re-run shard");

    // refused: another config, another GA seed, a missing or duplicated shard, an mc shard,
    // corrupt results, an unsharded output directory
    let other_cfg = d.join("other.toml");
    std::fs::write(&other_cfg, LHS.replace("seed = 5", "seed = 6")).unwrap();
    let other = d.join("other3");
    common::assert_success(&sweep(&other_cfg, &other, &["--shard", "3/3"]));
    let seed_cfg = d.join("seed.toml");
    std::fs::write(&seed_cfg, LHS.replace("seed = 3", "seed = 4")).unwrap();
    let reseeded = d.join("seed3");
    common::assert_success(&sweep(&seed_cfg, &reseeded, &["--shard", "3/3"]));
    let mc_kind = d.join("mckind");
    std::fs::create_dir_all(&mc_kind).unwrap();
    let info = std::fs::read_to_string(dirs[2].join("shard.json")).unwrap();
    std::fs::write(
        mc_kind.join("shard.json"),
        info.replace("absrp.sweep.shard", "absrp.mc.shard"),
    )
    .unwrap();
    let corrupt = d.join("corrupt");
    std::fs::create_dir_all(&corrupt).unwrap();
    std::fs::copy(dirs[2].join("shard.json"), corrupt.join("shard.json")).unwrap();
    std::fs::copy(dirs[2].join("manifest.json"), corrupt.join("manifest.json")).unwrap();
    let mut bytes = std::fs::read(dirs[2].join("designs.cbor")).unwrap();
    bytes.truncate(bytes.len() / 2);
    std::fs::write(corrupt.join("designs.cbor"), bytes).unwrap();
    for (ds, needle) in [
        (vec![&dirs[0], &dirs[1], &other], "config hash"),
        (vec![&dirs[0], &dirs[1], &reseeded], "config hash"),
        (vec![&dirs[0], &dirs[2]], "missing [2/3]"),
        (
            vec![&dirs[0], &dirs[1], &dirs[1], &dirs[2]],
            "duplicated [2/3]",
        ),
        (vec![&dirs[0], &dirs[1], &mc_kind], "not absrp.sweep.shard"),
        // its manifest says what designs.cbor held when its run wrote it
        (vec![&dirs[0], &dirs[1], &corrupt], "changed after its run"),
        (vec![&whole], "shard.json"),
    ] {
        let ds: Vec<&Path> = ds.iter().map(|p| p.as_path()).collect();
        let out = d.join("refused");
        let o = merge(&ds, &out);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{needle}: {err}");
        assert!(err.contains(needle), "{needle}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(!out.exists(), "{needle}: nothing merged");
    }
    for bad in ["0/3", "4/3", "x", "1/0"] {
        let o = sweep(&cfg, &d.join("badshard"), &["--shard", bad]);
        assert_eq!(o.status.code(), Some(2), "{bad}");
        assert!(String::from_utf8_lossy(&o.stderr).contains("--shard"));
        assert!(!d.join("badshard").exists());
    }
    std::fs::remove_dir_all(&d).unwrap();
}
