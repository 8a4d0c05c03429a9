//! Settings of a flown landing (`[landing.options]`, `[vehicle.landing_options]`).

use super::check;
use crate::error::Result;
use crate::guidance::GuidanceSettings;
use serde::{Deserialize, Serialize};

/// Settings of a flown landing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LandingOptions {
    /// Guidance time intervals N.
    pub guidance_nodes: usize,
    /// Interval between guidance solves from the flown state, s.
    pub resolve_interval_s: f64,
    /// No re-solve once the plan has less than this to go, s.
    pub final_lock_s: f64,
    /// Largest thrust angle from the local vertical, deg.
    pub pointing_max_deg: f64,
    /// Lowest throttle: fraction of full thrust (rocket) or of full combustion pressure
    /// (ABSRP on stored oxidizer). An assumption (deep-throttling engines reach 0.1–0.2;
    /// 0.4 keeps the engine well inside its tested range).
    pub throttle_min: f64,
    pub touchdown_vertical_m_s: f64,
    pub touchdown_horizontal_m_s: f64,
    /// Descent rate of the terminal phase after the plan's end, m/s.
    pub terminal_rate_m_s: f64,
    /// Longest terminal phase, s.
    pub terminal_max_s: f64,
    /// Drag in the guidance model (the simulation always flies it).
    pub guidance_drag: bool,
    /// Stored oxidizer carried beyond what the ignition screen's full-thrust burn needs, as a
    /// fraction (sizing of ABSRP-Only; a design choice, not from the thesis).
    pub stored_oxidizer_margin: f64,
    /// Fraction of the available maximum thrust the guidance and the ignition predictor plan
    /// with; the rest is the reserve that absorbs dispersions (Açıkmeşe & Ploen 2007 plan
    /// within 0.8 T_max; Apollo braked at ~92.5 % with guidance asking for more). 1: no margin
    /// (the thesis's full-thrust burn).
    pub thrust_margin: f64,
    /// Interval of the ignition predictor's cycles during the descent (`ignition = "guided"`), s.
    pub ignition_cycle_s: f64,
    /// The guided ignition fires at the latest the predictor's burn at `thrust_margin` stops
    /// the vehicle this far above the ground, m (Noyes & Mease: an altitude trigger with a
    /// margin above the minimum; the value is an assumption: ~8 s of terminal descent at
    /// 60 m/s).
    pub ignition_altitude_margin_m: f64,
    /// On an infeasible re-solve the landing flies maximum braking (full thrust against the
    /// velocity) for this long and solves again, s.
    pub fallback_braking_s: f64,
    /// Most fallback segments per landing before the run is given up.
    pub max_fallbacks: usize,
    /// Bandwidth ω of the plan tracking between re-solves, rad/s: the flown acceleration is
    /// the plan's plus 2ω (v_plan − v̂) + ω² (h_plan − ĥ) ẑ on the navigated state (a
    /// critically damped loop on the vertical channel; the landing site is free, so the
    /// horizontal channel tracks velocity only). 0: the plan flown open loop between
    /// re-solves.
    pub tracking_bandwidth_rad_s: f64,
    /// Glide slope of the guidance, deg above the horizontal about the landing site (None:
    /// only above the ground).
    pub glide_slope_deg: Option<f64>,
    /// Fraction of each plan's duration, at its end, flown as a vertical descent (no
    /// horizontal velocity or thrust): a touchdown reached a little early errs in vertical
    /// speed (limit `touchdown_vertical_m_s`) instead of horizontal. 0: the fuel-optimal
    /// plan arrives along its path.
    pub vertical_descent_fraction: f64,
    /// Closed-loop re-solves per final-time search: between searches a re-solve keeps the
    /// previous plan's time to go (one full-resolution solve, drag converged) and searches
    /// only when that is infeasible. 1: every re-solve searches.
    pub full_search_every: usize,
    /// Time intervals of the guided ignition's predictions (the plans whose feasibility and
    /// propellant trend decide the ignition; the flown plans use `guidance_nodes`).
    pub ignition_prediction_nodes: usize,
    /// Drag fixed-point tolerance of the closed-loop re-solves after the first plan, m/s²
    /// (the first plan and the predictions converge to 1e-3): the next re-solve continues
    /// the iteration from the flown state. Those re-solves also skip the full-resolution
    /// refinement of the final time.
    pub resolve_drag_tol_m_s2: f64,
    /// Relative gap and feasibility tolerance of those re-solves' final SOCP (the first plan
    /// and the predictions: 1e-8).
    pub resolve_solver_tol: f64,
}

impl Default for LandingOptions {
    fn default() -> Self {
        Self {
            guidance_nodes: 40,
            resolve_interval_s: 2.0,
            final_lock_s: 1.5,
            pointing_max_deg: 90.0,
            throttle_min: 0.4,
            touchdown_vertical_m_s: 2.0,
            touchdown_horizontal_m_s: 1.0,
            terminal_rate_m_s: 1.0,
            terminal_max_s: 60.0,
            guidance_drag: true,
            stored_oxidizer_margin: 0.1,
            thrust_margin: 0.8,
            ignition_cycle_s: 1.0,
            ignition_altitude_margin_m: 500.0,
            fallback_braking_s: 1.0,
            max_fallbacks: 30,
            tracking_bandwidth_rad_s: 2.0,
            glide_slope_deg: None,
            vertical_descent_fraction: 0.1,
            full_search_every: 1,
            ignition_prediction_nodes: 10,
            resolve_drag_tol_m_s2: 1e-2,
            resolve_solver_tol: 1e-6,
        }
    }
}

impl LandingOptions {
    pub fn validate(&self) -> Result<()> {
        let chk = check;
        let n = self.guidance_nodes as f64;
        chk(
            "landing.guidance_nodes",
            n,
            (4..=400).contains(&self.guidance_nodes),
            "must be in 4..=400",
        )?;
        let pos = |v: f64| v > 0.0 && v.is_finite();
        chk(
            "landing.resolve_interval_s",
            self.resolve_interval_s,
            self.resolve_interval_s >= 0.1 && self.resolve_interval_s.is_finite(),
            "must be >= 0.1 s",
        )?;
        chk(
            "landing.final_lock_s",
            self.final_lock_s,
            self.final_lock_s >= 0.0 && self.final_lock_s.is_finite(),
            "must be >= 0 s",
        )?;
        chk(
            "landing.pointing_max_deg",
            self.pointing_max_deg,
            (0.0..=180.0).contains(&self.pointing_max_deg),
            "must be in 0..=180",
        )?;
        chk(
            "landing.throttle_min",
            self.throttle_min,
            self.throttle_min > 0.0 && self.throttle_min <= 1.0,
            "must be in (0, 1]",
        )?;
        chk(
            "landing.touchdown_vertical_m_s",
            self.touchdown_vertical_m_s,
            pos(self.touchdown_vertical_m_s),
            "must be > 0",
        )?;
        chk(
            "landing.touchdown_horizontal_m_s",
            self.touchdown_horizontal_m_s,
            pos(self.touchdown_horizontal_m_s),
            "must be > 0",
        )?;
        chk(
            "landing.terminal_rate_m_s",
            self.terminal_rate_m_s,
            pos(self.terminal_rate_m_s),
            "must be > 0",
        )?;
        chk(
            "landing.stored_oxidizer_margin",
            self.stored_oxidizer_margin,
            (0.0..=2.0).contains(&self.stored_oxidizer_margin),
            "must be in 0..=2",
        )?;
        chk(
            "landing.thrust_margin",
            self.thrust_margin,
            self.thrust_margin >= 0.3 && self.thrust_margin <= 1.0,
            "must be in [0.3, 1] (the fraction of the maximum thrust the guidance plans with)",
        )?;
        chk(
            "landing.full_search_every",
            self.full_search_every as f64,
            (1..=100).contains(&self.full_search_every),
            "must be in 1..=100 (re-solves per final-time search)",
        )?;
        chk(
            "landing.ignition_prediction_nodes",
            self.ignition_prediction_nodes as f64,
            (4..=400).contains(&self.ignition_prediction_nodes),
            "must be in 4..=400",
        )?;
        chk(
            "landing.resolve_drag_tol_m_s2",
            self.resolve_drag_tol_m_s2,
            self.resolve_drag_tol_m_s2 >= 1e-6 && self.resolve_drag_tol_m_s2 <= 1.0,
            "must be in [1e-6, 1] m/s^2",
        )?;
        chk(
            "landing.resolve_solver_tol",
            self.resolve_solver_tol,
            self.resolve_solver_tol >= 1e-12 && self.resolve_solver_tol <= 1e-3,
            "must be in [1e-12, 1e-3]",
        )?;
        chk(
            "landing.ignition_cycle_s",
            self.ignition_cycle_s,
            self.ignition_cycle_s >= 0.05 && self.ignition_cycle_s <= 10.0,
            "must be in [0.05, 10] s",
        )?;
        chk(
            "landing.ignition_altitude_margin_m",
            self.ignition_altitude_margin_m,
            self.ignition_altitude_margin_m >= 0.0 && self.ignition_altitude_margin_m <= 20_000.0,
            "must be in [0, 20000] m",
        )?;
        chk(
            "landing.fallback_braking_s",
            self.fallback_braking_s,
            self.fallback_braking_s >= 0.1 && self.fallback_braking_s <= 30.0,
            "must be in [0.1, 30] s",
        )?;
        chk(
            "landing.tracking_bandwidth_rad_s",
            self.tracking_bandwidth_rad_s,
            self.tracking_bandwidth_rad_s >= 0.0 && self.tracking_bandwidth_rad_s <= 20.0,
            "must be in [0, 20] rad/s (0: open loop)",
        )?;
        if let Some(g) = self.glide_slope_deg {
            chk(
                "landing.glide_slope_deg",
                g,
                (0.0..89.0).contains(&g),
                "must be in [0, 89) deg above the horizontal",
            )?;
        }
        chk(
            "landing.vertical_descent_fraction",
            self.vertical_descent_fraction,
            (0.0..=0.5).contains(&self.vertical_descent_fraction),
            "must be in [0, 0.5]",
        )?;
        chk(
            "landing.max_fallbacks",
            self.max_fallbacks as f64,
            self.max_fallbacks <= 1000,
            "must be in 0..=1000",
        )?;
        chk(
            "landing.terminal_max_s",
            self.terminal_max_s,
            pos(self.terminal_max_s) && self.terminal_max_s <= 3600.0,
            "must be in (0, 3600] s",
        )
    }

    pub(super) fn guidance_settings(&self) -> GuidanceSettings {
        GuidanceSettings {
            nodes: self.guidance_nodes,
            ..GuidanceSettings::default()
        }
    }

    /// The settings of a closed-loop re-solve after the first plan: its tolerances, no
    /// full-resolution refinement of the final time (a hinted solve skips it anyway; the next
    /// re-solve starts from this plan), and `hold` keeps the hinted time to go when it still
    /// lands.
    pub(super) fn resolve_settings(&self, hold: bool) -> GuidanceSettings {
        GuidanceSettings {
            hold_final_time: hold,
            refine_final_time: false,
            drag_tol_m_s2: self.resolve_drag_tol_m_s2,
            solver_tol: self.resolve_solver_tol,
            ..self.guidance_settings()
        }
    }
}
