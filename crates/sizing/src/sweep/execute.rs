//! Running a sweep: the maps its designs need, the designs (all of them, or a shard), the
//! Monte Carlo margins, the trajectories kept and the convergence statistics.

use super::*;

pub use crate::run::{run_design, DesignResult, RunContext, REFINE_STRIDE};

/// Sweep outcome.
#[derive(Debug, Clone, Serialize)]
pub struct SweepResult {
    pub results: Vec<DesignResult>,
    pub convergence: Vec<ConvergenceRow>,
}

/// Convergence statistics of one configuration and variable (§4.4.1): how many designs
/// closed, and the range of the variable among closed and failed designs (a variable whose
/// closed range starts well above its failed range marks a strict non-convergence bound).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConvergenceRow {
    pub architecture: Architecture,
    pub aeroshell: AeroshellKind,
    pub variable: String,
    pub attempted: usize,
    pub feasible: usize,
    pub feasible_min: f64,
    pub feasible_max: f64,
    pub infeasible_min: f64,
    pub infeasible_max: f64,
}

/// Convergence statistics per (architecture, aeroshell) and variable.
pub fn convergence(results: &[DesignResult]) -> Vec<ConvergenceRow> {
    let mut keys: Vec<(Architecture, AeroshellKind)> = Vec::new();
    for r in results {
        if !keys.contains(&(r.architecture, r.aeroshell)) {
            keys.push((r.architecture, r.aeroshell));
        }
    }
    let mut out = Vec::new();
    for (a, k) in keys {
        let rs: Vec<&DesignResult> = results
            .iter()
            .filter(|r| r.architecture == a && r.aeroshell == k)
            .collect();
        let used = Design::used(a);
        for (vi, (name, _)) in RANGES.iter().enumerate() {
            if !used[vi] {
                continue;
            }
            let span = |ok: bool| {
                rs.iter()
                    .filter(|r| r.feasible == ok)
                    .map(|r| get(&r.design, name))
                    .fold((f64::NAN, f64::NAN), |(lo, hi), v| (lo.min(v), hi.max(v)))
            };
            let (fmin, fmax) = span(true);
            let (imin, imax) = span(false);
            out.push(ConvergenceRow {
                architecture: a,
                aeroshell: k,
                variable: name.to_string(),
                attempted: rs.len(),
                feasible: rs.iter().filter(|r| r.feasible).count(),
                feasible_min: fmin,
                feasible_max: fmax,
                infeasible_min: imin,
                infeasible_max: imax,
            });
        }
    }
    out
}

/// The O/F values whose propulsion maps (mean CP/CV model, default grid) the cases need,
/// ascending, each once.
pub fn map_ofs(cases: &[Case]) -> Vec<f64> {
    let mut ofs: Vec<f64> = cases
        .iter()
        .filter(|c| c.architecture != Architecture::RocketOnly)
        .map(|c| c.design.of)
        .collect();
    ofs.sort_by(f64::total_cmp);
    ofs.dedup();
    ofs
}

/// Every O/F whose map a sweep reads: its cases' ([`map_ofs`]) and its `[surrogate]`
/// study's levels.
pub fn config_map_ofs(cfg: &SweepConfig) -> Vec<f64> {
    let mut ofs = map_ofs(&cfg.cases());
    if let Some(s) = &cfg.surrogate {
        ofs.extend_from_slice(&s.study.levels.of);
    }
    ofs.sort_by(f64::total_cmp);
    ofs.dedup();
    ofs
}

/// The propulsion maps the cases need ([`map_ofs`]) from `source`, by O/F bits (generated in
/// parallel when they are generated).
pub fn maps_for(
    db: &absrp_thermo::ThermoDb,
    cases: &[Case],
    source: &MapSource,
) -> Result<BTreeMap<u64, Arc<PropMap>>> {
    let maps = map_ofs(cases)
        .par_iter()
        .map(|&of| {
            source
                .map(db, of, SWEEP_MAP_MODEL)
                .map(|m| (of.to_bits(), Arc::new(m)))
                .map_err(|e| match source {
                    // a directory the user named that lacks a map is bad input
                    MapSource::Dir(_) => SizingError::Config(e.to_string()),
                    _ => SizingError::Map { of, source: e },
                })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(maps.into_iter().collect())
}

fn every_design(_: usize) -> bool {
    true
}

fn no_progress(_: usize, _: usize) {}

/// A sweep to run: its config and, each with a default, where and how it runs. The one way to
/// run a sweep:
/// `Sweep::new(&cfg).atmosphere(&atm).maps(&source).shard(&owns).progress(&bar).run(&db)`.
pub struct Sweep<'a> {
    cfg: &'a SweepConfig,
    atmosphere: Option<&'a dyn absrp_traj::atmosphere::Atmosphere>,
    maps: Option<&'a MapSource>,
    owns: &'a (dyn Fn(usize) -> bool + Sync),
    progress: &'a (dyn Fn(usize, usize) + Sync),
}

impl<'a> Sweep<'a> {
    /// Every design of `cfg`, in the atmosphere it names, on the maps of its `[maps] dir`
    /// (else generated in memory), without progress reports.
    pub fn new(cfg: &'a SweepConfig) -> Self {
        Self {
            cfg,
            atmosphere: None,
            maps: None,
            owns: &every_design,
            progress: &no_progress,
        }
    }

    /// Fly in `atmosphere` instead of the config's (its `[atmosphere]` is still what the
    /// verification flights' configs name).
    pub fn atmosphere(mut self, atmosphere: &'a dyn absrp_traj::atmosphere::Atmosphere) -> Self {
        self.atmosphere = Some(atmosphere);
        self
    }

    /// Take the maps from `source` (the config's `[maps] dir` is not used).
    pub fn maps(mut self, source: &'a MapSource) -> Self {
        self.maps = Some(source);
        self
    }

    /// Run only the designs whose case index `owns` accepts (a shard).
    pub fn shard(mut self, owns: &'a (dyn Fn(usize) -> bool + Sync)) -> Self {
        self.owns = owns;
        self
    }

    /// Call `progress(done, total)` after each design.
    pub fn progress(mut self, progress: &'a (dyn Fn(usize, usize) + Sync)) -> Self {
        self.progress = progress;
        self
    }

    /// The owned designs' results, in case order with their global indices (each depends only
    /// on its design, index and the config, so the union of the shards' results is the
    /// unsharded sweep's).
    pub fn run_cases(&self, db: &absrp_thermo::ThermoDb) -> Result<Vec<DesignResult>> {
        let own;
        let atmosphere = match self.atmosphere {
            Some(a) => a,
            None => {
                own = self
                    .cfg
                    .atmosphere
                    .build()
                    .map_err(|e| SizingError::InvalidInput {
                        field: "atmosphere",
                        value: f64::NAN,
                        expected: e.to_string(),
                    })?;
                own.as_ref()
            }
        };
        let default_source;
        let source = match self.maps {
            Some(s) => s,
            None => {
                default_source = match &self.cfg.maps.dir {
                    Some(d) => MapSource::Dir(d.into()),
                    None => MapSource::Memory,
                };
                &default_source
            }
        };
        run_cases(self.cfg, atmosphere, db, source, self.owns, self.progress)
    }

    /// Run the sweep: [`Sweep::run_cases`] assembled ([`SweepResult::assemble`]).
    pub fn run(&self, db: &absrp_thermo::ThermoDb) -> Result<SweepResult> {
        Ok(SweepResult::assemble(self.cfg, self.run_cases(db)?))
    }
}

/// The sweep's `[surrogate]`: its study run on the maps of `source` (in its own atmosphere)
/// and the surrogate fitted to it, as the flow model of every ABSRP engine.
pub fn fit_surrogate(
    s: &SurrogateSettings,
    db: &absrp_thermo::ThermoDb,
    source: &MapSource,
) -> Result<Arc<dyn absrp_traj::engine::FlowModel>> {
    let atm = s
        .study
        .atmosphere
        .build()
        .map_err(|e| SizingError::Config(format!("surrogate.study.atmosphere: {e}")))?;
    let points =
        crate::explore::run_points(&s.study, atm.as_ref(), db, source, &|_| true, &|_, _| {})?;
    Ok(Arc::new(crate::explore::EngineSurrogate::fit(
        &s.study, &s.basis, &points,
    )?))
}

/// The designs of the sweep whose case index `owns` accepts (see [`Sweep::run_cases`]);
/// `progress(done, total)` counts the owned designs. Only the best
/// `trajectories_per_configuration` designs of each configuration among them keep their
/// trajectories, which keeps the overall best.
fn run_cases(
    cfg: &SweepConfig,
    atmosphere: &dyn absrp_traj::atmosphere::Atmosphere,
    db: &absrp_thermo::ThermoDb,
    source: &MapSource,
    owns: &(dyn Fn(usize) -> bool + Sync),
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<DesignResult>> {
    cfg.validate()?;
    let cases: Vec<(usize, Case)> = cfg
        .cases()
        .into_iter()
        .enumerate()
        .filter(|(i, _)| owns(*i))
        .collect();
    let owned: Vec<Case> = cases.iter().map(|(_, c)| c.clone()).collect();
    let maps = maps_for(db, &owned, source)?;
    let flow_model = match &cfg.surrogate {
        Some(s) => Some(fit_surrogate(s, db, source)?),
        None => None,
    };
    let ctx = RunContext {
        setup: Setup {
            dry_mass_kg: cfg.vehicle.dry_mass_kg,
            params: cfg.vehicle.mass,
            t_max_s: cfg.vehicle.t_max_s,
            landing: cfg.vehicle.landing,
            landing_options: cfg.vehicle.landing_options,
            tank_pressure: cfg.vehicle.tank_pressure,
            entry_mass_kg: cfg.vehicle.entry_mass_kg,
            max_impulsive_mach: cfg.vehicle.max_impulsive_mach,
            flow_model,
            custom_aeroshell: cfg.custom_aeroshell,
            subsystems: cfg.subsystems,
            entry_control: cfg.vehicle.entry_guidance,
            min_entry_altitude_m: cfg.vehicle.min_entry_altitude_m,
            rocket_only_descent: cfg.vehicle.rocket_only_descent,
            ..Setup::thesis(atmosphere)
        },
        grid: cfg.staging.grid()?,
        entry: EntryState::thesis(),
        ga: cfg.ga,
        compressor: cfg.vehicle.compressor,
        atmosphere_config: cfg.atmosphere.clone(),
    };
    let done = AtomicUsize::new(0);
    let total = cases.len();
    progress(0, total);
    let mut results = cases
        .par_iter()
        .map(|(i, c)| {
            let map = maps.get(&c.design.of.to_bits()).cloned();
            let map = (c.architecture != Architecture::RocketOnly)
                .then_some(map)
                .flatten();
            let r = match &cfg.margins {
                Some(m) => crate::robust::run_robust(&ctx, &cfg.atmosphere, *i, c, map, m)?,
                None => run_design(&ctx, *i, c, map)?,
            };
            progress(done.fetch_add(1, Ordering::SeqCst) + 1, total);
            Ok(r)
        })
        .collect::<Result<Vec<_>>>()?;
    keep_best_trajectories(&mut results, cfg.trajectories_per_configuration);
    Ok(results)
}

/// Drop the trajectories of all but the best `per_configuration` feasible designs of each
/// (architecture, aeroshell); ties go to the lower index.
fn keep_best_trajectories(results: &mut [DesignResult], per_configuration: usize) {
    let mut order: Vec<usize> = (0..results.len()).collect();
    order.sort_by(|&a, &b| {
        results[b]
            .payload_fraction
            .total_cmp(&results[a].payload_fraction)
            .then(results[a].index.cmp(&results[b].index))
    });
    let mut kept: BTreeMap<(u8, u8), usize> = BTreeMap::new();
    for i in order {
        let key = (results[i].architecture as u8, results[i].aeroshell as u8);
        let n = kept.entry(key).or_default();
        if *n < per_configuration && results[i].feasible {
            *n += 1;
        } else {
            results[i].trajectory = None;
        }
    }
}

impl SweepResult {
    /// The sweep's result from the results of all its designs (e.g. the shards of
    /// [`Sweep::run_cases`] joined): put in case order, keep the best trajectories, and compute the
    /// convergence statistics.
    pub fn assemble(cfg: &SweepConfig, mut results: Vec<DesignResult>) -> Self {
        results.sort_by_key(|r| r.index);
        keep_best_trajectories(&mut results, cfg.trajectories_per_configuration);
        let convergence = convergence(&results);
        SweepResult {
            results,
            convergence,
        }
    }
}
