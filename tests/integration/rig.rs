//! User story: a testbed's description becomes slice scenarios — `lugdem rig RIG.json --out DIR`
//! prints the slice's scaling and sizes and writes one spec per wheel and slip (each one a spec
//! `lugdem run` takes), reads its soil from a file beside the rig, and refuses a rig the slice
//! cannot represent by its field with nothing written. `lugdem predict --calibration` refuses a
//! calibration whose intervals cannot be carried, by the file and the field, before anything
//! runs.

use serde_json::{json, Value};

use crate::helpers::lugdem;

fn rig(soil: Value) -> Value {
    json!({
        "name": "small rig",
        "wheel": {"radius_m": 0.05, "width_m": 0.1},
        "grousers": {"count": 6, "height_m": 0.014, "thickness_m": 0.01},
        "vertical_load_n": 100, "control": {"slips": [0.1, 0.3]},
        "rim_speed_m_s": 0.0785, "soil": soil, "expected_sinkage_m": 0.01
    })
}

#[test]
fn a_rig_becomes_one_spec_per_wheel_and_slip_with_its_scaling_stated() {
    let tmp = tempfile::tempdir().unwrap();
    // the soil as `lugdem calibrate` writes it: a file beside the rig
    std::fs::write(
        tmp.path().join("soil.json"),
        r#"{"preset": "quick-standard", "contact": {"friction_disc": 0.4}}"#,
    )
    .unwrap();
    let path = tmp.path().join("rig.json");
    std::fs::write(&path, rig(json!({"file": "soil.json"})).to_string()).unwrap();
    let out = tmp.path().join("out");
    let run = lugdem(
        &[
            "rig",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        tmp.path(),
    );
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    // b/t = 0.1 m / 0.01 m
    assert!(stdout.contains("×10.00 are the rig's"), "{stdout}");
    assert!(stdout.contains("load on the slice 10.0000 N"), "{stdout}");
    for label in ["lugged_s0.1", "lugged_s0.3", "smooth_s0.1", "smooth_s0.3"] {
        let text = std::fs::read_to_string(out.join(format!("{label}.json"))).unwrap();
        let spec = lugdem::wheel::spec::parse(&text).unwrap_or_else(|e| panic!("{label}: {e}"));
        assert_eq!(spec.soil.contact.friction_disc, 0.4, "the soil file's");
        assert!((spec.wheel.vertical_load_n - 10.0).abs() < 1e-12);
    }
    let slice: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("slice.json")).unwrap()).unwrap();
    assert_eq!(slice["rig_per_slice"], json!(10.0));
    assert_eq!(slice["specs"].as_array().unwrap().len(), 4);
}

#[test]
fn a_grouser_too_thin_for_the_slice_is_refused_by_its_field_with_nothing_written() {
    let tmp = tempfile::tempdir().unwrap();
    let mut r = rig(json!("quick-standard"));
    r["grousers"]["thickness_m"] = json!(0.0004);
    let path = tmp.path().join("rig.json");
    std::fs::write(&path, r.to_string()).unwrap();
    let out = tmp.path().join("out");
    let run = lugdem(
        &[
            "rig",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        tmp.path(),
    );
    assert!(!run.status.success());
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("`grousers.thickness_m`"), "{stderr}");
    assert!(!out.exists());
}

/// A calibration file whose interval is reversed, or one given with `--fit`, is refused before a
/// pass runs or a file is written, naming the file and the field.
#[test]
fn a_calibration_that_cannot_be_carried_into_a_prediction_is_refused_by_its_field() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("rig.json");
    std::fs::write(&path, rig(json!("quick-standard")).to_string()).unwrap();
    let cal = tmp.path().join("calibration.json");
    std::fs::write(
        &cal,
        json!({"parameters": [{"parameter": "friction_disc", "value": 0.5,
                               "interval": [0.6, 0.4]}]})
        .to_string(),
    )
    .unwrap();
    let out = tmp.path().join("out");
    let args = |extra: &[&str]| {
        let mut a = vec![
            "predict",
            path.to_str().unwrap(),
            "--calibration",
            cal.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        a.extend_from_slice(extra);
        lugdem(&a, tmp.path())
    };
    let run = args(&[]);
    assert!(!run.status.success());
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.contains("calibration.json") && stderr.contains("`parameters[0].interval`"),
        "{stderr}"
    );
    assert!(!out.exists(), "nothing written");
    std::fs::write(
        &cal,
        json!({"parameters": [{"parameter": "friction_disc", "interval": [0.4, 0.6]}]}).to_string(),
    )
    .unwrap();
    let data = tmp.path().join("data.csv");
    std::fs::write(
        &data,
        "wheel,slip,drawbar_pull_n,torque_nm,sinkage_m\nsmooth,0.1,1.0,0.1,0.01\n",
    )
    .unwrap();
    let run = args(&[
        "--data",
        data.to_str().unwrap(),
        "--fit",
        "contact.friction_disc=0.3,0.5",
    ]);
    assert!(!run.status.success());
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("cannot be used with"), "{stderr}");
    assert!(!out.exists(), "nothing written");
}
