//! The designer's part of an optimisation report (issue 27), beside the search's own sections in
//! [`super::optimise`]: the study's verdict as its lead line, then what backs it — adopt or keep,
//! against which built-in, by how much and how sure, what the best costs in slip, sinkage and
//! power; each design's curve over the range with its 95 % band and its operating point marked;
//! condition by condition, where each is better; the lug count against the height (fewer, taller
//! lugs against more, shorter); what to try next. Drawn from [`StudyResult::recommendation`],
//! its confirmation and its candidates, by pure functions.
//!
//! A band is drawn as the outline of mean ± half-width over the conditions (the scatter chart
//! of [`crate::render::scatter`] joins a group's points in order: the upper ends left to right,
//! then the lower ends back).

use std::fmt::Write as _;

use crate::figures::Figure;
use crate::optimise::confirm::Confirmation;
use crate::optimise::curve::{curve, Curve, Side, SIDE_FIGURES};
use crate::optimise::design::Space;
use crate::optimise::operating::OperatingPoint;
use crate::optimise::range::Conditions;
use crate::optimise::recommend::shown;
use crate::optimise::study::{Difference, Estimate, StudyResult};
use crate::optimise::verdict::StudyVerdict;
use crate::render::escape::markup;
use crate::render::plot::notice_svg;
use crate::render::scatter::{scatter_svg, scatter_svg_ticks, PointGroup, XTicks};

/// Most candidates drawn on the chart of every candidate's curve (the best first, then by the
/// objective).
pub const CURVES_DRAWN: usize = 8;

/// `x` of figure `f` (SI) ± its half-width in the figure's display unit: `82.4 ± 1.0 %`.
fn show(f: Figure, e: &Estimate) -> String {
    let unit = f.entry().display_unit;
    let unit = if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    };
    match e.ci95 {
        Some(h) if e.mean.is_finite() => format!(
            "{} ± {}{unit} (n = {})",
            f.display(e.mean),
            f.display(h),
            e.n
        ),
        _ => format!("{}{unit} (n = {})", f.display(e.mean), e.n),
    }
}

/// A difference of figure `f` in its display unit (a percentage's in points), with its p.
fn show_diff(f: Figure, d: &Difference) -> String {
    let e = f.entry();
    let unit = match e.display_unit {
        "" => String::new(),
        "%" => " points".into(),
        u => format!(" {u}"),
    };
    let ci = d.ci95.map_or(String::new(), |h| {
        format!(" ± {:.*}", e.digits, h * e.display_scale)
    });
    let p = d.p_holm.or(d.p).map_or("–".into(), |p| format!("{p:.3}"));
    format!(
        "{:+.*}{ci}{unit} (n = {}, p = {p}{})",
        e.digits,
        d.mean * e.display_scale,
        d.n,
        if d.significant { ", significant" } else { "" }
    )
}

/// Column heads of the side figures.
pub fn side_head() -> String {
    SIDE_FIGURES
        .iter()
        .map(|f| format!("<th>{}</th>", markup(&f.column_title())))
        .collect()
}

/// Cells of the side figures (slip, sinkage, power efficiency over the range).
pub fn side_cells(sides: &[Side]) -> String {
    SIDE_FIGURES
        .iter()
        .map(|f| {
            let text = sides
                .iter()
                .find(|s| s.figure == *f)
                .map_or("–".into(), |s| show(*f, &s.estimate));
            format!("<td>{text}</td>")
        })
        .collect()
}

/// The lead line: the study's verdict, its one sentence ([`crate::optimise::verdict`]), marked
/// adopt or keep.
pub fn lead_html(r: &StudyResult, v: &StudyVerdict) -> String {
    let class = match &r.recommendation {
        Some(rec) if rec.adopt => "lead adopt",
        Some(_) => "lead keep",
        None => "lead",
    };
    format!(
        "<p class=\"{class}\" id=\"verdict\"><b>{}</b></p>",
        markup(&v.sentence)
    )
}

/// The designer's sections (module docs); `plots` are the report's charts by stem.
pub fn sections_html(r: &StudyResult, plots: &[(String, String)]) -> String {
    let mut h = String::new();
    let Some(rec) = &r.recommendation else {
        return h;
    };
    let o = r.config.objective;
    h.push_str("<h2>Recommendation</h2>");
    if rec.best.is_empty() {
        // no candidate survived: the lead line has said which built-in to keep and why
        next_html(&mut h, &rec.next);
        return h;
    }
    let _ = write!(
        h,
        "<p><b>{}</b>{}.</p>",
        if rec.adopt {
            format!("Adopt {}", markup(&rec.best))
        } else {
            format!("Keep {}", markup(&rec.recommended))
        },
        rec.against.as_ref().map_or(String::new(), |b| format!(
            " — the best found, {}, against the best built-in, {}, on {}",
            markup(&rec.best),
            markup(b),
            rec.on
        ))
    );
    if let Some(d) = &rec.advantage {
        let _ = write!(
            h,
            "<p>{} over the range, best − built-in: <b>{}</b> (n = {}, p = {}).</p>",
            markup(&o.label()),
            markup(&shown(o, d)),
            d.n,
            d.p.map_or("–".into(), |p| format!("{p:.3}"))
        );
    }
    if let Some(w) = &rec.worst {
        let _ = write!(
            h,
            "<p>Where it gains least, {}: {} {}.</p>",
            markup(&w.condition),
            markup(w.figure.label()),
            markup(&show_diff(w.figure, &w.difference))
        );
    }
    for (label, list) in [
        ("Significantly better at", &rec.better_at),
        ("Significantly worse at", &rec.worse_at),
    ] {
        if !list.is_empty() {
            let _ = write!(h, "<p>{label}: {}.</p>", markup(&list.join(", ")));
        }
    }
    if let Some(c) = &r.confirmation {
        h.push_str(&costs_table(c));
        h.push_str(&limits_table(c));
    }
    if let Some(conditions) = &r.conditions {
        h.push_str("<h2>Across the range</h2>");
        let _ = write!(
            h,
            "<p>Each design's mean over its beds in every condition with the 95 % band \
             (the outline of mean ± half-width), on {}; a peak found is marked with its 95 % \
             interval.</p>",
            if r.confirmation.is_some() {
                "the confirmation's fresh beds"
            } else {
                "the search's beds"
            }
        );
        for (stem, svg) in plots {
            if stem.starts_with("curve_") {
                h.push_str(svg);
            }
        }
        if let Some((_, svg)) = plots.iter().find(|p| p.0 == "candidate_curves") {
            h.push_str(svg);
        }
        if let Some(c) = &r.confirmation {
            h.push_str(&by_condition_table(conditions, c));
        }
    }
    if !r.operating_points.is_empty() {
        h.push_str(&operating_table(&r.operating_points));
    }
    if let Some((_, svg)) = plots.iter().find(|p| p.0 == "interaction") {
        h.push_str("<h2>Lug count and height</h2>");
        h.push_str(svg);
        h.push_str(&interaction_table(r));
    }
    next_html(&mut h, &rec.next);
    h
}

/// What to try next, one item a line (nothing when there is none).
fn next_html(h: &mut String, next: &[String]) {
    if next.is_empty() {
        return;
    }
    h.push_str("<h2>What to try next</h2><ul>");
    for line in next {
        let _ = write!(h, "<li>{}</li>", markup(line));
    }
    h.push_str("</ul>");
}

fn costs_table(c: &Confirmation) -> String {
    let mut h = format!(
        "<table><tr><th>on the fresh beds, over the range</th><th>best</th><th>{}</th>\
         <th>best − built-in</th></tr>",
        markup(&c.builtin)
    );
    for s in &c.sides {
        let _ = write!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            markup(&s.figure.axis_label()),
            show(s.figure, &s.best),
            show(s.figure, &s.builtin),
            show_diff(s.figure, &s.difference)
        );
    }
    h.push_str("</table>");
    h
}

fn limits_table(c: &Confirmation) -> String {
    if c.limits.is_empty() {
        return String::new();
    }
    let mut h = "<h3>Limits on the fresh beds</h3><table><tr><th>limit</th><th>the best's \
                 excess (&gt; 0 breaks it)</th><th>met</th></tr>"
        .to_string();
    for l in &c.limits {
        let ci = l
            .excess
            .ci95
            .map_or(String::new(), |x| format!(" ± {x:.4}"));
        let _ = write!(
            h,
            "<tr><td>{}</td><td>{:+.4}{ci} (n = {})</td><td>{}</td></tr>",
            markup(&l.limit),
            l.excess.mean,
            l.excess.n,
            if l.met { "yes" } else { "no" }
        );
    }
    h.push_str("</table>");
    h
}

fn by_condition_table(conditions: &Conditions, c: &Confirmation) -> String {
    let Some(first) = c.by_condition.first() else {
        return String::new();
    };
    let f = first.figure;
    let mut h = format!(
        "<h3>Condition by condition ({}, Holm over the {} conditions)</h3><table><tr>\
         <th>{}</th><th>best</th><th>{}</th><th>best − built-in</th></tr>",
        markup(f.label()),
        conditions.len(),
        markup(conditions.axis_label()),
        markup(&c.builtin)
    );
    for d in &c.by_condition {
        let _ = write!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            markup(&d.condition),
            show(f, &d.best),
            show(f, &d.builtin),
            show_diff(f, &d.difference)
        );
    }
    h.push_str("</table>");
    h
}

fn operating_table(points: &[OperatingPoint]) -> String {
    let mut h = "<h2>Operating point</h2><p>Where each figure peaks: a parabola fitted on each \
                 bed, its vertex averaged over the beds where it lies inside the range, with \
                 its 95 % interval; beds where the figure still rises at an end are \
                 counted, not averaged.</p><table><tr><th>design</th><th>figure</th>\
                 <th>over</th><th>at</th><th>peaks at</th><th>peak value</th><th>beds \
                 (beyond low / high end)</th></tr>"
        .to_string();
    for p in points {
        let at = |e: &Option<Estimate>, digits: usize| {
            e.map_or("beyond the range".into(), |e| match e.ci95 {
                Some(h) => format!("{:.digits$} ± {h:.digits$} (n = {})", e.mean, e.n),
                None => format!("{:.digits$} (n = {})", e.mean, e.n),
            })
        };
        let value = p.peak_value.map_or("–".into(), |e| show(p.figure, &e));
        let _ = write!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{} {}–{}</td><td>{}</td><td>{}</td><td>{}</td>\
             <td>{} ({} / {})</td></tr>",
            markup(&p.design),
            markup(p.figure.label()),
            markup(&p.variable),
            p.range[0],
            p.range[1],
            markup(p.at.as_deref().unwrap_or("")),
            at(&p.peak_at, 3),
            value,
            p.beds,
            p.below,
            p.above
        );
    }
    h.push_str("</table>");
    h
}

/// (lug count, height, mean objective over the first `beds_first` beds) of every candidate that
/// ran on them.
fn interaction_points(r: &StudyResult) -> Vec<(f64, f64, f64)> {
    let goal = goal_of(r);
    let n0 = r.config.search.beds_first;
    r.search
        .candidates
        .iter()
        .filter_map(|c| {
            let s = goal.sample(&c.figures, n0);
            (s.n >= n0 && s.mean.is_finite())
                .then(|| (c.lug_count.unwrap_or(0) as f64, c.section.height_m, s.mean))
        })
        .collect()
}

/// The candidates split by height at the median and by lug count at the median: the mean
/// objective of each quarter (over the first `beds_first` beds), with its count.
fn interaction_table(r: &StudyResult) -> String {
    let pts = interaction_points(r);
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
    };
    let (mn, mh) = (
        median(pts.iter().map(|p| p.0).collect()),
        median(pts.iter().map(|p| p.1).collect()),
    );
    let mut h = format!(
        "<table><tr><th>mean {} (candidates)</th><th>height &lt; {:.1} mm</th>\
         <th>height ≥ {:.1} mm</th></tr>",
        markup(&r.config.objective.key()),
        mh * 1e3,
        mh * 1e3
    );
    for (label, few) in [
        (format!("fewer than {mn} lugs"), true),
        (format!("{mn} lugs or more"), false),
    ] {
        let _ = write!(h, "<tr><th>{label}</th>");
        for tall in [false, true] {
            let v: Vec<f64> = pts
                .iter()
                .filter(|p| (p.0 < mn) == few && (p.1 >= mh) == tall)
                .map(|p| p.2)
                .collect();
            let cell = if v.is_empty() {
                "–".into()
            } else {
                format!(
                    "{:.4} ({})",
                    v.iter().sum::<f64>() / v.len() as f64,
                    v.len()
                )
            };
            let _ = write!(h, "<td>{cell}</td>");
        }
        h.push_str("</tr>");
    }
    h.push_str("</table>");
    h
}

/// The study's objective and conditions as the search read them (the limits are not needed to
/// read values).
pub(crate) fn goal_of(r: &StudyResult) -> crate::optimise::objective::Goal {
    crate::optimise::objective::Goal {
        objective: r.config.objective,
        conditions: conditions_of(r),
        limits: Vec::new(),
    }
}

/// The study's conditions: those stored, or its scenario's one (any values: one condition is
/// read the same whatever it is).
fn conditions_of(r: &StudyResult) -> Conditions {
    r.conditions.clone().unwrap_or(Conditions {
        mode: crate::wheel::spec::Mode::Pull,
        list: vec![crate::optimise::range::Condition {
            x: f64::NAN,
            angular_velocity_deg_s: f64::NAN,
            weight: 1.0,
        }],
        omega_varies: false,
    })
}

fn chart(name: &str, svg: Result<String, crate::render::ReportError>) -> String {
    svg.unwrap_or_else(|e| notice_svg(name, &e.to_string()))
}

/// A curve split by angular velocity (itself when ω does not vary), each named by its ω.
fn at_each_omega(c: &Curve, conditions: &Conditions) -> Vec<Curve> {
    if !conditions.omega_varies {
        return vec![c.clone()];
    }
    conditions
        .omegas()
        .into_iter()
        .map(|w| Curve {
            name: format!("{} at {w} °/s", c.name),
            figure: c.figure,
            points: c
                .points
                .iter()
                .filter(|p| p.angular_velocity_deg_s == w)
                .cloned()
                .collect(),
        })
        .collect()
}

/// A curve against the angular velocity at each pull or slip, named by it.
fn over_omega(c: &Curve, conditions: &Conditions) -> Vec<Curve> {
    conditions
        .xs()
        .into_iter()
        .map(|x| Curve {
            name: format!("{} at {}", c.name, conditions.x_label(x)),
            figure: c.figure,
            points: c
                .points
                .iter()
                .filter(|p| p.x == x)
                .map(|p| crate::optimise::curve::CurvePoint {
                    x: p.angular_velocity_deg_s,
                    ..p.clone()
                })
                .collect(),
        })
        .collect()
}

/// The groups of one design's curve: its means joined, and its band's outline.
pub(crate) fn curve_groups(c: &Curve, size: u32) -> Vec<PointGroup> {
    let pts: Vec<&crate::optimise::curve::CurvePoint> = c
        .points
        .iter()
        .filter(|p| p.estimate.mean.is_finite())
        .collect();
    let mean: Vec<(f64, f64)> = pts.iter().map(|p| (p.x, p.estimate.mean)).collect();
    let up: Vec<(f64, f64)> = pts
        .iter()
        .filter_map(|p| p.estimate.ci95.map(|h| (p.x, p.estimate.mean + h)))
        .collect();
    let down: Vec<(f64, f64)> = pts
        .iter()
        .rev()
        .filter_map(|p| p.estimate.ci95.map(|h| (p.x, p.estimate.mean - h)))
        .collect();
    let mut out = vec![PointGroup {
        name: c.name.clone(),
        points: mean,
        size,
        joined: true,
    }];
    if !up.is_empty() {
        let mut band = up.clone();
        band.extend(down);
        band.push(up[0]);
        out.push(PointGroup {
            name: format!("{} 95 % band", c.name),
            points: band,
            size: 1,
            joined: true,
        });
    }
    out
}

/// The charts of the designer's sections, (file stem, SVG): `curve_<figure>` for the objective's
/// figure and the side figures (more than one condition), `candidate_curves`, and
/// `interaction` (the lug count varies).
pub fn plots(r: &StudyResult) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let Some(conditions) = &r.conditions else {
        return interaction_plot(r).into_iter().collect();
    };
    let goal = goal_of(r);
    let curves: Vec<Curve> = match &r.confirmation {
        Some(c) if !c.curves.is_empty() => c.curves.clone(),
        _ => r
            .best
            .as_ref()
            .and_then(|b| r.search.candidates.iter().find(|c| &c.name == b))
            .map_or(Vec::new(), |best| {
                let first = goal.objective.run_figure();
                let mut figures = vec![first];
                figures.extend(SIDE_FIGURES.iter().copied().filter(|&f| f != first));
                figures
                    .into_iter()
                    .map(|f| curve(&best.name, f, conditions, &best.figures))
                    .collect()
            }),
    };
    let mut figures: Vec<Figure> = Vec::new();
    for c in &curves {
        if !figures.contains(&c.figure) {
            figures.push(c.figure);
        }
    }
    for (k, f) in figures.into_iter().enumerate() {
        let mut groups = Vec::new();
        for c in curves.iter().filter(|c| c.figure == f) {
            for one in at_each_omega(c, conditions) {
                groups.extend(curve_groups(&one, 5));
            }
        }
        for p in r
            .operating_points
            .iter()
            .filter(|p| p.figure == f && p.variable == conditions.variable())
        {
            if let (Some(x), Some(y)) = (p.peak_at, p.peak_value) {
                let h = x.ci95.unwrap_or(0.0);
                let at = p.at.as_ref().map_or(String::new(), |a| format!(" at {a}"));
                groups.push(PointGroup {
                    name: format!("peak of {}{at} (95 %)", p.design),
                    points: vec![(x.mean - h, y.mean), (x.mean, y.mean), (x.mean + h, y.mean)],
                    size: 6,
                    joined: true,
                });
            }
        }
        let title = format!("{} over the range", f.label());
        let svg = scatter_svg(&title, conditions.axis_label(), &f.si_label(), &groups);
        out.push((format!("curve_{}", f.key()), chart(&title, svg)));
        // the angular-velocity dependence of the objective's figure, at each pull or slip
        if k == 0 && conditions.omegas().len() > 1 {
            let groups: Vec<PointGroup> = curves
                .iter()
                .filter(|c| c.figure == f)
                .flat_map(|c| over_omega(c, conditions))
                .flat_map(|c| curve_groups(&c, 5))
                .collect();
            let title = format!("{} against the angular velocity", f.label());
            let svg = scatter_svg(&title, "angular velocity (°/s)", &f.si_label(), &groups);
            out.push((format!("omega_{}", f.key()), chart(&title, svg)));
        }
    }
    let n0 = r.config.search.beds_first;
    let sign = goal.objective.sign();
    let mut drawn: Vec<&crate::optimise::search::Candidate> = r
        .search
        .candidates
        .iter()
        .filter(|c| c.figures.len() >= n0 && goal.sample(&c.figures, n0).mean.is_finite())
        .collect();
    drawn.sort_by(|a, b| {
        let first = |c: &crate::optimise::search::Candidate| Some(&c.name) != r.best.as_ref();
        first(a).cmp(&first(b)).then(
            (sign * goal.sample(&b.figures, n0).mean)
                .total_cmp(&(sign * goal.sample(&a.figures, n0).mean)),
        )
    });
    let figure = goal.objective.run_figure();
    let groups: Vec<PointGroup> = drawn
        .iter()
        .take(CURVES_DRAWN)
        .map(|c| {
            let cv = curve(&c.name, figure, conditions, &c.figures[..n0]);
            PointGroup {
                name: c.name.clone(),
                points: cv.points.iter().map(|p| (p.x, p.estimate.mean)).collect(),
                size: if Some(&c.name) == r.best.as_ref() {
                    6
                } else {
                    3
                },
                joined: true,
            }
        })
        .collect();
    let title = format!(
        "{} of the leading candidates (means of the first {n0} beds)",
        figure.label()
    );
    let svg = scatter_svg(&title, conditions.axis_label(), &figure.si_label(), &groups);
    out.push(("candidate_curves".into(), chart(&title, svg)));
    out.extend(interaction_plot(r));
    out
}

/// The objective against the lug count, candidates split at the median height: fewer, taller
/// lugs against more, shorter (None when the count does not vary).
fn interaction_plot(r: &StudyResult) -> Option<(String, String)> {
    r.config.family.bounds.lug_count?;
    let n0 = r.config.search.beds_first;
    let pts = interaction_points(r);
    let mut hs: Vec<f64> = pts.iter().map(|p| p.1).collect();
    hs.sort_by(f64::total_cmp);
    let mh = hs.get(hs.len() / 2).copied().unwrap_or(f64::NAN);
    let group = |tall: bool, name: String| PointGroup {
        name,
        points: pts
            .iter()
            .filter(|p| (p.1 >= mh) == tall)
            .map(|p| (p.0, p.2))
            .collect(),
        size: 5,
        joined: false,
    };
    let title = format!(
        "{} against the lug count (means of the first {n0} beds)",
        r.config.objective.label()
    );
    let svg = scatter_svg_ticks(
        &title,
        "lug count",
        &r.config.objective.label(),
        &[
            group(false, format!("height < {:.1} mm", mh * 1e3)),
            group(true, format!("height ≥ {:.1} mm", mh * 1e3)),
        ],
        XTicks::Whole,
    );
    Some(("interaction".into(), chart(&title, svg)))
}

/// The wheel's rubber and spacing of a candidate, for the tables: `57.3 mm · 40.0 cm³`.
pub fn wheel_cells(r: &StudyResult, c: &crate::optimise::design::Design) -> String {
    let Some(wheel) = r.wheel else {
        return "<td>–</td><td>–</td><td>–</td>".into();
    };
    let space = Space {
        family: r.config.family,
        wheel,
    };
    format!(
        "<td>{}</td><td>{:.1}</td><td>{:.1}</td>",
        space.count_of(c),
        space.spacing_m(c) * 1e3,
        space.rubber_volume_m3(c) * 1e6
    )
}

/// Column heads of [`wheel_cells`].
pub const WHEEL_HEAD: &str = "<th>lugs</th><th>spacing (mm)</th><th>rubber (cm³)</th>";
