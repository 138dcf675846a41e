//! The measured data set (schema `lugdem.measured/1`): soil-bin operating points, what was measured at
//! each, with uncertainties, and the baseline model to be judged.
//!
//! ```json
//! {
//!   "schema": "lugdem.measured/1",
//!   "description": "soil bin, sandy loam, 4 pulls and a smooth/lugged slip pair",
//!   "baseline": {"preset": "quick-standard", "soil": {"contact": {"law": "conventional"}}},
//!   "uncertainty": {"slip": 0.02, "sinkage_m": 0.0005, "force_n": 0.3, "rut_m": 0.001,
//!                   "torque_nm": 0.1, "includes_bed_scatter": false},
//!   "split": {"rule": "pull_extremes"},
//!   "points": [
//!     {"id": "p1", "lug": "type-1", "vertical_load_n": 40, "pull_n": 4,
//!      "slip": {"value": 0.05, "sigma": 0.02},
//!      "sinkage_m": {"value": 0.004},
//!      "lug_forces": [{"angle_deg": 10, "horizontal_n": 1.2, "vertical_n": 3.4}],
//!      "rut_profile": [{"x_m": 0.25, "depth_m": 0.003}]},
//!     {"id": "s1", "mode": "slip", "slip": 0.3, "vertical_load_n": 22.7, "lug": "type-1",
//!      "drawbar_pull_n": {"value": 4.1, "sigma": 0.3}, "torque_nm": {"value": 1.9},
//!      "sinkage_m": {"value": 0.012}},
//!     {"id": "s1-smooth", "mode": "slip", "slip": 0.3, "vertical_load_n": 22.7, "lug": "none",
//!      "drawbar_pull_n": {"value": 0.8}, "sinkage_m": {"value": 0.015}}
//!   ]
//! }
//! ```
//!
//! * **Two kinds of test.** A point's `mode` is how the rig drives the wheel:
//!   - `pull` (the default, and every point of a file without modes): a horizontal pull `pull_n`
//!     (N) resists travel and the slip is free, so `slip` is an observable `{value, sigma}`;
//!     `drawbar_pull_n` is refused (the drawbar pull is the input `pull_n`);
//!   - `slip` (a slip-controlled testbed: the carriage speed sets the slip, the sinkage is free):
//!     `slip` is the prescribed input, a number in [[`MIN_PRESCRIBED_SLIP`],
//!     [`MAX_PRESCRIBED_SLIP`]]; the drawbar pull is measured as `drawbar_pull_n` `{value, sigma}`;
//!     `pull_n` is refused (the pull is the result).
//!
//!   `torque_nm` (the drive torque, N·m) may be measured in either mode. The bounds of the
//!   prescribed slip: 0 is rolling at the rim speed; at 0.95 the carriage travels at 5% of the rim
//!   speed, and beyond that a pass covers too little of the bin for a steady window (the wheel pass
//!   takes [0, 1)).
//! * A point's conditions are the baseline spec with `conditions` (any spec overrides, e.g.
//!   `{"preset": "quick-linear"}` or `{"wheel": {"rim_radius_m": 0.3}}`) merged on top, then its
//!   `lug` (a built-in name, a polygon, or `"none"` for a smooth wheel; default the baseline's),
//!   `vertical_load_n` and the control: `pull_n`, or `wheel.mode = "slip"` with `wheel.slip`
//!   ([`super::scenarios`]). A wheel without lugs is `"lug": "none"` or `wheel.lug_count: 0`
//!   (through `conditions` or the baseline); both are named `none` in reports and in a `lug` split,
//!   so a smooth/lugged pair can be split by lug.
//! * Any observable may be missing; a point needs at least one.
//! * `repeats` (default 1): how many tests, each on a freshly prepared bed, the values average.
//! * `sigma` defaults to the data set's `uncertainty`, whose defaults are
//!   [`Uncertainty::default`]: slip 0.02, sinkage 0.5 mm, force 0.3 N (lug forces and the drawbar
//!   pull), torque 0.1 N·m, rut depth 1 mm.
//! * `includes_bed_scatter`: whether the stated uncertainties already include the test-to-test
//!   scatter of the soil bed. When false (the default, an instrument's uncertainty only), the
//!   simulation's own seed-to-seed scatter stands in for it (see [`super::gap`]).
//! * Lug force angles are from bottom dead centre, entry side positive, as in `lugdem run`.
//! * The rut profile gives, at positions x along the bin, the depth of the surface below its level
//!   before the pass (m).
//! * The default split, `pull_extremes`, withholds the extremes of each mode's control: the
//!   pull-mode points at the lowest and the highest pull, and the slip-mode points at the lowest and
//!   the highest prescribed slip; each mode present needs at least three distinct values. The
//!   breakdown's range ([`super::gap::Range`]) is by the same control: above the median of the
//!   points of the same mode is `high` (pull) or `high_slip` (slip), else `low` or `low_slip`.
//!
//! Bounds (each refused naming its path, e.g. `points[3].slip.value`; [`check`]): every number
//! finite; a point's `vertical_load_n` > 0 and `pull_n` ≥ 0; a measured slip in [−1, 1]
//! (1 − v/(ω·R): beyond, the wheel would have travelled backwards or at more than twice its rim
//! speed; slightly negative values are a measurement at low pull); sinkage in [0, R] and a rut
//! depth within ±R, R the point's rim radius (an axle below the surface is no sinkage); rut
//! positions inside the bin; lug force components and the drawbar pull within 10 times the point's
//! vertical load; the torque within 10 times the load times the wheel's diameter 2R;
//! uncertainties above 0 and at most the observable's own scale (slip 1, lengths R, forces 10 times the load, torque
//! that times 2R); ids non-empty, at most [`MAX_ID_CHARS`] characters, without control characters,
//! unique; at most [`MAX_POINTS`] points and [`MAX_SAMPLES`] force or rut samples per point. The
//! `split` object is checked key by key for its rule (serde does not refuse unknown keys inside an
//! internally tagged enum), and `slip` by its type (a number or `{value, sigma}`) before serde reads
//! it, so that an unknown key inside it is named by its path.

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::gap::Range;
use super::scenarios::{point_scenario, Control};
use super::DiagnosisError;
use crate::wheel::spec::Scenario;

pub mod check;
#[cfg(test)]
mod tests;

use check::{check_id, check_slip_values, check_split_keys, invalid};

/// The schema tag of a measured data set.
pub const MEASURED_SCHEMA: &str = "lugdem.measured/1";

/// Most operating points in one data set.
pub const MAX_POINTS: usize = 200;
/// Most lug-force samples, and most rut samples, of one point.
pub const MAX_SAMPLES: usize = 1000;
/// Longest point id (characters).
pub const MAX_ID_CHARS: usize = 64;
/// A lug force component (or the drawbar pull) may be at most this many times the point's
/// vertical load.
pub const MAX_FORCE_OVER_LOAD: f64 = 10.0;
/// Least prescribed slip of a slip-mode point: rolling at the rim speed.
pub const MIN_PRESCRIBED_SLIP: f64 = 0.0;
/// Largest prescribed slip of a slip-mode point: the carriage at 5% of the rim speed.
pub const MAX_PRESCRIBED_SLIP: f64 = 0.95;
/// The lug name of a wheel without lugs.
pub const NO_LUG: &str = "none";

/// A measured data set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct MeasuredData {
    /// Must be `lugdem.measured/1`.
    pub schema: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// The model to judge: a spec as `lugdem run` reads it (a preset with overrides).
    #[schema(value_type = Object)]
    pub baseline: Value,
    /// Default uncertainties.
    #[serde(default)]
    pub uncertainty: Uncertainty,
    /// Which points the fits never see.
    #[serde(default)]
    pub split: Split,
    /// The operating points.
    pub points: Vec<OperatingPoint>,
}

/// Default uncertainties (one standard deviation) where a value gives none.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Uncertainty {
    /// Slip (dimensionless). Default 0.02.
    pub slip: f64,
    /// Sinkage (m). Default 0.0005.
    pub sinkage_m: f64,
    /// Forces (N): lug force components and the drawbar pull. Default 0.3.
    pub force_n: f64,
    /// Rut depth (m). Default 0.001.
    pub rut_m: f64,
    /// Drive torque (N·m). Default 0.1.
    pub torque_nm: f64,
    /// Whether these include the soil bed's test-to-test scatter. Default false.
    pub includes_bed_scatter: bool,
}

impl Default for Uncertainty {
    fn default() -> Self {
        Uncertainty {
            slip: 0.02,
            sinkage_m: 0.0005,
            force_n: 0.3,
            rut_m: 0.001,
            torque_nm: 0.1,
            includes_bed_scatter: false,
        }
    }
}

/// Which points are withheld from the fits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default, utoipa::ToSchema)]
#[serde(tag = "rule", rename_all = "snake_case", deny_unknown_fields)]
pub enum Split {
    /// The extremes of each mode's control are withheld: the pull-mode points at the lowest and
    /// the highest pull, the slip-mode points at the lowest and the highest prescribed slip. The
    /// fit must extrapolate. Needs at least three distinct values in each mode present.
    #[default]
    PullExtremes,
    /// The points of these ids are withheld.
    Explicit {
        /// Ids of the withheld points.
        withheld: Vec<String>,
    },
    /// Every point of this lug section (its name; `none` for a wheel without lugs) is withheld.
    Lug {
        /// The withheld section's name.
        lug: String,
    },
}

/// A value with its uncertainty.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Measured {
    /// The value.
    pub value: f64,
    /// One standard deviation; default the data set's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma: Option<f64>,
}

/// How the rig drives the wheel in a test.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    PartialOrd,
    Ord,
    Hash,
    Default,
    Serialize,
    Deserialize,
    utoipa::ToSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum PointMode {
    /// A prescribed pull resists travel; the slip is measured.
    #[default]
    Pull,
    /// A prescribed slip (the carriage speed); the drawbar pull is measured.
    Slip,
}

impl PointMode {
    /// Name in reports.
    pub fn name(self) -> &'static str {
        match self {
            PointMode::Pull => "pull",
            PointMode::Slip => "slip",
        }
    }

    fn is_pull(&self) -> bool {
        *self == PointMode::Pull
    }
}

/// A point's `slip`: the measured slip of a pull-mode test, or the prescribed slip of a slip-mode
/// one. (Read through [`check::check_slip_values`] first, so that a malformed value is named by
/// its path: serde reads an untagged enum with its own deserializer.)
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(untagged)]
pub enum SlipValue {
    /// Slip mode: the prescribed slip, a number.
    Prescribed(f64),
    /// Pull mode: the measured slip with its uncertainty.
    Measured(Measured),
}

/// The reaction on a lug at one angle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ForceSample {
    /// Angle from bottom dead centre (°), entry side positive.
    pub angle_deg: f64,
    /// Horizontal reaction (N), forward positive.
    pub horizontal_n: f64,
    /// Vertical reaction (N), up positive.
    pub vertical_n: f64,
    /// One standard deviation of each component (N); default the data set's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma_n: Option<f64>,
}

/// The rut's depth at one place.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct RutSample {
    /// Position along the bin (m).
    pub x_m: f64,
    /// Depth of the surface below its level before the pass (m).
    pub depth_m: f64,
    /// One standard deviation (m); default the data set's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma_m: Option<f64>,
}

/// One soil-bin test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct OperatingPoint {
    /// Name for reports; default `p1`, `p2`, … by position.
    #[serde(default)]
    pub id: String,
    /// `pull` (default: the pull is prescribed, the slip measured) or `slip` (the slip is
    /// prescribed, the drawbar pull measured).
    #[serde(default, skip_serializing_if = "PointMode::is_pull")]
    pub mode: PointMode,
    /// Lug section: a built-in name, {"name", "vertices_m"}, or `"none"` (a wheel without lugs);
    /// default the baseline's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Object)]
    pub lug: Option<Value>,
    /// Net vertical load (N).
    pub vertical_load_n: f64,
    /// Horizontal pull (N): the input of a pull-mode test; refused in slip mode.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pull_n: Option<f64>,
    /// Tests, each on a freshly prepared bed, averaged in the measured values. Default 1.
    #[serde(default = "one")]
    pub repeats: u32,
    /// Further spec overrides for this test (e.g. another soil preset).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Object)]
    pub conditions: Option<Value>,
    /// Pull mode: the measured slip {value, sigma}. Slip mode: the prescribed slip, a number in
    /// [0, 0.95].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slip: Option<SlipValue>,
    /// Measured drawbar pull (N), slip mode only (in pull mode it is the input `pull_n`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drawbar_pull_n: Option<Measured>,
    /// Measured drive torque (N·m), either mode.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_nm: Option<Measured>,
    /// Measured sinkage (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sinkage_m: Option<Measured>,
    /// Measured lug force distribution.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lug_forces: Option<Vec<ForceSample>>,
    /// Measured rut profile.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rut_profile: Option<Vec<RutSample>>,
}

impl OperatingPoint {
    /// How many measured numbers the point has.
    pub fn observation_count(&self) -> usize {
        self.measured_slip().is_some() as usize
            + self.drawbar_pull_n.is_some() as usize
            + self.torque_nm.is_some() as usize
            + self.sinkage_m.is_some() as usize
            + 2 * self.lug_forces.as_ref().map_or(0, Vec::len)
            + self.rut_profile.as_ref().map_or(0, Vec::len)
    }

    /// The measured slip (pull mode), if any.
    pub fn measured_slip(&self) -> Option<Measured> {
        match self.slip {
            Some(SlipValue::Measured(m)) => Some(m),
            _ => None,
        }
    }

    /// The measured slip, to change in place (pull mode), if any.
    pub fn measured_slip_mut(&mut self) -> Option<&mut Measured> {
        match &mut self.slip {
            Some(SlipValue::Measured(m)) => Some(m),
            _ => None,
        }
    }

    /// The prescribed slip (slip mode), if given.
    pub fn prescribed_slip(&self) -> Option<f64> {
        match self.slip {
            Some(SlipValue::Prescribed(s)) => Some(s),
            _ => None,
        }
    }

    /// What the rig prescribes: the pull (pull mode) or the slip (slip mode). A missing input
    /// reads as 0 here; [`MeasuredData::validate`] refuses it.
    pub fn control(&self) -> Control {
        match self.mode {
            PointMode::Pull => Control::Pull(self.pull_n.unwrap_or(0.0)),
            PointMode::Slip => Control::Slip(self.prescribed_slip().unwrap_or(0.0)),
        }
    }

    /// The value of the control input, pull (N) or slip, whichever the mode prescribes.
    pub fn control_value(&self) -> f64 {
        match self.control() {
            Control::Pull(p) => p,
            Control::Slip(s) => s,
        }
    }

    /// The test's scenario over `baseline`; `field` names the point in errors (`points[3]`).
    pub fn scenario(&self, baseline: &Value, field: &str) -> Result<Scenario, DiagnosisError> {
        point_scenario(
            baseline,
            self.lug.as_ref(),
            self.vertical_load_n,
            self.control(),
            self.conditions.as_ref(),
            field,
        )
    }

    /// The name of the point's lug section; `none` for a wheel without lugs ([`point_lug_name`]).
    pub fn lug_name(&self, baseline: &Value) -> String {
        point_lug_name(self.lug.as_ref(), self.conditions.as_ref(), baseline)
    }
}

fn one() -> u32 {
    1
}

impl MeasuredData {
    /// Reads a data set from JSON, refusing unknown keys by their dotted path.
    pub fn parse(json: &str) -> Result<MeasuredData, DiagnosisError> {
        let value: Value =
            serde_json::from_str(json).map_err(|e| invalid("", format!("not JSON: {e}")))?;
        Self::from_value(value)
    }

    /// As [`MeasuredData::parse`], from a JSON value; fills in default ids and checks every value.
    pub fn from_value(value: Value) -> Result<MeasuredData, DiagnosisError> {
        if let Some(split) = value.get("split") {
            check_split_keys(split)?;
        }
        if let Some(Value::Array(points)) = value.get("points") {
            for (i, p) in points.iter().enumerate() {
                // an id given empty is refused, not replaced by the default
                if let Some(Value::String(id)) = p.get("id") {
                    check_id(format!("points[{i}].id"), id)?;
                }
                if let Some(slip) = p.get("slip") {
                    check_slip_values(&format!("points[{i}].slip"), slip)?;
                }
            }
        }
        let mut data: MeasuredData =
            crate::strict_json::from_value(value).map_err(|e| invalid(e.path(), e.message()))?;
        for (i, p) in data.points.iter_mut().enumerate() {
            if p.id.is_empty() {
                p.id = format!("p{}", i + 1);
            }
        }
        data.validate()?;
        Ok(data)
    }

    /// For each point, whether the split withholds it.
    pub fn withheld(&self) -> Result<Vec<bool>, DiagnosisError> {
        match &self.split {
            Split::PullExtremes => {
                let mut out = vec![false; self.points.len()];
                for mode in [PointMode::Pull, PointMode::Slip] {
                    let of_mode: Vec<usize> = (0..self.points.len())
                        .filter(|&i| self.points[i].mode == mode)
                        .collect();
                    if of_mode.is_empty() {
                        continue;
                    }
                    let mut values: Vec<f64> = of_mode
                        .iter()
                        .map(|&i| self.points[i].control_value())
                        .collect();
                    values.sort_by(f64::total_cmp);
                    values.dedup();
                    if values.len() < 3 {
                        let what = match mode {
                            PointMode::Pull => "pulls among the pull-mode points",
                            PointMode::Slip => "prescribed slips among the slip-mode points",
                        };
                        return Err(invalid(
                            "split",
                            format!(
                                "rule pull_extremes needs at least 3 distinct {what}, the data \
                                 has {}",
                                values.len()
                            ),
                        ));
                    }
                    let (lo, hi) = (values[0], values[values.len() - 1]);
                    for i in of_mode {
                        let v = self.points[i].control_value();
                        out[i] = v == lo || v == hi;
                    }
                }
                Ok(out)
            }
            Split::Explicit { withheld } => {
                for (k, id) in withheld.iter().enumerate() {
                    if !self.points.iter().any(|p| &p.id == id) {
                        return Err(invalid(
                            format!("split.withheld[{k}]"),
                            format!("no point has the id `{id}`"),
                        ));
                    }
                }
                Ok(self
                    .points
                    .iter()
                    .map(|p| withheld.contains(&p.id))
                    .collect())
            }
            Split::Lug { lug } => Ok(self
                .points
                .iter()
                .map(|p| p.lug_name(&self.baseline) == *lug)
                .collect()),
        }
    }

    /// For each point, its operating range: whether its control (pull, or prescribed slip) is
    /// above the median of the controls of the points of its mode.
    pub fn ranges(&self) -> Vec<Range> {
        let median = |mode: PointMode| {
            let mut v: Vec<f64> = self
                .points
                .iter()
                .filter(|p| p.mode == mode)
                .map(OperatingPoint::control_value)
                .collect();
            v.sort_by(f64::total_cmp);
            let n = v.len();
            match n {
                0 => f64::NAN,
                _ if n % 2 == 1 => v[n / 2],
                _ => 0.5 * (v[n / 2 - 1] + v[n / 2]),
            }
        };
        let (pull_median, slip_median) = (median(PointMode::Pull), median(PointMode::Slip));
        self.points
            .iter()
            .map(|p| {
                let v = p.control_value();
                match p.mode {
                    PointMode::Pull if v > pull_median => Range::High,
                    PointMode::Pull => Range::Low,
                    PointMode::Slip if v > slip_median => Range::HighSlip,
                    PointMode::Slip => Range::LowSlip,
                }
            })
            .collect()
    }
}

/// The name of a point's lug section: `none` for a wheel without lugs (`"lug": "none"`, or
/// `wheel.lug_count: 0` in the point's conditions or, failing those, the baseline), else its own
/// section's name, else the baseline's, else the default `type-1`.
pub fn point_lug_name(lug: Option<&Value>, conditions: Option<&Value>, baseline: &Value) -> String {
    let lug_count = |v: Option<&Value>| {
        v.and_then(|v| v.get("wheel"))
            .and_then(|w| w.get("lug_count"))
            .and_then(Value::as_u64)
    };
    let smooth = lug.and_then(Value::as_str) == Some(NO_LUG)
        || lug_count(conditions).or_else(|| lug_count(Some(baseline))) == Some(0);
    if smooth {
        return NO_LUG.into();
    }
    lug_name(lug, baseline)
}

/// The name of a lug section: its own, else the baseline's, else the default `type-1`.
pub fn lug_name(lug: Option<&Value>, baseline: &Value) -> String {
    let name_of = |v: &Value| match v {
        Value::String(s) => Some(s.clone()),
        Value::Object(o) => o.get("name").and_then(Value::as_str).map(str::to_string),
        _ => None,
    };
    lug.and_then(name_of)
        .or_else(|| baseline.get("lug").and_then(name_of))
        .unwrap_or_else(|| "type-1".into())
}
