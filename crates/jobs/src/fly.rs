//! `absrp-sweep fly --config vehicle.toml`: one trajectory, with CSV, MCAP (Foxglove) and PNG
//! outputs and a text summary.

use crate::{plots, JobError};
use absrp_propmap::PropMap;
use absrp_traj::mission::{MissionConfig, MissionResult};
use absrp_traj::sim::Sample;
use absrp_traj::TrajError;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;

impl From<TrajError> for JobError {
    fn from(e: TrajError) -> Self {
        match e {
            TrajError::InvalidInput { .. }
            | TrajError::AtmosphereTable { .. }
            | TrajError::Config(_) => JobError::input(e.to_string()),
            TrajError::Map(m) => m.into(),
            TrajError::Integrator(_)
            | TrajError::Guidance(_)
            | TrajError::DragNotConverged { .. }
            | TrajError::LandingInfeasible(_)
            | TrajError::Discontinuity(_) => JobError::failed(e.to_string()),
        }
    }
}

pub struct FlyOptions {
    pub config: PathBuf,
    /// The flight's output set (default: `out/fly/<name>`).
    pub out_dir: Option<PathBuf>,
    pub map: Option<PathBuf>,
}

/// Where `fly` writes a flight's set when `--out` is not given: `out/fly/<name>`.
pub const DEFAULT_FLY_ROOT: &str = "out/fly";

#[derive(Serialize)]
struct FlySummary<'a> {
    name: &'a str,
    events: &'a [absrp_traj::sim::EventRecord],
    peak_heat_flux_w_cm2: f64,
    heat_load_j_cm2: f64,
    peak_dynamic_pressure_pa: f64,
    peak_deceleration_g: f64,
    final_altitude_m: f64,
    final_speed_m_s: f64,
    final_mass_kg: f64,
    fuel_used_kg: f64,
    oxidizer_stored_kg: f64,
    map_clamped_samples: usize,
    impulsive: Option<&'a absrp_traj::mission::ImpulsiveOutcome>,
    /// Did the flight touch down within the criteria, and if not why.
    landed: bool,
    landed_reason: String,
    landing: Option<&'a absrp_traj::mission::LandingOutcome>,
    /// Per guided phase: (phase index, what the entry guidance did).
    entry_guidance: &'a [(usize, absrp_traj::entry_guidance::EntryGuidanceReport)],
    steps: usize,
    files: Vec<String>,
}

/// Fly the mission of TOML `text` (`source` names it in errors; `map`: a map file instead of
/// the engine's), as `absrp-sweep fly` does before writing anything.
pub fn fly_mission(
    text: &str,
    source: &str,
    map: Option<&Path>,
) -> Result<(MissionConfig, absrp_traj::mission::MissionResult), JobError> {
    let cfg = MissionConfig::from_toml(text).map_err(|e| JobError::from(e).context(source))?;
    let map = match (map, cfg.engine.as_ref()) {
        (Some(p), engine) => {
            let m = PropMap::open(p)?;
            // a map given by hand must be made with this build's thermo data (its O/F and
            // model are checked against the engine when the mission is flown)
            let want = format!("{:016x}", absrp_thermo::ThermoDb::embedded().source_hash());
            if engine.is_some() && m.header.thermo_hash != want {
                return Err(JobError::input(format!(
                    "--map {}: made with other thermo data (thermo_hash {}, this build's is \
                     {want}): regenerate it with absrp-map generate",
                    p.display(),
                    m.header.thermo_hash
                )));
            }
            Some(Arc::new(m))
        }
        (None, Some(e)) if e.map_file.is_none() => {
            // the engine's map on the default grid, from the content-addressed cache
            let db = absrp_thermo::ThermoDb::embedded();
            let m = absrp_propmap::MapSource::default_cache().map(&db, e.of, e.model)?;
            Some(Arc::new(m))
        }
        _ => None,
    };
    let res = cfg.run(map)?;
    Ok((cfg, res))
}

/// Fly, write the files, return the summary text and whether the flight landed (the binary
/// exits 1 when a requested `[landing]` failed).
pub fn run_fly(o: FlyOptions) -> Result<(String, bool), JobError> {
    let text = std::fs::read_to_string(&o.config)
        .map_err(|e| JobError::input(format!("cannot read config {}: {e}", o.config.display())))?;
    let source = o.config.display().to_string();
    // the set is named (and locked) before the flight: a concurrent run into it is refused now
    let name = MissionConfig::from_toml(&text)
        .map_err(|e| JobError::from(e).context(&source))?
        .name;
    let stem = sanitize(&name);
    let out_dir = crate::outset::set_dir(o.out_dir.as_deref(), DEFAULT_FLY_ROOT, &stem);
    let set = crate::outset::OutputSet::begin(&out_dir)?;
    let (cfg, res) = fly_mission(&text, &source, o.map.as_deref())?;
    let dir = set.dir().to_path_buf();
    // the files as they will be named once published
    let shown = |p: &Path| {
        out_dir
            .join(p.strip_prefix(&dir).unwrap_or(p))
            .display()
            .to_string()
    };
    let mut files = Vec::new();
    let csv_path = dir.join(format!("{stem}.csv"));
    write_csv(&csv_path, &res.trajectory.samples)?;
    files.push(shown(&csv_path));
    let mcap_path = dir.join(format!("{stem}.mcap"));
    write_mcap(&mcap_path, &text, &res)?;
    files.push(shown(&mcap_path));
    let names: Vec<String> = cfg.phases.iter().map(|p| p.name.clone()).collect();
    for p in trajectory_plots(&dir, &stem, &cfg.name, &names, &res.trajectory)? {
        files.push(shown(&p));
    }
    let summary = summary_value(&cfg, &res, files.clone())?;
    let json = serde_json::to_vec_pretty(&summary).map_err(|e| JobError::failed(e.to_string()))?;
    let jpath = dir.join(format!("{stem}_summary.json"));
    crate::write_file(&jpath, &json)?;
    files.push(shown(&jpath));
    set.commit(
        crate::outset::SetInfo::new("fly", crate::shard::inputs_hash(&[&text]), None),
        &[],
    )?;
    let tr = &res.trajectory;
    let end = tr.last();
    let landed_reason = summary["landed_reason"]
        .as_str()
        .unwrap_or_default()
        .to_string();
    let mut t = String::new();
    let _ = writeln!(
        t,
        "absrp-sweep fly: {} ({} steps, {} samples)",
        cfg.name,
        tr.steps,
        tr.samples.len()
    );
    for e in &tr.events {
        let s = tr
            .samples
            .iter()
            .rev()
            .find(|s| s.t_s <= e.t_s + 1e-9)
            .unwrap_or(end);
        let _ = writeln!(
            t,
            "  {:<16} ends at t {:>8.2} s: {:<28} h {:>9.1} m, V {:>8.2} m/s, Mach {:>5.2}, m {:>9.1} kg",
            e.phase_name, e.t_s, e.what, s.altitude_m, s.speed_m_s, s.mach, s.mass_kg
        );
    }
    let _ = writeln!(
        t,
        "  peak heating {:.1} W/cm^2, heat load {:.0} J/cm^2, q_max {:.0} Pa, peak deceleration {:.2} g",
        tr.peak(|s| s.heat_flux_w_cm2), end.heat_load_j_cm2, tr.peak(|s| s.dynamic_pressure_pa), tr.peak(|s| s.deceleration_g)
    );
    let _ = writeln!(
        t,
        "  fuel used {:.1} kg, oxidizer stored {:.1} kg",
        end.fuel_used_kg, end.oxidizer_stored_kg
    );
    if tr.samples.iter().filter(|s| s.map_clamped).count() > 0 {
        let _ = writeln!(
            t,
            "  note: {} samples were clamped to the propulsion map's edge",
            tr.samples.iter().filter(|s| s.map_clamped).count()
        );
    }
    for (k, g) in &res.entry_guidance {
        let target = cfg.phases[*k]
            .guidance
            .map_or(f64::NAN, |c| c.target_altitude_m);
        let staged = tr
            .samples
            .iter()
            .rev()
            .find(|s| s.phase == *k)
            .map_or(f64::NAN, |s| s.altitude_m);
        let _ = writeln!(
            t,
            "  entry guidance: phase \"{}\" ended at {staged:.0} m (target {target:.0} m); {} \
             corrections, {} predictions, final cos-bank shift {:+.3}, sensed density ratio \
             {:.3}{}",
            cfg.phases[*k].name,
            g.corrections,
            g.predictions,
            g.final_shift,
            g.density_ratio,
            if g.saturated_corrections > 0 {
                format!(" ({} corrections at the bound)", g.saturated_corrections)
            } else {
                String::new()
            }
        );
    }
    if let Some(im) = &res.impulsive {
        match &im.burn {
            Some(b) if im.feasible => {
                let _ = writeln!(
                    t,
                    "  impulsive: {:.1} kg propellant, {:.2} s, Δv {:.2} m/s, thrust {:.0} N, I_SP,eff {:.1} s; needs {:.0} m of altitude ({:.0} m available){}",
                    b.m_prop_kg,
                    b.duration_s,
                    b.delta_v_m_s,
                    im.thrust_n,
                    im.isp_eff_s,
                    b.altitude_needed_m,
                    im.altitude_available_m,
                    if im.reason.is_empty() { String::new() } else { format!(" — {}", im.reason) }
                );
            }
            _ => {
                let _ = writeln!(t, "  impulsive: infeasible: {}", im.reason);
            }
        }
    }
    match &res.landing {
        Some(l) if l.landed => {
            let _ = writeln!(
                t,
                "  LANDED: ignition at {:.0} m, Mach {:.2}; {:.1} s guided burn, {:.0} kg propellant \
                 (first plan {:.0} kg), touchdown {:.2} m/s vertical, {:.2} m/s horizontal; {} \
                 guidance solves",
                l.start_altitude_m,
                l.start_mach,
                l.duration_s,
                l.propellant_kg,
                l.planned_propellant_kg,
                l.touchdown_vertical_m_s,
                l.touchdown_horizontal_m_s,
                l.guidance_solves
            );
            let _ = writeln!(t, "  {}", landing_rules(l));
        }
        Some(l) => {
            let _ = writeln!(t, "  DID NOT LAND: {}", l.reason);
            if !l.ignition_rule.is_empty() {
                let _ = writeln!(t, "  {}", landing_rules(l));
            }
        }
        None => {
            let _ = writeln!(t, "  not a landing: {landed_reason}");
            if res.trajectory.samples.iter().any(|s| {
                cfg.phases.get(s.phase).is_some_and(|p| {
                    p.propulsion == absrp_traj::mission::PropulsionKind::FirstOrder
                })
            }) {
                let _ = writeln!(
                    t,
                    "  (the thesis's §3.2 first-order demonstration: steady-state ABSRP alone \
                     reaches its limit before the ground; it is not meant to land)"
                );
            }
        }
    }
    let _ = writeln!(t, "  files: {}", files.join(", "));
    Ok((t, res.landing.as_ref().is_none_or(|l| l.landed)))
}

/// The `<name>_summary.json` of a flight, as a value (`files`: what was written).
pub fn summary_value(
    cfg: &MissionConfig,
    res: &absrp_traj::mission::MissionResult,
    files: Vec<String>,
) -> Result<serde_json::Value, JobError> {
    let tr = &res.trajectory;
    let end = tr.last();
    let (landed, landed_reason) = match &res.landing {
        Some(l) => (l.landed, l.reason.clone()),
        None => (
            false,
            format!(
                "no [landing] configured: the flight ends at {:.0} m and {:.1} m/s ({})",
                end.altitude_m,
                end.speed_m_s,
                tr.events.last().map_or("", |e| e.what.as_str())
            ),
        ),
    };
    let summary = FlySummary {
        name: &cfg.name,
        events: &tr.events,
        peak_heat_flux_w_cm2: tr.peak(|s| s.heat_flux_w_cm2),
        heat_load_j_cm2: end.heat_load_j_cm2,
        peak_dynamic_pressure_pa: tr.peak(|s| s.dynamic_pressure_pa),
        peak_deceleration_g: tr.peak(|s| s.deceleration_g),
        final_altitude_m: end.altitude_m,
        final_speed_m_s: end.speed_m_s,
        final_mass_kg: end.mass_kg,
        fuel_used_kg: end.fuel_used_kg,
        oxidizer_stored_kg: end.oxidizer_stored_kg,
        map_clamped_samples: tr.samples.iter().filter(|s| s.map_clamped).count(),
        impulsive: res.impulsive.as_ref(),
        landed,
        landed_reason: landed_reason.clone(),
        landing: res.landing.as_ref(),
        entry_guidance: &res.entry_guidance,
        steps: tr.steps,
        files: files.clone(),
    };
    serde_json::to_value(&summary).map_err(|e| JobError::failed(e.to_string()))
}

/// Longest file stem made from a config's name: file names are limited to 255 bytes on
/// common file systems and the outputs add suffixes such as `_altitude_mach.png`.
const MAX_STEM: usize = 96;

/// A config's name as a file stem: ASCII letters, digits, `-` and `_` (others become `_`); a
/// name longer than [`MAX_STEM`] keeps its first 79 characters and a hash of the whole name,
/// so two long names that share a beginning still get different files.
pub(crate) fn sanitize(s: &str) -> String {
    let x = sanitize_chars(s);
    if x.len() <= MAX_STEM {
        return x;
    }
    format!(
        "{}_{:016x}",
        &x[..79],
        absrp_thermo::db::fnv1a64(s.as_bytes())
    )
}

fn sanitize_chars(s: &str) -> String {
    let x: String = s
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if x.is_empty() {
        "trajectory".into()
    } else {
        x
    }
}

pub(crate) fn write_csv(path: &Path, samples: &[Sample]) -> Result<(), JobError> {
    crate::write_file(path, &csv_bytes(samples)?)
}

/// The trajectory CSV's bytes.
pub(crate) fn csv_bytes(samples: &[Sample]) -> Result<Vec<u8>, JobError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for s in samples {
        w.serialize(s)
            .map_err(|e| JobError::failed(format!("csv: {e}")))?;
    }
    w.into_inner()
        .map_err(|e| JobError::failed(format!("csv: {e}")))
}

/// MCAP with JSON-schema channels /trajectory/state, /trajectory/forces, /trajectory/engine
/// (every sample) and /trajectory/events, and the mission config as metadata. Log time =
/// trajectory time.
fn write_mcap(path: &Path, config_text: &str, res: &MissionResult) -> Result<(), JobError> {
    let mut meta = BTreeMap::new();
    meta.insert("config_toml".to_string(), config_text.to_string());
    if let Some(im) = &res.impulsive {
        meta.insert(
            "impulsive".to_string(),
            serde_json::to_string(im).unwrap_or_default(),
        );
    }
    let mut m = crate::mcap_out::JsonMcap::new("mission", meta)?;
    let tr = &res.trajectory;
    let ns = |t: f64| (t * 1e9).max(0.0) as u64;
    let parts: Vec<[serde_json::Value; 3]> = tr.samples.iter().map(sample_parts).collect();
    for (k, (schema, topic)) in [
        ("absrp.State", "/trajectory/state"),
        ("absrp.Forces", "/trajectory/forces"),
        ("absrp.Engine", "/trajectory/engine"),
    ]
    .iter()
    .enumerate()
    {
        let msgs: Vec<(u64, serde_json::Value)> = tr
            .samples
            .iter()
            .zip(&parts)
            .map(|(s, p)| (ns(s.t_s), p[k].clone()))
            .collect();
        m.channel(schema, topic, &msgs)?;
    }
    let events: Vec<(u64, serde_json::Value)> = tr
        .events
        .iter()
        .map(|e| (ns(e.t_s), serde_json::to_value(e).unwrap_or_default()))
        .collect();
    m.channel("absrp.Event", "/trajectory/events", &events)?;
    crate::write_file(path, &m.finish()?)
}

/// Three views of a sample for MCAP channels: flight state, forces, engine.
pub(crate) fn sample_parts(s: &Sample) -> [serde_json::Value; 3] {
    let v = serde_json::to_value(s).unwrap_or_default();
    let pick = |keys: &[&str]| {
        let mut m = serde_json::Map::new();
        for k in keys {
            if let Some(x) = v.get(*k) {
                m.insert((*k).to_string(), x.clone());
            }
        }
        serde_json::Value::Object(m)
    };
    [
        pick(&[
            "phase",
            "t_s",
            "altitude_m",
            "latitude_deg",
            "longitude_deg",
            "speed_m_s",
            "gamma_deg",
            "heading_deg",
            "mach",
            "dynamic_pressure_pa",
            "heat_flux_w_cm2",
            "heat_load_j_cm2",
            "mass_kg",
            "oxidizer_stored_kg",
            "fuel_used_kg",
        ]),
        pick(&[
            "t_s",
            "drag_n",
            "lift_n",
            "thrust_n",
            "ram_drag_n",
            "inlet_pressure_n",
            "exit_pressure_n",
            "deceleration_g",
        ]),
        pick(&[
            "t_s",
            "isp_s",
            "p_comb_pa",
            "map_clamped",
            "thrust_n",
            "compressor_isentropic_w",
            "compressor_isothermal_w",
            "compressor_available_w",
        ]),
    ]
}

/// One marker per phase end (the event that ended it), placed at the last sample of the
/// phase in the plot's coordinates `at`.
fn event_markers(
    tr: &absrp_traj::Trajectory,
    at: impl Fn(&Sample) -> (f64, f64),
) -> Vec<plots::Marker> {
    tr.events
        .iter()
        .filter_map(|e| {
            let last = tr.samples.iter().rev().find(|x| x.phase == e.phase)?;
            let (x, y) = at(last);
            Some(plots::Marker {
                x,
                y,
                label: format!("{}: {}", e.phase_name, e.what),
            })
        })
        .collect()
}

/// Altitude vs Mach and forces vs Mach (thesis Figs 49–54).
/// The altitude–Mach curve has one colour per flight phase (named in the legend: the
/// landing burn stands out from the descent before it).
/// `title`: what flew (the config's name or the sweep's design), in every plot's title;
/// `phase_names`: the mission's phases, naming the phases that logged no event.
pub(crate) fn trajectory_plots(
    dir: &Path,
    stem: &str,
    title: &str,
    phase_names: &[String],
    tr: &absrp_traj::Trajectory,
) -> Result<Vec<PathBuf>, JobError> {
    let s = &tr.samples[..];
    let phase_name = |k: usize| {
        tr.events
            .iter()
            .find(|e| e.phase == k)
            .map(|e| e.phase_name.clone())
            .or_else(|| phase_names.get(k).cloned())
            .unwrap_or_else(|| format!("phase {k}"))
    };
    // consecutive samples of one phase form one series; a phase boundary sample starts the
    // next series so the curve stays continuous
    let mut by_phase: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    let mut current: Option<usize> = None;
    for x in s {
        let pt = (x.mach, x.altitude_m * 1e-3);
        if current != Some(x.phase) {
            let mut v = Vec::new();
            if let Some((_, prev)) = by_phase.last() {
                if let Some(&last) = prev.last() {
                    v.push(last);
                }
            }
            by_phase.push((phase_name(x.phase), v));
            current = Some(x.phase);
        }
        by_phase.last_mut().expect("pushed").1.push(pt);
    }
    let series: Vec<(&str, Vec<(f64, f64)>)> = by_phase
        .iter()
        .map(|(n, v)| (n.as_str(), v.clone()))
        .collect();
    let markers = event_markers(tr, |x| (x.mach, x.altitude_m * 1e-3));
    let p1 = dir.join(format!("{stem}_altitude_mach.png"));
    plots::line_plot(
        &p1,
        &plots::Lines::new(
            &format!("{title}: altitude vs Mach, by phase"),
            "Mach",
            "altitude (km)",
            series,
        )
        .markers(markers),
    )?;
    let powered: Vec<&Sample> = s
        .iter()
        .filter(|x| x.thrust_n > 0.0 || x.ram_drag_n > 0.0)
        .collect();
    let src: Vec<&Sample> = if powered.is_empty() {
        s.iter().collect()
    } else {
        powered
    };
    let f = |g: fn(&Sample) -> f64| {
        src.iter()
            .map(|x| (x.mach, g(x) * 1e-3))
            .collect::<Vec<_>>()
    };
    let p2 = dir.join(format!("{stem}_forces_mach.png"));
    plots::line_plot(
        &p2,
        &plots::Lines::new(
            &format!("{title}: decelerating forces vs Mach"),
            "Mach",
            "force (kN)",
            vec![
                ("aero drag", f(|x| x.drag_n)),
                // the landing's thrust jumps where each closed-loop re-solve starts a new plan
                (
                    "thrust (steps at each guidance re-solve)",
                    f(|x| x.thrust_n),
                ),
                ("ram drag", f(|x| x.ram_drag_n)),
                ("inlet pressure", f(|x| x.inlet_pressure_n)),
                ("exit pressure", f(|x| x.exit_pressure_n)),
            ],
        ),
    )?;
    let mut out = vec![p1, p2];
    if let Some(p) = landing_plot(dir, stem, title, tr)? {
        out.push(p);
    }
    // thesis Fig 55: compressor power over the ABSRP phases
    let absrp: Vec<&Sample> = s
        .iter()
        .filter(|x| x.compressor_isentropic_w > 0.0)
        .collect();
    if absrp.len() >= 2 {
        let w = |g: fn(&Sample) -> f64| {
            absrp
                .iter()
                .map(|x| (x.mach, g(x) * 1e-6))
                .collect::<Vec<_>>()
        };
        let p3 = dir.join(format!("{stem}_compressor_power.png"));
        plots::line_plot(
            &p3,
            &plots::Lines::new(
                "compressor power, ABSRP phases (thesis Fig 55)",
                "Mach",
                "power (MW)",
                vec![
                    (
                        "available: excess oxidizer (Eq 83)",
                        w(|x| x.compressor_available_w),
                    ),
                    (
                        "required, isentropic (Eq 81)",
                        w(|x| x.compressor_isentropic_w),
                    ),
                    (
                        "required, isothermal (Eq 82)",
                        w(|x| x.compressor_isothermal_w),
                    ),
                ],
            ),
        )?;
        out.push(p3);
    }
    Ok(out)
}

/// Seconds before touchdown the landing plot shows at most.
const LANDING_WINDOW_S: f64 = 60.0;

/// Highest altitude the landing plot shows, m.
const LANDING_WINDOW_M: f64 = 2000.0;

/// Altitude at the end of a flight that counts as on the ground for the landing plot, m.
const GROUND_M: f64 = 50.0;

/// The end of a flight that reaches the ground (its last [`LANDING_WINDOW_S`], from where it
/// last came below [`LANDING_WINDOW_M`]), at a scale where the final metres show (an 8 m
/// hover is invisible on the full trajectory): altitude, speed and descent rate against time
/// to touchdown, with the events of that window. None when the flight ends in the air.
fn landing_plot(
    dir: &Path,
    stem: &str,
    title: &str,
    tr: &absrp_traj::Trajectory,
) -> Result<Option<PathBuf>, JobError> {
    let Some(end) = tr.samples.last() else {
        return Ok(None);
    };
    if end.altitude_m > GROUND_M {
        return Ok(None);
    }
    let t_end = end.t_s;
    // from the last time the flight came below the window's top, at most the window's time
    let below_since = tr
        .samples
        .iter()
        .rposition(|x| x.altitude_m > LANDING_WINDOW_M)
        .map_or(f64::NEG_INFINITY, |k| tr.samples[k].t_s);
    let t_start = (t_end - LANDING_WINDOW_S).max(below_since);
    let window: Vec<&Sample> = tr.samples.iter().filter(|x| x.t_s >= t_start).collect();
    if window.len() < 2 {
        return Ok(None);
    }
    let at = |g: &dyn Fn(&Sample) -> f64| {
        window
            .iter()
            .map(|x| (x.t_s - t_end, g(x)))
            .collect::<Vec<_>>()
    };
    let markers: Vec<plots::Marker> = event_markers(tr, |x| (x.t_s - t_end, x.altitude_m))
        .into_iter()
        .filter(|m| m.x >= t_start - t_end)
        .collect();
    let p = dir.join(format!("{stem}_landing.png"));
    plots::line_plot(
        &p,
        &plots::Lines::new(
            &format!(
                "{title}: the last {:.0} s to touchdown (below {:.0} km)",
                t_end - t_start,
                LANDING_WINDOW_M * 1e-3
            ),
            "time to touchdown (s)",
            "altitude (m), speed (m/s)",
            vec![
                ("altitude (m)", at(&|x| x.altitude_m)),
                ("speed (m/s)", at(&|x| x.speed_m_s)),
                (
                    "descent rate (m/s)",
                    at(&|x| -x.speed_m_s * x.gamma_deg.to_radians().sin()),
                ),
            ],
        )
        .markers(markers),
    )?;
    Ok(Some(p))
}

/// How the landing was sequenced and flown: the ignition rule, the thrust margin, the
/// re-solves that needed the reserve, the braking fallbacks and an engine saturation.
fn landing_rules(l: &absrp_traj::landing::LandingReport) -> String {
    let mut t = format!(
        "ignition by {}; guidance planned at {:.0} % thrust, {} re-solves at full thrust, {} \
         braking fallbacks",
        if l.ignition_rule.is_empty() {
            "-"
        } else {
            l.ignition_rule.as_str()
        },
        100.0 * l.thrust_margin,
        l.full_thrust_plans,
        l.fallbacks
    );
    if l.engine_saturated {
        t.push_str(&format!(
            "; ENGINE SATURATED: the stored-oxidizer engine asks for {:.2} MPa, beyond its map \
             (the map edge was flown)",
            l.p_comb_command_pa / 1e6
        ));
    }
    t
}

#[cfg(test)]
mod tests {
    use super::sanitize;

    #[test]
    fn long_names_make_short_distinct_file_stems() {
        assert_eq!(sanitize("fly rocket/only"), "fly_rocket_only");
        assert_eq!(sanitize(""), "trajectory");
        let a = sanitize(&"a".repeat(300));
        let b = sanitize(&format!("{}b", "a".repeat(299)));
        assert!(a.len() <= 96 && b.len() <= 96, "{a}");
        assert_ne!(a, b);
        assert!(a.starts_with(&"a".repeat(79)));
    }
}
