//! A diagnosis as files: `report.json`, `report.html` (the page, plots inline), `points.csv` (every
//! observation: measured, baseline, winner, residuals) and `plots/*.svg`:
//!
//! * `breakdown.svg`: share of the baseline's χ² by observable, range and band;
//! * `candidates.svg`: each candidate's calibration and withheld gap next to the baseline's;
//! * `slip.svg`, `sinkage.svg`, `torque.svg`: measured (with its uncertainty σ as an error bar),
//!   baseline and winner against the pull, at the pull-mode points, sinkage in mm;
//! * `drawbar_pull_vs_slip.svg`, `sinkage_vs_slip.svg`, `torque_vs_slip.svg`: the same against the
//!   prescribed slip at the slip-mode points, one set of lines per lug (a smooth/lugged pair side
//!   by side);
//! * `residuals.svg`, `residuals_vs_slip.svg`: normalised residuals of baseline and winner
//!   against the pull (pull-mode points) and against the slip (slip-mode points);
//! * `lug_forces_<id>.svg`: horizontal and vertical lug force against the angle, per point.
//!
//! A plot with nothing to draw is left out. The page also has the point table: each point's mode,
//! lug, load, control (pull or slip), split and range; and the next test to run
//! ([`super::next_tests`]).

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};

use crate::diagnosis::report_schema::{DiagnosisReport, PointReport};
use crate::render::{grouped_bar_chart_svg, line_chart_svg, Chart, Series};

pub mod suspects;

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
    mode: &'a str,
    pull_n: Option<f64>,
    slip: Option<f64>,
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
                mode: &p.mode,
                pull_n: p.pull_n,
                slip: p.slip,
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

/// The x of a point in plots against its control: the pull of a pull-mode point, the prescribed
/// slip of a slip-mode one (None for the other mode).
fn control_x(p: &PointReport, slip_mode: bool) -> Option<f64> {
    match (slip_mode, p.mode == "slip") {
        (false, false) => p.pull_n,
        (true, true) => p.slip,
        _ => None,
    }
}

/// The value of `observable` at each point of the mode (and lug, if given), as (control, value)
/// series sorted by the control.
fn by_control(
    points: &[PointReport],
    slip_mode: bool,
    lug: Option<&str>,
    observable: &str,
    pick: impl Fn(&crate::diagnosis::report_schema::ObservationRow) -> Option<f64>,
) -> Vec<(f64, f64)> {
    let mut v: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| lug.is_none_or(|l| p.lug == l))
        .filter_map(|p| Some((p, control_x(p, slip_mode)?)))
        .flat_map(|(p, x)| {
            p.observations
                .iter()
                .filter(|o| o.observable == observable)
                .filter_map(|o| pick(o).map(|y| (x, y)))
                .collect::<Vec<_>>()
        })
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    v
}

/// How an observable is plotted: its axis label in the unit a designer reads it in, and the scale
/// from the report's SI value (sinkage and rut depth in mm).
fn shown_as(obs: &str) -> (&'static str, f64) {
    match obs {
        "sinkage" => ("sinkage (mm)", 1e3),
        "rut_profile" => ("rut depth (mm)", 1e3),
        "slip" => ("slip", 1.0),
        "drawbar_pull" => ("drawbar pull (N)", 1.0),
        "torque" => ("drive torque (N·m)", 1.0),
        _ => ("force on the lug (N)", 1.0),
    }
}

/// The measured values of `obs` with their uncertainty σ as error bars, scaled by `scale`.
fn measured_series(
    name: String,
    points: &[PointReport],
    slip_mode: bool,
    lug: Option<&str>,
    obs: &str,
    scale: f64,
) -> Series {
    let with_sigma = by_control(points, slip_mode, lug, obs, |o| Some(o.measured));
    let sigma = by_control(points, slip_mode, lug, obs, |o| Some(o.sigma));
    Series {
        name,
        points: with_sigma.iter().map(|&(x, y)| (x, y * scale)).collect(),
        errors: sigma.iter().map(|&(_, s)| s * scale).collect(),
    }
}

/// Measured (± its σ), baseline and winner of `obs` against the control of the points of one
/// mode, in the unit [`shown_as`] gives; at the slip-mode points one set of lines per lug.
fn observable_plot(r: &DiagnosisReport, slip_mode: bool, obs: &str) -> Option<String> {
    let (label, scale) = shown_as(obs);
    let mut lugs: Vec<Option<&str>> = vec![None];
    if slip_mode {
        let mut names: Vec<&str> = r
            .points
            .iter()
            .filter(|p| p.mode == "slip")
            .map(|p| p.lug.as_str())
            .collect();
        names.sort_unstable();
        names.dedup();
        if names.len() > 1 {
            lugs = names.into_iter().map(Some).collect();
        }
    }
    let mut series = Vec::new();
    for lug in lugs {
        let suffix = lug.map_or(String::new(), |l| format!(", lug {l}"));
        let scaled = |pick: fn(&crate::diagnosis::report_schema::ObservationRow) -> Option<f64>| {
            by_control(&r.points, slip_mode, lug, obs, pick)
                .into_iter()
                .map(|(x, y)| (x, y * scale))
                .collect::<Vec<_>>()
        };
        series.push(measured_series(
            format!("measured ± σ{suffix}"),
            &r.points,
            slip_mode,
            lug,
            obs,
            scale,
        ));
        series.push(Series::new(
            format!("baseline{suffix}"),
            scaled(|o| Some(o.baseline)),
        ));
        series.push(Series::new(
            format!("with the winning effect{suffix}"),
            scaled(|o| o.winner),
        ));
    }
    let what = label.split(" (").next().unwrap_or(label);
    let (title, x_label) = if slip_mode {
        (
            format!("{what}: measured and simulated against the prescribed slip"),
            "slip",
        )
    } else {
        (
            format!("{what}: measured and simulated against the pull"),
            "pull (N)",
        )
    };
    line_chart_svg(&Chart {
        title: &title,
        x_label,
        y_label: label,
        series: &series,
    })
    .ok()
}

/// Normalised residuals of baseline and winner of `observables` against the control of the points
/// of one mode.
fn residual_plot(r: &DiagnosisReport, slip_mode: bool, observables: &[&str]) -> Option<String> {
    let mut res = Vec::new();
    for obs in observables {
        res.push(Series::new(
            format!("{obs}, baseline"),
            by_control(&r.points, slip_mode, None, obs, |o| {
                Some(o.residual_baseline)
            }),
        ));
        res.push(Series::new(
            format!("{obs}, winner"),
            by_control(&r.points, slip_mode, None, obs, |o| o.residual_winner),
        ));
    }
    line_chart_svg(&Chart {
        title: "Normalised residuals (measured − simulated)/σ",
        x_label: if slip_mode { "slip" } else { "pull (N)" },
        y_label: "residual",
        series: &res,
    })
    .ok()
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
    let plots_by_mode = [
        (
            false,
            &[
                ("slip", "slip"),
                ("sinkage", "sinkage"),
                ("torque", "torque"),
            ][..],
        ),
        (
            true,
            &[
                ("drawbar_pull", "drawbar_pull_vs_slip"),
                ("sinkage", "sinkage_vs_slip"),
                ("torque", "torque_vs_slip"),
            ][..],
        ),
    ];
    for (slip_mode, list) in plots_by_mode {
        for &(obs, file) in list {
            if let Some(svg) = observable_plot(r, slip_mode, obs) {
                out.push((file.into(), svg));
            }
        }
    }
    if let Some(svg) = residual_plot(r, false, &["slip", "sinkage", "torque"]) {
        out.push(("residuals".into(), svg));
    }
    if let Some(svg) = residual_plot(r, true, &["drawbar_pull", "sinkage", "torque"]) {
        out.push(("residuals_vs_slip".into(), svg));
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
            let measured = rows.iter().filter(|o| o.at.is_some());
            series.push(Series {
                name: format!("{short} measured ± σ"),
                points: line(&|o| Some(o.measured)),
                errors: measured.map(|o| o.sigma).collect(),
            });
            series.push(Series::new(
                format!("{short} baseline"),
                line(&|o| Some(o.baseline)),
            ));
            series.push(Series::new(format!("{short} winner"), line(&|o| o.winner)));
        }
        if series.is_empty() {
            continue;
        }
        let title = format!(
            "Lug force, point {} ({}, {})",
            p.id,
            p.split,
            control_text(p)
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

/// A point's control in words: `pull 8 N` or `slip 0.3`.
fn control_text(p: &PointReport) -> String {
    match (p.pull_n, p.slip) {
        (Some(pull), _) => format!("pull {pull} N"),
        (None, Some(slip)) => format!("slip {slip}"),
        (None, None) => String::new(),
    }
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

pub(super) use crate::render::escape::markup as esc;

/// The verdict in plain words: the report's own, or (a report made before it) written now.
fn in_words(r: &DiagnosisReport) -> String {
    if r.verdict.sentence.is_empty() {
        crate::diagnosis::verdict::sentence(r)
    } else {
        r.verdict.sentence.clone()
    }
}

/// The report page: the verdict in plain words first, then the evidence: the statistics, the
/// tables and the plots inline.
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
         <p class=\"verdict\" id=\"verdict\"><b>Verdict: {}</b></p>\
         <h2>The evidence</h2><p><b>The statistics: {}</b><br>{}</p>",
        esc(&r.description),
        esc(&in_words(r)),
        esc(&suspects::title(v)),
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
    h.push_str("<h2>Operating points</h2><table><tr><th>point</th><th>mode</th><th>lug</th><th>vertical load (N)</th><th>control</th><th>split</th><th>range</th><th>observations</th></tr>");
    for p in &r.points {
        let mut observed: Vec<&str> = p
            .observations
            .iter()
            .map(|o| o.observable.as_str())
            .collect();
        observed.dedup();
        let _ = write!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            esc(&p.id),
            esc(&p.mode),
            esc(&p.lug),
            p.vertical_load_n,
            control_text(p),
            esc(&p.split),
            esc(&p.range),
            esc(&observed.join(", "))
        );
    }
    h.push_str("</table><h2>Where the gap lies</h2><table><tr><th>observable</th><th>range</th><th>band</th><th>n</th><th>share of χ²</th><th>gap</th><th>mean residual</th></tr>");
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
    h.push_str(&suspects::section(r));
    h.push_str(&super::next_tests::section(&r.next_tests));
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
         <th>Δχ² (k)</th><th>T = Δχ²/V̂ (ν)</th><th>Holm p</th><th>weight</th>\
         <th>Δχ² withheld</th><th>resolution</th><th>evaluations</th><th>status</th></tr>",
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
        let (lr, scaled, p) = match &c.lr {
            Some(t) => (
                format!("{:.1} ({})", t.statistic, t.dof),
                format!(
                    "{:.1} (V̂ {:.2}, ν {})",
                    t.scaled,
                    t.null_variance,
                    t.null_dof.map_or("∞".into(), |d| format!("{d:.0}"))
                ),
                format!("{:.3}{}", t.p_holm, if t.significant { " ✔" } else { "" }),
            ),
            None => (String::new(), String::new(), String::new()),
        };
        let weight = c.weight.map_or(String::new(), |w| format!("{w:.3}"));
        let search = match &c.search {
            Some(s) if !s.converged => " (search not converged)",
            _ => "",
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
             <td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.1}</td><td>{}</td><td>{}{}</td>\
             <td>{} {}</td></tr>",
            c.effect.name(),
            esc(&params.join(", ")),
            esc(&form),
            c.gap_calibration,
            c.gap_withheld,
            c.score,
            c.score_gain,
            lr,
            esc(&scaled),
            p,
            weight,
            c.delta_chi2_withheld,
            esc(&res),
            c.evaluations,
            search,
            c.status,
            esc(&c.note)
        );
    }
    h.push_str("</table>");
    let s = &r.settings;
    let _ = write!(
        h,
        "<p>Each candidate is tested against the baseline nested in it: Δχ² (the smaller of the \
         simulated and the linearised likelihood ratio), divided by the null variance V̂ of the \
         data along the candidate's direction (measured on the baseline at fresh seeds), against \
         F(1, ν) (halved when the nesting value is on a bound), Holm-adjusted over the {} \
         candidates at α = {}. Intervals: the profile likelihood over the fit's runs. \
         Resolution: the change of the parameter from its nesting value that these data would \
         detect at that level.</p>",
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

/// The next tests: the sentence, then one line a row (point, observable, both predictions with
/// their 95 % intervals, z and the tests needed); the note when there are none.
pub fn next_test_lines(n: &crate::diagnosis::report_schema::NextTests) -> Vec<String> {
    use crate::diagnosis::diagnose::verdict::sig;
    if n.rows.is_empty() {
        return vec![format!("next tests: none ({})", n.note)];
    }
    let mut out = vec![format!("next tests: {}", n.summary)];
    let p = |x: &crate::diagnosis::report_schema::Prediction| {
        format!("{} [{}, {}]", sig(x.mean), sig(x.lower), sig(x.upper))
    };
    for r in &n.rows {
        let control = match (r.pull_n, r.slip) {
            (Some(pull), _) => format!("pull {pull} N"),
            (_, Some(slip)) => format!("slip {slip}"),
            _ => String::new(),
        };
        let at = r.at.map_or(String::new(), |a| format!(" @{a}"));
        out.push(format!(
            "  {control}, {} N, lug {}: {}{at}  {} {} vs {} {}  σ_meas {}  z {:.1}  tests {}",
            r.vertical_load_n,
            r.lug,
            r.observable,
            n.candidates.first().map_or("A", String::as_str),
            p(&r.a),
            n.candidates.get(1).map_or("B", String::as_str),
            p(&r.b),
            sig(r.sigma_meas),
            r.z,
            r.repeats.map_or("–".to_string(), |k| k.to_string())
        ));
    }
    if !n.note.is_empty() {
        out.push(format!("  ({})", n.note));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnosis::report_schema::ObservationRow;

    fn point(id: &str, mode: &str, lug: &str, control: f64, measured: f64) -> PointReport {
        let slip_mode = mode == "slip";
        PointReport {
            id: id.into(),
            split: "calibration".into(),
            range: "low".into(),
            lug: lug.into(),
            vertical_load_n: 40.0,
            mode: mode.into(),
            pull_n: (!slip_mode).then_some(control),
            slip: slip_mode.then_some(control),
            seeds: 2,
            observations: vec![ObservationRow {
                observable: "sinkage".into(),
                at: None,
                measured,
                sigma: 0.001,
                baseline: 0.0,
                residual_baseline: 0.0,
                winner: None,
                residual_winner: None,
            }],
        }
    }

    #[test]
    fn plots_against_the_control_keep_the_modes_apart_and_split_slip_points_by_lug() {
        let points = vec![
            point("p1", "pull", "type-1", 8.0, 0.01),
            point("s2", "slip", "type-1", 0.5, 0.03),
            point("s1", "slip", "type-1", 0.1, 0.02),
            point("s1-smooth", "slip", "none", 0.1, 0.04),
        ];
        let sinkage = |o: &ObservationRow| Some(o.measured);
        assert_eq!(
            by_control(&points, false, None, "sinkage", sinkage),
            vec![(8.0, 0.01)]
        );
        // sorted by the slip, one lug at a time
        assert_eq!(
            by_control(&points, true, Some("type-1"), "sinkage", sinkage),
            vec![(0.1, 0.02), (0.5, 0.03)]
        );
        assert_eq!(
            by_control(&points, true, Some("none"), "sinkage", sinkage),
            vec![(0.1, 0.04)]
        );
        assert_eq!(control_text(&points[0]), "pull 8 N");
        assert_eq!(control_text(&points[1]), "slip 0.5");
    }
}
