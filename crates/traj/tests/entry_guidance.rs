//! The entry guidance (crates/traj/src/entry_guidance.rs) steers the hypersonic phase of the
//! sized slender ABSRP-Only vehicle (data/config/fly_absrp_only.toml, its GA bank profile as
//! the reference) to the reference flight's staging altitude under ±15 % density bias (the
//! EDL-Py / petunia 3σ density dispersion, ../shared/reference/robust-edl.md), where the open-
//! loop profile misses by kilometres; nominal it keeps the reference path.

use absrp_traj::atmosphere::{AtmState, Atmosphere};
use absrp_traj::entry_guidance::EntryGuidanceConfig;
use absrp_traj::mission::{FlightEnv, MissionConfig, MissionResult};

const MISSION: &str = include_str!("../../../data/config/fly_absrp_only.toml");

/// The true atmosphere with its density scaled (a global bias: season, dust).
struct Scaled<'a>(&'a dyn Atmosphere, f64);
impl Atmosphere for Scaled<'_> {
    fn state(&self, h: f64) -> AtmState {
        let s = self.0.state(h);
        AtmState {
            rho_kg_m3: s.rho_kg_m3 * self.1,
            p_pa: s.p_pa * self.1,
            ..s
        }
    }
}

/// The entry phase alone (no engine, no landing).
fn entry_only() -> MissionConfig {
    let mut m = MissionConfig::from_toml(MISSION).unwrap();
    m.phases.truncate(1);
    m.landing = None;
    m.engine = None;
    m
}

fn fly(m: &MissionConfig, scale: f64) -> MissionResult {
    let model = m.atmosphere.build().unwrap();
    let truth = Scaled(model.as_ref(), scale);
    m.fly_in(&FlightEnv {
        atmosphere: Some(&truth),
        guidance_atmosphere: Some(model.as_ref()),
        ..FlightEnv::default()
    })
    .unwrap()
}

fn staging(r: &MissionResult) -> (f64, f64, &'static str) {
    let e = r.trajectory.events.last().unwrap();
    let s = r.trajectory.last();
    (
        s.altitude_m,
        s.mach,
        if e.what == "ground" {
            "ground"
        } else {
            "staged"
        },
    )
}

#[test]
fn guided_entry_reaches_the_staging_altitude_under_density_bias() {
    let open = entry_only();
    let (h_ref, m_ref, how) = staging(&fly(&open, 1.0));
    assert_eq!(how, "staged");
    let mut guided = open.clone();
    guided.phases[0].guidance = Some(EntryGuidanceConfig::new(h_ref));
    let gamma_ref = fly(&open, 1.0).trajectory.last().gamma_deg;
    for scale in [1.0, 0.85, 1.15] {
        let (ho, mo, how_o) = staging(&fly(&open, scale));
        let g = fly(&guided, scale);
        let (hg, mg, how_g) = staging(&g);
        let rep = g.entry_guidance[0].1;
        eprintln!(
            "density x{scale}: open loop {how_o} at {ho:.0} m Mach {mo:.2}; guided {how_g} at \
             {hg:.0} m Mach {mg:.2} (target {h_ref:.0} m, Mach {m_ref:.2}); {rep:?}"
        );
        if scale == 0.85 {
            // thinner air: the open-loop profile reaches the ground above the staging Mach
            assert_eq!(how_o, "ground");
        }
        if scale == 1.15 {
            assert!(ho > h_ref + 1000.0, "open loop x1.15 at {ho:.0} m");
        }
        if scale == 1.0 {
            // nominal: the guidance keeps the reference (its model has the Coriolis term)
            assert!(rep.final_shift.abs() < 0.05, "{}", rep.final_shift);
            let gamma = g.trajectory.last().gamma_deg;
            assert!(
                (gamma - gamma_ref).abs() < 1.0,
                "{gamma} vs {gamma_ref} deg"
            );
        }
        assert_eq!(how_g, "staged", "x{scale}");
        assert_eq!(rep.saturated_corrections, 0);
        assert!(
            (rep.density_ratio - scale).abs() < 0.01,
            "{}",
            rep.density_ratio
        );
        assert!(
            (hg - h_ref).abs() < 300.0,
            "x{scale}: {hg:.0} vs {h_ref:.0} m"
        );
    }
}

/// A guided phase is validated with the mission: no reference profile, a duration stop or
/// a target out of range are refused naming the key.
#[test]
fn guided_phase_configs_are_checked() {
    let mut m = entry_only();
    m.phases[0].guidance = Some(EntryGuidanceConfig::new(-5.0));
    let e = m.validate().unwrap_err().to_string();
    assert!(e.contains("guidance.target_altitude_m"), "{e}");
    m.phases[0].guidance = Some(EntryGuidanceConfig::new(6000.0));
    m.phases[0].bank_deg = None;
    let e = m.validate().unwrap_err().to_string();
    assert!(e.contains("reference bank profile"), "{e}");
    let text = MISSION.replace(
        "[[phases.stop]]\nmach_below",
        "[phases.guidance]\ntarget_altitude_m = 6000.0\ncycle_s = 0.0\n[[phases.stop]]\nmach_below",
    );
    let e = MissionConfig::from_toml(&text)
        .and_then(|m| m.validate())
        .unwrap_err()
        .to_string();
    assert!(e.contains("guidance.cycle_s"), "{e}");
}
