use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use super::*;
use crate::figures::FigureValues;

const CONDITION: (f64, f64) = (40.0, 7.4);

fn rep(lug: &str, seed: u64, e: f64) -> Replicate {
    Replicate {
        lug: lug.into(),
        vertical_load_n: CONDITION.0,
        pull_n: CONDITION.1,
        bed_seed: seed,
        pull_held: true,
        figures: FigureValues::default().with(Figure::TractiveEfficiency, e),
    }
}

/// Runs a sequential comparison of lugs with true F/T `means` on beds whose own effect has sd
/// `bed_sd` (shared by every lug on the bed: pairing cancels it) and whose lug-by-bed noise has
/// sd `noise_sd`; returns the result and the beds run.
fn simulate(
    plan: Plan,
    means: &[f64],
    bed_sd: f64,
    noise_sd: f64,
    rng: &mut ChaCha8Rng,
) -> (SequentialCondition, usize) {
    let lugs: Vec<String> = (0..means.len()).map(|i| format!("L{i}")).collect();
    let bed_effect: Vec<f64> = (0..plan.max_beds)
        .map(|_| Normal::new(0.0, bed_sd).unwrap().sample(rng))
        .collect();
    let noise = Normal::new(0.0, noise_sd).unwrap();
    let mut s = Sequential::new(plan, &lugs, &[CONDITION]).unwrap();
    let mut replicates = Vec::new();
    let mut requests = s.first_requests();
    let mut beds = 0;
    while !requests.is_empty() {
        for r in &requests {
            let i: usize = r.lug[1..].parse().unwrap();
            let e = means[i] + bed_effect[r.replicate] + noise.sample(rng);
            replicates.push(rep(&r.lug, 100 + r.replicate as u64, e));
            beds += 1;
        }
        requests = s.look(&replicates);
    }
    (s.result(&replicates).remove(0), beds)
}

fn plan(first: usize, max: usize) -> Plan {
    Plan::new(first, max, 0.05, 0.8, Figure::TractiveEfficiency).unwrap()
}

/// The family-wise error rate (no peeking): four lugs that are all alike, 2,000 sequential
/// comparisons of 3 to 10 beds with looks at every bed; the share that tells any pair apart is
/// at most α = 5 % (binomial: the bound plus 3 standard errors, 1.5 points, allows for the sample).
#[test]
fn alike_lugs_are_told_apart_at_most_alpha_of_the_time_over_all_looks() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let runs = 2000;
    let mut any_apart = 0;
    for _ in 0..runs {
        let (c, _) = simulate(plan(3, 10), &[0.8; 4], 0.03, 0.01, &mut rng);
        if c.pairs.iter().any(|p| p.decision == Decision::Apart) {
            any_apart += 1;
        }
    }
    let rate = any_apart as f64 / runs as f64;
    let se = (0.05_f64 * 0.95 / runs as f64).sqrt();
    assert!(rate <= 0.05 + 3.0 * se, "family-wise error {rate}");
}

/// Peeking would not hold it: the same lugs tested at α at every look, without spending, tell a
/// pair apart far more often than 5 % — the check above can fail.
#[test]
fn testing_every_look_at_the_full_alpha_would_exceed_it() {
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let runs = 1000;
    let mut any = 0;
    for _ in 0..runs {
        let noise = Normal::new(0.0, 0.01).unwrap();
        let a: Vec<(u64, f64)> = (0..10).map(|k| (k, noise.sample(&mut rng))).collect();
        let b: Vec<(u64, f64)> = (0..10).map(|k| (k, noise.sample(&mut rng))).collect();
        if (3..=10).any(|n| test_pair(&a[..n], &b[..n]).p_value.unwrap() <= 0.05) {
            any += 1;
        }
    }
    assert!(any as f64 / runs as f64 > 0.12, "{any} of {runs}");
}

/// A large difference is decided at the first look: lugs 10 points of F/T apart with 0.3 points
/// of noise run on 3 beds each, not 8 — the whole saving of the sequential design.
#[test]
fn clearly_different_lugs_stop_at_the_first_look_and_get_their_own_letters() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let (c, beds) = simulate(plan(3, 8), &[0.70, 0.80, 0.90], 0.03, 0.003, &mut rng);
    assert_eq!(beds, 3 * 3);
    assert!(c.pairs.iter().all(|p| p.decision == Decision::Apart));
    let order: Vec<(&str, &str)> = c
        .lugs
        .iter()
        .map(|l| (l.lug.as_str(), l.group.as_str()))
        .collect();
    assert_eq!(order, [("L2", "a"), ("L1", "b"), ("L0", "c")]);
    assert_eq!(c.looks.len(), 1);
    assert!(c.looks[0].continuing.is_empty());
}

/// Twins stop early for futility (more beds within the plan cannot resolve them at 80 % power),
/// share a letter, and their beds stop while a close pair that can be resolved goes on.
#[test]
fn twins_stop_for_futility_and_share_a_letter() {
    let mut rng = ChaCha8Rng::seed_from_u64(10);
    let (c, beds) = simulate(plan(3, 12), &[0.80, 0.80, 0.70], 0.03, 0.01, &mut rng);
    let twins = c
        .pairs
        .iter()
        .find(|p| [p.a.as_str(), p.b.as_str()].iter().all(|l| *l != "L2"))
        .unwrap();
    assert!(
        matches!(twins.decision, Decision::Futile | Decision::BedsRanOut),
        "{twins:?}"
    );
    let g: BTreeMap<&str, &str> = c
        .lugs
        .iter()
        .map(|l| (l.lug.as_str(), l.group.as_str()))
        .collect();
    assert_eq!(g["L0"], g["L1"]);
    assert_ne!(g["L0"], g["L2"]);
    assert!(beds < 3 * 12, "{beds}");
}

/// The spending adds up to α over the looks, the first look weighted by its beds.
#[test]
fn the_levels_spent_over_the_looks_add_up_to_alpha() {
    let p = plan(3, 8);
    let total: f64 = (3..=8).map(|n| p.spent_at(n)).sum();
    assert!((total - 0.05).abs() < 1e-12, "{total}");
    assert!((p.spent_at(3) - 0.05 * 3.0 / 8.0).abs() < 1e-15);
    assert!((plan(5, 5).spent_at(5) - 0.05).abs() < 1e-15);
}

/// A plan that cannot run is refused with what is wrong.
#[test]
fn a_plan_with_two_first_beds_or_no_room_is_refused() {
    assert_eq!(
        Plan::new(2, 8, 0.05, 0.8, Figure::TractiveEfficiency),
        Err(PlanError::Beds { first: 2, max: 8 })
    );
    assert!(Plan::new(5, 4, 0.05, 0.8, Figure::TractiveEfficiency).is_err());
    assert!(Plan::new(3, 8, 0.0, 0.8, Figure::TractiveEfficiency).is_err());
    let p = plan(3, 4);
    assert_eq!(
        Sequential::new(p, &["a".into()], &[CONDITION]).err(),
        Some(PlanError::Empty)
    );
}
