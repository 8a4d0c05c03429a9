//! End-to-end: `absrp-map` (default job), `generate --config`, `inspect`, and bad input.

use std::path::Path;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_absrp-map"))
}

fn tmpdir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("absrp-map-e2e-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// No arguments: the built-in default set into ./out/maps with summary and plots.
#[test]
fn default_job_writes_maps_summary_and_plots() {
    let d = tmpdir("default");
    let out = bin().current_dir(&d).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("equilibrium failures: 0"), "{text}");
    let maps = d.join("out/maps");
    let n = std::fs::read_dir(&maps)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "map")
        })
        .count();
    assert_eq!(n, 27, "9 O/F x 3 models");
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(maps.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["failures"], 0);
    assert!(
        summary["maps"][0]["roundtrip_p_exp_max_rel"]
            .as_f64()
            .unwrap()
            < 0.05
    );
    let png = maps.join("plots/mg_co2_of4_cp_isp.png");
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    // inspect reads a written map
    let out = bin()
        .args(["inspect"])
        .arg(maps.join("mg_co2_of4_mean.map"))
        .output()
        .unwrap();
    assert!(out.status.success());
    let t = String::from_utf8_lossy(&out.stdout);
    assert!(
        t.contains("O/F 4") && t.contains("model mean") && t.contains("p_exp_inv_pa"),
        "{t}"
    );
    std::fs::remove_dir_all(&d).unwrap();
}

fn write(p: &Path, s: &str) {
    std::fs::write(p, s).unwrap();
}

#[test]
fn generate_small_config_and_refuse_overwrite() {
    let d = tmpdir("small");
    let cfg = d.join("maps.toml");
    write(
        &cfg,
        "[grid]\nn_p_comb = 8\nn_p_exp = 10\nn_mdot = 12\n[propellant]\nof = [4.0, 8.0]\noxidizer = \"mars\"\nmodels = [\"cp\"]\n[output]\ndir = \"maps\"\noverwrite = false\nplots = false\n",
    );
    let run = || {
        bin()
            .current_dir(&d)
            .args(["generate", "--quiet", "--config", "maps.toml"])
            .output()
            .unwrap()
    };
    let out = run();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        d.join("maps/mg_mars_of4_cp.map").exists() && d.join("maps/mg_mars_of8_cp.map").exists()
    );
    // the manifest, written last, lists both maps with their size and checksum
    let man: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("maps/manifest.json")).unwrap()).unwrap();
    assert_eq!(man["complete"], true);
    for m in man["maps"].as_array().unwrap() {
        let bytes = std::fs::read(d.join("maps").join(m["file"].as_str().unwrap())).unwrap();
        assert_eq!(m["bytes"].as_u64().unwrap() as usize, bytes.len());
        let crc = u32::from_le_bytes(bytes[bytes.len() - 4..].try_into().unwrap());
        assert_eq!(m["crc32"].as_str().unwrap(), format!("{crc:08x}"));
    }
    assert_eq!(man["maps"].as_array().unwrap().len(), 2);
    // second run: refuses to overwrite, exit 2, one line naming the file
    let out = run();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("mg_mars_of4_cp.map") && err.contains("overwrite"),
        "{err}"
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn bad_config_and_corrupt_map() {
    let d = tmpdir("bad");
    for (text, needle) in [
        ("[grid\n", "malformed TOML"),
        ("[propellant]\nof = [50.0, 200.0]\n", "propellant.of"),
        ("[grid]\np_comb_min_pa = -1.0\n", "grid.p_comb_min_pa"),
        ("[propellant]\noxidizer = \"air\"\n", "oxidizer"),
    ] {
        let cfg = d.join("bad.toml");
        write(&cfg, text);
        let out = bin()
            .current_dir(&d)
            .args(["generate", "--quiet", "--config", "bad.toml"])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{text}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{text:?}: {err}");
        assert!(!d.join("out").exists(), "nothing written on bad input");
    }
    let out = bin()
        .args(["generate", "--config", "/no/such.toml"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    // corrupt map: one-line error naming the checksum
    let good = tmpdir("bad-gen");
    write(&good.join("m.toml"), "[grid]\nn_p_comb = 4\nn_p_exp = 4\nn_mdot = 4\n[propellant]\nof = [4.0]\nmodels = [\"cp\"]\n[output]\ndir = \"m\"\nplots = false\n");
    assert!(bin()
        .current_dir(&good)
        .args(["generate", "--quiet", "--config", "m.toml"])
        .status()
        .unwrap()
        .success());
    let p = good.join("m/mg_co2_of4_cp.map");
    let mut bytes = std::fs::read(&p).unwrap();
    let k = bytes.len() - 20;
    bytes[k] ^= 1;
    std::fs::write(&p, &bytes).unwrap();
    let out = bin().arg("inspect").arg(&p).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("checksum") && err.trim().lines().count() == 1,
        "{err}"
    );
    std::fs::write(&p, b"not a map").unwrap();
    let out = bin().arg("inspect").arg(&p).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    std::fs::remove_dir_all(&d).unwrap();
    std::fs::remove_dir_all(&good).unwrap();
}

/// `overwrite = false`: of concurrent runs into one empty directory exactly one writes the
/// set; every other one is refused (exit 2) and nothing is half-written.
#[test]
fn concurrent_runs_without_overwrite_have_one_winner() {
    for trial in 0..4 {
        let d = tmpdir(&format!("race{trial}"));
        write(
            &d.join("maps.toml"),
            "[grid]\nn_p_comb = 6\nn_p_exp = 6\nn_mdot = 6\n[propellant]\nof = [4.0, 8.0]\nmodels = [\"cp\"]\n[output]\ndir = \"maps\"\noverwrite = false\nplots = false\n",
        );
        let runs: Vec<_> = (0..3)
            .map(|_| {
                bin()
                    .current_dir(&d)
                    .args(["generate", "--quiet", "--config", "maps.toml"])
                    .stdout(std::process::Stdio::null())
                    .stderr(std::process::Stdio::piped())
                    .spawn()
                    .unwrap()
            })
            .collect();
        let codes: Vec<i32> = runs
            .into_iter()
            .map(|c| c.wait_with_output().unwrap().status.code().unwrap())
            .collect();
        assert_eq!(codes.iter().filter(|&&c| c == 0).count(), 1, "{codes:?}");
        assert!(codes.iter().all(|&c| c == 0 || c == 2), "{codes:?}");
        // every map whole, and all from the one run that wrote the manifest
        let man: serde_json::Value =
            serde_json::from_slice(&std::fs::read(d.join("maps/manifest.json")).unwrap()).unwrap();
        for m in man["maps"].as_array().unwrap() {
            let map = std::fs::read(d.join("maps").join(m["file"].as_str().unwrap())).unwrap();
            let crc = u32::from_le_bytes(map[map.len() - 4..].try_into().unwrap());
            assert_eq!(m["crc32"].as_str().unwrap(), format!("{crc:08x}"));
        }
        std::fs::remove_dir_all(&d).unwrap();
    }
}

/// `generate --shard I/N` (or a Slurm array task) then `merge` writes the set one unsharded
/// run writes: every map and plot byte for byte; summary.json and summary.txt differ only in
/// the wall-clock fields `seconds_generate` and `seconds_total`, the manifest only in those
/// two files' digests.
#[test]
fn sharded_generation_merges_into_the_unsharded_set() {
    let d = tmpdir("shards");
    let cfg = d.join("maps.toml");
    write(
        &cfg,
        "[grid]\nn_p_comb = 8\nn_p_exp = 8\nn_mdot = 8\n[propellant]\nof = [4.0, 8.0, 12.0]\n\
         models = [\"mean\", \"cp\"]\n[output]\ndir = \"x\"\nplots = true\n",
    );
    for sub in ["a", "b"] {
        std::fs::create_dir_all(d.join(sub)).unwrap();
    }
    let ok = |c: &mut Command| {
        let o = c.output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    // the same relative --out from two directories: the summaries name it alike
    ok(bin()
        .current_dir(d.join("a"))
        .args(["generate", "--quiet", "--config"])
        .arg(&cfg)
        .args(["--out", "set"]));
    ok(bin()
        .args(["generate", "--quiet", "--shard", "1/2", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(d.join("s1")));
    // shard 2 as Slurm array task 2 of --array=1-2
    ok(bin()
        .args(["generate", "--quiet", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(d.join("s2"))
        .env("SLURM_ARRAY_TASK_ID", "2")
        .env("SLURM_ARRAY_TASK_COUNT", "2")
        .env("SLURM_ARRAY_TASK_MIN", "1"));
    ok(bin()
        .current_dir(d.join("b"))
        .arg("merge")
        .arg(d.join("s2"))
        .arg(d.join("s1"))
        .args(["--out", "set"]));
    let files = |root: &Path| {
        let mut v = Vec::new();
        let mut stack = vec![root.to_path_buf()];
        while let Some(p) = stack.pop() {
            for e in std::fs::read_dir(&p).unwrap().flatten() {
                if e.path().is_dir() {
                    stack.push(e.path());
                } else {
                    v.push(e.path().strip_prefix(root).unwrap().to_path_buf());
                }
            }
        }
        v.sort();
        v
    };
    let (a, b) = (d.join("a/set"), d.join("b/set"));
    assert_eq!(files(&a), files(&b));
    assert!(files(&a).len() >= 6 + 18 + 3, "{:?}", files(&a));
    for f in files(&a) {
        let (x, y) = (
            std::fs::read(a.join(&f)).unwrap(),
            std::fs::read(b.join(&f)).unwrap(),
        );
        match f.to_str().unwrap() {
            "summary.json" => {
                let strip = |v: &[u8]| {
                    let mut j: serde_json::Value = serde_json::from_slice(v).unwrap();
                    let o = j.as_object_mut().unwrap();
                    assert!(o.remove("seconds_generate").is_some());
                    assert!(o.remove("seconds_total").is_some());
                    j
                };
                assert_eq!(strip(&x), strip(&y));
            }
            "summary.txt" => {
                // only the first line carries the wall clock
                let rest = |v: &[u8]| {
                    String::from_utf8_lossy(v)
                        .lines()
                        .skip(1)
                        .collect::<Vec<_>>()
                        .join("\n")
                };
                assert_eq!(rest(&x), rest(&y));
            }
            "manifest.json" => {
                // the summaries' digests carry their wall clocks; every other entry is equal
                let strip = |v: &[u8]| {
                    let mut j: serde_json::Value = serde_json::from_slice(v).unwrap();
                    j["files"]
                        .as_array_mut()
                        .unwrap()
                        .retain(|f| !f["path"].as_str().unwrap().starts_with("summary."));
                    j
                };
                assert_eq!(strip(&x), strip(&y));
            }
            other => assert!(x == y, "{other} differs"),
        }
    }
    // a shard missing, or shards of other configs, are refused
    let other = d.join("maps2.toml");
    write(
        &other,
        &std::fs::read_to_string(&cfg)
            .unwrap()
            .replace("n_mdot = 8", "n_mdot = 9"),
    );
    ok(bin()
        .args(["generate", "--quiet", "--shard", "2/2", "--config"])
        .arg(&other)
        .arg("--out")
        .arg(d.join("o2")));
    for (dirs, needle) in [
        (vec![d.join("s1")], "missing [2/2]"),
        (vec![d.join("s1"), d.join("o2")], "config hash"),
    ] {
        let o = bin()
            .arg("merge")
            .args(&dirs)
            .arg("--out")
            .arg(d.join("refused"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(needle), "{needle}: {err}");
        assert!(!d.join("refused").exists());
    }
    std::fs::remove_dir_all(&d).unwrap();
}
