//! What a study optimises: one number per candidate and bed, read from its runs in every condition
//! of the range ([`super::range`]) on that bed, so that two candidates' values on a bed are paired.
//!
//! With y_c the figure in condition c and w_c its weight:
//!
//! * **a figure** (`"tractive_efficiency"`, `"power_efficiency"`, `"slip"`, any key of
//!   [`crate::figures::FIGURES`]): its weighted mean over the range, Σ w_c·y_c / Σ w_c — over one
//!   condition, its value there (the objective of before, bit for bit);
//! * **its worst case** (`{"figure": "power_efficiency", "statistic": "worst"}`): min_c y_c for
//!   a figure where higher is better, max_c y_c for one where lower is (conditions of weight 0
//!   left out);
//! * **the net traction at a stated slip** (`{"net_traction_at_slip": 0.2}`): the drawbar pull
//!   the wheel develops at slip s*, read off the bed's pull–slip curve by linear interpolation
//!   between the two conditions whose slips bracket s* (the first such pair in the range's
//!   order). In pull mode the pull of a condition is its net traction (the steady wheel balances
//!   it) and the slip is measured; in slip mode the slip is prescribed and the net traction
//!   measured. Maximised;
//! * **the slip at a stated pull** (`{"slip_at_pull_n": 10}`): the same curve read the other
//!   way, the slip at drawbar pull P*. Minimised.
//!
//! The two read off the curve need two conditions at least, one angular velocity, and their
//! stated point inside the curve: a bed whose curve does not reach it has no value, and the
//! candidate leaves the search with the reason. Every figure keeps its direction
//! ([`crate::figures::Entry::higher_is_better`]); the search works on the score ±value.

use serde::{Deserialize, Serialize};

use crate::compare::interval::Sample;
use crate::figures::{Figure, Measured};
use crate::wheel::spec::Mode;

use super::evaluate::Runs;
use super::limits::Resolved;
use super::range::Conditions;

/// What the search and the study score a candidate by: the objective over the conditions, and
/// the limits it must meet.
#[derive(Debug, Clone, PartialEq)]
pub struct Goal {
    /// The objective.
    pub objective: Objective,
    /// The conditions of every bed.
    pub conditions: Conditions,
    /// The limits, resolved.
    pub limits: Vec<Resolved>,
}

impl Goal {
    /// The objective on one bed.
    pub fn value(&self, runs: &Runs) -> Result<f64, String> {
        self.objective.value(&self.conditions, &runs.0)
    }

    /// Whether it counts a pull not held as a loss ([`crate::figures`], "A pull not held"): its
    /// objective is a figure's statistic, and that figure and every limit's have a value at stall
    /// (power efficiency, slip). The curves read off the pull–slip curve do not: a pull not held
    /// only bounds the curve.
    pub fn counts_stall(&self) -> bool {
        let figure = match self.objective {
            Objective::Figure { figure, .. } => figure,
            _ => return false,
        };
        std::iter::once(figure)
            .chain(self.limits.iter().map(|l| l.figure))
            .all(|f| f.at_stall().is_some())
    }

    /// One run as the objective reads it: a run whose wheel held its pull as it is; one whose
    /// wheel did not as the stalled wheel ([`Measured::stalled`]) when the goal counts it as a
    /// loss ([`Goal::counts_stall`]), else None (the bed has no value).
    pub fn counted(&self, m: &Measured) -> Option<Measured> {
        if m.pull_held {
            Some(*m)
        } else {
            self.counts_stall().then(|| m.stalled())
        }
    }

    /// The objective by bed, where it has a value.
    pub fn by_bed(&self, beds: &[(u64, Runs)]) -> Vec<(u64, f64)> {
        beds.iter()
            .filter_map(|(s, r)| self.value(r).ok().map(|v| (*s, v)))
            .collect()
    }

    /// The objective over the first `n` beds.
    pub fn sample(&self, beds: &[(u64, Runs)], n: usize) -> Sample {
        let v: Vec<f64> = beds
            .iter()
            .take(n)
            .map(|(_, r)| self.value(r).unwrap_or(f64::NAN))
            .collect();
        Sample::of(&v)
    }

    /// Whether the first `n` beds meet every limit on average (mean excess ≤ 0).
    pub fn meets(&self, beds: &[(u64, Runs)], n: usize) -> bool {
        self.limits
            .iter()
            .all(|l| l.standing(&self.conditions, beds, n).excess <= 0.0)
    }
}

/// How a figure's values over the range make one number.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Statistic {
    /// The weighted mean.
    #[default]
    Mean,
    /// The worst condition's value.
    Worst,
}

/// The objective (module docs). As JSON a figure's key for a figure's mean (as before the
/// range), otherwise an object.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "serde_json::Value", into = "Repr")]
pub enum Objective {
    /// A figure's statistic over the range.
    Figure {
        /// The figure.
        figure: Figure,
        /// The statistic.
        statistic: Statistic,
    },
    /// The net traction (N) at this slip.
    NetTractionAtSlip(f64),
    /// The slip at this drawbar pull (N).
    SlipAtPull(f64),
}

impl Default for Objective {
    /// The seed's measure, F/T.
    fn default() -> Objective {
        Objective::of(Figure::TractiveEfficiency)
    }
}

/// The objectives' names before the table, and the figures they are.
const ALIASES: [(&str, Figure); 3] = [
    ("efficiency", Figure::TractiveEfficiency),
    ("tractive_force", Figure::TractiveForceN),
    ("net_traction", Figure::NetTractionN),
];

/// The JSON of an objective: a name, or an object.
#[derive(Serialize)]
#[serde(untagged)]
enum Repr {
    Name(String),
    Object(Fields),
}

#[derive(Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct Fields {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    figure: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    statistic: Option<Statistic>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    net_traction_at_slip: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    slip_at_pull_n: Option<f64>,
}

const FORMS: &str = "a figure's key, {\"figure\": KEY, \"statistic\": \"mean\" | \"worst\"}, \
                     {\"net_traction_at_slip\": S} or {\"slip_at_pull_n\": P}";

impl TryFrom<serde_json::Value> for Objective {
    type Error = String;
    fn try_from(v: serde_json::Value) -> Result<Objective, String> {
        match v {
            serde_json::Value::String(s) => Objective::parse(&s)
                .ok_or_else(|| format!("unknown objective `{s}`: one of {}", Objective::names())),
            serde_json::Value::Object(_) => {
                let f: Fields = serde_json::from_value(v).map_err(|e| format!("{e}; {FORMS}"))?;
                Objective::from_fields(f)
            }
            _ => Err(format!("an objective is {FORMS}")),
        }
    }
}

impl Objective {
    fn from_fields(f: Fields) -> Result<Objective, String> {
        match (f.figure, f.net_traction_at_slip, f.slip_at_pull_n) {
            (Some(k), None, None) => {
                let figure = Objective::parse(&k)
                    .and_then(|o| o.figure())
                    .ok_or_else(|| {
                        format!("unknown figure `{k}`: one of {}", Objective::names())
                    })?;
                Ok(Objective::Figure {
                    figure,
                    statistic: f.statistic.unwrap_or_default(),
                })
            }
            (None, Some(s), None) if f.statistic.is_none() => {
                finite(s, "net_traction_at_slip")?;
                Ok(Objective::NetTractionAtSlip(s))
            }
            (None, None, Some(p)) if f.statistic.is_none() => {
                finite(p, "slip_at_pull_n")?;
                Ok(Objective::SlipAtPull(p))
            }
            _ => Err(format!("an objective is {FORMS}")),
        }
    }
}

fn finite(x: f64, name: &str) -> Result<(), String> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(format!("`{name}` must be a finite number"))
    }
}

impl From<Objective> for Repr {
    fn from(o: Objective) -> Repr {
        match o {
            Objective::Figure {
                figure,
                statistic: Statistic::Mean,
            } => Repr::Name(figure.key().to_string()),
            Objective::Figure { figure, statistic } => Repr::Object(Fields {
                figure: Some(figure.key().to_string()),
                statistic: Some(statistic),
                ..Fields::default()
            }),
            Objective::NetTractionAtSlip(s) => Repr::Object(Fields {
                net_traction_at_slip: Some(s),
                ..Fields::default()
            }),
            Objective::SlipAtPull(p) => Repr::Object(Fields {
                slip_at_pull_n: Some(p),
                ..Fields::default()
            }),
        }
    }
}

impl Objective {
    /// A figure's mean over the range (its value, over one condition).
    pub fn of(figure: Figure) -> Objective {
        Objective::Figure {
            figure,
            statistic: Statistic::Mean,
        }
    }

    /// Every figure as an objective.
    pub fn all() -> impl Iterator<Item = Objective> {
        Figure::all().map(Objective::of)
    }

    /// The objective named `s`: a figure's key, or a name from before the table.
    pub fn parse(s: &str) -> Option<Objective> {
        Figure::parse(s)
            .or_else(|| ALIASES.iter().find(|a| a.0 == s).map(|a| a.1))
            .map(Objective::of)
    }

    /// The names a figure objective takes, for messages.
    pub fn names() -> String {
        Figure::keys()
    }

    /// The figure it is a statistic of (None for those read off the curve).
    pub fn figure(self) -> Option<Figure> {
        match self {
            Objective::Figure { figure, .. } => Some(figure),
            _ => None,
        }
    }

    /// The figure whose unit and direction its value has: its own figure, the net traction for
    /// net traction at a stated slip, the slip for slip at a stated pull (what a page writes its
    /// values in).
    pub fn value_figure(self) -> Figure {
        match self {
            Objective::Figure { figure, .. } => figure,
            Objective::NetTractionAtSlip(_) => Figure::NetTractionN,
            Objective::SlipAtPull(_) => Figure::Slip,
        }
    }

    /// The figure of one run it is read from: its own figure, or the slip for those read off the
    /// pull–slip curve (what a run's evaluation records, and the curves show).
    pub fn run_figure(self) -> Figure {
        self.figure().unwrap_or(Figure::Slip)
    }

    /// Its name in files and messages: the figure's key for a mean (as before the range),
    /// `worst power_efficiency`, `net_traction_at_slip 0.2`, `slip_at_pull_n 10`.
    pub fn key(self) -> String {
        match self {
            Objective::Figure {
                figure,
                statistic: Statistic::Mean,
            } => figure.key().to_string(),
            Objective::Figure { figure, .. } => format!("worst {}", figure.key()),
            Objective::NetTractionAtSlip(s) => format!("net_traction_at_slip {s}"),
            Objective::SlipAtPull(p) => format!("slip_at_pull_n {p}"),
        }
    }

    /// Its label with its SI unit, for plots and tables.
    pub fn label(self) -> String {
        match self {
            Objective::Figure {
                figure,
                statistic: Statistic::Mean,
            } => figure.si_label(),
            Objective::Figure { figure, .. } => format!("worst {}", figure.si_label()),
            Objective::NetTractionAtSlip(s) => format!("net traction at slip {s} (N)"),
            Objective::SlipAtPull(p) => format!("slip at {p} N pull"),
        }
    }

    /// Whether the search maximises it.
    pub fn maximised(self) -> bool {
        match self {
            Objective::Figure { figure, .. } => figure.higher_is_better(),
            Objective::NetTractionAtSlip(_) => true,
            Objective::SlipAtPull(_) => false,
        }
    }

    /// +1 when maximised, −1 when minimised: `sign · value` is larger for the better section.
    pub fn sign(self) -> f64 {
        if self.maximised() {
            1.0
        } else {
            -1.0
        }
    }

    /// Why the conditions cannot give it: a figure the pull sets in pull mode (the steady net
    /// traction balances the applied pull, whatever the section), a curve without two
    /// conditions, or a stated point the range cannot reach.
    pub fn check(self, conditions: &Conditions) -> Result<(), String> {
        match self {
            Objective::Figure { figure, .. } => {
                if figure.entry().set_by_pull && conditions.mode == Mode::Pull {
                    return Err(format!(
                        "{} needs `scenario.wheel.mode` \"slip\" (in pull mode the pull sets it, \
                         whatever the section); for the pull a wheel reaches at a slip, \
                         {{\"net_traction_at_slip\": S}} over `range.pulls_n`",
                        figure.key()
                    ));
                }
                Ok(())
            }
            Objective::NetTractionAtSlip(_) | Objective::SlipAtPull(_) => {
                if conditions.omega_varies {
                    return Err(format!(
                        "{} reads one pull–slip curve: give one angular velocity",
                        self.key()
                    ));
                }
                let xs = conditions.xs();
                if xs.len() < 2 {
                    return Err(format!(
                        "{} reads the pull–slip curve: `range` needs two conditions at least",
                        self.key()
                    ));
                }
                let (lo, hi) = span(&xs);
                let stated = match (self, conditions.mode) {
                    (Objective::NetTractionAtSlip(s), Mode::Slip) => Some(s),
                    (Objective::SlipAtPull(p), Mode::Pull) => Some(p),
                    _ => None,
                };
                match stated {
                    Some(v) if !(lo..=hi).contains(&v) => Err(format!(
                        "{} lies outside the range's {} {lo}–{hi}",
                        self.key(),
                        conditions.variable()
                    )),
                    _ => Ok(()),
                }
            }
        }
    }

    /// Its value on one bed from the runs of every condition there (in the conditions' order),
    /// or why there is none.
    pub fn value(self, conditions: &Conditions, runs: &[Measured]) -> Result<f64, String> {
        let v = match self {
            Objective::Figure { figure, statistic } => statistic.over(figure, conditions, runs),
            Objective::NetTractionAtSlip(s) => {
                let curve = pull_slip(conditions, runs);
                let v = read_off(&curve, |p| p.1, |p| p.0, s);
                if v.is_none() {
                    return Err(format!("its pull–slip curve does not reach slip {s}"));
                }
                v.unwrap_or(f64::NAN)
            }
            Objective::SlipAtPull(p) => {
                let curve = pull_slip(conditions, runs);
                let v = read_off(&curve, |q| q.0, |q| q.1, p);
                if v.is_none() {
                    return Err(format!("its pull–slip curve does not reach {p} N"));
                }
                v.unwrap_or(f64::NAN)
            }
        };
        if v.is_finite() {
            return Ok(v);
        }
        let f = self.run_figure();
        let at = runs
            .iter()
            .zip(&conditions.list)
            .find(|(m, _)| !m.value(f).is_finite());
        Err(match at {
            Some((m, c)) if !m.sound => format!(
                "no {f} in one of its conditions: its pass at {} is no measurement (the wheel \
                 near the floor, or discs stopped at a wall)",
                conditions.label(c)
            ),
            Some((_, c)) => format!(
                "no {f} in one of its conditions: its run at {} has none",
                conditions.label(c)
            ),
            None => format!("no {f} in one of its conditions"),
        })
    }
}

impl Statistic {
    /// The statistic of `figure` over the runs of every condition (NaN when a condition has no
    /// value of it).
    pub fn over(self, figure: Figure, conditions: &Conditions, runs: &[Measured]) -> f64 {
        let values: Vec<(f64, f64)> = conditions
            .list
            .iter()
            .zip(runs)
            .map(|(c, m)| (c.weight, m.value(figure)))
            .collect();
        if values.len() == 1 {
            return values[0].1;
        }
        if values.len() != conditions.len() || values.iter().any(|v| !v.1.is_finite()) {
            return f64::NAN;
        }
        match self {
            Statistic::Mean => {
                let w: f64 = values.iter().map(|v| v.0).sum();
                values.iter().map(|v| v.0 * v.1).sum::<f64>() / w
            }
            Statistic::Worst => {
                let sign = if figure.higher_is_better() { 1.0 } else { -1.0 };
                values
                    .iter()
                    .filter(|v| v.0 > 0.0)
                    .map(|v| sign * v.1)
                    .fold(f64::INFINITY, f64::min)
                    * sign
            }
        }
    }
}

/// The (pull, slip) of each condition in the range's order: the condition's pull and the
/// measured slip in pull mode, the measured net traction and the prescribed slip in slip mode.
fn pull_slip(conditions: &Conditions, runs: &[Measured]) -> Vec<(f64, f64)> {
    conditions
        .list
        .iter()
        .zip(runs)
        .map(|(c, m)| match conditions.mode {
            Mode::Pull => (c.x, m.value(Figure::Slip)),
            Mode::Slip => (m.value(Figure::NetTractionN), c.x),
        })
        .collect()
}

/// Where the polyline `curve` (in its order) first reaches `q(p) = target`: `out` interpolated
/// linearly between the two points that bracket it; None when no segment does.
pub fn read_off(
    curve: &[(f64, f64)],
    q: impl Fn(&(f64, f64)) -> f64,
    out: impl Fn(&(f64, f64)) -> f64,
    target: f64,
) -> Option<f64> {
    if curve
        .iter()
        .any(|p| !(q(p).is_finite() && out(p).is_finite()))
    {
        return None;
    }
    if let Some(p) = curve.iter().find(|p| q(p) == target) {
        return Some(out(p));
    }
    curve.windows(2).find_map(|w| {
        let (a, b) = (q(&w[0]) - target, q(&w[1]) - target);
        (a * b < 0.0).then(|| {
            let t = a / (a - b);
            out(&w[0]) + t * (out(&w[1]) - out(&w[0]))
        })
    })
}

/// The least and largest of `v`.
pub fn span(v: &[f64]) -> (f64, f64) {
    v.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
            (lo.min(x), hi.max(x))
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::figures::FigureValues;
    use crate::optimise::range::pulls;

    fn run(eta: f64, slip: f64) -> Measured {
        Measured {
            values: FigureValues::default()
                .with(Figure::TractiveEfficiency, eta)
                .with(Figure::Slip, slip),
            pull_held: true,
            sound: true,
        }
    }

    /// A bed without a value says at which pull, and whether that pass was no measurement (the
    /// user story: c05 of the design-range benchmark left the study "with no power efficiency in
    /// one of its conditions", and nobody could tell which or why).
    #[test]
    fn a_bed_without_a_value_names_the_pull_and_whether_its_pass_was_no_measurement() {
        let c = pulls(&[2.0, 6.0, 10.0], &[1.0; 3]);
        let mut runs = [run(0.7, 0.05), run(0.8, 0.1), run(0.9, 0.3)];
        runs[2].sound = false;
        let e = Objective::of(Figure::TractiveEfficiency)
            .value(&c, &runs)
            .unwrap_err();
        assert!(e.contains("its pass at 10 N is no measurement"), "{e}");
        runs[2].sound = true;
        runs[1].values.set(Figure::TractiveEfficiency, None);
        let e = Objective::of(Figure::TractiveEfficiency)
            .value(&c, &runs)
            .unwrap_err();
        assert!(e.ends_with("its run at 6 N has none"), "{e}");
    }

    #[test]
    fn the_weighted_mean_and_the_worst_case_over_three_pulls() {
        let c = pulls(&[2.0, 6.0, 10.0], &[1.0, 2.0, 1.0]);
        let runs = [run(0.7, 0.05), run(0.8, 0.1), run(0.9, 0.3)];
        let mean = Objective::of(Figure::TractiveEfficiency);
        // (0.7 + 1.6 + 0.9) / 4
        assert!((mean.value(&c, &runs).unwrap() - 0.8).abs() < 1e-15);
        let worst = Objective::Figure {
            figure: Figure::TractiveEfficiency,
            statistic: Statistic::Worst,
        };
        assert_eq!(worst.value(&c, &runs).unwrap(), 0.7);
        // the worst slip is the largest
        let slip = Objective::Figure {
            figure: Figure::Slip,
            statistic: Statistic::Worst,
        };
        assert_eq!(slip.value(&c, &runs).unwrap(), 0.3);
    }

    /// In pull mode the net traction at slip s* is the pull at which the measured slip crosses
    /// s*: between 6 N (slip 0.1) and 10 N (0.3), s* = 0.2 lies half way, at 8 N.
    #[test]
    fn the_net_traction_at_a_slip_and_the_slip_at_a_pull_are_read_off_the_curve() {
        let c = pulls(&[2.0, 6.0, 10.0], &[1.0, 1.0, 1.0]);
        let runs = [run(0.7, 0.05), run(0.8, 0.1), run(0.9, 0.3)];
        let nt = Objective::NetTractionAtSlip(0.2);
        assert!((nt.value(&c, &runs).unwrap() - 8.0).abs() < 1e-12);
        let s = Objective::SlipAtPull(4.0);
        assert!((s.value(&c, &runs).unwrap() - 0.075).abs() < 1e-12);
        assert!(!s.maximised() && nt.maximised());
        let e = Objective::NetTractionAtSlip(0.5)
            .value(&c, &runs)
            .unwrap_err();
        assert!(e.contains("does not reach slip 0.5"), "{e}");
        // a stated pull outside the range is refused before anything runs
        assert!(Objective::SlipAtPull(12.0).check(&c).is_err());
        assert!(Objective::SlipAtPull(4.0).check(&c).is_ok());
        assert!(Objective::NetTractionAtSlip(0.2)
            .check(&pulls(&[2.0], &[1.0]))
            .is_err());
    }

    #[test]
    fn a_figure_s_mean_is_its_key_as_before_and_the_others_are_objects() {
        for (json, o) in [
            (
                serde_json::json!("tractive_efficiency"),
                Objective::of(Figure::TractiveEfficiency),
            ),
            (
                serde_json::json!({"figure": "power_efficiency", "statistic": "worst"}),
                Objective::Figure {
                    figure: Figure::PowerEfficiency,
                    statistic: Statistic::Worst,
                },
            ),
            (
                serde_json::json!({"net_traction_at_slip": 0.2}),
                Objective::NetTractionAtSlip(0.2),
            ),
            (
                serde_json::json!({"slip_at_pull_n": 10.0}),
                Objective::SlipAtPull(10.0),
            ),
        ] {
            assert_eq!(
                serde_json::from_value::<Objective>(json.clone()).unwrap(),
                o
            );
            assert_eq!(serde_json::to_value(o).unwrap(), json);
        }
        let o: Objective =
            serde_json::from_value(serde_json::json!({"figure": "efficiency"})).unwrap();
        assert_eq!(o, Objective::of(Figure::TractiveEfficiency));
        for bad in [
            serde_json::json!({"figure": "speed"}),
            serde_json::json!({"net_traction_at_slip": 0.2, "statistic": "worst"}),
            serde_json::json!({}),
        ] {
            assert!(serde_json::from_value::<Objective>(bad).is_err());
        }
    }
}
