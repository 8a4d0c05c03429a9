//! `absrp-sweep land --config F [--json]`: one fuel-optimal landing-guidance solve from a given
//! state over a flat planet (the unit a user can check by hand), and the plan re-flown open
//! loop by an integrator with the true drag.

use crate::JobError;
use absrp_traj::atmosphere::Exponential;
use absrp_traj::guidance::{
    reflow, solve, GuidanceDrag, GuidanceSettings, GuidanceSolution, LandingProblem, Reflown,
};
use absrp_traj::TrajError;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LandConfig {
    vehicle: VehicleCfg,
    engine: EngineCfg,
    state: StateCfg,
    environment: EnvironmentCfg,
    #[serde(default)]
    guidance: GuidanceCfg,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct VehicleCfg {
    mass_kg: f64,
    /// C_D · A, m² (0 = no drag).
    #[serde(default)]
    cd_area_m2: f64,
    /// Propellant available, kg (default: 75 % of the mass).
    #[serde(default)]
    propellant_kg: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct EngineCfg {
    thrust_min_n: f64,
    thrust_max_n: f64,
    isp_s: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StateCfg {
    altitude_m: f64,
    /// Downrange speed (the x axis), m/s.
    horizontal_speed_m_s: f64,
    /// Cross-range speed (the y axis), m/s (default 0).
    #[serde(default)]
    crossrange_speed_m_s: f64,
    /// Positive up.
    vertical_speed_m_s: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct EnvironmentCfg {
    gravity_m_s2: f64,
    #[serde(default)]
    atmosphere: Option<AtmCfg>,
}

#[derive(Debug, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
enum AtmCfg {
    Exponential {
        rho0_kg_m3: f64,
        scale_height_m: f64,
    },
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct GuidanceCfg {
    nodes: usize,
    /// Largest thrust angle from the vertical, deg.
    pointing_max_deg: f64,
    /// Pinpoint landing this far downrange, m (default: free).
    target_downrange_m: Option<f64>,
    /// Pinpoint landing this far cross-range, m (with or without a downrange target; the
    /// other coordinate is then 0).
    target_crossrange_m: Option<f64>,
    /// Glide slope: stay above the cone of this elevation angle about the landing site, deg
    /// (default: none, only above the ground).
    glide_slope_deg: Option<f64>,
    /// Fraction of the plan flown as a terminal vertical descent (default 0: none).
    vertical_descent_fraction: f64,
}

impl Default for GuidanceCfg {
    fn default() -> Self {
        Self {
            nodes: GuidanceSettings::default().nodes,
            pointing_max_deg: 90.0,
            target_downrange_m: None,
            target_crossrange_m: None,
            glide_slope_deg: None,
            vertical_descent_fraction: 0.0,
        }
    }
}

pub struct LandOptions {
    pub config: PathBuf,
    pub json: bool,
}

#[derive(Serialize)]
struct NodeOut {
    t_s: f64,
    downrange_m: f64,
    crossrange_m: f64,
    altitude_m: f64,
    horizontal_speed_m_s: f64,
    vertical_speed_m_s: f64,
    mass_kg: f64,
    thrust_n: f64,
    thrust_angle_from_vertical_deg: f64,
}

#[derive(Serialize)]
struct LandOut {
    /// "solved" or "infeasible" (no landing exists from this state).
    status: &'static str,
    reason: String,
    propellant_kg: f64,
    t_f_s: f64,
    reflown_touchdown_speed_m_s: f64,
    reflown: Option<Reflown>,
    solver_status: String,
    socp_solves: usize,
    solver_iterations: usize,
    final_solver_iterations: u32,
    primal_residual: f64,
    dual_residual: f64,
    drag_iterations: usize,
    drag_residual_m_s2: f64,
    relaxation_gap: f64,
    nodes: Vec<NodeOut>,
}

fn bad(field: &str, v: f64, exp: &str) -> JobError {
    JobError::input(format!(
        "invalid {field} = {}: {exp}",
        absrp_core::display_number(v)
    ))
}

/// Heaviest vehicle `land` takes, kg (a hundred times the heaviest Mars lander studied).
const MAX_LANDER_MASS_KG: f64 = 1e7;
/// The specific impulses `land` takes, s: cold gas (about 50–70 s) to nuclear thermal
/// (about 900 s).
const ISP_RANGE_S: (f64, f64) = (10.0, 1000.0);

/// Run one solve: (text or JSON, landed). The binary exits 1 when no landing exists.
pub fn run_land(o: &LandOptions) -> Result<(String, bool), JobError> {
    let text = crate::read_text(&o.config)?;
    let (out, landed) = land_out(&text, &o.config.display().to_string())?;
    if o.json {
        let j = serde_json::to_string_pretty(&out)
            .map_err(|e| JobError::failed(format!("json: {e}")))?;
        return Ok((j, landed));
    }
    Ok((text_of(&out), landed))
}

/// One solve from TOML `text` as the value `absrp-sweep land --json` prints, and whether a
/// landing exists.
pub fn land_value(text: &str, source: &str) -> Result<(serde_json::Value, bool), JobError> {
    let (out, landed) = land_out(text, source)?;
    serde_json::to_value(&out)
        .map(|v| (v, landed))
        .map_err(|e| JobError::failed(format!("json: {e}")))
}

fn land_out(text: &str, source: &str) -> Result<(LandOut, bool), JobError> {
    let cfg: LandConfig =
        absrp_core::parse_toml(text).map_err(|e| JobError::input(format!("{source}: {e}")))?;
    let atm = match cfg.environment.atmosphere {
        Some(AtmCfg::Exponential {
            rho0_kg_m3,
            scale_height_m,
        }) => {
            if !(rho0_kg_m3 >= 0.0 && rho0_kg_m3.is_finite()) {
                return Err(bad(
                    "environment.atmosphere.rho0_kg_m3",
                    rho0_kg_m3,
                    "must be >= 0",
                ));
            }
            if !(scale_height_m > 0.0 && scale_height_m.is_finite()) {
                return Err(bad(
                    "environment.atmosphere.scale_height_m",
                    scale_height_m,
                    "must be > 0",
                ));
            }
            Some(Exponential {
                rho0_kg_m3,
                scale_height_m,
                t_k: 210.0,
            })
        }
        None => None,
    };
    let v = &cfg.vehicle;
    // physical ranges first, named by their config keys (the solver's own checks name its
    // internal fields)
    if !(v.mass_kg > 0.0 && v.mass_kg <= MAX_LANDER_MASS_KG) {
        return Err(bad(
            "vehicle.mass_kg",
            v.mass_kg,
            &format!("must be in (0, {MAX_LANDER_MASS_KG:e}] kg"),
        ));
    }
    let isp = cfg.engine.isp_s;
    if !(ISP_RANGE_S.0..=ISP_RANGE_S.1).contains(&isp) {
        return Err(bad(
            "engine.isp_s",
            isp,
            &format!(
                "must be in {}..={} s (cold gas to nuclear thermal)",
                ISP_RANGE_S.0, ISP_RANGE_S.1
            ),
        ));
    }
    let prop = v.propellant_kg.unwrap_or(0.75 * v.mass_kg);
    if !(prop > 0.0 && prop < v.mass_kg) {
        return Err(bad(
            "vehicle.propellant_kg",
            prop,
            "must be > 0 and below vehicle.mass_kg",
        ));
    }
    if !(cfg.guidance.pointing_max_deg >= 0.0 && cfg.guidance.pointing_max_deg <= 180.0) {
        return Err(bad(
            "guidance.pointing_max_deg",
            cfg.guidance.pointing_max_deg,
            "must be in 0..=180",
        ));
    }
    let drag = match &atm {
        Some(a) if v.cd_area_m2 > 0.0 => Some(GuidanceDrag {
            cd_area_m2: v.cd_area_m2,
            atmosphere: a,
        }),
        _ => None,
    };
    if !(v.cd_area_m2 >= 0.0) {
        return Err(bad("vehicle.cd_area_m2", v.cd_area_m2, "must be >= 0"));
    }
    if v.cd_area_m2 > 0.0 && atm.is_none() {
        return Err(JobError::input(
            "vehicle.cd_area_m2 > 0 needs [environment] atmosphere = { model = \"exponential\", rho0_kg_m3, scale_height_m }",
        ));
    }
    let p = LandingProblem {
        mass_kg: v.mass_kg,
        min_mass_kg: v.mass_kg - prop,
        position_m: [0.0, 0.0, cfg.state.altitude_m],
        velocity_m_s: [
            cfg.state.horizontal_speed_m_s,
            cfg.state.crossrange_speed_m_s,
            cfg.state.vertical_speed_m_s,
        ],
        gravity_m_s2: cfg.environment.gravity_m_s2,
        thrust_min_n: cfg.engine.thrust_min_n,
        thrust_max_n: cfg.engine.thrust_max_n,
        isp_s: cfg.engine.isp_s,
        pointing_max_rad: cfg.guidance.pointing_max_deg.to_radians(),
        drag,
        target_m: match (
            cfg.guidance.target_downrange_m,
            cfg.guidance.target_crossrange_m,
        ) {
            (None, None) => None,
            (x, y) => Some([x.unwrap_or(0.0), y.unwrap_or(0.0)]),
        },
        glide_slope_rad: cfg.guidance.glide_slope_deg.map(f64::to_radians),
        vertical_descent_fraction: cfg.guidance.vertical_descent_fraction,
        t_f_hint_s: None,
    };
    let set = GuidanceSettings {
        nodes: cfg.guidance.nodes,
        ..GuidanceSettings::default()
    };
    let sol = match solve(&p, &set) {
        Ok(s) => Ok(s),
        Err(TrajError::LandingInfeasible(why)) => Err(why),
        Err(TrajError::InvalidInput {
            field,
            value,
            expected,
        }) => {
            let f = match field {
                "mass_kg" => "vehicle.mass_kg",
                "altitude_m" => "state.altitude_m",
                "gravity_m_s2" => "environment.gravity_m_s2",
                "thrust_max_n" => "engine.thrust_max_n",
                "thrust_min_n" => "engine.thrust_min_n",
                "isp_s" => "engine.isp_s",
                "nodes" => "guidance.nodes",
                "glide_slope_deg" => "guidance.glide_slope_deg",
                "vertical_descent_fraction" => "guidance.vertical_descent_fraction",
                "state" => "state",
                other => other,
            };
            return Err(JobError::input(format!(
                "invalid {} = {}: {expected}",
                f,
                absrp_core::display_number(value)
            )));
        }
        Err(e) => return Err(JobError::failed(e.to_string())),
    };
    let out = match &sol {
        Ok(s) => solved(&p, s),
        Err(why) => LandOut {
            status: "infeasible",
            reason: why.clone(),
            propellant_kg: f64::NAN,
            t_f_s: f64::NAN,
            reflown_touchdown_speed_m_s: f64::NAN,
            reflown: None,
            solver_status: String::new(),
            socp_solves: 0,
            solver_iterations: 0,
            final_solver_iterations: 0,
            primal_residual: f64::NAN,
            dual_residual: f64::NAN,
            drag_iterations: 0,
            drag_residual_m_s2: f64::NAN,
            relaxation_gap: f64::NAN,
            nodes: vec![],
        },
    };
    Ok((out, sol.is_ok()))
}

fn solved(p: &LandingProblem, s: &GuidanceSolution) -> LandOut {
    let r = reflow(p, s);
    LandOut {
        status: "solved",
        reason: String::new(),
        propellant_kg: s.propellant_kg,
        t_f_s: s.t_f_s,
        reflown_touchdown_speed_m_s: r.touchdown_speed_m_s,
        reflown: Some(r),
        solver_status: s.status.name().to_string(),
        socp_solves: s.socp_solves,
        solver_iterations: s.solver_iterations,
        final_solver_iterations: s.final_solver_iterations,
        primal_residual: s.primal_residual,
        dual_residual: s.dual_residual,
        drag_iterations: s.drag_iterations,
        drag_residual_m_s2: s.drag_residual_m_s2,
        relaxation_gap: s.relaxation_gap,
        nodes: s
            .nodes
            .iter()
            .map(|n| {
                let t = n.thrust_n;
                let tn = (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt();
                NodeOut {
                    t_s: n.t_s,
                    downrange_m: n.position_m[0],
                    crossrange_m: n.position_m[1],
                    altitude_m: n.position_m[2],
                    horizontal_speed_m_s: n.velocity_m_s[0].hypot(n.velocity_m_s[1]),
                    vertical_speed_m_s: n.velocity_m_s[2],
                    mass_kg: n.mass_kg,
                    thrust_n: tn,
                    thrust_angle_from_vertical_deg: if tn > 0.0 {
                        (t[2] / tn).clamp(-1.0, 1.0).acos().to_degrees()
                    } else {
                        0.0
                    },
                }
            })
            .collect(),
    }
}

fn text_of(o: &LandOut) -> String {
    let mut t = String::new();
    if o.status != "solved" {
        let _ = writeln!(t, "status: infeasible — {}", o.reason);
        return t;
    }
    let _ = writeln!(
        t,
        "status: solved — propellant {:.2} kg, t_f {:.2} s; re-flown with the true drag: \
         touchdown {:.3} m/s at {:.2} m",
        o.propellant_kg,
        o.t_f_s,
        o.reflown_touchdown_speed_m_s,
        o.reflown.map_or(f64::NAN, |r| r.altitude_m)
    );
    let _ = writeln!(
        t,
        "solver: {} SOCPs ({} interior-point iterations; last: {}, {} iterations, residuals \
         {:.1e} / {:.1e}); drag fixed-point {} iterations, change {:.1e} m/s²; relaxation gap \
         {:.1e}",
        o.socp_solves,
        o.solver_iterations,
        o.solver_status,
        o.final_solver_iterations,
        o.primal_residual,
        o.dual_residual,
        o.drag_iterations,
        o.drag_residual_m_s2,
        o.relaxation_gap
    );
    let _ = writeln!(
        t,
        "{:>7} {:>10} {:>10} {:>9} {:>9} {:>10} {:>11} {:>7}",
        "t s", "downrange", "altitude", "v_h m/s", "v_z m/s", "mass kg", "thrust N", "angle"
    );
    let step = (o.nodes.len() / 10).max(1);
    for (k, n) in o.nodes.iter().enumerate() {
        if k % step == 0 || k + 1 == o.nodes.len() {
            let _ = writeln!(
                t,
                "{:>7.2} {:>10.1} {:>10.1} {:>9.2} {:>9.2} {:>10.1} {:>11.0} {:>6.1}°",
                n.t_s,
                n.downrange_m,
                n.altitude_m,
                n.horizontal_speed_m_s,
                n.vertical_speed_m_s,
                n.mass_kg,
                n.thrust_n,
                n.thrust_angle_from_vertical_deg
            );
        }
    }
    t
}
