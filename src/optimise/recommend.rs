//! What a designer is told to do, as data: adopt the best section found, or keep the best
//! built-in — against what, by how much, how sure, at what cost in slip, sinkage and power, where
//! over the range each is better — and what to try next. Its sentence ([`Recommendation::lead`])
//! is the study's verdict, written by [`super::verdict`] alone from these fields.
//!
//! **Adopt** only when the confirmation on fresh beds ([`super::confirm`]) shows the best better
//! than the built-in in the objective's direction with p ≤ α, and the best meets every limit
//! there on average. Otherwise **keep** the built-in: the best cannot be told from it, is worse,
//! breaks a limit, or was not confirmed.
//!
//! The worst condition is the one where best − built-in, signed so that larger is better, is
//! least: the pull at which the best gains least (or loses most).

use serde::{Deserialize, Serialize};

use crate::compare::interval::t_quantile;
use crate::compare::power::{replicates_to_resolve, POWER};
use crate::figures::Figure;

use super::confirm::{ConditionDifference, FigureDifference};
use super::family::PARAMETERS;
use super::objective::{Goal, Objective};
use super::search::{Candidate, Status};
use super::study::{Difference, Setup, StudyResult};

/// The recommendation (module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Recommendation {
    /// Adopt the best found (true), or keep the built-in.
    pub adopt: bool,
    /// What to use: the best candidate's name, or the built-in's (empty when neither measured).
    pub recommended: String,
    /// The best candidate found (empty when none survived the search).
    pub best: String,
    /// The built-in it was held against (None when no built-in had values).
    pub against: Option<String>,
    /// The objective's key.
    pub objective: String,
    /// Where the figures below come from: `fresh beds` or `search beds`.
    pub on: String,
    /// Best − built-in in the objective over the range (None without a built-in).
    pub advantage: Option<Difference>,
    /// The condition where the best gains least (more than one condition).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub worst: Option<ConditionDifference>,
    /// Conditions where the best is significantly better (Holm over the conditions).
    #[serde(default)]
    pub better_at: Vec<String>,
    /// Conditions where it is significantly worse.
    #[serde(default)]
    pub worse_at: Vec<String>,
    /// What the best costs against the built-in: slip, sinkage, power efficiency over the range.
    #[serde(default)]
    pub costs: Vec<FigureDifference>,
    /// Limits the best breaks on the confirmation's beds.
    #[serde(default)]
    pub broken: Vec<String>,
    /// The study's sentence ([`super::verdict`], its one writer): set by the study once the
    /// recommendation is made.
    pub lead: String,
    /// What to try next, one line each.
    pub next: Vec<String>,
}

/// The recommendation of a study whose search found `best`.
pub fn recommend(setup: &Setup, goal: &Goal, r: &StudyResult, best: &Candidate) -> Recommendation {
    let alpha = setup.config.search.alpha;
    let objective = goal.objective;
    let sign = objective.sign();
    let (on, advantage, against, worst, better_at, worse_at, costs, broken) = match &r.confirmation
    {
        Some(c) => {
            let signed = |d: &ConditionDifference| sign * d.difference.mean;
            let worst = c
                .by_condition
                .iter()
                .filter(|d| d.difference.mean.is_finite())
                .min_by(|a, b| signed(a).total_cmp(&signed(b)))
                .cloned();
            let at = |better: bool| -> Vec<String> {
                c.by_condition
                    .iter()
                    .filter(|d| {
                        d.difference.significant && ((sign * d.difference.mean > 0.0) == better)
                    })
                    .map(|d| d.condition.clone())
                    .collect()
            };
            (
                "fresh beds",
                Some(c.difference),
                Some(c.builtin.clone()),
                worst,
                at(true),
                at(false),
                c.sides.clone(),
                c.limits
                    .iter()
                    .filter(|l| !l.met)
                    .map(|l| l.limit.clone())
                    .collect(),
            )
        }
        None => {
            let top = r
                .builtins
                .iter()
                .filter(|b| b.objective.mean.is_finite())
                .max_by(|a, b| (sign * a.objective.mean).total_cmp(&(sign * b.objective.mean)));
            (
                "search beds",
                top.map(|b| b.difference),
                top.map(|b| b.name.clone()),
                None,
                Vec::new(),
                Vec::new(),
                Vec::new(),
                Vec::new(),
            )
        }
    };
    let confirmed_better = r.confirmation.is_some()
        && advantage.is_some_and(|d| d.p.is_some_and(|p| p <= alpha) && sign * d.mean > 0.0);
    let adopt = confirmed_better && broken.is_empty();
    let recommended = match (&against, adopt) {
        (Some(b), false) => b.clone(),
        _ => best.name.clone(),
    };
    let mut rec = Recommendation {
        adopt,
        recommended,
        best: best.name.clone(),
        against,
        objective: objective.key(),
        on: on.to_string(),
        advantage,
        worst,
        better_at,
        worse_at,
        costs,
        broken,
        lead: String::new(),
        next: Vec::new(),
    };
    rec.next = next(setup, goal, r, best, &rec);
    rec
}

/// The recommendation of a study where no candidate survived the search: keep `builtin` (the
/// best built-in on the search's beds, with its objective there), or nothing to recommend when
/// no built-in measured in every condition either. `best` is empty; the lead line counts why the
/// candidates left (failed, did not hold a condition) and `next` says what would let them run.
pub fn without_survivor(
    r: &StudyResult,
    builtin: Option<(&str, super::study::Estimate)>,
) -> Recommendation {
    let candidates = &r.search.candidates;
    let failed = candidates
        .iter()
        .filter(|c| matches!(c.status, Status::Failed { .. }))
        .count();
    let not_held: Vec<Option<&str>> = candidates
        .iter()
        .filter_map(|c| match &c.status {
            Status::NotHeld { condition, .. } => Some(condition.as_deref()),
            _ => None,
        })
        .collect();
    let objective = r.config.objective.key();
    let lead = super::verdict::no_survivor(candidates, &objective, builtin);
    let mut next = Vec::new();
    if let Some(c) = not_held.iter().flatten().next() {
        next.push(format!(
            "A wheel did not hold {c}: a range within what the bed carries (`range.pulls_n`), \
             or a larger bed (`scenario.preset` seed-*), lets the candidates run"
        ));
    }
    if failed > 0 {
        next.push(
            "A candidate failed when a figure had no value in a condition (candidates.csv's \
             detail says which): an objective defined there, or a range without it"
                .into(),
        );
    }
    Recommendation {
        adopt: false,
        recommended: builtin.map_or(String::new(), |b| b.0.to_string()),
        best: String::new(),
        against: builtin.map(|b| b.0.to_string()),
        objective,
        on: "search beds".into(),
        advantage: None,
        worst: None,
        better_at: Vec::new(),
        worse_at: Vec::new(),
        costs: Vec::new(),
        broken: Vec::new(),
        lead,
        next,
    }
}

/// A difference in the objective's display unit: `+2.4 ± 0.9 points`, `−0.05 ± 0.01`.
pub fn shown(objective: Objective, d: &Difference) -> String {
    let (scale, unit, digits) = units(objective.figure().unwrap_or(match objective {
        Objective::NetTractionAtSlip(_) => Figure::ThrustN,
        _ => Figure::Slip,
    }));
    let ci = d
        .ci95
        .map_or(String::new(), |h| format!(" ± {:.digits$}", h * scale));
    format!("{:+.digits$}{ci}{unit}", d.mean * scale)
}

/// A side figure's difference in its display unit: `+0.232 ± 0.011`, `+6.2 ± 0.8 mm`.
pub fn shown_figure(f: Figure, d: &Difference) -> String {
    let (scale, unit, digits) = units(f);
    let ci = d
        .ci95
        .map_or(String::new(), |h| format!(" ± {:.digits$}", h * scale));
    format!("{:+.digits$}{ci}{unit}", d.mean * scale)
}

/// (scale, unit with its space, decimals) of a figure as a designer reads a difference of it:
/// a percentage's difference in points.
fn units(f: Figure) -> (f64, String, usize) {
    let e = f.entry();
    let unit = match e.display_unit {
        "" => String::new(),
        "%" => " points".to_string(),
        u => format!(" {u}"),
    };
    (e.display_scale, unit, e.digits)
}

/// What to try next (module docs of [`super::study`]): each line names what the data show and
/// the spec key that would change it.
fn next(
    setup: &Setup,
    goal: &Goal,
    r: &StudyResult,
    best: &Candidate,
    rec: &Recommendation,
) -> Vec<String> {
    let cfg = &setup.config;
    let mut out = Vec::new();
    if goal.conditions.len() == 1 {
        out.push(
            "Judged at one condition only: `range.pulls_n` (the seed's six: 1.69, 7.4, 11.1, \
             13.6, 19.8, 23.3 N) judges it across the working range"
                .into(),
        );
    }
    if r.search.budget_exhausted {
        out.push(format!(
            "The search stopped on its budget ({} of {} simulations) while still refining: a \
             larger `search.budget` lets it go on",
            r.simulations.search, r.simulations.budget
        ));
    }
    let bounds = cfg.family.bounds.pairs();
    for (k, &u) in best.unit.iter().enumerate() {
        let (name, degenerate) = if k < 5 {
            (PARAMETERS[k], bounds[k].0 == bounds[k].1)
        } else {
            let (lo, hi) = setup.space.counts();
            ("lug_count", lo == hi)
        };
        // no rounding is a bound a designer does not widen
        if degenerate || (name == "tip_round_m" && u <= 0.02) {
            continue;
        }
        let end = if u <= 0.02 {
            "lower"
        } else if u >= 0.98 {
            "upper"
        } else {
            continue;
        };
        out.push(format!(
            "{} sits at the {end} end of `family.bounds.{name}`: widen it",
            best.name
        ));
    }
    let [lo, hi] = cfg.family.constraints.area_m2;
    if (best.area_m2 - lo).abs() <= 0.02 * lo || (best.area_m2 - hi).abs() <= 0.02 * hi {
        out.push(format!(
            "{}'s area, {:.2} cm², is on a bound of `family.constraints.area_m2`: relax it to \
             see whether it decides the answer",
            best.name,
            best.area_m2 * 1e4
        ));
    }
    if !setup.space.count_varies() {
        out.push(format!(
            "The lug count was fixed at {}: `family.bounds.lug_count` makes it a design \
             variable (fewer, taller lugs against more, shorter)",
            setup.space.wheel.lug_count
        ));
    }
    if let (Some(d), Some(c)) = (&rec.advantage, &r.confirmation) {
        let sure = d.p.is_some_and(|p| p <= cfg.search.alpha);
        if !sure && d.n >= 2 {
            let sd = d
                .ci95
                .map(|h| h * (d.n as f64).sqrt() / t_quantile(0.975, (d.n - 1) as f64));
            match sd.and_then(|sd| replicates_to_resolve(d.mean, sd, cfg.search.alpha, POWER)) {
                Some(n) => out.push(format!(
                    "On {} fresh beds the difference is not resolved: about {n} \
                     (`confirm_beds`) would resolve one of this size with 80 % power",
                    c.seeds.len()
                )),
                None => out.push(
                    "The difference is too small to resolve with 1,000 beds: for a designer, \
                     none"
                        .into(),
                ),
            }
        }
    }
    for c in &rec.costs {
        let worse_for_sure = c.difference.p.is_some_and(|p| p <= cfg.search.alpha)
            && c.difference.mean.is_finite()
            && (c.difference.mean > 0.0) != c.figure.higher_is_better();
        let limited = cfg.limits.contains_key(&c.figure);
        if worse_for_sure && !limited && c.figure == Figure::Slip {
            out.push(format!(
                "{} slips more than {} ({}): `\"limits\": {{\"slip\": {{\"at_most\": \
                 \"best_builtin\"}}}}`, or the objective `power_efficiency`, which counts slip, \
                 keeps the search to sections that do not",
                best.name,
                rec.against.as_deref().unwrap_or("the built-in"),
                shown_figure(c.figure, &c.difference)
            ));
        }
    }
    for op in r.operating_points.iter().filter(|o| o.design == best.name) {
        let half = op.beds.div_ceil(2).max(1);
        let var = &op.variable;
        let key = match var.as_str() {
            "pull_n" => "range.pulls_n",
            "slip" => "range.slips",
            _ => "range.angular_velocities_deg_s",
        };
        if op.above >= half {
            out.push(format!(
                "{} of {} still rises at the range's high end ({var} {}): extend `{key}` above \
                 it to find its peak",
                op.figure.label(),
                best.name,
                op.range[1]
            ));
        } else if op.below >= half {
            out.push(format!(
                "{} of {} still rises at the range's low end ({var} {}): extend `{key}` below it",
                op.figure.label(),
                best.name,
                op.range[0]
            ));
        }
    }
    if r.runners_up.len() > 3 {
        out.push(format!(
            "{} other candidates cannot be told from {} on the search's beds: more beds \
             (`search.beds_max`) would separate them",
            r.runners_up.len(),
            best.name
        ));
    }
    out
}
