//! Hostile map files for `hostile_inputs`: valid checksums around impossible headers and
//! tables, truncations and bit flips.

use super::{data, Case, MAP, SWEEP};
use std::path::Path;
use std::process::Command;

/// A small real map file (8 × 8 × 8, O/F 4, mean model), generated once.
fn small_map(dir: &Path) -> Vec<u8> {
    let cfg = dir.join("small_maps.toml");
    std::fs::write(
        &cfg,
        "[grid]\np_comb_min_pa = 1e4\np_comb_max_pa = 1e6\nn_p_comb = 8\np_exp_ratio_min = 1e-3\n\
         n_p_exp = 8\nn_mdot = 8\n[propellant]\nof = [4.0]\nmodels = [\"mean\"]\n\
         [output]\ndir = \"x\"\nplots = false\n",
    )
    .unwrap();
    let out = dir.join("small_maps");
    let st = Command::new(MAP)
        .args(["generate", "--quiet", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let f = std::fs::read_dir(&out)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .find(|p| p.extension().is_some_and(|x| x == "map"))
        .expect("a map file");
    std::fs::read(f).unwrap()
}

/// The map with its JSON header edited by `edit` and the checksum recomputed.
fn resealed(map: &[u8], edit: impl Fn(&mut serde_json::Value)) -> Vec<u8> {
    let hlen = u32::from_le_bytes(map[12..16].try_into().unwrap()) as usize;
    let mut h: serde_json::Value = serde_json::from_slice(&map[16..16 + hlen]).unwrap();
    edit(&mut h);
    let payload = &map[16 + hlen + 8..map.len() - 4];
    resealed_parts(&serde_json::to_vec(&h).unwrap(), payload)
}

fn resealed_parts(header: &[u8], payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    out.extend_from_slice(b"ABSRPMAP");
    out.extend_from_slice(&1u32.to_le_bytes());
    out.extend_from_slice(&(header.len() as u32).to_le_bytes());
    out.extend_from_slice(header);
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(payload);
    let mut c = crc32fast::Hasher::new();
    c.update(header);
    c.update(payload);
    out.extend_from_slice(&c.finalize().to_le_bytes());
    out
}

/// The map with the f64 at `index` of array `name` replaced (checksum recomputed).
fn with_table_value(map: &[u8], name: &str, index: usize, value: f64) -> Vec<u8> {
    let hlen = u32::from_le_bytes(map[12..16].try_into().unwrap()) as usize;
    let h: serde_json::Value = serde_json::from_slice(&map[16..16 + hlen]).unwrap();
    let a = h["arrays"]
        .as_array()
        .unwrap()
        .iter()
        .find(|a| a["name"] == name)
        .unwrap();
    let off = a["offset"].as_u64().unwrap() as usize + index;
    let mut payload = map[16 + hlen + 8..map.len() - 4].to_vec();
    payload[8 * off..8 * off + 8].copy_from_slice(&value.to_le_bytes());
    resealed_parts(&map[16..16 + hlen], &payload)
}

/// An edit of a map's JSON header.
type HeaderEdit = Box<dyn Fn(&mut serde_json::Value)>;

pub(crate) fn map_cases(dir: &Path, out: &mut Vec<Case>) {
    let map = small_map(dir);
    let mut bad: Vec<(String, Vec<u8>)> = vec![
        ("truncated to 20 bytes".into(), map[..20].to_vec()),
        (
            "truncated by one byte".into(),
            map[..map.len() - 1].to_vec(),
        ),
        ("empty".into(), Vec::new()),
        ("not a map".into(), b"name = \"x\"\n".to_vec()),
    ];
    for k in [9usize, 30, map.len() / 2, map.len() - 2] {
        let mut m = map.clone();
        m[k] ^= 0x10;
        bad.push((format!("bit flip at byte {k}"), m));
    }
    let header_edits: Vec<(&str, HeaderEdit)> = vec![
        (
            "kind staging_map",
            Box::new(|h| h["kind"] = "staging_map".into()),
        ),
        ("negative O/F", Box::new(|h| h["of_ratio"] = (-4.0).into())),
        ("O/F 0", Box::new(|h| h["of_ratio"] = 0.0.into())),
        (
            "O/F not the config's",
            Box::new(|h| h["of_ratio"] = 6.0.into()),
        ),
        (
            "zero P_comb step",
            Box::new(|h| h["p_comb_axis"]["step"] = 0.0.into()),
        ),
        (
            "negative P_comb step",
            Box::new(|h| h["p_comb_axis"]["step"] = (-0.5).into()),
        ),
        (
            "one-node axis",
            Box::new(|h| h["p_exp_ratio_axis"]["n"] = 1.into()),
        ),
        (
            "huge axis",
            Box::new(|h| h["p_comb_axis"]["n"] = 1_000_000_000u64.into()),
        ),
        (
            "model not the config's",
            Box::new(|h| h["model"] = "cp".into()),
        ),
        ("unknown header key", Box::new(|h| h["extra"] = 1.into())),
        (
            "format version 7 in the header",
            Box::new(|h| h["format_version"] = 7.into()),
        ),
        (
            "array renamed",
            Box::new(|h| h["arrays"][5]["name"] = "thrust".into()),
        ),
        (
            "array offset past the payload",
            Box::new(|h| h["arrays"][8]["offset"] = 1_000_000.into()),
        ),
        (
            "config grid disagrees",
            Box::new(|h| h["config"]["grid"]["n_p_comb"] = 9.into()),
        ),
    ];
    for (label, edit) in &header_edits {
        bad.push((format!("valid checksum, {label}"), resealed(&map, edit)));
    }
    for (array, value) in [
        ("isp_s", -250.0),
        ("isp_s", f64::INFINITY),
        ("mdot_per_area", -1.0),
        ("p_exp_inv_pa", 0.0),
    ] {
        bad.push((
            format!("valid checksum, {array} = {value}"),
            with_table_value(&map, array, 3, value),
        ));
    }
    let fly = data("config/fly_absrp_only.toml").display().to_string();
    for (label, bytes) in bad {
        for (bin, args) in [
            (MAP, vec!["inspect", "{dir}/bad.map"]),
            (
                SWEEP,
                vec![
                    "fly",
                    "--config",
                    fly.as_str(),
                    "--map",
                    "{dir}/bad.map",
                    "--out",
                    "{out}",
                ],
            ),
        ] {
            out.push(Case {
                label: format!("map {label}: {}", args[0]),
                bin,
                args: args.iter().map(|s| s.to_string()).collect(),
                config: None,
                files: vec![("bad.map".into(), bytes.clone())],
                expect: 2,
            });
        }
    }
}
