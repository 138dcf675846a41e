//! The checks of a measured data set ([`MeasuredData::validate`]), each refusal naming its dotted
//! path; the bounds are listed in the [parent module](super)'s docs.

use serde_json::Value;

use super::super::DiagnosisError;
use super::{
    Measured, MeasuredData, OperatingPoint, PointMode, SlipValue, Split, MAX_FORCE_OVER_LOAD,
    MAX_ID_CHARS, MAX_POINTS, MAX_PRESCRIBED_SLIP, MAX_SAMPLES, MEASURED_SCHEMA,
    MIN_PRESCRIBED_SLIP,
};

pub(super) fn invalid(field: impl Into<String>, message: impl Into<String>) -> DiagnosisError {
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

/// A measured value `{value, sigma}` at `at` (e.g. `points[2].drawbar_pull_n`): the value within
/// ±`bound`, the uncertainty within (0, `bound`].
fn check_measured(at: &str, m: Measured, bound: f64, why: &str) -> Result<(), DiagnosisError> {
    check_within(format!("{at}.value"), m.value, -bound, bound, why)?;
    check_sigma(format!("{at}.sigma"), m.sigma, bound)
}

/// Refuses an id that is empty, longer than [`MAX_ID_CHARS`] or holds a control character.
pub(super) fn check_id(field: String, id: &str) -> Result<(), DiagnosisError> {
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

/// Reads a point's `slip` (at path `at`) as serde will, but naming what is wrong by its path: a
/// number (slip mode's prescribed slip) or a strict `{value, sigma}` (pull mode's measured slip).
/// serde reads the untagged [`SlipValue`] with its own deserializer, which would say only that
/// the value matches no variant, and would read an array by position.
pub(super) fn check_slip_values(at: &str, slip: &Value) -> Result<(), DiagnosisError> {
    match slip {
        Value::Number(_) => Ok(()),
        Value::Object(_) => crate::strict_json::from_value::<Measured>(slip.clone())
            .map(|_| ())
            .map_err(|e| match e.field() {
                Some(f) => invalid(format!("{at}.{f}"), e.message()),
                None => invalid(at, e.message()),
            }),
        other => Err(invalid(
            at,
            format!(
                "must be a number (slip mode: the prescribed slip) or {{\"value\", \"sigma\"}} \
                 (pull mode: the measured slip), not {}",
                crate::strict_json::kind(other)
            ),
        )),
    }
}

/// Refuses a key of the `split` object that its rule does not have (serde ignores
/// `deny_unknown_fields` inside an internally tagged enum).
pub(super) fn check_split_keys(split: &Value) -> Result<(), DiagnosisError> {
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

/// The control inputs of point `i`: in pull mode a pull ≥ 0 and no drawbar pull or prescribed
/// slip; in slip mode a prescribed slip in [0, 0.95] and no pull.
fn check_control(i: usize, p: &OperatingPoint) -> Result<(), DiagnosisError> {
    let at = |f: &str| format!("points[{i}].{f}");
    match p.mode {
        PointMode::Pull => {
            let Some(pull) = p.pull_n else {
                return Err(invalid(
                    at("pull_n"),
                    "a pull-mode point needs its pull (N); for a slip-controlled test give \
                     \"mode\": \"slip\" with the prescribed \"slip\"",
                ));
            };
            check_finite(at("pull_n"), pull)?;
            if pull < 0.0 {
                return Err(invalid(
                    at("pull_n"),
                    format!("must be ≥ 0 N (a pull resists travel), got {pull}"),
                ));
            }
            if p.drawbar_pull_n.is_some() {
                return Err(invalid(
                    at("drawbar_pull_n"),
                    "in pull mode the drawbar pull is the input `pull_n`; a measured drawbar \
                     pull needs \"mode\": \"slip\"",
                ));
            }
            if let Some(SlipValue::Prescribed(_)) = p.slip {
                return Err(invalid(
                    at("slip"),
                    "in pull mode the slip is measured: give {\"value\", \"sigma\"}; a \
                     prescribed slip needs \"mode\": \"slip\"",
                ));
            }
        }
        PointMode::Slip => {
            if p.pull_n.is_some() {
                return Err(invalid(
                    at("pull_n"),
                    "in slip mode the pull is the result, not an input: give the measured \
                     drawbar pull as `drawbar_pull_n` {\"value\", \"sigma\"}",
                ));
            }
            let s = match p.slip {
                Some(SlipValue::Prescribed(s)) => s,
                Some(SlipValue::Measured(_)) => {
                    return Err(invalid(
                        at("slip"),
                        "in slip mode the slip is the prescribed input, a number, not a \
                         measurement {\"value\", \"sigma\"}",
                    ))
                }
                None => {
                    return Err(invalid(
                        at("slip"),
                        "a slip-mode point needs its prescribed slip, a number in [0, 0.95]",
                    ))
                }
            };
            check_within(
                at("slip"),
                s,
                MIN_PRESCRIBED_SLIP,
                MAX_PRESCRIBED_SLIP,
                "a prescribed slip: 0 rolls at the rim speed, 0.95 drives the carriage at 5% of \
                 it",
            )?;
        }
    }
    Ok(())
}

impl MeasuredData {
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
            ("torque_nm", u.torque_nm, 1e4),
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
            check_control(i, p)?;
            if !(1..=100).contains(&p.repeats) {
                return Err(invalid(at("repeats"), "must be between 1 and 100"));
            }
            if p.observation_count() == 0 {
                return Err(invalid(
                    format!("points[{i}]"),
                    match p.mode {
                        PointMode::Pull => {
                            "measures nothing: give slip, torque_nm, sinkage_m, lug_forces or \
                             rut_profile"
                        }
                        PointMode::Slip => {
                            "measures nothing: give drawbar_pull_n, torque_nm, sinkage_m, \
                             lug_forces or rut_profile"
                        }
                    },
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
            check_measurements(i, p, &self.baseline)?;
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
}

/// The measured values of point `i`, each against the scales of the point's wheel and bin.
fn check_measurements(
    i: usize,
    p: &OperatingPoint,
    baseline: &Value,
) -> Result<(), DiagnosisError> {
    let at = |f: &str| format!("points[{i}].{f}");
    let sc = p.scenario(baseline, &format!("points[{i}]"))?;
    let (rim, width) = (sc.wheel.rim_radius_m, sc.soil.width_m);
    let force = MAX_FORCE_OVER_LOAD * p.vertical_load_n;
    if let Some(m) = p.measured_slip() {
        check_within(
            at("slip.value"),
            m.value,
            -1.0,
            1.0,
            "slip 1 − v/(ω·R) of a wheel travelling forwards at most twice its rim speed",
        )?;
        check_sigma(at("slip.sigma"), m.sigma, 1.0)?;
    }
    if let Some(m) = p.drawbar_pull_n {
        check_measured(
            &at("drawbar_pull_n"),
            m,
            force,
            "a drawbar pull within 10 times the point's vertical load",
        )?;
    }
    if let Some(m) = p.torque_nm {
        check_measured(
            &at("torque_nm"),
            m,
            force * 2.0 * rim,
            "a torque within 10 times the point's vertical load times the wheel's diameter",
        )?;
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
    Ok(())
}
