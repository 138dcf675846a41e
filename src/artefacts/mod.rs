//! A run's, a sweep's and a diagnosis's artefacts: which files they consist of, rendered by pure
//! functions ([`run_files`], [`result_files`]: the CLI writes them, the queue stores the CSV, the
//! API serves them one by one) and drawn with [`crate::render`]. A run's files:
//!
//! * `result.json`: the numbers (schema `lugdem.run/1`), inputs echoed;
//! * `lug_forces.csv`, `time_series.csv`;
//! * `plots/*.svg`: lug forces against the angle from bottom dead centre (world and wheel frame,
//!   thrust and rolling resistance), slip, sinkage and net traction against time;
//! * `bed_after.svg`: the bed after the pass, discs coloured by displacement, the wheel outline;
//! * `vtk/`: disc and wheel snapshots (.vtp) with `discs.pvd` and `wheel.pvd` time series for
//!   ParaView: the bed before and after the pass, and every `run.snapshot_interval_s` between.

pub mod comparison;
pub mod csv;
pub mod design_report;
pub mod diagnosis;
pub mod next_tests;
pub mod optimise;
pub mod over_range;
pub mod plots;
pub mod sequential;
pub mod snapshots;
pub mod soiltest;
pub mod soiltest_page;
pub mod soiltest_verdict;
pub mod sweep;

use std::path::Path;

use anyhow::{Context, Result};

use crate::wheel::run::{RunOutput, RunResult};

/// Every file of a run, as (path relative to the run's directory, content): what [`write_run`]
/// writes. Pure, so the CLI, the queue and the API render a run's artefacts the same way.
pub fn run_files(out: &RunOutput) -> Result<Vec<(String, String)>> {
    let mut files = result_files(&out.result, out.shape.lug.name())?;
    files.push(("bed_after.svg".into(), snapshots::bed_after_svg(out)?));
    for (name, text) in snapshots::vtk_files(out) {
        files.push((format!("vtk/{name}"), text));
    }
    Ok(files)
}

/// The files that need nothing but a run's numbers (a stored result has them all): result.json,
/// the CSV exports and the plots.
pub fn result_files(r: &RunResult, lug: &str) -> Result<Vec<(String, String)>> {
    let mut files = vec![
        ("result.json".to_string(), serde_json::to_string_pretty(r)?),
        ("lug_forces.csv".to_string(), csv::lug_forces_csv(r)),
        ("time_series.csv".to_string(), csv::time_series_csv(r)),
    ];
    for (stem, svg) in plots::result_plots(r, lug) {
        files.push((format!("plots/{stem}.svg"), svg));
    }
    Ok(files)
}

/// Writes every file of `out` into `dir` (created if needed).
pub fn write_run(out: &RunOutput, dir: &Path) -> Result<()> {
    write_files(dir, run_files(out)?)
}

/// Writes (name, text) files under `dir`, creating the folders they name.
pub fn write_files(dir: &Path, files: Vec<(String, String)>) -> Result<()> {
    for (name, text) in files {
        let p = dir.join(&name);
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent)
                .with_context(|| format!("creating {}", parent.display()))?;
        }
        std::fs::write(&p, text).with_context(|| format!("writing {}", p.display()))?;
    }
    Ok(())
}

/// A stored result to render in tests: the recorded quick-linear pass of the golden test.
#[cfg(test)]
pub(crate) fn recorded_result() -> RunResult {
    let json = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/fixtures/golden/quick-linear.result.json"
    ))
    .expect("the golden fixture is in the repository");
    serde_json::from_str(&json).expect("the golden fixture is a result.json")
}
