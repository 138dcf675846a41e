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
//! * bond (any law): a pull-off force F_b = `bond_pa` · t · (r_i + r_j)/2 while two discs overlap,
//!   t the slice's thickness, so that f_n = (the law's force) − F_b. Unlike the tension spring's
//!   pull kt·(R − d_min), which grows with how hard the contact was pressed, the bond's strength
//!   is the same at every stress: a bed bonded so has one Mohr–Coulomb c at every depth. Its
//!   potential ½·kn·δ² − F_b·δ is continuous at first touch; parting takes the pull F_b. Default
//!   0 (no bond, the seed's laws as they were);
//! * viscous damping, normal and tangential: c = 2·ζ·sqrt(m_eff·k), m_eff = m_i·m_j/(m_i + m_j)
//!   (m_i against a wall), k the spring constant acting at that moment, ζ = `damping_ratio` between
//!   discs and ζ_wall = `damping_ratio_wall` (default: `damping_ratio`) against the bin's walls.
//!   A linear contact without tension then rebounds with e = exp(−π·ζ/sqrt(1 − ζ²)) (ζ < 1), so
//!   the floor's restitution can be calibrated apart from the grains'. The wheel's ζ is set on the
//!   wheel (`wheel.damping_ratio`, default the soil's `damping_ratio`).
//!
//! The stable time step depends on the largest ζ in force (see [`crate::world`]).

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
/// One of the effects that the baseline DEM leaves out; off by default. The equations are in
/// [`crate::contact::rolling_resistance`]. Unknown keys inside a variant are refused, so that a
/// misspelt `kr_nm_rad` is not silently ignored.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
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
    /// −kr·(ωi − ωj)·dt with kr = 2.25·kn·μr²·r_eff² (or `kr_nm_rad` when given), capped at
    /// μr·r_eff·|Fn|.
    ElasticPlastic {
        /// Rolling-resistance coefficient μr (dimensionless).
        mu_r: f64,
        /// Rolling stiffness kr (N·m/rad) of every contact, replacing 2.25·kn·μr²·r_eff²: the
        /// spring sets how far a contact turns elastically (M_max/kr) before it rolls plastically.
        /// Default: the formula.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        kr_nm_rad: Option<f64>,
    },
    /// Elastic–plastic spring–sliding model EPSD2 (LIGGGHTS `rolling_friction epsd2`): kr = kt·r_eff²
    /// with kt the tangential stiffness, M accumulates −kr·(ωi − ωj)·dt, capped at μr·r_eff·|Fn|,
    /// no rolling dashpot.
    Epsd2 {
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
            | RollingResistance::ElasticPlastic { mu_r, .. }
            | RollingResistance::Epsd2 { mu_r } => mu_r,
        }
    }

    /// The variant's JSON name, for the dotted paths of refusals.
    pub fn name(&self) -> &'static str {
        match self {
            RollingResistance::Off => "off",
            RollingResistance::ConstantTorque { .. } => "constant_torque",
            RollingResistance::ElasticPlastic { .. } => "elastic_plastic",
            RollingResistance::Epsd2 { .. } => "epsd2",
        }
    }

    /// Checks μr and the stiffness override, naming the field under `contact.rolling`.
    pub fn validate(&self) -> Result<(), DemError> {
        let at = |f: &str| format!("contact.rolling.{}.{f}", self.name());
        if !matches!(self, RollingResistance::Off) {
            non_negative(&at("mu_r"), self.mu_r())?;
        }
        if let RollingResistance::ElasticPlastic {
            kr_nm_rad: Some(kr),
            ..
        } = *self
        {
            positive(&at("kr_nm_rad"), kr)?;
        }
        Ok(())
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
    /// ζ in c = 2·ζ·sqrt(m_eff·k), disc–disc (and disc–wall unless `damping_ratio_wall` is
    /// given). Default 1, the seed's c = 2·sqrt(m·k).
    pub damping_ratio: f64,
    /// ζ of disc–wall contacts (bin floor and side walls), so that the rebound from the floor can
    /// differ from that between grains. Default: `damping_ratio`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_ratio_wall: Option<f64>,
    /// Coulomb friction coefficient disc–disc. Default 0.52 (seed calibration).
    pub friction_disc: f64,
    /// Coulomb friction coefficient disc–wall (bin floor and side walls). Default 0.52.
    pub friction_wall: f64,
    /// Rolling resistance between discs. Default off.
    pub rolling: RollingResistance,
    /// Bond stress σ_b (Pa): the pull-off force σ_b·t·(r_i + r_j)/2 of two overlapping discs (module
    /// docs). Default 0; left out of the JSON then, so a spec without it keeps its digest.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub bond_pa: f64,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

impl Default for ContactParams {
    fn default() -> Self {
        ContactParams {
            law: ContactLaw::ModifiedContinuous,
            tension_ratio: 0.2,
            tangential_ratio: 0.25,
            damping_ratio: 1.0,
            damping_ratio_wall: None,
            friction_disc: 0.52,
            friction_wall: 0.52,
            rolling: RollingResistance::Off,
            bond_pa: 0.0,
        }
    }
}

impl ContactParams {
    /// Checks every field, naming the first that is out of range.
    pub fn validate(&self) -> Result<(), DemError> {
        non_negative("contact.tension_ratio", self.tension_ratio)?;
        positive("contact.tangential_ratio", self.tangential_ratio)?;
        damping_ratio("contact.damping_ratio", self.damping_ratio)?;
        if let Some(z) = self.damping_ratio_wall {
            damping_ratio("contact.damping_ratio_wall", z)?;
        }
        non_negative("contact.friction_disc", self.friction_disc)?;
        non_negative("contact.friction_wall", self.friction_wall)?;
        non_negative("contact.bond_pa", self.bond_pa)?;
        self.rolling.validate()
    }

    /// ζ of disc–wall contacts: `damping_ratio_wall`, or `damping_ratio` when not given.
    pub fn wall_damping_ratio(&self) -> f64 {
        self.damping_ratio_wall.unwrap_or(self.damping_ratio)
    }

    /// The largest ζ of the soil's contacts (disc–disc, disc–wall), which bounds the time step.
    pub fn max_damping_ratio(&self) -> f64 {
        self.damping_ratio.max(self.wall_damping_ratio())
    }
}

/// Checks a damping ratio: finite, 0 ≤ ζ < 10 (beyond, the stable step shrinks as 0.1/ζ of the
/// critical one for no physical gain: the contact is overdamped long before).
pub fn damping_ratio(field: &str, zeta: f64) -> Result<(), DemError> {
    non_negative(field, zeta)?;
    if zeta >= 10.0 {
        return Err(DemError::param(
            field,
            format!("must be below 10 (0 ≤ ζ < 10), got {zeta}"),
        ));
    }
    Ok(())
}
