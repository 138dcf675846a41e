//! Writing a run's results to a directory:
//!
//! * `result.json`: the numbers (schema `lugdem.run/1`), inputs echoed;
//! * `lug_forces.csv`, `time_series.csv`;
//! * `plots/*.svg`: lug forces against the angle from bottom dead centre (world and wheel frame,
//!   thrust and rolling resistance), slip, sinkage and net traction against time;
//! * `bed_after.svg`: the bed after the pass, discs coloured by displacement, the wheel outline;
//! * `vtk/`: disc and wheel snapshots (.vtp) with `discs.pvd` and `wheel.pvd` time series for
//!   ParaView: the bed before and after the pass, and every `run.snapshot_interval_s` between.

pub mod csv;
pub mod diagnosis;
pub mod plots;
pub mod snapshots;
pub mod sweep;

use std::path::Path;

use anyhow::{Context, Result};

use crate::wheel::run::RunOutput;

/// Writes every output file of `out` into `dir` (created if needed).
pub fn write_run(out: &RunOutput, dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir.join("plots"))
        .with_context(|| format!("creating {}", dir.display()))?;
    std::fs::create_dir_all(dir.join("vtk"))
        .with_context(|| format!("creating {}", dir.display()))?;
    let write = |name: &str, text: String| {
        let p = dir.join(name);
        std::fs::write(&p, text).with_context(|| format!("writing {}", p.display()))
    };
    write("result.json", serde_json::to_string_pretty(&out.result)?)?;
    write("lug_forces.csv", csv::lug_forces_csv(out))?;
    write("time_series.csv", csv::time_series_csv(out))?;
    for (name, svg) in plots::run_plots(out)? {
        write(&format!("plots/{name}.svg"), svg)?;
    }
    write("bed_after.svg", snapshots::bed_after_svg(out)?)?;
    for (name, text) in snapshots::vtk_files(out) {
        write(&format!("vtk/{name}"), text)?;
    }
    Ok(())
}
