//! The data set's reading and refusals: every refusal names its path.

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
    assert_eq!(
        d.ranges(),
        vec![Range::Low, Range::Low, Range::High, Range::High]
    );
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

fn slip_point(slip: f64, lug: &str) -> Value {
    json!({"mode": "slip", "slip": slip, "vertical_load_n": 22.7, "lug": lug,
           "drawbar_pull_n": {"value": 4.1, "sigma": 0.3}, "torque_nm": {"value": 1.9},
           "sinkage_m": {"value": 0.012}})
}

/// Three pulls, then four slips on a lugged wheel, then the same four on a smooth one.
fn mixed() -> Value {
    let mut points = vec![point(4.0), point(8.0), point(12.0)];
    for lug in ["type-1", "none"] {
        for s in [0.1, 0.2, 0.3, 0.5] {
            points.push(slip_point(s, lug));
        }
    }
    data(Value::Array(points))
}

#[test]
fn a_file_without_modes_reads_as_before_and_writes_back_unchanged() {
    let v = data(json!([
        {"id": "p1", "vertical_load_n": 40.0, "pull_n": 4.0, "repeats": 1,
         "slip": {"value": 0.1, "sigma": 0.02}, "sinkage_m": {"value": 0.004}},
        {"id": "p2", "vertical_load_n": 40.0, "pull_n": 8.0, "repeats": 1, "slip": {"value": 0.2}},
        {"id": "p3", "vertical_load_n": 40.0, "pull_n": 12.0, "repeats": 1, "slip": {"value": 0.3}}
    ]));
    let d = MeasuredData::from_value(v.clone()).unwrap();
    let p = &d.points[0];
    assert_eq!((p.mode, p.pull_n), (PointMode::Pull, Some(4.0)));
    assert_eq!(
        p.measured_slip(),
        Some(Measured {
            value: 0.1,
            sigma: Some(0.02)
        })
    );
    assert_eq!(p.prescribed_slip(), None);
    assert_eq!(p.observation_count(), 2);
    // no mode, no new key: the points write back as they were read
    let back = serde_json::to_value(&d).unwrap();
    assert_eq!(back["points"], v["points"]);
    // and the plain serde reading (a stored request) agrees
    let plain: MeasuredData = serde_json::from_value(back).unwrap();
    assert_eq!(plain, d);
}

#[test]
fn a_mixed_data_set_of_pull_and_slip_points_validates() {
    let d = MeasuredData::from_value(mixed()).unwrap();
    let s = &d.points[3];
    assert_eq!((s.mode, s.prescribed_slip()), (PointMode::Slip, Some(0.1)));
    assert_eq!((s.pull_n, s.measured_slip()), (None, None));
    // drawbar pull, torque and sinkage
    assert_eq!(s.observation_count(), 3);
    assert_eq!(s.control(), Control::Slip(0.1));
    // pull_extremes withholds pulls 4 and 12 and slips 0.1 and 0.5, of both lugs
    let w = d.withheld().unwrap();
    assert_eq!(
        w,
        vec![true, false, true, true, false, false, true, true, false, false, true]
    );
    // the range is by pull among the pull points (median 8) and by slip among the slip points
    // (median 0.25)
    let r = d.ranges();
    assert_eq!(&r[..3], &[Range::Low, Range::Low, Range::High]);
    assert_eq!(
        &r[3..7],
        &[
            Range::LowSlip,
            Range::LowSlip,
            Range::HighSlip,
            Range::HighSlip
        ]
    );
    assert_eq!(d.points[7].lug_name(&d.baseline), "none");
    assert_eq!(d.points[3].lug_name(&d.baseline), "type-1");
    // the plain serde reading agrees with the checked one
    let plain: MeasuredData = serde_json::from_value(serde_json::to_value(&d).unwrap()).unwrap();
    assert_eq!(plain, d);
}

#[test]
fn smooth_and_lugged_wheels_split_by_lug_including_lug_count_zero() {
    let mut v = mixed();
    v["split"] = json!({"rule": "lug", "lug": "none"});
    let d = MeasuredData::from_value(v.clone()).unwrap();
    let w = d.withheld().unwrap();
    assert_eq!(w.iter().filter(|w| **w).count(), 4);
    assert!(w[7..].iter().all(|w| *w));
    // a wheel without lugs by wheel.lug_count 0 in its conditions is `none` as well
    v["points"][3]["lug"] = json!("type-1");
    v["points"][3]["conditions"] = json!({"wheel": {"lug_count": 0}});
    let d = MeasuredData::from_value(v).unwrap();
    assert_eq!(d.points[3].lug_name(&d.baseline), "none");
    assert!(d.withheld().unwrap()[3]);
    assert_eq!(
        d.points[3]
            .scenario(&d.baseline, "points[3]")
            .unwrap()
            .wheel
            .lug_count,
        0
    );
}

/// Each row: a change to point 3 (slip mode) or point 0 (pull mode) of the mixed data set, and
/// the path its refusal names. `None` removes the key.
#[test]
fn each_malformed_slip_point_is_refused_by_its_path() {
    let rows: Vec<(&str, Option<Value>, &str)> = vec![
        // the prescribed slip
        ("/points/3/slip", Some(json!(1.2)), "points[3].slip"),
        ("/points/3/slip", Some(json!(0.96)), "points[3].slip"),
        ("/points/3/slip", Some(json!(-0.1)), "points[3].slip"),
        (
            "/points/3/slip",
            Some(json!({"value": 0.3})),
            "points[3].slip",
        ),
        ("/points/3/slip", Some(json!("0.3")), "points[3].slip"),
        ("/points/3/slip", Some(json!([0.3, 0.02])), "points[3].slip"),
        ("/points/3/slip", Some(Value::Null), "points[3].slip"),
        ("/points/3/slip", None, "points[3].slip"),
        // the pull is the result
        ("/points/3/pull_n", Some(json!(4.0)), "points[3].pull_n"),
        // the measured drawbar pull and torque
        (
            "/points/3/drawbar_pull_n/sigma",
            Some(json!(-1.0)),
            "points[3].drawbar_pull_n.sigma",
        ),
        (
            "/points/3/drawbar_pull_n/sigma",
            Some(json!(1e6)),
            "points[3].drawbar_pull_n.sigma",
        ),
        (
            "/points/3/drawbar_pull_n/value",
            Some(json!(1e6)),
            "points[3].drawbar_pull_n.value",
        ),
        (
            "/points/3/drawbar_pull_n/sigmaa",
            Some(json!(0.3)),
            "points[3].drawbar_pull_n.sigmaa",
        ),
        (
            "/points/3/drawbar_pull_n",
            Some(json!([4.1, 0.3])),
            "points[3].drawbar_pull_n",
        ),
        // 10 × 22.7 N × 0.42 m = 95 N·m
        (
            "/points/3/torque_nm/value",
            Some(json!(100.0)),
            "points[3].torque_nm.value",
        ),
        (
            "/points/3/torque_nm/sigma",
            Some(json!(0.0)),
            "points[3].torque_nm.sigma",
        ),
        ("/points/3/mode", Some(json!("speed")), "points[3].mode"),
        ("/points/3/lug", Some(json!("type-9")), "points[3]: lug"),
        // pull mode: the drawbar pull is the input, the slip is measured, the pull is needed
        (
            "/points/0/drawbar_pull_n",
            Some(json!({"value": 4.0})),
            "points[0].drawbar_pull_n",
        ),
        ("/points/0/slip", Some(json!(0.3)), "points[0].slip"),
        ("/points/0/pull_n", None, "points[0].pull_n"),
        (
            "/points/0/slip/sigmaa",
            Some(json!(0.1)),
            "points[0].slip.sigmaa",
        ),
        // the new default uncertainty
        (
            "/uncertainty",
            Some(json!({"torque_nm": -0.1})),
            "uncertainty.torque_nm",
        ),
        (
            "/uncertainty",
            Some(json!({"torque_nm": 1e5})),
            "uncertainty.torque_nm",
        ),
    ];
    for (pointer, value, path) in rows {
        let mut v = mixed();
        let (parent, key) = pointer.rsplit_once('/').unwrap();
        let obj = v.pointer_mut(parent).unwrap().as_object_mut().unwrap();
        match value {
            Some(x) => {
                obj.insert(key.into(), x);
            }
            None => {
                obj.remove(key);
            }
        }
        let e = MeasuredData::from_value(v).unwrap_err();
        assert_eq!(e.field().as_deref(), Some(path), "{pointer}: {e}");
    }
}

#[test]
fn a_slip_point_that_measures_nothing_and_too_few_slips_are_refused() {
    let mut v = mixed();
    for k in ["drawbar_pull_n", "torque_nm", "sinkage_m"] {
        v["points"][3].as_object_mut().unwrap().remove(k);
    }
    let e = MeasuredData::from_value(v).unwrap_err();
    assert_eq!(e.field().as_deref(), Some("points[3]"), "{e}");
    assert!(e.to_string().contains("drawbar_pull_n"), "{e}");
    // pull_extremes needs three distinct slips among the slip points
    let v = data(json!([
        point(4.0),
        point(8.0),
        point(12.0),
        slip_point(0.1, "type-1"),
        slip_point(0.3, "type-1")
    ]));
    let e = MeasuredData::from_value(v).unwrap_err();
    assert_eq!(e.field().as_deref(), Some("split"), "{e}");
    assert!(e.to_string().contains("prescribed slips"), "{e}");
    // a torque at a pull-mode point is a measurement like any other
    let mut v = mixed();
    v["points"][0]["torque_nm"] = json!({"value": 2.5, "sigma": 0.2});
    let d = MeasuredData::from_value(v).unwrap();
    assert_eq!(d.points[0].observation_count(), 2);
}

#[test]
fn the_api_schema_of_a_point_has_the_mode_and_the_slip_mode_observables() {
    let s = serde_json::to_value(<OperatingPoint as utoipa::PartialSchema>::schema()).unwrap();
    let props = &s["properties"];
    for key in [
        "mode",
        "pull_n",
        "slip",
        "drawbar_pull_n",
        "torque_nm",
        "sinkage_m",
    ] {
        assert!(props.get(key).is_some(), "{key} missing from {s}");
    }
    // pull_n is optional now (slip-mode points have none)
    let required: Vec<&str> = s["required"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(required, ["vertical_load_n"], "{s}");
    // slip is a number or a measurement
    let slip = serde_json::to_value(<SlipValue as utoipa::PartialSchema>::schema()).unwrap();
    assert_eq!(slip["oneOf"].as_array().map(Vec::len), Some(2), "{slip}");
    let u = serde_json::to_value(<Uncertainty as utoipa::PartialSchema>::schema()).unwrap();
    assert!(u["properties"].get("torque_nm").is_some(), "{u}");
}
