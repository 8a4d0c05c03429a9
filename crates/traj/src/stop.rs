//! The conditions that end a flight phase ([`Stop`]) and how they read in event logs.

/// When a phase ends (TOML: `stop = [{ mach_below = 3.0 }, { altitude_below = 500.0 }]`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stop {
    MachBelow(f64),
    AltitudeBelow(f64),
    SpeedBelow(f64),
    /// Vehicle mass at or below (propellant exhausted).
    MassBelow(f64),
    /// Stored oxidizer at or above.
    OxidizerStoredAbove(f64),
    /// Stored oxidizer at or below (storage exhausted by a landing burn).
    OxidizerStoredBelow(f64),
    /// A free fall from the current state would touch down within these vertical and
    /// horizontal speeds, m/s (the engine cut-off of a landing).
    SoftFallWithin {
        vertical_m_s: f64,
        horizontal_m_s: f64,
    },
    /// Phase duration, s.
    Duration(f64),
    /// An altitude floor armed by Mach: the altitude is below `altitude_m` while the Mach
    /// number is below `armed_below_mach` (TOML `floor = { altitude_m = 3000.0,
    /// armed_below_mach = 6.0 }`). A staging safeguard that a lifting entry's hypersonic dip
    /// below the floor does not fire.
    Floor {
        altitude_m: f64,
        armed_below_mach: f64,
    },
    /// The altitude left equals what an impulsive burn of this engine needs to stop the
    /// vehicle (plus `margin_m`): the latest impulsive start, which minimises its Δv. While the
    /// burn is infeasible (Δv above the engine's maximum) the phase goes on; if the altitude left
    /// is already short at the phase start, the stop arms once it is not (see `fly_state`).
    ImpulsiveAltitude {
        mdot_kg_s: f64,
        isp_eff_s: f64,
        margin_m: f64,
    },
}

/// A stop's threshold for people: four significant digits, integers above 1000 (a sized
/// threshold such as 24255.160280372613 kg reads 24255 kg; the exact value is in the config).
fn short(x: f64) -> String {
    if !x.is_finite() || x == 0.0 {
        return format!("{x}");
    }
    let digits = (3 - x.abs().log10().floor() as i32).clamp(0, 6) as usize;
    let t = format!("{x:.digits$}");
    if t.contains('.') {
        t.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        t
    }
}

impl std::fmt::Display for Stop {
    /// The condition in words (event logs, plot labels and printouts).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Stop::MachBelow(x) => write!(f, "Mach below {}", short(x)),
            Stop::AltitudeBelow(x) => write!(f, "altitude below {} m", short(x)),
            Stop::SpeedBelow(x) => write!(f, "speed below {} m/s", short(x)),
            Stop::MassBelow(x) => write!(f, "mass below {} kg", short(x)),
            Stop::OxidizerStoredAbove(x) => write!(f, "stored oxidizer above {} kg", short(x)),
            Stop::OxidizerStoredBelow(x) => write!(f, "stored oxidizer below {} kg", short(x)),
            Stop::SoftFallWithin {
                vertical_m_s,
                horizontal_m_s,
            } => write!(
                f,
                "engine cut-off (free fall within {vertical_m_s} m/s vertical, {horizontal_m_s} m/s horizontal)"
            ),
            Stop::Duration(x) => write!(f, "after {x:.2} s"),
            Stop::Floor {
                altitude_m,
                armed_below_mach,
            } => write!(
                f,
                "altitude floor {} m (armed below Mach {})",
                short(altitude_m),
                short(armed_below_mach)
            ),
            Stop::ImpulsiveAltitude { margin_m, .. } => {
                write!(f, "impulsive-burn altitude reached (margin {margin_m} m)")
            }
        }
    }
}
