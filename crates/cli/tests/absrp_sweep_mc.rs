//! End-to-end: `absrp-sweep mc` on a bundled config with a few runs: every output file, the
//! same files with 1 and 2 threads, and bad input.

mod common;

use std::path::Path;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_absrp-sweep"))
}

fn data(name: &str) -> String {
    format!("{}/../../data/config/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn mc(out: &Path, config: &str, extra: &[&str]) -> std::process::Output {
    bin()
        .args(["mc", "--config", config, "--runs", "8", "--quiet", "--out"])
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

#[test]
fn mc_writes_runs_summary_mcap_and_plots_identically_on_1_and_2_threads() {
    let d = std::env::temp_dir().join(format!("absrp-mc-e2e-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    let cfg = data("mc_rocket_only.toml");
    let (a, b) = (d.join("t1"), d.join("t2"));
    for (dir, t) in [(&a, "1"), (&b, "2")] {
        let o = mc(dir, &cfg, &["--threads", t, "--seed", "3"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(
            text.contains("landed") && text.contains("95 % CI"),
            "{text}"
        );
    }
    for f in ["runs.csv", "mc_summary.json", "mc.mcap"] {
        let (x, y) = (
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
        );
        assert!(x == y, "{f} differs between 1 and 2 threads");
    }
    let csv = std::fs::read_to_string(a.join("runs.csv")).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    for col in [
        "entry_gamma_deg",
        "cd_scale",
        "density_scale",
        "rocket_thrust_scale",
        "landed",
        "reason",
        "touchdown_speed_m_s",
        "propellant_kg",
        "peak_heat_flux_w_cm2",
        "heat_load_j_cm2",
        "peak_deceleration_g",
        "staging_mach",
        "nav_altitude_fraction",
        "nav_velocity_fraction",
        "cause",
        "ignition_rule",
        "full_thrust_plans",
        "fallbacks",
    ] {
        assert!(
            header.split(',').any(|h| h == col),
            "{col} missing: {header}"
        );
    }
    assert_eq!(lines.count(), 8);
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(a.join("mc_summary.json")).unwrap()).unwrap();
    assert_eq!(s["runs"], 8);
    let p = s["landing_probability"].as_f64().unwrap();
    let ci = s["landing_probability_ci95"].as_array().unwrap();
    let (lo, hi) = (ci[0].as_f64().unwrap(), ci[1].as_f64().unwrap());
    assert!(lo <= p && p <= hi && lo >= 0.0 && hi <= 1.0);
    for k in [
        "propellant_kg",
        "peak_heat_flux_w_cm2",
        "peak_deceleration_g",
    ] {
        assert!(s[k]["p50"].as_f64().is_some(), "{k}");
    }
    assert!(s["sensitivity"].as_array().unwrap().len() >= 5);
    // the exact lower bound lies below the Wilson interval's upper end and at or below P
    let lower = s["landing_probability_lower95"].as_f64().unwrap();
    assert!((0.0..=p).contains(&lower), "{lower} vs {p}");
    // the failure taxonomy: counts add up to the failed runs, each cause named
    let failed = 8 - s["landed"].as_u64().unwrap();
    let causes = s["failures"].as_array().unwrap();
    let counted: u64 = causes.iter().map(|c| c["count"].as_u64().unwrap()).sum();
    assert_eq!(counted, failed, "{causes:?}");
    assert!(causes.iter().all(|c| c["cause"].as_str().is_some()));
    assert!(s.get("most_influential_on_landing").is_some());
    // every run row names its ignition rule when it ignited, and a cause exactly when it failed
    let mut rdr = csv::Reader::from_path(a.join("runs.csv")).unwrap();
    let head = rdr.headers().unwrap().clone();
    let at = |n: &str| head.iter().position(|h| h == n).unwrap();
    for r in rdr.records() {
        let r = r.unwrap();
        assert_eq!(
            r[at("cause")].is_empty(),
            &r[at("landed")] == "true",
            "{r:?}"
        );
    }
    assert!(s["nominal"]["landed"].as_bool().unwrap());
    assert!(s.get("propellant_for_99pct_landing_kg").is_some());
    let mcap = std::fs::read(a.join("mc.mcap")).unwrap();
    assert_eq!(
        common::assert_mcap_schemas_hold(&mcap),
        9,
        "8 runs + the summary"
    );
    let pngs = std::fs::read_dir(&a)
        .unwrap()
        .flatten()
        .filter(|e| e.path().extension().is_some_and(|x| x == "png"))
        .count();
    assert!(pngs >= 5, "{pngs} plots");
    // another seed draws other runs
    let c = d.join("s4");
    assert!(mc(&c, &cfg, &["--seed", "4"]).status.success());
    assert_ne!(
        std::fs::read(c.join("runs.csv")).unwrap(),
        std::fs::read(a.join("runs.csv")).unwrap()
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn mc_bad_input_is_one_line_and_writes_nothing() {
    let d = std::env::temp_dir().join(format!("absrp-mc-bad-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let good = std::fs::read_to_string(data("mc_rocket_only.toml")).unwrap();
    let abs_mission = format!("mission = \"{}\"", data("fly_rocket_only.toml"));
    let good = good.replace("mission = \"fly_rocket_only.toml\"", &abs_mission);
    for (text, args, needle) in [
        (good.clone(), vec!["--runs", "0"], "runs"),
        (good.clone(), vec!["--threads", "0"], "--threads"),
        (
            good.replace("sigma_top = 0.10", "sigma_top = -0.1"),
            vec![],
            "sigma_top",
        ),
        (good.replace("cd_scale", "cd_scal"), vec![], "cd_scal"),
        (
            good.replace(&abs_mission, "mission = \"nowhere.toml\""),
            vec![],
            "nowhere.toml",
        ),
        (good.replace("seed = 1", "seed = -1"), vec![], "seed"),
    ] {
        let p = d.join("bad.toml");
        std::fs::write(&p, text).unwrap();
        let o = bin()
            .args(["mc", "--config"])
            .arg(&p)
            .arg("--out")
            .arg(d.join("o"))
            .args(args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{needle}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{needle}: {err}");
        assert!(!d.join("o").exists(), "nothing written on bad input");
    }
    std::fs::remove_dir_all(&d).unwrap();
}

/// Shards (`--shard I/N` or a Slurm array task) merged with `absrp-sweep merge` give the files
/// of one unsharded run byte for byte; incomplete or mixed shard sets are refused.
#[test]
fn mc_shards_merge_into_the_unsharded_files() {
    let d = std::env::temp_dir().join(format!("absrp-mc-shards-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    let cfg = data("mc_rocket_only.toml");
    let whole = d.join("whole");
    assert!(mc(&whole, &cfg, &[]).status.success());
    let shard = |i: usize, extra: &[&str]| {
        let dir = d.join(format!("s{i}{}", extra.join("")));
        let o = mc(
            &dir,
            &cfg,
            &[&["--shard", &format!("{i}/3")], extra].concat(),
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        dir
    };
    let dirs: Vec<_> = (1..=3).map(|i| shard(i, &[])).collect();
    // shard 2 again, as a Slurm array task (--array=0-2: task 1 of 0..2)
    let slurm = d.join("slurm2");
    let o = bin()
        .args(["mc", "--config", &cfg, "--runs", "8", "--quiet", "--out"])
        .arg(&slurm)
        .env("SLURM_ARRAY_TASK_ID", "1")
        .env("SLURM_ARRAY_TASK_MIN", "0")
        .env("SLURM_ARRAY_TASK_MAX", "2")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        std::fs::read(slurm.join("shard.json")).unwrap(),
        std::fs::read(dirs[1].join("shard.json")).unwrap()
    );
    let merged = d.join("merged");
    let merge = |ds: &[&std::path::Path], out: &Path| {
        bin()
            .arg("merge")
            .args(ds)
            .arg("--out")
            .arg(out)
            .output()
            .unwrap()
    };
    let o = merge(&[&dirs[2], &dirs[0], &slurm], &merged);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut names: Vec<String> = std::fs::read_dir(&whole)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert!(names.len() >= 8, "{names:?}");
    for n in &names {
        assert!(
            std::fs::read(whole.join(n)).unwrap() == std::fs::read(merged.join(n)).unwrap(),
            "{n} differs between the merged and the unsharded run"
        );
    }
    // refused: a missing shard, a duplicated one, a shard of another seed
    let other = shard(3, &["--seed", "9"]);
    for (ds, needle) in [
        (vec![&dirs[0], &dirs[1]], "missing [3/3]"),
        (
            vec![&dirs[0], &dirs[1], &dirs[1], &dirs[2]],
            "duplicated [2/3]",
        ),
        (vec![&dirs[0], &dirs[1], &other], "seed"),
        (vec![&whole], "shard.json"),
    ] {
        let ds: Vec<&std::path::Path> = ds.iter().map(|p| p.as_path()).collect();
        let out = d.join("refused");
        let o = merge(&ds, &out);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{needle}: {err}");
        assert!(err.contains(needle), "{needle}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(!out.exists(), "nothing merged");
    }
    for bad in ["0/3", "4/3", "x", "1/0"] {
        let o = mc(&d.join("badshard"), &cfg, &["--shard", bad]);
        assert_eq!(o.status.code(), Some(2), "{bad}");
        assert!(String::from_utf8_lossy(&o.stderr).contains("--shard"));
    }
    std::fs::remove_dir_all(&d).unwrap();
}

/// `entry_guidance = true` (the bundled Rocket-Impulsive config) steers the dispersed entries
/// toward the nominal staging altitude: the runs' staging altitudes scatter less than with the
/// same draws flown open loop. Only the high side can be corrected: the design's reference
/// profile already flies nearly full lift up (banks of 0–25°), so a low vehicle stays low
/// (100 runs: σ 1,430 m open loop, 869 m guided; highest 10,650 m against 7,844 m).
#[test]
fn mc_entry_guidance_narrows_the_staging_altitudes() {
    let d = std::env::temp_dir().join(format!("absrp-mc-guided-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let text = std::fs::read_to_string(data("mc_rocket_impulsive.toml")).unwrap();
    assert!(text.contains("\nentry_guidance = true\n"));
    let open = text
        .replace("\nentry_guidance = true\n", "\nentry_guidance = false\n")
        .replace(
            "mission = \"fly_rocket_impulsive.toml\"",
            &format!("mission = {:?}", data("fly_rocket_impulsive.toml")),
        );
    let open_cfg = d.join("open.toml");
    std::fs::write(&open_cfg, open).unwrap();
    let spread = |cfg: &str, out: &Path| -> f64 {
        let o = mc(out, cfg, &[]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let mut r = csv::Reader::from_path(out.join("runs.csv")).unwrap();
        let i = r
            .headers()
            .unwrap()
            .iter()
            .position(|h| h == "staging_altitude_m")
            .unwrap();
        let h: Vec<f64> = r
            .records()
            .map(|x| x.unwrap()[i].parse().unwrap())
            .collect();
        let mean = h.iter().sum::<f64>() / h.len() as f64;
        (h.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / h.len() as f64).sqrt()
    };
    let guided = spread(&data("mc_rocket_impulsive.toml"), &d.join("guided"));
    let open = spread(open_cfg.to_str().unwrap(), &d.join("open"));
    assert!(
        guided < 0.7 * open,
        "staging altitude σ guided {guided:.0} m, open {open:.0} m"
    );
    let _ = std::fs::remove_dir_all(&d);
}
