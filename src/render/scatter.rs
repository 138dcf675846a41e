//! A scatter chart: groups of points, one colour and marker size each, no lines — the
//! optimisation report's objective against each parameter and its Pareto front. Same size, fonts,
//! wrapped title, legend under the plot and axis rules as [`super::plot`].

use plotters::prelude::*;

pub use super::plot::XTicks;
use super::plot::{
    frame, framed_ticks, min_max, padded_range, plot_err, LegendItem, Swatch, PALETTE, SIZE_PX,
};
use super::ReportError;

/// One group of points of [`scatter_svg`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PointGroup {
    /// Legend name.
    pub name: String,
    /// The points; non-finite ones are skipped.
    pub points: Vec<(f64, f64)>,
    /// Marker radius (px).
    pub size: u32,
    /// Joins the points in the order given (a front), as well as marking them.
    pub joined: bool,
}

/// Draws the groups as a [`SIZE_PX`] SVG scatter chart with a legend under the plot.
///
/// # Errors
/// [`ReportError::NoData`] without a finite point, [`ReportError::InvalidInput`] for a range
/// that overflows, [`ReportError::Plot`] if the backend fails.
pub fn scatter_svg(
    title: &str,
    x_label: &str,
    y_label: &str,
    groups: &[PointGroup],
) -> Result<String, ReportError> {
    scatter_svg_ticks(title, x_label, y_label, groups, XTicks::Real)
}

/// [`scatter_svg`] with a choice of x ticks: [`XTicks::Whole`] for an axis that counts (lugs).
///
/// # Errors
/// As [`scatter_svg`].
pub fn scatter_svg_ticks(
    title: &str,
    x_label: &str,
    y_label: &str,
    groups: &[PointGroup],
    x_ticks: XTicks,
) -> Result<String, ReportError> {
    let finite = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let all = groups.iter().flat_map(|g| g.points.iter().filter(finite));
    let (Some(xs), Some(ys)) = (min_max(all.clone().map(|p| p.0)), min_max(all.map(|p| p.1)))
    else {
        return Err(ReportError::NoData(format!(
            "scatter chart '{title}' has no finite points"
        )));
    };
    let x_range = padded_range(xs, 0.0, "x")?;
    let y_range = padded_range(ys, 0.0, "y")?;
    let legend: Vec<LegendItem> = groups
        .iter()
        .enumerate()
        .map(|(i, g)| LegendItem {
            name: g.name.clone(),
            colour: PALETTE[i % PALETTE.len()],
            swatch: Swatch::Dot(g.size.max(1)),
        })
        .collect();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE_PX).into_drawing_area();
        let area = frame(&root, title, &legend)?;
        let mut cc = framed_ticks(&area, (x_label, y_label), x_range, y_range, x_ticks)?;
        for (i, g) in groups.iter().enumerate() {
            let colour = PALETTE[i % PALETTE.len()];
            let pts: Vec<(f64, f64)> = g.points.iter().filter(finite).copied().collect();
            if g.joined {
                cc.draw_series(LineSeries::new(pts.clone(), colour.stroke_width(1)))
                    .map_err(plot_err)?;
            }
            let size = g.size.max(1);
            cc.draw_series(
                pts.iter()
                    .map(|&p| Circle::new(p, size, colour.mix(0.8).filled())),
            )
            .map_err(plot_err)?;
        }
        root.present().map_err(plot_err)?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scatter_draws_one_circle_per_finite_point_and_refuses_no_data() {
        let g = PointGroup {
            name: "candidates".into(),
            points: vec![(1.0, 2.0), (2.0, 3.0), (f64::NAN, 1.0)],
            size: 4,
            joined: false,
        };
        let svg = scatter_svg("t", "x (m)", "y", &[g]).unwrap();
        assert!(svg.starts_with("<svg"));
        // two data points and one legend marker
        assert_eq!(svg.matches("<circle").count(), 3);
        let empty = PointGroup::default();
        assert!(matches!(
            scatter_svg("t", "x", "y", &[empty]),
            Err(ReportError::NoData(_))
        ));
    }

    /// A lug count is a whole number: its axis labels 16, 17, 18 and never 16.5.
    #[test]
    fn a_count_axis_labels_whole_ticks_only() {
        let g = PointGroup {
            name: "candidates".into(),
            points: vec![(16.0, 0.4), (17.0, 0.5), (18.0, 0.45)],
            size: 4,
            joined: false,
        };
        let real = scatter_svg("t", "lug count", "y", std::slice::from_ref(&g)).unwrap();
        // the x ticks: the y values are all below 1
        let ticks = |svg: &str| -> Vec<String> {
            svg.split("</text>")
                .filter_map(|t| t.rsplit('>').next())
                .filter(|t| t.trim().parse::<f64>().is_ok_and(|v| v >= 10.0))
                .map(|t| t.trim().to_string())
                .collect()
        };
        assert!(
            ticks(&real).iter().any(|t| t.contains('.')),
            "plotters' own ticks carry decimals: {:?}",
            ticks(&real)
        );
        let whole = scatter_svg_ticks("t", "lug count", "y", &[g], XTicks::Whole).unwrap();
        let got = ticks(&whole);
        for t in ["16", "17", "18"] {
            assert!(got.iter().any(|g| g == t), "tick {t} missing: {got:?}");
        }
        assert!(got.iter().all(|t| !t.contains('.')), "{got:?}");
    }
}
