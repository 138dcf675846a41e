//! An optimisation study's files, rendered by pure functions ([`study_files`]) for the CLI (and
//! later the service):
//!
//! * `candidates.csv`: one row per candidate ([`CANDIDATE_COLUMNS`]): its parameters, area, beds,
//!   the objective's mean and 95 % half-width over its beds, and its status (`alive`, `worse`,
//!   `halved`, `failed`, `not_held`, `breaks`) with the beds it had when it left the race; then
//!   its lug count, spacing and rubber per wheel, and its slip, sinkage and power efficiency
//!   over the range (means over its beds);
//! * `study.json`: the whole [`StudyResult`], every evaluation included;
//! * `report.html`: the verdict in words first ([`crate::optimise::verdict`]), the
//!   recommendation's lead line, the confirmation on fresh beds, the designer's sections
//!   ([`super::design_report`]: costs, curves over the range, operating points, lug count against
//!   height, what next), then the sections drawn on the rim, the built-in comparison, the
//!   runners-up, the objective against each parameter, the Pareto front (built-ins labelled), the
//!   search's log; `plots/*.svg` are its charts.

use std::fmt::Write as _;

use anyhow::Result;
use serde::Serialize;

use super::design_report::{self, goal_of, side_cells, side_head, wheel_cells, WHEEL_HEAD};
use crate::figures::Figure;
use crate::optimise::design::{Design, Space};
use crate::optimise::evaluate::Objective;
use crate::optimise::family::{Section, PARAMETERS};
use crate::optimise::objective::{Goal, Statistic};
use crate::optimise::search::{Candidate, Origin, Status};
use crate::optimise::study::{Difference, Estimate, StudyResult};
use crate::render::escape::markup as esc;
use crate::render::lug_preview::lug_preview_svg;
use crate::render::plot::notice_svg;
use crate::render::scatter::{scatter_svg, PointGroup};
use crate::wheel::spec::{Mode, Scenario};

/// The columns of `candidates.csv`, in order.
pub const CANDIDATE_COLUMNS: &str = "name,origin,refine_step,height_m,base_width_m,top_width_m,\
lead_lean_deg,trail_lean_deg,tip_round_m,area_m2,beds,objective_mean,objective_ci95,status,\
left_at_beds,detail,lug_count,spacing_m,rubber_volume_m3,slip_mean,sinkage_m_mean,\
power_efficiency_mean";

#[derive(Serialize)]
struct CandidateRow {
    name: String,
    origin: &'static str,
    refine_step: Option<f64>,
    height_m: f64,
    base_width_m: f64,
    top_width_m: f64,
    lead_lean_deg: f64,
    trail_lean_deg: f64,
    tip_round_m: f64,
    area_m2: f64,
    beds: usize,
    objective_mean: Option<f64>,
    objective_ci95: Option<f64>,
    status: &'static str,
    left_at_beds: Option<usize>,
    detail: String,
    lug_count: Option<usize>,
    spacing_m: Option<f64>,
    rubber_volume_m3: Option<f64>,
    slip_mean: Option<f64>,
    sinkage_m_mean: Option<f64>,
    power_efficiency_mean: Option<f64>,
}

/// Where a candidate still in the study stalled (its wheel did not hold the pull, counted as a
/// loss: [`crate::figures`], "A pull not held"), e.g. `stalled at 19.8 N on bed 2 (counted as
/// power efficiency 0, slip 1)`; empty when it held every pull.
fn stalls(c: &Candidate, goal: &Goal) -> String {
    let at: Vec<String> = c
        .figures
        .iter()
        .flat_map(|(seed, runs)| {
            runs.0
                .iter()
                .zip(&goal.conditions.list)
                .filter(|(m, _)| !m.pull_held)
                .map(move |(_, k)| format!("{} on bed {seed}", goal.conditions.label(k)))
        })
        .collect();
    if at.is_empty() {
        String::new()
    } else {
        format!(
            "stalled at {} (counted as power efficiency 0, slip 1)",
            at.join(", ")
        )
    }
}

/// `candidates.csv`.
pub fn candidates_csv(r: &StudyResult) -> String {
    let goal = goal_of(r);
    let space = r.wheel.map(|wheel| Space {
        family: r.config.family,
        wheel,
    });
    let rows: Vec<CandidateRow> = r
        .search
        .candidates
        .iter()
        .map(|c| {
            let s = c.sample(&goal, c.figures.len());
            let side = |f: Figure| {
                let v: Vec<f64> = c
                    .figures
                    .iter()
                    .map(|(_, runs)| Statistic::Mean.over(f, &goal.conditions, &runs.0))
                    .filter(|v| v.is_finite())
                    .collect();
                (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
            };
            let design: Design = c.design();
            let (left_at_beds, detail) = match &c.status {
                Status::Alive => (None, stalls(c, &goal)),
                Status::Worse {
                    beds,
                    leader,
                    p_holm,
                } => (
                    Some(*beds),
                    format!("worse than {leader}, Holm p = {p_holm:.4}"),
                ),
                Status::Halved { beds } => (Some(*beds), "below the kept fraction".into()),
                Status::Failed { reason } => (None, reason.clone()),
                Status::NotHeld { seed, condition } => (
                    None,
                    match condition {
                        Some(at) => format!("did not hold the pull of {at} on bed {seed}"),
                        None => format!("did not hold the pull on bed {seed}"),
                    },
                ),
                Status::Breaks {
                    beds,
                    limit,
                    excess,
                    p_holm,
                } => (
                    Some(*beds),
                    format!("breaks {limit} by {excess:.4}, Holm p = {p_holm:.4}"),
                ),
            };
            let (origin, refine_step) = match c.origin {
                Origin::Design => ("design", None),
                Origin::Refine { step } => ("refine", Some(step)),
            };
            CandidateRow {
                name: c.name.clone(),
                origin,
                refine_step,
                height_m: c.section.height_m,
                base_width_m: c.section.base_width_m,
                top_width_m: c.section.top_width_m,
                lead_lean_deg: c.section.lead_lean_deg,
                trail_lean_deg: c.section.trail_lean_deg(),
                tip_round_m: c.section.tip_round_m,
                area_m2: c.area_m2,
                beds: s.n,
                objective_mean: s.mean.is_finite().then_some(s.mean),
                objective_ci95: s.ci95(),
                status: c.status.key(),
                left_at_beds,
                detail,
                lug_count: space.map(|sp| sp.count_of(&design)),
                spacing_m: space.map(|sp| sp.spacing_m(&design)),
                rubber_volume_m3: space.map(|sp| sp.rubber_volume_m3(&design)),
                slip_mean: side(Figure::Slip),
                sinkage_m_mean: side(Figure::SinkageM),
                power_efficiency_mean: side(Figure::PowerEfficiency),
            }
        })
        .collect();
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    let header: Vec<&str> = CANDIDATE_COLUMNS.split(',').collect();
    w.write_record(&header).expect("writing to memory");
    for row in &rows {
        w.serialize(row).expect("a flat record serialises to CSV");
    }
    String::from_utf8(w.into_inner().expect("writing to memory")).expect("UTF-8")
}

fn est(e: &Estimate, digits: usize) -> String {
    match e.ci95 {
        Some(h) => format!("{:.digits$} ± {:.digits$} (n = {})", e.mean, h, e.n),
        None => format!("{:.digits$} (n = {}, no interval)", e.mean, e.n),
    }
}

fn diff(d: &Difference, digits: usize) -> String {
    let ci = d
        .ci95
        .map_or("no interval".to_string(), |h| format!("± {h:.digits$}"));
    let p = d.p_holm.map_or("–".to_string(), |p| format!("{p:.3}"));
    format!(
        "{:+.digits$} {ci} (n = {}, Holm p = {p}{})",
        d.mean,
        d.n,
        if d.significant { ", significant" } else { "" }
    )
}

fn chart(name: &str, svg: Result<String, crate::render::ReportError>) -> String {
    svg.unwrap_or_else(|e| notice_svg(name, &e.to_string()))
}

/// The report's charts, (file stem, SVG): `objective_vs_<parameter>` and `pareto`.
pub fn plots(r: &StudyResult) -> Vec<(String, String)> {
    let objective = r.config.objective;
    let goal = goal_of(r);
    let n0 = r.config.search.beds_first;
    let best = r.best.as_deref();
    let mut out = Vec::new();
    let labels = [
        "height (m)",
        "base width (m)",
        "top width (m)",
        "lead lean (°)",
        "tip rounding (m)",
    ];
    for (k, name) in PARAMETERS.iter().enumerate() {
        let (mut rest, mut top) = (Vec::new(), Vec::new());
        for c in &r.search.candidates {
            let m = c.sample(&goal, n0);
            if m.n < n0 {
                continue;
            }
            let p = (c.section.to_vec()[k], m.mean);
            if Some(c.name.as_str()) == best {
                top.push(p);
            } else {
                rest.push(p);
            }
        }
        let title = format!("{} against {name}", objective.key());
        let svg = scatter_svg(
            &title,
            labels[k],
            &format!("{} (mean of the first {n0} beds)", objective.label()),
            &[
                PointGroup {
                    name: "candidates".into(),
                    points: rest,
                    size: 4,
                    joined: false,
                },
                PointGroup {
                    name: "best".into(),
                    points: top,
                    size: 8,
                    joined: false,
                },
            ],
        );
        out.push((format!("objective_vs_{name}"), chart(&title, svg)));
    }
    let (xl, yl) = r.config.pareto.labels();
    let (xl, yl) = (xl.as_str(), yl.as_str());
    let pick = |f: &dyn Fn(&crate::optimise::study::ParetoPoint) -> bool| -> Vec<(f64, f64)> {
        r.pareto
            .iter()
            .filter(|p| f(p))
            .map(|p| (p.x, p.y))
            .collect()
    };
    let mut front = pick(&|p| p.on_front);
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    let title = format!("Pareto front (means of the first {n0} beds)");
    let mut groups = vec![
        PointGroup {
            name: "candidates".into(),
            points: pick(&|p| !p.builtin && !p.on_front),
            size: 4,
            joined: false,
        },
        PointGroup {
            name: "front".into(),
            points: front,
            size: 6,
            joined: true,
        },
    ];
    // each built-in its own group: the legend labels it
    for p in r.pareto.iter().filter(|p| p.builtin) {
        groups.push(PointGroup {
            name: p.name.clone(),
            points: vec![(p.x, p.y)],
            size: 7,
            joined: false,
        });
    }
    let svg = scatter_svg(&title, xl, yl, &groups);
    out.push(("pareto".into(), chart(&title, svg)));
    out.extend(design_report::plots(r));
    out
}

fn section_cells(s: &Section) -> String {
    format!(
        "<td>{:.1}</td><td>{:.1}</td><td>{:.1}</td><td>{:.1}</td><td>{:.1}</td><td>{:.1}</td><td>{:.2}</td>",
        s.height_m * 1e3,
        s.base_width_m * 1e3,
        s.top_width_m * 1e3,
        s.lead_lean_deg,
        s.trail_lean_deg(),
        s.tip_round_m * 1e3,
        s.area_m2().unwrap_or(f64::NAN) * 1e4,
    )
}

const SECTION_HEAD: &str = "<th>height (mm)</th><th>base (mm)</th><th>top (mm)</th>\
<th>lead lean (°)</th><th>trail lean (°)</th><th>tip round (mm)</th><th>area (cm²)</th>";

/// `report.html`, the charts inline; `rim_radius_m` for the drawings, `title` its heading.
pub fn report_html(
    r: &StudyResult,
    plots: &[(String, String)],
    rim_radius_m: f64,
    title: &str,
) -> String {
    let o = r.config.objective;
    let d = 4;
    let mut h = String::new();
    let _ = write!(
        h,
        "<!doctype html><html><head><meta charset=\"utf-8\"><title>{t}</title><style>\
         body{{font-family:sans-serif;max-width:1100px;margin:2em auto}}table{{border-collapse:collapse}}\
         td,th{{border:1px solid #ccc;padding:3px 8px;text-align:right}}svg{{max-width:100%;height:auto}}\
         .lead{{font-size:1.15em;background:#eef4ff;padding:0.6em 1em}}.lead.adopt{{background:#e8f6e8}}\
         .lead.keep{{background:#fdf3e4}}</style></head><body><h1>{t}</h1>",
        t = esc(title)
    );
    let verdict = crate::optimise::verdict::verdict(r);
    h.push_str(&design_report::lead_html(r, &verdict));
    let _ = write!(
        h,
        "<p>Objective: <b>{}</b> ({} is better).</p>",
        esc(&o.label()),
        if o.maximised() { "higher" } else { "lower" }
    );
    // 1. the confirmation
    h.push_str("<h2>Confirmation on fresh beds</h2>");
    match (&r.confirmation, &r.best) {
        (Some(c), Some(best)) => {
            let _ = write!(
                h,
                "<p class=\"lead\">Re-simulated on {} beds the search never used (seeds {}): \
                 best section <b>{best}</b> {}; best built-in <b>{}</b> {}; difference \
                 best − {} = {}.</p>",
                c.seeds.len(),
                c.seeds
                    .iter()
                    .map(|s| s.to_string())
                    .collect::<Vec<_>>()
                    .join(", "),
                est(&c.best, d),
                esc(&c.builtin),
                est(&c.builtin_objective, d),
                esc(&c.builtin),
                diff(&c.difference, d),
            );
            if c.left_out > 0 {
                let _ = write!(
                    h,
                    "<p>{} fresh beds left out: a run failed or did not hold its pull.</p>",
                    c.left_out
                );
            }
            h.push_str(
                "<p>The search's own figures below are biased upwards: the winner of many \
                        noisy comparisons is partly lucky. These are not.</p>",
            );
        }
        _ => {
            h.push_str("<p>No confirmation (no best section, or <code>confirm_beds</code> 0).</p>")
        }
    }
    h.push_str(&design_report::sections_html(r, plots));
    // 2. the best sections drawn
    h.push_str("<h2>Sections on the rim</h2><div>");
    let mut drawn: Vec<(String, Vec<[f64; 2]>)> = Vec::new();
    let best_word = if verdict.found_better {
        "best"
    } else {
        "found"
    };
    if let (Some(b), Some(v)) = (&r.best, &r.best_vertices_m) {
        drawn.push((format!("{best_word}: {b}"), v.clone()));
    }
    for ru in r.runners_up.iter().take(3) {
        if let Ok(v) = ru.section.vertices_m() {
            drawn.push((format!("runner-up: {}", ru.name), v));
        }
    }
    if let Some(c) = &r.confirmation {
        if let Some(lug) = crate::wheel::lug::LugShape::builtin(&c.builtin) {
            drawn.push((
                format!("best built-in: {}", c.builtin),
                lug.vertices_m().to_vec(),
            ));
        }
    }
    for (name, v) in &drawn {
        h.push_str(&lug_preview_svg(name, v, rim_radius_m));
    }
    h.push_str("</div>");
    // 3. the best and the built-ins
    if let (Some(best), Some(s), Some(e)) = (&r.best, &r.best_section, &r.best_objective) {
        let design = Design {
            section: *s,
            lug_count: r.best_lug_count,
        };
        let heading = if verdict.found_better {
            format!("Best section {best}")
        } else {
            format!("The section the search found, {best} (not better than the built-ins here)")
        };
        let _ = write!(
            h,
            "<h2>{}</h2><table><tr>{SECTION_HEAD}{WHEEL_HEAD}<th>{}</th>{}</tr>\
             <tr>{}{}<td>{}</td>{}</tr></table>",
            esc(&heading),
            o.key(),
            side_head(),
            section_cells(s),
            wheel_cells(r, &design),
            est(e, d),
            side_cells(&r.best_sides)
        );
    }
    h.push_str("<h2>Against the built-in sections (on the search's beds)</h2>\
                <p>Paired differences best − built-in over the beds both ran on, 95 % intervals, Holm over the four.</p>");
    let _ = write!(
        h,
        "<table><tr><th>built-in</th>{SECTION_HEAD}<th>{}</th><th>best − built-in</th>{}</tr>",
        o.key(),
        side_head()
    );
    for b in &r.builtins {
        let _ = write!(
            h,
            "<tr><td>{}</td>{}<td>{}</td><td>{}</td>{}</tr>",
            esc(&b.name),
            section_cells(&b.section),
            est(&b.objective, d),
            diff(&b.difference, d),
            side_cells(&b.sides)
        );
    }
    h.push_str("</table>");
    let _ = write!(
        h,
        "<h2>Runners-up ({}): not significantly different from the best</h2>\
         <p>Paired over their common beds, Holm over every candidate compared.</p>\
         <table><tr><th>candidate</th>{SECTION_HEAD}{WHEEL_HEAD}<th>best − it</th>{}</tr>",
        r.runners_up.len(),
        side_head()
    );
    for ru in &r.runners_up {
        let design = Design {
            section: ru.section,
            lug_count: ru.lug_count,
        };
        let _ = write!(
            h,
            "<tr><td>{}</td>{}{}<td>{}</td>{}</tr>",
            ru.name,
            section_cells(&ru.section),
            wheel_cells(r, &design),
            diff(&ru.difference, d),
            side_cells(&ru.sides)
        );
    }
    h.push_str("</table><h2>Objective against each parameter</h2>");
    for (stem, svg) in plots {
        if stem.starts_with("objective_vs_") {
            h.push_str(svg);
        }
    }
    h.push_str("<h2>Pareto front</h2>");
    if let Some((_, svg)) = plots.iter().find(|p| p.0 == "pareto") {
        h.push_str(svg);
    }
    let s = &r.simulations;
    let _ =
        write!(
        h,
        "<h2>The search</h2><p>{} candidates; simulations: {} in the search (budget {}{}), {} for \
         the built-ins, {} for the confirmation, {} in all; every candidate on {} beds would have \
         taken {}.</p><pre>{}</pre></body></html>",
        r.search.candidates.len(),
        s.search,
        s.budget,
        if r.search.budget_exhausted { ", reached" } else { "" },
        s.builtins,
        s.confirmation,
        s.total,
        r.config.search.beds_max,
        s.exhaustive,
        esc(&r.search.log.join("\n"))
    );
    h
}

/// The schema of study.json.
pub const SCHEMA: &str = "lugdem.optimise/1";

/// study.json: the schema, the scenario, the wall times (s), the verdict in words with whether the
/// best section found is the one to adopt (`found_better`, [`crate::optimise::verdict`]) and the
/// result; the CLI writes it,
/// the service stores it as the study's report (its beds are settled as the simulations need
/// them, so its `settle_wall_s` is null and `run_wall_s` counts both).
pub fn study_json(
    scenario: &Scenario,
    result: &StudyResult,
    settle_wall_s: Option<f64>,
    run_wall_s: f64,
) -> serde_json::Value {
    let verdict = crate::optimise::verdict::verdict(result);
    serde_json::json!({
        "schema": SCHEMA,
        "scenario": scenario,
        "settle_wall_s": settle_wall_s,
        "run_wall_s": run_wall_s,
        "verdict": verdict.sentence,
        "found_better": verdict.found_better,
        "result": result,
    })
}

/// The report's title: the preset, the objective and the condition, or the range's span.
pub fn title(scenario: &Scenario, objective: Objective) -> String {
    title_over(scenario, objective, None)
}

/// [`title`] over the conditions of a range (None: the scenario's own).
pub fn title_over(
    scenario: &Scenario,
    objective: Objective,
    conditions: Option<&crate::optimise::range::Conditions>,
) -> String {
    let at = match conditions.filter(|c| c.len() > 1) {
        Some(c) => {
            let (lo, hi) = crate::optimise::objective::span(&c.xs());
            let over = match c.mode {
                Mode::Pull => format!("pulls {lo}–{hi} N"),
                Mode::Slip => format!("slips {lo}–{hi}"),
            };
            format!("{over} ({} conditions)", c.len())
        }
        None => match scenario.wheel.mode {
            Mode::Pull => format!("pull {} N", scenario.wheel.pull_n),
            Mode::Slip => format!("slip {}", scenario.wheel.slip),
        },
    };
    format!(
        "Lug section optimisation — {}, {} at {at}",
        scenario.preset,
        objective.key(),
    )
}

/// Every file of a study: `candidates.csv`, `study.json`, `report.html`, `plots/*.svg`.
pub fn study_files(
    r: &StudyResult,
    study_json: &serde_json::Value,
    rim_radius_m: f64,
    title: &str,
) -> Result<Vec<(String, String)>> {
    let plots = plots(r);
    let mut files = vec![
        ("candidates.csv".to_string(), candidates_csv(r)),
        (
            "study.json".to_string(),
            serde_json::to_string_pretty(study_json)?,
        ),
        (
            "report.html".to_string(),
            report_html(r, &plots, rim_radius_m, title),
        ),
    ];
    for (stem, svg) in plots {
        files.push((format!("plots/{stem}.svg"), svg));
    }
    Ok(files)
}

/// The one file `name` of [`study_files`], rendering only what it needs (a page that serves one
/// file at a time, as the API does); None for a name that is not one of them.
pub fn study_file(
    r: &StudyResult,
    study_json: &serde_json::Value,
    rim_radius_m: f64,
    title: &str,
    name: &str,
) -> Result<Option<String>> {
    Ok(match name {
        "candidates.csv" => Some(candidates_csv(r)),
        "study.json" => Some(serde_json::to_string_pretty(study_json)?),
        "report.html" => Some(report_html(r, &plots(r), rim_radius_m, title)),
        _ => match name
            .strip_prefix("plots/")
            .and_then(|n| n.strip_suffix(".svg"))
        {
            Some(stem) => plots(r)
                .into_iter()
                .find(|(s, _)| s == stem)
                .map(|(_, svg)| svg),
            None => None,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optimise::analytic::Analytic;
    use crate::optimise::design::Wheel;
    use crate::optimise::family::Family;
    use crate::optimise::range::pulls;
    use crate::optimise::study::{self, Setup, StudyConfig};

    fn analytic_study() -> StudyResult {
        let family = Family::default();
        let a = Analytic::centred(family);
        let setup = Setup {
            config: StudyConfig::default(),
            space: Space {
                family,
                wheel: Wheel {
                    rim_radius_m: 0.21,
                    thickness_m: 0.01,
                    lug_count: 20,
                },
            },
            conditions: pulls(&[7.4], &[1.0]),
        };
        study::run(&a, &setup)
    }

    #[test]
    fn the_files_of_an_analytic_study_have_the_columns_the_report_leads_with_the_confirmation() {
        let r = analytic_study();
        let csv = candidates_csv(&r);
        let mut lines = csv.lines();
        assert_eq!(lines.next(), Some(CANDIDATE_COLUMNS));
        assert_eq!(lines.count(), r.search.candidates.len());
        let files = study_files(&r, &serde_json::json!({}), 0.21, "t").unwrap();
        let html = &files.iter().find(|f| f.0 == "report.html").unwrap().1;
        let confirm = html.find("Confirmation on fresh beds").unwrap();
        assert!(confirm < html.find("Sections on the rim").unwrap());
        // the verdict in words leads
        assert!(html.find("id=\"verdict\"").unwrap() < confirm);
        assert!(confirm < html.find("Against the built-in").unwrap());
        assert_eq!(
            files.iter().filter(|f| f.0.starts_with("plots/")).count(),
            PARAMETERS.len() + 1
        );
        // one file at a time, as the API serves them: the same text, and nothing else
        for (name, text) in &files {
            let one = study_file(&r, &serde_json::json!({}), 0.21, "t", name).unwrap();
            assert_eq!(one.as_deref(), Some(text.as_str()), "{name}");
        }
        for name in ["nope.txt", "plots/nope.svg", "plots/pareto"] {
            assert!(study_file(&r, &serde_json::json!({}), 0.21, "t", name)
                .unwrap()
                .is_none());
        }
        // the verdict first, once: the recommendation's sentence is the verdict's; and the side
        // figures beside the objective
        let lead = html.find("id=\"verdict\"").unwrap();
        assert!(lead < confirm);
        let sentence = &r.recommendation.as_ref().unwrap().lead;
        assert_eq!(sentence, &crate::optimise::verdict::verdict(&r).sentence);
        let shown = crate::render::escape::markup(sentence);
        assert_eq!(html.matches(shown.as_str()).count(), 1, "{sentence}");
        assert!(html.contains("P·v/(T·ω) (%)"));
    }

    /// A designer's study over two pulls with the lug count a variable (issue 27), on the
    /// analytic stand-in: study.json has both conditions and the confirmation pull by pull,
    /// the recommendation its three costs against the best built-in, candidates.csv every count
    /// within its bounds, the report the range's sections and its curves, the interaction of
    /// count and height among the plots.
    #[test]
    fn a_study_over_two_pulls_with_the_lug_count_reports_each_pull_its_costs_and_curves() {
        use crate::optimise::analytic::RangeModel;
        let mut family = Family::default();
        family.bounds.lug_count = Some([16, 22]);
        let a = Analytic {
            range: Some(RangeModel {
                x_span: [2.0, 6.0],
                counts: [16, 22],
                base_count: 20,
                count_optimum: [17.0, 21.0],
                count_curvature: 4.0,
                power_peak: 0.6,
                power_peak_xi: 0.4,
                power_curvature: 0.3,
                slip: [0.05, 0.4, 0.3],
                slip_sd: 0.005,
            }),
            ..Analytic::centred(family)
        };
        let config = StudyConfig {
            family,
            objective: Objective::Figure {
                figure: Figure::PowerEfficiency,
                statistic: Statistic::Mean,
            },
            ..StudyConfig::default()
        };
        let setup = Setup {
            config,
            space: Space {
                family,
                wheel: Wheel {
                    rim_radius_m: 0.21,
                    thickness_m: 0.01,
                    lug_count: 20,
                },
            },
            conditions: pulls(&[2.0, 6.0], &[1.0, 1.0]),
        };
        let r = study::run(&a, &setup);
        let files = study_files(&r, &serde_json::json!({ "result": &r }), 0.21, "t").unwrap();
        let file = |name: &str| &files.iter().find(|f| f.0 == name).unwrap().1;
        let json: serde_json::Value = serde_json::from_str(file("study.json")).unwrap();
        let j = &json["result"];
        assert_eq!(j["conditions"]["list"].as_array().unwrap().len(), 2);
        let c = &j["confirmation"];
        assert_eq!(c["by_condition"].as_array().unwrap().len(), 2);
        assert_eq!(c["by_condition"][1]["condition"], "6 N");
        let rec = &j["recommendation"];
        assert_eq!(rec["costs"].as_array().unwrap().len(), 3);
        assert_eq!(rec["against"], c["builtin"]);
        let csv = file("candidates.csv");
        let mut rows = csv::Reader::from_reader(csv.as_bytes());
        let at = rows
            .headers()
            .unwrap()
            .iter()
            .position(|h| h == "lug_count")
            .unwrap();
        for row in rows.records() {
            let n: usize = row.unwrap()[at].parse().unwrap();
            assert!((16..=22).contains(&n), "{n} lugs");
        }
        let html = file("report.html");
        assert!(html.contains("Across the range"));
        assert_eq!(
            html.contains("What to try next"),
            !rec["next"].as_array().unwrap().is_empty()
        );
        for stem in [
            "curve_power_efficiency",
            "curve_slip",
            "candidate_curves",
            "interaction",
        ] {
            assert!(
                file(&format!("plots/{stem}.svg")).starts_with("<svg"),
                "{stem}"
            );
        }
    }

    /// A study.json written before the range (issue 15's: no side figures, wheel, operating
    /// points or recommendation) is still read and drawn: the service serves old studies' files.
    #[test]
    fn a_study_json_from_before_the_range_is_read_and_drawn() {
        let r = analytic_study();
        let mut v = serde_json::to_value(&r).unwrap();
        for k in ["best_sides", "wheel", "recommendation", "operating_points"] {
            v.as_object_mut().unwrap().remove(k);
        }
        for (list, keys) in [
            ("builtins", &["sides"][..]),
            ("runners_up", &["sides", "objective"][..]),
        ] {
            for x in v[list].as_array_mut().unwrap() {
                for k in keys {
                    x.as_object_mut().unwrap().remove(*k);
                }
            }
        }
        for k in ["sides", "best_runs", "builtin_runs"] {
            v["confirmation"].as_object_mut().unwrap().remove(k);
        }
        let old: StudyResult = serde_json::from_value(v).unwrap();
        assert!(old.recommendation.is_none());
        let html = report_html(&old, &plots(&old), 0.21, "t");
        assert!(html.contains("Confirmation on fresh beds"));
        assert_eq!(
            candidates_csv(&old).lines().count(),
            old.search.candidates.len() + 1
        );
    }
}
