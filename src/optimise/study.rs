//! A study: the search, then what a designer reads — the best section with its interval, the
//! runners-up the data cannot tell from it, its paired difference from each built-in section, the
//! Pareto front over two figures, and a confirmation on fresh beds.
//!
//! * **Best**: the search's incumbent; its objective's mean and 95 % Student interval over its
//!   n beds ([`crate::compare::interval`]). Every mean and difference below is of the objective's
//!   own value (a minimised figure's best has the lowest mean); "best" and "highest" follow the
//!   figure's direction.
//! * **Runners-up**: every other usable candidate whose paired difference from the best over their
//!   common beds (≥ 2) is not significant after Holm's adjustment over all those comparisons
//!   (α of the search); with the difference's 95 % interval.
//! * **Built-ins**: the four sections of [`crate::wheel::lug::BUILTIN`] run on the best's beds;
//!   best − built-in, paired, 95 % interval, Holm over the four.
//! * **Pareto front**: each candidate's and built-in's means of the two figures of the
//!   [`ParetoPair`] over the first `beds_first` beds (the beds every candidate ran on, so that the
//!   means are comparable); a point is on the front when no other is at least as good in both and
//!   better in one.
//! * **Confirmation** ([`super::confirm`]): the best and the built-in with the best mean re-run
//!   on `confirm_beds` fresh beds (seeds `first_bed_seed + beds_max + k`, never used in the
//!   search), in every condition: each mean with its interval, their paired difference over the
//!   range and condition by condition, what the best costs in slip, sinkage and power, and the
//!   limits. The search's own figures are biased upwards (the winner of many noisy comparisons
//!   is partly lucky); these are not.
//! * **Recommendation** ([`super::recommend`]): adopt the best or keep the built-in, by how
//!   much, how sure, at what cost, and what to try next; with the curves over the range and the
//!   operating points ([`super::operating`]) of both.
//!
//! The built-ins run first, on the search's beds, so that a limit may name the best of them
//! ([`super::limits`]); every comparison with them pairs the beds the two share.

use serde::{Deserialize, Serialize};

use crate::compare::holm::holm;
use crate::compare::interval::Sample;
use crate::compare::paired::test_pair;
use crate::wheel::lug::{LugShape, BUILTIN};

use super::confirm::{confirm, Confirmation};
use super::curve::{sides, Side};
use super::design::{Space, Wheel};
use super::evaluate::{Evaluator, Job, Objective, ParetoPair, Runs};
use super::family::{Family, Section};
use super::limits::{self, Limits};
use super::objective::Goal;
use super::operating::{operating_points, OperatingPoint};
use super::range::{Conditions, Range};
use super::recommend::{recommend, Recommendation};
use super::search::{search, Candidate, Outcome, SearchConfig, Status};

/// What a study asks for.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StudyConfig {
    /// The family.
    pub family: Family,
    /// The objective.
    pub objective: Objective,
    /// The figures of the Pareto front.
    pub pareto: ParetoPair,
    /// The search.
    pub search: SearchConfig,
    /// Fresh beds of the confirmation; 0 leaves it out.
    pub confirm_beds: Option<usize>,
    /// The working range: the conditions every candidate runs in ([`super::range`]); default
    /// the scenario's own.
    #[serde(skip_serializing_if = "Range::is_default")]
    pub range: Range,
    /// Bounds on figures the best must meet ([`super::limits`]).
    #[serde(skip_serializing_if = "Limits::is_empty")]
    pub limits: Limits,
}

impl StudyConfig {
    /// The confirmation's beds: `confirm_beds`, default `beds_max`.
    pub fn confirm_beds(&self) -> usize {
        self.confirm_beds.unwrap_or(self.search.beds_max)
    }

    /// The conditions of the range (1 without one): its pulls or slips times its angular
    /// velocities.
    pub fn conditions(&self) -> usize {
        let r = &self.range;
        r.pulls_n.len().max(r.slips.len()).max(1) * r.angular_velocities_deg_s.len().max(1)
    }

    /// The most simulations the study can run: the search's budget, the built-ins on the search's
    /// beds and the confirmation, each in every condition.
    pub fn max_simulations(&self) -> usize {
        self.search.budget
            + self.conditions() * (BUILTIN.len() * self.search.beds_max + 2 * self.confirm_beds())
    }
}

/// A study ready to run: its configuration, the design space on its wheel, its conditions.
#[derive(Debug, Clone)]
pub struct Setup {
    /// What was asked.
    pub config: StudyConfig,
    /// The family on the scenario's wheel.
    pub space: Space,
    /// The conditions of the range.
    pub conditions: Conditions,
}

/// A mean with its interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// Beds.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Half-width of the 95 % interval (None below 2 beds).
    pub ci95: Option<f64>,
}

impl From<Sample> for Estimate {
    fn from(s: Sample) -> Estimate {
        Estimate {
            n: s.n,
            mean: s.mean,
            ci95: s.ci95(),
        }
    }
}

/// A paired difference a − b.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Difference {
    /// Common beds.
    pub n: usize,
    /// Mean difference.
    pub mean: f64,
    /// Half-width of its 95 % interval.
    pub ci95: Option<f64>,
    /// Two-sided p.
    pub p: Option<f64>,
    /// Holm-adjusted p in its family of comparisons.
    pub p_holm: Option<f64>,
    /// p_holm ≤ α.
    pub significant: bool,
}

/// A runner-up.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunnerUp {
    /// The candidate.
    pub name: String,
    /// Its parameters.
    pub section: Section,
    /// Its lug count, when the count varies.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lug_count: Option<usize>,
    /// Best − it.
    pub difference: Difference,
    /// Its objective over its beds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub objective: Option<Estimate>,
    /// Its slip, sinkage and power efficiency over the range.
    #[serde(default)]
    pub sides: Vec<Side>,
}

/// A built-in section against the best.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BuiltinComparison {
    /// Its name.
    pub name: String,
    /// Its parameters in the family.
    pub section: Section,
    /// Its objective on the search's beds.
    pub objective: Estimate,
    /// Best − it.
    pub difference: Difference,
    /// Its slip, sinkage and power efficiency over the range there.
    #[serde(default)]
    pub sides: Vec<Side>,
}

/// One point of the Pareto plot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParetoPoint {
    /// Candidate or built-in.
    pub name: String,
    /// Whether it is a built-in.
    pub builtin: bool,
    /// The first figure's mean, signed larger-is-better.
    pub x: f64,
    /// The second's.
    pub y: f64,
    /// On the front.
    pub on_front: bool,
}

/// Simulations by purpose.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Simulations {
    /// Design, race and refinement.
    pub search: usize,
    /// The built-ins on the search's beds.
    pub builtins: usize,
    /// The confirmation.
    pub confirmation: usize,
    /// All of them.
    pub total: usize,
    /// The budget of the search.
    pub budget: usize,
    /// Every candidate on `beds_max` beds: what the race saves against.
    pub exhaustive: usize,
}

/// A study's result.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StudyResult {
    /// What was asked.
    pub config: StudyConfig,
    /// The confirmation (what a report leads with); None without a best or with `confirm_beds` 0.
    pub confirmation: Option<Confirmation>,
    /// The best candidate's name.
    pub best: Option<String>,
    /// Its parameters.
    pub best_section: Option<Section>,
    /// Its polygon (m).
    pub best_vertices_m: Option<Vec<[f64; 2]>>,
    /// Its lug count, when the count varies.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub best_lug_count: Option<usize>,
    /// Its objective over its beds.
    pub best_objective: Option<Estimate>,
    /// Its slip, sinkage and power efficiency over the range on its beds.
    #[serde(default)]
    pub best_sides: Vec<Side>,
    /// The candidates the data cannot tell from it.
    pub runners_up: Vec<RunnerUp>,
    /// The built-ins against it.
    pub builtins: Vec<BuiltinComparison>,
    /// The Pareto plot.
    pub pareto: Vec<ParetoPoint>,
    /// The conditions of the range (None: the scenario's own, one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub conditions: Option<Conditions>,
    /// What the scenario fixes of the wheel (for the spacing and the rubber per wheel).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheel: Option<Wheel>,
    /// The limits as the search read them (a built-in's values by bed for `best_builtin`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub limits: Vec<limits::Resolved>,
    /// Where the best and the best built-in peak over the range (on the confirmation's beds, or
    /// the search's without one).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub operating_points: Vec<OperatingPoint>,
    /// What to do: adopt the best or keep the built-in, with the figures behind it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub recommendation: Option<Recommendation>,
    /// Simulations.
    pub simulations: Simulations,
    /// The search itself.
    pub search: Outcome,
}

/// The paired difference a − b (no adjustment yet).
pub(crate) fn difference(a: &[(u64, f64)], b: &[(u64, f64)]) -> Difference {
    let t = test_pair(a, b);
    Difference {
        n: t.common_beds,
        mean: t.mean,
        ci95: t.ci95,
        p: t.p_value,
        p_holm: None,
        significant: false,
    }
}

/// Holm-adjusts `diffs` as one family at level `alpha`.
pub(crate) fn adjust(diffs: &mut [Difference], alpha: f64) {
    let adjusted = holm(&diffs.iter().map(|d| d.p).collect::<Vec<_>>());
    for (d, p) in diffs.iter_mut().zip(adjusted) {
        d.p_holm = p;
        d.significant = p.is_some_and(|p| p <= alpha);
    }
}

/// The points on the Pareto front (maximising both coordinates).
pub fn front(points: &[(f64, f64)]) -> Vec<bool> {
    points
        .iter()
        .map(|&(x, y)| {
            x.is_finite()
                && y.is_finite()
                && !points
                    .iter()
                    .any(|&(a, b)| a >= x && b >= y && (a > x || b > y))
        })
        .collect()
}

/// Runs the study: the built-ins on the search's beds, the search, then what is read of its
/// best — the runners-up, the built-ins against it, the Pareto plot, the confirmation on fresh
/// beds, the operating points and the recommendation.
pub fn run(evaluator: &dyn Evaluator, setup: &Setup) -> StudyResult {
    let cfg = &setup.config;
    let s = &cfg.search;
    let conditions = &setup.conditions;
    let builtins = Builtins::on_search_beds(evaluator, setup);
    let numeric = limits::resolve(&cfg.limits, conditions, None);
    let plain = Goal {
        objective: cfg.objective,
        conditions: conditions.clone(),
        limits: numeric,
    };
    let top = builtins.best(&plain);
    let goal = Goal {
        limits: limits::resolve(
            &cfg.limits,
            conditions,
            top.map(|i| (builtins.shapes[i].1.name(), builtins.runs[i].as_slice())),
        ),
        ..plain
    };
    let outcome = search(evaluator, &setup.space, &goal, s);
    let mut sims = Simulations {
        search: outcome.simulations,
        builtins: builtins.simulations,
        confirmation: 0,
        total: 0,
        budget: s.budget,
        exhaustive: outcome.candidates.len() * s.beds_max * conditions.len(),
    };
    let best = outcome.best.map(|i| &outcome.candidates[i]);
    let single = conditions.len() == 1;
    let mut result = StudyResult {
        config: cfg.clone(),
        confirmation: None,
        best: best.map(|b| b.name.clone()),
        best_section: best.map(|b| b.section),
        best_vertices_m: best.and_then(|b| b.section.vertices_m().ok()),
        best_lug_count: best.and_then(|b| b.lug_count),
        best_objective: best.map(|b| b.sample(&goal, b.figures.len()).into()),
        best_sides: best.map_or(Vec::new(), |b| sides(conditions, &b.figures)),
        runners_up: Vec::new(),
        builtins: Vec::new(),
        pareto: Vec::new(),
        conditions: (!single).then(|| conditions.clone()),
        wheel: Some(setup.space.wheel),
        limits: goal.limits.clone(),
        operating_points: Vec::new(),
        recommendation: None,
        simulations: sims,
        search: outcome.clone(),
    };
    if let Some(best) = best {
        result.runners_up = runners_up(cfg, &goal, &outcome, best);
        result.builtins = builtins.against(cfg, &goal, best);
        result.pareto = pareto(cfg, conditions, &outcome, &builtins);
        if let Some(top) = top {
            let (section, shape) = &builtins.shapes[top];
            if let Some((confirmation, n)) =
                confirm(evaluator, setup, &goal, best, (section, shape))
            {
                sims.confirmation = n;
                result.confirmation = Some(confirmation);
            }
        }
        let (best_runs, builtin_runs) = match &result.confirmation {
            Some(c) => (c.best_runs.clone(), c.builtin_runs.clone()),
            None => (
                best.figures.clone(),
                top.map_or(Vec::new(), |i| builtins.runs[i].clone()),
            ),
        };
        result.operating_points = operating_points(&best.name, conditions, &best_runs);
        if let Some(i) = top {
            result.operating_points.extend(operating_points(
                builtins.shapes[i].1.name(),
                conditions,
                &builtin_runs,
            ));
        }
        result.recommendation = Some(recommend(setup, &goal, &result, best));
    } else {
        let builtin = top.map(|i| {
            let runs = &builtins.runs[i];
            (
                builtins.shapes[i].1.name(),
                Estimate::from(goal.sample(runs, runs.len())),
            )
        });
        result.recommendation = Some(super::recommend::without_survivor(&result, builtin));
    }
    sims.total = sims.search + sims.builtins + sims.confirmation;
    result.simulations = sims;
    // the recommendation's sentence is the study's verdict: one writer for every page
    let sentence = super::verdict::verdict(&result).sentence;
    if let Some(rec) = result.recommendation.as_mut() {
        rec.lead = sentence;
    }
    result
}

fn sample_of(v: &[(u64, f64)]) -> Sample {
    Sample::of(&v.iter().map(|x| x.1).collect::<Vec<_>>())
}

/// Every other usable candidate on ≥ 2 beds that the paired test (Holm over all of them) cannot
/// tell from the best; the closest first.
fn runners_up(
    cfg: &StudyConfig,
    goal: &Goal,
    outcome: &Outcome,
    best: &Candidate,
) -> Vec<RunnerUp> {
    let best_by_bed = best.by_bed(goal);
    let others: Vec<&Candidate> = outcome
        .candidates
        .iter()
        .filter(|c| {
            c.name != best.name
                && !matches!(c.status, Status::Failed { .. } | Status::NotHeld { .. })
                && c.figures.len() >= 2
        })
        .collect();
    let mut diffs: Vec<Difference> = others
        .iter()
        .map(|c| difference(&best_by_bed, &c.by_bed(goal)))
        .collect();
    adjust(&mut diffs, cfg.search.alpha);
    let mut runners: Vec<RunnerUp> = others
        .iter()
        .zip(diffs)
        .filter(|(_, d)| !d.significant)
        .map(|(c, d)| RunnerUp {
            name: c.name.clone(),
            section: c.section,
            lug_count: c.lug_count,
            difference: d,
            objective: Some(c.sample(goal, c.figures.len()).into()),
            sides: sides(&goal.conditions, &c.figures),
        })
        .collect();
    // best − it is ≥ 0 in the objective's direction: the closest has the smallest signed gap
    let sign = goal.objective.sign();
    runners.sort_by(|a, b| (sign * a.difference.mean).total_cmp(&(sign * b.difference.mean)));
    runners
}

/// The built-in sections run on the search's beds.
pub(crate) struct Builtins {
    /// Their parameters and polygons.
    pub(crate) shapes: Vec<(Section, LugShape)>,
    /// Per built-in, its runs on each of the search's beds where its wheel held in every
    /// condition and the objective has a value.
    pub(crate) runs: Vec<Vec<(u64, Runs)>>,
    /// Simulations run.
    simulations: usize,
}

/// The four built-ins: their parameters and their exact polygons.
pub(crate) fn builtin_shapes() -> Vec<(Section, LugShape)> {
    BUILTIN
        .iter()
        .filter_map(|n| Some((Section::builtin(n)?, LugShape::builtin(n)?)))
        .collect()
}

impl Builtins {
    /// Runs every built-in, at the scenario's lug count, on the search's `beds_max` beds in every
    /// condition.
    fn on_search_beds(evaluator: &dyn Evaluator, setup: &Setup) -> Builtins {
        let s = &setup.config.search;
        let conditions = &setup.conditions;
        let shapes = builtin_shapes();
        let seeds: Vec<u64> = (0..s.beds_max).map(|k| s.bed_seed(k)).collect();
        let jobs: Vec<Job> = shapes
            .iter()
            .flat_map(|(sec, shape)| {
                seeds.iter().flat_map(move |&seed| {
                    conditions.list.iter().map(move |c| Job {
                        section: *sec,
                        shape: shape.clone(),
                        lug_count: None,
                        condition: *c,
                        seed,
                    })
                })
            })
            .collect();
        let results = evaluator.evaluate(&jobs);
        let goal = Goal {
            objective: setup.config.objective,
            conditions: conditions.clone(),
            limits: Vec::new(),
        };
        let per_bed = conditions.len().max(1);
        let mut runs: Vec<Vec<(u64, Runs)>> = vec![Vec::new(); shapes.len()];
        for (k, (bed, results)) in jobs
            .chunks(per_bed)
            .zip(results.chunks(per_bed))
            .enumerate()
        {
            let held: Option<Vec<_>> = results
                .iter()
                .map(|r| r.as_ref().ok().and_then(|f| goal.counted(f)))
                .collect();
            if let Some(r) = held.map(Runs) {
                if goal.value(&r).is_ok() {
                    runs[k / seeds.len().max(1)].push((bed[0].seed, r));
                }
            }
        }
        Builtins {
            shapes,
            runs,
            simulations: jobs.len(),
        }
    }

    /// The built-in with the best mean objective over its beds, among those that meet `plain`'s
    /// limits on average when any does (ties: the later, as before).
    fn best(&self, plain: &Goal) -> Option<usize> {
        let sign = plain.objective.sign();
        let scored: Vec<(usize, f64)> = self
            .runs
            .iter()
            .enumerate()
            .map(|(i, r)| (i, plain.sample(r, r.len()).mean))
            .filter(|(_, m)| m.is_finite())
            .collect();
        let meeting: Vec<(usize, f64)> = scored
            .iter()
            .copied()
            .filter(|&(i, _)| plain.meets(&self.runs[i], self.runs[i].len()))
            .collect();
        let pool = if meeting.is_empty() { scored } else { meeting };
        pool.into_iter()
            .max_by(|a, b| (sign * a.1).total_cmp(&(sign * b.1)))
            .map(|(i, _)| i)
    }

    /// Each built-in's objective and best − it, paired, Holm over the built-ins.
    fn against(&self, cfg: &StudyConfig, goal: &Goal, best: &Candidate) -> Vec<BuiltinComparison> {
        let best_by_bed = best.by_bed(goal);
        let mut diffs: Vec<Difference> = self
            .runs
            .iter()
            .map(|r| difference(&best_by_bed, &goal.by_bed(r)))
            .collect();
        adjust(&mut diffs, cfg.search.alpha);
        self.shapes
            .iter()
            .zip(&self.runs)
            .zip(diffs)
            .map(|(((sec, shape), runs), d)| BuiltinComparison {
                name: shape.name().to_string(),
                section: *sec,
                objective: sample_of(&goal.by_bed(runs)).into(),
                difference: d,
                sides: sides(&goal.conditions, runs),
            })
            .collect()
    }
}

/// The Pareto plot: every candidate's and built-in's means of the pair's figures (each the
/// weighted mean over the range on a bed) over the first `beds_first` beds (those that ran on
/// all of them), and which are on the front.
fn pareto(
    cfg: &StudyConfig,
    conditions: &Conditions,
    outcome: &Outcome,
    builtins: &Builtins,
) -> Vec<ParetoPoint> {
    let s = &cfg.search;
    let first: Vec<u64> = (0..s.beds_first).map(|k| s.bed_seed(k)).collect();
    let mean_pair = |figs: &[(u64, Runs)]| -> Option<(f64, f64)> {
        let pts: Vec<(f64, f64)> = figs
            .iter()
            .filter(|(seed, _)| first.contains(seed))
            .map(|(_, r)| cfg.pareto.of(conditions, &r.0))
            .collect();
        (pts.len() == first.len()).then(|| {
            let n = pts.len() as f64;
            (
                pts.iter().map(|p| p.0).sum::<f64>() / n,
                pts.iter().map(|p| p.1).sum::<f64>() / n,
            )
        })
    };
    let mut named: Vec<(String, bool, (f64, f64))> = Vec::new();
    for c in &outcome.candidates {
        if let Some(p) = mean_pair(&c.figures) {
            named.push((c.name.clone(), false, p));
        }
    }
    for ((_, shape), runs) in builtins.shapes.iter().zip(&builtins.runs) {
        if let Some(p) = mean_pair(runs) {
            named.push((shape.name().to_string(), true, p));
        }
    }
    let on = front(&named.iter().map(|n| n.2).collect::<Vec<_>>());
    named
        .into_iter()
        .zip(on)
        .map(|((name, builtin, (x, y)), on_front)| ParetoPoint {
            name,
            builtin,
            x,
            y,
            on_front,
        })
        .collect()
}
