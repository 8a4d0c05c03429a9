//! Hypersonic bank-profile optimisation (thesis §3.3.1–3.3.2, Fig 32): a seeded genetic
//! algorithm over the bank angles at 12 Mach nodes. Each member flies the entry and reads the
//! staging map along the way; the best point to start propulsion is where the sized payload
//! (with the heat load and peak dynamic pressure flown so far) is largest, and the entry mass
//! is converged so the assumed propellant equals the propellant of that best point
//! (the propellant-mass loop). Members are flown in parallel with rayon; the random stream
//! is drawn on one thread, so a seed gives the same result with any number of threads.

use crate::design::AeroshellKind;
use crate::error::{Result, SizingError};
use crate::evaluate::{shell_of, Setup, Staging};
use crate::mass::{size, FlownVehicle, MassBreakdown};
use crate::staging::StagingMap;
use absrp_traj::integrator::Settings;
use absrp_traj::sim::{Flight, Initial, Phase, Propulsion, Stop, Trajectory};
use absrp_traj::vehicle::{BankProfile, DEFAULT_MACH_NODES};
use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// GA settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GaSettings {
    pub population: usize,
    pub generations: usize,
    pub elite: usize,
    pub tournament: usize,
    pub mutation_deg: f64,
    pub mutation_rate: f64,
    pub seed: u64,
    /// Entry-mass iterations per member.
    pub mass_iterations: usize,
}

/// Largest GA population and generation count.
pub const MAX_GA_POPULATION: usize = 10_000;
pub const MAX_GA_GENERATIONS: usize = 10_000;

impl GaSettings {
    /// Check every setting against its range.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &'static str, value: f64, expected: String| {
            Err(SizingError::InvalidInput {
                field,
                value,
                expected,
            })
        };
        if !(4..=MAX_GA_POPULATION).contains(&self.population) {
            return bad(
                "ga.population",
                self.population as f64,
                format!("must be in 4..={MAX_GA_POPULATION}"),
            );
        }
        if !(1..=MAX_GA_GENERATIONS).contains(&self.generations) {
            return bad(
                "ga.generations",
                self.generations as f64,
                format!("must be in 1..={MAX_GA_GENERATIONS}"),
            );
        }
        if self.elite >= self.population {
            return bad(
                "ga.elite",
                self.elite as f64,
                format!("must be below ga.population = {}", self.population),
            );
        }
        if !(1..=self.population).contains(&self.tournament) {
            return bad(
                "ga.tournament",
                self.tournament as f64,
                format!("must be in 1..=ga.population = {}", self.population),
            );
        }
        if !(self.mutation_deg >= 0.0 && self.mutation_deg <= 180.0) {
            return bad(
                "ga.mutation_deg",
                self.mutation_deg,
                "must be in 0..=180".into(),
            );
        }
        if !(0.0..=1.0).contains(&self.mutation_rate) {
            return bad(
                "ga.mutation_rate",
                self.mutation_rate,
                "must be in 0..=1".into(),
            );
        }
        if !(1..=100).contains(&self.mass_iterations) {
            return bad(
                "ga.mass_iterations",
                self.mass_iterations as f64,
                "must be in 1..=100".into(),
            );
        }
        Ok(())
    }
}

impl Default for GaSettings {
    fn default() -> Self {
        Self {
            population: 32,
            generations: 25,
            elite: 2,
            tournament: 3,
            mutation_deg: 15.0,
            mutation_rate: 0.25,
            seed: 1,
            mass_iterations: 3,
        }
    }
}

/// Entry interface state (thesis §4.2: 125 km, 4 km/s, −14.5°).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EntryState {
    pub altitude_m: f64,
    pub speed_m_s: f64,
    pub gamma_rad: f64,
    pub heading_rad: f64,
}

impl EntryState {
    pub fn thesis() -> Self {
        Self {
            altitude_m: 125e3,
            speed_m_s: 4000.0,
            gamma_rad: (-14.5f64).to_radians(),
            heading_rad: std::f64::consts::FRAC_PI_2,
        }
    }
}

/// Best staging found for one bank profile.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MemberResult {
    pub bank_deg: Vec<f64>,
    pub feasible: bool,
    pub payload_fraction: f64,
    pub mass: Option<MassBreakdown>,
    pub staging_altitude_m: f64,
    pub staging_speed_m_s: f64,
    pub staging_gamma_deg: f64,
    pub staging_mach: f64,
    /// The full state at the chosen staging point (with the heat load and peak dynamic
    /// pressure flown so far), for verification by a direct flight.
    pub staging: Option<Staging>,
    /// Time of the staging point after entry interface, s.
    pub staging_t_s: f64,
    /// The next-best staging points along the same entry, best first (verification falls
    /// back on them when the interpolated best does not close when flown).
    pub alternatives: Vec<Alternative>,
}

/// Another staging point on a member's entry.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Alternative {
    pub staging: Staging,
    pub staging_t_s: f64,
    pub staging_mach: f64,
    pub payload_fraction: f64,
}

/// Staging points kept per member besides the best.
pub const ALTERNATIVES: usize = 24;

/// Fitness of an entry that passes no feasible staging state, minus its distance (in grid
/// cells) to the nearest feasible one.
pub const INFEASIBLE_FITNESS: f64 = -1e3;

/// GA outcome.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GaResult {
    pub best: MemberResult,
    /// Best payload fraction of each generation.
    pub history: Vec<f64>,
    pub evaluations: usize,
    /// The last generation, best first.
    pub population: Vec<MemberResult>,
}

struct Rng(ChaCha8Rng);

impl Rng {
    fn uniform(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        // Box–Muller
        let u1 = self.uniform().max(1e-300);
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
    fn index(&mut self, n: usize) -> usize {
        ((self.uniform() * n as f64) as usize).min(n - 1)
    }
}

/// Fly the unpowered entry with a bank profile (degrees at [`DEFAULT_MACH_NODES`]) from the
/// entry interface down to Mach 1.2, logged every second.
pub fn fly_entry(
    setup: &Setup,
    kind: AeroshellKind,
    entry: &EntryState,
    bank_deg: &[f64],
    mass_kg: f64,
) -> Result<Trajectory> {
    let (shell, _) = shell_of(setup, kind)?;
    let bank = BankProfile::new(
        DEFAULT_MACH_NODES.to_vec(),
        bank_deg.iter().map(|d| d.to_radians()).collect(),
    )?;
    let flight = Flight {
        planet: setup.planet,
        atmosphere: setup.atmosphere,
        aeroshell: shell,
        settings: Settings {
            log_interval_s: 1.0,
            ..Settings::default()
        },
    };
    let phases = [Phase {
        name: "hypersonic".into(),
        propulsion: Propulsion::None,
        bank: Some(bank),
        stops: vec![Stop::MachBelow(1.2)],
    }];
    let ic = Initial {
        altitude_m: entry.altitude_m,
        latitude_rad: 0.0,
        longitude_rad: 0.0,
        speed_m_s: entry.speed_m_s,
        gamma_rad: entry.gamma_rad,
        heading_rad: entry.heading_rad,
        mass_kg,
    };
    Ok(flight.fly(&ic, &phases, setup.t_max_s)?)
}

/// Fly one bank profile and find its best staging point on the map.
pub fn fly_member(
    setup: &Setup,
    kind: AeroshellKind,
    staging: &StagingMap,
    entry: &EntryState,
    bank_deg: &[f64],
    rocket_thrusts_n: &[f64],
    mass_iterations: usize,
) -> Result<MemberResult> {
    let (_, shape) = shell_of(setup, kind)?;
    let mut prop = 0.05 * setup.dry_mass_kg;
    let infeasible = MemberResult {
        bank_deg: bank_deg.to_vec(),
        feasible: false,
        payload_fraction: f64::NEG_INFINITY,
        mass: None,
        staging_altitude_m: f64::NAN,
        staging_speed_m_s: f64::NAN,
        staging_gamma_deg: f64::NAN,
        staging_mach: f64::NAN,
        staging: None,
        staging_t_s: f64::NAN,
        alternatives: vec![],
    };
    let mut best = infeasible.clone();
    for _ in 0..mass_iterations.max(1) {
        let m_entry = setup.entry_mass_kg.unwrap_or(setup.dry_mass_kg + prop);
        let tr = fly_entry(setup, kind, entry, bank_deg, m_entry)?;
        let mut q_max: f64 = 0.0;
        // one vehicle record, updated per sample (sizing runs at every logged point)
        let mut v = FlownVehicle {
            dry_mass_kg: setup.dry_mass_kg,
            propellant_kg: 0.0,
            heat_load_j_cm2: 0.0,
            q_max_pa: 0.0,
            shape,
            rocket_thrusts_n: rocket_thrusts_n.to_vec(),
            absrp_max_thrust_n: 0.0,
            reserve_kg: 0.0,
            subsystems_kg: 0.0,
        };
        let mut cands: Vec<(MemberResult, f64)> = Vec::new();
        let mut nearest = f64::INFINITY;
        // the entry path floor: no staging after the path has dipped below it
        let floor = setup.min_entry_altitude_m;
        let mut lowest = f64::INFINITY;
        for s in &tr.samples {
            lowest = lowest.min(s.altitude_m);
            if floor > 0.0 && lowest < floor {
                break;
            }
            q_max = q_max.max(s.dynamic_pressure_pa);
            let gamma = s.gamma_deg.to_radians();
            let (Some(p), Some(absrp_thrust_n)) = (
                staging.propellant_at(s.altitude_m, s.speed_m_s, gamma),
                staging.absrp_thrust_at(s.altitude_m, s.speed_m_s, gamma),
            ) else {
                if cands.is_empty() {
                    nearest =
                        nearest.min(staging.distance_to_feasible(s.altitude_m, s.speed_m_s, gamma));
                }
                continue;
            };
            v.propellant_kg = p;
            if let Some(m) = setup.entry_mass_kg {
                v.dry_mass_kg = m - p;
            }
            v.heat_load_j_cm2 = s.heat_load_j_cm2;
            v.q_max_pa = q_max;
            v.absrp_max_thrust_n = absrp_thrust_n;
            let m = size(&v, &setup.params)?;
            cands.push((
                MemberResult {
                    bank_deg: bank_deg.to_vec(),
                    feasible: m.feasible,
                    payload_fraction: m.payload_fraction,
                    mass: Some(m),
                    staging_altitude_m: s.altitude_m,
                    staging_speed_m_s: s.speed_m_s,
                    staging_gamma_deg: s.gamma_deg,
                    staging_mach: s.mach,
                    staging: Some(Staging::from_sample(s, q_max)),
                    staging_t_s: s.t_s,
                    alternatives: vec![],
                },
                p,
            ));
        }
        if cands.is_empty() {
            // no staging point on this entry: rank by how close it passes to one (in grid
            // cells), so the GA has a slope towards the feasible corridor
            // cells), and by how far it dipped below the path floor (km)
            // (a previous mass iteration's staging is not this one's: drop it)
            best = MemberResult {
                payload_fraction: INFEASIBLE_FITNESS - nearest - (floor - lowest).max(0.0) / 1e3,
                ..infeasible
            };
            break;
        }
        // best first (stable: earlier samples win ties)
        cands.sort_by(|a, b| b.0.payload_fraction.total_cmp(&a.0.payload_fraction));
        let p = cands[0].1;
        let alternatives = cands
            .iter()
            .skip(1)
            .take(ALTERNATIVES)
            .map(|(r, _)| Alternative {
                staging: r.staging.expect("a candidate has its state"),
                staging_t_s: r.staging_t_s,
                staging_mach: r.staging_mach,
                payload_fraction: r.payload_fraction,
            })
            .collect();
        let done = (p - prop).abs() <= 1e-3 * setup.dry_mass_kg;
        best = cands.swap_remove(0).0;
        best.alternatives = alternatives;
        prop = p;
        if done {
            break;
        }
    }
    Ok(best)
}

/// Optimise the bank profile with a seeded GA.
pub fn optimise(
    setup: &Setup,
    kind: AeroshellKind,
    staging: &StagingMap,
    entry: &EntryState,
    rocket_thrusts_n: &[f64],
    ga: &GaSettings,
) -> Result<GaResult> {
    ga.validate()?;
    let n = DEFAULT_MACH_NODES.len();
    let mut rng = Rng(ChaCha8Rng::seed_from_u64(ga.seed));
    let mut pop: Vec<Vec<f64>> = (0..ga.population)
        .map(|k| {
            if k == 0 {
                vec![0.0; n]
            } else {
                (0..n).map(|_| 180.0 * rng.uniform()).collect()
            }
        })
        .collect();
    let fly = |genes: &Vec<f64>| {
        fly_member(
            setup,
            kind,
            staging,
            entry,
            genes,
            rocket_thrusts_n,
            ga.mass_iterations,
        )
    };
    let mut history = Vec::new();
    let mut evaluations = 0;
    let mut scored: Vec<MemberResult> = Vec::new();
    for _gen in 0..ga.generations.max(1) {
        scored = pop.par_iter().map(fly).collect::<Result<Vec<_>>>()?;
        evaluations += scored.len();
        scored.sort_by(|a, b| b.payload_fraction.total_cmp(&a.payload_fraction));
        history.push(scored[0].payload_fraction);
        // next generation: elites, then tournament selection, blend crossover, mutation
        let mut next: Vec<Vec<f64>> = scored
            .iter()
            .take(ga.elite)
            .map(|m| m.bank_deg.clone())
            .collect();
        while next.len() < ga.population {
            let pick = |rng: &mut Rng| {
                let mut best = rng.index(scored.len());
                for _ in 1..ga.tournament {
                    let c = rng.index(scored.len());
                    if scored[c].payload_fraction > scored[best].payload_fraction {
                        best = c;
                    }
                }
                best
            };
            let (a, b) = (pick(&mut rng), pick(&mut rng));
            let child: Vec<f64> = (0..n)
                .map(|i| {
                    let w = rng.uniform();
                    let mut g = w * scored[a].bank_deg[i] + (1.0 - w) * scored[b].bank_deg[i];
                    if rng.uniform() < ga.mutation_rate {
                        g += ga.mutation_deg * rng.normal();
                    }
                    g.clamp(0.0, 180.0)
                })
                .collect();
            next.push(child);
        }
        pop = next;
    }
    Ok(GaResult {
        best: scored[0].clone(),
        history,
        evaluations,
        population: scored,
    })
}
