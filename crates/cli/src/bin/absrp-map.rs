//! `absrp-map`: Mg/CO2 propulsion maps and single rocket points.
//!
//! With no arguments it generates the default map set (the values of
//! `data/config/maps.toml`, built in) into `out/maps/`.

use absrp_cli::droplet::DropletOptions;
use absrp_cli::kinetics::{run_burn, run_ignition, KineticsOptions};
use absrp_cli::maps::{load_config, run_generate, run_inspect, GenerateOptions};
use absrp_cli::{exit_with, parse_args, point};
use absrp_propmap::MapConfig;
use clap::{Parser, Subcommand};
use std::path::PathBuf;

/// ABSRP propulsion maps: equilibrium Mg/CO2 engine performance tables.
#[derive(Debug, Parser)]
#[command(name = "absrp-map", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Generate a map set from a TOML config (default: the built-in default set).
    Generate {
        /// Map-set config (see data/config/maps.toml).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Output directory (overrides output.dir).
        #[arg(long)]
        out: Option<PathBuf>,
        /// NASA-9 thermo file instead of the embedded database.
        #[arg(long)]
        thermo: Option<PathBuf>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Print the header of a map file.
    Inspect {
        file: PathBuf,
        /// Print the header as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Magnesium particle burn times against diameter (thesis Figs 26-27) from a TOML config
    /// (bundled: data/config/droplet_fig26.toml, droplet_fig27.toml).
    Droplet {
        #[arg(long)]
        config: PathBuf,
        /// Output directory for the CSV and PNG.
        #[arg(long, default_value = "out/droplet")]
        out: PathBuf,
    },
    /// Finite-rate Mg/CO2 kinetics studies (thesis §2.4): ignition delay (Fig 22) and
    /// burning time (Fig 23) from a TOML config (bundled: data/config/kinetics_fig22.toml,
    /// kinetics_fig23.toml).
    Kinetics {
        #[command(subcommand)]
        study: KineticsStudy,
    },
    /// One rocket point: chamber, throat and exit table (or JSON) with I_SP and c*.
    #[command(allow_negative_numbers = true)]
    Point(point::PointArgs),
}

#[derive(Debug, Subcommand)]
enum KineticsStudy {
    /// Ignition delay over compression pressure ratio and fuel preheat at trajectory points.
    Ignition(KineticsArgs),
    /// Burning time of an established flame over initial temperature and pressure.
    Burn(KineticsArgs),
}

#[derive(Debug, clap::Args)]
struct KineticsArgs {
    #[arg(long)]
    config: PathBuf,
    /// Output directory for the CSV and PNG files.
    #[arg(long, default_value = "out/kinetics")]
    out: PathBuf,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

impl KineticsArgs {
    fn options(self) -> KineticsOptions {
        KineticsOptions {
            config: self.config,
            out_dir: self.out,
            progress: !self.quiet,
        }
    }
}

fn main() {
    let cli: Cli = parse_args();
    let out = match cli.command {
        None => run_generate(GenerateOptions {
            config: MapConfig::default(),
            out_dir: None,
            thermo: None,
            progress: true,
        }),
        Some(Command::Generate {
            config,
            out,
            thermo,
            quiet,
        }) => match config.as_deref().map(load_config).transpose() {
            Ok(c) => run_generate(GenerateOptions {
                config: c.unwrap_or_default(),
                out_dir: out,
                thermo,
                progress: !quiet,
            }),
            Err(e) => Err(e),
        },
        Some(Command::Inspect { file, json }) => run_inspect(&file, json),
        Some(Command::Point(a)) => point::run(&a),
        Some(Command::Droplet { config, out }) => absrp_cli::droplet::run(DropletOptions {
            config,
            out_dir: out,
        }),
        Some(Command::Kinetics { study }) => match study {
            KineticsStudy::Ignition(a) => run_ignition(a.options()),
            KineticsStudy::Burn(a) => run_burn(a.options()),
        },
    };
    match out {
        Ok(text) => println!("{}", text.trim_end()),
        Err(e) => exit_with(e),
    }
}
