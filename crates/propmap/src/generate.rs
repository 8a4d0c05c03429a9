//! Map generation (thesis §2.6, §3.3.4.2): for each O/F and combustion-pressure node, the
//! chamber (reactants at T_comb from the P–T relation, Eq 27), the throat as the maximum of
//! ṁ/A (choke identification), and shifting-equilibrium expansions to every P_exp on the
//! supersonic branch; then the inverted table P_exp(P_comb, ṁ/A) and its round-trip check.

use crate::axis::{flux_coordinate, FluxAxis, LogAxis};

use crate::config::{MapConfig, MapModel};
use crate::error::Result;
use crate::format::{FORMAT_NAME, FORMAT_VERSION};
use crate::map::{ArrayDesc, AxisUnits, MapHeader, MapStats, OutOfRange, PropMap, ARRAYS};
use absrp_thermo::{
    CombustionModel, EquilibriumState, Expansion, Propellant, Reactants, Rocket, ThermoDb,
    ThermoError, G0_M_S2,
};
use rayon::prelude::*;

/// Forward-table row of one model at one combustion pressure.
#[derive(Debug, Clone)]
struct Row {
    p_ref: f64,
    p_chamber: f64,
    t_chamber: f64,
    t_react: f64,
    choke: f64,
    isp: Vec<f64>,
    flux: Vec<f64>,
    points: usize,
    failures: usize,
    messages: Vec<String>,
}

impl Row {
    fn failed(n: usize, t_react: f64, msg: String) -> Self {
        Row {
            p_ref: f64::NAN,
            p_chamber: f64::NAN,
            t_chamber: f64::NAN,
            t_react,
            choke: f64::NAN,
            isp: vec![f64::NAN; n],
            flux: vec![f64::NAN; n],
            points: 0,
            failures: n,
            messages: vec![msg],
        }
    }
}

/// Chamber and throat of one model at one row.
struct Engine {
    chamber: EquilibriumState,
    throat: EquilibriumState,
    u_throat: f64,
    choke: f64,
}

fn engine(
    rocket: &Rocket,
    r: &Reactants,
    pc: f64,
    model: CombustionModel,
) -> std::result::Result<Engine, ThermoError> {
    let chamber = rocket.chamber(r, pc, model, None)?;
    let th = rocket.throat(&r.b0_mol_kg, &chamber, Expansion::Shifting)?;
    Ok(Engine {
        u_throat: th.velocity_m_s,
        choke: th.mdot_per_area_kg_m2s,
        throat: th.state,
        chamber,
    })
}

/// I_SP and ṁ/A of `e` expanded to each pressure, marching down from the throat; a failed
/// point is NaN and counted, never filled.
fn expansions(
    rocket: &Rocket,
    b0: &[f64],
    e: &Engine,
    p_exp: &[f64],
    messages: &mut Vec<String>,
) -> (Vec<f64>, Vec<f64>, usize) {
    let n = p_exp.len();
    let (mut isp, mut flux) = (vec![f64::NAN; n], vec![f64::NAN; n]);
    let mut failures = 0;
    let h_c = e.chamber.props.h_j_kg;
    let mut guess = e.throat.clone();
    for j in (0..n).rev() {
        let p = p_exp[j];
        if (p / e.throat.p_pa - 1.0).abs() < 1e-12 {
            isp[j] = e.u_throat / G0_M_S2;
            flux[j] = e.choke;
            continue;
        }
        match rocket.expand(b0, &e.chamber, p, Expansion::Shifting, Some(&guess)) {
            Ok(st) => {
                let u = (2.0 * (h_c - st.props.h_j_kg)).max(0.0).sqrt();
                isp[j] = u / G0_M_S2;
                flux[j] = st.props.rho_kg_m3 * u;
                guess = st;
            }
            Err(err) => {
                failures += 1;
                if messages.len() < 3 {
                    messages.push(format!("expansion to {p:.4e} Pa: {err}"));
                }
            }
        }
    }
    (isp, flux, failures)
}

/// All requested models' rows at one (O/F, P_comb) node.
fn rows_at(
    db: &ThermoDb,
    rocket: &Rocket,
    cfg: &MapConfig,
    of: f64,
    pc: f64,
    ratio_axis: &LogAxis,
) -> Vec<(MapModel, Row)> {
    let n2 = ratio_axis.n;
    let models = &cfg.propellant.models;
    let t = cfg.temperature.t_k(pc);
    let setup = Propellant::magnesium(
        db,
        cfg.propellant.fuel_phase,
        t,
        cfg.propellant.oxidizer,
        t,
        of,
    )
    .and_then(|p| p.reactants(db));
    let r = match setup {
        Ok(r) => r,
        Err(e) => {
            return models
                .iter()
                .map(|&m| (m, Row::failed(n2, t, format!("reactants at {t:.1} K: {e}"))))
                .collect()
        }
    };
    let need_cp = models
        .iter()
        .any(|m| matches!(m, MapModel::Cp | MapModel::Mean));
    let need_cv = models
        .iter()
        .any(|m| matches!(m, MapModel::Cv | MapModel::Mean));
    let cp = need_cp.then(|| engine(rocket, &r, pc, CombustionModel::Cp));
    let cv = need_cv.then(|| engine(rocket, &r, pc, CombustionModel::Cv));
    let grid = |p_ref: f64| {
        (0..n2)
            .map(|j| p_ref * ratio_axis.value_at(j))
            .collect::<Vec<f64>>()
    };
    let mut out = Vec::with_capacity(models.len());
    for &m in models {
        let mut messages = Vec::new();
        let row = match m {
            MapModel::Cp | MapModel::Cv => {
                let e = if m == MapModel::Cp {
                    cp.as_ref()
                } else {
                    cv.as_ref()
                };
                match e.expect("engine computed for requested model") {
                    Err(err) => Row::failed(
                        n2,
                        t,
                        format!("{} chamber/throat at {pc:.4e} Pa: {err}", m.name()),
                    ),
                    Ok(e) => {
                        let p = grid(e.throat.p_pa);
                        let (isp, flux, failures) =
                            expansions(rocket, &r.b0_mol_kg, e, &p, &mut messages);
                        Row {
                            p_ref: e.throat.p_pa,
                            p_chamber: e.chamber.p_pa,
                            t_chamber: e.chamber.t_k,
                            t_react: t,
                            choke: e.choke,
                            points: 2 + n2 - failures,
                            isp,
                            flux,
                            failures,
                            messages,
                        }
                    }
                }
            }
            MapModel::Mean => match (cp.as_ref().unwrap(), cv.as_ref().unwrap()) {
                (Ok(a), Ok(b)) => {
                    // the blend is defined where both models are supersonic
                    let p_ref = a.throat.p_pa.min(b.throat.p_pa);
                    let p = grid(p_ref);
                    let (ia, fa, na) = expansions(rocket, &r.b0_mol_kg, a, &p, &mut messages);
                    let (ib, fb, nb) = expansions(rocket, &r.b0_mol_kg, b, &p, &mut messages);
                    let isp: Vec<f64> = ia.iter().zip(&ib).map(|(x, y)| 0.5 * (x + y)).collect();
                    let flux: Vec<f64> = fa.iter().zip(&fb).map(|(x, y)| 0.5 * (x + y)).collect();
                    let failures = isp.iter().filter(|v| !v.is_finite()).count();
                    Row {
                        p_ref,
                        p_chamber: 0.5 * (a.chamber.p_pa + b.chamber.p_pa),
                        t_chamber: 0.5 * (a.chamber.t_k + b.chamber.t_k),
                        t_react: t,
                        // choke of the blend: its flux at the supersonic limit
                        choke: flux[n2 - 1],
                        points: 4 + 2 * n2 - na - nb,
                        isp,
                        flux,
                        failures,
                        messages,
                    }
                }
                (Err(e), _) | (_, Err(e)) => {
                    Row::failed(n2, t, format!("mean chamber/throat at {pc:.4e} Pa: {e}"))
                }
            },
        };
        out.push((m, row));
    }
    out
}

/// Invert one row: ln P_exp on the flux axis w(φ), φ = (ṁ/A)/(ṁ/A)_choke, by linear
/// interpolation over the row's supersonic points (φ rises monotonically toward the throat,
/// so w falls). Nodes outside the row's range are NaN. Returns the number of points dropped
/// to keep the row one-to-one.
fn invert_row(
    row: &Row,
    ratio_axis: &LogAxis,
    phi_axis: &FluxAxis,
    out: &mut [f64],
) -> (usize, f64) {
    let mut pts: Vec<(f64, f64)> = Vec::with_capacity(ratio_axis.n);
    let mut dropped = 0;
    for j in 0..ratio_axis.n {
        let (f, p) = (row.flux[j], row.p_ref * ratio_axis.value_at(j));
        if !(f.is_finite() && f > 0.0 && row.choke > 0.0) {
            continue;
        }
        // j rises toward the throat: φ rises, w falls; store ascending in w
        let x = -flux_coordinate(f / row.choke);
        if let Some(&(xl, _)) = pts.last() {
            if x <= xl {
                dropped += 1;
                continue;
            }
        }
        pts.push((x, p.ln()));
    }
    for p in pts.iter_mut() {
        p.0 = -p.0;
    }
    pts.reverse();
    if pts.len() < 2 {
        out.fill(f64::NAN);
        return (dropped, f64::NAN);
    }
    let w_max = pts[pts.len() - 1].0;
    for (k, o) in out.iter_mut().enumerate() {
        let y = (phi_axis.u_at(k) * w_max).clamp(pts[0].0, w_max);
        let s = pts.partition_point(|p| p.0 < y).clamp(1, pts.len() - 1);
        let (a, b) = (pts[s - 1], pts[s]);
        let w = (y - a.0) / (b.0 - a.0);
        *o = (a.1 + w * (b.1 - a.1)).exp();
    }
    (dropped, w_max)
}

/// One map at one O/F and model on the default grid (what a flight or sizing run needs when
/// no map file is given).
pub fn generate_one(db: &ThermoDb, of: f64, model: MapModel) -> Result<PropMap> {
    let mut cfg = MapConfig::default();
    cfg.propellant.of = vec![of];
    cfg.propellant.models = vec![model];
    Ok(generate(db, &cfg, &|_, _| {})?.remove(0))
}

/// Generate every map of `cfg` (one per O/F and model). `progress(done, total)` is called
/// after each (O/F, P_comb) row; rows run in parallel with rayon.
pub fn generate(
    db: &ThermoDb,
    cfg: &MapConfig,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<PropMap>> {
    cfg.validate()?;
    let g = &cfg.grid;
    let pc_axis = LogAxis::between(g.p_comb_min_pa, g.p_comb_max_pa, g.n_p_comb);
    let ratio_axis = LogAxis::between(g.p_exp_ratio_min, 1.0, g.n_p_exp);
    // rockets per O/F (the product system depends only on the elements)
    let mut rockets = Vec::with_capacity(cfg.propellant.of.len());
    for &of in &cfg.propellant.of {
        let t = cfg.temperature.t_k(g.p_comb_min_pa);
        let p = Propellant::magnesium(
            db,
            cfg.propellant.fuel_phase,
            t,
            cfg.propellant.oxidizer,
            t,
            of,
        )?;
        rockets.push(Rocket::new(db, &p.reactants(db)?)?);
    }
    let tasks: Vec<(usize, usize)> = (0..cfg.propellant.of.len())
        .flat_map(|o| (0..g.n_p_comb).map(move |i| (o, i)))
        .collect();
    let total = tasks.len();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let results: Vec<Vec<(MapModel, Row)>> = tasks
        .par_iter()
        .map(|&(o, i)| {
            let rows = rows_at(
                db,
                &rockets[o],
                cfg,
                cfg.propellant.of[o],
                pc_axis.value_at(i),
                &ratio_axis,
            );
            let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            progress(d, total);
            rows
        })
        .collect();
    let mut maps = Vec::new();
    for (o, &of) in cfg.propellant.of.iter().enumerate() {
        for (mi, &model) in cfg.propellant.models.iter().enumerate() {
            let rows: Vec<&Row> = (0..g.n_p_comb)
                .map(|i| &results[o * g.n_p_comb + i][mi].1)
                .collect();
            maps.push(assemble(db, cfg, of, model, &rows, pc_axis, ratio_axis)?);
        }
    }
    Ok(maps)
}

fn assemble(
    db: &ThermoDb,
    cfg: &MapConfig,
    of: f64,
    model: MapModel,
    rows: &[&Row],
    pc_axis: LogAxis,
    ratio_axis: LogAxis,
) -> Result<PropMap> {
    let (n1, n2, n3) = (pc_axis.n, ratio_axis.n, cfg.grid.n_mdot);
    let phi_axis = FluxAxis::new(n3);
    let mut inv = vec![f64::NAN; n1 * n3];
    let mut w_max = vec![f64::NAN; n1];
    let mut dropped = 0;
    for (i, r) in rows.iter().enumerate() {
        let (d, w) = invert_row(r, &ratio_axis, &phi_axis, &mut inv[i * n3..(i + 1) * n3]);
        dropped += d;
        w_max[i] = w;
    }
    let col = |f: &dyn Fn(&Row) -> f64| rows.iter().map(|r| f(r)).collect::<Vec<f64>>();
    let flat = |f: &dyn Fn(&Row) -> &Vec<f64>| {
        rows.iter()
            .flat_map(|r| f(r).iter().copied())
            .collect::<Vec<f64>>()
    };
    let tables: [Vec<f64>; 9] = [
        col(&|r| r.p_ref),
        col(&|r| r.p_chamber),
        col(&|r| r.t_chamber),
        col(&|r| r.t_react),
        col(&|r| r.choke),
        flat(&|r| &r.isp),
        flat(&|r| &r.flux),
        w_max,
        inv,
    ];
    let shapes = [
        vec![n1],
        vec![n1],
        vec![n1],
        vec![n1],
        vec![n1],
        vec![n1, n2],
        vec![n1, n2],
        vec![n1],
        vec![n1, n3],
    ];
    let mut offset = 0;
    let arrays = ARRAYS
        .iter()
        .zip(shapes)
        .map(|((name, units), shape)| {
            let d = ArrayDesc {
                name: name.to_string(),
                units: units.to_string(),
                shape: shape.clone(),
                offset,
            };
            offset += shape.iter().product::<usize>();
            d
        })
        .collect();
    let mut stats = MapStats {
        points_solved: rows.iter().map(|r| r.points).sum(),
        failures: rows.iter().map(|r| r.failures).sum(),
        failure_examples: rows
            .iter()
            .flat_map(|r| r.messages.iter().cloned())
            .take(5)
            .collect(),
        ..MapStats::default()
    };
    if dropped > 0 {
        stats.failure_examples.push(format!(
            "{dropped} non-monotonic flux points dropped in the inversion"
        ));
    }
    let header = MapHeader {
        format: FORMAT_NAME.into(),
        format_version: FORMAT_VERSION,
        kind: "mg_performance".into(),
        of_ratio: of,
        model,
        temperature: cfg.temperature,
        thermo_hash: format!("{:016x}", db.source_hash()),
        tool_version: env!("CARGO_PKG_VERSION").into(),
        config: cfg.clone(),
        axis_units: AxisUnits::default(),
        p_comb_axis: pc_axis,
        p_exp_ratio_axis: ratio_axis,
        mdot_ratio_axis: phi_axis,
        arrays,
        stats,
    };
    let mut map = PropMap::from_tables(header, tables)?;
    roundtrip(&mut map);
    Ok(map)
}

/// Thesis Fig 38 check: at every forward node, recover P_exp from its ṁ/A through the
/// inverted table, then ṁ/A from that P_exp; record the relative errors in the header.
fn roundtrip(map: &mut PropMap) {
    let (pc_axis, ratio_axis) = (map.header.p_comb_axis, map.header.p_exp_ratio_axis);
    let (mut max_p, mut sum_p, mut max_f, mut n, mut uncovered) =
        (0.0f64, 0.0f64, 0.0f64, 0usize, 0usize);
    for i in 0..pc_axis.n {
        let pc = pc_axis.value_at(i);
        for j in 0..ratio_axis.n {
            let f = map.mdot_per_area[i * ratio_axis.n + j];
            if !f.is_finite() {
                continue;
            }
            let pe = map.p_ref_pa[i] * ratio_axis.value_at(j);
            match map.p_exp_with(pc, f, OutOfRange::Error) {
                Ok(l) => {
                    let e = (l.value / pe - 1.0).abs();
                    max_p = max_p.max(e);
                    sum_p += e * e;
                    n += 1;
                    if let Ok(f2) = map.mdot_per_area(pc, l.value.min(map.p_ref_pa[i])) {
                        max_f = max_f.max((f2 / f - 1.0).abs());
                    }
                }
                Err(_) => uncovered += 1,
            }
        }
    }
    let s = &mut map.header.stats;
    s.roundtrip_p_exp_max_rel = max_p;
    s.roundtrip_p_exp_rms_rel = if n > 0 {
        (sum_p / n as f64).sqrt()
    } else {
        0.0
    };
    s.roundtrip_mdot_max_rel = max_f;
    s.roundtrip_uncovered = uncovered;
    s.roundtrip_nodes = n;
}

/// File name of a map: `mg_<oxidizer>_of<OF>_<model>.map`.
pub fn map_file_name(map: &PropMap) -> String {
    map_file_name_for(
        map.header.config.propellant.oxidizer,
        map.of_ratio(),
        map.model(),
    )
}

/// File name of the map for an oxidizer, O/F and model.
pub fn map_file_name_for(ox: absrp_thermo::Oxidizer, of: f64, model: MapModel) -> String {
    let ox = match ox {
        absrp_thermo::Oxidizer::Co2 => "co2",
        absrp_thermo::Oxidizer::Mars => "mars",
    };
    format!("mg_{ox}_of{}_{}.map", fmt_of(of), model.name())
}

fn fmt_of(of: f64) -> String {
    let s = format!("{of:.3}");
    s.trim_end_matches('0')
        .trim_end_matches('.')
        .replace('.', "p")
}
