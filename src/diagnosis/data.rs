//! The measured data set (schema `lugdem.measured/1`): soil-bin operating points, what was measured at
//! each, with uncertainties, and the baseline model to be judged.
//!
//! ```json
//! {
//!   "schema": "lugdem.measured/1",
//!   "description": "soil bin, sandy loam, 4 pulls",
//!   "baseline": {"preset": "quick-standard", "soil": {"contact": {"law": "conventional"}}},
//!   "uncertainty": {"slip": 0.02, "sinkage_m": 0.0005, "force_n": 0.3, "rut_m": 0.001,
//!                   "includes_bed_scatter": false},
//!   "split": {"rule": "pull_extremes"},
//!   "points": [
//!     {"id": "p1", "lug": "type-1", "vertical_load_n": 40, "pull_n": 4,
//!      "slip": {"value": 0.05, "sigma": 0.02},
//!      "sinkage_m": {"value": 0.004},
//!      "lug_forces": [{"angle_deg": 10, "horizontal_n": 1.2, "vertical_n": 3.4}],
//!      "rut_profile": [{"x_m": 0.25, "depth_m": 0.003}]}
//!   ]
//! }
//! ```
//!
//! * A point's conditions are the baseline spec with `conditions` (any spec overrides, e.g.
//!   `{"preset": "quick-linear"}` or `{"wheel": {"rim_radius_m": 0.3}}`) merged on top, then its
//!   `lug` (a built-in name or a polygon; default the baseline's), `vertical_load_n` and `pull_n`.
//! * Any observable may be missing; a point needs at least one.
//! * `repeats` (default 1): how many tests, each on a freshly prepared bed, the values average.
//! * `sigma` defaults to the data set's `uncertainty`, whose defaults are
//!   [`Uncertainty::default`]: slip 0.02, sinkage 0.5 mm, lug force 0.3 N, rut depth 1 mm.
//! * `includes_bed_scatter`: whether the stated uncertainties already include the test-to-test
//!   scatter of the soil bed. When false (the default, an instrument's uncertainty only), the
//!   simulation's own seed-to-seed scatter stands in for it (see [`super::gap`]).
//! * Lug force angles are from bottom dead centre, entry side positive, as in `lugdem run`.
//! * The rut profile gives, at positions x along the bin, the depth of the surface below its level
//!   before the pass (m).
//!
//! Bounds (each refused naming its path, e.g. `points[3].slip.value`): every number finite; a
//! point's `vertical_load_n` > 0 and `pull_n` ≥ 0; slip in [−1, 1] (1 − v/(ω·R): beyond, the
//! wheel would have travelled backwards or at more than twice its rim speed; slightly negative
//! values are a measurement at low pull); sinkage in [0, R] and a rut depth within ±R, R the
//! point's rim radius (an axle below the surface is no sinkage); rut positions inside the bin;
//! lug force components within 10 times the point's vertical load; uncertainties > 0 and at most
//! the observable's own scale (slip 1, lengths R, forces 10 times the load); ids non-empty, at
//! most [`MAX_ID_CHARS`] characters, without control characters, unique; at most [`MAX_POINTS`]
//! points and [`MAX_SAMPLES`] force or rut samples per point. The `split` object is checked key
//! by key for its rule (serde does not refuse unknown keys inside an internally tagged enum).

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::scenarios::point_scenario;
use super::DiagnosisError;

/// The schema tag of a measured data set.
pub const MEASURED_SCHEMA: &str = "lugdem.measured/1";

/// Most operating points in one data set.
pub const MAX_POINTS: usize = 200;
/// Most lug-force samples, and most rut samples, of one point.
pub const MAX_SAMPLES: usize = 1000;
/// Longest point id (characters).
pub const MAX_ID_CHARS: usize = 64;
/// A lug force component may be at most this many times the point's vertical load.
pub const MAX_FORCE_OVER_LOAD: f64 = 10.0;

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
    /// Lug force components (N). Default 0.3.
    pub force_n: f64,
    /// Rut depth (m). Default 0.001.
    pub rut_m: f64,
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
            includes_bed_scatter: false,
        }
    }
}

/// Which points are withheld from the fits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default, utoipa::ToSchema)]
#[serde(tag = "rule", rename_all = "snake_case", deny_unknown_fields)]
pub enum Split {
    /// The points at the lowest and at the highest pull (of all points) are withheld: the fit must
    /// extrapolate. Needs at least three distinct pulls.
    #[default]
    PullExtremes,
    /// The points of these ids are withheld.
    Explicit {
        /// Ids of the withheld points.
        withheld: Vec<String>,
    },
    /// Every point of this lug section (its name) is withheld.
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
    /// Lug section: a built-in name or {"name", "vertices_m"}; default the baseline's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Object)]
    pub lug: Option<Value>,
    /// Net vertical load (N).
    pub vertical_load_n: f64,
    /// Horizontal pull (N).
    pub pull_n: f64,
    /// Tests, each on a freshly prepared bed, averaged in the measured values. Default 1.
    #[serde(default = "one")]
    pub repeats: u32,
    /// Further spec overrides for this test (e.g. another soil preset).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Object)]
    pub conditions: Option<Value>,
    /// Measured slip.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slip: Option<Measured>,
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
        self.slip.is_some() as usize
            + self.sinkage_m.is_some() as usize
            + 2 * self.lug_forces.as_ref().map_or(0, Vec::len)
            + self.rut_profile.as_ref().map_or(0, Vec::len)
    }
}

fn one() -> u32 {
    1
}

fn invalid(field: impl Into<String>, message: impl Into<String>) -> DiagnosisError {
    DiagnosisError::Data {
        field: field.into(),
        message: message.into(),
    }
}

fn check_sigma(field: String, sigma: Option<f64>, scale: f64) -> Result<(), DiagnosisError> {
    match sigma {
        Some(s) if !(s.is_finite() && s > 0.0 && s <= scale) => Err(invalid(
            field,
            format!(
                "an uncertainty must be a finite number > 0 and at most {scale} (the \
                 observable's own scale), got {s}"
            ),
        )),
        _ => Ok(()),
    }
}

fn check_finite(field: String, v: f64) -> Result<(), DiagnosisError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(invalid(field, format!("must be a finite number, got {v}")))
    }
}

fn check_within(field: String, v: f64, lo: f64, hi: f64, why: &str) -> Result<(), DiagnosisError> {
    check_finite(field.clone(), v)?;
    if (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(invalid(
            field,
            format!("must be between {lo} and {hi} ({why}), got {v}"),
        ))
    }
}

/// Refuses an id that is empty, longer than [`MAX_ID_CHARS`] or holds a control character.
fn check_id(field: String, id: &str) -> Result<(), DiagnosisError> {
    if id.trim().is_empty() {
        return Err(invalid(
            field,
            "must not be empty (leave `id` out for p1, p2, …)",
        ));
    }
    let n = id.chars().count();
    if n > MAX_ID_CHARS {
        return Err(invalid(
            field,
            format!("at most {MAX_ID_CHARS} characters, got {n}"),
        ));
    }
    if id.chars().any(char::is_control) {
        return Err(invalid(
            field,
            "must be printable: no control characters (newlines, tabs, …)",
        ));
    }
    Ok(())
}

/// Refuses a key of the `split` object that its rule does not have (serde ignores
/// `deny_unknown_fields` inside an internally tagged enum).
fn check_split_keys(split: &Value) -> Result<(), DiagnosisError> {
    let Value::Object(o) = split else {
        return Ok(());
    };
    let allowed: &[&str] = match o.get("rule").and_then(Value::as_str) {
        Some("pull_extremes") => &["rule"],
        Some("explicit") => &["rule", "withheld"],
        Some("lug") => &["rule", "lug"],
        // a missing or unknown rule is serde's to refuse, with the rules it knows
        _ => return Ok(()),
    };
    match o.keys().find(|k| !allowed.contains(&k.as_str())) {
        Some(k) => Err(invalid(
            format!("split.{k}"),
            format!(
                "unknown key for rule `{}`; its keys are: {}",
                o["rule"].as_str().unwrap_or_default(),
                allowed.join(", ")
            ),
        )),
        None => Ok(()),
    }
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
        // an id given empty is refused, not replaced by the default
        if let Some(Value::Array(points)) = value.get("points") {
            for (i, p) in points.iter().enumerate() {
                if let Some(Value::String(id)) = p.get("id") {
                    check_id(format!("points[{i}].id"), id)?;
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

    /// Checks schema, ranges, uncertainties and the split, naming the first bad field.
    pub fn validate(&self) -> Result<(), DiagnosisError> {
        if self.schema != MEASURED_SCHEMA {
            return Err(invalid(
                "schema",
                format!("must be \"{MEASURED_SCHEMA}\", got \"{}\"", self.schema),
            ));
        }
        if !self.baseline.is_object() {
            return Err(invalid(
                "baseline",
                "must be a spec object, e.g. {\"preset\": \"quick-standard\"}",
            ));
        }
        let u = &self.uncertainty;
        for (name, v, scale) in [
            ("slip", u.slip, 1.0),
            ("sinkage_m", u.sinkage_m, 1.0),
            ("force_n", u.force_n, 1e4),
            ("rut_m", u.rut_m, 1.0),
        ] {
            check_sigma(format!("uncertainty.{name}"), Some(v), scale)?;
        }
        if self.points.is_empty() {
            return Err(invalid("points", "give at least one operating point"));
        }
        if self.points.len() > MAX_POINTS {
            return Err(invalid(
                "points",
                format!("at most {MAX_POINTS} operating points"),
            ));
        }
        let mut ids = std::collections::HashSet::new();
        for (i, p) in self.points.iter().enumerate() {
            let at = |f: &str| format!("points[{i}].{f}");
            check_id(at("id"), &p.id)?;
            if !ids.insert(p.id.as_str()) {
                return Err(invalid(at("id"), format!("the id `{}` is repeated", p.id)));
            }
            check_finite(at("vertical_load_n"), p.vertical_load_n)?;
            if p.vertical_load_n <= 0.0 {
                return Err(invalid(
                    at("vertical_load_n"),
                    format!("must be > 0 N, got {}", p.vertical_load_n),
                ));
            }
            check_finite(at("pull_n"), p.pull_n)?;
            if p.pull_n < 0.0 {
                return Err(invalid(
                    at("pull_n"),
                    format!("must be ≥ 0 N (a pull resists travel), got {}", p.pull_n),
                ));
            }
            if !(1..=100).contains(&p.repeats) {
                return Err(invalid(at("repeats"), "must be between 1 and 100"));
            }
            if p.observation_count() == 0 {
                return Err(invalid(
                    format!("points[{i}]"),
                    "measures nothing: give slip, sinkage_m, lug_forces or rut_profile",
                ));
            }
            if let Some(c) = &p.conditions {
                if !c.is_object() {
                    return Err(invalid(at("conditions"), "must be an object of overrides"));
                }
            }
            for (name, n) in [
                ("lug_forces", p.lug_forces.as_ref().map_or(0, Vec::len)),
                ("rut_profile", p.rut_profile.as_ref().map_or(0, Vec::len)),
            ] {
                if n > MAX_SAMPLES {
                    return Err(invalid(
                        at(name),
                        format!("at most {MAX_SAMPLES} samples, got {n}"),
                    ));
                }
            }
            // the point's wheel and bin set the scales of its sinkage, rut and forces
            let sc = point_scenario(
                &self.baseline,
                p.lug.as_ref(),
                p.vertical_load_n,
                p.pull_n,
                p.conditions.as_ref(),
                &format!("points[{i}]"),
            )?;
            let (rim, width) = (sc.wheel.rim_radius_m, sc.soil.width_m);
            let force = MAX_FORCE_OVER_LOAD * p.vertical_load_n;
            if let Some(m) = p.slip {
                check_within(
                    at("slip.value"),
                    m.value,
                    -1.0,
                    1.0,
                    "slip 1 − v/(ω·R) of a wheel travelling forwards at most twice its rim speed",
                )?;
                check_sigma(at("slip.sigma"), m.sigma, 1.0)?;
            }
            if let Some(m) = p.sinkage_m {
                check_within(
                    at("sinkage_m.value"),
                    m.value,
                    0.0,
                    rim,
                    "at most the rim radius of the point's wheel",
                )?;
                check_sigma(at("sinkage_m.sigma"), m.sigma, rim)?;
            }
            for (j, f) in p.lug_forces.iter().flatten().enumerate() {
                let at = |g: &str| format!("points[{i}].lug_forces[{j}].{g}");
                check_finite(at("angle_deg"), f.angle_deg)?;
                if f.angle_deg.abs() > 90.0 {
                    return Err(invalid(at("angle_deg"), "must be within ±90°"));
                }
                let why = "a lug's reaction within 10 times the point's vertical load";
                check_within(at("horizontal_n"), f.horizontal_n, -force, force, why)?;
                check_within(at("vertical_n"), f.vertical_n, -force, force, why)?;
                check_sigma(at("sigma_n"), f.sigma_n, force)?;
            }
            for (j, r) in p.rut_profile.iter().flatten().enumerate() {
                let at = |g: &str| format!("points[{i}].rut_profile[{j}].{g}");
                check_within(at("x_m"), r.x_m, 0.0, width, "inside the point's bin")?;
                check_within(
                    at("depth_m"),
                    r.depth_m,
                    -rim,
                    rim,
                    "within the rim radius of the point's wheel",
                )?;
                check_sigma(at("sigma_m"), r.sigma_m, rim)?;
            }
        }
        if let Split::Explicit { withheld } = &self.split {
            if withheld.len() > MAX_POINTS {
                return Err(invalid(
                    "split.withheld",
                    format!("at most {MAX_POINTS} ids"),
                ));
            }
        }
        let withheld = self.withheld()?;
        if withheld.iter().all(|w| *w) {
            return Err(invalid("split", "withholds every point: nothing to fit on"));
        }
        if withheld.iter().all(|w| !*w) {
            return Err(invalid(
                "split",
                "withholds no point: nothing to check the fit on",
            ));
        }
        Ok(())
    }

    /// For each point, whether the split withholds it.
    pub fn withheld(&self) -> Result<Vec<bool>, DiagnosisError> {
        match &self.split {
            Split::PullExtremes => {
                let mut pulls: Vec<f64> = self.points.iter().map(|p| p.pull_n).collect();
                pulls.sort_by(f64::total_cmp);
                pulls.dedup();
                if pulls.len() < 3 {
                    return Err(invalid(
                        "split",
                        format!(
                            "rule pull_extremes needs at least 3 distinct pulls, the data has {}",
                            pulls.len()
                        ),
                    ));
                }
                let (lo, hi) = (pulls[0], pulls[pulls.len() - 1]);
                Ok(self
                    .points
                    .iter()
                    .map(|p| p.pull_n == lo || p.pull_n == hi)
                    .collect())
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
                .map(|p| lug_name(p.lug.as_ref(), &self.baseline) == *lug)
                .collect()),
        }
    }

    /// For each point, whether its pull is in the upper half of the data's pulls ("high") or not
    /// ("low"): above the median pull.
    pub fn high_pull(&self) -> Vec<bool> {
        let mut pulls: Vec<f64> = self.points.iter().map(|p| p.pull_n).collect();
        pulls.sort_by(f64::total_cmp);
        let n = pulls.len();
        let median = if n % 2 == 1 {
            pulls[n / 2]
        } else {
            0.5 * (pulls[n / 2 - 1] + pulls[n / 2])
        };
        self.points.iter().map(|p| p.pull_n > median).collect()
    }
}

/// The name of a point's lug section: its own, else the baseline's, else the default `type-1`.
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

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn data(points: Value) -> Value {
        json!({"schema": MEASURED_SCHEMA, "baseline": {"preset": "quick-standard"}, "points": points})
    }

    fn point(pull: f64) -> Value {
        json!({"vertical_load_n": 40.0, "pull_n": pull, "slip": {"value": 0.1}})
    }

    #[test]
    fn pull_extremes_withholds_the_lowest_and_highest_pull() {
        let d = MeasuredData::from_value(data(json!([
            point(8.0),
            point(4.0),
            point(12.0),
            point(16.0)
        ])))
        .unwrap();
        assert_eq!(d.withheld().unwrap(), vec![false, true, false, true]);
        assert_eq!(d.high_pull(), vec![false, false, true, true]);
        assert_eq!(d.points[2].id, "p3");
    }

    #[test]
    fn unknown_keys_and_bad_values_are_refused_by_path() {
        let mut v = data(json!([point(4.0), point(8.0), point(12.0)]));
        v["points"][1]["slip"]["sigmaa"] = json!(0.1);
        let e = MeasuredData::from_value(v).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("points[1].slip.sigmaa"), "{e}");

        let mut v = data(json!([point(4.0), point(8.0), point(12.0)]));
        v["points"][2]["slip"]["sigma"] = json!(-1.0);
        let e = MeasuredData::from_value(v).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("points[2].slip.sigma"), "{e}");

        let v = data(json!([point(4.0), point(8.0)]));
        let e = MeasuredData::from_value(v).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("split"), "{e}");

        let mut v = data(json!([point(4.0), point(8.0), point(12.0)]));
        v["points"][0] = json!({"vertical_load_n": 40.0, "pull_n": 4.0});
        let e = MeasuredData::from_value(v).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("points[0]"), "{e}");
    }

    #[test]
    fn explicit_and_lug_splits() {
        let mut v = data(json!([point(4.0), point(8.0), point(12.0)]));
        v["split"] = json!({"rule": "explicit", "withheld": ["p2"]});
        let d = MeasuredData::from_value(v.clone()).unwrap();
        assert_eq!(d.withheld().unwrap(), vec![false, true, false]);
        v["split"] = json!({"rule": "explicit", "withheld": ["p9"]});
        let e = MeasuredData::from_value(v.clone()).unwrap_err();
        assert_eq!(e.field().as_deref(), Some("split.withheld[0]"));
        v["points"][0]["lug"] = json!("type-3");
        v["split"] = json!({"rule": "lug", "lug": "type-3"});
        let d = MeasuredData::from_value(v).unwrap();
        assert_eq!(d.withheld().unwrap(), vec![true, false, false]);
    }

    #[test]
    fn an_unknown_key_inside_split_is_refused_by_its_path() {
        let base = || data(json!([point(4.0), point(8.0), point(12.0)]));
        for (split, path) in [
            (
                json!({"rule": "pull_extremes", "withheld": ["p1"]}),
                "split.withheld",
            ),
            (
                json!({"rule": "explicit", "withheld": ["p2"], "bogus": 1}),
                "split.bogus",
            ),
            (
                json!({"rule": "lug", "lug": "type-1", "withheld": ["p2"]}),
                "split.withheld",
            ),
        ] {
            let mut v = base();
            v["split"] = split.clone();
            let e = MeasuredData::from_value(v).unwrap_err();
            assert_eq!(e.field().as_deref(), Some(path), "{split}: {e}");
            assert!(e.to_string().contains("its keys are"), "{e}");
        }
        let mut v = base();
        v["split"] = json!({"rule": "explicit", "withheld": ["p2"]});
        MeasuredData::from_value(v).unwrap();
    }

    /// Each row: a change to a valid data set and the path its refusal names.
    #[test]
    fn each_implausible_measurement_is_refused_by_its_path() {
        let long_id = "x".repeat(5000);
        let rows: Vec<(&str, Value, &str)> = vec![
            ("/points/1/slip/value", json!(1e308), "points[1].slip.value"),
            ("/points/1/slip/value", json!(-1.5), "points[1].slip.value"),
            ("/points/1/slip/sigma", json!(1e308), "points[1].slip.sigma"),
            (
                "/points/0/sinkage_m",
                json!({"value": -1.0}),
                "points[0].sinkage_m.value",
            ),
            // the quick presets' rim is 0.21 m
            (
                "/points/0/sinkage_m",
                json!({"value": 0.5}),
                "points[0].sinkage_m.value",
            ),
            ("/points/0/id", json!(""), "points[0].id"),
            ("/points/0/id", json!(long_id), "points[0].id"),
            ("/points/0/id", json!("p\u{0007}1"), "points[0].id"),
            (
                "/points/2/vertical_load_n",
                json!(0.0),
                "points[2].vertical_load_n",
            ),
            ("/points/2/pull_n", json!(-1.0), "points[2].pull_n"),
            (
                "/points/0/lug_forces",
                json!([{"angle_deg": 0, "horizontal_n": 1e6, "vertical_n": 1}]),
                "points[0].lug_forces[0].horizontal_n",
            ),
            (
                "/points/0/lug_forces",
                Value::Array(vec![
                    json!({"angle_deg": 0, "horizontal_n": 1, "vertical_n": 1});
                    1001
                ]),
                "points[0].lug_forces",
            ),
            (
                "/points/0/rut_profile",
                json!([{"x_m": 5.0, "depth_m": 0.001}]),
                "points[0].rut_profile[0].x_m",
            ),
            (
                "/points/0/rut_profile",
                json!([{"x_m": 0.3, "depth_m": 0.4}]),
                "points[0].rut_profile[0].depth_m",
            ),
            ("/uncertainty", json!({"slip": 2.0}), "uncertainty.slip"),
        ];
        for (pointer, value, path) in rows {
            let mut v = data(json!([point(4.0), point(8.0), point(12.0)]));
            let (parent, key) = pointer.rsplit_once('/').unwrap();
            v.pointer_mut(parent).unwrap()[key] = value;
            let e = MeasuredData::from_value(v).unwrap_err();
            assert_eq!(e.field().as_deref(), Some(path), "{pointer}: {e}");
        }
        // a measured slip a little below zero, at low pull, is a measurement
        let mut v = data(json!([point(4.0), point(8.0), point(12.0)]));
        v["points"][0]["slip"]["value"] = json!(-0.01);
        MeasuredData::from_value(v).unwrap();
    }
}
