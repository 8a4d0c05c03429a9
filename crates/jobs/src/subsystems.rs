//! `absrp-sweep subsystems compressor|tank`: the subsystem models of one state, the unit a
//! user can check by hand (`docs/SUBSYSTEMS.md`): the on-board compressor's power for a flow,
//! inlet temperature and pressure ratio; the tank for a mass of CO2 in a given state.

use crate::JobError;
use absrp_sizing::subsystems::storage::{StorageConfig, StoredState, TankShape};
use absrp_sizing::subsystems::{compressor_point, oxidizer_tank};
use std::fmt::Write as _;

/// `absrp-sweep subsystems ...`.
#[derive(Debug)]
#[cfg_attr(feature = "clap", derive(clap::Subcommand))]
pub enum SubsystemsCommand {
    /// Power to compress a CO2 stream (real CO2, polytropic) beside the thesis's Eqs 81–82.
    Compressor(CompressorArgs),
    /// Volume and mass of the tank that stores a mass of CO2.
    Tank(TankArgs),
}

#[derive(Debug)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
#[cfg_attr(feature = "clap", command(allow_negative_numbers = true))]
pub struct CompressorArgs {
    /// Mass flow compressed, kg/s.
    #[cfg_attr(feature = "clap", arg(long = "mdot-kg-s"))]
    pub mdot_kg_s: f64,
    /// Inlet stagnation temperature, K.
    #[cfg_attr(feature = "clap", arg(long = "t-in-k"))]
    pub t_in_k: f64,
    /// Pressure ratio (outlet / inlet, >= 1).
    #[cfg_attr(feature = "clap", arg(long = "pressure-ratio"))]
    pub pressure_ratio: f64,
    /// Polytropic efficiency (0, 1].
    #[cfg_attr(feature = "clap", arg(long, default_value_t = 0.90))]
    pub efficiency: f64,
    /// JSON instead of text.
    #[cfg_attr(feature = "clap", arg(long))]
    pub json: bool,
}

#[derive(Debug, Clone, Copy)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum StateArg {
    Liquid,
    Gas,
}

#[derive(Debug)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
#[cfg_attr(feature = "clap", command(allow_negative_numbers = true))]
pub struct TankArgs {
    /// CO2 stored, kg.
    #[cfg_attr(feature = "clap", arg(long = "mass-kg"))]
    pub mass_kg: f64,
    /// `liquid` (saturated at --temperature-k) or `gas` (at --pressure-pa).
    #[cfg_attr(feature = "clap", arg(long, value_enum, default_value_t = StateArg::Liquid))]
    pub state: StateArg,
    /// Store temperature, K.
    #[cfg_attr(feature = "clap", arg(long = "temperature-k", default_value_t = 250.0))]
    pub temperature_k: f64,
    /// Gas store pressure, Pa (gas only).
    #[cfg_attr(feature = "clap", arg(long = "pressure-pa"))]
    pub pressure_pa: Option<f64>,
    /// Cylinder of hemispherical heads with this overall length / diameter (default: sphere).
    #[cfg_attr(feature = "clap", arg(long = "length-over-diameter"))]
    pub length_over_diameter: Option<f64>,
    /// JSON instead of text.
    #[cfg_attr(feature = "clap", arg(long))]
    pub json: bool,
}

/// Run one `subsystems` subcommand: its text (or JSON) output.
pub fn run_subsystems(cmd: &SubsystemsCommand) -> Result<String, JobError> {
    match cmd {
        SubsystemsCommand::Compressor(a) => {
            let c = compressor_point(a.mdot_kg_s, a.t_in_k, a.pressure_ratio, a.efficiency)?;
            if a.json {
                return serde_json::to_string_pretty(&c)
                    .map_err(|e| JobError::failed(format!("JSON: {e}")));
            }
            let mut s = String::new();
            let _ = writeln!(
                s,
                "compressor: {:.3} kg/s of CO2 at {:.1} K by {:.3} (polytropic {:.3})",
                a.mdot_kg_s, a.t_in_k, a.pressure_ratio, a.efficiency
            );
            let _ = writeln!(s, "  shaft power (real CO2)  {:.6e} W", c.shaft_w);
            let _ = writeln!(
                s,
                "  specific work           {:.6e} J/kg",
                c.specific_work_j_kg
            );
            let _ = writeln!(s, "  outlet temperature      {:.2} K", c.t_out_k);
            let _ = writeln!(s, "  Eq 81 (isentropic, γ 1.30) {:.6e} W", c.eq81_w);
            let _ = write!(s, "  Eq 82 (isothermal)      {:.6e} W", c.eq82_w);
            Ok(s)
        }
        SubsystemsCommand::Tank(a) => {
            let cfg = StorageConfig {
                state: match a.state {
                    StateArg::Liquid => StoredState::Liquid,
                    StateArg::Gas => StoredState::Gas,
                },
                temperature_k: a.temperature_k,
                tank: match a.length_over_diameter {
                    Some(l) => TankShape::Cylinder {
                        length_over_diameter: l,
                    },
                    None => TankShape::Sphere {},
                },
                ..StorageConfig::default()
            };
            let t = oxidizer_tank(&cfg, a.mass_kg, a.pressure_pa)?;
            if a.json {
                return serde_json::to_string_pretty(&t)
                    .map_err(|e| JobError::failed(format!("JSON: {e}")));
            }
            let mut s = String::new();
            let _ = writeln!(
                s,
                "oxidizer store: {:.1} kg of CO2 as {} at {:.2} K, {:.1} kPa ({:.3} kg/m³)",
                a.mass_kg,
                match a.state {
                    StateArg::Liquid => "saturated liquid",
                    StateArg::Gas => "gas",
                },
                t.store.temperature_k,
                1e-3 * t.store.pressure_pa,
                t.store.density_kg_m3
            );
            let _ = writeln!(
                s,
                "  tank volume    {:.4} m³ (ullage {:.0} %)",
                t.tank.volume_m3,
                100.0 * cfg.ullage_fraction
            );
            let _ = writeln!(s, "  MEOP           {:.1} kPa", 1e-3 * t.tank.meop_pa);
            let _ = writeln!(s, "  diameter       {:.4} m", t.tank.diameter_m);
            let _ = write!(
                s,
                "  tank mass      {:.2} kg (PV/W {:.1} kJ/kg)",
                t.tank.mass_kg,
                1e-3 * cfg.pv_over_w_j_kg
            );
            Ok(s)
        }
    }
}
