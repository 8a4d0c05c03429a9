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
    /// `--shard I/N` (else the Slurm array task, if any): this run makes the maps of every
    /// N-th O/F value only.
    pub shard: Option<String>,
}

/// The set directory a shard's maps record until `merge` names the real one.
const SHARDED_SET_DIR: &str = "(sharded set)";

/// Kind of a map-generation shard directory's `shard.json`.
pub const MAPS_SHARD: &str = "absrp.maps.shard";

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

/// The manifest of a map directory ([`crate::outset::MANIFEST_FILE`]): besides every file's
/// size and SHA-256 it lists the maps (`"maps"`: file, O/F, model, bytes, CRC-32).
pub const MANIFEST: &str = crate::outset::MANIFEST_FILE;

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
    let shard = crate::shard::Shard::from_flag_or_env(opts.shard.as_deref())?;
    let whole = cfg.clone();
    let mine: Vec<usize> = (0..cfg.propellant.of.len())
        .filter(|&k| shard.is_none_or(|s| s.owns(k)))
        .collect();
    cfg.propellant.of = mine.iter().map(|&k| whole.propellant.of[k]).collect();
    // the output set is locked before the work: a concurrent run into it is refused now
    let set = crate::outset::OutputSet::begin(&dir)?;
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
    let maps = if cfg.propellant.of.is_empty() {
        Vec::new() // more shards than O/F values: this one has nothing to make
    } else {
        generate(&db, &cfg, &|done, _| bar.set_position(done as u64))?
    };
    bar.finish_and_clear();
    let t_gen = t0.elapsed().as_secs_f64();
    // a shard's maps record the whole job's config (the set they belong to), as the maps of
    // an unsharded run do; merge fills in the set's directory
    let stamp = shard.map(|_| {
        let mut c = whole.clone();
        c.output.dir = SHARDED_SET_DIR.into();
        c
    });
    let maps: Vec<(PropMap, Vec<u8>)> = maps
        .into_iter()
        .map(|mut m| {
            if let Some(c) = &stamp {
                m.header.config = c.clone();
            }
            m.to_bytes().map(|b| (m, b))
        })
        .collect::<Result<_, _>>()?;
    let info = set_info(&whole, &db)?;
    if let Some(s) = shard {
        return write_maps_shard(set, info, &whole, &db, s, &mine, &maps, t_gen);
    }
    write_set(set, info, &dir, &cfg, &maps, t_gen, t0)
}

/// The map set's config as its shards record it (the set directory left to merge).
fn job_config(whole: &MapConfig) -> Result<String, CliError> {
    let mut job = whole.clone();
    job.output.dir = SHARDED_SET_DIR.into();
    serde_json::to_string(&job).map_err(|e| CliError::failed(e.to_string()))
}

/// The manifest's description of a map set: its config's and thermo data's hash (that of its
/// shards); no seed.
fn set_info(whole: &MapConfig, db: &ThermoDb) -> Result<crate::outset::SetInfo, CliError> {
    let thermo = format!("{:016x}", db.source_hash());
    Ok(crate::outset::SetInfo::new(
        MAPS_SET,
        crate::shard::inputs_hash(&[&job_config(whole)?, &thermo]),
        None,
    ))
}

/// The job name in a whole map set's manifest.
pub const MAPS_SET: &str = "maps";

/// A shard's directory: its maps and `shard.json`.
#[allow(clippy::too_many_arguments)]
fn write_maps_shard(
    set: crate::outset::OutputSet,
    mut set_info: crate::outset::SetInfo,
    whole: &MapConfig,
    db: &ThermoDb,
    shard: crate::shard::Shard,
    mine: &[usize],
    maps: &[(PropMap, Vec<u8>)],
    seconds: f64,
) -> Result<String, CliError> {
    for (m, bytes) in maps {
        crate::write_file(&set.dir().join(map_file_name(m)), bytes)?;
    }
    // where the merged set goes is merge's choice
    let config = job_config(whole)?;
    let thermo = format!("{:016x}", db.source_hash());
    let mut inputs = std::collections::BTreeMap::new();
    inputs.insert("config".to_string(), config.clone());
    let mut extra = std::collections::BTreeMap::new();
    extra.insert("thermo_hash".to_string(), thermo.clone());
    let info = crate::shard::ShardInfo {
        kind: MAPS_SHARD.into(),
        tool_version: env!("CARGO_PKG_VERSION").into(),
        config_hash: crate::shard::inputs_hash(&[&config, &thermo]),
        seed: 0,
        shard,
        total: whole.propellant.of.len(),
        covers: mine.to_vec(),
        inputs,
        extra,
    };
    let json = serde_json::to_vec_pretty(&info).map_err(|e| CliError::failed(e.to_string()))?;
    crate::write_file(&set.dir().join(crate::shard::SHARD_FILE), &json)?;
    let dir = PathBuf::from(&whole.output.dir);
    set_info.job = MAPS_SHARD.into();
    set.commit(set_info, &[])?;
    Ok(format!(
        "absrp-map generate: shard {}/{}: {} maps ({} of {} O/F values) in {seconds:.2} s into \
         {}; join the shards with absrp-map merge DIRS... --out DIR\n",
        shard.index,
        shard.count,
        maps.len(),
        mine.len(),
        whole.propellant.of.len(),
        dir.display()
    ))
}

/// `absrp-map merge`: the map set, plots, summaries and manifest one unsharded run writes
/// (`seconds_generate`/`seconds_total` are 0: the shards' wall clocks are not summed).
pub fn run_merge(dirs: &[PathBuf], out: &Path) -> Result<String, CliError> {
    let shards = crate::shard::read_shards(dirs, MAPS_SHARD, out)?;
    let info = &shards[0].1;
    let mut cfg: MapConfig = serde_json::from_str(info.inputs.get("config").map_or("", |s| s))
        .map_err(|e| CliError::input(format!("shard config: {e}")))?;
    cfg.output.dir = out.display().to_string();
    cfg.validate()?;
    let mut maps = Vec::new();
    for (k, &of) in cfg.propellant.of.iter().enumerate() {
        let (d, _) = shards
            .iter()
            .find(|(_, s)| s.covers.contains(&k))
            .expect("read_shards checked that every O/F is covered");
        for &model in &cfg.propellant.models {
            let name =
                absrp_propmap::generate::map_file_name_for(cfg.propellant.oxidizer, of, model);
            let p = d.join(&name);
            let bytes = std::fs::read(&p)
                .map_err(|e| CliError::input(format!("shard map {}: {e}", p.display())))?;
            let mut m = PropMap::from_bytes(&bytes, &p.display().to_string())?;
            let mut shard_cfg = cfg.clone();
            shard_cfg.output.dir = SHARDED_SET_DIR.into();
            if m.header.config != shard_cfg {
                return Err(CliError::input(format!(
                    "{}: made for another map set than its shard.json says",
                    p.display()
                )));
            }
            m.header.config = cfg.clone();
            let bytes = m.to_bytes()?;
            maps.push((m, bytes));
        }
    }
    let set = crate::outset::OutputSet::begin(out)?;
    let set_info = crate::outset::SetInfo::new(MAPS_SET, info.config_hash.clone(), None);
    write_set(set, set_info, out, &cfg, &maps, 0.0, Instant::now())
}

/// Write a whole map set: the maps, their plots, summary.json and summary.txt into the
/// staging directory, published with the manifest (which also lists the maps with their
/// CRC-32). `shown` is the set's directory as the user named it (what the summaries print).
fn write_set(
    set: crate::outset::OutputSet,
    mut set_info: crate::outset::SetInfo,
    shown: &Path,
    cfg: &MapConfig,
    maps: &[(PropMap, Vec<u8>)],
    t_gen: f64,
    t0: Instant,
) -> Result<String, CliError> {
    let dir = set.dir().to_path_buf();
    let mut summaries = Vec::new();
    let mut manifest_maps = Vec::new();
    for (m, bytes) in maps {
        let name = map_file_name(m);
        let crc = u32::from_le_bytes(bytes[bytes.len() - 4..].try_into().expect("4 bytes"));
        crate::write_file(&dir.join(&name), bytes)?;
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
        std::fs::create_dir_all(&pdir)
            .map_err(|e| CliError::failed(format!("cannot create {}: {e}", pdir.display())))?;
        for (m, _) in maps {
            let stem = map_file_name(m).trim_end_matches(".map").to_string();
            for p in plots::map_figures(&pdir, &stem, m)? {
                let rel = p.strip_prefix(&dir).unwrap_or(&p);
                plot_files.push(shown.join(rel).display().to_string());
            }
        }
    }
    let summary = Summary {
        tool_version: env!("CARGO_PKG_VERSION"),
        out_dir: shown.display().to_string(),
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
    set_info
        .extra
        .insert("complete".into(), serde_json::Value::Bool(true));
    set_info
        .extra
        .insert("maps".into(), serde_json::Value::Array(manifest_maps));
    set.commit(set_info, &[])?;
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
