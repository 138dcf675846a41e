//! The two-step protocol of a lab: calibrate the soil further on the smooth wheel's measured
//! points, then predict the lugged wheel with it, and report the error before and after.
//!
//! One soil parameter (a dotted path into the rig's soil spec, e.g. `contact.friction_disc` or
//! `contact.rolling.epsd2.mu_r`, or `wheel.friction`, the rim's friction on the soil) takes each of a few candidate values; the smooth wheel runs at its
//! measured slips on the same beds for every candidate (paired), and the candidate with the least
//! score
//!
//! ```text
//! S = Σ_i ((P̂_i − P_i)/P_ref)² + Σ_i ((ẑ_i − z_i)/z_ref)²
//! ```
//!
//! over the smooth wheel's points is kept (P drawbar pull, z sinkage, P_ref and z_ref their
//! largest measured magnitudes, so the two figures weigh alike). The lugged wheel is then
//! predicted on the kept soil: its error after against before is what the smooth-wheel
//! calibration is worth on a wheel it never saw.

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use super::data::MeasuredSet;
use super::error::RigError;
use super::predict::{predict, Predicted, Simulator};
use super::report::{compare, Report};
use super::scenario::{RigSlice, WheelKind};
use super::spec::{Control, Rig};

/// The fit's path of the wheel–soil friction (the rig's `wheel.friction`).
pub const WHEEL_FRICTION: &str = "wheel.friction";

/// The parameter searched and its candidate values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Search {
    /// Dotted path into the soil spec.
    pub path: String,
    /// Candidate values (1 to 12).
    pub values: Vec<f64>,
}

impl Search {
    /// Reads `path=v1,v2,…`.
    pub fn parse(text: &str) -> Result<Search, RigError> {
        let bad = |m: &str| RigError::new("fit", format!("{m}: give `path=v1,v2,…`, got `{text}`"));
        let (path, values) = text.split_once('=').ok_or_else(|| bad("no `=`"))?;
        let values: Vec<f64> = values
            .split(',')
            .map(|v| v.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| bad("a value is not a number"))?;
        if values.is_empty() || values.len() > 12 || values.iter().any(|v| !v.is_finite()) {
            return Err(bad("1 to 12 finite values"));
        }
        if path.trim().is_empty() {
            return Err(bad("no path"));
        }
        Ok(Search {
            path: path.trim().into(),
            values,
        })
    }
}

/// What the protocol found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TwoStep {
    /// The search.
    pub search: Search,
    /// The smooth wheel's score S of each candidate (NaN where no point could be compared).
    pub scores: Vec<f64>,
    /// The kept value.
    pub best: f64,
    /// Measured against predicted on the rig's own soil.
    pub before: Report,
    /// Measured against predicted on the kept soil (smooth: its candidate's runs).
    pub after: Report,
    /// The predictions before.
    pub predicted_before: Vec<Predicted>,
    /// The predictions after.
    pub predicted_after: Vec<Predicted>,
}

/// The rig with its soil's `path` set to `value`.
///
/// `wheel.friction` is the one path outside the soil: the wheel–soil friction coefficient, which
/// the smooth wheel's rim, shearing the soil by friction alone, measures above all else.
pub fn with_soil_value(rig: &Rig, path: &str, value: f64) -> Result<Rig, RigError> {
    if path == WHEEL_FRICTION {
        let mut out = rig.clone();
        out.wheel.friction = Some(value);
        out.validate()?;
        return Ok(out);
    }
    let mut soil = match &rig.soil {
        Value::String(name) => {
            let mut m = Map::new();
            m.insert("preset".into(), Value::String(name.clone()));
            Value::Object(m)
        }
        v => v.clone(),
    };
    let mut at = &mut soil;
    let keys: Vec<&str> = path.split('.').collect();
    for (i, key) in keys.iter().enumerate() {
        let Value::Object(o) = at else {
            return Err(RigError::new(
                format!("soil.{}", keys[..i].join(".")),
                "is not an object: the fit's path must lead through objects",
            ));
        };
        if i + 1 == keys.len() {
            o.insert((*key).into(), serde_json::json!(value));
            break;
        }
        at = o
            .entry(key.to_string())
            .or_insert_with(|| Value::Object(Map::new()));
    }
    let out = Rig {
        soil,
        ..rig.clone()
    };
    out.soil()?;
    Ok(out)
}

/// The rig at the data's slips (slip-controlled: the data's slips are its points).
pub fn at_measured_slips(rig: &Rig, data: &MeasuredSet) -> Rig {
    Rig {
        control: Control {
            slips: Some(data.slips()),
            pulls_n: None,
        },
        ..rig.clone()
    }
}

/// The smooth wheel's score S of a report (module docs).
pub fn smooth_score(report: &Report) -> f64 {
    let rows: Vec<_> = report
        .rows
        .iter()
        .filter(|r| r.wheel == WheelKind::Smooth)
        .collect();
    if rows.is_empty() {
        return f64::NAN;
    }
    let p_ref = rows
        .iter()
        .map(|r| r.measured_drawbar_pull_n.abs())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let z_ref = rows
        .iter()
        .filter_map(|r| r.measured_sinkage_m.map(f64::abs))
        .fold(0.0, f64::max);
    rows.iter()
        .map(|r| {
            let dp =
                ((r.predicted_drawbar_pull_n.mean - r.measured_drawbar_pull_n) / p_ref).powi(2);
            let z = match r.measured_sinkage_m {
                Some(z) if z_ref > 0.0 => ((r.predicted_sinkage_m.mean - z) / z_ref).powi(2),
                _ => 0.0,
            };
            dp + z
        })
        .sum()
}

/// Runs the protocol (module docs) on `beds` beds per point.
pub fn two_step(
    rig: &Rig,
    data: &MeasuredSet,
    search: &Search,
    beds: usize,
    sim: &dyn Simulator,
) -> Result<TwoStep, RigError> {
    if !data.has(WheelKind::Smooth) {
        return Err(RigError::new(
            "data",
            "the two-step protocol calibrates on the smooth wheel's points: the data has none",
        ));
    }
    let rig = at_measured_slips(rig, data);
    let predicted_before = predict(&RigSlice::new(&rig)?, beds, sim)?;
    let before = compare(&predicted_before, data);
    let mut scores = Vec::with_capacity(search.values.len());
    let mut smooth_runs = Vec::with_capacity(search.values.len());
    for &v in &search.values {
        // the smooth twin on the grousered rig's bin and duration, as before the fit
        let mut candidate = RigSlice::new(&with_soil_value(&rig, &search.path, v)?)?;
        candidate.points.retain(|p| p.wheel == WheelKind::Smooth);
        let p = predict(&candidate, beds, sim)?;
        scores.push(smooth_score(&compare(&p, data)));
        smooth_runs.push(p);
    }
    let (best_i, _) = scores
        .iter()
        .enumerate()
        .filter(|(_, s)| s.is_finite())
        .min_by(|a, b| a.1.total_cmp(b.1))
        .ok_or_else(|| RigError::new("fit", "no candidate could be compared with the data"))?;
    let best = search.values[best_i];
    let mut predicted_after = smooth_runs.swap_remove(best_i);
    if rig.grousers.is_some() {
        let mut lugged = RigSlice::new(&with_soil_value(&rig, &search.path, best)?)?;
        lugged.points.retain(|p| p.wheel == WheelKind::Lugged);
        predicted_after.extend(predict(&lugged, beds, sim)?);
    }
    let after = compare(&predicted_after, data);
    Ok(TwoStep {
        search: search.clone(),
        scores,
        best,
        before,
        after,
        predicted_before,
        predicted_after,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rig::predict::{Outcome, PassFigures};
    use crate::wheel::spec::Scenario;
    use serde_json::json;

    /// A stand-in for the DEM: the slice's drawbar pull 10·μ·s (smooth) or 10·(μ + 0.5)·s
    /// (lugged), μ the wheel's friction; sinkage 1 mm; torque 0.1 N·m.
    struct Linear;

    impl Simulator for Linear {
        fn simulate(&self, sc: &Scenario) -> Result<Outcome, String> {
            let grip = sc.wheel.friction + if sc.wheel.lug_count > 0 { 0.5 } else { 0.0 };
            Ok(Outcome::Sound(PassFigures {
                drawbar_pull_n: 10.0 * grip * sc.wheel.slip,
                torque_nm: 0.1,
                sinkage_m: 0.001,
                slip: sc.wheel.slip,
            }))
        }
    }

    /// A rig whose slice is a tenth of its width (b/t = 0.1/0.01).
    fn rig() -> Rig {
        Rig::from_value(json!({
            "wheel": {"radius_m": 0.05, "width_m": 0.1},
            "grousers": {"count": 6, "height_m": 0.014, "thickness_m": 0.01},
            "vertical_load_n": 100, "control": {"slips": [0.1, 0.3]},
            "rim_speed_m_s": 0.0785, "soil": "quick-standard", "expected_sinkage_m": 0.01
        }))
        .unwrap()
    }

    /// Measurements made by the stand-in at wheel friction μ, at the rig's scale (×10).
    fn measured_at(mu: f64) -> MeasuredSet {
        let mut csv = String::from("wheel,slip,drawbar_pull_n,torque_nm,sinkage_m\n");
        for (wheel, extra) in [("smooth", 0.0), ("lugged", 0.5)] {
            for s in [0.1, 0.3] {
                let pull = 10.0 * 10.0 * (mu + extra) * s;
                csv.push_str(&format!("{wheel},{s},{pull},1.0,0.001\n"));
            }
        }
        MeasuredSet::from_csv(&csv).unwrap()
    }

    /// User story: a lab calibrates the rim's friction on the smooth wheel and predicts the
    /// lugged wheel with it. The candidate that made the smooth wheel's points is kept (score 0),
    /// and the lugged wheel's error falls from its value at the rig's own friction (0.52) to 0.
    #[test]
    fn the_wheel_friction_that_made_the_smooth_wheels_points_is_kept_and_carried_to_the_lugs() {
        let data = measured_at(0.3);
        let search = Search::parse("wheel.friction=0.52,0.3,0.1").unwrap();
        let t = two_step(&rig(), &data, &search, 2, &Linear).unwrap();
        assert_eq!(t.best, 0.3);
        assert!(t.scores[1].abs() < 1e-20, "{:?}", t.scores);
        assert!(t.scores[0] > 0.0 && t.scores[2] > 0.0);
        let lugged = |r: &Report| r.drawbar_pull[1].unwrap().median_abs;
        // before: 10·10·(0.52 − 0.3)·s at s 0.1 and 0.3, median 4.4 N
        assert!(
            (lugged(&t.before) - 4.4).abs() < 1e-9,
            "{}",
            lugged(&t.before)
        );
        assert!(lugged(&t.after) < 1e-9, "{}", lugged(&t.after));
        assert_eq!(
            t.predicted_after.len(),
            4,
            "two smooth and two lugged points"
        );
    }

    /// A soil path is set inside the soil spec; a bad wheel friction is refused by its field.
    #[test]
    fn a_fit_value_goes_to_its_path_and_an_impossible_one_is_refused_by_its_field() {
        let r = with_soil_value(&rig(), "contact.friction_disc", 0.4).unwrap();
        assert_eq!(r.soil["contact"]["friction_disc"], json!(0.4));
        assert_eq!(r.soil["preset"], json!("quick-standard"));
        let r = with_soil_value(&rig(), WHEEL_FRICTION, 0.25).unwrap();
        assert_eq!(r.wheel_friction(), 0.25);
        let e = with_soil_value(&rig(), WHEEL_FRICTION, -1.0).unwrap_err();
        assert_eq!(e.path, "wheel.friction");
    }

    /// Without smooth-wheel points there is nothing to calibrate on.
    #[test]
    fn the_protocol_refuses_data_without_a_smooth_wheel() {
        let data = MeasuredSet::from_csv(
            "wheel,slip,drawbar_pull_n,torque_nm,sinkage_m\nlugged,0.1,5,,\n",
        )
        .unwrap();
        let search = Search::parse("wheel.friction=0.3").unwrap();
        let e = two_step(&rig(), &data, &search, 2, &Linear).unwrap_err();
        assert_eq!(e.path, "data");
    }
}
