//! The disc parameters a calibration may move, their default bounds, how each is written into a
//! [`Soil`], and which figures each is known to raise (for the out-of-reach verdict's advice).
//!
//! | parameter | soil field | default bounds | scale |
//! |---|---|---|---|
//! | `friction_disc` | `contact.friction_disc` | 0.1–1.0 | linear |
//! | `rolling_resistance` | `contact.rolling` μr (EPSD2 when the soil has none) | 0–0.5 | linear |
//! | `adhesion_ratio` | `contact.tension_ratio` | 0–1 | linear |
//! | `bond_pa` | `contact.bond_pa` (the bond stress σ_b) | 0–20,000 Pa | linear |
//! | `kn` | `kn_n_m` (a profile scaled) | start/10 – start·10 | logarithmic |
//! | `disc_density` | `density_kg_m3` (a profile scaled) | 500–5000 kg/m³ | solved from the bulk density |
//!
//! Disc density is no dimension of the surrogate: a settled bed's slice bulk density is its
//! packing fraction times the disc density, ρ_bulk = P·ρ_disc, and P does not depend on ρ_disc
//! (the discs' overlaps under their own weight, ρ·g·H/kn, are a small share of a diameter), so
//! it is solved as ρ_disc = ρ_bulk/P once P is measured ([`super::run`]).

use serde::{Deserialize, Serialize};

use crate::dem::{ContactLaw, DepthProfile, RollingResistance};
use crate::soiltest::Soil;

use super::targets::Figure;

/// A disc parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Parameter {
    /// Interparticle (disc–disc) Coulomb friction μ.
    FrictionDisc,
    /// Rolling-resistance coefficient μr.
    RollingResistance,
    /// Adhesion: the tension spring's kn_tension/kn.
    AdhesionRatio,
    /// The bond stress σ_b (Pa): a pull-off force per contact that does not grow with its
    /// preload ([`crate::dem::ContactParams::bond_pa`]).
    BondPa,
    /// Disc compression stiffness kn (N/m).
    Kn,
    /// Disc density (kg/m³).
    DiscDensity,
}

impl Parameter {
    /// Every parameter, in the order results list them.
    pub const ALL: [Parameter; 6] = [
        Parameter::FrictionDisc,
        Parameter::RollingResistance,
        Parameter::AdhesionRatio,
        Parameter::BondPa,
        Parameter::Kn,
        Parameter::DiscDensity,
    ];

    /// The key in specs and results.
    pub fn key(self) -> &'static str {
        match self {
            Parameter::FrictionDisc => "friction_disc",
            Parameter::RollingResistance => "rolling_resistance",
            Parameter::AdhesionRatio => "adhesion_ratio",
            Parameter::BondPa => "bond_pa",
            Parameter::Kn => "kn",
            Parameter::DiscDensity => "disc_density",
        }
    }

    /// The symbol a sentence uses ("μ 0.9").
    pub fn symbol(self) -> &'static str {
        match self {
            Parameter::FrictionDisc => "μ",
            Parameter::RollingResistance => "μr",
            Parameter::AdhesionRatio => "adhesion ratio",
            Parameter::BondPa => "σ_b",
            Parameter::Kn => "kn",
            Parameter::DiscDensity => "disc density",
        }
    }

    /// The value formatted with its unit.
    pub fn show(self, v: f64) -> String {
        match self {
            Parameter::Kn => format!("{v:.3e} N/m"),
            Parameter::DiscDensity => format!("{v:.0} kg/m³"),
            Parameter::BondPa => format!("{v:.0} Pa"),
            _ => format!("{v:.3}"),
        }
    }

    /// Default bounds, given the start soil.
    pub fn default_bounds(self, start: &Soil) -> [f64; 2] {
        match self {
            Parameter::FrictionDisc => [0.1, 1.0],
            Parameter::RollingResistance => [0.0, 0.5],
            Parameter::AdhesionRatio => [0.0, 1.0],
            Parameter::BondPa => [0.0, 20_000.0],
            Parameter::Kn => {
                let k = self.read(start);
                [k / 10.0, k * 10.0]
            }
            Parameter::DiscDensity => [500.0, 5000.0],
        }
    }

    /// The bounds a parameter may be given within.
    pub fn limits(self) -> [f64; 2] {
        match self {
            Parameter::FrictionDisc => [0.0, 5.0],
            Parameter::RollingResistance => [0.0, 2.0],
            Parameter::AdhesionRatio => [0.0, 10.0],
            Parameter::BondPa => [0.0, 1e7],
            Parameter::Kn => [1.0, 1e10],
            Parameter::DiscDensity => [10.0, 50_000.0],
        }
    }

    /// Whether the surrogate sees it on a logarithmic scale.
    pub fn logarithmic(self) -> bool {
        self == Parameter::Kn
    }

    /// Its value in `soil` (a profile's at mid-depth).
    pub fn read(self, soil: &Soil) -> f64 {
        match self {
            Parameter::FrictionDisc => soil.contact.friction_disc,
            Parameter::RollingResistance => match soil.contact.rolling {
                RollingResistance::Off => 0.0,
                r => r.mu_r(),
            },
            Parameter::AdhesionRatio => soil.contact.tension_ratio,
            Parameter::BondPa => soil.contact.bond_pa,
            Parameter::Kn => soil.kn_n_m.at(0.5),
            Parameter::DiscDensity => soil.density_kg_m3.at(0.5),
        }
    }

    /// Writes `v` into `soil` (a depth profile scaled so that its mid-depth value is `v`).
    pub fn write(self, soil: &mut Soil, v: f64) {
        match self {
            Parameter::FrictionDisc => soil.contact.friction_disc = v,
            Parameter::RollingResistance => {
                soil.contact.rolling = match soil.contact.rolling {
                    RollingResistance::Off => RollingResistance::Epsd2 { mu_r: v },
                    RollingResistance::ConstantTorque { .. } => {
                        RollingResistance::ConstantTorque { mu_r: v }
                    }
                    RollingResistance::ElasticPlastic { kr_nm_rad, .. } => {
                        RollingResistance::ElasticPlastic { mu_r: v, kr_nm_rad }
                    }
                    RollingResistance::Epsd2 { .. } => RollingResistance::Epsd2 { mu_r: v },
                }
            }
            Parameter::AdhesionRatio => soil.contact.tension_ratio = v,
            Parameter::BondPa => soil.contact.bond_pa = v,
            Parameter::Kn => soil.kn_n_m = scaled(soil.kn_n_m, v),
            Parameter::DiscDensity => soil.density_kg_m3 = scaled(soil.density_kg_m3, v),
        }
        // a preset's fixed step was chosen for its own discs: moved mass or stiffness takes the
        // stable step of the new ones
        if matches!(self, Parameter::Kn | Parameter::DiscDensity) {
            soil.time_step_s = None;
        }
    }

    /// The figures this parameter is known to raise on a 2D disc bed.
    pub fn raises(self, f: Figure) -> bool {
        use Figure::*;
        match self {
            Parameter::FrictionDisc | Parameter::RollingResistance => {
                matches!(f, PeakPhiDeg | CriticalPhiDeg | ReposeDeg)
            }
            Parameter::AdhesionRatio | Parameter::BondPa => matches!(f, CohesionPa),
            Parameter::Kn => matches!(f, BekkerKPaPerMN),
            Parameter::DiscDensity => matches!(f, BulkDensityKgM3),
        }
    }

    /// Whether a spec that names no free parameters frees it when a target depends on it: not the
    /// bond, so that a cohesion target frees the tension spring alone, as it did before the bond
    /// existed; the bond is free when named.
    pub fn freed_by_default(self) -> bool {
        self != Parameter::BondPa
    }

    /// Why the parameter has no effect in `soil`, if it has none (adhesion under a law without
    /// the tension spring).
    pub fn inert_in(self, soil: &Soil) -> Option<&'static str> {
        (self == Parameter::AdhesionRatio && soil.contact.law == ContactLaw::Conventional)
            .then_some(
                "the soil's contact law is `conventional`, which has no tension spring: give a \
             `modified_*` law for an adhesion ratio to act",
            )
    }
}

/// `p` scaled so that its mid-depth value is `v`.
fn scaled(p: DepthProfile, v: f64) -> DepthProfile {
    match p {
        // exactly v, not v/value·value
        DepthProfile::Uniform { .. } => DepthProfile::Uniform { value: v },
        _ => p.scaled(v / p.at(0.5)),
    }
}

/// A free parameter with its bounds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Free {
    /// The parameter.
    pub parameter: Parameter,
    /// Lower bound.
    pub min: f64,
    /// Upper bound.
    pub max: f64,
}

impl Free {
    /// The point of the unit interval that `v` maps to.
    pub fn to_unit(&self, v: f64) -> f64 {
        if self.parameter.logarithmic() {
            (v.ln() - self.min.ln()) / (self.max.ln() - self.min.ln())
        } else {
            (v - self.min) / (self.max - self.min)
        }
    }

    /// The value at `u` of the unit interval.
    pub fn from_unit(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        if self.parameter.logarithmic() {
            (self.min.ln() + u * (self.max.ln() - self.min.ln())).exp()
        } else {
            self.min + u * (self.max - self.min)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rolling_resistance_written_into_a_soil_without_it_is_epsd2_and_kn_scales_its_profile() {
        let mut s = Soil::preset("quick-standard").unwrap();
        Parameter::RollingResistance.write(&mut s, 0.3);
        assert_eq!(s.contact.rolling, RollingResistance::Epsd2 { mu_r: 0.3 });
        s.kn_n_m = DepthProfile::Linear {
            top: 1e4,
            bottom: 3e4,
        };
        Parameter::Kn.write(&mut s, 4e4);
        assert_eq!(
            s.kn_n_m,
            DepthProfile::Linear {
                top: 2e4,
                bottom: 6e4
            }
        );
        assert_eq!(s.time_step_s, None);
        assert_eq!(Parameter::Kn.read(&s), 4e4);
    }

    #[test]
    fn a_logarithmic_parameter_maps_its_bounds_geometric_mean_to_the_middle() {
        let f = Free {
            parameter: Parameter::Kn,
            min: 1e4,
            max: 1e6,
        };
        assert!((f.to_unit(1e5) - 0.5).abs() < 1e-12);
        assert!((f.from_unit(0.5) / 1e5 - 1.0).abs() < 1e-12);
    }
}
