//! The operating points the rig could run next, generated from the data set itself.
//!
//! For each mode present in the data (pull and/or slip):
//!
//! * lugs: each lug present in the data, plus a smooth wheel (`none`) in slip mode when the data
//!   have slip-mode points (a smooth/lugged pair is a slip rig's staple);
//! * loads: the data's min, mid = (min + max)/2 and max vertical load;
//! * controls (pull or prescribed slip), over that mode's points: min, mid, max and one step
//!   h = (max − min)/2 beyond the max, the slip clipped to [`MAX_PRESCRIBED_SLIP`] (h = max/2
//!   when the data have one control value).
//!
//! A point already measured (same mode and lug, load within 1 % of the largest load, control
//! within 1 % of the mode's largest grid control) is dropped. When more than `k` points remain, a
//! space-filling subset is kept: greedy maximin, each pick the point farthest from the measured
//! points and the picks so far, in the distance
//!
//! ```text
//! d² = [mode differs] + [lug differs] + (Δload / load span)² + (Δcontrol / control span)²
//! ```
//!
//! (the control term is 1 between modes, whose controls are not comparable). A new point takes
//! its lug and `conditions` from the first data point of the same mode and lug (else the same
//! lug), the smooth wheel its conditions from the first point of its mode.

use serde_json::Value;

use crate::wheel::spec::Scenario;

use super::super::super::data::{MeasuredData, PointMode, MAX_PRESCRIBED_SLIP, NO_LUG};
use super::super::super::scenarios::{point_scenario, Control};
use super::super::super::DiagnosisError;

/// Relative tolerance within which a load or a control counts as measured.
pub const TOLERANCE: f64 = 0.01;

/// An operating point the rig could run.
#[derive(Debug, Clone, PartialEq)]
pub struct RigPoint {
    /// How the rig drives the wheel.
    pub mode: PointMode,
    /// The lug's name (`none`: smooth).
    pub lug: String,
    /// Vertical load (N).
    pub vertical_load_n: f64,
    /// The prescribed pull (N) or slip.
    pub control: f64,
    /// The lug value of the scenario (as a data point gives it).
    lug_value: Option<Value>,
    /// The spec overrides of the scenario.
    conditions: Option<Value>,
}

impl RigPoint {
    /// What the rig prescribes.
    pub fn control(&self) -> Control {
        match self.mode {
            PointMode::Pull => Control::Pull(self.control),
            PointMode::Slip => Control::Slip(self.control),
        }
    }

    /// The point's scenario over the data's baseline.
    pub fn scenario(&self, data: &MeasuredData) -> Result<Scenario, DiagnosisError> {
        point_scenario(
            &data.baseline,
            self.lug_value.as_ref(),
            self.vertical_load_n,
            self.control(),
            self.conditions.as_ref(),
            "next_tests",
        )
    }

    /// In words: `slip 0.7, 50 N, lug type-1`.
    pub fn describe(&self) -> String {
        let control = match self.mode {
            PointMode::Pull => format!("pull {} N", round(self.control)),
            PointMode::Slip => format!("slip {}", round(self.control)),
        };
        format!(
            "{control}, {} N, lug {}",
            round(self.vertical_load_n),
            self.lug
        )
    }
}

/// A number to at most 4 significant digits, trailing zeros dropped.
fn round(x: f64) -> String {
    let s = format!("{:.4}", x);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// The axes of the grid and their scales, from the data.
struct Axes {
    loads: Vec<f64>,
    load_tol: f64,
    load_span: f64,
    /// Per mode present: its controls, tolerance and span.
    controls: Vec<(PointMode, Vec<f64>, f64, f64)>,
}

impl Axes {
    fn of(data: &MeasuredData) -> Axes {
        let loads: Vec<f64> = data.points.iter().map(|p| p.vertical_load_n).collect();
        let (lo, hi) = min_max(&loads);
        let load_tol = TOLERANCE * hi.abs().max(f64::MIN_POSITIVE);
        let loads = dedup(vec![lo, 0.5 * (lo + hi), hi], load_tol);
        let mut controls = Vec::new();
        for mode in [PointMode::Pull, PointMode::Slip] {
            let values: Vec<f64> = data
                .points
                .iter()
                .filter(|p| p.mode == mode)
                .map(|p| p.control_value())
                .collect();
            if values.is_empty() {
                continue;
            }
            let (lo, hi) = min_max(&values);
            let step = if hi > lo { 0.5 * (hi - lo) } else { 0.5 * hi };
            let mut beyond = hi + step;
            if mode == PointMode::Slip {
                beyond = beyond.min(MAX_PRESCRIBED_SLIP);
            }
            let grid = vec![lo, 0.5 * (lo + hi), hi, beyond];
            let (_, top) = min_max(&grid);
            let tol = TOLERANCE * top.abs().max(f64::MIN_POSITIVE);
            let grid = dedup(grid, tol);
            let (glo, ghi) = min_max(&grid);
            controls.push((mode, grid, tol, span(glo, ghi)));
        }
        Axes {
            loads,
            load_tol,
            load_span: span(lo, hi),
            controls,
        }
    }

    fn control_scale(&self, mode: PointMode) -> (f64, f64) {
        self.controls
            .iter()
            .find(|c| c.0 == mode)
            .map_or((f64::MIN_POSITIVE, 1.0), |c| (c.2, c.3))
    }

    /// The squared distance between two (mode, lug, load, control) points.
    fn distance2(&self, a: &Key, b: &Key) -> f64 {
        let mut d = f64::from(u8::from(a.0 != b.0)) + f64::from(u8::from(a.1 != b.1));
        d += ((a.2 - b.2) / self.load_span).powi(2);
        d += if a.0 == b.0 {
            ((a.3 - b.3) / self.control_scale(a.0).1).powi(2)
        } else {
            1.0
        };
        d
    }
}

/// (mode, lug, load, control).
type Key<'a> = (PointMode, &'a str, f64, f64);

fn min_max(v: &[f64]) -> (f64, f64) {
    v.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        })
}

fn span(lo: f64, hi: f64) -> f64 {
    if hi > lo {
        hi - lo
    } else {
        1.0
    }
}

/// `x` to 9 decimals, so that a grid value reads as the number it stands for (0.7, not
/// 0.7000000000000001).
fn tidy(x: f64) -> f64 {
    (x * 1e9).round() / 1e9
}

/// The values of `v` (tidied) in order, each further than `tol` from those kept before it.
fn dedup(v: Vec<f64>, tol: f64) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    for x in v.into_iter().map(tidy) {
        if x.is_finite() && out.iter().all(|y| (x - y).abs() > tol) {
            out.push(x);
        }
    }
    out.sort_by(f64::total_cmp);
    out
}

/// Every feasible point of the rig the data do not have, in the order mode, lug, load, control.
pub fn feasible(data: &MeasuredData) -> Vec<RigPoint> {
    let axes = Axes::of(data);
    let names: Vec<String> = data
        .points
        .iter()
        .map(|p| p.lug_name(&data.baseline))
        .collect();
    let mut lugs: Vec<String> = Vec::new();
    for n in &names {
        if !lugs.contains(n) {
            lugs.push(n.clone());
        }
    }
    let measured = |mode: PointMode, lug: &str, load: f64, control: f64| {
        let (tol, _) = axes.control_scale(mode);
        data.points.iter().zip(&names).any(|(p, n)| {
            p.mode == mode
                && n == lug
                && (p.vertical_load_n - load).abs() <= axes.load_tol
                && (p.control_value() - control).abs() <= tol
        })
    };
    let mut out = Vec::new();
    for (mode, controls, _, _) in &axes.controls {
        let mut mode_lugs = lugs.clone();
        if *mode == PointMode::Slip && !mode_lugs.iter().any(|l| l == NO_LUG) {
            mode_lugs.push(NO_LUG.into());
        }
        for lug in &mode_lugs {
            let Some((lug_value, conditions)) = template(data, &names, *mode, lug) else {
                continue;
            };
            for &load in &axes.loads {
                for &control in controls {
                    if !measured(*mode, lug, load, control) {
                        out.push(RigPoint {
                            mode: *mode,
                            lug: lug.clone(),
                            vertical_load_n: load,
                            control,
                            lug_value: lug_value.clone(),
                            conditions: conditions.clone(),
                        });
                    }
                }
            }
        }
    }
    out
}

/// The lug value and conditions a new point of `mode` with `lug` takes from the data.
fn template(
    data: &MeasuredData,
    names: &[String],
    mode: PointMode,
    lug: &str,
) -> Option<(Option<Value>, Option<Value>)> {
    let same = |m: Option<PointMode>| {
        data.points
            .iter()
            .zip(names)
            .find(|(p, n)| n.as_str() == lug && m.is_none_or(|m| p.mode == m))
            .map(|(p, _)| (p.lug.clone(), p.conditions.clone()))
    };
    same(Some(mode)).or_else(|| same(None)).or_else(|| {
        // the smooth wheel the data lack: the mode's first point without its lugs
        let p = data.points.iter().find(|p| p.mode == mode)?;
        (lug == NO_LUG).then(|| (Some(Value::from(NO_LUG)), p.conditions.clone()))
    })
}

/// At most `k` of `grid`, space-filling (greedy maximin from the measured points, module docs);
/// all of it, in order, when it has no more than `k`.
pub fn space_filling(data: &MeasuredData, grid: Vec<RigPoint>, k: usize) -> Vec<RigPoint> {
    if grid.len() <= k {
        return grid;
    }
    let axes = Axes::of(data);
    let names: Vec<String> = data
        .points
        .iter()
        .map(|p| p.lug_name(&data.baseline))
        .collect();
    let key = |p: &RigPoint| -> (PointMode, String, f64, f64) {
        (p.mode, p.lug.clone(), p.vertical_load_n, p.control)
    };
    let keys: Vec<_> = grid.iter().map(key).collect();
    // each grid point's squared distance to the nearest measured point or pick
    let mut nearest: Vec<f64> = keys
        .iter()
        .map(|g| {
            data.points
                .iter()
                .zip(&names)
                .map(|(p, n)| {
                    let m = (p.mode, n.as_str(), p.vertical_load_n, p.control_value());
                    axes.distance2(&(g.0, g.1.as_str(), g.2, g.3), &m)
                })
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    let mut picked: Vec<usize> = Vec::with_capacity(k);
    while picked.len() < k {
        // the farthest not yet picked; the first on a tie
        let Some(i) = (0..grid.len())
            .filter(|i| !picked.contains(i))
            .max_by(|&a, &b| nearest[a].total_cmp(&nearest[b]).then(b.cmp(&a)))
        else {
            break;
        };
        picked.push(i);
        let ki = &keys[i];
        for (j, kj) in keys.iter().enumerate() {
            let d = axes.distance2(
                &(kj.0, kj.1.as_str(), kj.2, kj.3),
                &(ki.0, ki.1.as_str(), ki.2, ki.3),
            );
            nearest[j] = nearest[j].min(d);
        }
    }
    picked.sort_unstable();
    picked.into_iter().map(|i| grid[i].clone()).collect()
}
