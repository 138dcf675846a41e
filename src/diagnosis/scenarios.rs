//! The scenario of one operating point: the baseline spec with the point's conditions on top.

use serde_json::Value;

use crate::wheel::spec::{self, Scenario};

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

/// The full scenario of a test: `baseline` (a spec), then `conditions`, then the lug, the load and
/// the pull. `field` names the point in errors (e.g. `points[3]`).
pub fn point_scenario(
    baseline: &Value,
    lug: Option<&Value>,
    vertical_load_n: f64,
    pull_n: f64,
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
    if let Some(l) = lug {
        obj.insert("lug".into(), l.clone());
    }
    let wheel = obj
        .entry("wheel")
        .or_insert_with(|| Value::Object(Default::default()));
    if let Value::Object(w) = wheel {
        w.insert("vertical_load_n".into(), vertical_load_n.into());
        w.insert("pull_n".into(), pull_n.into());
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
            12.0,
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
            12.0,
            Some(&json!({"wheel": {"frction": 1}})),
            "points[2]",
        )
        .unwrap_err();
        assert_eq!(e.field().as_deref(), Some("points[2]: wheel.frction"));
    }
}
