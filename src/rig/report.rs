//! Measured against predicted: per point the error and whether the 95 % prediction interval
//! covers it, per wheel and figure the median absolute and relative errors and the share of
//! points covered, the grouser-to-smooth drawbar-pull ratio predicted against measured at every
//! slip both wheels have, and the plots of drawbar pull and sinkage against slip (bands as error
//! bars, measured points beside them).
//!
//! With e_i = predicted − measured at point i: median |e_i| (the figure's unit) and median
//! |e_i|/|measured_i| over the points with a non-zero measurement. The yardstick is Bekker–Wong
//! terramechanics, which misses drawbar pull on such data by a median of about 24–27 %
//! ([`BEKKER_WONG_MEDIAN_DP_ERROR`], the figure for published single-wheel sets).

use serde::{Deserialize, Serialize};

use crate::render::plot::{line_chart_svg, Chart, Series};

use super::data::{MeasuredPoint, MeasuredSet};
use super::predict::{Band, Predicted};
use super::scenario::WheelKind;

/// The median relative drawbar-pull error of Bekker–Wong terramechanics on published
/// single-wheel data, the range the issue quotes (24–27 %).
pub const BEKKER_WONG_MEDIAN_DP_ERROR: [f64; 2] = [0.24, 0.27];

/// One measured point against its prediction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// The wheel.
    pub wheel: WheelKind,
    /// The slip.
    pub slip: f64,
    /// Measured drawbar pull (N).
    pub measured_drawbar_pull_n: f64,
    /// Predicted drawbar pull (N) and its interval.
    pub predicted_drawbar_pull_n: Band,
    /// Measured sinkage (m).
    pub measured_sinkage_m: Option<f64>,
    /// Predicted sinkage (m).
    pub predicted_sinkage_m: Band,
    /// Measured torque (N·m).
    pub measured_torque_nm: Option<f64>,
    /// Predicted torque (N·m).
    pub predicted_torque_nm: Band,
}

/// The errors of one figure over one wheel's points.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Errors {
    /// Points compared.
    pub n: usize,
    /// Median absolute error (the figure's unit).
    pub median_abs: f64,
    /// Median relative error (a fraction).
    pub median_rel: f64,
    /// Share of the points inside the 95 % prediction interval.
    pub covered: f64,
}

impl Errors {
    /// The errors of `(measured, band)` pairs.
    pub fn of(pairs: &[(f64, Band)]) -> Errors {
        let abs: Vec<f64> = pairs.iter().map(|(m, b)| (b.mean - m).abs()).collect();
        let rel: Vec<f64> = pairs
            .iter()
            .filter(|(m, _)| *m != 0.0)
            .map(|(m, b)| ((b.mean - m) / m).abs())
            .collect();
        let covered = pairs.iter().filter(|(m, b)| b.covers(*m)).count();
        Errors {
            n: pairs.len(),
            median_abs: median(&abs),
            median_rel: median(&rel),
            covered: if pairs.is_empty() {
                f64::NAN
            } else {
                covered as f64 / pairs.len() as f64
            },
        }
    }
}

/// The grouser-to-smooth drawbar-pull ratio at one slip.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Ratio {
    /// The slip.
    pub slip: f64,
    /// Lugged over smooth, predicted.
    pub predicted: f64,
    /// Lugged over smooth, measured.
    pub measured: f64,
}

/// A prediction against a data set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// Every measured point with its prediction.
    pub rows: Vec<Row>,
    /// Drawbar-pull errors of the smooth and the lugged wheel (None without points).
    pub drawbar_pull: [Option<Errors>; 2],
    /// Sinkage errors of the smooth and the lugged wheel.
    pub sinkage: [Option<Errors>; 2],
    /// Torque errors of the smooth and the lugged wheel.
    pub torque: [Option<Errors>; 2],
    /// The grouser-to-smooth ratios.
    pub ratios: Vec<Ratio>,
}

/// Compares `predicted` with `measured`, point by point at equal slips.
pub fn compare(predicted: &[Predicted], measured: &MeasuredSet) -> Report {
    let find = |w: WheelKind, slip: f64| {
        predicted
            .iter()
            .find(|p| p.wheel == w && p.prescribed_slip() == Some(slip))
    };
    let rows: Vec<Row> = measured
        .points
        .iter()
        .filter_map(|m: &MeasuredPoint| {
            let p = find(m.wheel, m.slip)?;
            Some(Row {
                wheel: m.wheel,
                slip: m.slip,
                measured_drawbar_pull_n: m.drawbar_pull_n,
                predicted_drawbar_pull_n: p.drawbar_pull_n,
                measured_sinkage_m: m.sinkage_m,
                predicted_sinkage_m: p.sinkage_m,
                measured_torque_nm: m.torque_nm,
                predicted_torque_nm: p.torque_nm,
            })
        })
        .collect();
    let errors = |w: WheelKind, f: &dyn Fn(&Row) -> Option<(f64, Band)>| {
        let pairs: Vec<(f64, Band)> = rows.iter().filter(|r| r.wheel == w).filter_map(f).collect();
        (!pairs.is_empty()).then(|| Errors::of(&pairs))
    };
    let both = |f: &dyn Fn(&Row) -> Option<(f64, Band)>| {
        [errors(WheelKind::Smooth, f), errors(WheelKind::Lugged, f)]
    };
    let mut ratios = Vec::new();
    for slip in measured.slips() {
        let m = |w| {
            measured
                .points
                .iter()
                .find(|p| p.wheel == w && p.slip == slip)
                .map(|p| p.drawbar_pull_n)
        };
        let p = |w| find(w, slip).map(|p| p.drawbar_pull_n.mean);
        if let (Some(ml), Some(ms), Some(pl), Some(ps)) = (
            m(WheelKind::Lugged),
            m(WheelKind::Smooth),
            p(WheelKind::Lugged),
            p(WheelKind::Smooth),
        ) {
            ratios.push(Ratio {
                slip,
                predicted: pl / ps,
                measured: ml / ms,
            });
        }
    }
    Report {
        drawbar_pull: both(&|r| Some((r.measured_drawbar_pull_n, r.predicted_drawbar_pull_n))),
        sinkage: both(&|r| r.measured_sinkage_m.map(|m| (m, r.predicted_sinkage_m))),
        torque: both(&|r| r.measured_torque_nm.map(|m| (m, r.predicted_torque_nm))),
        ratios,
        rows,
    }
}

impl Report {
    /// The report as lines for people, the answer first.
    pub fn lines(&self) -> Vec<String> {
        let mut out = Vec::new();
        let names = ["smooth", "lugged"];
        for (what, unit, scale, errs) in [
            ("drawbar pull", "N", 1.0, &self.drawbar_pull),
            ("sinkage", "mm", 1e3, &self.sinkage),
            ("torque", "N·m", 1.0, &self.torque),
        ] {
            for (name, e) in names.iter().zip(errs.iter()) {
                if let Some(e) = e {
                    out.push(format!(
                        "{name} wheel, {what}: median error {:.3} {unit} ({:.0} %), {:.0} % of {} \
                         points inside the 95 % prediction interval",
                        e.median_abs * scale,
                        100.0 * e.median_rel,
                        100.0 * e.covered,
                        e.n
                    ));
                }
            }
        }
        for r in &self.ratios {
            out.push(format!(
                "slip {}: grouser-to-smooth drawbar pull {:.2} predicted, {:.2} measured",
                r.slip, r.predicted, r.measured
            ));
        }
        out.push(format!(
            "yardstick: Bekker–Wong misses drawbar pull on such data by a median of about {:.0}–{:.0} %",
            100.0 * BEKKER_WONG_MEDIAN_DP_ERROR[0],
            100.0 * BEKKER_WONG_MEDIAN_DP_ERROR[1]
        ));
        out
    }

    /// `comparison.csv`: one row per measured point.
    pub fn csv(&self) -> String {
        let mut s = String::from(
            "wheel,slip,measured_drawbar_pull_n,predicted_drawbar_pull_n,drawbar_pull_pi95_n,\
             measured_sinkage_m,predicted_sinkage_m,sinkage_pi95_m,measured_torque_nm,\
             predicted_torque_nm,torque_pi95_nm\n",
        );
        let opt = |v: Option<f64>| v.map(|x| format!("{x}")).unwrap_or_default();
        for r in &self.rows {
            s.push_str(&format!(
                "{},{},{},{},{},{},{},{},{},{},{}\n",
                r.wheel.name(),
                r.slip,
                r.measured_drawbar_pull_n,
                r.predicted_drawbar_pull_n.mean,
                opt(r.predicted_drawbar_pull_n.half_width),
                opt(r.measured_sinkage_m),
                r.predicted_sinkage_m.mean,
                opt(r.predicted_sinkage_m.half_width),
                opt(r.measured_torque_nm),
                r.predicted_torque_nm.mean,
                opt(r.predicted_torque_nm.half_width),
            ));
        }
        s
    }
}

/// `predicted.csv`: the predictions' means in the data format ([`super::data`]), with their
/// intervals after it; the `*_cal95_*` columns are the calibration's part of each interval
/// ([`super::propagate`]), empty when none was carried in.
pub fn predicted_csv(predicted: &[Predicted]) -> String {
    let mut s = String::from(
        "wheel,slip,drawbar_pull_n,torque_nm,sinkage_m,drawbar_pull_pi95_n,torque_pi95_nm,\
         sinkage_pi95_m,drawbar_pull_n_per_m,beds,drawbar_pull_cal95_n,torque_cal95_nm,\
         sinkage_cal95_m\n",
    );
    let opt = |v: Option<f64>| v.map(|x| format!("{x}")).unwrap_or_default();
    for p in predicted {
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            p.wheel.name(),
            p.prescribed_slip().unwrap_or(p.slip.mean),
            p.drawbar_pull_n.mean,
            p.torque_nm.mean,
            p.sinkage_m.mean,
            opt(p.drawbar_pull_n.half_width),
            opt(p.torque_nm.half_width),
            opt(p.sinkage_m.half_width),
            p.drawbar_pull_n_per_m.mean,
            p.drawbar_pull_n.n,
            opt(p.drawbar_pull_n.calibration_half_width),
            opt(p.torque_nm.calibration_half_width),
            opt(p.sinkage_m.calibration_half_width),
        ));
    }
    s
}

/// The plots of drawbar pull and sinkage against slip: `(file name, SVG)`.
pub fn plots(
    predicted: &[Predicted],
    measured: Option<&MeasuredSet>,
    title: &str,
) -> Vec<(String, String)> {
    let mut out = Vec::new();
    type Get = fn(&Predicted) -> Band;
    type GetM = fn(&MeasuredPoint) -> Option<f64>;
    let figures: [(&str, &str, f64, Get, GetM); 2] = [
        (
            "drawbar_pull",
            "drawbar pull at rig scale (N)",
            1.0,
            |p| p.drawbar_pull_n,
            |m| Some(m.drawbar_pull_n),
        ),
        (
            "sinkage",
            "sinkage (mm)",
            1e3,
            |p| p.sinkage_m,
            |m| m.sinkage_m,
        ),
    ];
    for (file, label, k, get, get_m) in figures {
        let mut series = Vec::new();
        for w in [WheelKind::Smooth, WheelKind::Lugged] {
            let pts: Vec<&Predicted> = predicted.iter().filter(|p| p.wheel == w).collect();
            if !pts.is_empty() {
                let mut s = Series::new(
                    format!("{} predicted (95 % prediction interval)", w.name()),
                    pts.iter()
                        .map(|p| (p.prescribed_slip().unwrap_or(p.slip.mean), get(p).mean * k))
                        .collect(),
                );
                s.errors = pts
                    .iter()
                    .map(|p| get(p).half_width.unwrap_or(0.0) * k)
                    .collect();
                series.push(s);
            }
            if let Some(m) = measured {
                let pts: Vec<(f64, f64)> = m
                    .of(w)
                    .iter()
                    .filter_map(|p| get_m(p).map(|v| (p.slip, v * k)))
                    .collect();
                if !pts.is_empty() {
                    series.push(Series::new(format!("{} measured", w.name()), pts));
                }
            }
        }
        let chart = Chart {
            title: &format!("{title}: {label} against slip"),
            x_label: "slip",
            y_label: label,
            series: &series,
        };
        let svg = line_chart_svg(&chart)
            .unwrap_or_else(|e| crate::render::plot::notice_svg(chart.title, &e.to_string()));
        out.push((format!("{file}.svg"), svg));
    }
    out
}

/// The median of `v` (NaN when empty).
fn median(v: &[f64]) -> f64 {
    let mut v: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rig::spec::Operating;

    fn band(mean: f64, h: f64) -> Band {
        Band {
            mean,
            half_width: Some(h),
            sd: Some(h / 2.0),
            n: 3,
            calibration_half_width: None,
        }
    }

    fn predicted(wheel: WheelKind, slip: f64, dp: f64) -> Predicted {
        Predicted {
            wheel,
            operating: Operating::Slip(slip),
            drawbar_pull_n: band(dp, 1.0),
            drawbar_pull_n_per_m: band(dp * 10.0, 10.0),
            torque_nm: band(1.0, 0.1),
            sinkage_m: band(0.01, 0.002),
            slip: band(slip, 0.0),
            left_out: vec![],
        }
    }

    #[test]
    fn errors_are_medians_and_coverage_counts_points_inside_the_interval() {
        let p = vec![
            predicted(WheelKind::Smooth, 0.2, 10.0),
            predicted(WheelKind::Smooth, 0.4, 12.0),
            predicted(WheelKind::Lugged, 0.2, 20.0),
            predicted(WheelKind::Lugged, 0.4, 30.0),
        ];
        let m = MeasuredSet::from_csv(
            "wheel,slip,drawbar_pull_n,torque_nm,sinkage_m\nsmooth,0.2,10.5,,0.011\nsmooth,0.4,8,,\nlugged,0.2,22,,\nlugged,0.4,24,,\n",
        )
        .unwrap();
        let r = compare(&p, &m);
        let s = r.drawbar_pull[0].unwrap();
        // |e| 0.5 and 4: median 2.25 N; relative 0.5/10.5 and 4/8: median 0.2738
        assert!((s.median_abs - 2.25).abs() < 1e-12);
        assert!((s.median_rel - 0.5 * (0.5 / 10.5 + 0.5)).abs() < 1e-12);
        assert_eq!(s.covered, 0.5, "10.5 within 10 ± 1, 8 not within 12 ± 1");
        assert_eq!(r.sinkage[0].unwrap().n, 1);
        assert!(r.sinkage[1].is_none() && r.torque[0].is_none());
        // ratios: 20/10 predicted, 22/10.5 measured at 0.2
        assert_eq!(r.ratios.len(), 2);
        assert!((r.ratios[0].predicted - 2.0).abs() < 1e-12);
        assert!((r.ratios[0].measured - 22.0 / 10.5).abs() < 1e-12);
        assert!(r.csv().lines().count() == 5);
        assert!(r.lines()[0].starts_with("smooth wheel, drawbar pull: median error 2.250 N (27 %)"));
    }
}
