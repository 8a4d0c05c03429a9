//! The gravity-turn burn and the latest-ignition screen over a flown descent.

use super::{state_of_sample, LandingEngine};
use crate::error::Result;
use crate::sim::{
    EventRecord, Flight, LandingThrust, Phase, Propulsion, State, Steering, Stop, Trajectory,
};

/// A full-thrust retrograde burn (gravity turn) from `y`: Some(altitude where the speed falls
/// below 1 m/s, the burn) or None when it reaches the ground first. `respect_storage`: the
/// burn also fails when the stored oxidizer runs out (otherwise the store may go negative,
/// which tells how much the burn needs).
pub fn gravity_turn_burn(
    flight: &Flight,
    y: &State,
    t_s: f64,
    engine: &LandingEngine,
    respect_storage: bool,
    t_max_s: f64,
) -> Result<Option<(f64, Trajectory)>> {
    GravityTurn {
        engine,
        thrust_fraction: 1.0,
        respect_storage,
        t_max_s,
    }
    .burn(flight, y, t_s)
}

/// A retrograde burn (gravity turn) at `thrust_fraction` of the available maximum thrust of
/// `engine`, bounded by the stored oxidizer when `respect_storage`, flown to `t_max_s` at
/// most.
#[derive(Clone, Copy)]
pub struct GravityTurn<'a> {
    pub engine: &'a LandingEngine,
    pub thrust_fraction: f64,
    pub respect_storage: bool,
    pub t_max_s: f64,
}

impl GravityTurn<'_> {
    /// The burn from `y` at `t_s`: Some(altitude where the speed falls below 1 m/s, the
    /// burn) or None when it reaches the ground (or, respecting storage, runs out of stored
    /// oxidizer) first.
    pub fn burn(&self, flight: &Flight, y: &State, t_s: f64) -> Result<Option<(f64, Trajectory)>> {
        let GravityTurn {
            engine,
            thrust_fraction,
            respect_storage,
            t_max_s,
        } = *self;
        let mut stops = vec![Stop::SpeedBelow(1.0)];
        if respect_storage && engine.of().is_some() {
            stops.push(Stop::OxidizerStoredBelow(0.0));
        }
        let phase = Phase {
            name: "gravity turn".into(),
            propulsion: Propulsion::Landing(Box::new(LandingThrust {
                engine: engine.clone(),
                steering: Steering::Retrograde(thrust_fraction),
            })),
            bank: None,
            stops,
        };
        let tr = flight.fly_state(y, t_s, std::slice::from_ref(&phase), t_max_s)?;
        let stopped = tr
            .events
            .last()
            .is_some_and(|e: &EventRecord| matches!(e.stop, Some(Stop::SpeedBelow(_))));
        Ok(stopped.then(|| (tr.last().altitude_m, tr)))
    }
}

/// The latest sample of `descent` among `candidates` (increasing indices) from which the
/// gravity-turn burn `turn` stops the vehicle at least `margin_m` above the ground, and that
/// burn: bisection on the candidates (feasible early, infeasible late). None when even the
/// first candidate cannot stop. A screen over a flown path (sizing's), not a flight rule:
/// the flight rule is [`crate::mission::Ignition::Guided`].
pub fn latest_ignition(
    flight: &Flight,
    descent: &Trajectory,
    candidates: &[usize],
    turn: &GravityTurn,
    margin_m: f64,
) -> Result<Option<(usize, Trajectory)>> {
    if candidates.is_empty() {
        return Ok(None);
    }
    let burn = |k: usize| -> Result<Option<Trajectory>> {
        let s = &descent.samples[candidates[k]];
        let y = state_of_sample(flight, s);
        Ok(turn
            .burn(flight, &y, s.t_s)?
            .filter(|(h, _)| *h >= margin_m)
            .map(|(_, tr)| tr))
    };
    let n = candidates.len();
    if let Some(tr) = burn(n - 1)? {
        return Ok(Some((candidates[n - 1], tr)));
    }
    let Some(mut best) = burn(0)? else {
        return Ok(None);
    };
    let (mut lo, mut hi) = (0, n - 1);
    while hi - lo > 1 {
        let mid = (lo + hi) / 2;
        match burn(mid)? {
            Some(tr) => {
                lo = mid;
                best = tr;
            }
            None => hi = mid,
        }
    }
    Ok(Some((candidates[lo], best)))
}
