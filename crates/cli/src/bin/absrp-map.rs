//! `absrp-map`: Mg/CO2 propulsion maps and single rocket points.
//!
//! With no arguments it generates the default map set (the values of
//! `data/config/maps.toml`, built in) into `out/maps/`.

use absrp_cli::{exit_with, parse_args, Bar};
use absrp_jobs::droplet::DropletOptions;
use absrp_jobs::kinetics::{run_burn, run_ignition, run_profile, KineticsOptions, ProfileOptions};
use absrp_jobs::maps::{load_config, run_generate, run_inspect, GenerateOptions};
use absrp_jobs::point;
use absrp_kinetics::{Feed, Magnesium, StudyOptions};
use absrp_propmap::MapConfig;
use clap::{Parser, Subcommand};
use std::path::PathBuf;

/// ABSRP propulsion maps: equilibrium Mg/CO2 engine performance tables.
#[derive(Debug, Parser)]
#[command(name = "absrp-map", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// Also write every PNG plot as SVG beside it (same name, .svg).
    #[arg(long, global = true)]
    svg: bool,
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
        /// Make only shard I of N (1-based; every N-th O/F value) into --out, for `merge`
        /// (default: the Slurm array task from SLURM_ARRAY_TASK_ID, when set).
        #[arg(long)]
        shard: Option<String>,
        /// Do nothing when --out already holds this job's verified set (same config, thermo
        /// data and shard): for re-queued array tasks.
        #[arg(long)]
        resume: bool,
    },
    /// Join the shard directories of one sharded `generate` into the map set one unsharded
    /// run writes.
    Merge {
        /// The shard directories (each with its shard.json).
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        #[arg(long)]
        out: PathBuf,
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
        /// The output set (CSV, PNG and manifest.json), replaced whole [default:
        /// out/droplet/NAME, NAME from the config]
        #[arg(long)]
        out: Option<PathBuf>,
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
    /// One reactor run as a time history (CSV of T and species, PNG of T against time).
    #[command(allow_negative_numbers = true)]
    Profile(ProfileArgs),
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum MagnesiumArg {
    Gas,
    Solid,
}

#[derive(Debug, clap::Args)]
struct ProfileArgs {
    /// Pressure, Pa.
    #[arg(long)]
    p: f64,
    /// Oxidizer (CO2) temperature, K.
    #[arg(long = "t-ox")]
    t_ox: f64,
    /// Fuel temperature, K (default: the oxidizer temperature).
    #[arg(long = "t-fuel")]
    t_fuel: Option<f64>,
    /// Oxidizer-to-fuel mass ratio.
    #[arg(long, default_value_t = 4.0)]
    of: f64,
    /// Magnesium reactant: `solid` (thesis §2.4.2 enthalpy-equivalent start) or `gas`.
    #[arg(long, value_enum, default_value_t = MagnesiumArg::Solid)]
    magnesium: MagnesiumArg,
    /// Simulated time, s.
    #[arg(long, default_value_t = 0.1)]
    cap: f64,
    /// Constant-volume reactor instead of constant pressure.
    #[arg(long)]
    constant_volume: bool,
    /// Mechanism file (default: the bundled data/mechanisms/mg_co2.toml).
    #[arg(long)]
    mechanism: Option<PathBuf>,
    /// The output set (CSV, PNG and manifest.json), replaced whole [default:
    /// out/kinetics/NAME, NAME from --name]
    #[arg(long)]
    out: Option<PathBuf>,
    /// Output file stem.
    #[arg(long, default_value = "profile")]
    name: String,
}

#[derive(Debug, clap::Args)]
struct KineticsArgs {
    #[arg(long)]
    config: PathBuf,
    /// The output set (CSV, PNGs and manifest.json), replaced whole [default:
    /// out/kinetics/NAME, NAME from the config]
    #[arg(long)]
    out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

impl KineticsArgs {
    fn options(self) -> (KineticsOptions, Bar) {
        let o = KineticsOptions {
            config: self.config,
            out_dir: self.out,
        };
        (o, Bar::new(!self.quiet))
    }
}

fn main() {
    let cli: Cli = parse_args();
    absrp_jobs::plots::set_svg(cli.svg);
    let out = match cli.command {
        None => run_generate(
            GenerateOptions {
                config: MapConfig::default(),
                out_dir: None,
                thermo: None,
                shard: None,
                resume: false,
            },
            &Bar::new(true),
        ),
        Some(Command::Generate {
            config,
            out,
            thermo,
            quiet,
            shard,
            resume,
        }) => match config.as_deref().map(load_config).transpose() {
            Ok(c) => run_generate(
                GenerateOptions {
                    config: c.unwrap_or_default(),
                    out_dir: out,
                    thermo,
                    shard,
                    resume,
                },
                &Bar::new(!quiet),
            ),
            Err(e) => Err(e),
        },
        Some(Command::Merge { dirs, out }) => absrp_jobs::maps::run_merge(&dirs, &out),
        Some(Command::Inspect { file, json }) => run_inspect(&file, json),
        Some(Command::Point(a)) => point::run(&a),
        Some(Command::Droplet { config, out }) => absrp_jobs::droplet::run(DropletOptions {
            config,
            out_dir: out,
        }),
        Some(Command::Kinetics { study }) => match study {
            KineticsStudy::Ignition(a) => {
                let (o, bar) = a.options();
                run_ignition(o, &bar)
            }
            KineticsStudy::Burn(a) => {
                let (o, bar) = a.options();
                run_burn(o, &bar)
            }
            KineticsStudy::Profile(a) => run_profile(ProfileOptions {
                feed: Feed {
                    of_ratio: a.of,
                    p_pa: a.p,
                    t_oxidizer_k: a.t_ox,
                    t_fuel_k: a.t_fuel.unwrap_or(a.t_ox),
                    magnesium: match a.magnesium {
                        MagnesiumArg::Gas => Magnesium::Gas,
                        MagnesiumArg::Solid => Magnesium::Solid,
                    },
                },
                options: StudyOptions {
                    t_cap_s: a.cap,
                    constant_volume: a.constant_volume,
                    ..StudyOptions::default()
                },
                mechanism: a.mechanism,
                out_dir: a.out,
                name: a.name,
            }),
        },
    };
    match out {
        Ok(text) => absrp_cli::print_out(&text),
        Err(e) => exit_with(e),
    }
}
