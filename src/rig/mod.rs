//! Real rigs as 2D slices: a testbed's description (its wheel, grousers, load, slips or pulls,
//! rim speed, soil and bin) becomes slice scenarios of the wheel pass, with the scaling of its
//! forces stated ([`slice`]), its discs, bin and run sized from the wheel ([`sizing`]), and what
//! a slice cannot represent refused by the rig's field ([`scenario`]); then the rig's measured
//! points predicted with intervals over beds ([`predict`]) and the calibration's parameter
//! intervals ([`propagate`]), the two-step protocol of a lab
//! (calibrate on the smooth wheel, predict the lugged one, [`two_step`]) and its report
//! ([`report`]).
//!
//! A rig is one more form of a run spec: `{"rig": {…}}` reads as the slice scenario of the rig's
//! first point ([`scenario_layer`]), so the diagnosis, the comparison and the service take a rig
//! wherever they take a baseline spec. It sits beside the wheel layer (it builds its scenarios and
//! reads the soil spec of [`crate::soiltest::soil`]) and below the diagnosis.

pub mod data;
pub mod error;
pub mod predict;
pub mod propagate;
pub mod report;
pub mod scenario;
pub mod sizing;
pub mod slice;
pub mod spec;
pub mod two_step;

pub use error::RigError;
pub use scenario::{RigPoint, RigSlice, WheelKind};
pub use spec::Rig;

use serde_json::Value;

/// The scenario spec of a rig document's first point (the lugged wheel's if it has grousers), as
/// a JSON layer for the spec reader ([`crate::wheel::spec`]): `{"rig": R}` reads as this, with the
/// spec's other keys merged over it.
pub fn scenario_layer(rig: &Value) -> Result<Value, RigError> {
    let rig = Rig::from_value(rig.clone())?;
    let slice = RigSlice::new(&rig)?;
    Ok(serde_json::to_value(slice.first().spec()).expect("a scenario serialises"))
}
