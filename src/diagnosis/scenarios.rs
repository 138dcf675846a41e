//! The scenario of one operating point: the baseline spec with the point's conditions on top, then
//! the lug, the load and the control.
//!
//! * A pull-mode point ([`Control::Pull`]) sets `wheel.mode = "pull"` and `wheel.pull_n`, and drops
//!   any `wheel.slip` of the baseline or conditions (the wheel pass refuses a spec with both).
//! * A slip-mode point ([`Control::Slip`]) sets `wheel.mode = "slip"` and `wheel.slip`, and drops
//!   any `wheel.pull_n`: the drawbar pull is then the run's result (`pull_n` of result.json's
//!   `wheel`).
//! * `"lug": "none"` is a wheel without lugs: `wheel.lug_count = 0`, the section left as it was
//!   (a smooth wheel has none to draw).

use serde_json::Value;

use crate::wheel::spec::{self, Scenario};

use super::data::NO_LUG;
use super::DiagnosisError;

/// Merges `patch` into `base`: objects key by key, anything else replaced.
fn overlay(base: &mut Value, patch: &Value) {
    match (base, patch) {
        (Value::Object(b), Value::Object(p)) => {
            for (k, v) in p {
                match b.get_mut(k) {
                    Some(existing) => overlay(existing, v),
                    None => {
                        b.insert(k.clone(), v.clone());
                    }
                }
            }
        }
        (b, p) => *b = p.clone(),
    }
}

/// What the rig prescribes in a test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Control {
    /// The pull resisting travel (N); the slip is free.
    Pull(f64),
    /// The slip (the carriage speed); the drawbar pull is free.
    Slip(f64),
}

/// The full scenario of a test: `baseline` (a spec), then `conditions`, then the lug, the load and
/// the control. `field` names the point in errors (e.g. `points[3]`).
pub fn point_scenario(
    baseline: &Value,
    lug: Option<&Value>,
    vertical_load_n: f64,
    control: Control,
    conditions: Option<&Value>,
    field: &str,
) -> Result<Scenario, DiagnosisError> {
    let mut spec = baseline.clone();
    if let Some(c) = conditions {
        overlay(&mut spec, c);
    }
    let Value::Object(obj) = &mut spec else {
        return Err(DiagnosisError::Data {
            field: "baseline".into(),
            message: "must be a spec object".into(),
        });
    };
    let smooth = lug.and_then(Value::as_str) == Some(NO_LUG);
    if let Some(l) = lug.filter(|_| !smooth) {
        obj.insert("lug".into(), l.clone());
    }
    let wheel = obj
        .entry("wheel")
        .or_insert_with(|| Value::Object(Default::default()));
    if let Value::Object(w) = wheel {
        w.insert("vertical_load_n".into(), vertical_load_n.into());
        match control {
            Control::Pull(pull_n) => {
                w.remove("slip");
                w.insert("mode".into(), "pull".into());
                w.insert("pull_n".into(), pull_n.into());
            }
            Control::Slip(slip) => {
                w.remove("pull_n");
                w.insert("mode".into(), "slip".into());
                w.insert("slip".into(), slip.into());
            }
        }
        if smooth {
            w.insert("lug_count".into(), 0.into());
        }
    }
    spec::from_value(spec).map_err(|e| DiagnosisError::Data {
        field: match e.field() {
            Some(f) => format!("{field}: {f}"),
            None => field.into(),
        },
        message: e.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn conditions_lug_load_and_pull_override_the_baseline() {
        let base = json!({"preset": "quick-standard", "wheel": {"friction": 0.7, "pull_n": 1.0}});
        let sc = point_scenario(
            &base,
            Some(&json!("type-3")),
            30.0,
            Control::Pull(12.0),
            Some(&json!({"preset": "quick-linear", "wheel": {"mass_kg": 2.0}})),
            "points[0]",
        )
        .unwrap();
        assert_eq!(sc.preset, "quick-linear");
        assert_eq!(sc.wheel.friction, 0.7);
        assert_eq!(sc.wheel.mass_kg, 2.0);
        assert_eq!((sc.wheel.vertical_load_n, sc.wheel.pull_n), (30.0, 12.0));
        let e = point_scenario(
            &base,
            None,
            30.0,
            Control::Pull(12.0),
            Some(&json!({"wheel": {"frction": 1}})),
            "points[2]",
        )
        .unwrap_err();
        assert_eq!(e.field().as_deref(), Some("points[2]: wheel.frction"));
    }

    #[test]
    fn a_slip_point_prescribes_the_slip_and_drops_the_baselines_pull() {
        use crate::wheel::spec::Mode;
        let base = json!({"preset": "quick-standard", "wheel": {"pull_n": 1.0}});
        let sc = point_scenario(&base, None, 22.7, Control::Slip(0.3), None, "points[0]").unwrap();
        assert_eq!((sc.wheel.mode, sc.wheel.slip), (Mode::Slip, 0.3));
        assert_eq!(sc.wheel.vertical_load_n, 22.7);
        assert_eq!(sc.wheel.lug_count, 20);
        // a pull point over a slip-mode baseline is a pull-mode test
        let base = json!({"preset": "quick-standard", "wheel": {"slip": 0.5}});
        let sc = point_scenario(&base, None, 40.0, Control::Pull(8.0), None, "points[1]").unwrap();
        assert_eq!((sc.wheel.mode, sc.wheel.pull_n), (Mode::Pull, 8.0));
    }

    #[test]
    fn lug_none_is_a_wheel_without_lugs() {
        let base = json!({"preset": "quick-standard", "lug": "type-3"});
        let none = json!("none");
        let sc = point_scenario(
            &base,
            Some(&none),
            40.0,
            Control::Slip(0.2),
            None,
            "points[0]",
        )
        .unwrap();
        assert_eq!(sc.wheel.lug_count, 0);
        let sc = point_scenario(&base, None, 40.0, Control::Slip(0.2), None, "points[0]").unwrap();
        assert_eq!(sc.wheel.lug_count, 20);
    }
}
