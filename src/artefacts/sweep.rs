//! A sweep's tables and plots: pull–slip and sinkage–pull per lug, and the lug comparison.
//!
//! A point whose wheel could not hold its pull is a result, marked as such: `pull_held` false in
//! sweep.csv, "not held" in table.md (with the drag-back and the slip of the short pass, not the
//! lug's partial figures), its own "… not held" series in the pull–slip and sinkage–pull plots, a
//! gap in the lug bars. table.md ends with the largest pull each lug held.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};

use crate::render::{grouped_bar_chart_svg, line_chart_svg, Chart, Series};
use crate::wheel::sweep::{held_pulls, Row};

/// The rows as CSV.
pub fn rows_csv(rows: &[Row]) -> String {
    super::csv::to_csv(rows)
}

/// A plain-text table, for the terminal and the README.
pub fn rows_table(rows: &[Row]) -> String {
    let mut s = String::from(
        "| lug | load (N) | pull (N) | bed | slip | sinkage (mm) | thrust T (N) | rolling resistance R (N) | tractive force F (N) | F/T |\n|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        if !r.pull_held {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | not held: dragged back {:.3} m, slip {:.2} | | | | | |",
                r.lug,
                r.vertical_load_n,
                r.pull_n,
                r.bed_seed,
                r.dragged_back_m.unwrap_or(f64::NAN),
                r.slip
            );
            continue;
        }
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {:.3} ± {:.3} | {:.1} ± {:.1} | {:.3} | {:.3} | {:.3} | {:.0}% |",
            r.lug,
            r.vertical_load_n,
            r.pull_n,
            r.bed_seed,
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
    if rows.iter().any(|r| !r.pull_held) {
        s.push_str(
            "\n| lug | largest pull held (N) | smallest pull not held (N) |\n|---|---|---|\n",
        );
        let pull = |p: Option<f64>| p.map_or("none".to_string(), |p| p.to_string());
        for h in held_pulls(rows) {
            let _ = writeln!(
                s,
                "| {} | {} | {} |",
                h.lug,
                pull(h.largest_held_n),
                pull(h.smallest_not_held_n)
            );
        }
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
    // a series per lug (and per load when there are several), through the means of its
    // replicate beds at each pull: the beds' scatter is the comparison's business
    let several_loads = {
        let mut l: Vec<f64> = rows.iter().map(|r| r.vertical_load_n).collect();
        l.sort_by(f64::total_cmp);
        l.dedup();
        l.len() > 1
    };
    let mut lugs: Vec<(String, f64)> = Vec::new();
    for r in rows {
        if !lugs.contains(&(r.lug.clone(), r.vertical_load_n)) {
            lugs.push((r.lug.clone(), r.vertical_load_n));
        }
    }
    // per lug a series of the points it held, and one of those it did not (if any)
    let per_lug = |f: &dyn Fn(&Row) -> (f64, f64)| -> Vec<Series> {
        let mut series = Vec::new();
        for (l, load) in &lugs {
            for held in [true, false] {
                // per pull: Σx, Σy and the count of its beds
                let mut points: Vec<(f64, f64, f64, usize)> = Vec::new();
                for r in rows
                    .iter()
                    .filter(|r| &r.lug == l && r.vertical_load_n == *load && r.pull_held == held)
                {
                    let (x, y) = f(r);
                    match points.iter_mut().find(|p| p.0 == r.pull_n) {
                        Some(p) => {
                            p.1 += x;
                            p.2 += y;
                            p.3 += 1;
                        }
                        None => points.push((r.pull_n, x, y, 1)),
                    }
                }
                if !points.is_empty() {
                    let base = if several_loads {
                        format!("{l} at {load} N")
                    } else {
                        l.clone()
                    };
                    let name = if held {
                        base
                    } else {
                        format!("{base} not held")
                    };
                    let points = points
                        .into_iter()
                        .map(|(_, x, y, n)| (x / n as f64, y / n as f64))
                        .collect();
                    series.push(Series { name, points });
                }
            }
        }
        series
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
    // the bars of single runs; with several beds or loads per lug the comparison's bars, with
    // their intervals, take their place (`super::comparison`)
    let one_run_per_lug_and_pull = rows.iter().enumerate().all(|(i, r)| {
        rows[..i]
            .iter()
            .all(|q| q.lug != r.lug || q.pull_n != r.pull_n)
    });
    for pull in pulls.into_iter().filter(|_| one_run_per_lug_and_pull) {
        let at: Vec<&Row> = rows.iter().filter(|r| r.pull_n == pull).collect();
        let cats: Vec<String> = at
            .iter()
            .map(|r| {
                if r.pull_held {
                    r.lug.clone()
                } else {
                    format!("{} (not held)", r.lug)
                }
            })
            .collect();
        // a wheel that did not hold has no lug passage figures to compare: a gap
        let bar = |r: &&Row, v: f64| if r.pull_held { v } else { f64::NAN };
        let groups = vec![
            (
                "thrust T".to_string(),
                at.iter().map(|r| bar(r, r.thrust_n)).collect(),
            ),
            (
                "rolling resistance R".to_string(),
                at.iter().map(|r| bar(r, r.rolling_resistance_n)).collect(),
            ),
            (
                "tractive force F".to_string(),
                at.iter().map(|r| bar(r, r.tractive_force_n)).collect(),
            ),
        ];
        if at.iter().all(|r| !r.pull_held) {
            // no lug held this pull: nothing to draw
            continue;
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    fn row(lug: &str, pull_n: f64, pull_held: bool) -> Row {
        Row {
            lug: lug.into(),
            vertical_load_n: 40.0,
            pull_n,
            bed_seed: 1,
            slip: if pull_held { 0.25 } else { 2.28 },
            slip_std: 0.05,
            sinkage_m: 0.012,
            sinkage_std_m: 0.001,
            thrust_n: 7.0,
            rolling_resistance_n: 0.5,
            tractive_force_n: 6.5,
            tractive_efficiency: 6.5 / 7.0,
            net_traction_n: pull_n,
            pull_held,
            dragged_back_m: (!pull_held).then_some(0.0389),
        }
    }

    #[test]
    fn a_point_not_held_is_marked_in_the_table_and_csv_and_the_table_gives_the_largest_pull_held() {
        let rows = [
            row("type-1", 6.0, true),
            row("type-1", 12.0, false),
            row("type-3", 6.0, true),
        ];
        let t = rows_table(&rows);
        assert!(
            t.contains("| type-1 | 40 | 12 | 1 | not held: dragged back 0.039 m, slip 2.28 |"),
            "{t}"
        );
        assert!(t.contains("| type-1 | 40 | 6 | 1 | 0.250 ± 0.050 |"), "{t}");
        assert!(t.contains("| type-1 | 6 | 12 |"), "{t}");
        assert!(t.contains("| type-3 | 6 | none |"), "{t}");
        let csv = rows_csv(&rows);
        let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
        let col = header.iter().position(|h| *h == "pull_held").unwrap();
        let held: Vec<&str> = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(col).unwrap())
            .collect();
        assert_eq!(held, ["true", "false", "true"]);
    }

    #[test]
    fn a_sweep_where_every_point_held_has_no_held_pulls_table() {
        let t = rows_table(&[row("type-1", 6.0, true)]);
        assert!(!t.contains("largest pull held"), "{t}");
    }

    #[test]
    fn the_points_not_held_are_their_own_series_in_the_plots_and_a_gap_in_the_bars() {
        let dir = tempfile::tempdir().unwrap();
        let rows = [
            row("type-1", 6.0, true),
            row("type-1", 9.0, true),
            row("type-1", 12.0, false),
            row("type-3", 12.0, true),
        ];
        write(&rows, dir.path()).unwrap();
        let read = |f: &str| std::fs::read_to_string(dir.path().join(f)).unwrap();
        assert!(read("plots/pull_slip.svg").contains("type-1 not held"));
        assert!(read("plots/sinkage_pull.svg").contains("type-1 not held"));
        assert!(read("plots/lugs_at_12N.svg").contains("type-1 (not held)"));
        assert!(!read("plots/lugs_at_6N.svg").contains("not held"));
    }
}
