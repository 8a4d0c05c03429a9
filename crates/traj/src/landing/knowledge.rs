//! What the vehicle knows while it flies the landing: its atmosphere model and its navigation
//! error (docs/FLIGHT_RULES.md).

use super::local_frame;
use crate::atmosphere::Atmosphere;
use crate::sim::{ix, Flight, State};
use serde::{Deserialize, Serialize};

/// What the vehicle knows while it flies the landing: the atmosphere model its guidance plans
/// with and its navigation error. The simulation always flies the true state in the true
/// atmosphere.
#[derive(Clone, Copy, Default)]
pub struct Knowledge<'a> {
    /// The guidance's own atmosphere (None: it knows the true one, as the thesis assumes).
    pub atmosphere: Option<&'a dyn Atmosphere>,
    pub navigation: NavigationError,
}

/// A filter-free navigation error: the navigated altitude is h (1 + `altitude_fraction`) and
/// each local velocity component v_i (1 + `velocity_fraction[i]`) (east, north, up). Errors
/// proportional to the measured quantity model a radar altimeter and Doppler velocimeter whose
/// errors shrink as the vehicle nears the ground and slows (an assumption stated in
/// docs/MONTE_CARLO.md, not a navigation filter).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct NavigationError {
    pub altitude_fraction: f64,
    pub velocity_fraction: [f64; 3],
}

impl NavigationError {
    /// The navigated altitude and local velocity of a true one.
    pub fn navigated(&self, h_m: f64, v_local: [f64; 3]) -> (f64, [f64; 3]) {
        (
            h_m * (1.0 + self.altitude_fraction),
            [0, 1, 2].map(|i| v_local[i] * (1.0 + self.velocity_fraction[i])),
        )
    }
}

/// The state the vehicle believes it is in: `y` with the navigated altitude and local
/// velocity of `nav` (horizontal position, mass and the rest unchanged).
pub fn navigated_state(flight: &Flight, y: &State, nav: &NavigationError) -> State {
    if *nav == NavigationError::default() {
        return *y;
    }
    let ([east, north, up], h, vl) = local_frame(flight, y);
    let (h_nav, v_nav) = nav.navigated(h, vl);
    let mut out = *y;
    let r = up * (flight.planet.radius_m + h_nav);
    let v = east * v_nav[0] + north * v_nav[1] + up * v_nav[2];
    out.fixed_rows_mut::<3>(ix::POSITION).copy_from(&r);
    out.fixed_rows_mut::<3>(ix::VELOCITY).copy_from(&v);
    out
}
