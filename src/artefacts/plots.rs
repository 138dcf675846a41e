//! The SVG plots of a run.

use anyhow::Result;

use crate::render::{line_chart_svg, Chart, Series};
use crate::wheel::measure::LugForceBin;
use crate::wheel::run::{RunOutput, RunResult, Sample};

fn series(name: &str, points: Vec<(f64, f64)>) -> Series {
    Series {
        name: name.into(),
        points,
    }
}

/// The stems of a run's plots, in the order they are drawn (`plots/<stem>.svg`).
pub const PLOTS: [&str; 6] = [
    "lug_forces_world",
    "lug_forces_wheel",
    "lug_thrust",
    "slip",
    "sinkage",
    "forces",
];

/// (file stem, SVG) for every plot of a run.
pub fn run_plots(out: &RunOutput) -> Result<Vec<(String, String)>> {
    result_plots(&out.result, out.shape.lug.name())
}

/// The plots of a stored result (they need nothing but the numbers). A plot without data (a lug
/// that never touched the soil, say) is left out rather than failing the others.
pub fn result_plots(r: &RunResult, lug: &str) -> Result<Vec<(String, String)>> {
    let mut plots = Vec::new();
    for stem in PLOTS {
        if let Some(svg) = result_plot(r, lug, stem)? {
            plots.push((stem.to_string(), svg));
        }
    }
    Ok(plots)
}

/// One plot of a stored result by its stem (see [`PLOTS`]), drawn alone: `None` for an unknown
/// stem or a plot without data.
pub fn result_plot(r: &RunResult, lug: &str, stem: &str) -> Result<Option<String>> {
    let Some((what, x_label, y_label, series)) = plot_data(r, stem) else {
        return Ok(None);
    };
    let title = format!("{what} — lug {lug}, {}", r.inputs.preset);
    match line_chart_svg(&Chart {
        title: &title,
        x_label,
        y_label,
        series: &series,
    }) {
        Ok(svg) => Ok(Some(svg)),
        Err(crate::render::ReportError::NoData(_)) => Ok(None),
        Err(e) => Err(e.into()),
    }
}

/// The title, axis labels and series of plot `stem`.
fn plot_data(
    r: &RunResult,
    stem: &str,
) -> Option<(&'static str, &'static str, &'static str, Vec<Series>)> {
    let by_angle = |f: fn(&LugForceBin) -> f64| -> Vec<(f64, f64)> {
        r.lug_forces
            .iter()
            .filter(|b| b.samples > 0)
            .map(|b| (b.angle_deg, f(b)))
            .collect()
    };
    let by_time = |f: fn(&Sample) -> f64| -> Vec<(f64, f64)> {
        r.time_series.iter().map(|s| (s.time_s, f(s))).collect()
    };
    const ANGLE: &str = "angle from bottom dead centre (°, entry side +)";
    Some(match stem {
        "lug_forces_world" => (
            "Reaction on a single lug",
            ANGLE,
            "force (N)",
            vec![
                series("horizontal (forward +)", by_angle(|b| b.horizontal_n)),
                series("vertical (up +)", by_angle(|b| b.vertical_n)),
            ],
        ),
        "lug_forces_wheel" => (
            "Reaction on a single lug, wheel frame",
            ANGLE,
            "force (N)",
            vec![
                series("radial (outward +)", by_angle(|b| b.radial_n)),
                series("tangential (rotation +)", by_angle(|b| b.tangential_n)),
            ],
        ),
        "lug_thrust" => (
            "Thrust and rolling resistance of a single lug",
            ANGLE,
            "force (N)",
            vec![
                series("thrust T", by_angle(|b| b.thrust_n)),
                series("rolling resistance R", by_angle(|b| b.rolling_resistance_n)),
            ],
        ),
        "slip" => (
            "Slip",
            "time (s)",
            "slip",
            vec![series("slip", by_time(|s| s.slip))],
        ),
        "sinkage" => (
            "Sinkage",
            "time (s)",
            "sinkage (m)",
            vec![series("sinkage", by_time(|s| s.sinkage_m))],
        ),
        "forces" => (
            "Soil force on the wheel",
            "time (s)",
            "force (N)",
            vec![
                series("net traction", by_time(|s| s.net_traction_n)),
                series("vertical", by_time(|s| s.vertical_n)),
            ],
        ),
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_plot_is_drawn_alone_by_its_stem_and_an_unknown_stem_is_none() {
        let r = crate::artefacts::recorded_result();
        let all = result_plots(&r, "type-1").unwrap();
        assert_eq!(
            all.iter().map(|(s, _)| s.as_str()).collect::<Vec<_>>(),
            PLOTS
        );
        for (stem, svg) in &all {
            assert_eq!(result_plot(&r, "type-1", stem).unwrap().as_ref(), Some(svg));
        }
        assert_eq!(result_plot(&r, "type-1", "nonsense").unwrap(), None);
    }
}
