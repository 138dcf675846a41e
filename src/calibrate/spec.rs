//! A calibration spec: the lab sheet's targets, the starting soil, the free parameters with
//! their bounds, the virtual tests' settings and the budget of tests, each with a documented
//! default and refused by its dotted path when out of bounds.
//!
//! ```json
//! {"soil": "quick-standard",
//!  "targets": {"critical_phi_deg": {"value": 30, "pm": 2},
//!              "bulk_density_kg_m3": {"interval": [1300, 1600]}},
//!  "free": {"friction_disc": {"max": 1.0}, "rolling_resistance": {}, "disc_density": {}},
//!  "tests": {"shear": {"discs": 400, "confining_pa": [5000, 10000, 20000]}},
//!  "budget": {"tests": 20}}
//! ```
//!
//! * `soil`: a preset name or a soil spec as [`crate::soiltest::soil`] reads it;
//! * `targets`: [`super::targets`];
//! * `free`: parameter → `{"min", "max"}` (either or both left out: the defaults of
//!   [`super::params`]), or a list of names; left out, every parameter a target depends on
//!   (φ and the angle of repose: friction and rolling resistance; c: the adhesion ratio; Bekker
//!   k: kn; bulk density: disc density);
//! * `tests`: the soil-test settings (`shear`, `bevameter`, `repose`, `density`, as
//!   [`crate::soiltest::spec`] has them), run one bed per virtual test;
//! * `budget`: `tests` (default 20; 4 to 200, confirmations included), `initial` (default
//!   2·d + 2 for d surrogate parameters, at least 3), `confirm` (default 3) — or just the number
//!   of tests;
//! * `density_beds`: beds of the density series that solves the disc density (default 3; 2 to 8);
//! * `first_seed`: seed of the first test's bed (default 1; test k on `first_seed` + k).

use serde_json::{json, Map, Value};

use crate::soiltest::{Soil, SoilTestSpec, SpecError};

use super::fit::Budget;
use super::params::{Free, Parameter};
use super::targets::{self, Figure, Target};

/// A checked calibration spec.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationSpec {
    /// The soil the calibration starts from (free parameters are overwritten).
    pub soil: Soil,
    /// Every target.
    pub targets: Vec<Target>,
    /// The free parameters of the surrogate (every free one but disc density).
    pub free: Vec<Free>,
    /// Disc density's bounds, when it is free (solved from the bulk density).
    pub disc_density: Option<Free>,
    /// The tests' settings, on the start soil, one bed.
    pub tests: SoilTestSpec,
    /// The budget of the surrogate's tests.
    pub budget: Budget,
    /// Beds of the density series.
    pub density_beds: usize,
}

impl CalibrationSpec {
    /// Reads and checks a spec from JSON text.
    pub fn parse(json: &str) -> Result<CalibrationSpec, SpecError> {
        let value: Value =
            serde_json::from_str(json).map_err(|e| SpecError::new("", format!("not JSON: {e}")))?;
        CalibrationSpec::from_value(value)
    }

    /// Reads and checks a spec from a JSON value.
    pub fn from_value(value: Value) -> Result<CalibrationSpec, SpecError> {
        let Value::Object(mut fields) = value else {
            return Err(SpecError::new("", "the spec must be a JSON object"));
        };
        const KEYS: [&str; 7] = [
            "soil",
            "targets",
            "free",
            "tests",
            "budget",
            "density_beds",
            "first_seed",
        ];
        if let Some(k) = fields.keys().find(|k| !KEYS.contains(&k.as_str())) {
            return Err(SpecError::new(
                k.as_str(),
                format!("unknown field; a calibration spec has {}", KEYS.join(", ")),
            ));
        }
        let soil_value = fields
            .remove("soil")
            .ok_or_else(|| SpecError::new("soil", "missing: a preset name or disc parameters"))?;
        let soil = Soil::from_value(soil_value)?;
        let targets = targets::read(
            fields
                .get("targets")
                .ok_or_else(|| SpecError::new("targets", "missing: the lab sheet's figures"))?,
        )?;
        let first_seed = match fields.get("first_seed") {
            None => 1,
            Some(v) => v
                .as_u64()
                .ok_or_else(|| SpecError::new("first_seed", "must be a whole number ≥ 0"))?,
        };
        let tests = tests_spec(&soil, fields.remove("tests"), first_seed)?;
        let all_free = free(&soil, &targets, fields.get("free"))?;
        let disc_density = all_free
            .iter()
            .find(|f| f.parameter == Parameter::DiscDensity)
            .copied();
        let free: Vec<Free> = all_free
            .into_iter()
            .filter(|f| f.parameter != Parameter::DiscDensity)
            .collect();
        let surrogate_targets = targets
            .iter()
            .filter(|t| t.figure != Figure::BulkDensityKgM3)
            .count();
        if surrogate_targets > 0 && free.is_empty() {
            return Err(SpecError::new(
                "free",
                "the targets other than bulk density need at least one of friction_disc, \
                 rolling_resistance, adhesion_ratio, kn free",
            ));
        }
        if surrogate_targets == 0 && !free.is_empty() {
            return Err(SpecError::new(
                format!("free.{}", free[0].parameter.key()),
                "no target but the bulk density, which only the disc density moves: name a \
                 target this parameter is to reach, or leave it fixed",
            ));
        }
        if disc_density.is_some() && !targets.iter().any(|t| t.figure == Figure::BulkDensityKgM3) {
            return Err(SpecError::new(
                "free.disc_density",
                "the disc density is solved from a bulk density target, and there is none",
            ));
        }
        let budget = budget(fields.get("budget"), free.len(), first_seed)?;
        let density_beds = match fields.get("density_beds") {
            None => 3,
            Some(v) => v
                .as_u64()
                .filter(|n| (2..=8).contains(n))
                .ok_or_else(|| SpecError::new("density_beds", "must be 2 to 8"))?
                as usize,
        };
        Ok(CalibrationSpec {
            soil,
            targets,
            free,
            disc_density,
            tests,
            budget,
            density_beds,
        })
    }

    /// The targets of the surrogate (every one but the bulk density), in order.
    pub fn surrogate_targets(&self) -> Vec<Target> {
        self.targets
            .iter()
            .filter(|t| t.figure != Figure::BulkDensityKgM3)
            .copied()
            .collect()
    }

    /// The bulk density target, if any.
    pub fn bulk_density(&self) -> Option<Target> {
        self.targets
            .iter()
            .find(|t| t.figure == Figure::BulkDensityKgM3)
            .copied()
    }
}

/// The soil-test spec of `tests` on the start soil, one bed.
fn tests_spec(
    soil: &Soil,
    tests: Option<Value>,
    first_seed: u64,
) -> Result<SoilTestSpec, SpecError> {
    let mut t = match tests {
        None => Map::new(),
        Some(Value::Object(m)) => m,
        Some(_) => {
            return Err(SpecError::new(
                "tests",
                "must be an object of test settings (shear, bevameter, repose, density)",
            ))
        }
    };
    for k in ["beds", "first_seed", "soil"] {
        if t.contains_key(k) {
            return Err(SpecError::new(
                format!("tests.{k}"),
                "set by the calibration: one bed per virtual test, seeds from `first_seed`, the \
                 soil from `soil`",
            ));
        }
    }
    t.insert(
        "soil".into(),
        serde_json::to_value(soil).expect("a soil serialises"),
    );
    t.insert("beds".into(), json!(1));
    t.insert("first_seed".into(), json!(first_seed));
    SoilTestSpec::from_value(Value::Object(t)).map_err(|e| {
        if e.path.starts_with("soil") {
            e
        } else {
            SpecError::new(format!("tests.{}", e.path), e.message)
        }
    })
}

/// The free parameters: as given, or those the targets depend on.
fn free(soil: &Soil, targets: &[Target], given: Option<&Value>) -> Result<Vec<Free>, SpecError> {
    let entries: Vec<(String, Value)> = match given {
        None => Parameter::ALL
            .into_iter()
            .filter(|p| p.freed_by_default() && targets.iter().any(|t| p.raises(t.figure)))
            .filter(|p| p.inert_in(soil).is_none())
            .map(|p| (p.key().to_string(), json!({})))
            .collect(),
        Some(Value::Array(names)) => names
            .iter()
            .map(|n| (n.as_str().unwrap_or_default().to_string(), json!({})))
            .collect(),
        Some(Value::Object(m)) => m.iter().map(|(k, v)| (k.clone(), v.clone())).collect(),
        Some(_) => {
            return Err(SpecError::new(
                "free",
                "must be an object of parameters with bounds, or a list of parameter names",
            ))
        }
    };
    let mut out: Vec<Free> = Vec::new();
    for (key, bounds) in entries {
        let path = format!("free.{key}");
        let parameter = Parameter::ALL
            .into_iter()
            .find(|p| p.key() == key)
            .ok_or_else(|| {
                SpecError::new(
                    &path,
                    format!(
                        "unknown parameter; the parameters are: {}",
                        Parameter::ALL.map(Parameter::key).join(", ")
                    ),
                )
            })?;
        if let Some(why) = parameter.inert_in(soil) {
            return Err(SpecError::new(&path, why));
        }
        let Value::Object(b) = bounds else {
            return Err(SpecError::new(&path, "must be {\"min\": …, \"max\": …}"));
        };
        if let Some(k) = b.keys().find(|k| !["min", "max"].contains(&k.as_str())) {
            return Err(SpecError::new(
                format!("{path}.{k}"),
                "unknown field; give min, max",
            ));
        }
        let [dmin, dmax] = parameter.default_bounds(soil);
        let read = |k: &str, d: f64| match b.get(k) {
            None => Ok(d),
            Some(v) => v
                .as_f64()
                .ok_or_else(|| SpecError::new(format!("{path}.{k}"), "must be a number")),
        };
        let (min, max) = (read("min", dmin)?, read("max", dmax)?);
        let [lo, hi] = parameter.limits();
        for (k, v) in [("min", min), ("max", max)] {
            if !(v.is_finite() && v >= lo && v <= hi) {
                return Err(SpecError::new(
                    format!("{path}.{k}"),
                    format!("must be in [{lo}, {hi}], got {v}"),
                ));
            }
        }
        if min >= max {
            return Err(SpecError::new(
                format!("{path}.max"),
                format!("must be above min ({min}), got {max}"),
            ));
        }
        if out.iter().any(|f| f.parameter == parameter) {
            return Err(SpecError::new(&path, "named twice"));
        }
        out.push(Free {
            parameter,
            min,
            max,
        });
    }
    out.sort_by_key(|f| Parameter::ALL.iter().position(|p| *p == f.parameter));
    Ok(out)
}

fn budget(given: Option<&Value>, d: usize, first_seed: u64) -> Result<Budget, SpecError> {
    let (tests, initial, confirm) = match given {
        None => (None, None, None),
        Some(Value::Number(n)) => (n.as_u64(), None, None),
        Some(Value::Object(m)) => {
            if let Some(k) = m
                .keys()
                .find(|k| !["tests", "initial", "confirm"].contains(&k.as_str()))
            {
                return Err(SpecError::new(
                    format!("budget.{k}"),
                    "unknown field; give tests, initial, confirm",
                ));
            }
            let n = |k: &str| -> Result<Option<u64>, SpecError> {
                m.get(k)
                    .map(|v| {
                        v.as_u64().ok_or_else(|| {
                            SpecError::new(format!("budget.{k}"), "must be a whole number")
                        })
                    })
                    .transpose()
            };
            (n("tests")?, n("initial")?, n("confirm")?)
        }
        Some(_) => {
            return Err(SpecError::new(
                "budget",
                "must be a number of tests or {\"tests\", \"initial\", \"confirm\"}",
            ))
        }
    };
    let tests = tests.unwrap_or(20) as usize;
    if !(4..=200).contains(&tests) {
        return Err(SpecError::new(
            "budget.tests",
            format!("must be 4 to 200, got {tests}"),
        ));
    }
    let confirm = confirm.unwrap_or(3.min(tests as u64 / 4)) as usize;
    let initial = initial
        .map(|v| v as usize)
        .unwrap_or((2 * d + 2).max(3).min(tests.saturating_sub(confirm + 1)));
    if initial < 3 {
        return Err(SpecError::new(
            "budget.initial",
            format!("a surrogate needs 3 or more starting tests, got {initial}"),
        ));
    }
    if confirm > 16 {
        return Err(SpecError::new("budget.confirm", "must be at most 16"));
    }
    if initial + confirm >= tests {
        return Err(SpecError::new(
            "budget.tests",
            format!(
                "{tests} tests leave none for the sequential design after {initial} to start and \
                 {confirm} to confirm"
            ),
        ));
    }
    Ok(Budget {
        tests,
        initial,
        confirm,
        first_seed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn refused(v: Value) -> String {
        CalibrationSpec::from_value(v).unwrap_err().path
    }

    #[test]
    fn left_out_the_free_parameters_are_those_the_targets_depend_on_with_default_bounds() {
        let s = CalibrationSpec::from_value(json!({"soil": "quick-standard",
            "targets": {"critical_phi_deg": {"value": 25, "pm": 2},
                        "bulk_density_kg_m3": {"interval": [1300, 1600]}}}))
        .unwrap();
        let keys: Vec<_> = s.free.iter().map(|f| f.parameter).collect();
        assert_eq!(
            keys,
            [Parameter::FrictionDisc, Parameter::RollingResistance]
        );
        assert_eq!(s.disc_density.unwrap().min, 500.0);
        assert_eq!(
            (s.budget.tests, s.budget.initial, s.budget.confirm),
            (20, 6, 3)
        );
        assert_eq!(s.tests.beds, 1);
    }

    #[test]
    fn a_bad_calibration_spec_is_refused_by_its_path() {
        let phi = json!({"critical_phi_deg": {"value": 25, "pm": 2}});
        assert_eq!(refused(json!({"soil": "quick-standard"})), "targets");
        assert_eq!(
            refused(json!({"soil": "quick-standard", "targets": phi, "free": {"mu": {}}})),
            "free.mu"
        );
        assert_eq!(
            refused(json!({"soil": "quick-standard", "targets": phi,
                "free": {"friction_disc": {"min": 0.8, "max": 0.2}}})),
            "free.friction_disc.max"
        );
        assert_eq!(
            refused(json!({"soil": "quick-standard", "targets": phi,
                "free": ["friction_disc", "disc_density"]})),
            "free.disc_density"
        );
        assert_eq!(
            refused(json!({"soil": "quick-standard", "targets": phi, "budget": 3})),
            "budget.tests"
        );
        assert_eq!(
            refused(json!({"soil": "quick-standard", "targets": phi,
                "tests": {"shear": {"discs": 10}}})),
            "tests.shear.discs"
        );
        assert_eq!(
            refused(json!({"soil": "quick-standard", "targets": phi, "tests": {"beds": 3}})),
            "tests.beds"
        );
        assert_eq!(
            refused(
                json!({"soil": {"radii_m": [0.002], "density_kg_m3": 2650, "kn_n_m": 1e5,
                                    "contact": {"law": "conventional"}},
                "targets": {"cohesion_pa": {"value": 100, "pm": 50}},
                "free": ["adhesion_ratio"]})
            ),
            "free.adhesion_ratio"
        );
    }
}
