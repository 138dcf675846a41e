//! The lug comparison as a designer meets it: `lugdem sweep --replicates N` on the quick linear
//! soil, read back from comparison.csv and comparison.json.
//!
//! * Two identical sections on the same beds cannot be told apart: one group, a paired
//!   difference of exactly 0, not significant.
//! * A clearly weaker section — a 5 mm stub (the smallest lug the bounds take: one mean disc
//!   diameter) against the 20 mm type-1 — is ranked below it by tractive force with a
//!   significant difference, in its own group.
//! * Paired beds (common random numbers) shrink the scatter of a lug-to-lug difference of sinkage
//!   against independent beds on the same conditions — and not that of the forces (measured).

use std::path::{Path, PathBuf};

use serde_json::Value;

use crate::helpers::lugdem;

/// The beds are shared with every other run of this checkout (keyed by their content hash).
fn cache() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("target/lugdem-cache")
}

const TWIN: &str = r#"{"name": "type-1-twin", "vertices_m": [[-0.005, 0.0], [0.005, 0.0], [0.005, 0.02], [-0.005, 0.02]]}"#;
const STUB: &str = r#"{"name": "stub-5mm", "vertices_m": [[-0.005, 0.0], [0.005, 0.0], [0.005, 0.005], [-0.005, 0.005]]}"#;

/// The exact columns design scripts rely on (issue 12), before those of the figures added since.
const COLUMNS: &str = "lug,vertical_load_n,pull_n,replicates,thrust_n_mean,thrust_n_ci95,\
rolling_resistance_n_mean,rolling_resistance_n_ci95,tractive_force_n_mean,tractive_force_n_ci95,\
tractive_efficiency_mean,tractive_efficiency_ci95,slip_mean,slip_ci95,sinkage_m_mean,\
sinkage_m_ci95,";

/// `lugdem sweep` of type-1, its twin and the 5 mm stub at 4 N on quick-linear, ranked by
/// tractive force, with `extra` arguments (the beds, the plan), its files in `out`.
fn sweep_three_lugs(extra: &[&str], out: &Path) -> std::process::Output {
    let mut args = vec![
        "sweep",
        "--spec",
        r#"{"preset": "quick-linear"}"#,
        "--lugs",
        "type-1",
        "--lug",
        TWIN,
        "--lug",
        STUB,
        "--pulls",
        "4",
        "--rank-by",
        "tractive_force_n",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    lugdem(&args, &cache())
}

#[test]
fn twins_share_a_group_and_a_5_mm_stub_is_ranked_below_type_1_with_a_significant_difference() {
    let out = tempfile::tempdir().unwrap();
    let o = sweep_three_lugs(&["--replicates", "4"], out.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.path().join("comparison.csv")).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with(COLUMNS), "{header}");
    assert_eq!(header, lugdem::compare::csv_header().join(","));
    assert_eq!(lines.count(), 3, "{csv}");

    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("comparison.json")).unwrap())
            .unwrap();
    let row = |lug: &str| -> Value {
        json["rows"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["lug"] == lug)
            .unwrap_or_else(|| panic!("no row of {lug}: {json}"))
            .clone()
    };
    let (t1, twin, stub) = (row("type-1"), row("type-1-twin"), row("stub-5mm"));
    for r in [&t1, &twin, &stub] {
        assert_eq!(r["replicates"], 4, "{r}");
        for f in &lugdem::figures::FIGURES {
            assert!(
                r["figures"][f.key].is_object(),
                "the JSON row lacks {}: {r}",
                f.key
            );
        }
    }
    // the twins: the same beds give the same runs, bit for bit
    assert_eq!(t1["group"], twin["group"], "{json}");
    let force = |r: &Value| r["figures"]["tractive_force_n"]["mean"].clone();
    assert_eq!(force(&t1), force(&twin));
    let pair = json["pairs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| {
            p["figure"] == "tractive_force_n"
                && ((p["a"] == "type-1" && p["b"] == "type-1-twin")
                    || (p["b"] == "type-1" && p["a"] == "type-1-twin"))
        })
        .expect("the twins' pair")
        .clone();
    assert_eq!(pair["difference"]["mean"], 0.0, "{pair}");
    assert_eq!(pair["difference"]["significant"], false, "{pair}");
    assert_eq!(pair["difference"]["paired"], true, "{pair}");
    // the stub: below both, significantly, in a group of its own
    let f = |r: &Value| force(r).as_f64().unwrap();
    assert!(f(&stub) < f(&t1), "stub {} vs type-1 {}", f(&stub), f(&t1));
    let d = &stub["difference_from_best"];
    assert_eq!(d["significant"], true, "{stub}");
    assert!(d["mean"].as_f64().unwrap() < 0.0, "{stub}");
    let shares = |a: &str, b: &str| a.chars().any(|c| b.contains(c));
    assert!(
        !shares(
            stub["group"].as_str().unwrap(),
            t1["group"].as_str().unwrap()
        ),
        "{json}"
    );
    assert_eq!(stub["rank"], 3, "{stub}");
    assert_eq!(t1["rank"], 1);
    assert_eq!(twin["rank"], 1);
    // the table and the bars are there too
    let md = std::fs::read_to_string(out.path().join("comparison.md")).unwrap();
    assert!(md.contains("stub-5mm"), "{md}");
    let svg = std::fs::read_to_string(out.path().join("plots/comparison_40N_4N.svg")).unwrap();
    assert!(svg.contains("stub-5mm"), "the bars name the lugs");
}

/// The same three lugs run sequentially (issue 28): `--replicates 3 --until-decided 6` runs every
/// lug on 3 beds, then one bed at a time only for the lugs with an undecided pair. The twins'
/// difference is exactly 0 on every bed, so more beds cannot resolve it: futile at the first look.
/// The stub is told apart from both, but only on all 6 beds (p 8.3e-4 against a level of 2.8e-3:
/// the level spent over four looks is below a fixed 4-bed study's, the price of looking), so every
/// lug runs 6: 18 of 18 planned runs. The files are the sequential ones, not comparison.*, and a
/// plan of 2 first beds is refused before anything runs.
#[test]
fn a_sequential_comparison_finds_the_twins_futile_at_once_and_the_stub_apart_on_six_beds() {
    let out = tempfile::tempdir().unwrap();
    let refused = sweep_three_lugs(&["--replicates", "2", "--until-decided", "6"], out.path());
    assert!(!refused.status.success());
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(
        err.contains("--replicates 2 --until-decided 6") && err.contains("3 ≤ first beds"),
        "{err}"
    );
    assert!(!out.path().join("sweep.csv").exists(), "nothing ran");

    let o = sweep_three_lugs(&["--replicates", "3", "--until-decided", "6"], out.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("18 of 18 planned beds run (100 %)"),
        "{stdout}"
    );
    assert!(!out.path().join("comparison.csv").exists());
    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("sequential.json")).unwrap())
            .unwrap();
    let c = &json["conditions"][0];
    let pairs = c["pairs"].as_array().unwrap();
    let pair = |x: &str, y: &str| {
        pairs
            .iter()
            .find(|p| (p["a"] == x && p["b"] == y) || (p["a"] == y && p["b"] == x))
            .unwrap()
            .clone()
    };
    let twins = pair("type-1", "type-1-twin");
    assert_eq!(twins["decision"], "futile", "{twins}");
    assert_eq!(twins["mean"], 0.0, "{twins}");
    assert_eq!(twins["beds"], 3, "{twins}");
    for other in ["type-1", "type-1-twin"] {
        let p = pair(other, "stub-5mm");
        assert_eq!(p["decision"], "apart", "{p}");
        assert_eq!(p["a"], other, "the stub is the weaker: {p}");
        assert_eq!(p["beds"], 6, "{p}");
        assert!(p["p_value"].as_f64().unwrap() <= p["level"].as_f64().unwrap());
    }
    let looks = c["looks"].as_array().unwrap();
    assert_eq!(looks.len(), 4, "looks at 3, 4, 5 and 6 beds");
    assert_eq!(looks[0]["futile"], 1);
    let lugs = c["lugs"].as_array().unwrap();
    let group = |l: &str| lugs.iter().find(|r| r["lug"] == l).unwrap()["group"].clone();
    assert_eq!(group("type-1"), group("type-1-twin"));
    assert_ne!(group("type-1"), group("stub-5mm"));
    assert!(lugs.iter().all(|l| l["beds"] == 6), "{c}");
    let csv = std::fs::read_to_string(out.path().join("sequential.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 3, "{csv}");
}

/// The sample standard deviation.
fn sd(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
}

/// Over 6 beds, type-1, type-3 and type-4 on quick-linear at 4 N: the scatter of each pair's
/// difference over the beds they share, against the scatter independent beds would give,
/// sqrt(s_a² + s_b²) (var(a − b) = var a + var b − 2 cov(a, b), the covariance being what a shared
/// bed brings). Measured (`cargo test --test integration paired_beds -- --nocapture`): sinkage
/// 0.67 (the bed's surface under the wheel is shared), slip 1.0, thrust 1.07, tractive force 1.14,
/// F/T 1.17 — the forces of a pass are chaotic, and a shared bed does not make two lugs' forces
/// move together. The test holds the sinkage to its gain and the forces to "no gain".
#[test]
fn paired_beds_shrink_the_scatter_of_a_sinkage_difference_but_not_of_a_force_difference() {
    use lugdem::cli::sweep_cmd::{run_study, study_points, Study};
    use lugdem::wheel::spec::{parse, LugSpec};
    let base = parse(r#"{"preset": "quick-linear", "wheel": {"pull_n": 4}}"#).unwrap();
    let lugs = ["type-1", "type-3", "type-4"];
    let points = study_points(&Study {
        base: &base,
        lugs: &lugs.map(|l| LugSpec::Builtin(l.into())),
        loads_n: &[],
        pulls_n: &[4.0],
        replicates: 6,
    })
    .unwrap();
    let runs = run_study(points, &cache()).unwrap();
    let results: Vec<_> = runs
        .outcomes
        .into_iter()
        .map(|o| o.unwrap().result)
        .collect();
    let figure = |lug: usize, f: &dyn Fn(&lugdem::wheel::run::RunResult) -> f64| -> Vec<f64> {
        // lug-major, then by bed: runs 6·lug … 6·lug + 5 are beds 1 … 6
        results[6 * lug..6 * lug + 6].iter().map(f).collect()
    };
    let ratio = |f: &dyn Fn(&lugdem::wheel::run::RunResult) -> f64| -> f64 {
        let mut r: Vec<f64> = [(0, 1), (0, 2), (1, 2)]
            .iter()
            .map(|&(a, b)| {
                let (xa, xb) = (figure(a, f), figure(b, f));
                let d: Vec<f64> = xa.iter().zip(&xb).map(|(x, y)| x - y).collect();
                sd(&d) / (sd(&xa).powi(2) + sd(&xb).powi(2)).sqrt()
            })
            .collect();
        r.sort_by(f64::total_cmp);
        r[1]
    };
    let sinkage = ratio(&|r| r.sinkage_m);
    let slip = ratio(&|r| r.slip);
    let thrust = ratio(&|r| r.lug.thrust_n);
    let force = ratio(&|r| r.lug.tractive_force_n);
    let efficiency = ratio(&|r| r.lug.tractive_efficiency);
    eprintln!(
        "median over 3 pairs of sd(paired difference) / sd(independent beds): sinkage {sinkage:.2}, \
         slip {slip:.2}, thrust {thrust:.2}, tractive force {force:.2}, F/T {efficiency:.2}"
    );
    assert!(sinkage < 0.85, "sinkage: pairing gain {sinkage}");
    for (name, r) in [
        ("thrust", thrust),
        ("tractive force", force),
        ("F/T", efficiency),
    ] {
        assert!(
            (0.8..1.4).contains(&r),
            "{name}: a ratio of {r} would mean the beds now correlate the forces (measured 1.07–1.17)"
        );
    }
}
