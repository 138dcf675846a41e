//! Typed errors of the DEM core. Each names what was wrong, and where (a parameter, a disc, a time),
//! so the CLI and the API can turn it into a message without guessing.

use thiserror::Error;

/// Everything that can go wrong while building or stepping a DEM world.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum DemError {
    /// A parameter is outside its meaningful range.
    #[error("invalid parameter `{field}`: {reason}")]
    InvalidParameter {
        /// Dotted path of the parameter, e.g. `contact.damping_ratio`.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The time step exceeds the stability bound (see [`crate::World::critical_time_step_s`]).
    #[error(
        "`{field}` = {dt_s:e} s is above the largest stable time step {allowed_s:e} s: 0.2 of the \
         critical step 2·sqrt(m/k) = {critical_s:e} s, and at most 0.1/ζ of it with the largest \
         damping ratio in force ζ = {zeta} (explicit viscous damping of a disc with several \
         contacts turns unstable beyond); set `{field}` to at most {allowed_s:e} s, or make the \
         discs heavier, the springs softer or the damping lighter"
    )]
    TimeStepTooLarge {
        /// Dotted path of the time-step parameter (`time_step_s` in the core; a caller that reads
        /// it from elsewhere renames it with [`DemError::at_field`]).
        field: String,
        /// The requested step.
        dt_s: f64,
        /// The critical step 2·sqrt(m/k) of the stiffest, lightest disc.
        critical_s: f64,
        /// The largest damping ratio ζ in force (disc–disc, disc–wall, boundary).
        zeta: f64,
        /// critical · min(0.2, 0.1/ζ).
        allowed_s: f64,
    },
    /// A disc's state became non-finite: the integration blew up.
    #[error(
        "simulation blew up at t = {time_s:.6} s (step {step}): disc {id} has a non-finite {what}"
    )]
    NonFinite {
        /// The disc's stable id.
        id: u32,
        /// Simulated time.
        time_s: f64,
        /// Step number.
        step: u64,
        /// Which quantity (position, velocity, spin).
        what: &'static str,
    },
    /// A disc left the bin: the integration blew up or a wall was missed.
    #[error(
        "simulation blew up at t = {time_s:.6} s (step {step}): disc {id} left the bin at \
         ({x_m:.4}, {y_m:.4}) m"
    )]
    LeftBin {
        /// The disc's stable id.
        id: u32,
        /// Simulated time.
        time_s: f64,
        /// Step number.
        step: u64,
        /// Where it was.
        x_m: f64,
        /// Where it was.
        y_m: f64,
    },
    /// A saved bed could not be read.
    #[error("cannot read saved bed: {0}")]
    BadSnapshot(String),
}

impl DemError {
    /// The dotted path of the parameter at fault, if the error is about one.
    pub fn field(&self) -> Option<&str> {
        match self {
            DemError::InvalidParameter { field, .. } | DemError::TimeStepTooLarge { field, .. } => {
                Some(field)
            }
            _ => None,
        }
    }

    /// The same error with its parameter named `field` (e.g. `run.time_step_s` for the core's
    /// `time_step_s`), so that a refusal names the key the user wrote.
    pub fn at_field(self, field: impl Into<String>) -> Self {
        match self {
            DemError::InvalidParameter { reason, .. } => DemError::InvalidParameter {
                field: field.into(),
                reason,
            },
            DemError::TimeStepTooLarge {
                dt_s,
                critical_s,
                zeta,
                allowed_s,
                ..
            } => DemError::TimeStepTooLarge {
                field: field.into(),
                dt_s,
                critical_s,
                zeta,
                allowed_s,
            },
            other => other,
        }
    }

    /// Shorthand for [`DemError::InvalidParameter`].
    pub fn param(field: impl Into<String>, reason: impl Into<String>) -> Self {
        DemError::InvalidParameter {
            field: field.into(),
            reason: reason.into(),
        }
    }
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(field: &str, value: f64) -> Result<(), DemError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(DemError::param(
            field,
            format!("must be a finite number > 0, got {value}"),
        ))
    }
}

/// Checks that `value` is finite and ≥ 0.
pub(crate) fn non_negative(field: &str, value: f64) -> Result<(), DemError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(DemError::param(
            field,
            format!("must be a finite number ≥ 0, got {value}"),
        ))
    }
}
