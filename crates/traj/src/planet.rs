//! Mars: constants, gravity (point mass with optional J2), rotation.
//! Source: shared/data/mars-atmosphere.md (GM, rotation rate, J2, radii).

use nalgebra::Vector3;

/// Mars gravitational parameter, m³/s².
pub const MARS_GM_M3_S2: f64 = 4.282_837e13;
/// Mean volumetric radius, m: the altitude datum of the atmosphere and of every trajectory.
pub const MARS_MEAN_RADIUS_M: f64 = 3_389_500.0;
/// Equatorial radius, m (reference radius of J2).
pub const MARS_EQUATORIAL_RADIUS_M: f64 = 3_396_190.0;
/// Rotation rate, rad/s.
pub const MARS_ROTATION_RAD_S: f64 = 7.088_218e-5;
/// Second zonal harmonic.
pub const MARS_J2: f64 = 1.960_45e-3;
/// Mean surface gravity GM/R², m/s².
pub const MARS_G_SURFACE_M_S2: f64 = MARS_GM_M3_S2 / (MARS_MEAN_RADIUS_M * MARS_MEAN_RADIUS_M);

/// A rotating, spherical planet with point-mass gravity and optional J2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Planet {
    pub gm_m3_s2: f64,
    /// Radius of the altitude datum, m.
    pub radius_m: f64,
    pub rotation_rad_s: f64,
    /// J2 and its reference radius; J2 = 0 gives point-mass gravity.
    pub j2: f64,
    pub j2_radius_m: f64,
}

impl Planet {
    /// Mars with point-mass gravity (the thesis's setting) and rotation.
    pub fn mars() -> Self {
        Self {
            gm_m3_s2: MARS_GM_M3_S2,
            radius_m: MARS_MEAN_RADIUS_M,
            rotation_rad_s: MARS_ROTATION_RAD_S,
            j2: 0.0,
            j2_radius_m: MARS_EQUATORIAL_RADIUS_M,
        }
    }
    /// Mars with J2.
    pub fn mars_j2() -> Self {
        Self {
            j2: MARS_J2,
            ..Self::mars()
        }
    }
    /// Non-rotating Mars (for energy checks and the thesis's simple studies).
    pub fn mars_inertial() -> Self {
        Self {
            rotation_rad_s: 0.0,
            ..Self::mars()
        }
    }

    /// Gravitational acceleration at planet-centred position `r` (z along the spin axis).
    pub fn gravity(&self, r: &Vector3<f64>) -> Vector3<f64> {
        let rn = r.norm();
        let mut g = -self.gm_m3_s2 / (rn * rn * rn) * r;
        if self.j2 != 0.0 {
            let k =
                1.5 * self.j2 * self.gm_m3_s2 * self.j2_radius_m * self.j2_radius_m / rn.powi(5);
            let z2 = (r.z / rn).powi(2);
            g.x += k * r.x * (5.0 * z2 - 1.0);
            g.y += k * r.y * (5.0 * z2 - 1.0);
            g.z += k * r.z * (5.0 * z2 - 3.0);
        }
        g
    }

    /// Gravitational potential (per unit mass, point mass + J2), J/kg.
    pub fn potential(&self, r: &Vector3<f64>) -> f64 {
        let rn = r.norm();
        let mut u = -self.gm_m3_s2 / rn;
        if self.j2 != 0.0 {
            let s = r.z / rn;
            u += self.gm_m3_s2 * self.j2 * self.j2_radius_m.powi(2) / rn.powi(3)
                * 0.5
                * (3.0 * s * s - 1.0);
        }
        u
    }

    pub fn omega(&self) -> Vector3<f64> {
        Vector3::new(0.0, 0.0, self.rotation_rad_s)
    }

    /// Local gravity magnitude at altitude `h_m` (point mass).
    pub fn g_at_altitude(&self, h_m: f64) -> f64 {
        let r = self.radius_m + h_m;
        self.gm_m3_s2 / (r * r)
    }
}
