//! End-to-end: `absrp-sweep run` on a small config — outputs, determinism with 1 and 2
//! threads, the MCAP log's channels — and bad input.

mod common;

use std::path::Path;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_absrp-sweep"))
}

/// A small Table 10 sweep: Rocket-Impulsive and Rocket-Only blunt on a 48-state staging grid
/// with a 12 × 4 GA.
const SMALL: &str = r#"
name = "small"
architectures = ["rocket_impulsive", "rocket_only"]
aeroshells = ["blunt"]
[study]
kind = "table10"
[ga]
population = 12
generations = 4
seed = 3
[staging]
altitude_km = { min = 2.0, max = 14.0, n = 4 }
speed_m_s = { min = 400.0, max = 1400.0, n = 4 }
gamma_deg = { min = -30.0, max = 10.0, n = 3 }
"#;

/// The rows of `dir/out/summary.csv`, column name to value.
fn rows(dir: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let csv = std::fs::read_to_string(dir.join("out/summary.csv")).unwrap();
    let mut rd = csv::Reader::from_reader(csv.as_bytes());
    let h = rd.headers().unwrap().clone();
    rd.records()
        .map(|r| {
            let r = r.unwrap();
            h.iter()
                .zip(r.iter())
                .map(|(a, b)| (a.to_string(), b.to_string()))
                .collect()
        })
        .collect()
}

fn run(dir: &Path, cfg: &str, extra: &[&str]) -> std::process::Output {
    std::fs::create_dir_all(dir).unwrap();
    let p = dir.join("sweep.toml");
    std::fs::write(&p, cfg).unwrap();
    bin()
        .args(["run", "--quiet", "--config"])
        .arg(&p)
        .arg("--out")
        .arg(dir.join("out"))
        .args(extra)
        .output()
        .unwrap()
}

#[test]
fn sweep_writes_outputs_and_is_thread_count_independent() {
    let base = std::env::temp_dir().join(format!("absrp-sweep-e2e-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let (d1, d2) = (base.join("t1"), base.join("t2"));
    let o1 = run(&d1, SMALL, &["--threads", "1"]);
    assert!(
        o1.status.success(),
        "{}",
        String::from_utf8_lossy(&o1.stderr)
    );
    let o2 = run(&d2, SMALL, &["--threads", "2"]);
    assert!(
        o2.status.success(),
        "{}",
        String::from_utf8_lossy(&o2.stderr)
    );
    let text = String::from_utf8_lossy(&o1.stdout);
    assert!(text.contains("rocket_only_blunt"), "{text}");
    let csv1 = std::fs::read_to_string(d1.join("out/summary.csv")).unwrap();
    let csv2 = std::fs::read_to_string(d2.join("out/summary.csv")).unwrap();
    assert_eq!(csv1, csv2, "same seed, same summary with 1 and 2 threads");
    // one row per design with the mass breakdown and staging columns
    let mut rows = csv::Reader::from_reader(csv1.as_bytes());
    let h = rows.headers().unwrap().clone();
    for col in [
        "payload_fraction",
        "propellant_t",
        "engine_t",
        "staging_mach",
        "landing_start_mach",
        "verified",
        "verified_propellant_t",
        "dry_margin_t",
        "verification_attempts",
    ] {
        assert!(h.iter().any(|c| c == col), "missing column {col}");
    }
    let recs: Vec<csv::StringRecord> = rows.records().map(|r| r.unwrap()).collect();
    assert_eq!(recs.len(), 2);
    let col = |name: &str| h.iter().position(|c| c == name).unwrap();
    let closed: Vec<&csv::StringRecord> = recs
        .iter()
        .filter(|r| &r[col("feasible")] == "true")
        .collect();
    assert!(!closed.is_empty(), "{csv1}");
    for r in &closed {
        let pf: f64 = r[col("payload_fraction")].parse().unwrap();
        let entry: f64 = r[col("entry_mass_t")].parse().unwrap();
        let payload: f64 = r[col("payload_t")].parse().unwrap();
        assert!(
            (pf - payload / entry).abs() < 1e-9,
            "payload fraction = payload / entry"
        );
    }
    let out = d1.join("out");
    for f in [
        "convergence.csv",
        "sweep.mcap",
        "mass_breakdown_rocket_only_blunt.png",
    ] {
        assert!(out.join(f).metadata().unwrap().len() > 0, "{f}");
    }
    let png = std::fs::read(out.join("mass_breakdown_rocket_only_blunt.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    // MCAP: config metadata, one design message per design, the best trajectories
    let bytes = std::fs::read(out.join("sweep.mcap")).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let topics: Vec<String> = summary.channels.values().map(|c| c.topic.clone()).collect();
    for t in [
        "/sweep/design",
        "/sweep/convergence",
        "/best/rocket_only_blunt/state",
        "/best/rocket_only_blunt/events",
    ] {
        assert!(topics.iter().any(|x| x == t), "{t} in {topics:?}");
    }
    let n_design = mcap::MessageStream::new(&bytes)
        .unwrap()
        .filter(|m| m.as_ref().unwrap().channel.topic == "/sweep/design")
        .count();
    assert_eq!(n_design, 2);
    // every message is described by its channel's schema (Foxglove plots from the schemas)
    assert!(common::assert_mcap_schemas_hold(&bytes) > 2);
    let _ = std::fs::remove_dir_all(&base);
}

/// The compressor-power constraint (thesis §4.8): reported for every design, and with
/// `rule = "required_le_available"` the designs whose ABSRP engine needs more power than its
/// excess oxidizer gives fail, naming the power and the state; rocket-only designs pass.
#[test]
fn the_compressor_constraint_fails_the_designs_that_need_more_power_than_they_have() {
    let base = std::env::temp_dir().join(format!("absrp-sweep-compressor-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    // the thesis's engine (subsystems reported, not charged): enforced, the Rocket-Impulsive
    // design stages where it never runs its air-breathing engine and has no ratio to test
    let cfg = format!(
        "{SMALL}\n[vehicle.compressor]\nrule = \"required_le_available\"\n[subsystems]\nmode = \"report\"\n"
    );
    let o = run(&base, &cfg, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(base.join("out/summary.csv")).unwrap();
    let mut rows = csv::Reader::from_reader(csv.as_bytes());
    let h = rows.headers().unwrap().clone();
    let col = |name: &str| h.iter().position(|c| c == name).unwrap();
    let recs: Vec<csv::StringRecord> = rows.records().map(|r| r.unwrap()).collect();
    for r in &recs {
        let ratio: f64 = r[col("compressor_required_over_available")]
            .parse()
            .unwrap();
        match &r[col("architecture")] {
            // the Table 10 Rocket-Impulsive engine is oxidizer-limited: it burns all it
            // ingests and leaves nothing to drive a compressor
            "rocket_impulsive" => {
                assert!(ratio > 1.0, "{ratio}");
                assert_eq!(&r[col("feasible")], "false");
                assert!(r[col("reason")].starts_with("compressor power: isentropic power required"));
            }
            _ => {
                assert!(ratio.is_nan(), "no ABSRP engine: {ratio}");
                assert_eq!(&r[col("feasible")], "true", "{}", &r[col("reason")]);
            }
        }
    }
    let bad =
        format!("{SMALL}\n[vehicle.compressor]\nrule = \"required_le_available\"\nmargin = -0.1\n");
    let o = run(&base.join("bad"), &bad, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("vehicle.compressor.margin"), "{err}");
    let _ = std::fs::remove_dir_all(&base);
}

/// `[surrogate]`: the ABSRP engine flown on a response surface of a small exploration study
/// instead of the maps; summary.csv says which, the payload fraction moves only a little, and
/// a basis that is not a surrogate is refused.
#[test]
fn a_surrogate_engine_sizes_the_design_and_is_reported() {
    let base = std::env::temp_dir().join(format!("absrp-sweep-surrogate-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let study = r#"
[surrogate]
basis = "log_by_regime"
[surrogate.study]
name = "small_envelope"
inlet_area_m2 = 22.0
[surrogate.study.levels]
of = [11.0, 12.0]
expansion_ratio = [1.0, 5.0, 20.0]
exit_area_m2 = [1.5, 3.0, 6.0]
pressure_ratio = [30.0, 50.0]
altitude_km = [0.0, 1.5, 3.0, 5.0, 7.0, 10.0, 14.0]
speed_m_s = [150.0, 250.0, 400.0, 600.0, 800.0, 1100.0, 1500.0]
"#;
    let one = SMALL.replace(
        "\"rocket_impulsive\", \"rocket_only\"",
        "\"rocket_impulsive\"",
    );
    let payload = |dir: &Path| -> (f64, String) {
        let csv = std::fs::read_to_string(dir.join("out/summary.csv")).unwrap();
        let mut rows = csv::Reader::from_reader(csv.as_bytes());
        let h = rows.headers().unwrap().clone();
        let col = |name: &str| h.iter().position(|c| c == name).unwrap();
        let r = rows.records().next().unwrap().unwrap();
        assert_eq!(&r[col("feasible")], "true", "{}", &r[col("reason")]);
        (
            r[col("payload_fraction")].parse().unwrap(),
            r[col("engine_model")].to_string(),
        )
    };
    let o = run(&base.join("maps"), &one, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = run(&base.join("surrogate"), &format!("{one}{study}"), &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (pf_map, model_map) = payload(&base.join("maps"));
    let (pf_s, model_s) = payload(&base.join("surrogate"));
    assert_eq!(model_map, "maps");
    assert_eq!(model_s, "surrogate log_by_regime of small_envelope");
    assert!(
        pf_s != pf_map && (pf_s - pf_map).abs() < 0.01,
        "payload fraction {pf_s} on the surrogate vs {pf_map} on the maps"
    );
    // the maps step writes the study's maps too (O/F 11 besides the design's 12)
    let o = bin()
        .args(["maps", "--quiet", "--config"])
        .arg(base.join("surrogate/sweep.toml"))
        .arg("--out")
        .arg(base.join("mapdir"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(common::file_names(&base.join("mapdir")).len(), 2);
    let bad = format!("{one}{}", study.replace("log_by_regime", "thesis_linear"));
    let o = run(&base.join("bad"), &bad, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("surrogate.basis"), "{err}");
    assert!(!base.join("bad/out").exists());
    let _ = std::fs::remove_dir_all(&base);
}

/// `[margins]`: with every dispersion at zero each run is the nominal flight, so the propellant
/// sized for 99 % landing is the nominal propellant to the bit and the payload fraction is
/// unchanged; with dispersions the margined propellant is a quantile of what the runs burned,
/// the same on 1 and 2 threads.
#[test]
fn margins_size_the_propellant_for_a_landing_probability() {
    let base = std::env::temp_dir().join(format!("absrp-sweep-margins-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let small = SMALL.replace("\"rocket_only\"]", "]").replace(", ]", "]");
    let o = run(&base.join("nominal"), &small, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let nominal = rows(&base.join("nominal"));
    assert_eq!(nominal.len(), 1);
    assert_eq!(nominal[0]["feasible"], "true", "{}", nominal[0]["reason"]);
    let zero = format!(
        "{small}\n[margins]\nlanding_probability = 0.99\nruns = 10\n[margins.dispersions]\n\
         entry_gamma_deg = {{ dist = \"normal\", sigma = 0.0 }}\n"
    );
    let o = run(&base.join("zero"), &zero, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let z = &rows(&base.join("zero"))[0];
    assert_eq!(z["margin_runs"], "10");
    assert_eq!(z["margin_landing_probability"], "1.0");
    for (a, b) in [
        // the undispersed run is the verification flight itself
        ("margin_undispersed_propellant_t", "verified_propellant_t"),
        ("propellant_t", "nominal_propellant_t"),
        ("payload_fraction", "nominal_payload_fraction"),
    ] {
        assert_eq!(z[a], z[b], "{a} = {b}");
    }
    assert_eq!(
        z["nominal_payload_fraction"],
        nominal[0]["payload_fraction"]
    );
    // dispersed: more propellant than the nominal flight, identical with 1 and 2 threads
    let dispersed = format!(
        "{small}\n[margins]\nlanding_probability = 0.9\nruns = 10\nseed = 4\n[margins.dispersions]\n\
         entry_gamma_deg = {{ dist = \"normal\", sigma = 0.067 }}\n\
         [margins.dispersions.atmosphere]\ndensity_scale = {{ dist = \"normal\", sigma = 0.05 }}\n"
    );
    let o1 = run(&base.join("d1"), &dispersed, &["--threads", "1"]);
    assert!(
        o1.status.success(),
        "{}",
        String::from_utf8_lossy(&o1.stderr)
    );
    let o2 = run(&base.join("d2"), &dispersed, &["--threads", "2"]);
    assert!(o2.status.success());
    assert_eq!(
        std::fs::read(base.join("d1/out/summary.csv")).unwrap(),
        std::fs::read(base.join("d2/out/summary.csv")).unwrap()
    );
    let d = &rows(&base.join("d1"))[0];
    let p: f64 = d["margin_landing_probability"].parse().unwrap();
    assert!((0.0..=1.0).contains(&p));
    assert_eq!(d["margin_confidence"], "NaN");
    // at 60 % confidence the 0.9 quantile of 10 runs is bounded by their largest demand
    // (P(Bin(10, 0.9) ≤ 8) = 0.264, ≤ 9: 0.651): never less propellant than the point
    // quantile, never a design the point quantile rejects
    let conf = dispersed.replace("seed = 4\n", "seed = 4\nconfidence = 0.6\n");
    assert!(conf.contains("confidence"));
    let o3 = run(&base.join("d3"), &conf, &[]);
    assert!(
        o3.status.success(),
        "{}",
        String::from_utf8_lossy(&o3.stderr)
    );
    let c = &rows(&base.join("d3"))[0];
    assert_eq!(c["margin_confidence"], "0.6");
    assert!(c["feasible"] != "true" || d["feasible"] == "true");
    if c["feasible"] == "true" {
        let (mc, md): (f64, f64) = (
            c["propellant_t"].parse().unwrap(),
            d["propellant_t"].parse().unwrap(),
        );
        assert!(
            mc >= md,
            "{mc} t at 60 % confidence, {md} t at the point quantile"
        );
    }
    if d["feasible"] == "true" {
        let m: f64 = d["propellant_t"].parse().unwrap();
        let n: f64 = d["nominal_propellant_t"].parse().unwrap();
        assert!(
            m > 0.9 * n && m < 2.0 * n,
            "margined {m} t vs nominal {n} t"
        );
    } else {
        assert!(
            d["reason"].contains("dispersed runs land"),
            "{}",
            d["reason"]
        );
    }
    // refused: a wind beyond ±200 m/s (6 sigma of 40 m/s), a probability of 1
    for (edit, needle) in [
        (
            zero.replace(
                "entry_gamma_deg = { dist = \"normal\", sigma = 0.0 }",
                "wind_east_m_s = { dist = \"normal\", sigma = 40.0 }",
            ),
            "dispersions.wind_east_m_s",
        ),
        (
            zero.replace("= 0.99", "= 1.0"),
            "margins.landing_probability",
        ),
        (
            zero.replace("runs = 10\n", "runs = 10\nconfidence = 1.2\n"),
            "margins.confidence",
        ),
        // 10 runs cannot bound the 99 % quantile at 95 % confidence: 299 can
        (
            zero.replace("runs = 10\n", "runs = 10\nconfidence = 0.95\n"),
            "at least 299 runs",
        ),
    ] {
        let o = run(&base.join("bad"), &edit, &[]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(needle), "{needle}: {err}");
    }
    let _ = std::fs::remove_dir_all(&base);
}

/// `[robust]`: with every dispersion at zero the chosen design keeps its nominal payload (no
/// reserve), nothing is re-sized and every fresh verification run is its verification flight
/// and lands on the nominal propellant, so the one-sided 95 % Clopper–Pearson bound of 10 of 10
/// is 0.05^(1/10); dispersed, the verification reports what landed on the propellant
/// aboard, identically on 1 and 2 threads; a verification on the sizing's own seed is
/// refused.
#[test]
fn robust_sizing_compares_candidates_and_verifies_with_fresh_draws() {
    let base = std::env::temp_dir().join(format!("absrp-sweep-robust-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let small = SMALL.replace("\"rocket_only\"]", "]").replace(", ]", "]");
    let robust = |dispersions: &str| {
        format!(
            "{small}\n[robust]\nlanding_probability = 0.9\nruns = 10\nseed = 4\ncandidates = 2\n\
             mass_iterations = 2\nsizing_runs = 12\nverify_runs = 10\n[robust.dispersions]\n{dispersions}"
        )
    };
    let zero = robust("entry_gamma_deg = { dist = \"normal\", sigma = 0.0 }\n");
    let o = run(&base.join("zero"), &zero, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let z = &rows(&base.join("zero"))[0];
    assert_eq!(z["feasible"], "true", "{}", z["reason"]);
    assert_eq!(z["payload_fraction"], z["nominal_payload_fraction"]);
    assert_eq!(z["reserve_t"], "0.0");
    assert_eq!(
        z["robust_mass_iterations"], "1",
        "no reserve, nothing to re-size"
    );
    let n: usize = z["robust_candidates"].parse().unwrap();
    assert!((1..=2).contains(&n), "{n} candidates");
    assert_eq!(z["verify_runs"], "10");
    assert_eq!(z["verify_landed"], "10");
    assert_eq!(z["verify_failure"], "");
    let lower: f64 = z["verify_lower95"].parse().unwrap();
    assert!((lower - 0.05f64.powf(0.1)).abs() < 1e-9, "{lower}");
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.is_empty() || !text.contains("panicked"));
    assert_eq!(z["robust_path_floor_m"], "0.0");
    // designs searched above a 3 km entry path floor join the candidates: the unfloored ones
    // are still there (undispersed, each lands on its nominal), so the chosen payload never
    // falls and the count never shrinks
    let floored = zero.replace(
        "candidates = 2\n",
        "candidates = 2\npath_floors_m = [3000.0]\n",
    );
    assert!(floored.contains("path_floors_m"));
    let o = run(&base.join("floor"), &floored, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let f = &rows(&base.join("floor"))[0];
    assert_eq!(f["feasible"], "true", "{}", f["reason"]);
    let nf: usize = f["robust_candidates"].parse().unwrap();
    assert!(nf >= n, "{nf} candidates with the floor, {n} without");
    let (pf, pz): (f64, f64) = (
        f["payload_fraction"].parse().unwrap(),
        z["payload_fraction"].parse().unwrap(),
    );
    assert!(pf >= pz, "{pf} with the floor's designs, {pz} without");
    assert!(
        ["0.0", "3000.0"].contains(&f["robust_path_floor_m"].as_str()),
        "{}",
        f["robust_path_floor_m"]
    );
    // dispersed: the same on 1 and 2 threads; what landed is consistent with its bound
    let dispersed = robust(
        "entry_gamma_deg = { dist = \"normal\", sigma = 0.067 }\n\
         mass_kg = { dist = \"uniform\", min = -2000.0, max = 2000.0 }\n\
         [robust.dispersions.atmosphere]\ndensity_scale = { dist = \"normal\", sigma = 0.05 }\n",
    );
    let o1 = run(&base.join("d1"), &dispersed, &["--threads", "1"]);
    assert!(
        o1.status.success(),
        "{}",
        String::from_utf8_lossy(&o1.stderr)
    );
    let o2 = run(&base.join("d2"), &dispersed, &["--threads", "2"]);
    assert!(o2.status.success());
    assert_eq!(
        std::fs::read(base.join("d1/out/summary.csv")).unwrap(),
        std::fs::read(base.join("d2/out/summary.csv")).unwrap()
    );
    let d = &rows(&base.join("d1"))[0];
    if d["feasible"] == "true" {
        let k: usize = d["verify_landed"].parse().unwrap();
        assert!(k <= 10);
        let p: f64 = d["verify_landing_probability"].parse().unwrap();
        assert_eq!(p, k as f64 / 10.0);
        let lo: f64 = d["verify_lower95"].parse().unwrap();
        assert!(lo <= p && (k == 0 || lo > 0.0), "{lo} for {k}/10");
        assert_eq!(
            d["verify_failure"].is_empty(),
            k == 10,
            "{}",
            d["verify_failure"]
        );
        // the reserve is sized on the re-sized vehicle, on sizing_runs draws
        assert_eq!(
            d["margin_runs"],
            if d["robust_mass_iterations"] == "2" {
                "12"
            } else {
                "10"
            }
        );
    } else {
        assert!(
            d["reason"].contains("dispersed runs land"),
            "{}",
            d["reason"]
        );
    }
    // refused: the verification on the sizing's own seed, no candidates
    for (edit, needle) in [
        (
            zero.replace("verify_runs = 10", "verify_runs = 10\nverify_seed = 4"),
            "margins.verify_seed",
        ),
        (
            zero.replace("candidates = 2", "candidates = 0"),
            "margins.candidates",
        ),
        (
            zero.replace("verify_runs = 10", "verify_runs = 5"),
            "margins.verify_runs",
        ),
        (
            zero.replace(
                "candidates = 2\n",
                "candidates = 2\npath_floors_m = [-1.0]\n",
            ),
            "margins.path_floors_m",
        ),
    ] {
        let o = run(&base.join("bad"), &edit, &[]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{needle}: {err}");
        assert!(!base.join("bad/out").exists());
    }
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn sweep_bad_input_is_one_line_and_writes_nothing() {
    let base = std::env::temp_dir().join(format!("absrp-sweep-bad-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let design = |field: &str, value: &str| {
        "[study]\nkind = \"designs\"\n[[designs]]\narchitecture = \"absrp_only\"\naeroshell = \"blunt\"\ninlet_area_m2 = 40.0\nexit_area_m2 = 20.0\nexpansion_ratio = 10.0\nof = 6.0\npressure_ratio = 20.0\nimpulsive_pressure_ratio = 4.0\ndescent_thrust_n = 0.0\nimpulsive_thrust_n = 0.0\n"
        .to_string()
        .replace(&format!("{field} = "), &format!("{field} = {value} #"))
    };
    for (k, (cfg, needle)) in [
        ("name = [".to_string(), "line"),
        (design("of", "25.0"), "invalid of = 25"),
        (design("inlet_area_m2", "-3.0"), "inlet_area_m2"),
        ("[study]\nkind = \"lhs\"\nsamples_per_variable = 0\n".into(), "samples_per_variable"),
        ("aeroshells = [\"pointy\"]\n".into(), "pointy"),
        ("[staging]\naltitude_km = { min = 5.0, max = 1.0, n = 4 }\nspeed_m_s = { min = 300.0, max = 1800.0, n = 10 }\ngamma_deg = { min = -60.0, max = 10.0, n = 6 }\n".into(), "staging.altitude_km"),
        ("[staging]\naltitude_km = { min = 2.0, max = 20.0, n = 4 }\nspeed_m_s = { min = 300.0, max = 1e6, n = 4 }\ngamma_deg = { min = -60.0, max = 10.0, n = 6 }\n".into(), "staging.speed_m_s"),
        // keys another key makes dead
        (design("of", "6.0").replace("kind = \"designs\"", "kind = \"table10\""), "[[designs]] entries are only read"),
        (format!("architectures = [\"rocket_only\"]\n{}", design("of", "6.0")), "not read by [study] kind = \"designs\""),
        ("[ranges]\nof = { min = 4.0, max = 12.0 }\n".into(), "[ranges] is only read"),
        ("architectures = [\"rocket_only\", \"rocket_only\"]\n".into(), "listed twice"),
        ("aeroshells = [\"blunt\", \"blunt\"]\n".into(), "aeroshells"),
        ("[vehicle]\nentry_mass_kg = 80000.0\ndry_mass_kg = 60000.0\n".into(), "vehicle.entry_mass_kg"),
        // written out, even at its default value
        ("[vehicle]\nentry_mass_kg = 80000.0\ndry_mass_kg = 70000.0\n".into(), "vehicle.entry_mass_kg"),
        ("[vehicle]\nlanding = \"instantaneous\"\n[vehicle.landing_options]\nthrottle_min = 0.3\n".into(), "vehicle.landing_options"),
    ]
    .into_iter()
    .enumerate()
    {
        let d = base.join(format!("c{k}"));
        let o = run(&d, &cfg, &[]);
        assert_eq!(o.status.code(), Some(2), "{cfg}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{needle} in {err}");
        assert!(!d.join("out").exists(), "nothing written on bad input");
    }
    let _ = std::fs::remove_dir_all(&base);
}

/// The sweep reads the maps `absrp-map generate` wrote (`--maps DIR` or `[maps] dir`), and a
/// directory without the map a design needs is refused with the reason.
#[test]
fn sweep_reads_the_maps_absrp_map_wrote() {
    let d = std::env::temp_dir().join(format!("absrp-sweep-maps-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let gen = d.join("maps.toml");
    std::fs::write(
        &gen,
        "[grid]\nn_p_comb = 12\nn_p_exp = 12\nn_mdot = 12\n[propellant]\nof = [12.0]\n\
         models = [\"mean\"]\n[output]\ndir = \"x\"\nplots = false\n",
    )
    .unwrap();
    let maps = d.join("maps");
    let st = Command::new(env!("CARGO_BIN_EXE_absrp-map"))
        .args(["generate", "--quiet", "--config"])
        .arg(&gen)
        .arg("--out")
        .arg(&maps)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let ok = run(&d.join("flag"), SMALL, &["--maps", maps.to_str().unwrap()]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    // the same through the config, relative to the config file
    let with_dir = format!("{SMALL}[maps]\ndir = \"../maps\"\n");
    let ok2 = run(&d.join("cfg"), &with_dir, &[]);
    assert!(
        ok2.status.success(),
        "{}",
        String::from_utf8_lossy(&ok2.stderr)
    );
    assert_eq!(
        std::fs::read(d.join("flag/out/summary.csv")).unwrap(),
        std::fs::read(d.join("cfg/out/summary.csv")).unwrap()
    );
    // a directory without the O/F 12 map, and one that does not exist
    let empty = d.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    for (dir, needle) in [
        (empty.clone(), "no map for O/F 12"),
        (d.join("nope"), "not a directory"),
    ] {
        let o = run(&d.join("bad"), SMALL, &["--maps", dir.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{needle}: {err}");
        assert!(!d.join("bad/out").exists());
    }
    std::fs::remove_dir_all(&d).unwrap();
}
