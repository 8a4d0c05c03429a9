//! `absrp-sweep`: trajectories and (arriving with the sizing crate) design sweeps.

use absrp_cli::fly::{run_fly, FlyOptions};
use absrp_cli::{exit_with, parse_args};
use clap::{Parser, Subcommand};
use std::path::PathBuf;

/// ABSRP trajectories and design sweeps.
#[derive(Debug, Parser)]
#[command(name = "absrp-sweep", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Fly one trajectory from a TOML vehicle/trajectory description
    /// (bundled: data/config/fly_absrp_only.toml, fly_rocket_only.toml, fly_first_order.toml).
    Fly {
        #[arg(long)]
        config: PathBuf,
        /// Output directory for CSV, MCAP, PNG and the JSON summary.
        #[arg(long, default_value = "out/fly")]
        out: PathBuf,
        /// Propulsion map file for the ABSRP engine (overrides engine.map_file).
        #[arg(long)]
        map: Option<PathBuf>,
    },
}

fn main() {
    let cli: Cli = parse_args();
    let out = match cli.command {
        Command::Fly { config, out, map } => run_fly(FlyOptions {
            config,
            out_dir: out,
            map,
        }),
    };
    match out {
        Ok(text) => println!("{}", text.trim_end()),
        Err(e) => exit_with(e),
    }
}
