//! A sweep's rows, tables and plots: pull–slip and sinkage–pull per lug, and the lug comparison.
//!
//! A row is one run: its lug, condition and bed, and its figures as the table reads them
//! ([`crate::figures`]), with the scatter of slip and sinkage over the window. sweep.csv and
//! table.md have a column per figure, in the table's order.
//!
//! A point whose wheel could not hold its pull is a result, marked as such: `pull_held` false in
//! sweep.csv, "not held" in table.md (with the drag-back and the slip of the short pass, not the
//! lug's partial figures), its own "… not held" series in the pull–slip and sinkage–pull plots, a
//! gap in the lug bars. table.md ends with the largest pull each lug held.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use serde::Serialize;

use crate::compare::Replicate;
use crate::figures::{Figure, Measured};
use crate::render::{grouped_bar_chart_svg, line_chart_svg, Chart, Series};
use crate::wheel::run::RunOutput;

/// One run of a sweep.
#[derive(Debug, Clone)]
pub struct Row {
    /// Lug section.
    pub lug: String,
    /// Vertical load (N).
    pub vertical_load_n: f64,
    /// Pull (N).
    pub pull_n: f64,
    /// The fill seed of the bed it ran on (`run.seed`): rows of one bed are paired.
    pub bed_seed: u64,
    /// Its figures, and whether the wheel held the pull; when it did not, the figures are those
    /// of the short pass that stopped it (slip above 1) and the lug's figures are partial.
    pub figures: Measured,
    /// The standard deviation of the slip over the window.
    pub slip_std: f64,
    /// The standard deviation of the sinkage over the window (m).
    pub sinkage_std_m: f64,
    /// How far the wheel was dragged back (m); only when it did not hold.
    pub dragged_back_m: Option<f64>,
    /// Why the pass is no measurement, in a few words ([`crate::wheel::soundness`]); None when
    /// it is one.
    pub unsound: Option<String>,
}

impl Row {
    /// The row of a finished run.
    pub fn of(out: &RunOutput) -> Row {
        let r = &out.result;
        Row {
            lug: out.shape.lug.name().to_string(),
            vertical_load_n: r.inputs.wheel.vertical_load_n,
            pull_n: r.inputs.wheel.pull_n,
            bed_seed: r.inputs.run.seed,
            figures: Measured::of(r),
            slip_std: r.slip_std,
            sinkage_std_m: r.sinkage_std_m,
            dragged_back_m: r.dragged_back_m,
            unsound: r
                .unsound
                .as_ref()
                .map(|u| u.iter().map(|x| x.short()).collect::<Vec<_>>().join(", ")),
        }
    }

    /// Whether the wheel held the pull.
    pub fn pull_held(&self) -> bool {
        self.figures.pull_held
    }

    /// Figure `f` of the run (NaN when it has none).
    pub fn value(&self, f: Figure) -> f64 {
        self.figures.value(f)
    }

    /// The row as a replicate of the lug comparison ([`crate::compare`]).
    pub fn replicate(&self) -> Replicate {
        Replicate::of(
            &self.lug,
            (self.vertical_load_n, self.pull_n),
            self.bed_seed,
            &self.figures,
        )
    }
}

/// Per lug, the pulls it held and did not hold.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HeldPulls {
    /// Lug section.
    pub lug: String,
    /// The largest pull it held (N); `None` when it held none of the sweep's pulls.
    pub largest_held_n: Option<f64>,
    /// The smallest pull it did not hold (N); `None` when it held them all.
    pub smallest_not_held_n: Option<f64>,
}

/// Per lug, in the rows' order of first appearance: the largest pull held and the smallest not
/// held.
pub fn held_pulls(rows: &[Row]) -> Vec<HeldPulls> {
    let mut out: Vec<HeldPulls> = Vec::new();
    for r in rows {
        let i = match out.iter().position(|h| h.lug == r.lug) {
            Some(i) => i,
            None => {
                out.push(HeldPulls {
                    lug: r.lug.clone(),
                    largest_held_n: None,
                    smallest_not_held_n: None,
                });
                out.len() - 1
            }
        };
        let h = &mut out[i];
        if r.pull_held() {
            h.largest_held_n = Some(h.largest_held_n.map_or(r.pull_n, |p| p.max(r.pull_n)));
        } else {
            h.smallest_not_held_n =
                Some(h.smallest_not_held_n.map_or(r.pull_n, |p| p.min(r.pull_n)));
        }
    }
    out
}

/// The columns of sweep.csv: the run, a column per figure (by its key), the scatter, the hold.
pub fn csv_header() -> Vec<String> {
    let mut h: Vec<String> = ["lug", "vertical_load_n", "pull_n", "bed_seed"]
        .map(String::from)
        .into();
    h.extend(Figure::all().map(|f| f.key().to_string()));
    h.extend(
        [
            "slip_std",
            "sinkage_std_m",
            "pull_held",
            "dragged_back_m",
            "unsound",
        ]
        .map(String::from),
    );
    h
}

/// The rows as CSV (SI units; an empty cell for a figure the run does not have).
pub fn rows_csv(rows: &[Row]) -> String {
    let cell = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_default();
    let mut w = csv::Writer::from_writer(Vec::new());
    // writing to memory does not fail
    w.write_record(csv_header()).expect("CSV into memory");
    for r in rows {
        let mut rec = vec![
            r.lug.clone(),
            r.vertical_load_n.to_string(),
            r.pull_n.to_string(),
            r.bed_seed.to_string(),
        ];
        rec.extend(r.figures.values.iter().map(|(_, v)| cell(v)));
        rec.extend([
            r.slip_std.to_string(),
            r.sinkage_std_m.to_string(),
            r.pull_held().to_string(),
            cell(r.dragged_back_m),
            r.unsound.clone().unwrap_or_default(),
        ]);
        w.write_record(rec).expect("CSV into memory");
    }
    String::from_utf8(w.into_inner().expect("CSV into memory")).expect("CSV of UTF-8 is UTF-8")
}

/// A plain-text table, for the terminal and the README: a column per figure some row has, in
/// display units.
pub fn rows_table(rows: &[Row]) -> String {
    let shown: Vec<Figure> = Figure::all()
        .filter(|&f| rows.iter().any(|r| r.figures.values.get(f).is_some()))
        .collect();
    let mut s = String::from("| lug | load (N) | pull (N) | bed |");
    for f in &shown {
        let _ = write!(s, " {} |", f.column_title());
    }
    s.push_str("\n|---|---|---|---|");
    s.push_str(&"---|".repeat(shown.len()));
    s.push('\n');
    for r in rows {
        let _ = write!(
            s,
            "| {} | {} | {} | {} |",
            r.lug, r.vertical_load_n, r.pull_n, r.bed_seed
        );
        if !r.pull_held() {
            let _ = write!(
                s,
                " not held: dragged back {:.3} m, slip {:.2} |",
                r.dragged_back_m.unwrap_or(f64::NAN),
                r.value(Figure::Slip)
            );
            s.push_str(&" |".repeat(shown.len().saturating_sub(1)));
        } else if let Some(why) = &r.unsound {
            let _ = write!(s, " not a measurement: {why} |");
            s.push_str(&" |".repeat(shown.len().saturating_sub(1)));
        } else {
            for &f in &shown {
                let _ = write!(s, " {} |", f.display(r.value(f)));
            }
        }
        s.push('\n');
    }
    if rows.iter().any(|r| !r.pull_held()) {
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
                    .filter(|r| &r.lug == l && r.vertical_load_n == *load && r.pull_held() == held)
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
                    series.push(Series::new(name, points));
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
        let (slip, sinkage) = (Figure::Slip, Figure::SinkageM);
        let shown = |r: &Row, f: Figure| r.value(f) * f.entry().display_scale;
        let s = per_lug(&|r| (shown(r, slip), r.pull_n));
        write(
            "plots/pull_slip.svg",
            line_chart_svg(&Chart {
                title: "Pull against slip",
                x_label: &slip.axis_label(),
                y_label: "pull (N)",
                series: &s,
            })?,
        )?;
        let s = per_lug(&|r| (r.pull_n, shown(r, sinkage)));
        write(
            "plots/sinkage_pull.svg",
            line_chart_svg(&Chart {
                title: "Sinkage against pull",
                x_label: "pull (N)",
                y_label: &sinkage.axis_label(),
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
                if r.pull_held() {
                    r.lug.clone()
                } else {
                    format!("{} (not held)", r.lug)
                }
            })
            .collect();
        // a wheel that did not hold has no lug passage figures to compare: a gap
        let bar = |r: &&Row, f: Figure| if r.pull_held() { r.value(f) } else { f64::NAN };
        let groups: Vec<(String, Vec<f64>)> = super::comparison::LUG_FORCES
            .iter()
            .map(|&f| {
                (
                    f.label().to_string(),
                    at.iter().map(|r| bar(r, f)).collect(),
                )
            })
            .collect();
        if at.iter().all(|r| !r.pull_held()) {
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
        let values = crate::figures::FigureValues::default()
            .with(Figure::ThrustN, 7.0)
            .with(Figure::RollingResistanceN, 0.5)
            .with(Figure::TractiveForceN, 6.5)
            .with(Figure::TractiveEfficiency, 6.5 / 7.0)
            .with(Figure::Slip, if pull_held { 0.25 } else { 2.28 })
            .with(Figure::SinkageM, 0.012);
        Row {
            lug: lug.into(),
            vertical_load_n: 40.0,
            pull_n,
            bed_seed: 1,
            figures: Measured {
                values,
                pull_held,
                sound: true,
            },
            slip_std: 0.05,
            sinkage_std_m: 0.001,
            dragged_back_m: (!pull_held).then_some(0.0389),
            unsound: None,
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
        assert!(
            t.contains("| type-1 | 40 | 6 | 1 | 7.000 | 0.500 | 6.500 | 92.9 | 0.250 | 12.00 |"),
            "{t}"
        );
        // a column per figure some row has, titled in display units
        assert!(
            t.starts_with("| lug | load (N) | pull (N) | bed | T (N) |"),
            "{t}"
        );
        assert!(
            t.contains("| sinkage (mm) |") && !t.contains("torque"),
            "{t}"
        );
        assert!(t.contains("| type-1 | 6 | 12 |"), "{t}");
        assert!(t.contains("| type-3 | 6 | none |"), "{t}");
        let csv = rows_csv(&rows);
        let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
        assert_eq!(header, csv_header());
        let col = header.iter().position(|h| *h == "pull_held").unwrap();
        let held: Vec<&str> = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(col).unwrap())
            .collect();
        assert_eq!(held, ["true", "false", "true"]);
    }

    /// A pass that is no measurement (its rear lugs pressed discs into the wall, issue 26's
    /// soundness) says why in its table row and its CSV row, not a row of dashes.
    #[test]
    fn a_point_that_is_no_measurement_says_why_in_the_table_and_csv() {
        let mut bad = row("type-2", 23.3, true);
        bad.figures.sound = false;
        bad.unsound = Some("38 wall stops".into());
        let rows = [row("type-1", 23.3, true), bad];
        let t = rows_table(&rows);
        assert!(
            t.contains("| type-2 | 40 | 23.3 | 1 | not a measurement: 38 wall stops |"),
            "{t}"
        );
        let csv = rows_csv(&rows);
        let last = csv.lines().nth(2).unwrap();
        assert!(last.ends_with(",true,,38 wall stops"), "{last}");
        assert!(csv.lines().nth(1).unwrap().ends_with(",true,,"), "{csv}");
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

    #[test]
    fn held_pulls_give_per_lug_the_largest_pull_held_and_the_smallest_not_held() {
        let rows = [
            row("type-1", 3.0, true),
            row("type-1", 12.0, false),
            row("type-1", 6.0, true),
            row("type-1", 9.0, false),
            row("type-3", 3.0, false),
            row("type-4", 3.0, true),
        ];
        let h = held_pulls(&rows);
        let got: Vec<(&str, Option<f64>, Option<f64>)> = h
            .iter()
            .map(|h| (h.lug.as_str(), h.largest_held_n, h.smallest_not_held_n))
            .collect();
        assert_eq!(
            got,
            [
                ("type-1", Some(6.0), Some(9.0)),
                ("type-3", None, Some(3.0)),
                ("type-4", Some(3.0), None)
            ]
        );
    }
}
