//! A comparison that stops when its answer is known: beds are added one look at a time, only to
//! the lugs of a condition that still have an undecided pair, and a lug stops as soon as every
//! pair it is in is decided: told apart, or too alike for the largest study to tell apart.
//!
//! # The plan
//!
//! Looks at n = n₀, n₀ + 1, …, N beds (`first_beds`, `max_beds`), K = N − n₀ + 1 of them. The
//! family-wise level α of one condition (its m = k(k − 1)/2 pairs of k lugs, by `rank_by`) is
//! spent over the looks in proportion to the beds each look adds (a linear spending function):
//!
//! ```text
//! α₁ = α·n₀/N,   α_j = α/N (j > 1),   Σ α_j = α
//! ```
//!
//! **The test at look j** is Holm's step-down over the open pairs at level α_j, with r the pairs
//! rejected before this look and p the paired t test over the common beds so far
//! ([`super::paired`]): sorted ascending, the i-th open pair (from 1) is told apart while
//! p_(i) ≤ α_j / (m − r − i + 1).
//!
//! **Why the error rate holds** (no peeking): let t be the true nulls. Until the first false
//! rejection, every rejected pair is a false null, so m − r − i + 1 ≥ t whenever a true null is
//! tested; the first false rejection, at look j, then needs p ≤ α_j/t for some true null. The
//! union bound over the looks and the t true nulls gives P(any false rejection) ≤ Σ_j α_j = α,
//! whatever the dependence between looks (they share beds) and whichever lugs stopped. The
//! price of that generality is that a pair decided only at the last look needs a smaller p than
//! a fixed design of N beds would (Bonferroni over the looks, not the exact group-sequential
//! boundaries, which assume normal increments with known variance).
//!
//! **Futility**: an open pair for which even the largest difference its data allow, |d̄| + h (h
//! the 95 % half-width of d̄), with its spread s_d would need more than N beds to be told apart
//! at the last look's level α_K/(m − r) with power 1 − β
//! ([`super::power::replicates_to_resolve`]) is decided *alike*: more beds within the plan cannot
//! change the ranking at the stated power. (Judged on d̄ alone, three beds' noisy estimate
//! stopped pairs that a fixed study of five beds resolves.) Stopping for futility only ever removes rejections, so
//! it cannot raise the error rate; it costs power on differences whose early estimate is small.
//! A pair still open after look K is *alike* too (the plan's beds ran out).
//!
//! **Groups**: a compact letter display ([`super::letters`]) of the pairs told apart, lugs best
//! first by their `rank_by` mean over their own beds.

use std::collections::BTreeMap;

use serde::Serialize;

use super::interval::Sample;
use super::letters;
use super::paired::test_pair;
use super::power::replicates_to_resolve;
use super::Replicate;
use crate::figures::Figure;

/// The largest plan: beyond it a designer runs a fixed study.
pub const MAX_PLAN_BEDS: usize = 200;

/// How the beds of a sequential comparison are spent.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Plan {
    /// Beds every lug runs on before the first look (n₀ ≥ 3: a paired test with 2 df).
    pub first_beds: usize,
    /// The most beds a lug runs on (N ≥ n₀).
    pub max_beds: usize,
    /// Family-wise level of one condition's pairs over all looks.
    pub alpha: f64,
    /// The power that futility is judged at.
    pub power: f64,
    /// The figure the pairs are tested on.
    pub rank_by: Figure,
}

/// A plan that cannot run.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PlanError {
    /// n₀ < 3, N < n₀ or N > [`MAX_PLAN_BEDS`].
    #[error("a sequential plan needs 3 ≤ first beds ≤ max beds ≤ {MAX_PLAN_BEDS}, got first {first} and max {max}")]
    Beds {
        /// n₀.
        first: usize,
        /// N.
        max: usize,
    },
    /// α or the power outside (0, 1).
    #[error("a sequential plan needs 0 < alpha < 1 and 0 < power < 1, got alpha {alpha} and power {power}")]
    Levels {
        /// α.
        alpha: f64,
        /// 1 − β.
        power: f64,
    },
    /// Fewer than two lugs, or no condition.
    #[error("a sequential comparison needs at least two lugs and one condition")]
    Empty,
}

impl Plan {
    /// The plan, checked.
    pub fn new(
        first_beds: usize,
        max_beds: usize,
        alpha: f64,
        power: f64,
        rank_by: Figure,
    ) -> Result<Plan, PlanError> {
        if first_beds < 3 || max_beds < first_beds || max_beds > MAX_PLAN_BEDS {
            return Err(PlanError::Beds {
                first: first_beds,
                max: max_beds,
            });
        }
        if !(alpha > 0.0 && alpha < 1.0 && power > 0.0 && power < 1.0) {
            return Err(PlanError::Levels { alpha, power });
        }
        Ok(Plan {
            first_beds,
            max_beds,
            alpha,
            power,
            rank_by,
        })
    }

    /// α_j, the level spent at the look on `beds` beds (module docs).
    pub fn spent_at(&self, beds: usize) -> f64 {
        let added = if beds == self.first_beds {
            self.first_beds
        } else {
            1
        };
        self.alpha * added as f64 / self.max_beds as f64
    }
}

/// What became of one pair.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Decision {
    /// Still being tested.
    Open,
    /// Told apart: p at or below its level.
    Apart,
    /// Alike: more beds within the plan would not resolve it at the stated power.
    Futile,
    /// Alike: still open when the plan's beds ran out.
    BedsRanOut,
}

/// One pair of one condition.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SequentialPair {
    /// The lug with the better `rank_by` mean when decided.
    pub a: String,
    /// The other lug.
    pub b: String,
    /// Its decision.
    pub decision: Decision,
    /// Common beds at the decision (or at the last look while open).
    pub beds: usize,
    /// a − b by `rank_by` over them (d̄).
    pub mean: f64,
    /// The paired test's p there.
    pub p_value: Option<f64>,
    /// The level it was held to at that look (Holm's α_j/(m − r − i + 1) for the pair told apart,
    /// α_j/(m − r) for the others).
    pub level: f64,
    /// For a futile pair, the beds it would need at the largest difference its data allowed
    /// (None: more than 1000, or no difference at all).
    pub beds_needed: Option<usize>,
}

/// One look at one condition.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Look {
    /// Beds of the lugs still running.
    pub beds: usize,
    /// α_j.
    pub alpha_spent: f64,
    /// Pairs open before it, told apart at it, found futile at it.
    pub open: usize,
    /// See `open`.
    pub apart: usize,
    /// See `open`.
    pub futile: usize,
    /// The lugs that go on to the next bed.
    pub continuing: Vec<String>,
}

/// One lug of one condition at the end.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LugRow {
    /// The lug.
    pub lug: String,
    /// Beds it ran on.
    pub beds: usize,
    /// Its `rank_by` mean over them.
    pub mean: f64,
    /// Half-width of its 95 % t interval; None below 2 beds.
    pub ci95: Option<f64>,
    /// Letters: lugs sharing one were not told apart.
    pub group: String,
}

/// One condition's sequential comparison.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SequentialCondition {
    /// Vertical load (N).
    pub vertical_load_n: f64,
    /// Pull (N).
    pub pull_n: f64,
    /// Best first by `rank_by`.
    pub lugs: Vec<LugRow>,
    /// Every pair.
    pub pairs: Vec<SequentialPair>,
    /// The looks in order.
    pub looks: Vec<Look>,
}

/// A bed to run next: replicate `replicate` (bed seed `run.seed + replicate`) of `lug` under the
/// condition (load, pull).
#[derive(Clone, Debug, PartialEq)]
pub struct Request {
    /// The lug.
    pub lug: String,
    /// (vertical load, pull) (N).
    pub condition: (f64, f64),
    /// The replicate, 0-based.
    pub replicate: usize,
}

/// The comparison's state between looks.
#[derive(Clone, Debug)]
pub struct Sequential {
    plan: Plan,
    lugs: Vec<String>,
    conditions: Vec<ConditionState>,
}

#[derive(Clone, Debug)]
struct ConditionState {
    condition: (f64, f64),
    /// Beds of the lugs still running (the next look's n once their bed is in).
    beds: usize,
    /// Per lug whether it still runs.
    running: Vec<bool>,
    /// (i, j) with i < j by lug index.
    pairs: BTreeMap<(usize, usize), SequentialPair>,
    rejected: usize,
    looks: Vec<Look>,
}

impl Sequential {
    /// A comparison of `lugs` under each of `conditions`, nothing run yet.
    pub fn new(
        plan: Plan,
        lugs: &[String],
        conditions: &[(f64, f64)],
    ) -> Result<Sequential, PlanError> {
        if lugs.len() < 2 || conditions.is_empty() {
            return Err(PlanError::Empty);
        }
        let k = lugs.len();
        let conditions = conditions
            .iter()
            .map(|&condition| ConditionState {
                condition,
                beds: plan.first_beds,
                running: vec![true; k],
                pairs: (0..k)
                    .flat_map(|i| (i + 1..k).map(move |j| (i, j)))
                    .map(|(i, j)| {
                        let pair = SequentialPair {
                            a: lugs[i].clone(),
                            b: lugs[j].clone(),
                            decision: Decision::Open,
                            beds: 0,
                            mean: f64::NAN,
                            p_value: None,
                            level: f64::NAN,
                            beds_needed: None,
                        };
                        ((i, j), pair)
                    })
                    .collect(),
                rejected: 0,
                looks: Vec::new(),
            })
            .collect();
        Ok(Sequential {
            plan,
            lugs: lugs.to_vec(),
            conditions,
        })
    }

    /// The plan.
    pub fn plan(&self) -> Plan {
        self.plan
    }

    /// The beds of the first look: every lug under every condition on replicates 0…n₀ − 1.
    pub fn first_requests(&self) -> Vec<Request> {
        let mut out = Vec::new();
        for c in &self.conditions {
            for lug in &self.lugs {
                for replicate in 0..self.plan.first_beds {
                    out.push(Request {
                        lug: lug.clone(),
                        condition: c.condition,
                        replicate,
                    });
                }
            }
        }
        out
    }

    /// Looks at every condition with the replicates run so far (all of them, every look: a
    /// replicate of another condition or lug is ignored), decides what it can, and returns the
    /// beds to run next; empty when the comparison is over.
    pub fn look(&mut self, replicates: &[Replicate]) -> Vec<Request> {
        let plan = self.plan;
        let mut next = Vec::new();
        for c in &mut self.conditions {
            if !c.running.iter().any(|&r| r) {
                continue;
            }
            let by_bed = values_by_bed(replicates, &self.lugs, c.condition, plan);
            c.look(&by_bed, &self.lugs, plan);
            if c.beds < plan.max_beds && c.running.iter().any(|&r| r) {
                let replicate = c.beds;
                c.beds += 1;
                for (i, lug) in self.lugs.iter().enumerate() {
                    if c.running[i] {
                        next.push(Request {
                            lug: lug.clone(),
                            condition: c.condition,
                            replicate,
                        });
                    }
                }
            } else {
                c.close_at_the_end();
            }
        }
        next
    }

    /// The comparison as it stands (over once [`Sequential::look`] returned no request).
    pub fn result(&self, replicates: &[Replicate]) -> Vec<SequentialCondition> {
        self.conditions
            .iter()
            .map(|c| {
                let by_bed = values_by_bed(replicates, &self.lugs, c.condition, self.plan);
                let samples: Vec<Sample> = by_bed
                    .iter()
                    .map(|v| Sample::of(&v.iter().map(|p| p.1).collect::<Vec<_>>()))
                    .collect();
                let means: Vec<f64> = samples.iter().map(|s| s.mean).collect();
                let mut order: Vec<usize> = (0..self.lugs.len()).collect();
                let sign = if self.plan.rank_by.higher_is_better() {
                    -1.0
                } else {
                    1.0
                };
                order.sort_by(|&x, &y| (sign * means[x]).total_cmp(&(sign * means[y])));
                let apart = |x: usize, y: usize| {
                    let (x, y) = (order[x].min(order[y]), order[x].max(order[y]));
                    c.pairs[&(x, y)].decision == Decision::Apart
                };
                let groups = letters::letters(order.len(), apart);
                let lugs = order
                    .iter()
                    .zip(groups)
                    .map(|(&i, group)| LugRow {
                        lug: self.lugs[i].clone(),
                        beds: by_bed[i].len(),
                        mean: means[i],
                        ci95: samples[i].ci95(),
                        group,
                    })
                    .collect();
                SequentialCondition {
                    vertical_load_n: c.condition.0,
                    pull_n: c.condition.1,
                    lugs,
                    pairs: c.pairs.values().cloned().collect(),
                    looks: c.looks.clone(),
                }
            })
            .collect()
    }
}

impl ConditionState {
    /// One look (module docs): Holm over the open pairs at α_j, then futility.
    fn look(&mut self, by_bed: &[Vec<(u64, f64)>], lugs: &[String], plan: Plan) {
        let m = self.pairs.len();
        let alpha_j = plan.spent_at(self.beds);
        let open: Vec<(usize, usize)> = self
            .pairs
            .iter()
            .filter(|(_, p)| p.decision == Decision::Open)
            .map(|(&k, _)| k)
            .collect();
        let mut tested: Vec<((usize, usize), super::paired::PairTest)> = open
            .iter()
            .map(|&(i, j)| ((i, j), test_pair(&by_bed[i], &by_bed[j])))
            .collect();
        for &((i, j), t) in &tested {
            let p = self.pairs.get_mut(&(i, j)).expect("an open pair is a pair");
            // a is the better lug by rank_by
            let better_i = (t.mean > 0.0) == plan.rank_by.higher_is_better();
            let (a, b) = if better_i { (i, j) } else { (j, i) };
            p.a = lugs[a].clone();
            p.b = lugs[b].clone();
            // + 0.0: a zero difference reads 0, not −0
            p.mean = if better_i { t.mean } else { -t.mean } + 0.0;
            p.beds = t.common_beds;
            p.p_value = t.p_value;
        }
        tested.sort_by(|x, y| {
            let px = x.1.p_value.unwrap_or(1.0);
            let py = y.1.p_value.unwrap_or(1.0);
            px.total_cmp(&py)
        });
        let mut apart = 0;
        for (key, t) in &tested {
            let level = alpha_j / (m - self.rejected - apart) as f64;
            match t.p_value {
                Some(p) if p <= level => {
                    let pair = self.pairs.get_mut(key).expect("tested pairs are pairs");
                    pair.decision = Decision::Apart;
                    pair.level = level;
                    apart += 1;
                }
                _ => break,
            }
        }
        self.rejected += apart;
        let remaining = (m - self.rejected).max(1);
        let alpha_last = plan.spent_at(plan.max_beds) / remaining as f64;
        let mut futile = 0;
        for (key, t) in &tested {
            let pair = self.pairs.get_mut(key).expect("tested pairs are pairs");
            if pair.decision != Decision::Open {
                continue;
            }
            pair.level = alpha_j / remaining as f64;
            let Some(sd) = t.sd_planning else { continue };
            // the largest difference the data so far allow (|d̄| + its 95 % half-width): a pair is
            // futile only when even that could not be resolved within the plan
            let optimistic = t.mean.abs() + t.ci95.unwrap_or(0.0);
            let needed = replicates_to_resolve(optimistic, sd, alpha_last, plan.power);
            if needed.is_none_or(|n| n > plan.max_beds) {
                pair.decision = Decision::Futile;
                pair.beds_needed = needed;
                futile += 1;
            }
        }
        for (i, running) in self.running.iter_mut().enumerate() {
            *running = self
                .pairs
                .iter()
                .any(|(&(x, y), p)| (x == i || y == i) && p.decision == Decision::Open);
        }
        self.looks.push(Look {
            beds: self.beds,
            alpha_spent: alpha_j,
            open: open.len(),
            apart,
            futile,
            continuing: lugs
                .iter()
                .zip(&self.running)
                .filter(|(_, &r)| r)
                .map(|(l, _)| l.clone())
                .collect(),
        });
    }

    /// After the last look: what is still open is alike, for want of beds.
    fn close_at_the_end(&mut self) {
        for p in self.pairs.values_mut() {
            if p.decision == Decision::Open {
                p.decision = Decision::BedsRanOut;
            }
        }
        self.running.iter_mut().for_each(|r| *r = false);
    }
}

/// What one condition's sequential comparison says, in a sentence: the groups best first (each
/// lug's mean ± 95 % half-width over its n beds), the beds run against the plan's, and the pairs left alike with why.
pub fn verdict(c: &SequentialCondition, plan: Plan) -> String {
    let f = plan.rank_by;
    let groups: Vec<String> = c
        .lugs
        .iter()
        .map(|l| {
            let ci = l
                .ci95
                .map_or(String::new(), |h| format!(" ± {}", f.display(h)));
            format!(
                "{} {} ({}{ci}, n = {})",
                l.lug,
                l.group,
                f.display(l.mean),
                l.beds
            )
        })
        .collect();
    let beds: usize = c.lugs.iter().map(|l| l.beds).sum();
    let planned = c.lugs.len() * plan.max_beds;
    let mut s = format!(
        "At {} N on {} N, by {} best first: {}; {beds} of {planned} planned beds run ({:.0} %)",
        c.pull_n,
        c.vertical_load_n,
        f.label(),
        groups.join(", "),
        100.0 * beds as f64 / planned.max(1) as f64
    );
    let alike: Vec<String> = c
        .pairs
        .iter()
        .filter(|p| p.decision != Decision::Apart)
        .map(|p| match (p.decision, p.beds_needed) {
            (Decision::Futile, Some(n)) => {
                format!("{} and {} (at least {n} beds would be needed)", p.a, p.b)
            }
            (Decision::Futile, None) => format!("{} and {} (no difference to resolve)", p.a, p.b),
            _ => format!("{} and {} (still open after {} beds)", p.a, p.b, p.beds),
        })
        .collect();
    if alike.is_empty() {
        s.push_str("; every pair told apart.");
    } else {
        s.push_str(&format!(
            "; not told apart at family-wise α = {}: {}.",
            plan.alpha,
            alike.join(", ")
        ));
    }
    s
}

/// Per lug (in `lugs`' order) its `rank_by` values under `condition` by bed seed, sorted by seed:
/// held, finite replicates only, one per seed (the last given).
fn values_by_bed(
    replicates: &[Replicate],
    lugs: &[String],
    condition: (f64, f64),
    plan: Plan,
) -> Vec<Vec<(u64, f64)>> {
    lugs.iter()
        .map(|lug| {
            let mut by_seed = BTreeMap::new();
            for r in replicates {
                if &r.lug == lug
                    && (r.vertical_load_n, r.pull_n) == condition
                    && r.pull_held
                    && r.figures.finite()
                {
                    if let Some(v) = r.figures.get(plan.rank_by).filter(|v| v.is_finite()) {
                        by_seed.insert(r.bed_seed, v);
                    }
                }
            }
            by_seed.into_iter().collect()
        })
        .collect()
}

#[cfg(test)]
mod tests;
