//! A sweep's tables and plots: pull–slip and sinkage–pull per lug, and the lug comparison.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};

use crate::render::{grouped_bar_chart_svg, line_chart_svg, Chart, Series};
use crate::wheel::sweep::Row;

/// The rows as CSV.
pub fn rows_csv(rows: &[Row]) -> String {
    super::csv::to_csv(rows)
}

/// A plain-text table, for the terminal and the README.
pub fn rows_table(rows: &[Row]) -> String {
    let mut s = String::from(
        "| lug | pull (N) | slip | sinkage (mm) | thrust T (N) | rolling resistance R (N) | tractive force F (N) | F/T |\n|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {:.3} ± {:.3} | {:.1} ± {:.1} | {:.3} | {:.3} | {:.3} | {:.0}% |",
            r.lug,
            r.pull_n,
            r.slip,
            r.slip_std,
            r.sinkage_m * 1e3,
            r.sinkage_std_m * 1e3,
            r.thrust_n,
            r.rolling_resistance_n,
            r.tractive_force_n,
            100.0 * r.tractive_efficiency
        );
    }
    s
}

/// Writes sweep.csv, table.md and the plots into `dir`.
pub fn write(rows: &[Row], dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir.join("plots"))
        .with_context(|| format!("creating {}", dir.display()))?;
    let write = |name: &str, text: String| {
        let p = dir.join(name);
        std::fs::write(&p, text).with_context(|| format!("writing {}", p.display()))
    };
    write("sweep.csv", rows_csv(rows))?;
    write("table.md", rows_table(rows))?;
    let mut lugs: Vec<String> = Vec::new();
    for r in rows {
        if !lugs.contains(&r.lug) {
            lugs.push(r.lug.clone());
        }
    }
    let per_lug = |f: &dyn Fn(&Row) -> (f64, f64)| -> Vec<Series> {
        lugs.iter()
            .map(|l| Series {
                name: l.clone(),
                points: rows.iter().filter(|r| &r.lug == l).map(f).collect(),
            })
            .collect()
    };
    let pulls: Vec<f64> = {
        let mut p: Vec<f64> = rows.iter().map(|r| r.pull_n).collect();
        p.sort_by(f64::total_cmp);
        p.dedup();
        p
    };
    if pulls.len() > 1 {
        let s = per_lug(&|r| (r.slip, r.pull_n));
        write(
            "plots/pull_slip.svg",
            line_chart_svg(&Chart {
                title: "Pull against slip",
                x_label: "slip",
                y_label: "pull (N)",
                series: &s,
            })?,
        )?;
        let s = per_lug(&|r| (r.pull_n, r.sinkage_m * 1e3));
        write(
            "plots/sinkage_pull.svg",
            line_chart_svg(&Chart {
                title: "Sinkage against pull",
                x_label: "pull (N)",
                y_label: "sinkage (mm)",
                series: &s,
            })?,
        )?;
    }
    for pull in pulls {
        let at: Vec<&Row> = rows.iter().filter(|r| r.pull_n == pull).collect();
        let cats: Vec<String> = at.iter().map(|r| r.lug.clone()).collect();
        let groups = vec![
            (
                "thrust T".to_string(),
                at.iter().map(|r| r.thrust_n).collect(),
            ),
            (
                "rolling resistance R".to_string(),
                at.iter().map(|r| r.rolling_resistance_n).collect(),
            ),
            (
                "tractive force F".to_string(),
                at.iter().map(|r| r.tractive_force_n).collect(),
            ),
        ];
        write(
            &format!("plots/lugs_at_{pull}N.svg"),
            grouped_bar_chart_svg(
                &format!("A single lug's forces at {pull} N pull"),
                "force (N)",
                &cats,
                &groups,
            )?,
        )?;
    }
    Ok(())
}
