//! The confirmation on fresh beds: the best section and the best built-in re-run, in every
//! condition of the range, on `confirm_beds` beds the search never used (seeds
//! `first_bed_seed + beds_max + k`), so that the figures a designer acts on are not the search's
//! own (the winner of many noisy comparisons is partly lucky).
//!
//! On the beds where both ran in every condition (a bed where either failed or did not hold is
//! left out of both, pairs kept whole), paired differences best − built-in:
//!
//! * of the objective over the range — the answer;
//! * condition by condition, of the objective's figure ([`Objective::run_figure`]), Holm over
//!   the conditions: where each is better, and by how much;
//! * of slip, sinkage and power efficiency over the range ([`super::curve::SIDE_FIGURES`]): what
//!   the answer costs;
//! * of each limit's excess ([`super::limits`]): whether the best meets it on fresh beds.
//!
//! With the two designs' curves over the range and their runs.

use serde::{Deserialize, Serialize};

use crate::compare::interval::Sample;
use crate::figures::{Figure, Measured};
use crate::wheel::lug::LugShape;

use super::curve::{curve, Curve, SIDE_FIGURES};
use super::evaluate::{Evaluator, Job, Objective, Runs};
use super::family::Section;
use super::limits::by_bed;
use super::objective::{Goal, Statistic};
use super::search::Candidate;
use super::study::{adjust, difference, Difference, Estimate, Setup};

/// The best against the built-in in one condition.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConditionDifference {
    /// The condition in words.
    pub condition: String,
    /// Its condition variable (pull N or slip).
    pub x: f64,
    /// Its angular velocity (°/s).
    pub angular_velocity_deg_s: f64,
    /// The figure compared.
    pub figure: Figure,
    /// The best's value there.
    pub best: Estimate,
    /// The built-in's.
    pub builtin: Estimate,
    /// Best − built-in, Holm over the conditions.
    pub difference: Difference,
}

/// The best against the built-in in one figure over the range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FigureDifference {
    /// The figure.
    pub figure: Figure,
    /// The best's.
    pub best: Estimate,
    /// The built-in's.
    pub builtin: Estimate,
    /// Best − built-in (not adjusted).
    pub difference: Difference,
}

/// A limit on the fresh beds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LimitCheck {
    /// The limit in words.
    pub limit: String,
    /// The best's excess over it (> 0 breaks it), with its interval.
    pub excess: Difference,
    /// Whether the mean excess is ≤ 0.
    pub met: bool,
}

/// The confirmation on fresh beds (module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Confirmation {
    /// The fresh beds' seeds.
    pub seeds: Vec<u64>,
    /// The best's objective there.
    pub best: Estimate,
    /// The built-in compared.
    pub builtin: String,
    /// Its objective there.
    pub builtin_objective: Estimate,
    /// Best − built-in there.
    pub difference: Difference,
    /// Beds on which a run failed or did not hold (left out of both, pairs kept whole).
    pub left_out: usize,
    /// Condition by condition (more than one condition).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub by_condition: Vec<ConditionDifference>,
    /// Slip, sinkage and power efficiency over the range.
    #[serde(default)]
    pub sides: Vec<FigureDifference>,
    /// The limits.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub limits: Vec<LimitCheck>,
    /// The two designs' curves of the objective's figure and the side figures (more than one
    /// condition).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub curves: Vec<Curve>,
    /// The best's runs by bed.
    #[serde(default)]
    pub best_runs: Vec<(u64, Runs)>,
    /// The built-in's runs by bed.
    #[serde(default)]
    pub builtin_runs: Vec<(u64, Runs)>,
}

/// Runs the confirmation of `best` against the built-in `builtin` (its parameters and polygon);
/// with the simulations run. None with `confirm_beds` 0, or when the best has no polygon.
pub fn confirm(
    evaluator: &dyn Evaluator,
    setup: &Setup,
    goal: &Goal,
    best: &Candidate,
    builtin: (&Section, &LugShape),
) -> Option<(Confirmation, usize)> {
    let cfg = &setup.config;
    let s = &cfg.search;
    let conditions = &goal.conditions;
    let n_confirm = cfg.confirm_beds();
    let best_shape = best.section.to_shape(&best.name).ok()?;
    if n_confirm == 0 {
        return None;
    }
    let fresh: Vec<u64> = (0..n_confirm).map(|k| s.bed_seed(s.beds_max + k)).collect();
    let (bsec, bshape) = builtin;
    let mut jobs = Vec::new();
    for &seed in &fresh {
        let both = [
            (best.section, &best_shape, best.lug_count),
            (*bsec, bshape, None),
        ];
        for (section, shape, lug_count) in both {
            for c in &conditions.list {
                jobs.push(Job {
                    section,
                    shape: shape.clone(),
                    lug_count,
                    condition: *c,
                    seed,
                });
            }
        }
    }
    let r = evaluator.evaluate(&jobs);
    let per = conditions.len().max(1);
    let bed = |chunk: &[Result<Measured, String>]| -> Option<Runs> {
        let runs: Option<Vec<Measured>> = chunk
            .iter()
            .map(|r| r.as_ref().ok().and_then(|f| goal.counted(f)))
            .collect();
        runs.map(Runs).filter(|r| goal.value(r).is_ok())
    };
    let (mut a, mut b) = (Vec::new(), Vec::new());
    let mut left_out = 0;
    for (k, &seed) in fresh.iter().enumerate() {
        let at = 2 * per * k;
        match (bed(&r[at..at + per]), bed(&r[at + per..at + 2 * per])) {
            (Some(x), Some(y)) => {
                a.push((seed, x));
                b.push((seed, y));
            }
            _ => left_out += 1,
        }
    }
    let (va, vb) = (goal.by_bed(&a), goal.by_bed(&b));
    let mut d = difference(&va, &vb);
    d.p_holm = d.p;
    d.significant = d.p.is_some_and(|p| p <= s.alpha);
    let multi = conditions.len() > 1;
    let confirmation = Confirmation {
        seeds: fresh,
        best: sample_of(&va).into(),
        builtin: bshape.name().to_string(),
        builtin_objective: sample_of(&vb).into(),
        difference: d,
        left_out,
        by_condition: if multi {
            by_condition(goal, &a, &b, s.alpha)
        } else {
            Vec::new()
        },
        sides: SIDE_FIGURES
            .iter()
            .map(|&f| over_range(f, goal, &a, &b, s.alpha))
            .collect(),
        limits: goal
            .limits
            .iter()
            .map(|l| {
                let e = l.excess(conditions, &a);
                let zero: Vec<(u64, f64)> = e.iter().map(|(s, _)| (*s, 0.0)).collect();
                let mut excess = difference(&e, &zero);
                excess.p_holm = excess.p;
                excess.significant = excess.p.is_some_and(|p| p <= s.alpha);
                LimitCheck {
                    limit: l.text(),
                    met: excess.mean <= 0.0,
                    excess,
                }
            })
            .collect(),
        curves: if multi {
            curves(goal.objective, goal, &best.name, bshape.name(), &a, &b)
        } else {
            Vec::new()
        },
        best_runs: a,
        builtin_runs: b,
    };
    Some((confirmation, jobs.len()))
}

fn sample_of(v: &[(u64, f64)]) -> Sample {
    Sample::of(&v.iter().map(|x| x.1).collect::<Vec<_>>())
}

/// The objective's figure condition by condition, best − built-in, Holm over the conditions.
fn by_condition(
    goal: &Goal,
    a: &[(u64, Runs)],
    b: &[(u64, Runs)],
    alpha: f64,
) -> Vec<ConditionDifference> {
    let figure = goal.objective.run_figure();
    let at = |runs: &[(u64, Runs)], c: usize| -> Vec<(u64, f64)> {
        runs.iter()
            .filter_map(|(s, r)| r.0.get(c).map(|m| (*s, m.value(figure))))
            .filter(|p| p.1.is_finite())
            .collect()
    };
    let mut diffs: Vec<Difference> = (0..goal.conditions.len())
        .map(|c| difference(&at(a, c), &at(b, c)))
        .collect();
    adjust(&mut diffs, alpha);
    goal.conditions
        .list
        .iter()
        .enumerate()
        .zip(diffs)
        .map(|((c, cond), difference)| ConditionDifference {
            condition: goal.conditions.label(cond),
            x: cond.x,
            angular_velocity_deg_s: cond.angular_velocity_deg_s,
            figure,
            best: sample_of(&at(a, c)).into(),
            builtin: sample_of(&at(b, c)).into(),
            difference,
        })
        .collect()
}

/// A figure's weighted mean over the range, best − built-in, paired; significant at p ≤ `alpha`
/// (each side figure a question of its own, unadjusted).
fn over_range(
    figure: Figure,
    goal: &Goal,
    a: &[(u64, Runs)],
    b: &[(u64, Runs)],
    alpha: f64,
) -> FigureDifference {
    let (x, y) = (
        by_bed(figure, Statistic::Mean, &goal.conditions, a),
        by_bed(figure, Statistic::Mean, &goal.conditions, b),
    );
    let mut difference = difference(&x, &y);
    difference.p_holm = difference.p;
    difference.significant = difference.p.is_some_and(|p| p <= alpha);
    FigureDifference {
        figure,
        best: sample_of(&x).into(),
        builtin: sample_of(&y).into(),
        difference,
    }
}

/// The curves of the objective's figure and of the side figures, best's then the built-in's.
fn curves(
    objective: Objective,
    goal: &Goal,
    best: &str,
    builtin: &str,
    a: &[(u64, Runs)],
    b: &[(u64, Runs)],
) -> Vec<Curve> {
    let first = objective.run_figure();
    let mut figures = vec![first];
    figures.extend(SIDE_FIGURES.iter().copied().filter(|&f| f != first));
    let mut out = Vec::new();
    for f in figures {
        out.push(curve(best, f, &goal.conditions, a));
        out.push(curve(builtin, f, &goal.conditions, b));
    }
    out
}
