//! Map validation: node values equal direct thermo calls, mid-cell interpolation error,
//! the thesis's trends (Fig 21, Fig 29, §2.7), the inverted table, and the file format.

use absrp_propmap::*;
use absrp_thermo::{CombustionModel, Expansion, Propellant, Rocket, ThermoDb, G0_M_S2};
use std::sync::OnceLock;

/// The default grid at O/F 4, all three models (generated once for all tests).
fn default_of4() -> &'static (ThermoDb, MapConfig, Vec<PropMap>) {
    static M: OnceLock<(ThermoDb, MapConfig, Vec<PropMap>)> = OnceLock::new();
    M.get_or_init(|| {
        let db = ThermoDb::embedded();
        let mut cfg = MapConfig::default();
        cfg.propellant.of = vec![4.0];
        let maps = generate(&db, &cfg, &|_, _| {}).unwrap();
        (db, cfg, maps)
    })
}

fn map(model: MapModel) -> &'static PropMap {
    default_of4().2.iter().find(|m| m.model() == model).unwrap()
}

/// Direct rocket calculation at the map's inputs.
fn direct(model: CombustionModel, pc: f64, pe: f64) -> Option<(f64, f64)> {
    let (db, cfg, _) = default_of4();
    let t = cfg.temperature.t_k(pc);
    let p = Propellant::magnesium(
        db,
        cfg.propellant.fuel_phase,
        t,
        cfg.propellant.oxidizer,
        t,
        4.0,
    )
    .ok()?;
    let r = p.reactants(db).ok()?;
    let rocket = Rocket::new(db, &r).ok()?;
    let ch = rocket.chamber(&r, pc, model, None).ok()?;
    let th = rocket.throat(&r.b0_mol_kg, &ch, Expansion::Shifting).ok()?;
    if pe > th.state.p_pa {
        return None;
    }
    let st = rocket
        .expand(&r.b0_mol_kg, &ch, pe, Expansion::Shifting, Some(&th.state))
        .ok()?;
    let u = (2.0 * (ch.props.h_j_kg - st.props.h_j_kg)).sqrt();
    Some((u / G0_M_S2, st.props.rho_kg_m3 * u))
}

#[test]
fn default_grid_has_no_failures_and_full_inversion() {
    for m in &default_of4().2 {
        let s = &m.header.stats;
        assert_eq!(s.failures, 0, "{:?}: {:?}", m.model(), s.failure_examples);
        assert_eq!(s.roundtrip_uncovered, 0);
        // thesis Fig 38 check, measured: max 1.4e-2, rms < 1e-3 in P_exp; < 6e-3 in mdot/A
        assert!(
            s.roundtrip_p_exp_max_rel < 2e-2 && s.roundtrip_p_exp_rms_rel < 2e-3,
            "{s:?}"
        );
        assert!(s.roundtrip_mdot_max_rel < 1e-2, "{s:?}");
    }
}

/// At grid nodes the map holds exactly what the thermo crate computes for the same inputs
/// (to the equilibrium solver's convergence, 1e-9).
#[test]
fn val_nodes_equal_direct_calls() {
    let m = map(MapModel::Cp);
    let (ax, rx) = (m.header.p_comb_axis, m.header.p_exp_ratio_axis);
    for &i in &[0, 17, 40, ax.n - 1] {
        for &j in &[0, 20, rx.n - 2] {
            let pc = ax.value_at(i);
            let pe = m.p_ref_pa[i] * rx.value_at(j);
            let (isp, flux) = direct(CombustionModel::Cp, pc, pe).unwrap();
            let v = m.isp_s[i * rx.n + j];
            assert!(
                (v / isp - 1.0).abs() < 1e-9,
                "node ({i},{j}): map {v} direct {isp}"
            );
            assert!((m.mdot_per_area[i * rx.n + j] / flux - 1.0).abs() < 1e-9);
            // and the lookup at the node returns it
            assert!((m.isp_s(pc, pe).unwrap() / isp - 1.0).abs() < 1e-9);
        }
    }
}

/// Mid-cell interpolation error against direct calls over a seeded random sample
/// (issue target: < 1 % in I_SP where I_SP > 20 s).
#[test]
fn val_midcell_interpolation_error() {
    let m = map(MapModel::Cp);
    let (lo, hi) = m.p_comb_range_pa();
    let mut rng = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        (rng >> 11) as f64 / (1u64 << 53) as f64
    };
    let (mut worst, mut sum, mut n) = (0.0f64, 0.0, 0);
    for _ in 0..200 {
        let pc = (lo.ln() + (hi.ln() - lo.ln()) * next()).exp();
        let pt = m.p_throat_pa(pc).unwrap();
        let pe = pt * (1e-4f64).powf(next());
        let Ok(v) = m.isp_s(pc, pe) else { continue };
        let Some((isp, _)) = direct(CombustionModel::Cp, pc, pe) else {
            continue;
        };
        if isp > 20.0 {
            let e = (v / isp - 1.0).abs();
            worst = worst.max(e);
            sum += e;
            n += 1;
        }
    }
    println!(
        "mid-cell I_SP interpolation: {n} samples, max {:.3e}, mean {:.3e}",
        worst,
        sum / n as f64
    );
    assert!(n > 150);
    assert!(worst < 0.01, "max interpolation error {worst}");
}

/// Thesis Fig 21 at the Mach 4 point (post-shock CO2 3.96 kPa, 751 K, 174 m/s; stagnated, then
/// compressed by PR), expanded to the post-shock pressure. Thesis: almost no I_SP below
/// PR ≈ 5, 120–160 s for PR ≥ 10, diminishing returns above 10 (+40 % for 10→100).
/// Measured on the CP map (reactants at Eq 27's temperature): subsonic below PR 1.5, 77 s at
/// PR 2, 136 s at 10, 205 s at 100 (+50 %); the thesis's levels are 10–20 % lower at high PR.
#[test]
fn val_thesis_fig21_trends() {
    let m = map(MapModel::Cp);
    let a = (1.3f64 * 188.92 * 751.0).sqrt();
    let mach = 174.0 / a;
    let p_stag = 3960.0 * (1.0 + 0.15 * mach * mach).powf(1.3 / 0.3); // Eq 40
    let isp = |pr: f64| m.isp_s(p_stag * pr, 3960.0).ok();
    assert!(
        isp(1.0).is_none() && isp(1.5).is_none(),
        "no supersonic solution at PR <= 1.5"
    );
    let mut last = 0.0;
    for pr in [2.0, 3.0, 5.0, 10.0, 20.0, 50.0, 100.0] {
        let v = isp(pr).unwrap();
        assert!(v > last, "I_SP grows with PR");
        last = v;
    }
    let (i10, i100) = (isp(10.0).unwrap(), isp(100.0).unwrap());
    assert!((110.0..=170.0).contains(&i10), "PR 10: {i10}");
    assert!(
        (i100 - i10) / i10 < 0.6,
        "diminishing returns: {i10} -> {i100}"
    );
    assert!(
        (i10 - isp(2.0).unwrap()) > (i100 - i10) / 2.0,
        "most of the gain comes before PR 10"
    );
}

/// Thesis §2.7: realistic I_SP 120–160 s and I_SP,eff 600–800 s at O/F 4 (mean model at
/// P_comb 50–400 kPa, expanded 10–30x).
#[test]
fn val_thesis_realistic_isp() {
    let m = map(MapModel::Mean);
    for pc in [5e4, 1e5, 2e5, 4e5] {
        let v = m.isp_s(pc, pc / 10.0).unwrap();
        // measured 150.5-158.9 s
        assert!((120.0..=160.0).contains(&v), "pc {pc}: {v}");
        assert!((600.0..=800.0).contains(&(5.0 * v)), "I_SP,eff {}", 5.0 * v);
    }
}

/// Thesis Fig 29: constant volume gives more I_SP and ṁ/A than constant pressure at low
/// pressure ratio; the two converge as the ratio and the absolute pressure grow.
#[test]
fn val_cv_above_cp_converging() {
    let (cp, cv) = (map(MapModel::Cp), map(MapModel::Cv));
    let mut prev_low = f64::INFINITY;
    for pc in [1e3, 1e4, 1e5, 1e6] {
        let low = cv.isp_s(pc, pc / 3.0).unwrap() / cp.isp_s(pc, pc / 3.0).unwrap();
        let high = cv.isp_s(pc, pc / 1000.0).unwrap() / cp.isp_s(pc, pc / 1000.0).unwrap();
        assert!(
            low > 1.1 && high > 1.0 && high < low,
            "pc {pc}: {low} {high}"
        );
        assert!(low < prev_low, "converging with pressure");
        prev_low = low;
        assert!(cv.mdot_per_area_choke(pc).unwrap() > cp.mdot_per_area_choke(pc).unwrap());
    }
    // the mean lies between
    let mean = map(MapModel::Mean);
    let (a, b, c) = (
        cp.isp_s(1e5, 2e3).unwrap(),
        cv.isp_s(1e5, 2e3).unwrap(),
        mean.isp_s(1e5, 2e3).unwrap(),
    );
    // equal at the mean map's nodes; between nodes the three grids interpolate differently
    assert!((c - 0.5 * (a + b)).abs() < 5e-3 * c, "{a} {b} {c}");
}

/// The inverted table: P_exp(P_comb, ṁ/A) reproduces the forward table, and is monotonic.
#[test]
fn inverse_consistent_with_forward() {
    for model in [MapModel::Cp, MapModel::Cv, MapModel::Mean] {
        let m = map(model);
        for pc in [2e3, 3.3e4, 7.7e5] {
            let choke = m.mdot_per_area_choke(pc).unwrap();
            let mut last = f64::INFINITY;
            for k in 1..40 {
                let f = choke * (0.999f64).powi(k * k);
                let Ok(pe) = m.p_exp_pa(pc, f) else { continue };
                assert!(pe < last, "P_exp falls as the flux falls");
                last = pe;
                let f2 = m.mdot_per_area(pc, pe).unwrap();
                // measured worst 1.2 % (mean model between P_comb rows)
                assert!(
                    (f2 / f - 1.0).abs() < 0.02,
                    "{model:?} pc {pc}: {f} -> {pe} -> {f2}"
                );
            }
        }
        assert!(
            m.p_exp_pa(1e5, 2.0 * m.mdot_per_area_choke(1e5).unwrap())
                .is_err(),
            "above choke"
        );
    }
}

#[test]
fn out_of_range_policy() {
    let m = map(MapModel::Cp);
    assert!(matches!(
        m.isp_s(10.0, 1.0),
        Err(PropMapError::OutOfRange { .. })
    ));
    let l = m.isp_with(10.0, 1.0, OutOfRange::Clamp).unwrap();
    assert!(l.clamped && l.value > 0.0);
    // P_exp above the throat = subsonic: refused
    let pt = m.p_throat_pa(1e5).unwrap();
    assert!(m.isp_s(1e5, 1.01 * pt).is_err());
    let l = m.isp_with(1e5, 1e5 * 0.99, OutOfRange::Clamp).unwrap();
    assert!(l.clamped);
    assert!(!m.isp_with(1e5, 1e3, OutOfRange::Clamp).unwrap().clamped);
    assert!(m.isp_s(f64::NAN, 1e3).is_err());
}

#[test]
fn file_roundtrip_and_corruption() {
    let m = map(MapModel::Mean);
    let dir = std::env::temp_dir().join(format!("absrp-propmap-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let path = dir.join("m.map");
    m.save_as(&path, false).unwrap();
    assert!(
        matches!(m.save_as(&path, false), Err(PropMapError::Exists(_))),
        "refuses to overwrite"
    );
    m.save_as(&path, true).unwrap();
    let back = PropMap::open(&path).unwrap();
    assert!(back == *m, "map read back differs from the map written");
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name() != "m.map")
        .collect();
    assert!(
        leftovers.is_empty(),
        "no temporary files left: {leftovers:?}"
    );
    let bytes = std::fs::read(&path).unwrap();
    // flip one payload byte: checksum error
    let mut b = bytes.clone();
    let k = b.len() - 100;
    b[k] ^= 0x40;
    let e = PropMap::from_bytes(&b, "x").unwrap_err().to_string();
    assert!(e.contains("checksum"), "{e}");
    // truncation, bad magic, version
    assert!(PropMap::from_bytes(&bytes[..bytes.len() - 7], "x").is_err());
    let mut b = bytes.clone();
    b[0] = b'X';
    assert!(PropMap::from_bytes(&b, "x")
        .unwrap_err()
        .to_string()
        .contains("magic"));
    let mut b = bytes.clone();
    b[8] = 9;
    assert!(PropMap::from_bytes(&b, "x")
        .unwrap_err()
        .to_string()
        .contains("version 9"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Tables a valid checksum cannot vouch for: every inverted expansion pressure 1e-300 Pa (a
/// design used to "land" on it), I_SP 1e300 s, a chamber at 1e-300 K. Each is refused with its
/// array and range named, and the map as generated lies inside every range.
#[test]
fn absurd_tables_are_refused_with_their_array() {
    let m = map(MapModel::Mean);
    let t = m.tables();
    for (k, (lo, hi)) in absrp_propmap::map::PHYSICAL_RANGE.iter().enumerate() {
        assert!(
            t[k].iter()
                .filter(|v| v.is_finite())
                .all(|v| (lo..=hi).contains(&v)),
            "generated {} outside {lo}..={hi}",
            absrp_propmap::map::ARRAYS[k].0
        );
    }
    for (name, value) in [
        ("p_exp_inv_pa", 1e-300),
        ("isp_s", 1e300),
        ("t_chamber_k", 1e-300),
    ] {
        let k = absrp_propmap::map::ARRAYS
            .iter()
            .position(|a| a.0 == name)
            .unwrap();
        let mut tables: [Vec<f64>; 9] = std::array::from_fn(|i| t[i].to_vec());
        for v in tables[k].iter_mut().filter(|v| v.is_finite()) {
            *v = value;
        }
        let e = PropMap::from_tables(m.header.clone(), tables)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(name) && e.contains("physical range"),
            "{name}: {e}"
        );
    }
}

/// A header re-sealed with a valid checksum whose arrays overlap (every offset 0, as a
/// hand-edited file had) or leave payload unread is refused, naming the array.
#[test]
fn overlapping_or_gapped_arrays_are_refused() {
    let m = map(MapModel::Mean);
    let bytes = m.to_bytes().unwrap();
    let reseal = |edit: &dyn Fn(&mut serde_json::Value)| {
        let hlen = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
        let mut header: serde_json::Value = serde_json::from_slice(&bytes[16..16 + hlen]).unwrap();
        edit(&mut header);
        let h = serde_json::to_vec(&header).unwrap();
        let payload = &bytes[16 + hlen + 8..bytes.len() - 4];
        let mut out = bytes[..12].to_vec();
        out.extend_from_slice(&(h.len() as u32).to_le_bytes());
        out.extend_from_slice(&h);
        out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        out.extend_from_slice(payload);
        let mut c = crc32fast::Hasher::new();
        c.update(&h);
        c.update(payload);
        out.extend_from_slice(&c.finalize().to_le_bytes());
        out
    };
    // unchanged, the re-sealed map reads back
    assert!(PropMap::from_bytes(&reseal(&|_| {}), "x").is_ok());
    let zero = reseal(&|h| {
        for a in h["arrays"].as_array_mut().unwrap() {
            a["offset"] = 0.into();
        }
    });
    let e = PropMap::from_bytes(&zero, "x").unwrap_err().to_string();
    assert!(e.contains("p_chamber_pa starts at value 0"), "{e}");
    // the last array one row short: values left over
    let short = reseal(&|h| {
        let a = h["arrays"].as_array_mut().unwrap().last_mut().unwrap();
        let rows = a["shape"][0].as_u64().unwrap();
        a["shape"][0] = (rows - 1).into();
    });
    let e = PropMap::from_bytes(&short, "x").unwrap_err().to_string();
    assert!(e.contains("the arrays hold"), "{e}");
}

/// docs/map-format.md's Python reader (numpy) reads a map; skipped cleanly without Python.
#[test]
fn python_reader_snippet() {
    let ok = std::process::Command::new("python3")
        .args(["-c", "import numpy"])
        .output()
        .map(|o| o.status.success());
    if !matches!(ok, Ok(true)) {
        println!("skipped: python3 with numpy not available");
        return;
    }
    let m = map(MapModel::Cp);
    let dir = std::env::temp_dir().join(format!("absrp-propmap-py-{}", std::process::id()));
    let path = dir.join("m.map");
    m.save_as(&path, true).unwrap();
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/read_map.py");
    let out = std::process::Command::new("python3")
        .args([script, path.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let isp00: f64 = text
        .lines()
        .find_map(|l| l.strip_prefix("isp_s[0,0] = "))
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    assert_eq!(isp00, m.isp_s[0]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn config_validation_names_the_field() {
    let bad = [
        ("[grid]\nn_p_comb = 1\n", "grid.n_p_comb"),
        ("[grid]\np_comb_min_pa = -5.0\n", "grid.p_comb_min_pa"),
        ("[propellant]\nof = [0.1]\n", "propellant.of"),
        ("[propellant]\nmodels = []\n", "propellant.models"),
        ("[grid]\np_exp_ratio_min = 2.0\n", "grid.p_exp_ratio_min"),
        ("[grid\n", "malformed TOML"),
        ("[grid]\nbogus = 1\n", "bogus"),
    ];
    for (text, needle) in bad {
        let e = MapConfig::from_toml(text).unwrap_err().to_string();
        assert!(e.contains(needle), "{text:?}: {e}");
    }
    // the bundled config is the built-in default
    let bundled = MapConfig::from_toml(include_str!("../../../data/config/maps.toml")).unwrap();
    assert_eq!(bundled, MapConfig::default());
}
