//! The command line as a user meets it: listing presets, running a quick pass, and being told
//! exactly what is wrong with a bad spec.

use std::process::Command;

use crate::helpers::lugdem;

#[test]
fn presets_lists_the_eight_named_presets_as_json_lines() {
    let tmp = tempfile::tempdir().unwrap();
    let out = lugdem(&["presets"], tmp.path());
    assert!(out.status.success());
    let names: Vec<String> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| {
            serde_json::from_str::<serde_json::Value>(l).unwrap()["preset"]
                .as_str()
                .unwrap()
                .to_string()
        })
        .collect();
    assert_eq!(
        names,
        [
            "seed-preliminary",
            "seed-standard",
            "seed-exponential",
            "seed-linear",
            "quick-preliminary",
            "quick-standard",
            "quick-exponential",
            "quick-linear"
        ]
    );
}

#[test]
fn a_misspelt_key_is_refused_by_its_path_with_exit_code_1() {
    let tmp = tempfile::tempdir().unwrap();
    let out = lugdem(
        &[
            "run",
            r#"{"wheel": {"pul_n": 7.4}}"#,
            "--out",
            tmp.path().to_str().unwrap(),
        ],
        tmp.path(),
    );
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("`wheel.pul_n`: unknown key"), "{err}");
}

#[test]
fn a_self_intersecting_lug_is_refused_naming_the_crossing_edges() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = r#"{"lug": {"name": "bow", "vertices_m": [[0,0],[0.01,0.01],[0.01,0],[0,0.01]]}}"#;
    let out = lugdem(
        &["run", spec, "--out", tmp.path().to_str().unwrap()],
        tmp.path(),
    );
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("edge 0") && err.contains("crosses edge 2"),
        "{err}"
    );
    assert!(
        !tmp.path().join("result.json").exists(),
        "nothing written for a refused spec"
    );
}

#[test]
fn a_quick_run_writes_result_json_csv_plots_picture_and_vtk() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("out");
    let spec =
        r#"{"preset": "quick-standard", "run": {"duration_s": 0.6, "snapshot_interval_s": 0.2}}"#;
    let out = lugdem(&["run", spec, "--out", dir.to_str().unwrap()], tmp.path());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let result: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("result.json")).unwrap()).unwrap();
    assert_eq!(result["schema"], "lugdem.run/1");
    for key in ["slip", "sinkage_m"] {
        assert!(result[key].is_number(), "{key}");
    }
    for key in [
        "thrust_n",
        "rolling_resistance_n",
        "tractive_force_n",
        "tractive_efficiency",
    ] {
        assert!(result["lug"][key].is_number(), "lug.{key}");
    }
    assert!(result["wheel"]["net_traction_n"].is_number());
    assert_eq!(result["inputs"]["preset"], "quick-standard");
    assert!(result["time_series"].as_array().unwrap().len() > 100);
    let csv = std::fs::read_to_string(dir.join("lug_forces.csv")).unwrap();
    assert!(csv.starts_with("angle_deg,radial_n,tangential_n,horizontal_n,vertical_n"));
    for f in [
        "plots/lug_forces_world.svg",
        "plots/slip.svg",
        "bed_after.svg",
        "vtk/discs.pvd",
        "vtk/discs_0003.vtp",
    ] {
        let text = std::fs::read_to_string(dir.join(f)).unwrap_or_else(|_| panic!("{f} missing"));
        assert!(text.len() > 200, "{f} is empty");
    }
}

#[test]
fn presets_piped_into_a_reader_that_stops_after_one_line_exits_quietly_with_success() {
    use std::io::{BufRead, BufReader};
    use std::process::Stdio;
    let tmp = tempfile::tempdir().unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_lugdem"))
        .arg("presets")
        .env("LUGDEM_CACHE_DIR", tmp.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("lugdem runs");
    let mut first = String::new();
    {
        let stdout = child.stdout.take().unwrap();
        BufReader::new(stdout).read_line(&mut first).unwrap();
        // dropping the reader closes the pipe, like `head -1`
    }
    assert!(first.contains("\"preset\""), "{first}");
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "status {:?}: {err}", out.status);
    assert!(!err.contains("panicked"), "{err}");
    // the eight lines may all fit in the pipe's buffer before the reader goes; a reader gone
    // before the first line makes every write meet the closed pipe
    let mut child = Command::new(env!("CARGO_BIN_EXE_lugdem"))
        .arg("presets")
        .env("LUGDEM_CACHE_DIR", tmp.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("lugdem runs");
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "status {:?}: {err}", out.status);
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn bed_takes_an_inline_spec_and_a_settle_law_and_refuses_an_unknown_law_by_its_option() {
    let tmp = tempfile::tempdir().unwrap();
    let bed = tmp.path().join("small.bed");
    let spec = r#"{"preset": "quick-standard", "soil": {"disc_count": 1000}}"#;
    let out = lugdem(
        &[
            "bed",
            spec,
            "--out",
            bed.to_str().unwrap(),
            "--settle-law",
            "conventional",
        ],
        tmp.path(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value =
        serde_json::from_str(String::from_utf8(out.stdout).unwrap().trim()).unwrap();
    assert!(report.is_object(), "{report}");
    assert!(std::fs::metadata(&bed).unwrap().len() > 1000);
    let out = lugdem(
        &[
            "bed",
            spec,
            "--out",
            bed.to_str().unwrap(),
            "--settle-law",
            "sticky",
        ],
        tmp.path(),
    );
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("--settle-law: unknown law `sticky`") && err.contains("modified_continuous"),
        "{err}"
    );
    let out = lugdem(
        &["bed", "no-such-thing", "--out", bed.to_str().unwrap()],
        tmp.path(),
    );
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("neither a preset nor a spec file"), "{err}");
}

#[test]
fn a_time_step_above_the_stable_limit_is_refused_as_run_time_step_s_with_the_largest_step() {
    let tmp = tempfile::tempdir().unwrap();
    let out = lugdem(
        &[
            "run",
            r#"{"run": {"time_step_s": 1e-3}}"#,
            "--out",
            tmp.path().join("out").to_str().unwrap(),
        ],
        tmp.path(),
    );
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8(out.stderr).unwrap();
    // quick-standard: 2·sqrt(m/k) = 2·sqrt(50000·π·(2 mm)²·1 cm / 12500 N/m), ζ = 1 → 0.1 of it
    let m = 50_000.0 * std::f64::consts::PI * 0.002f64.powi(2) * 0.01;
    let limit = 0.1 * 2.0 * (m / 12_500.0f64).sqrt();
    assert!(err.contains("`run.time_step_s` = 1e-3 s"), "{err}");
    let stated: f64 = err
        .split("set `run.time_step_s` to at most ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no limit stated: {err}"));
    assert!(
        (stated - limit).abs() < 1e-9 * limit,
        "stated {stated} s vs 0.1·2·sqrt(m/k) = {limit} s"
    );
}

#[test]
fn run_of_a_wheel_that_cannot_hold_12_n_is_a_result_with_exit_0_and_pull_held_false() {
    // issue 11: `lugdem run` of this spec used to end "simulation blew up … left the bin"
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("out");
    let spec = r#"{"preset": "quick-preliminary", "lug": "type-1", "wheel": {"pull_n": 12}}"#;
    let out = lugdem(&["run", spec, "--out", dir.to_str().unwrap()], tmp.path());
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("the wheel could not hold 12 N: dragged back 0.0"),
        "{stdout}"
    );
    let result: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("result.json")).unwrap()).unwrap();
    assert_eq!(result["pull_held"], false);
    assert_eq!(result["ended_by"], "dragged_back");
    assert!(result["slip"].as_f64().unwrap() > 1.0, "{}", result["slip"]);
    assert!(result["stopped_reason"].as_str().unwrap().contains("12 N"));
    assert!(
        dir.join("plots/slip.svg").exists(),
        "the run's files are written"
    );
}
