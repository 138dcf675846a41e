//! The files of a sequential comparison ([`crate::compare::sequential`]), which `lugdem sweep
//! --until-decided` writes instead of the fixed comparison's (whose groups would test the
//! unequal beds as if their number had been fixed in advance):
//!
//! * `sequential.json`: the plan and, per condition, the lugs (beds, mean, 95 % interval, group),
//!   every pair's decision and the looks;
//! * `sequential.csv`: one row per lug and condition, the columns of `sequential.json`'s lugs;
//! * `sequential.md`: each condition's verdict in words first, then its lugs, its pairs and its
//!   looks.

use std::fmt::Write as _;

use serde::Serialize;

use super::csv::to_csv;
use crate::compare::sequential::{verdict, Decision, Plan, SequentialCondition};

/// What `sequential.json` holds.
#[derive(Serialize)]
struct Document<'a> {
    plan: Plan,
    conditions: &'a [SequentialCondition],
}

/// One line of `sequential.csv`.
#[derive(Serialize)]
struct CsvRow<'a> {
    vertical_load_n: f64,
    pull_n: f64,
    lug: &'a str,
    beds: usize,
    mean: f64,
    ci95: Option<f64>,
    group: &'a str,
}

/// (file name, contents) of the sequential comparison.
pub fn files(
    conditions: &[SequentialCondition],
    plan: Plan,
) -> Result<Vec<(String, String)>, serde_json::Error> {
    let rows: Vec<CsvRow> = conditions
        .iter()
        .flat_map(|c| {
            c.lugs.iter().map(|l| CsvRow {
                vertical_load_n: c.vertical_load_n,
                pull_n: c.pull_n,
                lug: &l.lug,
                beds: l.beds,
                mean: l.mean,
                ci95: l.ci95,
                group: &l.group,
            })
        })
        .collect();
    Ok(vec![
        (
            "sequential.json".into(),
            serde_json::to_string_pretty(&Document { plan, conditions })?,
        ),
        ("sequential.csv".into(), to_csv(&rows)),
        ("sequential.md".into(), markdown(conditions, plan)),
    ])
}

/// The report in Markdown (module docs).
pub fn markdown(conditions: &[SequentialCondition], plan: Plan) -> String {
    let f = plan.rank_by;
    let mut s = format!(
        "# Sequential comparison by {}\n\nLooks at {} to {} beds, family-wise α = {} per \
         condition over all looks, futility at {:.0} % power.\n\n",
        f.label(),
        plan.first_beds,
        plan.max_beds,
        plan.alpha,
        100.0 * plan.power
    );
    for c in conditions {
        let _ = writeln!(s, "**{}**\n", verdict(c, plan));
        let _ = writeln!(
            s,
            "| lug | beds | {} | ± 95 % | group |\n|---|---:|---:|---:|---|",
            f.column_title()
        );
        for l in &c.lugs {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} |",
                l.lug,
                l.beds,
                f.display(l.mean),
                l.ci95.map_or("–".into(), |h| f.display(h)),
                l.group
            );
        }
        let _ = writeln!(
            s,
            "\n| pair | decision | beds | difference | p | level |\n|---|---|---:|---:|---:|---:|"
        );
        for p in &c.pairs {
            let decision = match p.decision {
                Decision::Apart => "told apart",
                Decision::Futile => "alike (futile)",
                Decision::BedsRanOut => "alike (beds ran out)",
                Decision::Open => "open",
            };
            let _ = writeln!(
                s,
                "| {} − {} | {decision} | {} | {} | {} | {:.2e} |",
                p.a,
                p.b,
                p.beds,
                f.display(p.mean),
                p.p_value.map_or("–".into(), |p| format!("{p:.2e}")),
                p.level
            );
        }
        let _ = writeln!(
            s,
            "\n| look at beds | α spent | open | told apart | futile | go on |\n|---:|---:|---:|---:|---:|---|"
        );
        for l in &c.looks {
            let _ = writeln!(
                s,
                "| {} | {:.4} | {} | {} | {} | {} |",
                l.beds,
                l.alpha_spent,
                l.open,
                l.apart,
                l.futile,
                if l.continuing.is_empty() {
                    "–".to_string()
                } else {
                    l.continuing.join(", ")
                }
            );
        }
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compare::sequential::{Plan, Sequential};
    use crate::compare::Replicate;
    use crate::figures::{Figure, FigureValues};

    /// A designer reading the files of a sequential comparison of two clearly different lugs:
    /// the verdict first, the CSV one row per lug with its beds and group, the JSON the plan.
    #[test]
    fn the_files_lead_with_the_verdict_and_the_csv_has_a_row_per_lug() {
        let plan = Plan::new(3, 6, 0.05, 0.8, Figure::TractiveEfficiency).unwrap();
        let lugs = ["wide".to_string(), "narrow".to_string()];
        let mut s = Sequential::new(plan, &lugs, &[(40.0, 7.4)]).unwrap();
        let mut reps = Vec::new();
        for r in s.first_requests() {
            let e = if r.lug == "wide" { 0.9 } else { 0.6 } + 0.001 * r.replicate as f64;
            let noise = if r.replicate == 1 { 0.002 } else { 0.0 };
            reps.push(Replicate {
                lug: r.lug.clone(),
                vertical_load_n: 40.0,
                pull_n: 7.4,
                bed_seed: r.replicate as u64,
                pull_held: true,
                figures: FigureValues::default().with(Figure::TractiveEfficiency, e + noise),
            });
        }
        assert!(s.look(&reps).is_empty());
        let result = s.result(&reps);
        let files = files(&result, plan).unwrap();
        let md = &files.iter().find(|f| f.0 == "sequential.md").unwrap().1;
        let verdict_at = md.find("**At 7.4 N on 40 N").unwrap();
        assert!(verdict_at < md.find("| lug | beds").unwrap());
        assert!(md.contains("6 of 12 planned beds run (50 %)"), "{md}");
        let csv = &files.iter().find(|f| f.0 == "sequential.csv").unwrap().1;
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], "vertical_load_n,pull_n,lug,beds,mean,ci95,group");
        assert!(lines[1].starts_with("40.0,7.4,wide,3,") && lines[1].ends_with(",a"));
        assert!(lines[2].starts_with("40.0,7.4,narrow,3,") && lines[2].ends_with(",b"));
        let json: serde_json::Value =
            serde_json::from_str(&files.iter().find(|f| f.0 == "sequential.json").unwrap().1)
                .unwrap();
        assert_eq!(json["plan"]["max_beds"], 6);
        assert_eq!(json["conditions"][0]["pairs"][0]["decision"], "apart");
    }
}
