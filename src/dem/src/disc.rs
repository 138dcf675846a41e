//! Discs: the particles of the 2D model.
//!
//! A disc of radius r, out-of-plane thickness t and density ρ has
//! m = ρ·π·r²·t and I = ½·m·r² (a solid cylinder about its axis).
//!
//! The state the step touches (position, velocity, spin, radius, 1/m, 1/I) is packed into one
//! 64-byte, cache-line-aligned record: the pair kernel reads most of these fields of both discs, so
//! one record is one cache-line load, where a struct of arrays would need six. Everything else
//! (stable id, stiffness, contact history) lives in separate arrays of the world.

use serde::{Deserialize, Serialize};

/// The hot state of one disc (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[repr(C, align(64))]
pub struct Disc {
    /// Centre x (m), horizontal.
    pub x: f64,
    /// Centre y (m), vertical, up.
    pub y: f64,
    /// Velocity x (m/s).
    pub vx: f64,
    /// Velocity y (m/s).
    pub vy: f64,
    /// Spin ω (rad/s), counter-clockwise positive.
    pub w: f64,
    /// Radius (m).
    pub r: f64,
    /// 1/mass (1/kg).
    pub inv_m: f64,
    /// 1/I, I = ½·m·r² (1/(kg·m²)).
    pub inv_i: f64,
}

impl Disc {
    /// Mass (kg).
    pub fn mass_kg(&self) -> f64 {
        1.0 / self.inv_m
    }

    /// A disc of radius `r` and mass `m` at (x, y), at rest.
    pub fn new(x: f64, y: f64, r: f64, m: f64) -> Disc {
        Disc {
            x,
            y,
            r,
            inv_m: 1.0 / m,
            inv_i: 2.0 / (m * r * r),
            ..Disc::default()
        }
    }

    /// Sets the mass (kg), keeping 1/I consistent.
    pub fn set_mass(&mut self, m: f64) {
        self.inv_m = 1.0 / m;
        self.inv_i = 2.0 / (m * self.r * self.r);
    }

    /// Kinetic energy, translation plus rotation (J).
    pub fn kinetic_energy_j(&self) -> f64 {
        let m = self.mass_kg();
        0.5 * m * (self.vx * self.vx + self.vy * self.vy)
            + 0.25 * m * self.r * self.r * self.w * self.w
    }
}

/// What a disc is made from: geometry, material and initial motion.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DiscInit {
    /// Centre x (m).
    pub x_m: f64,
    /// Centre y (m).
    pub y_m: f64,
    /// Radius (m).
    pub radius_m: f64,
    /// Density (kg/m³); the mass is ρ·π·r²·thickness.
    pub density_kg_m3: f64,
    /// Normal compression stiffness (N/m).
    pub kn_n_m: f64,
    /// Initial velocity x (m/s).
    pub vx_m_s: f64,
    /// Initial velocity y (m/s).
    pub vy_m_s: f64,
    /// Initial spin (rad/s).
    pub spin_rad_s: f64,
}

impl DiscInit {
    /// A disc at rest.
    pub fn at_rest(x_m: f64, y_m: f64, radius_m: f64, density_kg_m3: f64, kn_n_m: f64) -> DiscInit {
        DiscInit {
            x_m,
            y_m,
            radius_m,
            density_kg_m3,
            kn_n_m,
            vx_m_s: 0.0,
            vy_m_s: 0.0,
            spin_rad_s: 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn disc_record_is_one_cache_line() {
        assert_eq!(std::mem::size_of::<Disc>(), 64);
        assert_eq!(std::mem::align_of::<Disc>(), 64);
    }

    #[test]
    fn inertia_is_half_m_r_squared() {
        let d = Disc::new(0.0, 0.0, 0.002, 0.5);
        assert!((1.0 / d.inv_i - 0.5 * 0.5 * 0.002 * 0.002).abs() < 1e-18);
    }
}
