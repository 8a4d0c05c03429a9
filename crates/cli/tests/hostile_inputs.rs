//! Hostile input across every subcommand of both binaries: bad flags, every field of every
//! bundled config turned NaN, infinite, of the wrong type, negative where it must be
//! positive, huge where it counts work, or misspelt; corrupt data files; map files whose
//! checksum is valid but whose header or tables say something impossible.
//!
//! Each case must exit 2 (bad input) or 1 (valid input that cannot be solved), print exactly
//! one line of at most 1,000 bytes on standard error, never panic, and leave no file under a
//! final name in its output directory.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Duration;

const MAP: &str = env!("CARGO_BIN_EXE_absrp-map");
const SWEEP: &str = env!("CARGO_BIN_EXE_absrp-sweep");
/// A case that runs this long was accepted instead of refused.
#[path = "hostile/maps.rs"]
mod maps;
use maps::map_cases;

const TIMEOUT: Duration = Duration::from_secs(60);
/// Longest error message accepted, bytes.
const MAX_MESSAGE_BYTES: usize = 1000;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data")
        .join(name)
}

struct Case {
    label: String,
    bin: &'static str,
    /// `{config}`, `{out}` and `{dir}` are replaced by the case's files.
    args: Vec<String>,
    config: Option<String>,
    /// Extra files written into the case directory before the run: (name, bytes).
    files: Vec<(String, Vec<u8>)>,
    expect: i32,
}

#[derive(Clone, Debug)]
enum Seg {
    Key(String),
    Idx(usize),
}

fn path_name(p: &[Seg]) -> String {
    let mut s = String::new();
    for seg in p {
        match seg {
            Seg::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Seg::Idx(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// Every leaf of a TOML tree (arrays of numbers contribute their first element).
fn leaves(v: &toml::Value, path: Vec<Seg>, out: &mut Vec<(Vec<Seg>, toml::Value)>) {
    match v {
        toml::Value::Table(t) => {
            for (k, v) in t {
                let mut p = path.clone();
                p.push(Seg::Key(k.clone()));
                leaves(v, p, out);
            }
        }
        toml::Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                if i > 0 && !v.is_table() {
                    break;
                }
                let mut p = path.clone();
                p.push(Seg::Idx(i));
                leaves(v, p, out);
            }
        }
        leaf => out.push((path, leaf.clone())),
    }
}

fn get_mut<'a>(v: &'a mut toml::Value, path: &[Seg]) -> &'a mut toml::Value {
    path.iter().fold(v, |v, seg| match seg {
        Seg::Key(k) => v.get_mut(k.as_str()).expect("key"),
        Seg::Idx(i) => v.get_mut(*i).expect("index"),
    })
}

/// Keys whose value must be > 0 (a negative one is bad input).
fn must_be_positive(key: &str) -> bool {
    [
        "_kg",
        "_m2",
        "_n",
        "_pa",
        "isp_s",
        "max_time_s",
        "t_max_s",
        "_um",
        "gravity_m_s2",
        "scale_height_m",
        "rho0_kg_m3",
        "sound_speed_m_s",
        "chamber_length_m",
    ]
    .iter()
    .any(|s| key.ends_with(s))
        || ["population", "generations", "nodes", "n", "p_pa"].contains(&key)
}

/// Integer keys that size the work (a huge value must be refused before it starts).
fn counts_work(key: &str) -> bool {
    [
        "n",
        "population",
        "generations",
        "nodes",
        "n_p_comb",
        "n_p_exp",
        "n_mdot",
        "samples_per_variable",
        "runs",
        "mass_iterations",
        "steps",
        "guidance_nodes",
    ]
    .contains(&key)
}

/// Free-text string fields (any value is valid).
fn free_text(key: &str) -> bool {
    [
        "name",
        "label",
        "title",
        "dir",
        "file",
        "map_file",
        "description",
        "source",
    ]
    .contains(&key)
}

/// The kind of a generated config case, from its label (`{config}: {field} = {value}`).
fn config_case_kind(label: &str) -> &'static str {
    if label.contains(" misspelt as ") {
        "config key misspelt"
    } else if label.ends_with(" = nan") {
        "config value NaN"
    } else if label.ends_with(" = inf") {
        "config value infinite"
    } else if label.ends_with("(a string)") || label.ends_with("(a number)") {
        "config value of the wrong type"
    } else if label.ends_with(" = -1") {
        "config value negative"
    } else if label.ends_with(" = 1e9") || label.ends_with(" = 1e300") {
        "config value beyond its bound (work count, angle)"
    } else if label.ends_with("\"no-such-choice\"") {
        "config value: unknown choice"
    } else {
        "config (other)"
    }
}

/// Generated cases for one bundled config run by `args`.
fn config_cases(bin: &'static str, args: &[&str], config: &str, out: &mut Vec<Case>) {
    config_cases_with(bin, args, config, &[], out)
}

/// [`config_cases`] with data files the config refers to copied beside it.
fn config_cases_with(
    bin: &'static str,
    args: &[&str],
    config: &str,
    beside: &[&str],
    out: &mut Vec<Case>,
) {
    let files: Vec<(String, Vec<u8>)> = beside
        .iter()
        .map(|f| {
            (
                f.to_string(),
                std::fs::read(data(&format!("config/{f}"))).unwrap(),
            )
        })
        .collect();
    let text = std::fs::read_to_string(data(&format!("config/{config}"))).unwrap();
    let base: toml::Value = toml::Value::Table(text.parse::<toml::Table>().unwrap());
    let mut ls = Vec::new();
    leaves(&base, Vec::new(), &mut ls);
    let mut push = |label: String, v: toml::Value| {
        out.push(Case {
            label: format!("{config}: {label}"),
            bin,
            args: args.iter().map(|s| s.to_string()).collect(),
            config: Some(toml::to_string(&v).unwrap()),
            files: files.clone(),
            expect: 2,
        });
    };
    for (path, leaf) in &ls {
        let name = path_name(path);
        let key = path
            .iter()
            .rev()
            .find_map(|s| match s {
                Seg::Key(k) => Some(k.as_str()),
                Seg::Idx(_) => None,
            })
            .unwrap_or("");
        let mut with = |label: &str, new: toml::Value| {
            let mut v = base.clone();
            *get_mut(&mut v, path) = new;
            push(format!("{name} = {label}"), v);
        };
        match leaf {
            toml::Value::Float(_) | toml::Value::Integer(_) => {
                with("nan", toml::Value::Float(f64::NAN));
                with("inf", toml::Value::Float(f64::INFINITY));
                with("\"12\" (a string)", toml::Value::String("12".into()));
                if must_be_positive(key) {
                    with("-1", toml::Value::Float(-1.0));
                }
                if leaf.is_integer() && counts_work(key) {
                    with("1e9", toml::Value::Integer(1_000_000_000));
                }
                if leaf.is_float() && key.ends_with("_deg") && !name.contains("range") {
                    with("1e300", toml::Value::Float(1e300));
                }
            }
            toml::Value::String(_) if !free_text(key) => {
                with(
                    "\"no-such-choice\"",
                    toml::Value::String("no-such-choice".into()),
                );
                with("3 (a number)", toml::Value::Integer(3));
            }
            toml::Value::Boolean(_) => {
                with("\"yes\" (a string)", toml::Value::String("yes".into()))
            }
            _ => {}
        }
        // a misspelt key: the value under a name the config does not know
        if let Some(Seg::Key(k)) = path.last() {
            let mut v = base.clone();
            let parent = get_mut(&mut v, &path[..path.len() - 1]);
            let t = parent.as_table_mut().expect("table");
            let val = t.remove(k).unwrap();
            t.insert(format!("{k}x"), val);
            push(format!("{name} misspelt as {k}x"), v);
        }
    }
}

fn flag_cases(out: &mut Vec<Case>) {
    let pt = |extra: &[&str]| {
        let mut a = vec!["point", "--of", "4", "--p-comb", "1e6", "--p-exp", "1e3"];
        a.extend_from_slice(extra);
        a.into_iter().map(String::from).collect::<Vec<_>>()
    };
    let mut push = |label: &str, bin, args: Vec<String>, expect| {
        out.push(Case {
            label: label.into(),
            bin,
            args,
            config: None,
            files: Vec::new(),
            expect,
        })
    };
    for of in ["0.01", "0", "-3", "200", "31", "nan", "inf", "four"] {
        let mut a = pt(&[]);
        a[2] = of.into();
        push(&format!("point --of {of}"), MAP, a, 2);
    }
    for (flag, v) in [
        ("--p-comb", "0"),
        ("--p-comb", "-1e6"),
        ("--p-comb", "nan"),
        ("--p-comb", "1e300"),
        ("--p-exp", "2e6"),
        ("--p-exp", "-1"),
        ("--p-exp", "inf"),
    ] {
        let mut a = pt(&[]);
        let i = a.iter().position(|x| x == flag).unwrap();
        a[i + 1] = v.into();
        push(&format!("point {flag} {v}"), MAP, a, 2);
    }
    for extra in [
        vec!["--t-fuel", "0"],
        vec!["--t-fuel", "-300"],
        vec!["--t-ox", "nan"],
        vec!["--t-ox", "1e9"],
        vec!["--t-fuel", "10"],
        vec!["--oxidizer", "xenon"],
        vec!["--model", "cq"],
        vec!["--fuel-phase", "plasma"],
        vec!["--thermo", "/nonexistent/thermo.inp"],
        vec!["--ofx", "4"],
        vec!["--json", "--json"],
    ] {
        push(&format!("point {}", extra.join(" ")), MAP, pt(&extra), 2);
    }
    // valid input the models cannot solve: exit 1 with the reason
    push(
        "point --of 2 --frozen (MgO(L) in the chamber, below its data in the nozzle)",
        MAP,
        pt(&["--frozen"])
            .into_iter()
            .map(|s| if s == "4" { "2".into() } else { s })
            .collect(),
        1,
    );
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    for (label, bin, args) in [
        ("absrp-map unknown subcommand", MAP, s(&["generat"])),
        (
            "absrp-map point without --of",
            MAP,
            s(&["point", "--p-comb", "1e6", "--p-exp", "1e3"]),
        ),
        ("absrp-map droplet without --config", MAP, s(&["droplet"])),
        (
            "absrp-map droplet missing file",
            MAP,
            s(&["droplet", "--config", "/nonexistent.toml"]),
        ),
        (
            "absrp-map generate missing file",
            MAP,
            s(&["generate", "--config", "/nonexistent.toml"]),
        ),
        (
            "absrp-map inspect missing file",
            MAP,
            s(&["inspect", "/nonexistent.map"]),
        ),
        ("absrp-map inspect a directory", MAP, s(&["inspect", "/"])),
        ("kinetics without study", MAP, s(&["kinetics"])),
        (
            "kinetics ignition missing file",
            MAP,
            s(&["kinetics", "ignition", "--config", "/nonexistent.toml"]),
        ),
        (
            "kinetics profile negative p",
            MAP,
            s(&[
                "kinetics", "profile", "--p", "-1", "--t-ox", "2500", "--out", "{out}",
            ]),
        ),
        (
            "kinetics profile nan T",
            MAP,
            s(&[
                "kinetics", "profile", "--p", "1e5", "--t-ox", "nan", "--out", "{out}",
            ]),
        ),
        (
            "kinetics profile of 0",
            MAP,
            s(&[
                "kinetics", "profile", "--p", "1e5", "--t-ox", "2500", "--of", "0", "--out",
                "{out}",
            ]),
        ),
        (
            "kinetics profile unknown mechanism",
            MAP,
            s(&[
                "kinetics",
                "profile",
                "--p",
                "1e5",
                "--t-ox",
                "2500",
                "--mechanism",
                "/nonexistent",
                "--out",
                "{out}",
            ]),
        ),
        ("absrp-sweep unknown subcommand", SWEEP, s(&["flyy"])),
        ("absrp-sweep fly without --config", SWEEP, s(&["fly"])),
        (
            "absrp-sweep fly missing file",
            SWEEP,
            s(&["fly", "--config", "/nonexistent.toml", "--out", "{out}"]),
        ),
        (
            "absrp-sweep run --threads 0",
            SWEEP,
            s(&["run", "--threads", "0", "--out", "{out}"]),
        ),
        (
            "absrp-sweep run --threads 100000",
            SWEEP,
            s(&["run", "--threads", "100000", "--out", "{out}"]),
        ),
        (
            "absrp-sweep run --threads -1",
            SWEEP,
            s(&["run", "--threads", "-1", "--out", "{out}"]),
        ),
        (
            "absrp-sweep run missing file",
            SWEEP,
            s(&["run", "--config", "/nonexistent.toml", "--out", "{out}"]),
        ),
        (
            "absrp-sweep land missing file",
            SWEEP,
            s(&["land", "--config", "/nonexistent.toml"]),
        ),
        (
            "absrp-sweep run malformed TOML",
            SWEEP,
            s(&["run", "--config", "{dir}/broken.toml", "--out", "{out}"]),
        ),
    ] {
        push(label, bin, args, 2);
    }
}

/// Data files the configs name: a NASA-9 file with a NaN coefficient, atmosphere tables with
/// a corrupt first row, negative density, or descending altitudes.
fn data_file_cases(out: &mut Vec<Case>) {
    let thermo = std::fs::read_to_string(data("thermo/thermo-mgco.inp")).unwrap();
    // the first coefficient field of the first species record
    let lines: Vec<&str> = thermo.lines().collect();
    let first_coef = lines
        .iter()
        .position(|l| l.contains("D+") || l.contains("D-"))
        .unwrap();
    let mut edited: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
    edited[first_coef] = format!("{:>16}{}", "NaN", &edited[first_coef][16..]);
    out.push(Case {
        label: "point --thermo with a NaN coefficient".into(),
        bin: MAP,
        args: [
            "point",
            "--of",
            "4",
            "--p-comb",
            "1e6",
            "--p-exp",
            "1e3",
            "--thermo",
            "{dir}/thermo.inp",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect(),
        config: None,
        files: vec![("thermo.inp".into(), edited.join("\n").into_bytes())],
        expect: 2,
    });
    let fly = std::fs::read_to_string(data("config/fly_rocket_only.toml")).unwrap();
    let fly = fly.replacen(
        "[vehicle]",
        "[atmosphere]\nmodel = \"table\"\nfile = \"{dir}/atm.csv\"\n\n[vehicle]",
        1,
    );
    for (label, table) in [
        (
            "corrupt first row",
            "0,x,600,0.015\n1000,210,550,0.014\n2000,209,500,0.013\n",
        ),
        (
            "negative density",
            "altitude_m,t_k,p_pa,rho_kg_m3\n0,210,600,-0.015\n1000,210,550,0.014\n",
        ),
        (
            "descending altitude",
            "altitude_m,t_k,p_pa,rho_kg_m3\n1000,210,550,0.014\n0,210,600,0.015\n",
        ),
        (
            "NaN temperature",
            "altitude_m,t_k,p_pa,rho_kg_m3\n0,nan,600,0.015\n1000,210,550,0.014\n",
        ),
        (
            "one row",
            "altitude_m,t_k,p_pa,rho_kg_m3\n0,210,600,0.015\n",
        ),
    ] {
        out.push(Case {
            label: format!("fly atmosphere table: {label}"),
            bin: SWEEP,
            args: ["fly", "--config", "{config}", "--out", "{out}"]
                .iter()
                .map(|s| s.to_string())
                .collect(),
            config: Some(fly.clone()),
            files: vec![("atm.csv".into(), table.as_bytes().to_vec())],
            expect: 2,
        });
    }
    out.push(Case {
        label: "run: malformed TOML".into(),
        bin: SWEEP,
        args: ["run", "--config", "{dir}/broken.toml", "--out", "{out}"]
            .iter()
            .map(|s| s.to_string())
            .collect(),
        config: None,
        files: vec![("broken.toml".into(), b"[study\nkind = table10\n".to_vec())],
        expect: 2,
    });
}

/// Output directories a set must not be published into, and sets and shards that are not
/// whole: each refused before any work with a one-line error (exit 2).
fn output_set_cases(out: &mut Vec<Case>) {
    let mc = data("config/mc_rocket_only.toml").display().to_string();
    let args = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    // a valid one-run Monte Carlo shard directory is not at hand: these shards are hand-made
    // and lack what a published one has
    let shard_json = br#"{"kind":"absrp.mc.shard","tool_version":"0.1.0","config_hash":"0","seed":1,"shard":{"index":1,"count":1},"total":1,"covers":[0],"inputs":{},"extra":{}}"#;
    let manifest = br#"{"format":"absrp-output-set/1","job":"absrp.mc.shard","tool_version":"0.1.0","config_hash":"0","seed":1,"files":[{"path":"runs.csv","bytes":3,"sha256":"00"}]}"#;
    for (label, a, files) in [
        (
            "mc --out a regular file",
            args(&[
                "mc",
                "--config",
                &mc,
                "--runs",
                "1",
                "--out",
                "{dir}/file.txt",
            ]),
            vec![("file.txt", b"mine".to_vec())],
        ),
        (
            "mc --out a directory of the user's files",
            args(&[
                "mc",
                "--config",
                &mc,
                "--runs",
                "1",
                "--out",
                "{dir}/theirs",
            ]),
            vec![("theirs", Vec::new())],
        ),
        (
            "mc --out the current directory",
            args(&["mc", "--config", &mc, "--runs", "1", "--out", "."]),
            vec![],
        ),
        (
            "mc --out locked by a live run",
            args(&["mc", "--config", &mc, "--runs", "1", "--out", "{dir}/set"]),
            vec![(".set.lock", b"1".to_vec())],
        ),
        (
            "merge a shard without a manifest",
            args(&["merge", "{dir}/s1", "--out", "{out}"]),
            vec![("s1", Vec::new()), ("s1/shard.json", shard_json.to_vec())],
        ),
        (
            "merge a shard whose data differs from its manifest",
            args(&["merge", "{dir}/s1", "--out", "{out}"]),
            vec![
                ("s1", Vec::new()),
                ("s1/shard.json", shard_json.to_vec()),
                ("s1/runs.csv", b"run".to_vec()),
                ("s1/manifest.json", manifest.to_vec()),
            ],
        ),
        (
            "verify a directory without a manifest",
            args(&["verify", "{dir}"]),
            vec![],
        ),
        (
            "verify a manifest that is not JSON",
            args(&["verify", "{dir}/m"]),
            vec![
                ("m", Vec::new()),
                ("m/manifest.json", b"{ not json".to_vec()),
            ],
        ),
    ] {
        out.push(Case {
            label: format!("output set: {label}"),
            bin: SWEEP,
            args: a,
            config: None,
            files: files.into_iter().map(|(n, b)| (n.to_string(), b)).collect(),
            expect: 2,
        });
    }
}

/// Dispersions of impossible vehicles: refused before the first run (they used to fly and die
/// late, leaving partial outputs), and an engine dispersion for an engine the mission lacks.
fn mc_dispersion_cases(out: &mut Vec<Case>) {
    let text = std::fs::read_to_string(data("config/mc_rocket_only.toml")).unwrap();
    let mission = std::fs::read(data("config/fly_rocket_only.toml")).unwrap();
    for (key, value) in [
        ("cd_scale", "dist = 'uniform'\nmin = -3.0\nmax = -2.0"),
        ("cd_scale", "dist = 'uniform'\nmin = -1.5\nmax = 0.0"),
        ("mass_kg", "dist = 'uniform'\nmin = -1e6\nmax = 0.0"),
        ("entry_speed_m_s", "dist = 'uniform'\nmin = -1e5\nmax = 1e5"),
        (
            "entry_gamma_deg",
            "dist = 'uniform'\nmin = 0.0\nmax = 165.0",
        ),
        ("l_over_d_scale", "dist = 'normal'\nsigma = 1e300"),
        ("isp_factor", "dist = 'normal'\nsigma = 0.01"),
    ] {
        let mut v: toml::Table = text.parse().unwrap();
        let d = v["dispersions"].as_table_mut().unwrap();
        d.insert(key.into(), toml::Value::Table(value.parse().unwrap()));
        out.push(Case {
            label: format!("mc_rocket_only.toml: dispersions.{key} = {value:?}"),
            bin: SWEEP,
            args: ["mc", "--quiet", "--config", "{config}", "--out", "{out}"]
                .map(String::from)
                .to_vec(),
            config: Some(toml::to_string(&v).unwrap()),
            files: vec![("fly_rocket_only.toml".into(), mission.clone())],
            expect: 2,
        });
    }
}

fn run_case(root: &Path, k: usize, c: &Case) -> Result<(), String> {
    let dir = root.join(format!("case{k}"));
    let out_dir = dir.join("out");
    std::fs::create_dir_all(&dir).unwrap();
    for (name, bytes) in &c.files {
        // a name without an extension and without bytes is a directory (a user's, with a
        // file in it, unless it is a shard or set directory filled by later entries)
        let p = dir.join(name);
        if bytes.is_empty() && !name.contains('.') {
            std::fs::create_dir_all(&p).unwrap();
            if name == "theirs" {
                std::fs::write(p.join("notes.txt"), "keep").unwrap();
            }
        } else {
            std::fs::write(p, bytes).unwrap();
        }
    }
    let sub = |s: &str| {
        s.replace("{config}", &dir.join("config.toml").display().to_string())
            .replace("{out}", &out_dir.display().to_string())
            .replace("{dir}", &dir.display().to_string())
    };
    if let Some(text) = &c.config {
        std::fs::write(dir.join("config.toml"), sub(text)).unwrap();
    }
    let args: Vec<String> = c.args.iter().map(|a| sub(a)).collect();
    let mut child = Command::new(c.bin)
        .args(&args)
        .current_dir(&dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // poll until it exits; a case still running after TIMEOUT was accepted, not refused
    let polls = TIMEOUT.as_millis() / 5;
    let mut status = None;
    for _ in 0..polls {
        if let Some(st) = child.try_wait().unwrap() {
            status = Some(st);
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let Some(status) = status else {
        let _ = child.kill();
        let _ = child.wait();
        return Err(format!("ran {} s instead of refusing", TIMEOUT.as_secs()));
    };
    let mut err = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    let written: Vec<String> = if out_dir.is_dir() {
        walk(&out_dir)
    } else {
        Vec::new()
    };
    let code = status.code().unwrap_or(-1);
    let mut why = Vec::new();
    if code != c.expect {
        why.push(format!("exit {code}, expected {}", c.expect));
    }
    if lines.len() != 1 {
        why.push(format!("{} lines on stderr", lines.len()));
    }
    // a sane length: numbers in exponent form, huge inputs cut
    if err.len() > MAX_MESSAGE_BYTES {
        why.push(format!("a message of {} bytes", err.len()));
    }
    if err.contains("000000000000") || err.contains("999999999999") {
        why.push("a number printed in full, not in exponent form".into());
    }
    if err.contains("panicked") {
        why.push("panicked".into());
    }
    if !written.is_empty() {
        why.push(format!("wrote {written:?}"));
    }
    if why.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{}: {}",
            why.join(", "),
            lines.first().unwrap_or(&"")
        ))
    }
}

fn walk(d: &Path) -> Vec<String> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(d).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            out.extend(walk(&p));
        } else {
            out.push(p.display().to_string());
        }
    }
    out
}

#[test]
fn every_hostile_input_is_one_line_and_a_clean_exit() {
    let root = std::env::temp_dir().join(format!("absrp-hostile-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    let mut cases = Vec::new();
    let with_out = |v: &[&'static str]| -> Vec<&'static str> {
        let mut a = v.to_vec();
        a.extend_from_slice(&["--out", "{out}"]);
        a
    };
    config_cases(
        SWEEP,
        &with_out(&["fly", "--config", "{config}"]),
        "fly_rocket_only.toml",
        &mut cases,
    );
    config_cases(
        SWEEP,
        &with_out(&["fly", "--config", "{config}"]),
        "fly_absrp_only.toml",
        &mut cases,
    );
    config_cases(
        SWEEP,
        &["land", "--config", "{config}"],
        "land_example.toml",
        &mut cases,
    );
    config_cases(
        SWEEP,
        &with_out(&["run", "--quiet", "--config", "{config}"]),
        "sweep_default.toml",
        &mut cases,
    );
    config_cases(
        SWEEP,
        &with_out(&["run", "--quiet", "--config", "{config}"]),
        "sweep_surrogate.toml",
        &mut cases,
    );
    config_cases(
        SWEEP,
        &with_out(&["run", "--quiet", "--config", "{config}"]),
        "sweep_custom.toml",
        &mut cases,
    );
    config_cases(
        SWEEP,
        &with_out(&["explore", "--quiet", "--config", "{config}"]),
        "explore_43.toml",
        &mut cases,
    );
    config_cases(
        MAP,
        &with_out(&["generate", "--quiet", "--config", "{config}"]),
        "maps.toml",
        &mut cases,
    );
    config_cases(
        MAP,
        &with_out(&["droplet", "--config", "{config}"]),
        "droplet_fig26.toml",
        &mut cases,
    );
    config_cases(
        MAP,
        &with_out(&["kinetics", "ignition", "--config", "{config}"]),
        "kinetics_fig22.toml",
        &mut cases,
    );
    config_cases(
        MAP,
        &with_out(&["kinetics", "burn", "--config", "{config}"]),
        "kinetics_fig23.toml",
        &mut cases,
    );
    config_cases_with(
        SWEEP,
        &with_out(&["mc", "--quiet", "--config", "{config}"]),
        "mc_rocket_only.toml",
        &["fly_rocket_only.toml"],
        &mut cases,
    );
    // the suite's size by kind of input, for its report
    let mut kinds: std::collections::BTreeMap<&str, usize> = Default::default();
    for c in &cases {
        *kinds.entry(config_case_kind(&c.label)).or_default() += 1;
    }
    let mut tally = |kind: &'static str, cases: &mut Vec<Case>, add: &dyn Fn(&mut Vec<Case>)| {
        let n = cases.len();
        add(cases);
        *kinds.entry(kind).or_default() += cases.len() - n;
    };
    tally(
        "dispersion range or target",
        &mut cases,
        &mc_dispersion_cases,
    );
    tally("map file (framing, header, tables)", &mut cases, &|c| {
        map_cases(&root, c)
    });
    tally("flag or argument", &mut cases, &flag_cases);
    tally(
        "data file (thermo, atmosphere, TOML)",
        &mut cases,
        &data_file_cases,
    );
    tally("output set or shard", &mut cases, &output_set_cases);
    // the malformed-TOML flag case reads {dir}/broken.toml too
    for c in cases
        .iter_mut()
        .filter(|c| c.args.iter().any(|a| a.contains("broken.toml")))
    {
        if c.files.is_empty() {
            c.files.push(("broken.toml".into(), b"[study\n".to_vec()));
        }
    }
    assert!(cases.len() >= 200, "only {} cases", cases.len());
    let next = AtomicUsize::new(0);
    let failures = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..4 {
            s.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(c) = cases.get(k) else { break };
                if let Err(e) = run_case(&root, k, c) {
                    failures.lock().unwrap().push(format!("[{}] {e}", c.label));
                }
            });
        }
    });
    let failures = failures.into_inner().unwrap();
    println!("{} hostile inputs, {} failed", cases.len(), failures.len());
    for (kind, n) in &kinds {
        println!("  {n:5}  {kind}");
    }
    for f in &failures {
        println!("  {f}");
    }
    let _ = std::fs::remove_dir_all(&root);
    assert!(
        failures.is_empty(),
        "{} of {} hostile inputs mishandled",
        failures.len(),
        cases.len()
    );
}
