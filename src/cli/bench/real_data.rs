//! `lugdem bench --scenario real-data`: every data set under `tests/fixtures/real/` (or
//! `--cases` of them) predicted from its rig and soil, with the two-step protocol when the set
//! names a parameter to fit. One JSON line per set:
//!
//! * the drawbar-pull and sinkage errors of each wheel (median absolute and relative), before and
//!   after the smooth-wheel calibration;
//! * the share of measured points inside the 95 % prediction interval, per wheel;
//! * the grouser-to-smooth drawbar-pull ratio predicted against measured at every slip, and
//!   whether the grousers' gain in drawbar pull and sinkage has the right sign and is within a
//!   factor of 1.5 at every slip;
//! * the wall time, with the passes run and those served from the pass cache
//!   ([`crate::cli::pass_cache`]: a set predicted before costs nothing the second time); and the targets of issue 24: a lugged-wheel median drawbar-pull error after
//!   the calibration below Bekker–Wong's ~24 %, the lugged intervals covering ≥ 80 % of its
//!   points, the gains right.
//!
//! A set without a rig.json, or whose rig is refused or lacks its soil file, gives a line saying
//! why it was not run.
//!
//! A set is a folder with `rig.json` (its soil inline or as a file beside it), `data.csv` (the
//! format of [`crate::rig::data`]), `set.json` (`{"synthetic": bool, "source": "…", "fit":
//! "path=v1,…", "beds": 3}`) and a README giving where each number comes from. A synthetic set
//! (made by the model from a known soil) says so in its line.

use std::path::Path;
use std::time::Instant;

use anyhow::{anyhow, Context, Result};
use serde::Deserialize;
use serde_json::{json, Value};

use crate::cli::rig_cmd::{predict_rig, read_rig, DemRig};
use crate::rig::data::MeasuredSet;
use crate::rig::report::{Report, BEKKER_WONG_MEDIAN_DP_ERROR};
use crate::rig::scenario::WheelKind;

/// Where the sets are.
pub const FIXTURES: &str = "tests/fixtures/real";

/// The factor within which the grousers' predicted gain must be the measured one.
pub const GAIN_FACTOR: f64 = 1.5;

/// Lugged-wheel coverage the issue asks of the 95 % intervals.
pub const COVERAGE_TARGET: f64 = 0.8;

/// A set's `set.json`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SetFile {
    synthetic: bool,
    source: String,
    #[serde(default)]
    fit: Option<String>,
    #[serde(default = "default_beds")]
    beds: usize,
}

fn default_beds() -> usize {
    3
}

/// Runs every set (or the named ones), one JSON line each.
pub fn real_data(cases: &[String], cache: &Path) -> Result<Vec<Value>> {
    let mut names: Vec<String> = std::fs::read_dir(FIXTURES)
        .with_context(|| format!("reading {FIXTURES}"))?
        .filter_map(|e| e.ok())
        .filter(|e| e.path().join("data.csv").exists())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| cases.is_empty() || cases.contains(n))
        .collect();
    names.sort();
    if names.is_empty() {
        return Err(anyhow!("no data set under {FIXTURES} matches {cases:?}"));
    }
    names.iter().map(|n| one(n, cache)).collect()
}

fn one(name: &str, cache: &Path) -> Result<Value> {
    let dir = Path::new(FIXTURES).join(name);
    let data = MeasuredSet::from_csv(&std::fs::read_to_string(dir.join("data.csv"))?)
        .map_err(|e| anyhow!("in {}/data.csv: {e}", dir.display()))?;
    let not_run = |why: String| {
        json!({"scenario": "real-data", "set": name, "points": data.points.len(),
               "wheels": crate::cli::rig_cmd::wheels(&data), "not_run": why})
    };
    if !dir.join("rig.json").exists() {
        return Ok(not_run(
            "no rig.json: the source lacks what a rig needs (its README says what)".into(),
        ));
    }
    let set: SetFile = serde_json::from_str(&std::fs::read_to_string(dir.join("set.json"))?)
        .with_context(|| format!("in {}/set.json", dir.display()))?;
    let rig = match read_rig(&dir.join("rig.json")) {
        Ok(r) => r,
        Err(e) => return Ok(not_run(format!("{e:#}"))),
    };
    if let Err(e) = crate::rig::RigSlice::new(&rig) {
        return Ok(not_run(format!("refused: {e}")));
    }
    let sim = DemRig::new(cache);
    let started = Instant::now();
    let outcome = predict_rig(&rig, Some(&data), set.fit.as_deref(), set.beds, &[], &sim)?;
    let wall_s = started.elapsed().as_secs_f64();
    let after = outcome
        .report
        .as_ref()
        .expect("a prediction against data has a report");
    let before = outcome.two_step.as_ref().map(|t| &t.before);
    let gains = gains(&outcome.predicted, &data);
    let lugged_dp = after.drawbar_pull[1].map(|e| e.median_rel);
    let lugged_cover = after.drawbar_pull[1].map(|e| e.covered);
    Ok(json!({
        "scenario": "real-data",
        "set": name,
        "synthetic": set.synthetic,
        "source": set.source,
        "beds": set.beds,
        "points": data.points.len(),
        "fit": outcome.two_step.as_ref().map(|t| json!({"path": t.search.path, "values": t.search.values, "scores": t.scores, "best": t.best})),
        "before": before.map(summary),
        "after": summary(after),
        "ratios": after.ratios,
        "gains": gains.0,
        "gains_right": gains.1,
        "bekker_wong_median_dp_error": BEKKER_WONG_MEDIAN_DP_ERROR,
        "targets": {
            "lugged_dp_error_below_bekker_wong": lugged_dp.map(|e| e < BEKKER_WONG_MEDIAN_DP_ERROR[0]),
            "lugged_coverage_at_least_80pc": lugged_cover.map(|c| c >= COVERAGE_TARGET),
            "gains_right_sign_within_1_5": gains.1,
        },
        "wall_s": wall_s,
        "passes_run": sim.counts().0,
        "passes_from_cache": sim.counts().1,
    }))
}

/// The errors and coverage of a report, by wheel.
fn summary(r: &Report) -> Value {
    let wheel = |i: usize| {
        json!({
            "drawbar_pull": r.drawbar_pull[i],
            "sinkage": r.sinkage[i],
            "torque": r.torque[i],
        })
    };
    json!({"smooth": wheel(0), "lugged": wheel(1)})
}

/// The grousers' gain (lugged − smooth) in drawbar pull and sinkage at every slip both wheels
/// were measured at, predicted against measured, and whether every one has the measured sign and
/// lies within [`GAIN_FACTOR`] of it.
fn gains(predicted: &[crate::rig::predict::Predicted], data: &MeasuredSet) -> (Vec<Value>, bool) {
    let mut rows = Vec::new();
    let mut right = true;
    for slip in data.slips() {
        let m = |w| data.points.iter().find(|p| p.wheel == w && p.slip == slip);
        let p = |w| {
            predicted
                .iter()
                .find(|p| p.wheel == w && p.prescribed_slip() == Some(slip))
        };
        let (Some(ml), Some(ms), Some(pl), Some(ps)) = (
            m(WheelKind::Lugged),
            m(WheelKind::Smooth),
            p(WheelKind::Lugged),
            p(WheelKind::Smooth),
        ) else {
            continue;
        };
        let ok = |pred: f64, meas: f64| {
            pred.signum() == meas.signum()
                && meas != 0.0
                && (pred / meas) <= GAIN_FACTOR
                && (pred / meas) >= 1.0 / GAIN_FACTOR
        };
        let dp = (
            pl.drawbar_pull_n.mean - ps.drawbar_pull_n.mean,
            ml.drawbar_pull_n - ms.drawbar_pull_n,
        );
        let mut row_ok = ok(dp.0, dp.1);
        let z = match (ml.sinkage_m, ms.sinkage_m) {
            (Some(a), Some(b)) => {
                let z = (pl.sinkage_m.mean - ps.sinkage_m.mean, a - b);
                row_ok &= ok(z.0, z.1);
                Some(z)
            }
            _ => None,
        };
        right &= row_ok;
        rows.push(json!({
            "slip": slip,
            "drawbar_pull_gain_n": {"predicted": dp.0, "measured": dp.1},
            "sinkage_gain_m": z.map(|z| json!({"predicted": z.0, "measured": z.1})),
            "right": row_ok,
        }));
    }
    let any = !rows.is_empty();
    (rows, right && any)
}
