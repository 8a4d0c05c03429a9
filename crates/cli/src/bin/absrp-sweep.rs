//! `absrp-sweep`: design sweeps (thesis Chapter 4) and single trajectories.
//!
//! With no arguments it runs the bundled default sweep (`data/config/sweep_default.toml`:
//! the favourable designs of thesis Table 10) into `out/sweep/`.
// The `///` comments here are the --help text (clap): <out> there names the user's output directory, not an HTML tag.
#![allow(rustdoc::invalid_html_tags)]

use absrp_cli::{exit_with, parse_args, Bar};
use absrp_jobs::fly::{run_fly, FlyOptions};
use absrp_jobs::land::{run_land, LandOptions};
use absrp_jobs::mc::{run_mc, McOptions};
use absrp_jobs::sweep::{run, SweepOptions};
use clap::{Parser, Subcommand};
use std::path::PathBuf;

/// ABSRP design sweeps and trajectories.
#[derive(Debug, Parser)]
#[command(name = "absrp-sweep", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// Also write every PNG plot as SVG beside it (same name, .svg).
    #[arg(long, global = true)]
    svg: bool,
}

/// Flags every study takes (sweep, Monte Carlo, exploration).
#[derive(Debug, clap::Args)]
struct JobArgs {
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Read the propulsion maps from this directory (written by absrp-map generate or
    /// absrp-sweep maps) instead of the map cache.
    #[arg(long)]
    maps: Option<PathBuf>,
    /// Run only shard I of N (1-based; e.g. 2/8) into --out, for `merge` (default: the Slurm
    /// array task from SLURM_ARRAY_TASK_ID, when set).
    #[arg(long)]
    shard: Option<String>,
    /// Do nothing when --out already holds this job's verified set (same inputs, seed and
    /// shard): for re-queued array tasks.
    #[arg(long)]
    resume: bool,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a design sweep from a TOML config (bundled: data/config/sweep_default.toml,
    /// sweep_lhs.toml, sweep_sensitivity.toml, sweep_sensitivity_expanded.toml).
    Run {
        #[arg(long)]
        config: Option<PathBuf>,
        /// Output directory for summary.csv, convergence.csv, sweep.mcap and the PNGs.
        #[arg(long, default_value = "out/sweep")]
        out: PathBuf,
        #[command(flatten)]
        job: JobArgs,
    },
    /// Fly one trajectory from a TOML vehicle/trajectory description
    /// (bundled: data/config/fly_absrp_only.toml, fly_rocket_only.toml, fly_first_order.toml).
    Fly {
        #[arg(long)]
        config: PathBuf,
        /// The flight's output set: CSV, MCAP, PNG, the JSON summary and manifest.json
        /// (default: out/fly/<name>, one directory per flight).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Propulsion map file for the ABSRP engine (overrides engine.map_file).
        #[arg(long)]
        map: Option<PathBuf>,
    },
    /// Monte Carlo dispersion analysis of one flown design (bundled:
    /// data/config/mc_absrp_only.toml, mc_rocket_impulsive.toml, mc_rocket_only.toml).
    Mc {
        #[arg(long)]
        config: PathBuf,
        /// Number of runs (overrides the config's `runs`).
        #[arg(long)]
        runs: Option<usize>,
        /// Random seed (overrides the config's `seed`).
        #[arg(long)]
        seed: Option<u64>,
        /// Output directory for runs.csv, mc_summary.json, mc.mcap and the PNGs.
        #[arg(long, default_value = "out/mc")]
        out: PathBuf,
        /// Fly only run K of the set again (same inputs, same flight) and write its whole
        /// trajectory as <out>/run_K.csv, with its events and failure in words.
        #[arg(long, value_name = "K")]
        replay: Option<usize>,
        #[command(flatten)]
        job: JobArgs,
    },
    /// The propulsion-system exploration study of thesis §4.3 (bundled:
    /// data/config/explore_43.toml, the default): engine metrics over a full factorial,
    /// variance shares per design variable, response surfaces, Fig 41 plots.
    Explore {
        #[arg(long)]
        config: Option<PathBuf>,
        /// Output directory for points.csv, anova.csv, fits.csv, explore_summary.json,
        /// explore.mcap and the PNGs.
        #[arg(long, default_value = "out/explore")]
        out: PathBuf,
        #[command(flatten)]
        job: JobArgs,
    },
    /// Write the propulsion maps a sweep config's designs need into one directory, for
    /// `run --maps DIR` (the map step of a cluster pipeline; sharded over the O/F values).
    Maps {
        #[arg(long)]
        config: Option<PathBuf>,
        #[arg(long)]
        out: PathBuf,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Make only every N-th map, from the I-th (1-based; default: the Slurm array task).
        #[arg(long)]
        shard: Option<String>,
    },
    /// Join the shard directories of one sharded job (`run`, `mc` or `explore --shard`) into
    /// the files a single unsharded run writes.
    Merge {
        /// The shard directories (each with its shard.json).
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        #[arg(long)]
        out: PathBuf,
    },
    /// Check output sets (of run, mc, explore, their shards and merges, absrp-map generate):
    /// every file its manifest.json lists present with its size and SHA-256; exit 2 if not.
    Verify {
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
    },
    /// The ABSRP engine's subsystem models at one state (docs/SUBSYSTEMS.md): compressor
    /// power for a flow and pressure ratio, the tank for a mass of CO2.
    Subsystems {
        #[command(subcommand)]
        what: absrp_jobs::subsystems::SubsystemsCommand,
    },
    /// One fuel-optimal landing-guidance solve from a state over a flat planet
    /// (bundled: data/config/land_example.toml); exits 1 when no landing exists.
    Land {
        #[arg(long)]
        config: PathBuf,
        /// JSON instead of text.
        #[arg(long)]
        json: bool,
    },
}

fn main() {
    let cli: Cli = parse_args();
    absrp_jobs::plots::set_svg(cli.svg);
    if let Some(Command::Land { config, json }) = &cli.command {
        match run_land(&LandOptions {
            config: config.clone(),
            json: *json,
        }) {
            Ok((text, landed)) => {
                absrp_cli::print_out(&text);
                std::process::exit(if landed { 0 } else { absrp_cli::EXIT_FAILED });
            }
            Err(e) => exit_with(e),
        }
    }
    let out = match cli.command {
        None => run(
            SweepOptions {
                config: None,
                out_dir: "out/sweep".into(),
                threads: None,
                maps: None,
                shard: None,
                resume: false,
            },
            &Bar::new(true),
        ),
        Some(Command::Run { config, out, job }) => run(
            SweepOptions {
                config,
                out_dir: out,
                threads: job.threads,
                maps: job.maps,
                shard: job.shard,
                resume: job.resume,
            },
            &Bar::new(!job.quiet),
        ),
        Some(Command::Fly { config, out, map }) => match run_fly(FlyOptions {
            config,
            out_dir: out,
            map,
        }) {
            Ok((text, true)) => Ok(text),
            Ok((text, false)) => {
                absrp_cli::print_out(&text);
                std::process::exit(absrp_cli::EXIT_FAILED);
            }
            Err(e) => Err(e),
        },
        Some(Command::Mc {
            config,
            runs,
            seed,
            out,
            replay,
            job,
        }) => run_mc(
            McOptions {
                config,
                runs,
                seed,
                out_dir: out,
                threads: job.threads,
                maps: job.maps,
                shard: job.shard,
                replay,
                resume: job.resume,
            },
            &Bar::new(!job.quiet),
        ),
        Some(Command::Explore { config, out, job }) => absrp_jobs::explore::run_explore(
            absrp_jobs::explore::ExploreOptions {
                config,
                out_dir: out,
                threads: job.threads,
                maps: job.maps,
                shard: job.shard,
                resume: job.resume,
            },
            &Bar::new(!job.quiet),
        ),
        Some(Command::Maps {
            config,
            out,
            threads,
            quiet,
            shard,
        }) => absrp_jobs::sweep_maps::run_sweep_maps(
            absrp_jobs::sweep_maps::SweepMapsOptions {
                config,
                out_dir: out,
                threads,
                shard,
            },
            &Bar::new(!quiet),
        ),
        Some(Command::Merge { dirs, out }) => absrp_jobs::merge::merge_any(&dirs, &out),
        Some(Command::Verify { dirs }) => absrp_jobs::outset::verify_text(&dirs),
        Some(Command::Subsystems { what }) => absrp_jobs::subsystems::run_subsystems(&what),
        Some(Command::Land { .. }) => unreachable!("handled above"),
    };
    match out {
        Ok(text) => absrp_cli::print_out(&text),
        Err(e) => exit_with(e),
    }
}
