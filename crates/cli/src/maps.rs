//! `absrp-map` (default job), `absrp-map generate`, `absrp-map inspect`.

use crate::{plots, CliError};
use absrp_propmap::{generate, map_file_name, MapConfig, PropMap, PropMapError};
use absrp_thermo::ThermoDb;
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

impl From<PropMapError> for CliError {
    fn from(e: PropMapError) -> Self {
        match e {
            PropMapError::Config(_) | PropMapError::Exists(_) | PropMapError::Format { .. } => {
                CliError::input(e.to_string())
            }
            PropMapError::Io { .. } => CliError::input(e.to_string()),
            _ => CliError::failed(e.to_string()),
        }
    }
}

/// Options of a generation run.
pub struct GenerateOptions {
    pub config: MapConfig,
    pub out_dir: Option<PathBuf>,
    pub thermo: Option<PathBuf>,
    pub progress: bool,
}

#[derive(Serialize)]
struct MapSummary {
    file: String,
    of: f64,
    model: String,
    points_solved: usize,
    failures: usize,
    roundtrip_p_exp_max_rel: f64,
    roundtrip_p_exp_rms_rel: f64,
    roundtrip_mdot_max_rel: f64,
    roundtrip_uncovered: usize,
    failure_examples: Vec<String>,
}

#[derive(Serialize)]
struct Summary {
    tool_version: &'static str,
    out_dir: String,
    grid: absrp_propmap::config::GridConfig,
    maps: Vec<MapSummary>,
    points_solved: usize,
    failures: usize,
    seconds_generate: f64,
    seconds_total: f64,
    plots: Vec<String>,
}

/// The file `absrp-map generate` writes last into a map directory: the maps of the complete
/// set with their sizes and checksums. A directory without it holds an interrupted set.
pub const MANIFEST: &str = "manifest.json";

/// Read and validate a map config file.
pub fn load_config(path: &Path) -> Result<MapConfig, CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::input(format!("cannot read config {}: {e}", path.display())))?;
    MapConfig::from_toml(&text).map_err(|e| CliError::input(format!("{}: {e}", path.display())))
}

/// Generate, write, plot and summarise a map set; returns the text summary.
pub fn run_generate(opts: GenerateOptions) -> Result<String, CliError> {
    let t0 = Instant::now();
    let mut cfg = opts.config;
    if let Some(d) = &opts.out_dir {
        cfg.output.dir = d.display().to_string();
    }
    cfg.validate()?;
    let db = match &opts.thermo {
        Some(p) => ThermoDb::from_path(p)?,
        None => ThermoDb::embedded(),
    };
    let dir = PathBuf::from(&cfg.output.dir);
    // refuse before any work if a map would be overwritten against the config
    if !cfg.output.overwrite {
        for &of in &cfg.propellant.of {
            for &m in &cfg.propellant.models {
                let p = dir.join(absrp_propmap::generate::map_file_name_for(
                    cfg.propellant.oxidizer,
                    of,
                    m,
                ));
                if p.exists() {
                    return Err(CliError::input(format!(
                        "{} exists and output.overwrite = false; remove it or set overwrite = true",
                        p.display()
                    )));
                }
            }
        }
    }
    let total_rows = cfg.propellant.of.len() * cfg.grid.n_p_comb;
    let bar = if opts.progress {
        ProgressBar::new(total_rows as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{msg:>10} [{bar:40}] {pos}/{len} rows ({eta} left)")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_message("solving");
    let maps = generate(&db, &cfg, &|done, _| bar.set_position(done as u64))?;
    bar.finish_and_clear();
    let t_gen = t0.elapsed().as_secs_f64();
    crate::clean_stale_temps(&dir);
    std::fs::create_dir_all(&dir)
        .map_err(|e| CliError::input(format!("cannot create {}: {e}", dir.display())))?;
    // the set is complete only once its manifest is written, last. An old manifest is removed
    // as soon as this run has written its first map (not before: a run refused at its first
    // map must not touch another run's set), so it never stands beside a mix of maps; the
    // manifest's checksums tell a reader which maps are its own
    let manifest_path = dir.join(MANIFEST);
    let mut summaries = Vec::new();
    let mut manifest_maps = Vec::new();
    for (k, m) in maps.iter().enumerate() {
        let name = map_file_name(m);
        let bytes = m.to_bytes()?;
        let crc = u32::from_le_bytes(bytes[bytes.len() - 4..].try_into().expect("4 bytes"));
        absrp_propmap::format::write_atomic(&dir.join(&name), &bytes, cfg.output.overwrite)?;
        if k == 0 && manifest_path.exists() {
            std::fs::remove_file(&manifest_path).map_err(|e| {
                CliError::failed(format!("cannot remove {}: {e}", manifest_path.display()))
            })?;
        }
        manifest_maps.push(serde_json::json!({
            "file": name,
            "of": m.of_ratio(),
            "model": m.model().name(),
            "bytes": bytes.len(),
            "crc32": format!("{crc:08x}"),
        }));
        let s = &m.header.stats;
        summaries.push(MapSummary {
            file: name,
            of: m.of_ratio(),
            model: m.model().name().into(),
            points_solved: s.points_solved,
            failures: s.failures,
            roundtrip_p_exp_max_rel: s.roundtrip_p_exp_max_rel,
            roundtrip_p_exp_rms_rel: s.roundtrip_p_exp_rms_rel,
            roundtrip_mdot_max_rel: s.roundtrip_mdot_max_rel,
            roundtrip_uncovered: s.roundtrip_uncovered,
            failure_examples: s.failure_examples.clone(),
        });
    }
    let mut plot_files = Vec::new();
    if cfg.output.plots {
        let pdir = dir.join("plots");
        crate::clean_stale_temps(&pdir);
        std::fs::create_dir_all(&pdir)
            .map_err(|e| CliError::input(format!("cannot create {}: {e}", pdir.display())))?;
        for m in &maps {
            let stem = map_file_name(m).trim_end_matches(".map").to_string();
            for p in plots::map_figures(&pdir, &stem, m)? {
                plot_files.push(p.display().to_string());
            }
        }
    }
    let summary = Summary {
        tool_version: env!("CARGO_PKG_VERSION"),
        out_dir: dir.display().to_string(),
        grid: cfg.grid.clone(),
        points_solved: summaries.iter().map(|s| s.points_solved).sum(),
        failures: summaries.iter().map(|s| s.failures).sum(),
        maps: summaries,
        seconds_generate: t_gen,
        seconds_total: t0.elapsed().as_secs_f64(),
        plots: plot_files,
    };
    let json = serde_json::to_vec_pretty(&summary).map_err(|e| CliError::failed(e.to_string()))?;
    crate::write_file(&dir.join("summary.json"), &json)?;
    let text = summary_text(&summary);
    crate::write_file(&dir.join("summary.txt"), text.as_bytes())?;
    let manifest = serde_json::json!({
        "tool_version": env!("CARGO_PKG_VERSION"),
        "complete": true,
        "maps": manifest_maps,
    });
    let manifest =
        serde_json::to_vec_pretty(&manifest).map_err(|e| CliError::failed(e.to_string()))?;
    crate::write_file(&manifest_path, &manifest)?;
    Ok(text)
}

fn summary_text(s: &Summary) -> String {
    let mut t = String::new();
    let g = &s.grid;
    let _ = writeln!(
        t,
        "absrp-map: {} maps in {} ({:.2} s solving, {:.2} s total)",
        s.maps.len(),
        s.out_dir,
        s.seconds_generate,
        s.seconds_total
    );
    let _ = writeln!(
        t,
        "grid: P_comb {:.3e}-{:.3e} Pa x {} (log), P_exp/P_throat {:.1e}-1 x {}, inverted mdot/A x {}",
        g.p_comb_min_pa, g.p_comb_max_pa, g.n_p_comb, g.p_exp_ratio_min, g.n_p_exp, g.n_mdot
    );
    let _ = writeln!(
        t,
        "points solved: {}, equilibrium failures: {} (left empty, never filled)",
        s.points_solved, s.failures
    );
    let _ = writeln!(
        t,
        "{:<28}{:>9}{:>10}{:>14}{:>14}{:>14}",
        "map", "points", "failures", "rt P_exp max", "rt P_exp rms", "rt mdot max"
    );
    for m in &s.maps {
        let _ = writeln!(
            t,
            "{:<28}{:>9}{:>10}{:>14.2e}{:>14.2e}{:>14.2e}",
            m.file,
            m.points_solved,
            m.failures,
            m.roundtrip_p_exp_max_rel,
            m.roundtrip_p_exp_rms_rel,
            m.roundtrip_mdot_max_rel
        );
        for e in &m.failure_examples {
            let _ = writeln!(t, "    {e}");
        }
    }
    if !s.plots.is_empty() {
        let _ = writeln!(
            t,
            "plots: {} PNG files in {}/plots",
            s.plots.len(),
            s.out_dir
        );
    }
    let _ = writeln!(t, "summary: {0}/summary.json, {0}/summary.txt", s.out_dir);
    t
}

/// `absrp-map inspect FILE`: the header of a map file.
pub fn run_inspect(path: &Path, json: bool) -> Result<String, CliError> {
    let m = PropMap::open(path)?;
    let h = &m.header;
    if json {
        return serde_json::to_string_pretty(h).map_err(|e| CliError::failed(e.to_string()));
    }
    let mut t = String::new();
    let (lo, hi) = m.p_comb_range_pa();
    let _ = writeln!(
        t,
        "{}: {} v{} ({}), tool {}",
        path.display(),
        h.format,
        h.format_version,
        h.kind,
        h.tool_version
    );
    let _ = writeln!(
        t,
        "O/F {}, model {}, temperature {:?}",
        h.of_ratio,
        h.model.name(),
        h.temperature
    );
    let _ = writeln!(
        t,
        "oxidizer {:?}, fuel {:?}, thermo data hash {}",
        h.config.propellant.oxidizer, h.config.propellant.fuel_phase, h.thermo_hash
    );
    let _ = writeln!(
        t,
        "P_comb axis: {lo:.4e}-{hi:.4e} Pa, {} nodes (log-uniform)",
        h.p_comb_axis.n
    );
    let _ = writeln!(
        t,
        "P_exp axis: P_exp/P_throat {:.3e}-1, {} nodes (log-uniform, supersonic branch only)",
        h.p_exp_ratio_axis.value_at(0),
        h.p_exp_ratio_axis.n
    );
    let _ = writeln!(
        t,
        "inverted table: {} nodes in u = w/w_max, w = -ln(1 - sqrt(1 - phi))",
        h.mdot_ratio_axis.n
    );
    for a in &h.arrays {
        let _ = writeln!(
            t,
            "  array {:<22} [{}] {}",
            a.name,
            a.shape
                .iter()
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
                .join(" x "),
            a.units
        );
    }
    let s = &h.stats;
    let _ = writeln!(
        t,
        "points {}, failures {}, round trip P_exp max {:.2e} rms {:.2e}, mdot max {:.2e}, uncovered {}/{}",
        s.points_solved,
        s.failures,
        s.roundtrip_p_exp_max_rel,
        s.roundtrip_p_exp_rms_rel,
        s.roundtrip_mdot_max_rel,
        s.roundtrip_uncovered,
        s.roundtrip_nodes
    );
    Ok(t)
}
