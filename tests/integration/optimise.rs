//! `lugdem optimise` as a designer meets it (issues 15 and 27): a tiny study on the quick linear
//! soil writes candidates.csv with the documented columns, study.json, report.html leading with
//! the recommendation and the confirmation on fresh beds, and the plots; a bad study spec is
//! refused by its field's path before anything runs. (A study over a range with the lug count is
//! checked on the analytic stand-in, `artefacts::optimise`'s tests: it costs no DEM pass.)

use std::path::{Path, PathBuf};

use serde_json::Value;

use crate::helpers::lugdem;

/// The beds are shared with every other run of this checkout (keyed by their content hash).
fn cache() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("target/lugdem-cache")
}

/// The columns of candidates.csv a design script reads.
const COLUMNS: &str = "name,origin,refine_step,height_m,base_width_m,top_width_m,lead_lean_deg,\
trail_lean_deg,tip_round_m,area_m2,beds,objective_mean,objective_ci95,status,left_at_beds,detail,\
lug_count,spacing_m,rubber_volume_m3,slip_mean,sinkage_m_mean,power_efficiency_mean";

#[test]
fn a_tiny_study_on_quick_linear_writes_the_csv_the_json_the_report_and_the_plots() {
    let out = tempfile::tempdir().unwrap();
    // 4 candidates × 2 beds (the budget stops the refinement), the 4 built-ins on the best's 2
    // beds, the confirmation on 2 fresh beds: at most 8 + 8 + 4 short passes
    let spec = r#"{"scenario": {"preset": "quick-linear", "run": {"duration_s": 0.6}},
                   "search": {"initial": 4, "beds_first": 2, "beds_max": 2, "budget": 8},
                   "confirm_beds": 2}"#;
    let o = lugdem(
        &["optimise", spec, "--out", out.path().to_str().unwrap()],
        &cache(),
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    let stdout = String::from_utf8(o.stdout).unwrap();
    // the answer first, in words (said once: the recommendation's sentence is the verdict's),
    // then what to use and the confirmation
    let mut said = stdout.lines();
    let verdict = said.next().unwrap_or_default();
    assert!(
        verdict.starts_with("verdict: keep ") || verdict.contains(" beats "),
        "{stdout}"
    );
    let act = said.next().unwrap_or_default();
    assert!(
        act.starts_with("recommended: ") && (act.ends_with(" (adopt)") || act.ends_with(" (keep)")),
        "{stdout}"
    );
    assert!(
        said.next()
            .is_some_and(|l| l.starts_with("confirmation on 2 fresh beds")),
        "{stdout}"
    );
    let csv = std::fs::read_to_string(out.path().join("candidates.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some(COLUMNS));
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 4, "{csv}");
    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("study.json")).unwrap())
            .unwrap();
    let r = &json["result"];
    let sims = &r["simulations"];
    assert!(sims["search"].as_u64().unwrap() <= 8);
    assert_eq!(sims["builtins"], 8);
    assert_eq!(sims["confirmation"], 4);
    assert_eq!(r["builtins"].as_array().unwrap().len(), 4);
    // the confirmation's beds are not the search's
    let first = json["scenario"]["run"]["seed"].as_u64().unwrap();
    let fresh: Vec<u64> = r["confirmation"]["seeds"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_u64().unwrap())
        .collect();
    assert_eq!(fresh, [first + 2, first + 3]);
    let html = std::fs::read_to_string(out.path().join("report.html")).unwrap();
    let lead = html.find("Confirmation on fresh beds").unwrap();
    assert!(lead < html.find("Sections on the rim").unwrap());
    assert!(html.contains("<polygon"), "the sections are drawn");
    for stem in [
        "pareto",
        "objective_vs_height_m",
        "objective_vs_base_width_m",
        "objective_vs_top_width_m",
        "objective_vs_lead_lean_deg",
        "objective_vs_tip_round_m",
    ] {
        let p = out.path().join("plots").join(format!("{stem}.svg"));
        assert!(
            std::fs::read_to_string(&p).unwrap().starts_with("<svg"),
            "{stem}"
        );
    }
}

/// A designer's study over a range: two pulls, the lug count 16–22, 3 candidates on 2 beds in
/// both pulls (the budget ends the search there), the built-ins on the 2 beds in both, the
/// confirmation on 2 fresh beds in both: at most 12 + 16 + 8 short passes.
#[test]
fn a_bad_study_spec_is_refused_by_its_path_before_anything_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let cases = [
        (r#"{"search": {"beds_maxx": 3}}"#, "search.beds_maxx"),
        (
            r#"{"scenario": {"wheel": {"pul_n": 7}}}"#,
            "scenario.wheel.pul_n",
        ),
        (r#"{"search": {"beds_first": 1}}"#, "search.beds_first"),
        (
            r#"{"family": {"bounds": {"height_m": [0.03, 0.01]}}}"#,
            "bounds.height_m",
        ),
        (r#"{"objective": "net_traction"}"#, "scenario.wheel.mode"),
        (r#"{"range": {"slips": [0.2, 0.3]}}"#, "range.slips"),
        (
            r#"{"limits": {"slip": {"at_most": "type-3"}}}"#,
            "limits.slip.at_most",
        ),
    ];
    for (spec, path) in cases {
        let dir = tmp.path().join("out");
        let o = lugdem(
            &["optimise", spec, "--out", dir.to_str().unwrap()],
            tmp.path(),
        );
        assert_eq!(o.status.code(), Some(1), "{spec}");
        let err = String::from_utf8(o.stderr).unwrap();
        assert!(err.contains(path), "{spec}: {err}");
        assert!(!dir.exists(), "nothing written for {spec}");
    }
}
