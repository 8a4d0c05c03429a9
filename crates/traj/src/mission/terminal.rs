//! The end of a mission: the stored oxidizer's tank pressure, the flown landing spliced onto
//! the flight, and the thesis's idealized impulsive burn evaluated at its end.

use super::*;

impl MissionConfig {
    /// Tank pressure of the stored oxidizer: compressor outlet (P_stag · PR) at the start or
    /// the end of the ingestion phase (`engine.tank_pressure`); None without an ingestion
    /// phase. The start is the state the phase began from (the previous phase's end).
    pub(super) fn tank_pressure(
        &self,
        flight: &Flight,
        tr: &Trajectory,
        e: &AbsrpEngine,
    ) -> Option<f64> {
        self.tank_pressure_pa(flight.atmosphere, tr, e.pressure_ratio)
    }

    /// Tank pressure of the stored oxidizer on a trajectory this mission flew in `atmosphere`
    /// (compressor pressure ratio `pressure_ratio`), by the `engine.tank_pressure` rule; None
    /// without an ingestion phase, Pa.
    pub fn tank_pressure_pa(
        &self,
        atmosphere: &dyn Atmosphere,
        tr: &Trajectory,
        pressure_ratio: f64,
    ) -> Option<f64> {
        let ingest = |s: &Sample| {
            self.phases
                .get(s.phase)
                .is_some_and(|p| p.propulsion == PropulsionKind::Ingest)
        };
        let at = self
            .engine
            .as_ref()
            .map_or(TankPressure::IngestionEnd, |c| c.tank_pressure);
        let s = match at {
            TankPressure::IngestionEnd => tr.samples.iter().rev().find(|s| ingest(s))?,
            TankPressure::IngestionStart => {
                let i = tr.samples.iter().position(ingest)?;
                &tr.samples[i.saturating_sub(1)]
            }
        };
        let a = atmosphere.state(s.altitude_m);
        // the inlet sees the airspeed (Mach × sound speed), not the ground speed
        let sh = normal_shock(s.mach, a.p_pa, a.t_k, s.mach * a.sound_speed_m_s, GAMMA_CO2);
        Some(sh.p_stag_pa * pressure_ratio)
    }

    /// Ignite at the latest state of the last phase from which a full-thrust burn stops the
    /// vehicle, fly the guided landing, and splice it onto `tr`.
    pub(super) fn fly_landing(
        &self,
        flight: &Flight,
        know: &Knowledge,
        tr: &mut Trajectory,
        engine: Option<&AbsrpEngine>,
        l: &LandingConfig,
    ) -> Result<LandingOutcome> {
        l.options.validate()?;
        let tmin = l.options.throttle_min;
        let (le, tank_pressure_pa) = match l.engine.as_str() {
            "rocket" => (
                LandingEngine::rocket(
                    l.thrust_n.ok_or_else(|| {
                        bad(
                            "landing.thrust_n",
                            f64::NAN,
                            "a rocket landing needs thrust_n",
                        )
                    })?,
                    l.isp_s,
                    tmin,
                )?,
                f64::NAN,
            ),
            "absrp" => {
                let e = engine.ok_or_else(|| {
                    bad("landing", f64::NAN, "an ABSRP landing needs an [engine]")
                })?;
                let pr = l.impulsive_pressure_ratio.ok_or_else(|| {
                    bad(
                        "landing.impulsive_pressure_ratio",
                        f64::NAN,
                        "an ABSRP landing needs impulsive_pressure_ratio",
                    )
                })?;
                let has_ingest = self
                    .phases
                    .iter()
                    .any(|p| p.propulsion == PropulsionKind::Ingest);
                if !has_ingest {
                    return Err(bad(
                        "landing",
                        f64::NAN,
                        "an ABSRP landing burns stored oxidizer: add an ingest phase",
                    ));
                }
                let Some(tank) = self.tank_pressure(flight, tr, e) else {
                    // the flight ended before its ingestion phase (e.g. at the ground)
                    let s = tr.last();
                    let out = LandingOutcome::not_flown(format!(
                        "no landing: the flight ended in phase \"{}\" by {} at {:.0} m, {:.1} m/s \
                         before it stored any oxidizer",
                        self.phases[s.phase].name,
                        tr.events.last().map_or("nothing", |e| e.what.as_str()),
                        s.altitude_m,
                        s.speed_m_s
                    ));
                    return Ok(out);
                };
                (
                    LandingEngine::StoredAbsrp(StoredOxidizerEngine::new(e, tank, pr, tmin)?),
                    tank,
                )
            }
            other => {
                return Err(TrajError::InvalidInput {
                    field: "landing.engine",
                    value: f64::NAN,
                    expected: format!("\"{other}\" is not one of \"rocket\", \"absrp\""),
                })
            }
        };
        let quiet = flight.without_log();
        let mut out = LandingOutcome::not_flown(String::new());
        out.tank_pressure_pa = tank_pressure_pa;
        // the phase the flight had reached: a phase that ended by a stop hands over to the
        // next one even when that one ends at once, before it logs a sample (a staging below
        // the descent's ignition floor)
        let reached = tr
            .events
            .iter()
            // a stop of the phase's own config (not an entry-guidance cycle's segment end)
            .filter(|e| {
                e.stop.is_some_and(|st| {
                    self.phases
                        .get(e.phase)
                        .is_some_and(|p| p.stop.contains(&st))
                })
            })
            .map(|e| (e.phase + 1).min(self.phases.len() - 1))
            .fold(tr.last().phase, usize::max);
        let last_phase = reached;
        if last_phase == 0 && self.phases.len() > 1 {
            // the landing engine is armed once the first phase (the entry) has ended: a
            // flight whose staging never fired does not light it at entry. After staging it
            // is armed in whichever phase the flight is in (an ingestion that runs short of
            // altitude ends by the ignition rule)
            let ev = tr.events.last();
            out.reason = format!(
                "no landing: the flight ended in phase \"{}\" by {} at {:.0} m, {:.1} m/s \
                 before staging (the landing is armed once its first phase has ended)",
                self.phases[0].name,
                ev.map_or("nothing", |e| e.what.as_str()),
                tr.last().altitude_m,
                tr.last().speed_m_s,
            );
            return Ok(out);
        }
        let (i, y) = match l.ignition {
            Ignition::Latest => {
                let candidates: Vec<usize> = (0..tr.samples.len())
                    .filter(|&i| {
                        tr.samples[i].phase == last_phase && tr.samples[i].altitude_m >= 0.0
                    })
                    .collect();
                let turn = GravityTurn {
                    engine: &le,
                    thrust_fraction: 1.0,
                    respect_storage: true,
                    t_max_s: self.max_time_s,
                };
                let found = latest_ignition(&quiet, tr, &candidates, &turn, 0.0)?;
                let Some((i, _)) = found else {
                    let s = candidates.first().map(|&i| tr.samples[i]);
                    out.reason = match s {
                        Some(s) => format!(
                            "no landing: a full-thrust burn from the first state of the last \
                             phase ({:.0} m, {:.1} m/s) already reaches the ground{}",
                            s.altitude_m,
                            s.speed_m_s,
                            if le.of().is_some() {
                                " or exhausts the stored oxidizer"
                            } else {
                                ""
                            }
                        ),
                        None => "no landing: the last phase has no state above the ground".into(),
                    };
                    return Ok(out);
                };
                out.ignition_rule = "latest screen".into();
                (i, state_of_sample(flight, &tr.samples[i]))
            }
            Ignition::Guided => {
                match self.guided_ignition(flight, know, tr, last_phase, &le, &l.options)? {
                    Ok((i, rule)) => {
                        out.ignition_rule = rule.into();
                        let y = if i == tr.samples.len() - 1 {
                            tr.final_state
                        } else {
                            state_of_sample(flight, &tr.samples[i])
                        };
                        (i, y)
                    }
                    Err(reason) => {
                        out.reason = reason;
                        return Ok(out);
                    }
                }
            }
            Ignition::EndOfPhase => {
                let ev = tr.events.last();
                let triggered = ev.is_some_and(|e| {
                    e.phase == self.phases.len() - 1 && e.stop.is_some() && e.what != "ground"
                });
                if !triggered {
                    let s = tr.last();
                    out.reason = format!(
                        "no landing: the flight ended in phase \"{}\" by {} at {:.0} m, {:.1} m/s \
                         before the ignition trigger of the last phase",
                        self.phases[s.phase].name,
                        ev.map_or("nothing", |e| e.what.as_str()),
                        s.altitude_m,
                        s.speed_m_s
                    );
                    return Ok(out);
                }
                out.ignition_rule = "end of phase".into();
                (tr.samples.len() - 1, tr.final_state)
            }
        };
        let s = tr.samples[i];
        tr.samples.truncate(i + 1);
        tr.events.retain(|e| e.t_s <= s.t_s);
        let min_mass = l.min_mass_kg.unwrap_or(0.25 * s.mass_kg);
        let lander = Lander {
            flight,
            knowledge: know,
            engine: &le,
            carried_min_mass_kg: min_mass,
            opts: &l.options,
        };
        let f = lander.fly(&y, s.t_s, self.max_time_s)?;
        if let Some(first) = f.trajectory.samples.first() {
            check_join(
                "landing ignition",
                &s,
                first,
                DeclaredJump::default(),
                &JoinTolerance::default(),
            )?;
        }
        let phase = self.phases.len();
        tr.events.push(EventRecord {
            phase: last_phase,
            phase_name: self.phases[last_phase].name.clone(),
            t_s: s.t_s,
            what: "landing ignition".into(),
            stop: None,
        });
        tr.samples.extend(
            f.trajectory
                .samples
                .iter()
                .skip(1)
                .map(|x| Sample { phase, ..*x }),
        );
        tr.events
            .extend(f.trajectory.events.iter().map(|e| EventRecord {
                phase,
                phase_name: "landing".into(),
                ..e.clone()
            }));
        tr.final_state = f.trajectory.final_state;
        tr.final_time_s = f.trajectory.final_time_s;
        tr.steps += f.trajectory.steps;
        tr.rejected += f.trajectory.rejected;
        let rule = std::mem::take(&mut out.ignition_rule);
        let mut out = LandingOutcome::of_flight(&f, s.t_s, tank_pressure_pa);
        out.ignition_rule = rule;
        Ok(out)
    }

    /// The guided ignition ([`Ignition::Guided`]) over the flown last phase: Ok((sample index,
    /// rule that fired)), or Err(why no ignition). Each cycle decides from the state of that
    /// cycle only; the samples after the firing one are then cut off.
    fn guided_ignition(
        &self,
        flight: &Flight,
        know: &Knowledge,
        tr: &Trajectory,
        last_phase: usize,
        le: &LandingEngine,
        opts: &LandingOptions,
    ) -> Result<std::result::Result<(usize, &'static str), String>> {
        let model = Flight {
            atmosphere: know.atmosphere.unwrap_or(flight.atmosphere),
            ..flight.without_log()
        };
        let mut idx: Vec<usize> = (0..tr.samples.len())
            .filter(|&i| tr.samples[i].phase == last_phase && tr.samples[i].altitude_m >= 0.0)
            .collect();
        if idx.is_empty() && tr.last().altitude_m >= 0.0 {
            // the last phase ended where it began (its floor already passed at the
            // handover): the one decision is at the handover state
            idx.push(tr.samples.len() - 1);
        }
        let carried_share = |m: f64| match le.of() {
            Some(of) => m / (1.0 + of),
            None => m,
        };
        // the prediction plans without the terminal vertical descent: the landing guidance
        // gives that segment up before the thrust margin ([`crate::landing`]), so a landing
        // is feasible at the margin when this plan is (up to the prediction's coarser
        // `ignition_prediction_nodes`); the segment's small, nearly constant propellant cost
        // does not move the propellant minimum
        let predict = LandingOptions {
            vertical_descent_fraction: 0.0,
            guidance_nodes: opts.ignition_prediction_nodes,
            ..*opts
        };
        let mut next_t = f64::NEG_INFINITY;
        let mut screened_ok = false;
        let mut prev_total: Option<f64> = None;
        // (time, time to go) of the last prediction that landed: the next one searches near it
        let mut prev_plan: Option<(f64, f64)> = None;
        for &i in &idx {
            let s = &tr.samples[i];
            if s.t_s + 1e-9 < next_t {
                continue;
            }
            next_t = s.t_s + opts.ignition_cycle_s;
            let y = state_of_sample(flight, s);
            let y_nav = navigated_state(flight, &y, &know.navigation);
            let screen = GravityTurn {
                engine: le,
                thrust_fraction: opts.thrust_margin,
                respect_storage: true,
                t_max_s: self.max_time_s,
            }
            .burn(&model, &y_nav, s.t_s)?;
            let Some((h_stop, _)) = screen else {
                if screened_ok {
                    // the margin was crossed between two cycles
                    return Ok(Ok((i, "altitude margin")));
                }
                continue;
            };
            screened_ok = true;
            if h_stop <= opts.ignition_altitude_margin_m {
                return Ok(Ok((i, "altitude margin")));
            }
            if h_stop > opts.ignition_altitude_margin_m + GUIDED_ARM_WINDOW_M {
                continue;
            }
            let cd_area = crate::landing::guidance_cd_area(flight, know, &y);
            let predictor = Lander {
                flight,
                knowledge: know,
                engine: le,
                carried_min_mass_kg: 0.25 * s.mass_kg,
                opts: &predict,
            };
            let predict_from =
                |hint: Option<f64>| predictor.plan(&y, cd_area, opts.thrust_margin, hint);
            let hint = prev_plan
                .map(|(t0, tf)| tf - (s.t_s - t0))
                .filter(|&t| t > 0.0);
            // a hinted prediction that finds no landing near the hint searches the whole
            // range before it counts as infeasible
            let prediction = match predict_from(hint) {
                Err(TrajError::LandingInfeasible(_) | TrajError::DragNotConverged { .. })
                    if hint.is_some() =>
                {
                    predict_from(None)
                }
                r => r,
            };
            match prediction {
                Ok(p) => {
                    prev_plan = Some((s.t_s, p.t_f_s));
                    let total = s.fuel_used_kg + carried_share(p.propellant_kg);
                    if prev_total.is_some_and(|q| total > q) {
                        return Ok(Ok((i, "propellant minimum")));
                    }
                    prev_total = Some(total);
                }
                Err(TrajError::LandingInfeasible(_)) if prev_total.is_some() => {
                    return Ok(Ok((i, "feasibility margin")));
                }
                Err(TrajError::LandingInfeasible(_)) => {}
                // an unsettled drag model gives no prediction this cycle; the next one tries again
                Err(TrajError::DragNotConverged { .. }) => {}
                Err(e) => return Err(e),
            }
        }
        // the rule did not fire: the phase's own stop (a floor) ignites, the ground does not
        let ev = tr.events.last();
        let triggered = ev.is_some_and(|e| {
            e.phase == self.phases.len() - 1 && e.stop.is_some() && e.what != "ground"
        });
        if triggered {
            return Ok(Ok((
                tr.samples.len() - 1,
                if screened_ok {
                    "floor"
                } else {
                    GUIDED_FLOOR_UNSCREENED
                },
            )));
        }
        let s = tr.last();
        Ok(Err(format!(
            "no feasible ignition: the flight ended in phase \"{}\" by {} at {:.0} m, {:.1} m/s \
             and no cycle of the ignition predictor found a burn at {:.0} % thrust that stops \
             above the ground",
            self.phases[s.phase].name,
            ev.map_or("nothing", |e| e.what.as_str()),
            s.altitude_m,
            s.speed_m_s,
            100.0 * opts.thrust_margin
        )))
    }

    pub(super) fn impulsive_outcome(
        &self,
        flight: &Flight,
        tr: &Trajectory,
        engine: Option<&AbsrpEngine>,
    ) -> Result<Option<ImpulsiveOutcome>> {
        let end = tr.last();
        let g = flight.planet.g_at_altitude(end.altitude_m);
        let p_inf = flight.atmosphere.state(end.altitude_m).p_pa;
        let (eng, tank, of) = match &self.impulsive {
            ImpulsiveConfig::None {} => return Ok(None),
            ImpulsiveConfig::Rocket { thrust_n, isp_s } => {
                (ImpulsiveEngine::rocket(*thrust_n, *isp_s), 0.0, None)
            }
            ImpulsiveConfig::Absrp {
                impulsive_pressure_ratio,
            } => {
                let e = engine.ok_or_else(|| {
                    bad(
                        "impulsive",
                        f64::NAN,
                        "an ABSRP impulsive burn needs an [engine]",
                    )
                })?;
                // tank pressure: compressor outlet at the start or end of the ingestion phase
                let Some(tank) = self.tank_pressure(flight, tr, e) else {
                    return Ok(Some(ImpulsiveOutcome {
                        feasible: false,
                        reason: "no ingestion phase stored oxidizer for the ABSRP impulsive burn"
                            .into(),
                        thrust_n: 0.0,
                        isp_eff_s: 0.0,
                        burn: None,
                        altitude_available_m: end.altitude_m,
                        oxidizer_needed_kg: 0.0,
                        oxidizer_stored_kg: end.oxidizer_stored_kg,
                        tank_pressure_pa: 0.0,
                    }));
                };
                (
                    e.impulsive(tank, *impulsive_pressure_ratio, p_inf)?,
                    tank,
                    Some(e.of_ratio()),
                )
            }
        };
        // the burn starts at the end state's mass and ends at rest
        let solved = solve_burn_from_start(&eng, end.mass_kg, end.speed_m_s, end.speed_m_s, g);
        let (feasible, reason, burn) = match solved {
            Ok(b) => (true, String::new(), Some(b)),
            Err(e) => (false, e.to_string(), None),
        };
        let ox_needed = match (of, burn) {
            (Some(of), Some(b)) => b.m_prop_kg * of / (1.0 + of),
            _ => 0.0,
        };
        let mut feasible = feasible;
        let mut reason = reason;
        // the store's tolerance is the sizing's targeting tolerance (0.1 % + 1 kg)
        if feasible && ox_needed > end.oxidizer_stored_kg * (1.0 + 1e-3) + 1.0 {
            feasible = false;
            reason = format!(
                "needs {ox_needed:.0} kg of stored oxidizer, {:.0} kg stored",
                end.oxidizer_stored_kg
            );
        }
        if let Some(b) = burn {
            if feasible && b.altitude_needed_m > end.altitude_m + IMPULSIVE_ALTITUDE_SLACK_M {
                feasible = false;
                reason = format!(
                    "the burn needs {:.0} m of altitude, {:.0} m remain",
                    b.altitude_needed_m, end.altitude_m
                );
            }
        }
        Ok(Some(ImpulsiveOutcome {
            feasible,
            reason,
            thrust_n: eng.thrust_n(),
            isp_eff_s: eng.isp_eff_s(),
            burn: burn.map(Into::into),
            altitude_available_m: end.altitude_m,
            oxidizer_needed_kg: ox_needed,
            oxidizer_stored_kg: end.oxidizer_stored_kg,
            tank_pressure_pa: tank,
        }))
    }
}
