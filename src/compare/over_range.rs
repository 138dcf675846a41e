//! Lugs compared over a working range, not at one condition (issue 27): a tyre works across a
//! field of drawbar loads, and a section that wins at 7.4 N may lose at 19.8 N. The lugs are
//! ranked by the optimiser's objective ([`crate::optimise::objective::Objective`]) over the
//! optimiser's conditions ([`crate::optimise::range::Conditions`]): a figure's weighted mean or
//! worst case over a list of pulls (or slips), the net traction at a stated slip, the slip at a
//! stated pull — the same types, read the same way, as a study's.
//!
//! # Rules
//!
//! * **A bed's value**: on bed k a lug has one value of the objective, y_k = Σ w_c·y_{c,k} / Σ w_c
//!   for the mean, min_c y_{c,k} (max_c where lower is better) for the worst, or the curve's
//!   reading, from its replicates in every condition c of the range on that bed
//!   ([`Objective::value`]). Conditions are matched by their x (pull or slip, within 1e-9) and
//!   grouped by vertical load: each load is its own comparison.
//! * **Paired beds**: replicate k of every lug and condition runs on bed `seed + k`, so two lugs'
//!   values on one bed are paired; a bed where a lug lacks a replicate in some condition gives it
//!   no value (counted in `incomplete`), one where the wheel did not hold some condition's pull is
//!   a replicate not held (the comparison's `not_held`).
//! * **The table**: the single-condition comparison ([`super::compare`]) of those per-bed values,
//!   so the interval (x̄ ± t_{0.975, n−1}·s/√n), n, the paired differences with Holm, the group
//!   letters, the ranks and the replicates to resolve follow its rules exactly. Ranked by the
//!   objective's figure ([`Objective::value_figure`]), whose column holds the objective; every
//!   other figure's column holds its weighted mean over the range. A row's `pull_n` is the
//!   range's weighted mean x.
//! * **The curves**: per lug its objective's run figure ([`Objective::run_figure`]) in each
//!   condition, the mean over the beds with its 95 % band ([`crate::optimise::curve::curve`]),
//!   replicates not held left out.
//! * **The verdict**: the comparison's verdict of the load, led by what it is over.

use std::collections::BTreeMap;

use serde::Serialize;

use super::{Comparison, Replicate};
use crate::figures::{Figure, FigureValues, Measured};
use crate::optimise::curve::{curve, Curve};
use crate::optimise::evaluate::Runs;
use crate::optimise::objective::{Objective, Statistic};
use crate::optimise::range::Conditions;

/// Two conditions' x are the same within this.
const SAME_X: f64 = 1e-9;

/// The comparison of lugs over a range (module docs).
#[derive(Serialize, utoipa::ToSchema, Clone, Debug)]
pub struct RangeComparison {
    /// The objective's key: `power_efficiency` (its mean), `worst tractive_efficiency`,
    /// `net_traction_at_slip 0.2`, `slip_at_pull_n 10`.
    pub objective: String,
    /// The objective in words with its unit (`power efficiency P·v/(T·ω)`, `worst F/T`).
    pub label: String,
    /// The conditions: the mode, and in the range's order each x (pull N or slip), angular
    /// velocity and weight.
    #[schema(value_type = Object)]
    pub conditions: Conditions,
    /// One row per lug and load: the objective over the range and every figure's weighted mean.
    pub comparison: Comparison,
    /// Per load, what the rows say, led by the range and the objective.
    pub verdicts: Vec<String>,
    /// Per lug and load, its figure in every condition with the 95 % band.
    pub curves: Vec<LugCurve>,
    /// Per lug, beds left out because it lacks a replicate in some condition there.
    pub incomplete: BTreeMap<String, usize>,
}

/// One lug's curve over the range at one load.
#[derive(Serialize, utoipa::ToSchema, Clone, Debug)]
pub struct LugCurve {
    /// The vertical load (N).
    pub vertical_load_n: f64,
    /// The lug's figure over the range, its name the lug's.
    #[schema(value_type = Object)]
    pub curve: Curve,
}

/// A lug's runs on each bed at one load, aligned to the conditions (a missing run is `None`).
type Beds<'a> = BTreeMap<u64, Vec<Option<&'a Replicate>>>;

/// Compares the lugs of `replicates` by `objective` over `conditions` (module docs); replicates of
/// a condition not in the range are not read. The caller checks the objective against the
/// conditions ([`Objective::check`]).
pub fn over_range(
    replicates: &[Replicate],
    conditions: &Conditions,
    objective: Objective,
) -> RangeComparison {
    let mut by: BTreeMap<(u64, &str), Beds> = BTreeMap::new();
    for r in replicates {
        let Some(c) = conditions
            .list
            .iter()
            .position(|c| (c.x - r.pull_n).abs() <= SAME_X)
        else {
            continue;
        };
        // keyed by the load's bits: loads are given, not computed, so equal loads are equal
        let beds = by
            .entry(((r.vertical_load_n + 0.0).to_bits(), r.lug.as_str()))
            .or_default();
        beds.entry(r.bed_seed)
            .or_insert_with(|| vec![None; conditions.len()])[c] = Some(r);
    }
    let mean_x =
        conditions.list.iter().map(|c| c.weight * c.x).sum::<f64>() / conditions.weight_sum();
    let (mut over, mut curves, mut incomplete) = (Vec::new(), Vec::new(), BTreeMap::new());
    for ((load, lug), beds) in &by {
        let load = f64::from_bits(*load);
        let mut runs: Vec<(u64, Runs)> = Vec::new();
        for (&seed, at) in beds {
            if at.iter().any(Option::is_none) {
                *incomplete.entry(lug.to_string()).or_insert(0) += 1;
                continue;
            }
            let all: Vec<Measured> = at.iter().flatten().map(|r| measured(r)).collect();
            over.push(Replicate {
                lug: lug.to_string(),
                vertical_load_n: load,
                pull_n: mean_x,
                bed_seed: seed,
                pull_held: at.iter().flatten().all(|r| r.pull_held),
                figures: over_the_range(&all, conditions, objective),
            });
            runs.push((seed, Runs(held(at))));
        }
        curves.push(LugCurve {
            vertical_load_n: load,
            curve: curve(lug, objective.run_figure(), conditions, &runs),
        });
    }
    let comparison = super::compare(&over, objective.value_figure());
    let lead = lead(conditions, objective);
    let verdicts = comparison
        .verdicts
        .iter()
        .map(|v| format!("{lead}: {}", v.verdict))
        .collect();
    RangeComparison {
        objective: objective.key(),
        label: objective.label(),
        conditions: conditions.clone(),
        comparison,
        verdicts,
        curves,
        incomplete,
    }
}

/// A replicate as the objective reads a run.
fn measured(r: &Replicate) -> Measured {
    Measured {
        values: r.figures,
        pull_held: r.pull_held,
        sound: true,
    }
}

/// The runs of one bed for the curve: a run whose wheel did not hold its pull has no values.
fn held(at: &[Option<&Replicate>]) -> Vec<Measured> {
    at.iter()
        .flatten()
        .map(|r| Measured {
            sound: r.pull_held,
            ..measured(r)
        })
        .collect()
}

/// One bed's figures over the range: the objective in its figure's place, every other figure's
/// weighted mean; a figure with no value in some condition has none.
fn over_the_range(
    runs: &[Measured],
    conditions: &Conditions,
    objective: Objective,
) -> FigureValues {
    let mut v = FigureValues::default();
    for f in Figure::all() {
        let y = Statistic::Mean.over(f, conditions, runs);
        v.set(f, y.is_finite().then_some(y));
    }
    let y = objective.value(conditions, runs).ok();
    v.set(objective.value_figure(), y.filter(|y| y.is_finite()));
    v
}

/// `Over 6 pulls, 1.69–23.3 N (equal weights), by power efficiency`.
fn lead(conditions: &Conditions, objective: Objective) -> String {
    let xs = conditions.xs();
    let (lo, hi) = crate::optimise::objective::span(&xs);
    let what = match conditions.mode {
        crate::wheel::spec::Mode::Pull => "pulls",
        crate::wheel::spec::Mode::Slip => "slips",
    };
    let w0 = conditions.list[0].weight;
    let weights = if conditions.list.iter().all(|c| c.weight == w0) {
        "equal weights"
    } else {
        "weighted"
    };
    format!(
        "Over {} {what}, {}–{} ({weights}), by {}",
        xs.len(),
        conditions.x_label(lo),
        conditions.x_label(hi),
        objective.key().replace('_', " ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compare::interval::t_quantile;
    use crate::optimise::range::pulls;

    fn rep(lug: &str, bed: u64, pull: f64, eta: f64, slip: f64) -> Replicate {
        Replicate {
            lug: lug.into(),
            vertical_load_n: 40.0,
            pull_n: pull,
            bed_seed: bed,
            pull_held: true,
            figures: FigureValues::default()
                .with(Figure::TractiveEfficiency, eta)
                .with(Figure::Slip, slip),
        }
    }

    /// F/T of lug `lug` on beds 1–3 at 2 N and 6 N: `at2[k]`, `at6[k]`.
    fn lug(lug: &str, at2: [f64; 3], at6: [f64; 3]) -> Vec<Replicate> {
        (0..3)
            .flat_map(|k| {
                [
                    rep(lug, k as u64 + 1, 2.0, at2[k], 0.05),
                    rep(lug, k as u64 + 1, 6.0, at6[k], 0.2),
                ]
            })
            .collect()
    }

    fn row<'a>(c: &'a RangeComparison, lug: &str) -> &'a crate::compare::ComparisonRow {
        c.comparison.rows.iter().find(|r| r.lug == lug).unwrap()
    }

    #[test]
    fn the_weighted_mean_over_the_range_and_its_interval_match_a_hand_computation() {
        // weights 1 and 3: bed values (0.6 + 3·0.8)/4 = 0.75, (0.7 + 3·0.9)/4 = 0.85,
        // (0.5 + 3·0.9)/4 = 0.80; mean 0.80, s = 0.05, h = t_{0.975,2}·0.05/√3 = 0.1242
        let reps = lug("type-1", [0.6, 0.7, 0.5], [0.8, 0.9, 0.9]);
        let c = over_range(
            &reps,
            &pulls(&[2.0, 6.0], &[1.0, 3.0]),
            Objective::of(Figure::TractiveEfficiency),
        );
        let e = row(&c, "type-1").estimate(Figure::TractiveEfficiency);
        assert_eq!(e.n, 3);
        assert!((e.mean - 0.80).abs() < 1e-12, "{}", e.mean);
        let h = t_quantile(0.975, 2.0) * 0.05 / 3f64.sqrt();
        assert!(
            (e.ci95.unwrap() - h).abs() < 1e-9,
            "{:?} against {h}",
            e.ci95
        );
        assert!((h - 0.1242).abs() < 1e-4);
        // the slip's column is its weighted mean: (0.05 + 3·0.2)/4 = 0.1625 on every bed
        let s = row(&c, "type-1").estimate(Figure::Slip);
        assert!((s.mean - 0.1625).abs() < 1e-12);
        // the row's pull is the range's weighted mean, (2 + 18)/4 = 5 N
        assert_eq!(row(&c, "type-1").pull_n, 5.0);
        assert!(
            c.verdicts[0].starts_with("Over 2 pulls, 2 N–6 N (weighted), by tractive efficiency: "),
            "{}",
            c.verdicts[0]
        );
    }

    #[test]
    fn the_worst_case_is_each_bed_s_least_value_and_pairs_by_bed() {
        // worst F/T per bed: type-1 min(0.6, 0.8), min(0.7, 0.9), min(0.5, 0.9) = 0.6, 0.7, 0.5;
        // type-2 min(0.62, 0.5), min(0.72, 0.6), min(0.52, 0.6) = 0.5, 0.6, 0.52 (mean 0.54);
        // type-1 − type-2 on the beds: 0.1, 0.1, −0.02 (d̄ = 0.06, s_d² = 0.0096/2)
        let mut reps = lug("type-1", [0.6, 0.7, 0.5], [0.8, 0.9, 0.9]);
        reps.extend(lug("type-2", [0.62, 0.72, 0.52], [0.5, 0.6, 0.6]));
        let worst = Objective::Figure {
            figure: Figure::TractiveEfficiency,
            statistic: Statistic::Worst,
        };
        let c = over_range(&reps, &pulls(&[2.0, 6.0], &[1.0, 1.0]), worst);
        let a = row(&c, "type-1").estimate(Figure::TractiveEfficiency);
        let b = row(&c, "type-2").estimate(Figure::TractiveEfficiency);
        assert!((a.mean - 0.6).abs() < 1e-12, "{}", a.mean);
        assert!((b.mean - 0.54).abs() < 1e-12, "{}", b.mean);
        let pair = c
            .comparison
            .pairs
            .iter()
            .find(|p| p.figure == Figure::TractiveEfficiency)
            .unwrap();
        assert_eq!((pair.a.as_str(), pair.b.as_str()), ("type-1", "type-2"));
        assert!(pair.difference.paired && pair.difference.pairs == 3);
        // the paired differences' interval, not the two lugs' scatter
        assert!((pair.difference.mean - 0.06).abs() < 1e-12);
        let h = t_quantile(0.975, 2.0) * (0.0096f64 / 2.0).sqrt() / 3f64.sqrt();
        assert!((pair.difference.ci95.unwrap() - h).abs() < 1e-9);
        assert!(
            c.verdicts[0].contains("by worst tractive efficiency: "),
            "{}",
            c.verdicts[0]
        );
    }

    #[test]
    fn lugs_whose_ranges_overlap_share_a_group_and_a_clearly_worse_one_does_not() {
        // over the range type-2 is 0.005, 0.005 and 0 above type-1 on the three beds (p ≈ 0.2);
        // type-3 is 0.2 below type-1 on every bed, to within 0.001
        let mut reps = lug("type-1", [0.60, 0.70, 0.50], [0.80, 0.90, 0.90]);
        reps.extend(lug("type-2", [0.61, 0.69, 0.51], [0.80, 0.92, 0.89]));
        reps.extend(lug("type-3", [0.40, 0.50, 0.30], [0.60, 0.70, 0.70]));
        if let Some(last) = reps.last_mut() {
            last.figures.set(Figure::TractiveEfficiency, Some(0.702));
        }
        let c = over_range(
            &reps,
            &pulls(&[2.0, 6.0], &[1.0, 1.0]),
            Objective::of(Figure::TractiveEfficiency),
        );
        let groups: Vec<(&str, &str)> = c
            .comparison
            .rows
            .iter()
            .map(|r| (r.lug.as_str(), r.group.as_str()))
            .collect();
        assert_eq!(groups[2], ("type-3", "b"), "{groups:?}");
        assert_eq!((groups[0].1, groups[1].1), ("a", "a"), "{groups:?}");
        assert_eq!(row(&c, "type-3").rank, Some(3));
    }

    #[test]
    fn a_bed_without_every_condition_is_left_out_and_one_not_held_is_counted() {
        let mut reps = lug("type-1", [0.6, 0.7, 0.5], [0.8, 0.9, 0.9]);
        // bed 3 lacks 6 N; bed 2 did not hold 6 N
        reps.retain(|r| !(r.bed_seed == 3 && r.pull_n == 6.0));
        reps.iter_mut()
            .filter(|r| r.bed_seed == 2 && r.pull_n == 6.0)
            .for_each(|r| r.pull_held = false);
        let c = over_range(
            &reps,
            &pulls(&[2.0, 6.0], &[1.0, 1.0]),
            Objective::of(Figure::TractiveEfficiency),
        );
        let r = row(&c, "type-1");
        assert_eq!((r.replicates, r.not_held), (1, 1));
        assert_eq!(c.incomplete["type-1"], 1);
        // the curve: at 6 N only bed 1 counts (bed 2 not held, bed 3 incomplete)
        let curve = &c.curves[0].curve;
        assert_eq!(
            (curve.points[0].estimate.n, curve.points[1].estimate.n),
            (2, 1)
        );
        assert!((curve.points[0].estimate.mean - 0.65).abs() < 1e-12);
    }
}
