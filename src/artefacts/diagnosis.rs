//! A diagnosis as files: `report.json`, `report.html` (the page, plots inline), `points.csv` (every
//! observation: measured, baseline, winner, residuals) and `plots/*.svg`:
//!
//! * `breakdown.svg`: share of the baseline's χ² by observable, range and band;
//! * `candidates.svg`: each candidate's calibration and withheld gap next to the baseline's;
//! * `slip.svg`, `sinkage.svg`: measured, baseline and winner against the pull;
//! * `residuals.svg`: normalised residuals of baseline and winner against the pull;
//! * `lug_forces_<id>.svg`: horizontal and vertical lug force against the angle, per point.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};

use crate::diagnosis::report_schema::{DiagnosisReport, PointReport};
use crate::render::{grouped_bar_chart_svg, line_chart_svg, Chart, Series};

/// Writes the report files into `dir` (created if needed).
pub fn write_diagnosis(report: &DiagnosisReport, dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir.join("plots"))
        .with_context(|| format!("creating {}", dir.display()))?;
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).with_context(|| format!("writing {}", p.display()))
    };
    write("report.json", &serde_json::to_string_pretty(report)?)?;
    write("points.csv", &points_csv(report))?;
    let plots = plots(report);
    for (name, svg) in &plots {
        write(&format!("plots/{name}.svg"), svg)?;
    }
    write("report.html", &html(report, &plots))?;
    Ok(())
}

/// One observation of [`points_csv`]: a flat record, the columns in this order.
#[derive(serde::Serialize)]
struct ObservationRow<'a> {
    point: &'a str,
    split: &'a str,
    range: &'a str,
    lug: &'a str,
    vertical_load_n: f64,
    pull_n: f64,
    observable: &'a str,
    at: Option<f64>,
    measured: f64,
    sigma: f64,
    baseline: f64,
    residual_baseline: f64,
    winner: Option<f64>,
    residual_winner: Option<f64>,
}

/// Every observation as CSV (an absent value is an empty field).
pub fn points_csv(r: &DiagnosisReport) -> String {
    let rows: Vec<ObservationRow> = r
        .points
        .iter()
        .flat_map(|p| {
            p.observations.iter().map(move |o| ObservationRow {
                point: &p.id,
                split: &p.split,
                range: &p.range,
                lug: &p.lug,
                vertical_load_n: p.vertical_load_n,
                pull_n: p.pull_n,
                observable: &o.observable,
                at: o.at,
                measured: o.measured,
                sigma: o.sigma,
                baseline: o.baseline,
                residual_baseline: o.residual_baseline,
                winner: o.winner,
                residual_winner: o.residual_winner,
            })
        })
        .collect();
    super::csv::to_csv(&rows)
}

/// The value of `observable` at each point, as (pull, value) series.
fn by_pull(
    points: &[PointReport],
    observable: &str,
    pick: impl Fn(f64, f64, Option<f64>) -> Option<f64>,
) -> Vec<(f64, f64)> {
    let mut v: Vec<(f64, f64)> = points
        .iter()
        .flat_map(|p| {
            p.observations
                .iter()
                .filter(|o| o.observable == observable)
                .filter_map(|o| pick(o.measured, o.baseline, o.winner).map(|y| (p.pull_n, y)))
        })
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    v
}

/// The plots, by file stem. A plot with nothing to draw is left out.
pub fn plots(r: &DiagnosisReport) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let cats: Vec<String> = r
        .breakdown
        .iter()
        .map(|b| match &b.band {
            Some(band) => format!("{} {} {band}", b.observable, b.range),
            None => format!("{} {}", b.observable, b.range),
        })
        .collect();
    if let Ok(svg) = grouped_bar_chart_svg(
        "Where the baseline misses: share of χ²",
        "share of χ²",
        &cats,
        &[(
            "baseline".into(),
            r.breakdown.iter().map(|b| b.share).collect(),
        )],
    ) {
        out.push(("breakdown".into(), svg));
    }
    let mut names = vec!["baseline".to_string()];
    let mut cal = vec![r.baseline_gap_calibration];
    let mut wh = vec![r.baseline_gap_withheld];
    for c in &r.candidates {
        names.push(c.effect.name().into());
        cal.push(c.gap_calibration);
        wh.push(c.gap_withheld);
    }
    if let Ok(svg) = grouped_bar_chart_svg(
        "Gap left by each candidate (normalised RMS)",
        "gap",
        &names,
        &[("calibration".into(), cal), ("withheld".into(), wh)],
    ) {
        out.push(("candidates".into(), svg));
    }
    for (obs, label) in [("slip", "slip"), ("sinkage", "sinkage (m)")] {
        let series = vec![
            Series {
                name: "measured".into(),
                points: by_pull(&r.points, obs, |m, _, _| Some(m)),
            },
            Series {
                name: "baseline".into(),
                points: by_pull(&r.points, obs, |_, b, _| Some(b)),
            },
            Series {
                name: "with the winning effect".into(),
                points: by_pull(&r.points, obs, |_, _, w| w),
            },
        ];
        let title = format!("{obs}: measured and simulated against the pull");
        if let Ok(svg) = line_chart_svg(&Chart {
            title: &title,
            x_label: "pull (N)",
            y_label: label,
            series: &series,
        }) {
            out.push((obs.into(), svg));
        }
    }
    let mut res = Vec::new();
    for obs in ["slip", "sinkage"] {
        let pick = |winner: bool| {
            let mut v: Vec<(f64, f64)> = r
                .points
                .iter()
                .flat_map(|p| {
                    p.observations
                        .iter()
                        .filter(|o| o.observable == obs)
                        .filter_map(move |o| {
                            if winner {
                                o.residual_winner.map(|w| (p.pull_n, w))
                            } else {
                                Some((p.pull_n, o.residual_baseline))
                            }
                        })
                })
                .collect();
            v.sort_by(|a, b| a.0.total_cmp(&b.0));
            v
        };
        res.push(Series {
            name: format!("{obs}, baseline"),
            points: pick(false),
        });
        res.push(Series {
            name: format!("{obs}, winner"),
            points: pick(true),
        });
    }
    if let Ok(svg) = line_chart_svg(&Chart {
        title: "Normalised residuals (measured − simulated)/σ",
        x_label: "pull (N)",
        y_label: "residual",
        series: &res,
    }) {
        out.push(("residuals".into(), svg));
    }
    for p in &r.points {
        let mut series = Vec::new();
        for (obs, short) in [
            ("lug_force_horizontal", "horizontal"),
            ("lug_force_vertical", "vertical"),
        ] {
            let rows: Vec<_> = p
                .observations
                .iter()
                .filter(|o| o.observable == obs)
                .collect();
            if rows.is_empty() {
                continue;
            }
            let line =
                |f: &dyn Fn(&&crate::diagnosis::report_schema::ObservationRow) -> Option<f64>| {
                    rows.iter()
                        .filter_map(|o| Some((o.at?, f(o)?)))
                        .collect::<Vec<_>>()
                };
            series.push(Series {
                name: format!("{short} measured"),
                points: line(&|o| Some(o.measured)),
            });
            series.push(Series {
                name: format!("{short} baseline"),
                points: line(&|o| Some(o.baseline)),
            });
            series.push(Series {
                name: format!("{short} winner"),
                points: line(&|o| o.winner),
            });
        }
        if series.is_empty() {
            continue;
        }
        let title = format!(
            "Lug force, point {} ({}, pull {} N)",
            p.id, p.split, p.pull_n
        );
        if let Ok(svg) = line_chart_svg(&Chart {
            title: &title,
            x_label: "angle from bottom dead centre (°), entry side positive",
            y_label: "force on the lug (N)",
            series: &series,
        }) {
            out.push((format!("lug_forces_{}", file_safe(&p.id)), svg));
        }
    }
    out
}

fn file_safe(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The report page: verdict, tables and the plots inline.
pub fn html(r: &DiagnosisReport, plots: &[(String, String)]) -> String {
    let mut h = String::new();
    let v = &r.verdict;
    let _ = write!(
        h,
        "<!doctype html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>lugdem diagnosis</title>\
         <style>body{{font-family:sans-serif;max-width:70em;margin:2em auto;padding:0 1em}}\
         table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #ccc;padding:.2em .5em;text-align:right}}\
         th{{background:#eee}}td:first-child{{text-align:left}}.verdict{{font-size:1.2em;padding:1em;background:#f4f4f4}}\
         svg{{max-width:100%;height:auto}}</style></head><body>\
         <h1>Sim-to-real gap diagnosis</h1><p>{}</p>\
         <p class=\"verdict\"><b>Verdict: {}</b><br>{}</p>",
        esc(&r.description),
        v.effect.map_or("no unmodelled effect found", |e| e.name()),
        esc(&v.reason)
    );
    let _ = write!(
        h,
        "<table><tr><th></th><th>calibration</th><th>withheld</th><th>all</th></tr>\
         <tr><td>baseline gap</td><td>{:.2}</td><td>{:.2}</td><td>{:.2}</td></tr>\
         <tr><td>with the verdict's effect</td><td>{:.2}</td><td>{:.2}</td><td></td></tr>\
         <tr><td>noise level (gap a model within the noise stays below)</td><td></td><td></td><td>{:.2}</td></tr></table>\
         <p>Withheld-gap shrink: {:.0}%. {} residuals, {} simulations, {:.0} s.</p>",
        v.gap_calibration_before,
        v.gap_withheld_before,
        r.baseline_gap,
        v.gap_calibration_after,
        v.gap_withheld_after,
        r.noise_gap,
        100.0 * v.shrink,
        r.residual_count,
        r.simulations,
        r.wall_s
    );
    if let Some(p) = &v.pattern {
        let _ = write!(
            h,
            "<p>Residual pattern: the baseline's largest group is <b>{}</b>; the winner removes {:.0}% of its χ² \
             (cosine similarity of removed and baseline χ² by group {:.2}): {}.</p>",
            esc(&p.top_group),
            100.0 * p.top_group_removed,
            p.similarity,
            if p.matches {
                "the winner removes the pattern the breakdown found"
            } else {
                "the winner does NOT remove the pattern the breakdown found"
            }
        );
    }
    h.push_str("<h2>Where the gap lies</h2><table><tr><th>observable</th><th>range</th><th>band</th><th>n</th><th>share of χ²</th><th>gap</th><th>mean residual</th></tr>");
    for b in &r.breakdown {
        let _ = write!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.1}%</td><td>{:.2}</td><td>{:+.2}</td></tr>",
            b.observable,
            b.range,
            b.band.as_deref().unwrap_or(""),
            b.n,
            100.0 * b.share,
            b.gap,
            b.mean_residual
        );
    }
    h.push_str(&candidate_table(r));
    h.push_str("<h2>Plots</h2>");
    for (name, svg) in plots {
        let _ = write!(
            h,
            "<figure><figcaption>{}</figcaption>{}</figure>",
            esc(name),
            strip_xml_decl(svg)
        );
    }
    h.push_str("<h2>Seed-to-seed scatter of the simulation</h2><table><tr><th>observable</th><th>σ</th><th>dof</th></tr>");
    for (k, s) in &r.scatter.by_observable {
        let _ = write!(
            h,
            "<tr><td>{k}</td><td>{s:.4}</td><td>{}</td></tr>",
            r.scatter.dof.get(k).copied().unwrap_or(0)
        );
    }
    h.push_str("</table></body></html>\n");
    h
}

/// The candidates' table (closing the breakdown's table before it): fit, likelihood-ratio test,
/// intervals and resolution of each, and the line on the resolution below it.
fn candidate_table(r: &DiagnosisReport) -> String {
    let mut h = String::new();
    h.push_str(
        "</table><h2>Candidate effects</h2><table><tr><th>effect</th><th>parameters (95 % interval)</th>\
         <th>gap calibration</th><th>gap withheld</th><th>score</th><th>gain over baseline</th>\
         <th>Δχ² (k)</th><th>Holm p</th><th>Δχ² withheld</th><th>resolution</th>\
         <th>evaluations</th><th>status</th></tr>",
    );
    for c in &r.candidates {
        let params: Vec<String> = c
            .params
            .iter()
            .map(
                |(k, v)| match c.intervals.iter().find(|i| &i.parameter == k) {
                    Some(i) => format!("{k} = {v:.3} ({:.3} … {:.3})", i.lower, i.upper),
                    None => format!("{k} = {v:.3}"),
                },
            )
            .collect();
        let form = c
            .form
            .map(|f| format!(", {f:?}").to_lowercase())
            .unwrap_or_default();
        let (lr, p) = match &c.lr {
            Some(t) => (
                format!("{:.1} ({})", t.statistic, t.dof),
                format!("{:.3}{}", t.p_holm, if t.significant { " ✔" } else { "" }),
            ),
            None => (String::new(), String::new()),
        };
        let res = c
            .resolution
            .as_ref()
            .map_or(String::new(), |x| match x.min_detectable {
                Some(d) => format!(
                    "±{} from {}",
                    crate::diagnosis::diagnose::verdict::sig(d),
                    x.from
                ),
                None => "none".into(),
            });
        let _ = write!(
            h,
            "<tr><td>{}</td><td>{}{}</td><td>{:.2}</td><td>{:.2}</td><td>{:.1}</td><td>{:.1}</td>\
             <td>{}</td><td>{}</td><td>{:.1}</td><td>{}</td><td>{}</td><td>{} {}</td></tr>",
            c.effect.name(),
            esc(&params.join(", ")),
            esc(&form),
            c.gap_calibration,
            c.gap_withheld,
            c.score,
            c.score_gain,
            lr,
            p,
            c.delta_chi2_withheld,
            esc(&res),
            c.evaluations,
            c.status,
            esc(&c.note)
        );
    }
    h.push_str("</table>");
    let s = &r.settings;
    let _ = write!(
        h,
        "<p>Each candidate is tested against the baseline nested in it: Δχ² (the smaller of the \
         simulated and the linearised likelihood ratio) against χ²(k), Holm-adjusted over the {} \
         candidates at α = {}. Resolution: the change of the parameter from its nesting value that \
         these data would detect at that level.</p>",
        r.candidates.len(),
        s.alpha
    );
    if !r.verdict.below_resolution.is_empty() {
        h.push_str("<ul>");
        for b in &r.verdict.below_resolution {
            let _ = write!(h, "<li>{}</li>", esc(b));
        }
        h.push_str("</ul>");
    }
    for c in r.candidates.iter().filter(|c| !c.forms.is_empty()) {
        let forms: Vec<String> = c
            .forms
            .iter()
            .map(|f| {
                let p: Vec<String> = f
                    .params
                    .iter()
                    .map(|(k, v)| format!("{k} = {v:.3}"))
                    .collect();
                format!(
                    "{:?} ({}): gap {:.2}",
                    f.form,
                    p.join(", "),
                    f.gap_calibration
                )
                .to_lowercase()
            })
            .collect();
        let _ = write!(
            h,
            "<p>{}: both profile forms fitted, {}; the better is kept.</p>",
            c.effect.name(),
            esc(&forms.join("; "))
        );
    }
    h
}

fn strip_xml_decl(svg: &str) -> &str {
    match svg.find("<svg") {
        Some(i) => &svg[i..],
        None => svg,
    }
}
