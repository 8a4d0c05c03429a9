//! End-to-end: `absrp-map droplet` on the bundled Fig 26/27 configs, and bad input.

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_absrp-map"))
}

fn data(name: &str) -> String {
    format!("{}/../../data/config/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn droplet_bundled_configs_write_csv_png() {
    let d = std::env::temp_dir().join(format!("absrp-droplet-e2e-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    for (cfg, stem, cases) in [
        ("droplet_fig26.toml", "fig26_burn_time_200kPa", 6),
        ("droplet_fig27.toml", "fig27_burn_time_pressure", 3),
    ] {
        let out = bin()
            .args(["droplet", "--config", &data(cfg), "--out"])
            .arg(&d)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{cfg}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(text.contains("residence time 2.86 ms"), "{text}");
        let csv = std::fs::read_to_string(d.join(format!("{stem}.csv"))).unwrap();
        let mut r = csv::Reader::from_reader(csv.as_bytes());
        let h = r.headers().unwrap().clone();
        let col = |n: &str| h.iter().position(|c| c == n).unwrap();
        let recs: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
        assert_eq!(recs.len(), cases * 10);
        // burn time grows with diameter within each case
        for c in 0..cases {
            let t: Vec<f64> = recs
                .iter()
                .filter(|x| x[col("case_index")].parse::<usize>().unwrap() == c)
                .map(|x| x[col("burn_time_ms")].parse().unwrap())
                .collect();
            assert!(t.windows(2).all(|w| w[1] > w[0]), "{t:?}");
        }
        let png = std::fs::read(d.join(format!("{stem}.png"))).unwrap();
        assert_eq!(&png[1..4], b"PNG");
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn droplet_bad_input_is_one_line() {
    let d = std::env::temp_dir().join(format!("absrp-droplet-bad-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let good = std::fs::read_to_string(data("droplet_fig27.toml")).unwrap();
    for (k, (bad, needle)) in [
        (
            good.replace("emissivity = 0.5", "emissivity = 1.5"),
            "emissivity",
        ),
        (good.replace("p_pa = 1000.0", "p_pa = -5.0"), "p_pa"),
        (good.replace("min_um = 10.0", "min_um = -1.0"), "diameters"),
        (
            good.replace("model = \"arrhenius\"", "model = \"magic\""),
            "magic",
        ),
        ("name = [".to_string(), "invalid"),
    ]
    .into_iter()
    .enumerate()
    {
        let p = d.join(format!("bad{k}.toml"));
        std::fs::write(&p, bad).unwrap();
        let out_dir = d.join(format!("out{k}"));
        let o = bin()
            .args(["droplet", "--config"])
            .arg(&p)
            .arg("--out")
            .arg(&out_dir)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{needle}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{needle} in {err}");
        assert!(!out_dir.exists());
    }
    let _ = std::fs::remove_dir_all(&d);
}
