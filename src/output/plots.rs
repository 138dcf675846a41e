//! The SVG plots of a run.

use anyhow::Result;

use crate::report::{line_chart_svg, Chart, Series};
use crate::wheel::run::{RunOutput, RunResult};

fn series(name: &str, points: Vec<(f64, f64)>) -> Series {
    Series {
        name: name.into(),
        points,
    }
}

/// (file stem, SVG) for every plot of a run.
pub fn run_plots(out: &RunOutput) -> Result<Vec<(String, String)>> {
    result_plots(&out.result, out.shape.lug.name())
}

/// The plots of a stored result (they need nothing but the numbers).
pub fn result_plots(r: &RunResult, lug: &str) -> Result<Vec<(String, String)>> {
    let bins = &r.lug_forces;
    let by_angle = |f: &dyn Fn(&crate::wheel::measure::LugForceBin) -> f64| -> Vec<(f64, f64)> {
        bins.iter()
            .filter(|b| b.samples > 0)
            .map(|b| (b.angle_deg, f(b)))
            .collect()
    };
    let ts = &r.time_series;
    let by_time = |f: &dyn Fn(&crate::wheel::run::Sample) -> f64| -> Vec<(f64, f64)> {
        ts.iter().map(|s| (s.time_s, f(s))).collect()
    };
    let title = |what: &str| format!("{what} — lug {lug}, {}", r.inputs.preset);
    let mut plots = Vec::new();
    let mut chart = |stem: &str, t: String, x: &str, y: &str, s: Vec<Series>| -> Result<()> {
        let svg = line_chart_svg(&Chart {
            title: &t,
            x_label: x,
            y_label: y,
            series: &s,
        });
        // an empty distribution (a lug that never touched) is reported, not fatal
        match svg {
            Ok(svg) => plots.push((stem.to_string(), svg)),
            Err(crate::report::ReportError::NoData(_)) => {}
            Err(e) => return Err(e.into()),
        }
        Ok(())
    };
    let angle = "angle from bottom dead centre (°, entry side +)";
    chart(
        "lug_forces_world",
        title("Reaction on a single lug"),
        angle,
        "force (N)",
        vec![
            series("horizontal (forward +)", by_angle(&|b| b.horizontal_n)),
            series("vertical (up +)", by_angle(&|b| b.vertical_n)),
        ],
    )?;
    chart(
        "lug_forces_wheel",
        title("Reaction on a single lug, wheel frame"),
        angle,
        "force (N)",
        vec![
            series("radial (outward +)", by_angle(&|b| b.radial_n)),
            series("tangential (rotation +)", by_angle(&|b| b.tangential_n)),
        ],
    )?;
    chart(
        "lug_thrust",
        title("Thrust and rolling resistance of a single lug"),
        angle,
        "force (N)",
        vec![
            series("thrust T", by_angle(&|b| b.thrust_n)),
            series(
                "rolling resistance R",
                by_angle(&|b| b.rolling_resistance_n),
            ),
        ],
    )?;
    chart(
        "slip",
        title("Slip"),
        "time (s)",
        "slip",
        vec![series("slip", by_time(&|s| s.slip))],
    )?;
    chart(
        "sinkage",
        title("Sinkage"),
        "time (s)",
        "sinkage (m)",
        vec![series("sinkage", by_time(&|s| s.sinkage_m))],
    )?;
    chart(
        "forces",
        title("Soil force on the wheel"),
        "time (s)",
        "force (N)",
        vec![
            series("net traction", by_time(&|s| s.net_traction_n)),
            series("vertical", by_time(&|s| s.vertical_n)),
        ],
    )?;
    Ok(plots)
}
