//! User story: a soil test from a spec writes its result, CSV and plots — `lugdem soiltest SPEC
//! --test … --out DIR` on small beds, and a spec out of bounds refused by its field with nothing
//! written.

use serde_json::Value;

use crate::helpers::{lugdem, read};

#[test]
fn a_soil_test_from_a_spec_writes_its_result_csv_and_plots() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("soil.json");
    std::fs::write(
        &spec,
        r#"{"soil": "quick-standard", "beds": 2,
            "density": {"bin_width_m": 0.15, "bed_depth_m": 0.06}}"#,
    )
    .unwrap();
    let out = tmp.path().join("out");
    let run = lugdem(
        &[
            "soiltest",
            spec.to_str().unwrap(),
            "--test",
            "density",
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
    assert!(
        stdout.contains("packing fraction") && stdout.contains("over 2 beds"),
        "{stdout}"
    );
    let r: Value = serde_json::from_str(&read(&out, "result.json")).unwrap();
    assert_eq!(r["schema"], "lugdem.soiltest/1");
    assert_eq!(r["test"], "density");
    let phi = &r["density"]["packing_fraction"];
    assert_eq!(phi["n"], 2);
    assert!(phi["ci95"].as_f64().is_some(), "{phi}");
    let rho = r["density"]["bulk_density_kg_m3"]["mean"].as_f64().unwrap();
    assert!((rho / (50_000.0 * phi["mean"].as_f64().unwrap()) - 1.0).abs() < 1e-9);
    let csv = read(&out, "density_profile.csv");
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("seed,depth_m,packing_fraction"));
    assert!(lines.count() >= 4, "{csv}");
    let svg = read(&out, "plots/density_profile.svg");
    assert!(svg.starts_with("<svg") && svg.contains("Packing by depth"));
}

/// A bed too small for its plate (walls 1.06 plate widths from its edges, 1.5 plate widths of bed
/// under it at its deepest: small enough for CI) still writes its curve and fit, and says it is
/// not valid, naming why, in result.json and on stdout.
#[test]
fn a_bevameter_test_writes_its_pressure_sinkage_curve_and_bekker_fit_and_flags_a_bin_too_small() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let spec = r#"{"soil": {"radii_m": [0.001, 0.00125], "density_kg_m3": 2650, "kn_n_m": 1e4,
                            "contact": {"law": "conventional", "damping_ratio": 0.5}},
                   "beds": 2,
                   "bevameter": {"plate_width_m": 0.0225, "bin_width_m": 0.07,
                                 "bed_depth_m": 0.035, "max_sinkage_m": 0.004,
                                 "speed_m_s": 0.04, "sample_sinkage_m": 0.00025}}"#;
    let run = lugdem(
        &[
            "soiltest",
            spec,
            "--test",
            "bevameter",
            "--out",
            out.to_str().unwrap(),
        ],
        tmp.path(),
    );
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        stdout.contains("NOT valid") && stdout.contains("not valid: seed 1"),
        "{stdout}"
    );
    let r: Value = serde_json::from_str(&read(&out, "result.json")).unwrap();
    assert_eq!(r["valid"], false);
    let problems: Vec<&str> = r["problems"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(Value::as_str)
        .collect();
    for seed in [1, 2] {
        assert!(
            problems
                .iter()
                .any(|p| p.starts_with(&format!("seed {seed}: the walls are 1.06 plate widths"))),
            "{problems:?}"
        );
    }
    let b = &r["bevameter"];
    assert_eq!(b["n"]["n"], 2);
    assert!(b["pooled"]["n"].as_f64().unwrap().is_finite());
    assert_eq!(b["slice_thickness_m"], 0.01);
    let csv = read(&out, "pressure_sinkage.csv");
    assert!(csv.starts_with("seed,sinkage_m,pressure_pa\n"));
    assert!(
        csv.lines().count() > 2 * 10,
        "two beds' readings every 0.25 mm to 4 mm"
    );
    let svg = read(&out, "plots/pressure_sinkage.svg");
    assert!(svg.contains("Bekker"), "the fit is drawn");
}

#[test]
fn a_soil_test_spec_out_of_bounds_is_refused_by_its_field_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let run = lugdem(
        &[
            "soiltest",
            r#"{"soil": "quick-standard", "shear": {"confining_pa": [1e4, 2e4]}}"#,
            "--test",
            "shear",
            "--out",
            out.to_str().unwrap(),
        ],
        tmp.path(),
    );
    assert_eq!(run.status.code(), Some(1));
    let err = String::from_utf8(run.stderr).unwrap();
    assert!(err.contains("`shear.confining_pa`"), "{err}");
    assert!(!out.exists());
}

/// User story: an engineer tests the soil `lugdem calibrate` wrote by naming its file, as a rig
/// does (`"soil": {"file": "soil.json"}`, relative to the spec): the test runs on that file's
/// discs; a file that is not there is refused naming `soil.file`, with nothing written.
#[test]
fn a_soil_test_reads_a_calibrated_soil_from_the_file_its_spec_names() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("kls");
    std::fs::create_dir(&dir).unwrap();
    std::fs::write(
        dir.join("calibrated.json"),
        r#"{"radii_m": [0.0012, 0.0015], "density_kg_m3": 2000, "kn_n_m": 1e4,
            "contact": {"law": "conventional", "damping_ratio": 0.5}}"#,
    )
    .unwrap();
    let spec = dir.join("density.json");
    std::fs::write(
        &spec,
        r#"{"soil": {"file": "calibrated.json"}, "beds": 1,
            "density": {"bin_width_m": 0.1, "bed_depth_m": 0.04}}"#,
    )
    .unwrap();
    let density = |spec: &str, out: &std::path::Path| {
        lugdem(
            &[
                "soiltest",
                spec,
                "--test",
                "density",
                "--out",
                out.to_str().unwrap(),
            ],
            tmp.path(),
        )
    };
    let out = tmp.path().join("out");
    let run = density(spec.to_str().unwrap(), &out);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let r: Value = serde_json::from_str(&read(&out, "result.json")).unwrap();
    assert_eq!(r["soil"]["radii_m"], serde_json::json!([0.0012, 0.0015]));
    // the slice's bulk density is the packing fraction times the file's disc density
    let phi = r["density"]["packing_fraction"]["mean"].as_f64().unwrap();
    let rho = r["density"]["bulk_density_kg_m3"]["mean"].as_f64().unwrap();
    assert!((rho / (2000.0 * phi) - 1.0).abs() < 1e-9, "{rho} {phi}");

    let missing_out = tmp.path().join("missing");
    let run = density(
        r#"{"soil": {"file": "nowhere.json"}, "beds": 1}"#,
        &missing_out,
    );
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success());
    assert!(
        stderr.contains("soil.file") && stderr.contains("nowhere.json"),
        "{stderr}"
    );
    assert!(!missing_out.exists(), "a refused spec writes nothing");
}
