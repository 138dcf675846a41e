//! Depth profiles for disc density and stiffness (the seed's standard, linear and exponential soils).
//!
//! With z the depth below the bed surface and H the bed height (z/H ∈ [0, 1]):
//!
//! * uniform:      q(z) = q_top
//! * linear:       q(z) = q_top + (q_bottom − q_top)·z/H
//! * exponential:  q(z) = q_top·(q_bottom/q_top)^(z/H) = q_top·exp(b·z/H), b = ln(q_bottom/q_top)
//!
//! The seed's exponential soils are of this form with b = 3 (6,000 → 120,513 kg/m³ and
//! 1,500 → 30,128 N/m are both ratios of e³ = 20.09).

use serde::{Deserialize, Serialize};

use crate::error::{positive, DemError};

/// A property that may vary with depth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum DepthProfile {
    /// The same value everywhere.
    Uniform {
        /// The value.
        value: f64,
    },
    /// Linear in depth, from `top` at the surface to `bottom` at the floor.
    Linear {
        /// Value at the surface.
        top: f64,
        /// Value at the floor.
        bottom: f64,
    },
    /// Exponential in depth, from `top` at the surface to `bottom` at the floor.
    Exponential {
        /// Value at the surface.
        top: f64,
        /// Value at the floor.
        bottom: f64,
    },
}

impl DepthProfile {
    /// The value at relative depth `z_rel` = z/H (clamped to [0, 1]).
    pub fn at(&self, z_rel: f64) -> f64 {
        let z = z_rel.clamp(0.0, 1.0);
        match *self {
            DepthProfile::Uniform { value } => value,
            DepthProfile::Linear { top, bottom } => top + (bottom - top) * z,
            DepthProfile::Exponential { top, bottom } => top * (bottom / top).powf(z),
        }
    }

    /// The largest value anywhere in the bed.
    pub fn max(&self) -> f64 {
        match *self {
            DepthProfile::Uniform { value } => value,
            DepthProfile::Linear { top, bottom } | DepthProfile::Exponential { top, bottom } => {
                top.max(bottom)
            }
        }
    }

    /// The same profile with every value multiplied by `factor` (e.g. tension = 20% of compression).
    pub fn scaled(&self, factor: f64) -> DepthProfile {
        match *self {
            DepthProfile::Uniform { value } => DepthProfile::Uniform {
                value: value * factor,
            },
            DepthProfile::Linear { top, bottom } => DepthProfile::Linear {
                top: top * factor,
                bottom: bottom * factor,
            },
            DepthProfile::Exponential { top, bottom } => DepthProfile::Exponential {
                top: top * factor,
                bottom: bottom * factor,
            },
        }
    }

    /// Checks that every value is finite and > 0, naming `field` otherwise.
    pub fn validate(&self, field: &str) -> Result<(), DemError> {
        match *self {
            DepthProfile::Uniform { value } => positive(&format!("{field}.value"), value),
            DepthProfile::Linear { top, bottom } | DepthProfile::Exponential { top, bottom } => {
                positive(&format!("{field}.top"), top)?;
                positive(&format!("{field}.bottom"), bottom)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_exponential_profile_is_e_cubed_over_the_depth() {
        let p = DepthProfile::Exponential {
            top: 6000.0,
            bottom: 120_513.0,
        };
        assert!((p.at(0.0) - 6000.0).abs() < 1e-9);
        assert!((p.at(1.0) - 120_513.0).abs() < 1e-6);
        // ln(120513/6000) = 3.0000 within 1e-4: the seed's profile is q_top·exp(3·z/H)
        assert!(((120_513.0f64 / 6000.0).ln() - 3.0).abs() < 1e-4);
        assert!((p.at(0.5) - 6000.0 * 1.5f64.exp()).abs() / p.at(0.5) < 1e-4);
    }

    #[test]
    fn linear_profile_is_halfway_at_half_depth() {
        let p = DepthProfile::Linear {
            top: 1500.0,
            bottom: 30_000.0,
        };
        assert!((p.at(0.5) - 15_750.0).abs() < 1e-9);
        assert_eq!(p.at(-1.0), 1500.0);
        assert_eq!(p.at(2.0), 30_000.0);
    }

    #[test]
    fn non_positive_values_are_refused_with_the_field_named() {
        let p = DepthProfile::Linear {
            top: 0.0,
            bottom: 1.0,
        };
        let e = p.validate("soil.density_kg_m3").unwrap_err();
        assert!(e.to_string().contains("soil.density_kg_m3.top"), "{e}");
    }
}
