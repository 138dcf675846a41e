//! The redesign's guard: one short pass of every preset gives the same `result.json` as the one
//! recorded before the redesign (`tests/fixtures/golden/`), number for number. Only the wall time
//! may differ, and fields added since (new measurements) may appear.
//!
//! The fixtures were written by `lugdem run '{"preset": P, "run": {"duration_s": D}}'` with D = 0.3 s
//! for the quick presets and 0.1 s for the seed-scale ones. A change that alters the physics on
//! purpose regenerates them with that command and says so in its commit; a refactoring never does.

use std::path::Path;

use serde_json::Value;

use crate::helpers::lugdem;

/// Relative tolerance of a number (round-off of a reordered sum at most; a changed law or
/// integration step moves these figures by far more).
const REL_TOL: f64 = 1e-9;

fn compare(path: &str, want: &Value, got: &Value, diffs: &mut Vec<String>) {
    match (want, got) {
        (Value::Object(w), Value::Object(g)) => {
            // every recorded field must be there with its value; fields added since (new
            // measurements) are allowed
            for (k, a) in w {
                let sub = format!("{path}.{k}");
                if sub == ".performance.wall_s" {
                    continue;
                }
                match g.get(k) {
                    Some(b) => compare(&sub, a, b, diffs),
                    None => diffs.push(format!("{sub}: missing")),
                }
            }
        }
        (Value::Array(w), Value::Array(g)) => {
            if w.len() != g.len() {
                diffs.push(format!("{path}: {} items vs {}", w.len(), g.len()));
                return;
            }
            for (i, (a, b)) in w.iter().zip(g).enumerate() {
                compare(&format!("{path}[{i}]"), a, b, diffs);
            }
        }
        (Value::Number(a), Value::Number(b)) => {
            let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
            if (a - b).abs() > REL_TOL * a.abs().max(b.abs()).max(1e-300) && a != b {
                diffs.push(format!("{path}: {a} vs {b}"));
            }
        }
        (a, b) if a != b => diffs.push(format!("{path}: {a} vs {b}")),
        _ => {}
    }
}

fn same_result_as_before_the_redesign(preset: &str, duration_s: f64) {
    let out = tempfile::tempdir().unwrap();
    let spec = format!(r#"{{"preset": "{preset}", "run": {{"duration_s": {duration_s}}}}}"#);
    // settled beds kept between runs (a seed-scale bed takes a while to settle)
    let cache = Path::new(env!("CARGO_TARGET_TMPDIR")).join("golden-beds");
    let run = lugdem(
        &["run", &spec, "--out", out.path().to_str().unwrap()],
        &cache,
    );
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let read =
        |p: &Path| -> Value { serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap() };
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/golden");
    let want = read(&fixtures.join(format!("{preset}.result.json")));
    let got = read(&out.path().join("result.json"));
    let mut diffs = Vec::new();
    compare("", &want, &got, &mut diffs);
    assert!(
        diffs.is_empty(),
        "{preset}: {} numbers differ from the recorded result, first: {:#?}",
        diffs.len(),
        &diffs[..diffs.len().min(10)]
    );
}

macro_rules! golden {
    ($($name:ident: $preset:literal, $duration:literal;)*) => {$(
        #[test]
        fn $name() {
            same_result_as_before_the_redesign($preset, $duration);
        }
    )*};
}

golden! {
    quick_preliminary_result_is_unchanged: "quick-preliminary", 0.3;
    quick_standard_result_is_unchanged: "quick-standard", 0.3;
    quick_exponential_result_is_unchanged: "quick-exponential", 0.3;
    quick_linear_result_is_unchanged: "quick-linear", 0.3;
    seed_preliminary_result_is_unchanged: "seed-preliminary", 0.1;
    seed_standard_result_is_unchanged: "seed-standard", 0.1;
    seed_exponential_result_is_unchanged: "seed-exponential", 0.1;
    seed_linear_result_is_unchanged: "seed-linear", 0.1;
}
