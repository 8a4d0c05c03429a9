//! End-to-end: the output set of every job that owns its `--out` (fly, mc, sweep, explore, map
//! generation) is whole or absent. Killed once staged (before publishing) the old set stays
//! byte for byte; killed between the two renames of the non-Linux path `--out` is absent and
//! the next run puts a whole set there; of concurrent writers one publishes and the others are
//! refused up front (exit 2); a write that fails (a file-size limit; a full or read-only
//! filesystem where the test may mount one) ends the run with a one-line error and leaves the
//! old set; `verify` passes every published set and names an edited file; a directory of
//! someone else's files is never replaced.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn sweep_bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_absrp-sweep"))
}

fn map_bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_absrp-map"))
}

/// A job run as `bin ARGS --config CONFIG --out OUT`, variant B on the second config.
fn config_job(
    name: &'static str,
    bin: fn() -> Command,
    args: &'static [&'static str],
    configs: [PathBuf; 2],
) -> Job {
    Job {
        name,
        cmd: Box::new(move |out, b| {
            let mut c = bin();
            c.args(args)
                .arg("--config")
                .arg(&configs[b as usize])
                .arg("--out")
                .arg(out);
            c
        }),
    }
}

fn data(name: &str) -> String {
    format!("{}/../../data/config/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// The command writing variant B (else A) of a job into `out`.
type JobCommand = Box<dyn Fn(&Path, bool) -> Command>;

/// One job in two variants (A and B write different sets).
struct Job {
    name: &'static str,
    cmd: JobCommand,
}

fn jobs(d: &Path) -> Vec<Job> {
    let tiny_sweep =
        |seed: u64| common::tiny_table10_sweep().replace("seed = 3", &format!("seed = {seed}"));
    let explore = |seed: u64| {
        format!(
            "name = \"tiny explore\"\ninlet_area_m2 = 22.0\nfolds = 2\nseed = {seed}\n[levels]\n\
             of = [4.0, 12.0]\nexpansion_ratio = [5.0, 20.0]\nexit_area_m2 = [10.0]\n\
             pressure_ratio = [5.0, 40.0]\naltitude_km = [4.0, 14.0]\nspeed_m_s = [500.0, 1100.0]\n"
        )
    };
    let maps = |of: f64| {
        format!(
            "[grid]\nn_p_comb = 5\nn_p_exp = 5\nn_mdot = 5\n[propellant]\nof = [{of:.1}]\n\
             models = [\"cp\"]\n[output]\ndir = \"unused\"\nplots = false\n"
        )
    };
    let configs = d.join("configs");
    std::fs::create_dir_all(&configs).unwrap();
    let put = |name: &str, text: String| {
        let p = configs.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let sweeps = [
        put("sweep_a.toml", tiny_sweep(3)),
        put("sweep_b.toml", tiny_sweep(4)),
    ];
    let explores = [
        put("explore_a.toml", explore(7)),
        put("explore_b.toml", explore(8)),
    ];
    let map_cfgs = [put("maps_a.toml", maps(4.0)), put("maps_b.toml", maps(8.0))];
    let fly = std::fs::read_to_string(data("fly_rocket_only.toml")).unwrap();
    let flies = [
        put("fly_a.toml", fly.clone()),
        put("fly_b.toml", fly.replacen("name = \"", "name = \"b_", 1)),
    ];
    vec![
        config_job("fly", sweep_bin, &["fly"], flies),
        Job {
            name: "mc",
            cmd: Box::new(|out, b| {
                let mut c = sweep_bin();
                c.args([
                    "mc",
                    "--config",
                    &data("mc_rocket_only.toml"),
                    "--runs",
                    "3",
                ])
                .args(["--quiet", "--seed", if b { "2" } else { "1" }, "--out"])
                .arg(out);
                c
            }),
        },
        config_job("sweep", sweep_bin, &["run", "--quiet"], sweeps),
        config_job("explore", sweep_bin, &["explore", "--quiet"], explores),
        config_job("maps", map_bin, &["generate", "--quiet"], map_cfgs),
        config_job(
            "droplet",
            map_bin,
            &["droplet"],
            [data("droplet_fig26.toml"), data("droplet_fig27.toml")].map(PathBuf::from),
        ),
        Job {
            name: "kinetics",
            cmd: Box::new(|out, b| {
                let mut c = map_bin();
                c.args(["kinetics", "profile", "--p", "101325", "--cap", "0.01"])
                    .args(["--t-ox", if b { "2600" } else { "2500" }, "--out"])
                    .arg(out);
                c
            }),
        },
    ]
}

/// Every file under `dir` with its bytes.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut m = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                m.insert(
                    p.strip_prefix(dir).unwrap().to_path_buf(),
                    std::fs::read(&p).unwrap(),
                );
            }
        }
    }
    m
}

fn verify(dir: &Path) -> Output {
    sweep_bin().arg("verify").arg(dir).output().unwrap()
}

/// `cmd` run under a file-size limit of `blocks` (RLIMIT_FSIZE, `ulimit -f`) with SIGXFSZ
/// ignored: every write past the limit fails with EFBIG ("File too large"), as a full disk
/// fails the file being written. Needs no privilege.
fn with_file_size_limit(cmd: &Command, blocks: u32) -> Command {
    let mut c = Command::new("sh");
    c.arg("-c")
        .arg(format!(
            "ulimit -f {blocks}; trap '' XFSZ; exec \"$0\" \"$@\""
        ))
        .arg(cmd.get_program())
        .args(cmd.get_args());
    if let Some(d) = cmd.get_current_dir() {
        c.current_dir(d);
    }
    c
}

/// A failed write: exit 1, one line naming the file the run could not write.
fn assert_failed_write(o: &Output, what: &str, cause: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{what}: {err}");
    assert_eq!(err.trim().lines().count(), 1, "{what}: {err}");
    assert!(err.contains(cause) && err.contains('/'), "{what}: {err}");
}

fn run(job: &Job, out: &Path, b: bool, fault: Option<&str>) -> Output {
    let mut c = (job.cmd)(out, b);
    if let Some(f) = fault {
        c.env("ABSRP_FAULT_AT", f);
    }
    c.output().unwrap()
}

#[test]
fn every_job_set_is_whole_or_absent_under_kills_and_concurrent_writers() {
    let d = std::env::temp_dir().join(format!("absrp-outsets-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    for job in jobs(&d) {
        let what = job.name;
        let parent = d.join(what);
        std::fs::create_dir_all(&parent).unwrap();
        let out = parent.join("set");
        common::assert_success(&run(&job, &out, false, None));
        common::assert_success(&verify(&out));
        let a = snapshot(&out);
        assert!(a.contains_key(Path::new("manifest.json")), "{what}");

        // killed once staged: the old set, byte for byte
        let o = run(&job, &out, true, Some("staged"));
        assert!(!o.status.success(), "{what}: the fault must kill the run");
        assert_eq!(
            snapshot(&out),
            a,
            "{what}: the old set after a kill before publishing"
        );
        common::assert_success(&verify(&out));

        // a write that fails (a file-size limit of 1 KiB, as a full disk): exit 1 naming the
        // file, the old set byte for byte, nothing left beside it
        let o = with_file_size_limit(&(job.cmd)(&out, true), 2)
            .output()
            .unwrap();
        assert_failed_write(&o, what, "File too large");
        assert_eq!(
            snapshot(&out),
            a,
            "{what}: the old set after a failed write"
        );
        assert_eq!(common::file_names(&parent), ["set"], "{what}: leftovers");

        // killed between the renames: absent, never mixed
        let o = run(&job, &out, true, Some("aside"));
        assert!(!o.status.success(), "{what}");
        assert!(!out.exists(), "{what}: --out is absent between the renames");

        // the next run publishes a whole set and clears what the killed runs left
        common::assert_success(&run(&job, &out, true, None));
        common::assert_success(&verify(&out));
        let b = snapshot(&out);
        assert_ne!(b, a, "{what}: variant B writes another set");
        assert_eq!(common::file_names(&parent), ["set"], "{what}: leftovers");

        // concurrent writers into a fresh --out: one publishes, the others are refused
        let race = parent.join("race");
        let children: Vec<_> = [false, true, false]
            .into_iter()
            .map(|v| {
                (job.cmd)(&race, v)
                    .stdout(Stdio::null())
                    .stderr(Stdio::piped())
                    .spawn()
                    .unwrap()
            })
            .collect();
        let outs: Vec<Output> = children
            .into_iter()
            .map(|c| c.wait_with_output().unwrap())
            .collect();
        assert!(
            outs.iter().any(|o| o.status.success()),
            "{what}: no writer won"
        );
        for o in outs.iter().filter(|o| !o.status.success()) {
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{what}: {err}");
            assert!(err.contains("another run"), "{what}: {err}");
        }
        common::assert_success(&verify(&race));
        let got = snapshot(&race);
        // the set of A or of B (outputs that name their directory aside)
        let m = |s: &BTreeMap<PathBuf, Vec<u8>>| s[Path::new("manifest.json")].clone();
        if what != "maps" && what != "fly" {
            assert!(m(&got) == m(&a) || m(&got) == m(&b), "{what}: a mixed set");
        }

        // an edited file is named; a directory of other files is not replaced
        let (name, _) = b
            .iter()
            .find(|(p, _)| p.as_path() != Path::new("manifest.json"))
            .unwrap();
        let p = out.join(name);
        let mut bytes = std::fs::read(&p).unwrap();
        bytes[0] ^= 1;
        std::fs::write(&p, &bytes).unwrap();
        let o = verify(&out);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{what}: {err}");
        assert!(err.contains(&name.display().to_string()), "{what}: {err}");
        let theirs = parent.join("theirs");
        std::fs::create_dir_all(&theirs).unwrap();
        std::fs::write(theirs.join("notes.txt"), "keep").unwrap();
        let o = run(&job, &theirs, false, None);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{what}: {err}");
        assert!(err.contains("not an output set"), "{what}: {err}");
        assert_eq!(common::file_names(&theirs), ["notes.txt"], "{what}");
    }
    std::fs::remove_dir_all(&d).unwrap();
}

/// A shard killed after its run, re-run with another seed and killed before publishing, keeps
/// the first run's files (its shard.json cannot describe data of another run), and `merge`
/// refuses a shard whose data was edited after its run.
#[test]
fn shards_are_sets_and_merge_checks_their_data() {
    let d = std::env::temp_dir().join(format!("absrp-outsets-shards-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let mc = |out: &Path, shard: &str, seed: &str, fault: Option<&str>| {
        let mut c = sweep_bin();
        c.args([
            "mc",
            "--config",
            &data("mc_rocket_only.toml"),
            "--runs",
            "4",
        ])
        .args(["--quiet", "--seed", seed, "--shard", shard, "--out"])
        .arg(out);
        if let Some(f) = fault {
            c.env("ABSRP_FAULT_AT", f);
        }
        c.output().unwrap()
    };
    let s1 = d.join("s1");
    let s2 = d.join("s2");
    common::assert_success(&mc(&s1, "1/2", "1", None));
    common::assert_success(&mc(&s2, "2/2", "1", None));
    let before = snapshot(&s1);
    assert!(!mc(&s1, "1/2", "9", Some("staged")).status.success());
    assert_eq!(snapshot(&s1), before);
    let merge = |out: &Path| {
        sweep_bin()
            .arg("merge")
            .arg(&s1)
            .arg(&s2)
            .arg("--out")
            .arg(out)
            .output()
            .unwrap()
    };
    common::assert_success(&merge(&d.join("merged")));
    common::assert_success(&verify(&d.join("merged")));
    // a run's propellant edited in the shard's data
    let csv = s2.join("runs.csv");
    let text = std::fs::read_to_string(&csv).unwrap();
    let edited = text.replacen(",1", ",-5", 1);
    assert_ne!(edited, text);
    std::fs::write(&csv, edited).unwrap();
    let out = d.join("refused");
    let o = merge(&out);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("runs.csv") && err.contains("changed"), "{err}");
    assert!(!out.exists(), "nothing merged");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn resume_skips_only_a_verified_set_of_the_same_job() {
    let d = std::env::temp_dir().join(format!("absrp-outsets-resume-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let mc = |out: &Path, shard: &str, seed: &str| {
        let o = sweep_bin()
            .args([
                "mc",
                "--config",
                &data("mc_rocket_only.toml"),
                "--runs",
                "4",
            ])
            .args([
                "--quiet", "--resume", "--seed", seed, "--shard", shard, "--out",
            ])
            .arg(out)
            .output()
            .unwrap();
        common::assert_success(&o);
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let s1 = d.join("s1");
    let first = mc(&s1, "1/2", "1");
    assert!(first.contains("shard 1/2: 2 of 4 runs"), "{first}");
    let before = snapshot(&s1);
    // the same job, inputs, seed and shard: nothing run, nothing touched
    let again = mc(&s1, "1/2", "1");
    assert!(again.contains("nothing to do (--resume)"), "{again}");
    assert_eq!(snapshot(&s1), before);
    // another seed, or another shard, is another job: it runs and replaces the set
    let reseeded = mc(&s1, "1/2", "2");
    assert!(reseeded.contains("shard 1/2: 2 of 4 runs"), "{reseeded}");
    assert_ne!(snapshot(&s1), before);
    let other = mc(&s1, "2/2", "2");
    assert!(other.contains("shard 2/2"), "{other}");
    // a damaged set is run again and comes out whole
    std::fs::write(s1.join("runs.csv"), "edited").unwrap();
    let repaired = mc(&s1, "2/2", "2");
    assert!(repaired.contains("shard 2/2: 2 of 4 runs"), "{repaired}");
    common::assert_success(&verify(&s1));
    std::fs::remove_dir_all(&d).unwrap();
}

/// A tmpfs mounted for one test, unmounted when dropped. None where mounting is not
/// permitted (no root or no CAP_SYS_ADMIN): the test then says so and checks nothing more.
struct Tmpfs(PathBuf);

impl Tmpfs {
    fn mount(dir: &Path, size: &str) -> Option<Self> {
        std::fs::create_dir_all(dir).unwrap();
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(dir)
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        ok.then(|| Self(dir.to_path_buf()))
    }

    fn remount_read_only(&self) {
        let s = Command::new("mount")
            .args(["-o", "remount,ro"])
            .arg(&self.0)
            .status()
            .unwrap();
        assert!(s.success(), "remount read-only");
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg("-l").arg(&self.0).status();
        let _ = std::fs::remove_dir(&self.0);
    }
}

/// On a filesystem that is really full (a 16 KiB tmpfs) a job ends with exit 1 naming the
/// file it could not write and leaves nothing there; on one that is read-only it is refused
/// up front (exit 2) and the set already there stays byte for byte. Needs permission to
/// mount a tmpfs (root in a container with CAP_SYS_ADMIN, as CI has); elsewhere it says so
/// and passes without checking.
#[test]
fn full_and_read_only_filesystems_end_cleanly() {
    let d = std::env::temp_dir().join(format!("absrp-fs-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let Some(probe) = Tmpfs::mount(&d.join("probe"), "16k") else {
        eprintln!("cannot mount a tmpfs here: full and read-only filesystems not checked");
        std::fs::remove_dir_all(&d).unwrap();
        return;
    };
    drop(probe);
    for job in jobs(&d)
        .into_iter()
        .filter(|j| ["fly", "mc", "maps", "droplet"].contains(&j.name))
    {
        let what = job.name;
        // full: nothing can be published, nothing is left
        let full = Tmpfs::mount(&d.join(format!("{what}-full")), "16k").unwrap();
        let o = run(&job, &full.0.join("set"), false, None);
        assert_failed_write(&o, what, "No space left on device");
        assert!(
            common::file_names(&full.0).is_empty(),
            "{what}: left {:?} on the full filesystem",
            common::file_names(&full.0)
        );
        drop(full);
        // read-only: refused before the work, the set there untouched
        let ro = Tmpfs::mount(&d.join(format!("{what}-ro")), "64m").unwrap();
        let out = ro.0.join("set");
        common::assert_success(&run(&job, &out, false, None));
        let a = snapshot(&out);
        ro.remount_read_only();
        let o = run(&job, &out, true, None);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{what}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{what}: {err}");
        assert!(err.contains("Read-only file system"), "{what}: {err}");
        assert_eq!(
            snapshot(&out),
            a,
            "{what}: the set on a read-only filesystem"
        );
        common::assert_success(&verify(&out));
        drop(ro);
    }
    std::fs::remove_dir_all(&d).unwrap();
}
