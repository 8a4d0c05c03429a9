//! `absrp-map point`: one rocket point, printed as a CEA-like table or JSON.

use crate::JobError;
use absrp_thermo::{
    CombustionModel, ExitCondition, Expansion, FuelPhase, Oxidizer, Propellant, Rocket,
    RocketPerformance, Station, ThermoDb, AREA_RATIO_MAX, CONDENSED_EXTRAPOLATION_K,
};
use serde::Serialize;
use std::fmt::Write as _;

/// Arguments of `absrp-map point` (SI units: Pa, K).
#[derive(Debug)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
pub struct PointArgs {
    /// Oxidizer-to-fuel mass ratio (> 0).
    #[cfg_attr(feature = "clap", arg(long))]
    pub of: f64,
    /// Combustion (chamber) pressure, Pa.
    #[cfg_attr(feature = "clap", arg(long = "p-comb"))]
    pub p_comb: f64,
    /// Nozzle exit pressure, Pa (below the chamber pressure); or give --area-ratio.
    #[cfg_attr(
        feature = "clap",
        arg(
            long = "p-exp",
            required_unless_present = "area_ratio",
            conflicts_with = "area_ratio"
        )
    )]
    pub p_exp: Option<f64>,
    /// Nozzle exit-to-throat area ratio A_e/A_t in [1, 1e5], supersonic branch (CEA's
    /// `supar`): the exit pressure is solved for; instead of --p-exp.
    #[cfg_attr(feature = "clap", arg(long = "area-ratio"))]
    pub area_ratio: Option<f64>,
    /// Fuel temperature, K.
    #[cfg_attr(feature = "clap", arg(long = "t-fuel", default_value_t = 298.15))]
    pub t_fuel: f64,
    /// Oxidizer temperature, K.
    #[cfg_attr(feature = "clap", arg(long = "t-ox", default_value_t = 200.0))]
    pub t_ox: f64,
    /// Magnesium phase: `condensed` (Mg(cr) to 923 K, then Mg(L)) or `gas`.
    #[cfg_attr(feature = "clap", arg(long = "fuel-phase", value_enum, default_value_t = FuelPhaseArg::Condensed))]
    pub fuel_phase: FuelPhaseArg,
    /// Oxidizer: `co2`, or `mars` (95.32 % CO2, 2.7 % N2, 1.6 % Ar, 0.13 % O2 by volume).
    #[cfg_attr(feature = "clap", arg(long, value_enum, default_value_t = OxidizerArg::Co2))]
    pub oxidizer: OxidizerArg,
    /// Chamber model: `cp` (constant pressure) or `cv` (constant volume).
    #[cfg_attr(feature = "clap", arg(long, value_enum, default_value_t = ModelArg::Cp))]
    pub model: ModelArg,
    /// Freeze the composition at the chamber instead of shifting equilibrium.
    #[cfg_attr(feature = "clap", arg(long))]
    pub frozen: bool,
    /// NASA-9 thermo file to use instead of the embedded Mg–C–O–N–Ar database.
    #[cfg_attr(feature = "clap", arg(long))]
    pub thermo: Option<std::path::PathBuf>,
    /// Print one JSON object instead of the table.
    #[cfg_attr(feature = "clap", arg(long))]
    pub json: bool,
}

#[derive(Debug, Clone, Copy)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum FuelPhaseArg {
    Condensed,
    Gas,
}
#[derive(Debug, Clone, Copy)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum OxidizerArg {
    Co2,
    Mars,
}
#[derive(Debug, Clone, Copy)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum ModelArg {
    Cp,
    Cv,
}

#[derive(Serialize)]
struct PointJson<'a> {
    inputs: Inputs<'a>,
    chamber: &'a Station,
    throat: &'a Station,
    exit: &'a Station,
    isp_s: f64,
    isp_eff_s: f64,
    isp_vac_s: f64,
    cstar_m_s: f64,
    cf: f64,
    supersonic: bool,
    converged: bool,
    iterations: usize,
}

#[derive(Serialize)]
struct Inputs<'a> {
    fuel: &'a str,
    oxidizer: &'a str,
    of: f64,
    p_comb_pa: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    p_exp_pa: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    area_ratio: Option<f64>,
    t_fuel_k: f64,
    t_ox_k: f64,
    model: CombustionModel,
    expansion: Expansion,
}

/// Highest combustion pressure evaluated, Pa (1000 bar; the propulsion map's grid ceiling).
const P_COMB_MAX_PA: f64 = 1e8;

fn positive(field: &str, v: f64, what: &str) -> Result<(), JobError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(JobError::input(format!(
            "invalid {field} = {}: {what} must be finite and > 0",
            absrp_core::display_number(v)
        )))
    }
}

/// Run the point calculation; returns the text to print.
pub fn run(a: &PointArgs) -> Result<String, JobError> {
    match compute(a, false)? {
        Computed::Value(_) => Err(JobError::failed("point: a value instead of text")),
        Computed::Text(t) => Ok(t),
    }
}

/// The point as the JSON value `absrp-map point --json` prints (whatever `a.json` says).
pub fn point_value(a: &PointArgs) -> Result<serde_json::Value, JobError> {
    let a = PointArgs {
        json: true,
        thermo: a.thermo.clone(),
        ..*a
    };
    match compute(&a, true)? {
        Computed::Value(j) => Ok(j),
        Computed::Text(_) => Err(JobError::failed("point: text instead of a value")),
    }
}

enum Computed {
    Value(serde_json::Value),
    Text(String),
}

/// The inputs of one point checked against their ranges (messages name the CLI flags).
fn validate(a: &PointArgs) -> Result<ExitCondition, JobError> {
    if !(absrp_core::OF_MIN..=absrp_core::OF_MAX).contains(&a.of) {
        return Err(JobError::input(format!(
            "invalid --of = {}: the oxidizer-to-fuel mass ratio must be in {}..={}",
            absrp_core::display_number(a.of),
            absrp_core::OF_MIN,
            absrp_core::OF_MAX
        )));
    }
    positive("--p-comb", a.p_comb, "combustion pressure (Pa)")?;
    // the same ceiling as a propulsion map's grid (`grid.p_comb_max_pa`)
    if a.p_comb > P_COMB_MAX_PA {
        return Err(JobError::input(format!(
            "invalid --p-comb = {} Pa: the combustion pressure must be in (0, {P_COMB_MAX_PA:e}] Pa",
            absrp_core::display_number(a.p_comb)
        )));
    }
    let exit = match (a.p_exp, a.area_ratio) {
        (Some(p_exp), None) => {
            positive("--p-exp", p_exp, "expansion pressure (Pa)")?;
            if p_exp >= a.p_comb {
                return Err(JobError::input(format!(
                    "invalid --p-exp = {} Pa: must be below --p-comb = {} Pa for a supersonic nozzle",
                    p_exp, a.p_comb
                )));
            }
            ExitCondition::Pressure(p_exp)
        }
        (None, Some(eps)) => {
            if !(eps.is_finite() && (1.0..=AREA_RATIO_MAX).contains(&eps)) {
                return Err(JobError::input(format!(
                    "invalid --area-ratio = {}: the exit-to-throat area ratio must be in [1, {AREA_RATIO_MAX:e}] (supersonic nozzle)",
                    absrp_core::display_number(eps)
                )));
            }
            ExitCondition::AreaRatio(eps)
        }
        _ => {
            return Err(JobError::input(
                "give one of --p-exp (exit pressure, Pa) and --area-ratio (A_e/A_t)",
            ))
        }
    };
    positive("--t-fuel", a.t_fuel, "fuel temperature (K)")?;
    positive("--t-ox", a.t_ox, "oxidizer temperature (K)")?;
    Ok(exit)
}

fn fuel_phase(a: &PointArgs) -> FuelPhase {
    match a.fuel_phase {
        FuelPhaseArg::Condensed => FuelPhase::Condensed,
        FuelPhaseArg::Gas => FuelPhase::Gas,
    }
}

fn oxidizer(a: &PointArgs) -> Oxidizer {
    match a.oxidizer {
        OxidizerArg::Co2 => Oxidizer::Co2,
        OxidizerArg::Mars => Oxidizer::Mars,
    }
}

/// The rocket performance of one point on the thermo data `db` (`a.thermo` is not read:
/// the caller loads it once for many points), its inputs checked first.
pub fn performance(a: &PointArgs, db: &ThermoDb) -> Result<RocketPerformance, JobError> {
    let exit = validate(a)?;
    performance_and_fuel(a, exit, db).map(|(p, _)| p)
}

/// The performance of the checked point `a` with its exit `exit`, and the fuel species the
/// reactants were formed from.
fn performance_and_fuel(
    a: &PointArgs,
    exit: ExitCondition,
    db: &ThermoDb,
) -> Result<(RocketPerformance, String), JobError> {
    let model = match a.model {
        ModelArg::Cp => CombustionModel::Cp,
        ModelArg::Cv => CombustionModel::Cv,
    };
    let expansion = if a.frozen {
        Expansion::Frozen
    } else {
        Expansion::Shifting
    };
    let prop = Propellant::magnesium(db, fuel_phase(a), a.t_fuel, oxidizer(a), a.t_ox, a.of)?;
    let r = prop.reactants(db)?;
    let rocket = Rocket::new(db, &r)?;
    let perf = rocket.performance_at(&r, a.of, a.p_comb, &[exit], model, expansion)?;
    Ok((perf, prop.fuel[0].species.clone()))
}

/// The point as text (the table, or JSON with `a.json`) or, with `as_value`, as a value.
fn compute(a: &PointArgs, as_value: bool) -> Result<Computed, JobError> {
    // the inputs before the thermo file: bad input is named before a file is read
    let exit = validate(a)?;
    let db = match &a.thermo {
        Some(p) => ThermoDb::from_path(p)?,
        None => ThermoDb::embedded(),
    };
    let (perf, fuel) = performance_and_fuel(a, exit, &db)?;
    let fuel = fuel.as_str();
    let (model, expansion) = (perf.model, perf.expansion);
    let oxs = match oxidizer(a) {
        Oxidizer::Co2 => "CO2",
        Oxidizer::Mars => "Mars air",
    };
    if a.json {
        let j = PointJson {
            inputs: Inputs {
                fuel,
                oxidizer: oxs,
                of: a.of,
                p_comb_pa: a.p_comb,
                p_exp_pa: a.p_exp,
                area_ratio: a.area_ratio,
                t_fuel_k: a.t_fuel,
                t_ox_k: a.t_ox,
                model,
                expansion,
            },
            chamber: &perf.chamber,
            throat: &perf.throat,
            exit: &perf.exits[0],
            isp_s: perf.isp_s,
            isp_eff_s: perf.isp_eff_s,
            isp_vac_s: perf.isp_vac_s,
            cstar_m_s: perf.cstar_m_s,
            cf: perf.cf,
            supersonic: perf.supersonic,
            converged: perf.converged,
            iterations: perf.iterations,
        };
        let e = |e: serde_json::Error| JobError::failed(e.to_string());
        return if as_value {
            serde_json::to_value(&j).map(Computed::Value).map_err(e)
        } else {
            serde_json::to_string_pretty(&j)
                .map(Computed::Text)
                .map_err(e)
        };
    }
    Ok(Computed::Text(table(&perf, fuel, a.t_fuel, oxs, a.t_ox)))
}

fn table(p: &RocketPerformance, fuel: &str, t_fuel: f64, ox: &str, t_ox: f64) -> String {
    let mut s = String::new();
    let model = match p.model {
        CombustionModel::Cp => "constant-pressure",
        CombustionModel::Cv => "constant-volume",
    };
    let exp = match p.expansion {
        Expansion::Shifting => "shifting equilibrium",
        Expansion::Frozen => "frozen composition",
    };
    let _ = writeln!(
        s,
        " ABSRP rocket point: {fuel} at {t_fuel:.2} K + {ox} at {t_ox:.2} K, O/F {:.4}\n {model} chamber, {exp} expansion\n",
        p.of_ratio
    );
    let st = [&p.chamber, &p.throat, &p.exits[0]];
    let _ = writeln!(
        s,
        " {:<26}{:>13}{:>13}{:>13}",
        "", "CHAMBER", "THROAT", "EXIT"
    );
    let mut row = |name: &str, f: &dyn Fn(&Station) -> String| {
        let _ = writeln!(
            s,
            " {:<26}{:>13}{:>13}{:>13}",
            name,
            f(st[0]),
            f(st[1]),
            f(st[2])
        );
    };
    row("P, bar", &|x| format!("{:.5}", x.p_pa * 1e-5));
    row("T, K", &|x| format!("{:.2}", x.t_k));
    row("RHO, kg/m^3", &|x| format!("{:.5e}", x.rho_kg_m3));
    row("H, kJ/kg", &|x| format!("{:.2}", x.h_j_kg * 1e-3));
    row("S, kJ/(kg K)", &|x| format!("{:.4}", x.s_j_kg_k * 1e-3));
    row("M, (1/n) kg/kmol", &|x| {
        format!("{:.3}", x.molar_mass_kg_mol * 1e3)
    });
    row("MW gas, kg/kmol", &|x| {
        format!("{:.3}", x.gas_molar_mass_kg_mol * 1e3)
    });
    row("Cp eq, kJ/(kg K)", &|x| match x.cp_equilibrium_j_kg_k {
        Some(c) => format!("{:.4}", c * 1e-3),
        None => "plateau".into(),
    });
    row("Cp frozen, kJ/(kg K)", &|x| {
        format!("{:.4}", x.cp_frozen_j_kg_k * 1e-3)
    });
    row("GAMMAs", &|x| format!("{:.4}", x.gamma_s));
    row("SON VEL, m/s", &|x| format!("{:.2}", x.sound_speed_m_s));
    row("VELOCITY, m/s", &|x| format!("{:.2}", x.velocity_m_s));
    row("MACH", &|x| format!("{:.4}", x.mach));
    row("MDOT/A, kg/(m^2 s)", &|x| {
        format!("{:.3}", x.mdot_per_area_kg_m2s)
    });
    row("AE/AT", &|x| {
        if x.area_ratio > 0.0 {
            format!("{:.4}", x.area_ratio)
        } else {
            "-".into()
        }
    });
    row("CONDENSED MASS FRACTION", &|x| {
        format!("{:.5}", x.condensed_mass_fraction)
    });
    row("PHASE PLATEAU", &|x| {
        x.plateau.clone().unwrap_or_else(|| "-".into())
    });
    let _ = writeln!(s, "\n PERFORMANCE");
    let _ = writeln!(s, " {:<26}{:>13.2}", "CSTAR, m/s", p.cstar_m_s);
    let _ = writeln!(s, " {:<26}{:>13.4}", "CF", p.cf);
    let _ = writeln!(s, " {:<26}{:>13.2}", "ISP, s", p.isp_s);
    let _ = writeln!(s, " {:<26}{:>13.2}", "ISP vac, s", p.isp_vac_s);
    let _ = writeln!(s, " {:<26}{:>13.2}", "ISP eff = ISP (1+OF), s", p.isp_eff_s);
    if !p.supersonic {
        let _ = writeln!(
            s,
            " note: the exit pressure is above the throat pressure (subsonic nozzle)"
        );
    }
    let _ = writeln!(s, "\n MOLE FRACTIONS (> 1e-5)");
    let names: Vec<String> = {
        let mut v: Vec<String> = Vec::new();
        for x in st {
            for (n, f) in &x.composition {
                if *f > 1e-5 && !v.contains(n) {
                    v.push(n.clone());
                }
            }
        }
        v
    };
    for n in names {
        let get = |x: &Station| {
            x.composition
                .iter()
                .find(|(m, _)| *m == n)
                .map(|(_, f)| *f)
                .unwrap_or(0.0)
        };
        let _ = writeln!(
            s,
            " {:<26}{:>13.5e}{:>13.5e}{:>13.5e}",
            n,
            get(st[0]),
            get(st[1]),
            get(st[2])
        );
    }
    for (name, st) in [
        ("chamber", &p.chamber),
        ("throat", &p.throat),
        ("exit", &p.exits[0]),
    ] {
        if !st.extrapolated.is_empty() {
            let _ = writeln!(
                s,
                "\n note: at the {name} ({:.2} K), {} used below the start of their data \
                 (lowest interval extrapolated, at most {CONDENSED_EXTRAPOLATION_K:.0} K)",
                st.t_k,
                st.extrapolated.join(", ")
            );
        }
    }
    let _ = writeln!(
        s,
        "\n converged: {} ({} equilibrium iterations)",
        p.converged, p.iterations
    );
    s
}
