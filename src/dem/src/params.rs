//! Contact-law parameters, chosen per simulation.
//!
//! Stiffness is per disc (so that depth-graded soils work); everything else here is a ratio or a
//! coefficient shared by all contacts. The per-contact constants are
//!
//! * normal (compression) stiffness of a disc pair: kn = 2·kn_i·kn_j / (kn_i + kn_j), the series
//!   combination of two half-contacts (equals kn_i when both discs are alike); against a wall
//!   (rigid) kn = kn_i;
//! * tension stiffness (modified law only): kn_tension = `tension_ratio` · kn (seed: 0.5 in the
//!   preliminary run, 0.2 in the calibration runs);
//! * tangential stiffness: ks = `tangential_ratio` · kn (seed preliminary: 450/1800 = 0.25);
//! * viscous damping, normal and tangential: c = 2·ζ·sqrt(m_eff·k), m_eff = m_i·m_j/(m_i + m_j)
//!   (m_i against a wall), k the spring constant acting at that moment, ζ = `damping_ratio`.

use serde::{Deserialize, Serialize};

use crate::error::{non_negative, positive, DemError};

/// Which normal contact law acts between discs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ContactLaw {
    /// Linear spring on the overlap, repulsive spring only, no force after separation.
    Conventional,
    /// Oida & Ohkubo's law to the letter: compression spring while approaching, tension spring
    /// (natural length = the smallest centre distance reached so far) while moving apart, during
    /// overlap only. Cannot hold a loaded bed at rest (see [`crate::contact::oida_ohkubo_adhesive`]).
    Modified,
    /// The same compression and tension springs acting together, so that the force is continuous:
    /// the presets' law.
    #[default]
    ModifiedContinuous,
}

/// Rolling resistance between discs: a torque that opposes their relative rotation.
///
/// One of the effects that the baseline DEM leaves out; off by default.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum RollingResistance {
    /// No rolling resistance.
    #[default]
    Off,
    /// Constant torque (Ai et al. 2011, model A): M = −μr·r_eff·|Fn|·sign(ωi − ωj).
    ConstantTorque {
        /// Rolling-resistance coefficient μr (dimensionless).
        mu_r: f64,
    },
    /// Elastic–plastic spring (Ai et al. 2011, model C without its dashpot): M accumulates
    /// −kr·(ωi − ωj)·dt with kr = 2.25·kn·μr²·r_eff², capped at μr·r_eff·|Fn|.
    ElasticPlastic {
        /// Rolling-resistance coefficient μr (dimensionless).
        mu_r: f64,
    },
}

impl RollingResistance {
    /// The coefficient μr, 0 when off.
    pub fn mu_r(&self) -> f64 {
        match *self {
            RollingResistance::Off => 0.0,
            RollingResistance::ConstantTorque { mu_r }
            | RollingResistance::ElasticPlastic { mu_r } => mu_r,
        }
    }
}

/// Everything a contact needs besides the discs' own stiffness, mass and radius.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactParams {
    /// Normal law between discs. Default: `modified_continuous`.
    pub law: ContactLaw,
    /// kn_tension / kn (modified law). Default 0.2, the seed's calibration value.
    pub tension_ratio: f64,
    /// ks / kn. Default 0.25 (the seed's preliminary 450/1800; the calibration runs do not say).
    pub tangential_ratio: f64,
    /// ζ in c = 2·ζ·sqrt(m_eff·k). Default 1, the seed's c = 2·sqrt(m·k).
    pub damping_ratio: f64,
    /// Coulomb friction coefficient disc–disc. Default 0.52 (seed calibration).
    pub friction_disc: f64,
    /// Coulomb friction coefficient disc–wall (bin floor and side walls). Default 0.52.
    pub friction_wall: f64,
    /// Rolling resistance between discs. Default off.
    pub rolling: RollingResistance,
}

impl Default for ContactParams {
    fn default() -> Self {
        ContactParams {
            law: ContactLaw::ModifiedContinuous,
            tension_ratio: 0.2,
            tangential_ratio: 0.25,
            damping_ratio: 1.0,
            friction_disc: 0.52,
            friction_wall: 0.52,
            rolling: RollingResistance::Off,
        }
    }
}

impl ContactParams {
    /// Checks every field, naming the first that is out of range.
    pub fn validate(&self) -> Result<(), DemError> {
        non_negative("contact.tension_ratio", self.tension_ratio)?;
        positive("contact.tangential_ratio", self.tangential_ratio)?;
        non_negative("contact.damping_ratio", self.damping_ratio)?;
        if self.damping_ratio >= 10.0 {
            return Err(DemError::param("contact.damping_ratio", "must be below 10"));
        }
        non_negative("contact.friction_disc", self.friction_disc)?;
        non_negative("contact.friction_wall", self.friction_wall)?;
        non_negative("contact.rolling.mu_r", self.rolling.mu_r())?;
        Ok(())
    }
}
