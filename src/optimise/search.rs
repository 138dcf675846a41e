//! The search: a space-filling design, a race that spends beds where the decision needs them,
//! then a compass refinement around the best, every candidate on the same beds.
//!
//! Beds: the k-th bed of every candidate is the bed of seed `first_bed_seed + k` (common random
//! numbers), so that two candidates' difference on a bed loses the bed's own part and is tested
//! paired ([`crate::compare::paired`]).
//!
//! 1. **Design**: the first `initial` feasible points ([`Family::check`]) of a Halton sequence
//!    (bases 2, 3, 5, 7, 11) in the unit box of the bounds, shifted modulo 1 by a random vector of
//!    the seed (Cranley–Patterson rotation), so that a seed fixes the design and another seed
//!    gives another, equally space-filling one.
//! 2. **Race** (successive halving with a significance cut): at rung j every surviving candidate
//!    runs on the first n_j beds, n_0 = `beds_first`, n_{j+1} = min(2·n_j, `beds_max`). The leader
//!    is the highest mean; each other candidate is tested against it (paired t over the n_j beds,
//!    two-sided, Holm over the rung's m comparisons) and eliminated when it is significantly
//!    worse (p̃ ≤ α). Below the last rung only the best ⌈`keep_fraction`·k⌉ of the k survivors by
//!    mean go on ("halved"). The race ends at n = `beds_max` or with one survivor; its leader is
//!    the incumbent.
//! 3. **Refinement** (compass search, Kolda, Lewis & Torczon 2003, with the step's acceptance a
//!    test): from the incumbent with step h = `initial_step` in the unit box, the feasible points
//!    of u ± h·e_i race with the incumbent (which the halving never drops); the poll point with
//!    the highest mean on `beds_max` beds replaces the incumbent only if it is significantly
//!    better than it there (paired t, one-sided p ≤ α); otherwise h is halved. It stops when
//!    h < `min_step`.
//!
//! The objective is a figure of the table: the search works on its score s = ±value, + for a figure
//! where higher is better and − for one where lower is (rolling resistance, slip, sinkage, drive
//! torque), so that "the highest mean" and "significantly better" above are of s, and a minimised
//! figure is searched as a maximised one. Everything reported (the evaluations, the candidates'
//! means) is the figure's own value.
//!
//! **A range and limits.** A candidate's value on a bed is its objective over every condition of
//! the range there ([`super::objective`]): bringing it to n beds runs n × (conditions) passes. A
//! candidate that does not meet the limits on average ([`super::limits`]) leads a rung, becomes
//! the incumbent or displaces it only when no one that meets them can; one that breaks a limit
//! significantly (one-sided, Holm over the rung) leaves the race ("breaks"); the halving keeps
//! those that meet the limits first.
//!
//! **The lug count** is a sixth coordinate when it varies ([`super::design`]): the design draws
//! it from the sixth Halton base (13) and the poll moves it by ± max(1, round(h·(N_hi − N_lo)))
//! lugs. Without it the five coordinates, the design and the polls are those of before.
//!
//! The budget caps the simulations: a rung that would pass it is not run, and the search ends
//! there with what it has (`budget_exhausted`). A candidate evaluated on a bed is never run on it
//! again (the simulation is deterministic), a job that fails marks its candidate failed, and a
//! wheel that does not hold its pull on a bed marks it not held: both leave the race.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::compare::holm::holm;
use crate::compare::interval::Sample;
use crate::compare::paired::test_pair;

use super::design::{Design, Space};
use super::evaluate::{Evaluator, Job, Runs};
use super::family::Section;
use super::objective::Goal;

/// How the search spends its simulations.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SearchConfig {
    /// Seed of the design's rotation.
    pub seed: u64,
    /// Seed of the first bed; bed k is `first_bed_seed + k`.
    pub first_bed_seed: u64,
    /// Candidates of the space-filling design.
    pub initial: usize,
    /// Beds of the first rung (at least 2: a paired test needs them).
    pub beds_first: usize,
    /// Beds of the last rung and of the refinement's decisions.
    pub beds_max: usize,
    /// Most simulations of the search (design, race and refinement).
    pub budget: usize,
    /// Fraction of the survivors that go on below the last rung.
    pub keep_fraction: f64,
    /// Significance level of the eliminations and of a refinement step.
    pub alpha: f64,
    /// First compass step, as a fraction of each bound's span.
    pub initial_step: f64,
    /// The refinement stops below this step.
    pub min_step: f64,
}

impl Default for SearchConfig {
    fn default() -> SearchConfig {
        SearchConfig {
            seed: 1,
            first_bed_seed: 1,
            initial: 24,
            beds_first: 3,
            beds_max: 8,
            budget: 240,
            keep_fraction: 0.5,
            alpha: 0.05,
            initial_step: 0.125,
            min_step: 0.03,
        }
    }
}

/// Why a [`SearchConfig`] cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("`search.{field}`: {message}")]
pub struct ConfigError {
    /// The field.
    pub field: &'static str,
    /// What is wrong.
    pub message: String,
}

impl SearchConfig {
    /// Checks the settings, naming the first bad one.
    pub fn check(&self) -> Result<(), ConfigError> {
        let bad = |field, message: &str| {
            Err(ConfigError {
                field,
                message: message.into(),
            })
        };
        if !(2..=1000).contains(&self.initial) {
            return bad("initial", "between 2 and 1000 candidates");
        }
        if self.beds_first < 2 {
            return bad("beds_first", "at least 2 beds (a paired test needs two)");
        }
        if self.beds_max < self.beds_first || self.beds_max > 100 {
            return bad("beds_max", "between beds_first and 100");
        }
        if self.budget < self.initial * self.beds_first {
            return bad(
                "budget",
                "at least initial × beds_first simulations (the first rung)",
            );
        }
        if !(self.keep_fraction > 0.0 && self.keep_fraction <= 1.0) {
            return bad("keep_fraction", "in (0, 1]");
        }
        if !(self.alpha > 0.0 && self.alpha < 1.0) {
            return bad("alpha", "in (0, 1)");
        }
        if !(self.min_step > 0.0 && self.initial_step >= self.min_step && self.initial_step <= 1.0)
        {
            return bad("initial_step", "0 < min_step ≤ initial_step ≤ 1");
        }
        if self
            .first_bed_seed
            .checked_add(self.beds_max as u64 + 1000)
            .is_none()
        {
            return bad("first_bed_seed", "leaves no room for the beds");
        }
        Ok(())
    }

    /// The seed of bed k.
    pub fn bed_seed(&self, k: usize) -> u64 {
        self.first_bed_seed + k as u64
    }
}

/// Where a candidate comes from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Origin {
    /// The space-filling design.
    Design,
    /// A compass poll with this step (fraction of the box).
    Refine {
        /// The step.
        step: f64,
    },
}

/// Where a candidate stands.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "status")]
pub enum Status {
    /// Still in (at the end: evaluated on the last rung and not eliminated).
    Alive,
    /// Significantly worse than the leader at a rung.
    Worse {
        /// Beds it had.
        beds: usize,
        /// The leader it lost to.
        leader: String,
        /// Holm-adjusted p.
        p_holm: f64,
    },
    /// Below the kept fraction at a rung.
    Halved {
        /// Beds it had.
        beds: usize,
    },
    /// A simulation of it failed.
    Failed {
        /// Why.
        reason: String,
    },
    /// The wheel did not hold its pull on a bed.
    NotHeld {
        /// The bed's seed.
        seed: u64,
        /// The condition (when the range has more than one).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        condition: Option<String>,
    },
    /// Significantly breaks a limit at a rung.
    Breaks {
        /// Beds it had.
        beds: usize,
        /// The limit, in words.
        limit: String,
        /// Its mean excess over the limit.
        excess: f64,
        /// Holm-adjusted one-sided p.
        p_holm: f64,
    },
}

impl Status {
    /// Its short name, for tables.
    pub fn key(&self) -> &'static str {
        match self {
            Status::Alive => "alive",
            Status::Worse { .. } => "worse",
            Status::Halved { .. } => "halved",
            Status::Failed { .. } => "failed",
            Status::NotHeld { .. } => "not_held",
            Status::Breaks { .. } => "breaks",
        }
    }
}

/// One candidate section and what is known of it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Candidate {
    /// Its name (`c00`, `c01`, …).
    pub name: String,
    /// Where it comes from.
    pub origin: Origin,
    /// The parameters.
    pub section: Section,
    /// Lugs on the wheel, when the count varies.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lug_count: Option<usize>,
    /// The point of the unit box.
    pub unit: Vec<f64>,
    /// Its area (m²).
    pub area_m2: f64,
    /// Per bed seed its runs (one per condition), in bed order.
    pub figures: Vec<(u64, Runs)>,
    /// Where it stands.
    pub status: Status,
}

impl Candidate {
    /// Its design point.
    pub fn design(&self) -> Design {
        Design {
            section: self.section,
            lug_count: self.lug_count,
        }
    }

    /// (bed seed, objective) over its beds.
    pub fn by_bed(&self, goal: &Goal) -> Vec<(u64, f64)> {
        goal.by_bed(&self.figures)
    }

    /// (bed seed, score) over its beds: the objective signed so that larger is better.
    fn scores(&self, goal: &Goal) -> Vec<(u64, f64)> {
        let sign = goal.objective.sign();
        self.by_bed(goal)
            .into_iter()
            .map(|(s, v)| (s, sign * v))
            .collect()
    }

    /// Its mean score over its first `n` beds (larger is better).
    fn score(&self, goal: &Goal, n: usize) -> f64 {
        goal.objective.sign() * self.sample(goal, n).mean
    }

    /// Its objective over its first `n` beds.
    pub fn sample(&self, goal: &Goal, n: usize) -> Sample {
        goal.sample(&self.figures, n)
    }

    /// Whether it is still a candidate (not failed, held its pull): the usable ones compare.
    pub fn usable(&self) -> bool {
        !matches!(self.status, Status::Failed { .. } | Status::NotHeld { .. })
    }
}

/// One evaluation, in the order run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Evaluation {
    /// The candidate.
    pub candidate: String,
    /// The bed.
    pub seed: u64,
    /// The phase: `design`, `race`, `refine`.
    pub phase: String,
    /// The condition's index in the range (0 for a single condition).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub condition: usize,
    /// The objective's figure in this run ([`super::objective::Objective::run_figure`]), or why
    /// the job failed.
    pub objective: Result<f64, String>,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

/// The search's outcome.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Outcome {
    /// Every candidate.
    pub candidates: Vec<Candidate>,
    /// Index of the incumbent at the end.
    pub best: Option<usize>,
    /// Every evaluation in order.
    pub evaluations: Vec<Evaluation>,
    /// Simulations run.
    pub simulations: usize,
    /// Whether a rung was left out for the budget.
    pub budget_exhausted: bool,
    /// Points the refinement proposed outside the family's constraints (not evaluated).
    pub infeasible_polls: usize,
    /// What happened, one line a step.
    pub log: Vec<String>,
}

/// The search in progress.
struct Search<'a> {
    evaluator: &'a dyn Evaluator,
    space: &'a Space,
    goal: &'a Goal,
    cfg: SearchConfig,
    out: Outcome,
}

/// The design: the first `cfg.initial` feasible points of the rotated Halton sequence (at most
/// 200 tries a point).
pub fn design(space: &Space, cfg: &SearchConfig) -> Vec<Design> {
    const BASES: [u64; 6] = [2, 3, 5, 7, 11, 13];
    let dims = space.dimensions();
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let shift: Vec<f64> = (0..dims).map(|_| rng.random::<f64>()).collect();
    let mut out = Vec::new();
    let mut i: u64 = 1;
    while out.len() < cfg.initial && i <= 200 * cfg.initial as u64 {
        let u: Vec<f64> = (0..dims)
            .map(|d| (radical_inverse(i, BASES[d]) + shift[d]) % 1.0)
            .collect();
        let d = space.at_unit(&u);
        if space.check(&d, "design").is_ok() {
            out.push(d);
        }
        i += 1;
    }
    out
}

/// The van der Corput radical inverse of `i` in `base`.
fn radical_inverse(mut i: u64, base: u64) -> f64 {
    let (mut f, mut r) = (1.0, 0.0);
    while i > 0 {
        f /= base as f64;
        r += f * (i % base) as f64;
        i /= base;
    }
    r
}

/// Runs the search.
pub fn search(
    evaluator: &dyn Evaluator,
    space: &Space,
    goal: &Goal,
    cfg: &SearchConfig,
) -> Outcome {
    let objective = goal.objective;
    let mut s = Search {
        evaluator,
        space,
        goal,
        cfg: *cfg,
        out: Outcome {
            candidates: Vec::new(),
            best: None,
            evaluations: Vec::new(),
            simulations: 0,
            budget_exhausted: false,
            infeasible_polls: 0,
            log: Vec::new(),
        },
    };
    let ids: Vec<usize> = design(space, cfg)
        .into_iter()
        .map(|sec| s.add(sec, Origin::Design))
        .collect();
    s.out.log.push(format!(
        "design: {} feasible points of the rotated Halton sequence",
        ids.len()
    ));
    let survivors = s.race(&ids, None, "race");
    let Some(mut best) = s.leader(&survivors, s.cfg.beds_max) else {
        s.out.log.push("no candidate survived the race".into());
        return s.out;
    };
    s.out.best = Some(best);
    if s.out.candidates[best].figures.len() < s.cfg.beds_max {
        // the race ended with one survivor early: bring it to beds_max for the refinement
        if !s.evaluate(&[best], s.cfg.beds_max, "race") {
            return s.out;
        }
    }
    s.out.log.push(format!(
        "race: incumbent {} ({} = {:.4} over {} beds)",
        s.out.candidates[best].name,
        objective.key(),
        s.out.candidates[best].sample(goal, s.cfg.beds_max).mean,
        s.out.candidates[best].figures.len()
    ));
    let mut step = s.cfg.initial_step;
    while step >= s.cfg.min_step && !s.out.budget_exhausted {
        let (known, new) = s.poll(best, step);
        if known.is_empty() && new.is_empty() {
            step /= 2.0;
            continue;
        }
        // the poll's first rung must fit the budget before its sections join the candidates
        let first = s.cfg.beds_first;
        let per_bed = goal.conditions.len().max(1);
        let needed = per_bed
            * (new.len() * first
                + known
                    .iter()
                    .map(|&i| first.saturating_sub(s.out.candidates[i].figures.len()))
                    .sum::<usize>());
        if s.out.simulations + needed > s.cfg.budget {
            s.out.budget_exhausted = true;
            s.out.log.push(format!(
                "refine h = {step:.4}: the poll's {needed} simulations would pass the budget of \
                 {} ({} run): stopped",
                s.cfg.budget, s.out.simulations
            ));
            break;
        }
        let mut members = known;
        for d in new {
            members.push(s.add(d, Origin::Refine { step }));
        }
        members.push(best);
        let survivors = s.race(&members, Some(best), "refine");
        if s.out.budget_exhausted {
            break;
        }
        let challengers: Vec<usize> = survivors
            .iter()
            .copied()
            .filter(|&c| c != best && s.out.candidates[c].figures.len() >= s.cfg.beds_max)
            .collect();
        match s.significantly_better(best, &challengers) {
            Some((c, p)) => {
                let why = match p {
                    Some(p) => format!("one-sided p = {p:.3}"),
                    None => "meets the limits it breaks".into(),
                };
                s.out.log.push(format!(
                    "refine h = {step:.4}: {} beats {} ({why}), moved",
                    s.out.candidates[c].name, s.out.candidates[best].name
                ));
                best = c;
                s.out.best = Some(best);
            }
            None => {
                s.out.log.push(format!(
                    "refine h = {step:.4}: no poll point significantly better than {}, halving",
                    s.out.candidates[best].name
                ));
                step /= 2.0;
            }
        }
    }
    s.out
}

impl Search<'_> {
    fn add(&mut self, design: Design, origin: Origin) -> usize {
        let name = format!("c{:02}", self.out.candidates.len());
        let area_m2 = design.section.area_m2().unwrap_or(f64::NAN);
        self.out.candidates.push(Candidate {
            name,
            origin,
            unit: self.space.to_unit(&design),
            section: design.section,
            lug_count: design.lug_count,
            area_m2,
            figures: Vec::new(),
            status: Status::Alive,
        });
        self.out.candidates.len() - 1
    }

    /// Brings `ids` to `n` beds (every condition on each); false (and `budget_exhausted`) when
    /// that would pass the budget.
    fn evaluate(&mut self, ids: &[usize], n: usize, phase: &str) -> bool {
        let conditions = &self.goal.conditions.list;
        let mut jobs = Vec::new();
        let mut owners = Vec::new();
        for &i in ids {
            let c = &self.out.candidates[i];
            if !c.usable() {
                continue;
            }
            let Ok(shape) = c.section.to_shape(&c.name) else {
                continue;
            };
            for k in c.figures.len()..n {
                for condition in conditions {
                    jobs.push(Job {
                        section: c.section,
                        shape: shape.clone(),
                        lug_count: c.lug_count,
                        condition: *condition,
                        seed: self.cfg.bed_seed(k),
                    });
                }
                owners.push(i);
            }
        }
        if self.out.simulations + jobs.len() > self.cfg.budget {
            self.out.budget_exhausted = true;
            self.out.log.push(format!(
                "{phase}: {} more simulations would pass the budget of {} ({} run): stopped",
                jobs.len(),
                self.cfg.budget,
                self.out.simulations
            ));
            return false;
        }
        let results = self.evaluator.evaluate(&jobs);
        self.out.simulations += jobs.len();
        let per_bed = conditions.len().max(1);
        let figure = self.goal.objective.run_figure();
        for ((bed, owner), results) in jobs
            .chunks(per_bed)
            .zip(owners)
            .zip(results.chunks(per_bed))
        {
            let seed = bed[0].seed;
            let name = self.out.candidates[owner].name.clone();
            for (k, r) in results.iter().enumerate() {
                self.out.evaluations.push(Evaluation {
                    candidate: name.clone(),
                    seed,
                    phase: phase.into(),
                    condition: k,
                    objective: r.as_ref().map(|f| f.value(figure)).map_err(Clone::clone),
                });
            }
            if !self.out.candidates[owner].usable() {
                continue;
            }
            let key = self.goal.objective.key();
            let outcome =
                self.bed_runs(results, seed)
                    .and_then(|runs| match self.goal.value(&runs) {
                        Ok(_) => Ok(runs),
                        Err(_) if per_bed == 1 => Err(Status::Failed {
                            reason: format!("non-finite {key} on bed {seed}"),
                        }),
                        Err(why) => Err(Status::Failed {
                            reason: format!("no {key} on bed {seed}: {why}"),
                        }),
                    });
            let c = &mut self.out.candidates[owner];
            match outcome {
                Ok(runs) => c.figures.push((seed, runs)),
                Err(status) => c.status = status,
            }
        }
        true
    }

    /// One bed's runs, or what ends the candidate: the first condition whose wheel did not hold
    /// its pull (unless the goal counts that as a loss, [`Goal::counted`]), or whose run failed
    /// (in the conditions' order).
    fn bed_runs(
        &self,
        results: &[Result<crate::figures::Measured, String>],
        seed: u64,
    ) -> Result<Runs, Status> {
        let conditions = &self.goal.conditions;
        let mut runs = Vec::with_capacity(results.len());
        for (k, r) in results.iter().enumerate() {
            match r {
                Ok(f) => match self.goal.counted(f) {
                    Some(f) => runs.push(f),
                    None => {
                        return Err(Status::NotHeld {
                            seed,
                            condition: (conditions.len() > 1)
                                .then(|| conditions.label(&conditions.list[k])),
                        })
                    }
                },
                Err(e) => {
                    return Err(Status::Failed { reason: e.clone() });
                }
            }
        }
        Ok(Runs(runs))
    }

    /// Whether candidate `i` meets every limit on average over its first `n` beds.
    fn meets(&self, i: usize, n: usize) -> bool {
        self.goal.meets(&self.out.candidates[i].figures, n)
    }

    /// The highest mean score over the first `n` beds among `ids` (ties: the earlier candidate),
    /// among those that meet the limits when any does.
    fn leader(&self, ids: &[usize], n: usize) -> Option<usize> {
        let usable: Vec<usize> = ids
            .iter()
            .copied()
            .filter(|&i| self.out.candidates[i].usable())
            .collect();
        let meeting: Vec<usize> = usable
            .iter()
            .copied()
            .filter(|&i| self.meets(i, n))
            .collect();
        let pool = if meeting.is_empty() { usable } else { meeting };
        pool.into_iter()
            .map(|i| (i, self.out.candidates[i].score(self.goal, n)))
            .filter(|(_, m)| m.is_finite())
            .fold(None, |acc: Option<(usize, f64)>, (i, m)| match acc {
                Some((_, best)) if best >= m => acc,
                _ => Some((i, m)),
            })
            .map(|(i, _)| i)
    }

    /// Paired tests of the leader against each of `others` over the first `n` beds, Holm-adjusted.
    fn tests(&self, leader: usize, others: &[usize], n: usize) -> Vec<(f64, Option<f64>)> {
        let a: Vec<(u64, f64)> = self.out.candidates[leader]
            .scores(self.goal)
            .into_iter()
            .take(n)
            .collect();
        let raw: Vec<(f64, Option<f64>)> = others
            .iter()
            .map(|&c| {
                let b: Vec<(u64, f64)> = self.out.candidates[c]
                    .scores(self.goal)
                    .into_iter()
                    .take(n)
                    .collect();
                let t = test_pair(&a, &b);
                (t.mean, t.p_value)
            })
            .collect();
        let adjusted = holm(&raw.iter().map(|r| r.1).collect::<Vec<_>>());
        raw.iter().zip(adjusted).map(|(r, p)| (r.0, p)).collect()
    }

    /// The candidates of `ids` that break a limit significantly over their first `n` beds: per
    /// limit, the one-sided p of each Holm-adjusted over `ids`; (candidate, the limit, its mean
    /// excess, its adjusted p), the first limit each breaks.
    fn breaking(&self, ids: &[usize], n: usize) -> Vec<(usize, String, f64, f64)> {
        let mut out: Vec<(usize, String, f64, f64)> = Vec::new();
        for limit in &self.goal.limits {
            let standings: Vec<_> = ids
                .iter()
                .map(|&i| limit.standing(&self.goal.conditions, &self.out.candidates[i].figures, n))
                .collect();
            let adjusted = holm(&standings.iter().map(|s| s.p_break).collect::<Vec<_>>());
            for ((&i, st), p) in ids.iter().zip(&standings).zip(adjusted) {
                if st.excess > 0.0
                    && p.is_some_and(|p| p <= self.cfg.alpha)
                    && !out.iter().any(|o| o.0 == i)
                {
                    out.push((i, limit.text(), st.excess, p.unwrap_or(f64::NAN)));
                }
            }
        }
        out
    }

    /// Races `ids` from `beds_first` to `beds_max` beds; `protected` is never dropped. Returns the
    /// survivors.
    fn race(&mut self, ids: &[usize], protected: Option<usize>, phase: &str) -> Vec<usize> {
        let mut alive: Vec<usize> = ids.to_vec();
        for &i in &alive {
            if self.out.candidates[i].usable() {
                self.out.candidates[i].status = Status::Alive;
            }
        }
        let mut n = self.cfg.beds_first;
        loop {
            if !self.evaluate(&alive, n, phase) {
                return alive;
            }
            alive.retain(|&i| self.out.candidates[i].usable());
            if alive.len() <= 1 {
                return alive;
            }
            let Some(leader) = self.leader(&alive, n) else {
                return alive;
            };
            let others: Vec<usize> = alive.iter().copied().filter(|&i| i != leader).collect();
            let tests = self.tests(leader, &others, n);
            let leader_name = self.out.candidates[leader].name.clone();
            let mut kept = vec![leader];
            let mut worse = 0;
            for (&c, (diff, p)) in others.iter().zip(tests) {
                if Some(c) != protected && diff > 0.0 && p.is_some_and(|p| p <= self.cfg.alpha) {
                    self.out.candidates[c].status = Status::Worse {
                        beds: n,
                        leader: leader_name.clone(),
                        p_holm: p.unwrap_or(f64::NAN),
                    };
                    worse += 1;
                } else {
                    kept.push(c);
                }
            }
            let mut broke = 0;
            if !self.goal.limits.is_empty() {
                let open: Vec<usize> = kept
                    .iter()
                    .copied()
                    .filter(|&c| c != leader && Some(c) != protected)
                    .collect();
                for (c, limit, excess, p_holm) in self.breaking(&open, n) {
                    self.out.candidates[c].status = Status::Breaks {
                        beds: n,
                        limit,
                        excess,
                        p_holm,
                    };
                    kept.retain(|&k| k != c);
                    broke += 1;
                }
            }
            let last = n >= self.cfg.beds_max;
            let mut halved = 0;
            if !last {
                let keep = ((self.cfg.keep_fraction * alive.len() as f64).ceil() as usize).max(1);
                let goal = self.goal;
                let rank = |i: usize| {
                    let c = &self.out.candidates[i];
                    (goal.meets(&c.figures, n), c.score(goal, n))
                };
                kept.sort_by(|&a, &b| {
                    let (ra, rb) = (rank(a), rank(b));
                    rb.0.cmp(&ra.0).then(rb.1.total_cmp(&ra.1)).then(a.cmp(&b))
                });
                let mut top: Vec<usize> = kept.iter().copied().take(keep).collect();
                if let Some(p) = protected.filter(|p| kept.contains(p) && !top.contains(p)) {
                    top.push(p);
                }
                kept = top;
                for &c in alive.iter() {
                    if !kept.contains(&c) && self.out.candidates[c].status == Status::Alive {
                        self.out.candidates[c].status = Status::Halved { beds: n };
                        halved += 1;
                    }
                }
            }
            let breaks = if self.goal.limits.is_empty() {
                String::new()
            } else {
                format!(", {broke} break a limit")
            };
            self.out.log.push(format!(
                "{phase} rung of {n} beds: {} raced, leader {leader_name}, {worse} significantly \
                 worse{breaks}, {halved} halved, {} go on",
                alive.len(),
                kept.len()
            ));
            alive = kept;
            if last || alive.len() <= 1 {
                return alive;
            }
            n = (2 * n).min(self.cfg.beds_max);
        }
    }

    /// The feasible compass points around `best` with step `step`: known candidates by index,
    /// new designs (not yet added) by their parameters. The lug count, when it varies, moves by
    /// ± max(1, round(step·(N_hi − N_lo))) lugs.
    fn poll(&mut self, best: usize, step: f64) -> (Vec<usize>, Vec<Design>) {
        let u0 = self.out.candidates[best].unit.clone();
        let here = self.out.candidates[best].design();
        let (mut known, mut new) = (Vec::new(), Vec::new());
        for d in 0..self.space.dimensions() {
            for sign in [-1.0, 1.0] {
                let point = if d < 5 {
                    let mut u = u0.clone();
                    u[d] = (u[d] + sign * step).clamp(0.0, 1.0);
                    if u == u0 {
                        continue;
                    }
                    self.space.at_unit(&u)
                } else {
                    let (lo, hi) = self.space.counts();
                    let by = ((step * (hi - lo) as f64).round() as usize).max(1);
                    let n = self.space.count_of(&here);
                    let moved = if sign < 0.0 {
                        n.saturating_sub(by).max(lo)
                    } else {
                        (n + by).min(hi)
                    };
                    if moved == n {
                        continue;
                    }
                    Design {
                        lug_count: Some(moved),
                        ..here
                    }
                };
                if self.space.check(&point, "poll").is_err() {
                    self.out.infeasible_polls += 1;
                    continue;
                }
                match self.out.candidates.iter().position(|c| c.design() == point) {
                    Some(i) => {
                        if i != best && !known.contains(&i) && self.out.candidates[i].usable() {
                            known.push(i);
                        }
                    }
                    None => {
                        if !new.contains(&point) {
                            new.push(point);
                        }
                    }
                }
            }
        }
        (known, new)
    }

    /// The challenger with the highest mean over `beds_max` beds among those that meet the
    /// limits, if it is significantly better than `best` there (paired t, one-sided p ≤ α, with
    /// its p), or if `best` breaks a limit it meets (no p). Not adjusted for the choice of the
    /// highest mean (a step is a local move, the race has already cut the poll, and the
    /// confirmation on fresh beds checks the end result).
    fn significantly_better(
        &self,
        best: usize,
        challengers: &[usize],
    ) -> Option<(usize, Option<f64>)> {
        let n = self.cfg.beds_max;
        let meeting: Vec<usize> = challengers
            .iter()
            .copied()
            .filter(|&c| self.meets(c, n))
            .collect();
        let top = self.leader(&meeting, n)?;
        if !self.meets(best, n) {
            return Some((top, None));
        }
        let a = self.out.candidates[top].scores(self.goal);
        let b = self.out.candidates[best].scores(self.goal);
        let t = test_pair(&a[..n.min(a.len())], &b[..n.min(b.len())]);
        let p = t.p_value? / 2.0;
        (t.mean > 0.0 && p <= self.cfg.alpha).then_some((top, Some(p)))
    }
}
