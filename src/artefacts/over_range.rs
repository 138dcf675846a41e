//! The files of a comparison over a working range ([`crate::compare::over_range`]): what `lugdem
//! sweep` writes beside the single-condition comparison when it ran more than one pull.
//!
//! * `comparison_range.json`: the comparison as computed (the objective, the conditions with
//!   their weights, the rows, the pairs, the verdicts, each lug's curve with its band);
//! * `comparison_range.md`: the verdict of each load first, then per lug the objective over the
//!   range (mean ± 95 % half-width, n, group letters, rank) beside its slip, sinkage and power
//!   efficiency averaged over the range — what a figure that wins costs;
//! * `plots/comparison_range.svg`: each lug's figure in every condition with its 95 % band.

use std::fmt::Write as _;

use crate::compare::over_range::RangeComparison;
use crate::compare::verdict::value;
use crate::figures::Figure;
use crate::optimise::curve::SIDE_FIGURES;
use crate::render::scatter::scatter_svg;

use super::design_report::curve_groups;

/// (file name, contents) of the comparison over the range.
pub fn files(c: &RangeComparison) -> Result<Vec<(String, String)>, serde_json::Error> {
    Ok(vec![
        (
            "comparison_range.json".into(),
            serde_json::to_string_pretty(c)?,
        ),
        ("comparison_range.md".into(), markdown(c)),
        ("plots/comparison_range.svg".into(), chart(c)),
    ])
}

/// The markdown table (module docs).
pub fn markdown(c: &RangeComparison) -> String {
    let f = c.comparison.rank_by;
    let mut s = format!("# Lugs over the range: {}\n\n", c.label);
    for v in &c.verdicts {
        let _ = writeln!(s, "**{v}**\n");
    }
    let conditions: Vec<String> = c
        .conditions
        .list
        .iter()
        .map(|k| format!("{} (weight {})", c.conditions.label(k), k.weight))
        .collect();
    let _ = writeln!(s, "Conditions: {}.\n", conditions.join(", "));
    let sides: Vec<Figure> = SIDE_FIGURES.into_iter().filter(|&g| g != f).collect();
    let mut head = format!("| lug | load (N) | {} | n | group | rank |", c.label);
    let mut rule = "|---|---:|---:|---:|---|---:|".to_string();
    for g in &sides {
        let _ = write!(head, " {} over the range |", g.column_title());
        rule.push_str("---:|");
    }
    let _ = writeln!(s, "{head}\n{rule}");
    for r in &c.comparison.rows {
        let e = r.estimate(f);
        let _ = write!(
            s,
            "| {} | {} | {} | {} | {} | {} |",
            r.lug,
            r.vertical_load_n,
            value(f, &e),
            e.n,
            r.group,
            r.rank.map_or("–".into(), |k| k.to_string())
        );
        for &g in &sides {
            let _ = write!(s, " {} |", value(g, &r.estimate(g)));
        }
        s.push('\n');
    }
    if !c.incomplete.is_empty() {
        let left: Vec<String> = c
            .incomplete
            .iter()
            .map(|(lug, n)| format!("{lug} {n}"))
            .collect();
        let _ = writeln!(
            s,
            "\nBeds left out for want of a run in every condition: {}.",
            left.join(", ")
        );
    }
    s
}

/// Each lug's curve over the range with its band (a notice when nothing has a value).
pub fn chart(c: &RangeComparison) -> String {
    let Some(first) = c.curves.first() else {
        return crate::render::plot::notice_svg("over the range", "no lug ran in every condition");
    };
    let figure = first.curve.figure;
    let loads = c
        .curves
        .iter()
        .any(|k| k.vertical_load_n != first.vertical_load_n);
    let groups: Vec<_> = c
        .curves
        .iter()
        .flat_map(|k| {
            let mut one = k.curve.clone();
            if loads {
                one.name = format!("{} at {} N", one.name, k.vertical_load_n);
            }
            curve_groups(&one, 5)
        })
        .collect();
    let title = format!("{} over the range", figure.label());
    scatter_svg(
        &title,
        c.conditions.axis_label(),
        &figure.si_label(),
        &groups,
    )
    .unwrap_or_else(|e| crate::render::plot::notice_svg(&title, &e.to_string()))
}
