//! `absrp-map`: Mg/CO2 propulsion tables and single rocket points.

use absrp_cli::{exit_with, parse_args, point};
use clap::{Parser, Subcommand};

/// ABSRP propulsion maps: equilibrium Mg/CO2 engine performance.
#[derive(Debug, Parser)]
#[command(name = "absrp-map", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// One rocket point: chamber, throat and exit table (or JSON) with I_SP and c*.
    #[command(allow_negative_numbers = true)]
    Point(point::PointArgs),
}

fn main() {
    let cli: Cli = parse_args();
    let out = match &cli.command {
        Command::Point(a) => point::run(a),
    };
    match out {
        Ok(text) => println!("{text}"),
        Err(e) => exit_with(e),
    }
}
