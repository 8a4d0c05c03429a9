//! The config reference (`docs/reference/config.md`) and the config structs must not drift.
//!
//! Every config struct denies unknown keys, and serde's refusal lists the keys the struct
//! knows ("unknown field `x`, expected one of `a`, `b`"). For every job this test walks the
//! tables of its bundled configs, plants an unknown key in each table in turn, and collects
//! the keys the parser names: the struct's real key set at that table, defaults and optional
//! keys included. It then checks, per job section of the reference:
//! - every key of the struct appears in the section (inside a `code` span), and
//! - every key that a table row of the section documents (its first column) is a key of the
//!   struct, so a renamed or removed key cannot stay documented.

use std::collections::BTreeSet;
use std::path::Path;

const PROBE: &str = "zz_unknown_probe_key";

type Parse = fn(&str) -> Result<(), String>;

struct Job {
    /// Start of the `## ` heading of the job's section.
    heading: &'static str,
    parse: Parse,
    /// Bundled configs of the job (`data/config/`), whose tables are probed.
    examples: &'static [&'static str],
    /// Extra TOML snippets for tables the bundled configs leave out.
    extra: &'static [&'static str],
}

fn jobs() -> Vec<Job> {
    vec![
        Job {
            heading: "## `absrp-sweep fly`",
            parse: |t| {
                absrp_traj::mission::MissionConfig::from_toml(t)
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            },
            examples: &[
                "fly_absrp_only.toml",
                "fly_rocket_impulsive.toml",
                "fly_rocket_only.toml",
                "fly_first_order.toml",
            ],
            extra: &[
                "[vehicle]\naeroshell = \"custom\"\n[vehicle.shell]\ncd = 1.0\n",
                "[[phases]]\nname = \"x\"\n[phases.guidance]\ntarget_altitude_m = 1.0\n",
            ],
        },
        Job {
            heading: "## `absrp-sweep mc`",
            parse: |t| {
                absrp_traj::montecarlo::McConfig::from_toml(t)
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            },
            examples: &[
                "mc_absrp_only.toml",
                "mc_rocket_impulsive.toml",
                "mc_rocket_only.toml",
            ],
            extra: &[],
        },
        Job {
            heading: "## `absrp-sweep run`",
            parse: |t| {
                absrp_sizing::sweep::SweepConfig::from_toml(t)
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            },
            examples: &[
                "sweep_default.toml",
                "sweep_custom.toml",
                "sweep_lhs.toml",
                "sweep_margins.toml",
                "sweep_robust.toml",
                "sweep_robust_floor.toml",
                "sweep_sensitivity.toml",
                "sweep_subsystems.toml",
                "sweep_surrogate.toml",
                "sweep_refine_absrp_only_blunt.toml",
            ],
            extra: &[
                "[vehicle.compressor]\nrule = \"none\"\nmodel = \"isentropic\"\n",
                "[subsystems.power.gas_generator]\nturbine_inlet_k = 1000.0\n",
            ],
        },
        Job {
            heading: "## `absrp-sweep land`",
            parse: |t| {
                absrp_jobs::land::land_value(t, "probe")
                    .map(|_| ())
                    .map_err(|e| e.message)
            },
            examples: &["land_example.toml"],
            extra: &[],
        },
        Job {
            heading: "## `absrp-sweep explore`",
            parse: |t| {
                absrp_sizing::explore::ExploreConfig::from_toml(t)
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            },
            examples: &["explore_43.toml"],
            extra: &["[maps]\ndir = \"maps\"\n"],
        },
        Job {
            heading: "## `absrp-map generate`",
            parse: |t| {
                absrp_propmap::MapConfig::from_toml(t)
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            },
            examples: &["maps.toml"],
            extra: &[],
        },
        Job {
            heading: "## `absrp-map droplet`",
            parse: |t| absrp_core::parse_toml::<absrp_jobs::droplet::DropletConfig>(t).map(|_| ()),
            examples: &["droplet_fig26.toml", "droplet_fig27.toml"],
            extra: &[],
        },
        Job {
            heading: "## `absrp-map kinetics ignition`",
            parse: |t| {
                absrp_core::parse_toml::<absrp_jobs::kinetics::IgnitionConfig>(t).map(|_| ())
            },
            examples: &["kinetics_fig22.toml"],
            extra: &[],
        },
        Job {
            heading: "## `absrp-map kinetics burn`",
            parse: |t| absrp_core::parse_toml::<absrp_jobs::kinetics::BurnConfig>(t).map(|_| ()),
            examples: &["kinetics_fig23.toml"],
            extra: &[],
        },
    ]
}

/// The keys serde names in its unknown-field refusal, if the message is one.
fn expected_keys(message: &str) -> Option<Vec<String>> {
    let at = message.find(&format!("unknown field `{PROBE}`"))?;
    let rest = &message[at..];
    if rest.contains("there are no fields") {
        return Some(Vec::new());
    }
    let rest = &rest[rest.find("expected")?..];
    Some(
        rest.split('`')
            .skip(1)
            .step_by(2)
            .map(str::to_string)
            .collect(),
    )
}

/// Paths (as key/index steps) to every table of `v`, arrays of tables element by element.
fn table_paths(v: &toml::Value, path: Vec<Step>, out: &mut Vec<Vec<Step>>) {
    match v {
        toml::Value::Table(t) => {
            out.push(path.clone());
            for (k, x) in t {
                let mut p = path.clone();
                p.push(Step::Key(k.clone()));
                table_paths(x, p, out);
            }
        }
        toml::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                let mut p = path.clone();
                p.push(Step::Index(i));
                table_paths(x, p, out);
            }
        }
        _ => {}
    }
}

#[derive(Clone, Debug)]
enum Step {
    Key(String),
    Index(usize),
}

fn at_mut<'a>(v: &'a mut toml::Value, path: &[Step]) -> &'a mut toml::Value {
    path.iter().fold(v, |v, s| match s {
        Step::Key(k) => &mut v.as_table_mut().unwrap()[k.as_str()],
        Step::Index(i) => &mut v.as_array_mut().unwrap()[*i],
    })
}

/// Every key written in a TOML tree (enum tags such as `kind` or `model` included, which
/// serde's key lists leave out).
fn written_keys(v: &toml::Value, out: &mut BTreeSet<String>) {
    match v {
        toml::Value::Table(t) => {
            for (k, x) in t {
                out.insert(k.clone());
                written_keys(x, out);
            }
        }
        toml::Value::Array(a) => a.iter().for_each(|x| written_keys(x, out)),
        _ => {}
    }
}

/// Every key the job's structs know at the tables its examples reach, and every key the
/// examples write.
fn struct_keys(job: &Job, root: &Path) -> (BTreeSet<String>, BTreeSet<String>) {
    let mut keys = BTreeSet::new();
    let mut written = BTreeSet::new();
    let mut texts: Vec<String> = job
        .examples
        .iter()
        .map(|f| std::fs::read_to_string(root.join("data/config").join(f)).unwrap())
        .collect();
    let n_examples = texts.len();
    texts.extend(job.extra.iter().map(|s| s.to_string()));
    for (i, text) in texts.iter().enumerate() {
        let value: toml::Value = toml::from_str(text).unwrap();
        written_keys(&value, &mut written);
        let mut paths = Vec::new();
        table_paths(&value, Vec::new(), &mut paths);
        let mut learned_root = false;
        for p in paths {
            let mut probed = value.clone();
            if let Some(t) = at_mut(&mut probed, &p).as_table_mut() {
                t.insert(PROBE.into(), toml::Value::Integer(0));
            }
            let text = toml::to_string(&probed).unwrap();
            let Err(e) = (job.parse)(&text) else {
                panic!(
                    "{}: an unknown key in table {p:?} was accepted",
                    job.heading
                );
            };
            match expected_keys(&e) {
                Some(k) => {
                    learned_root |= p.is_empty();
                    keys.extend(k);
                }
                // an inline value table (e.g. a `{ A = .., b = .. }` rate) that is a map
                // rather than a struct, or a refusal of another kind
                None => assert!(
                    !p.is_empty(),
                    "{}: root probe refused without a key list: {e}",
                    job.heading
                ),
            }
        }
        // an extra snippet is a fragment: its root may be refused for missing keys first
        assert!(
            learned_root || i >= n_examples,
            "{}: root keys not learned",
            job.heading
        );
    }
    (keys, written)
}

/// Rows of the tables of `sec` whose header's first column is `field`.
fn field_rows(sec: &str) -> Vec<&str> {
    let mut rows = Vec::new();
    let mut in_field_table = false;
    for line in sec.lines() {
        if !line.starts_with('|') {
            in_field_table = false;
            continue;
        }
        let first = line.split('|').nth(1).unwrap_or("").trim();
        if first == "field" {
            in_field_table = true;
        } else if in_field_table && line.starts_with("| `") {
            rows.push(line);
        }
    }
    rows
}

/// The section of the reference from `heading` to the next `## `.
fn section<'a>(doc: &'a str, heading: &str) -> Option<&'a str> {
    let start = doc.find(heading)?;
    let body = &doc[start + heading.len()..];
    let end = body.find("\n## ").unwrap_or(body.len());
    Some(&body[..end])
}

fn words(s: &str) -> impl Iterator<Item = &str> {
    s.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == '-'))
        .filter(|w| !w.is_empty())
}

/// Words inside the `code` spans of `text`.
fn code_words(text: &str) -> BTreeSet<String> {
    text.split('`')
        .skip(1)
        .step_by(2)
        .flat_map(words)
        .map(str::to_string)
        .collect()
}

#[test]
fn every_config_key_is_documented_and_every_documented_key_exists() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let doc = std::fs::read_to_string(root.join("docs/reference/config.md")).unwrap();
    let mut problems = Vec::new();
    for job in jobs() {
        let (keys, written) = struct_keys(&job, &root);
        let Some(sec) = section(&doc, job.heading) else {
            problems.push(format!("no section {}", job.heading));
            continue;
        };
        let documented = code_words(sec);
        for k in &keys {
            if !documented.contains(k) {
                problems.push(format!("{}: key `{k}` is not documented", job.heading));
            }
        }
        for row in field_rows(sec) {
            let first = row.split('|').nth(1).unwrap_or("");
            for w in code_words(first) {
                if !keys.contains(&w) && !written.contains(&w) {
                    problems.push(format!(
                        "{}: documented key `{w}` is not a config key",
                        job.heading
                    ));
                }
            }
        }
    }
    assert!(
        problems.is_empty(),
        "docs/reference/config.md and the config structs differ:\n{}",
        problems.join("\n")
    );
}

#[test]
fn the_probe_reads_serde_key_lists() {
    assert_eq!(
        expected_keys(&format!(
            "invalid config (line 1: `x`): unknown field `{PROBE}`, expected one of `a`, `b_c`"
        )),
        Some(vec!["a".to_string(), "b_c".to_string()])
    );
    assert_eq!(
        expected_keys(&format!("unknown field `{PROBE}`, expected `only`")),
        Some(vec!["only".to_string()])
    );
    assert_eq!(expected_keys("missing field `x`"), None);
}
