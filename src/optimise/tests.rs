//! The search and the study on the analytic stand-in ([`super::analytic`]), whose optimum is known:
//! over one condition as before, and over a range with the lug count as a variable, where the
//! weighted mean, the worst case and a slip limit each have their own known optimum.

use super::analytic::{Analytic, RangeModel};
use super::design::{Design, Space, Wheel};
use super::evaluate::{Evaluator, Objective};
use super::family::{Family, Section};
use super::limits::{Bound, Limit};
use super::objective::{Goal, Statistic};
use super::range::{pulls, Conditions};
use super::search::{design, search, Outcome, SearchConfig, Status};
use super::study::{self, front, Setup, StudyConfig};
use crate::figures::{Figure, Measured};
use crate::wheel::spec::Mode;

/// The optimum: 18 mm high, 14 mm base, 8 mm top, leaning 8° forward, 1 mm tip rounding (1.96 cm²,
/// inside the default area constraint).
fn optimum() -> Section {
    Section {
        height_m: 0.018,
        base_width_m: 0.014,
        top_width_m: 0.008,
        lead_lean_deg: 8.0,
        tip_round_m: 0.001,
    }
}

/// η* = 0.8, a = 0.4: a unit-box distance of 0.16 loses 0.01, the bed-to-bed scatter 0.05 (which
/// pairing cancels), the section-and-bed noise 0.01.
fn stand_in() -> Analytic {
    let family = Family::default();
    Analytic {
        optimum_u: family.to_unit(&optimum()),
        ..Analytic::centred(family)
    }
}

/// The seed's wheel: a 0.21 m rim, 20 lugs, a 1 cm slice.
fn wheel() -> Wheel {
    Wheel {
        rim_radius_m: 0.21,
        thickness_m: 0.01,
        lug_count: 20,
    }
}

fn space(family: Family) -> Space {
    Space {
        family,
        wheel: wheel(),
    }
}

fn goal(objective: Objective, conditions: Conditions) -> Goal {
    Goal {
        objective,
        conditions,
        limits: Vec::new(),
    }
}

fn efficiency() -> Objective {
    Objective::of(Figure::TractiveEfficiency)
}

fn one_condition() -> Conditions {
    pulls(&[7.4], &[1.0])
}

fn setup(config: StudyConfig, conditions: Conditions) -> Setup {
    Setup {
        space: space(config.family),
        config,
        conditions,
    }
}

fn run_search(a: &Analytic, objective: Objective, cfg: &SearchConfig) -> Outcome {
    search(a, &space(a.family), &goal(objective, one_condition()), cfg)
}

#[test]
fn the_known_optimum_is_feasible() {
    assert!(Family::default().check(&optimum(), "opt").is_ok());
}

#[test]
fn the_search_finds_the_analytic_optimum_to_within_0_02_of_its_efficiency() {
    let a = stand_in();
    let cfg = SearchConfig::default();
    let out = run_search(&a, efficiency(), &cfg);
    let best = &out.candidates[out.best.unwrap()];
    let truth = a.truth(&best.unit);
    let dist: f64 = best
        .unit
        .iter()
        .zip(a.optimum_u)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt();
    eprintln!(
        "best {} at unit distance {dist:.3}, true F/T {truth:.4} (peak 0.8), {} simulations, \
         {} candidates\n{}",
        best.name,
        out.simulations,
        out.candidates.len(),
        out.log.join("\n")
    );
    // tolerance: 0.02 of F/T, twice the noise of one run (a unit distance of 0.22)
    assert!(
        truth >= 0.8 - 0.02,
        "true F/T {truth:.4} at distance {dist:.3}"
    );
    assert!(out.simulations <= cfg.budget);
    // the race spends fewer simulations than every candidate on beds_max beds
    assert!(
        out.simulations < out.candidates.len() * cfg.beds_max,
        "{} simulations against {} × {}",
        out.simulations,
        out.candidates.len(),
        cfg.beds_max
    );
    // every simulation is recorded, none repeated on a bed
    assert_eq!(out.evaluations.len(), out.simulations);
    let mut keys: Vec<(String, u64)> = out
        .evaluations
        .iter()
        .map(|e| (e.candidate.clone(), e.seed))
        .collect();
    keys.sort();
    keys.dedup();
    assert_eq!(keys.len(), out.simulations);
    // the race eliminated some candidates by a significant paired test
    assert!(out
        .candidates
        .iter()
        .any(|c| matches!(c.status, Status::Worse { .. })));
}

#[test]
fn the_search_is_deterministic_for_a_seed_and_another_seed_gives_another_design() {
    let a = stand_in();
    let cfg = SearchConfig::default();
    let one = run_search(&a, efficiency(), &cfg);
    let two = run_search(&a, efficiency(), &cfg);
    assert_eq!(one.best, two.best);
    assert_eq!(one.simulations, two.simulations);
    assert_eq!(one.log, two.log);
    let other = SearchConfig { seed: 2, ..cfg };
    let s = space(a.family);
    let d1 = design(&s, &cfg);
    let d2 = design(&s, &other);
    assert_eq!(d1.len(), cfg.initial);
    assert_ne!(d1, d2);
    assert!(d1.iter().all(|d| s.check(d, "d").is_ok()));
}

/// The lug count as a sixth coordinate leaves the sections of the design where they were: the
/// first five coordinates of the Halton points and their rotation do not change.
#[test]
fn a_varying_lug_count_keeps_the_sections_of_the_design_and_adds_counts_within_bounds() {
    let cfg = SearchConfig::default();
    let fixed = design(&space(Family::default()), &cfg);
    let mut family = Family::default();
    family.bounds.lug_count = Some([10, 30]);
    let varying = design(&space(family), &cfg);
    assert!(fixed.iter().all(|d| d.lug_count.is_none()));
    let counts: Vec<usize> = varying.iter().map(|d| d.lug_count.unwrap()).collect();
    assert!(counts.iter().all(|n| (10..=30).contains(n)), "{counts:?}");
    // spread over the range, not one value
    assert!(
        counts.iter().max().unwrap() - counts.iter().min().unwrap() >= 12,
        "{counts:?}"
    );
    let same = fixed
        .iter()
        .filter(|d| varying.iter().any(|v| v.section == d.section))
        .count();
    assert!(
        same >= fixed.len() / 2,
        "{same} of {} sections kept",
        fixed.len()
    );
}

#[test]
fn a_small_budget_stops_the_search_within_it_and_says_so() {
    let a = stand_in();
    let cfg = SearchConfig {
        budget: 90,
        ..SearchConfig::default()
    };
    let out = run_search(&a, efficiency(), &cfg);
    assert!(out.budget_exhausted);
    assert!(out.simulations <= 90, "{}", out.simulations);
    assert!(out.best.is_some());
}

#[test]
fn the_study_reports_runners_up_builtins_and_a_confirmation_on_fresh_beds() {
    let a = stand_in();
    let cfg = StudyConfig::default();
    let r = study::run(&a, &setup(cfg.clone(), one_condition()));
    let best = r.best_objective.unwrap();
    let s = cfg.search;
    assert_eq!(best.n, s.beds_max);
    // runners-up: exactly the usable candidates whose Holm-adjusted difference is not significant
    for ru in &r.runners_up {
        assert!(!ru.difference.significant);
        assert!(ru.difference.p_holm.unwrap() > s.alpha);
    }
    // the built-ins' paired differences from the best cover the true (noise-free) difference:
    // the bed effect cancels in a pair, so only the 0.01 noise is left
    let t_best = a.truth(&a.family.to_unit(&r.best_section.unwrap()));
    assert_eq!(r.builtins.len(), 4);
    for b in &r.builtins {
        let t = a.truth(&a.family.to_unit(&b.section));
        let d = b.difference;
        assert_eq!(d.n, s.beds_max);
        let h = d.ci95.unwrap();
        assert!(
            (d.mean - (t_best - t)).abs() <= h,
            "{}: {:.4} ± {h:.4} against the true {:.4}",
            b.name,
            d.mean,
            t_best - t
        );
        // paired: far narrower than the bed-to-bed scatter of 0.05 would allow unpaired
        assert!(h < 0.05, "{}: ± {h}", b.name);
    }
    // the confirmation ran on beds the search never used
    let c = r.confirmation.as_ref().unwrap();
    assert_eq!(c.seeds.len(), s.beds_max);
    assert!(c
        .seeds
        .iter()
        .all(|seed| r.search.evaluations.iter().all(|e| e.seed != *seed)));
    assert_eq!(c.best.n, s.beds_max);
    assert_eq!(
        r.simulations.total,
        r.simulations.search + 4 * s.beds_max + 2 * s.beds_max
    );
    // the Pareto front is not empty and holds no dominated point
    let on: Vec<_> = r.pareto.iter().filter(|p| p.on_front).collect();
    assert!(!on.is_empty());
    for p in &on {
        assert!(!r
            .pareto
            .iter()
            .any(|q| q.x >= p.x && q.y >= p.y && (q.x > p.x || q.y > p.y)));
    }
    // the best is far above every built-in here: adopt it, and the lead line (the verdict's
    // sentence) says so with the built-in it beats and what it costs against it
    let rec = r.recommendation.as_ref().unwrap();
    assert!(rec.adopt, "{}", rec.lead);
    assert_eq!(rec.lead, super::verdict::verdict(&r).sentence);
    assert!(
        rec.lead.starts_with(&format!(
            "{} beats {}: ",
            r.best.as_ref().unwrap(),
            c.builtin
        )),
        "{}",
        rec.lead
    );
    assert!(
        rec.lead
            .contains(&format!("; against {}: slip ", c.builtin)),
        "{}",
        rec.lead
    );
    assert_eq!(
        rec.costs.len(),
        3,
        "slip, sinkage and power beside the objective"
    );
}

/// When the optimum is a built-in (the triangle), nothing the search finds beats it on fresh
/// beds: the report says to keep it.
#[test]
fn when_nothing_beats_the_best_built_in_the_recommendation_is_to_keep_it() {
    let family = Family::default();
    let a = Analytic {
        optimum_u: family.to_unit(&Section::builtin("type-3").unwrap()),
        ..stand_in()
    };
    let r = study::run(&a, &setup(StudyConfig::default(), one_condition()));
    let rec = r.recommendation.unwrap();
    assert!(!rec.adopt, "{}", rec.lead);
    assert_eq!(rec.recommended, "type-3");
    assert!(rec.lead.starts_with("keep type-3: "), "{}", rec.lead);
}

/// The stand-in, except that no section but a built-in's holds a pull above the second field
/// (N): the wheel of every candidate is dragged back there, as on a bed too small for the
/// heaviest pull.
struct OnlyBuiltinsHoldHeavyPulls(Analytic, f64);

impl Evaluator for OnlyBuiltinsHoldHeavyPulls {
    fn evaluate(&self, jobs: &[super::evaluate::Job]) -> Vec<Result<Measured, String>> {
        let builtins = study::builtin_shapes();
        self.0
            .evaluate(jobs)
            .into_iter()
            .zip(jobs)
            .map(|(m, j)| {
                m.map(|mut m| {
                    let builtin = builtins.iter().any(|(_, shape)| *shape == j.shape);
                    m.pull_held &= builtin || j.condition.x <= self.1;
                    m
                })
            })
            .collect()
    }
}

/// When no candidate survives the search (none holds the heaviest pull) the built-ins have
/// still run on the search's beds: the report says to keep the best of them, with its objective
/// over the range, why nothing survived, and what would let the candidates run.
#[test]
fn when_no_candidate_survives_the_recommendation_is_to_keep_the_best_built_in() {
    let family = Family::default();
    let a = OnlyBuiltinsHoldHeavyPulls(
        Analytic {
            optimum_u: family.to_unit(&Section::builtin("type-3").unwrap()),
            ..stand_in()
        },
        20.0,
    );
    let r = study::run(
        &a,
        &setup(StudyConfig::default(), pulls(&[7.4, 23.3], &[1.0, 1.0])),
    );
    assert_eq!(r.best, None);
    assert_eq!(r.confirmation, None);
    let rec = r.recommendation.unwrap();
    assert!(!rec.adopt);
    assert_eq!(rec.recommended, "type-3");
    assert_eq!(rec.best, "");
    assert!(
        rec.lead
            .starts_with("keep type-3: no candidate survived the search"),
        "{}",
        rec.lead
    );
    let n = r.search.candidates.len();
    assert!(
        rec.lead.contains(&format!(
            "({n} of {n}: 0 failed in a condition, {n} did not hold"
        )),
        "{}",
        rec.lead
    );
    assert!(rec.next[0].contains("23.3 N"), "{:?}", rec.next);
    // the built-ins ran on the search's beds in both pulls; nothing was confirmed
    let s = StudyConfig::default().search;
    assert_eq!(r.simulations.builtins, 4 * s.beds_max * 2);
    assert_eq!(r.simulations.confirmation, 0);
}

/// A tractor that cannot hold its drawbar load stalls: slip 1, no travel, no drawbar power. By
/// the mean power efficiency over 2, 11 and 20 N, a candidate that does not hold 20 N stays in
/// the study with power efficiency 0 and slip 1 there (its mean over the range one third lower),
/// where by F/T (no value at stall) it would leave it; the built-ins, which hold 20 N, are kept.
#[test]
fn by_power_efficiency_a_pull_not_held_counts_as_a_stall_and_the_candidate_stays() {
    let (a, conditions) = ranged();
    let conditions = pulls(
        &conditions.list.iter().map(|c| c.x).collect::<Vec<_>>(),
        &[1.0; 3],
    );
    let a = OnlyBuiltinsHoldHeavyPulls(a, 15.0);
    let config = StudyConfig {
        objective: Objective::of(Figure::PowerEfficiency),
        family: count_family(),
        search: SearchConfig {
            initial: 4,
            beds_first: 2,
            beds_max: 2,
            budget: 4 * 2 * 3,
            ..SearchConfig::default()
        },
        confirm_beds: Some(2),
        ..StudyConfig::default()
    };
    let r = study::run(&a, &setup(config, conditions.clone()));
    let by_power = goal(Objective::of(Figure::PowerEfficiency), conditions.clone());
    assert!(by_power.counts_stall());
    let alive: Vec<_> = r.search.candidates.iter().filter(|c| c.usable()).collect();
    assert!(!alive.is_empty(), "every candidate left the study");
    for c in &alive {
        assert_eq!(c.figures.len(), 2, "{}: both beds counted", c.name);
        for (seed, runs) in &c.figures {
            let [light, mid, heavy] = runs.0.as_slice() else {
                panic!("three conditions")
            };
            assert!(light.pull_held && mid.pull_held && !heavy.pull_held);
            assert_eq!(heavy.value(Figure::PowerEfficiency), 0.0);
            assert_eq!(heavy.value(Figure::Slip), 1.0);
            let mean =
                (light.value(Figure::PowerEfficiency) + mid.value(Figure::PowerEfficiency)) / 3.0;
            let got = by_power.value(runs).unwrap();
            assert!(
                (got - mean).abs() < 1e-12,
                "{} bed {seed}: {got} against {mean}",
                c.name
            );
        }
    }
    let rec = r.recommendation.unwrap();
    assert!(!rec.adopt, "{}", rec.lead);
    assert!(rec.recommended.starts_with("type-"), "{}", rec.lead);
    // by F/T, which a stalled wheel has no value of, the same pulls leave the candidate out
    let plain = goal(efficiency(), conditions);
    assert!(!plain.counts_stall());
    assert_eq!(plain.counted(&alive[0].figures[0].1 .0[2]), None);
}

#[test]
fn the_pareto_front_of_a_hand_example() {
    let pts = [
        (1.0, 5.0),
        (2.0, 4.0),
        (1.5, 3.0),
        (3.0, 1.0),
        (3.0, 0.5),
        (f64::NAN, 9.0),
    ];
    assert_eq!(front(&pts), [true, true, false, true, false, false]);
}

#[test]
fn a_failing_candidate_leaves_the_race_and_the_search_goes_on() {
    // an evaluator that fails every section taller than 25 mm
    struct Picky(Analytic);
    impl Evaluator for Picky {
        fn evaluate(&self, jobs: &[super::evaluate::Job]) -> Vec<Result<Measured, String>> {
            let ok = self.0.evaluate(jobs);
            jobs.iter()
                .zip(ok)
                .map(|(j, r)| {
                    if j.section.height_m > 0.025 {
                        Err("too tall for this bed".into())
                    } else {
                        r
                    }
                })
                .collect()
        }
    }
    let a = Picky(stand_in());
    let out = search(
        &a,
        &space(a.0.family),
        &goal(efficiency(), one_condition()),
        &SearchConfig::default(),
    );
    let failed: Vec<_> = out
        .candidates
        .iter()
        .filter(|c| matches!(c.status, Status::Failed { .. }))
        .collect();
    assert!(!failed.is_empty());
    assert!(failed.iter().all(|c| c.section.height_m > 0.025));
    // a failed candidate ran on the first rung's beds only: its failure took it out
    for c in &failed {
        let runs = out
            .evaluations
            .iter()
            .filter(|e| e.candidate == c.name)
            .count();
        assert_eq!(runs, SearchConfig::default().beds_first, "{}", c.name);
    }
    assert!(out.candidates[out.best.unwrap()].section.height_m <= 0.025);
}

/// A figure where lower is better is minimised: on the stand-in R = T·(1 − F/T) with T shared by
/// every section on a bed, so the section of least rolling resistance is the one of highest F/T,
/// and the search finds the same optimum; the study reports R's own values (its best the lowest).
#[test]
fn a_lower_is_better_objective_is_minimised_and_reported_by_its_value() {
    let a = stand_in();
    let cfg = SearchConfig::default();
    let by_r = Objective::of(Figure::RollingResistanceN);
    assert!(!by_r.maximised());
    let out = run_search(&a, by_r, &cfg);
    let g = goal(by_r, one_condition());
    let best = &out.candidates[out.best.unwrap()];
    let truth = a.truth(&best.unit);
    assert!(
        truth > 0.8 - 0.02,
        "true F/T of the least-R section {truth:.4}"
    );
    let mean_r = best.sample(&g, cfg.beds_max).mean;
    for c in out
        .candidates
        .iter()
        .filter(|c| c.figures.len() >= cfg.beds_max)
    {
        assert!(
            c.sample(&g, cfg.beds_max).mean >= mean_r - 0.02,
            "{}",
            c.name
        );
    }
    let e = out
        .evaluations
        .iter()
        .find(|e| e.candidate == best.name)
        .unwrap();
    assert!(
        e.objective.as_ref().unwrap() > &0.0,
        "R's value, not its negative"
    );
}

#[test]
fn every_figure_is_an_objective_named_by_its_key_and_the_old_names_still_read() {
    for f in Figure::all() {
        let o = Objective::parse(f.key()).unwrap();
        assert_eq!((o.figure(), o.maximised()), (Some(f), f.higher_is_better()));
    }
    for (old, new) in [
        ("efficiency", "tractive_efficiency"),
        ("tractive_force", "tractive_force_n"),
        ("net_traction", "net_traction_n"),
    ] {
        let o: Objective = serde_json::from_value(serde_json::json!(old)).unwrap();
        assert_eq!(serde_json::to_value(o).unwrap(), new);
    }
    let e = serde_json::from_value::<Objective>(serde_json::json!("speed")).unwrap_err();
    assert!(e.to_string().contains("power_efficiency"), "{e}");
    // the pull sets the net traction in pull mode: no objective there
    let slip = Conditions {
        mode: Mode::Slip,
        ..one_condition()
    };
    assert!(Objective::of(Figure::NetTractionN)
        .check(&one_condition())
        .is_err());
    assert!(Objective::of(Figure::NetTractionN).check(&slip).is_ok());
    assert!(Objective::of(Figure::DriveTorqueNm)
        .check(&one_condition())
        .is_ok());
}

/// Over a range: three pulls at ξ = 0, ½, 1 of a 2–20 N span, the best lug count moving from 14
/// at the lightest to 26 at the heaviest (N*(ξ) = 14 + 12ξ), counts 10–30.
fn ranged() -> (Analytic, Conditions) {
    let a = Analytic {
        range: Some(RangeModel {
            x_span: [2.0, 20.0],
            counts: [10, 30],
            base_count: 20,
            count_optimum: [14.0, 26.0],
            count_curvature: 4.0,
            power_peak: 0.6,
            power_peak_xi: 0.4,
            power_curvature: 0.3,
            slip: [0.05, 0.4, 0.3],
            slip_sd: 0.005,
        }),
        ..stand_in()
    };
    (a, pulls(&[2.0, 11.0, 20.0], &[4.0, 1.0, 1.0]))
}

/// Candidate-beds of a search over the range: the section's five coordinates and the count take
/// more polls than the five alone (whose default budget is 240).
const BUDGET_BEDS: usize = 600;

fn count_family() -> Family {
    let mut f = Family::default();
    f.bounds.lug_count = Some([10, 30]);
    f
}

/// The noise-free objective of a design over the conditions: the stand-in's F/T less the count's
/// loss in each, averaged with the weights or the worst of them.
fn true_objective(a: &Analytic, c: &Conditions, d: &Design, statistic: Statistic) -> f64 {
    let m = a.range.as_ref().unwrap();
    let n = d.lug_count.unwrap_or(m.base_count) as f64;
    let base = a.truth(&a.family.to_unit(&d.section));
    let losses: Vec<(f64, f64)> = c
        .list
        .iter()
        .map(|k| (k.weight, m.count_loss(n, m.xi(k.x))))
        .collect();
    match statistic {
        Statistic::Mean => {
            base - losses.iter().map(|l| l.0 * l.1).sum::<f64>()
                / losses.iter().map(|l| l.0).sum::<f64>()
        }
        Statistic::Worst => base - losses.iter().map(|l| l.1).fold(0.0, f64::max),
    }
}

fn ranged_search(statistic: Statistic) -> (Analytic, Conditions, Design, SearchConfig) {
    let (a, conditions) = ranged();
    let cfg = SearchConfig {
        budget: BUDGET_BEDS * conditions.len(),
        ..SearchConfig::default()
    };
    let objective = Objective::Figure {
        figure: Figure::TractiveEfficiency,
        statistic,
    };
    let out = search(
        &a,
        &space(count_family()),
        &goal(objective, conditions.clone()),
        &cfg,
    );
    let best = out.candidates[out.best.unwrap()].design();
    eprintln!(
        "{statistic:?}: best on {:?} lugs after {} simulations\n{}",
        best.lug_count,
        out.simulations,
        out.log.join("\n")
    );
    assert!(out.simulations <= cfg.budget);
    (a, conditions, best, cfg)
}

/// The search over the range by `statistic` ends within 2 lugs of `count` and within 0.02 of
/// the true optimum's objective (the section's optimum with that count); what a 2-lug error
/// costs: 4·(2/20)² = 0.04 in a condition at its worst.
fn reaches_the_count(statistic: Statistic, count: usize) {
    let (a, conditions, best, _) = ranged_search(statistic);
    let n = best.lug_count.unwrap() as i64;
    assert!(
        (n - count as i64).abs() <= 2,
        "{n} lugs against the true {count}"
    );
    let optimum = Design {
        section: optimum(),
        lug_count: Some(count),
    };
    let peak = true_objective(&a, &conditions, &optimum, statistic);
    let got = true_objective(&a, &conditions, &best, statistic);
    assert!(
        got >= peak - 0.02,
        "true {statistic:?} F/T {got:.4} against {peak:.4}"
    );
}

/// The weighted mean over pulls of weights 4, 1, 1 at N* = 14, 20, 26 peaks at the weighted
/// mean count (4·14 + 20 + 26)/6 = 17.
#[test]
fn the_search_finds_the_lug_count_of_the_duty_cycle_s_weighted_mean_within_2_lugs() {
    reaches_the_count(Statistic::Mean, 17);
}

/// The worst case over the same pulls peaks where the count is farthest from neither extreme:
/// the mid-point of 14 and 26, 20 lugs (the weights do not enter a worst case).
#[test]
fn the_worst_case_over_the_range_finds_the_mid_point_count_within_2_lugs() {
    reaches_the_count(Statistic::Worst, 20);
}

/// A slip limit binds: the stand-in's mean slip over the range is 0.05 + 0.4·ξ̄ + 0.3·(u₁ − u₁*)
/// with ξ̄ = (4·0 + ½ + 1)/6 = 0.25, so `slip ≤ 0.105` allows the height's coordinate at most
/// 0.15 below the unconstrained optimum's; the search's best meets it (its true mean slip within
/// 0.01, the noise of a few beds) and comes within 0.02 of the constrained optimum's F/T. The
/// limit leaves the race few feasible points far from that optimum, so the refinement walks
/// further, in smaller steps: 12 beds for its decisions (8 left it 0.028 short).
#[test]
fn a_slip_limit_moves_the_best_to_where_it_binds_and_the_best_meets_it() {
    let (a, conditions) = ranged();
    let mut config = StudyConfig {
        family: count_family(),
        search: SearchConfig {
            budget: BUDGET_BEDS * conditions.len(),
            beds_max: 12,
            ..SearchConfig::default()
        },
        ..StudyConfig::default()
    };
    config.limits.insert(
        Figure::Slip,
        Limit {
            at_most: Some(Bound::Value(0.105)),
            ..Limit::default()
        },
    );
    let r = study::run(&a, &setup(config, conditions.clone()));
    let best = r
        .search
        .candidates
        .iter()
        .find(|c| Some(&c.name) == r.best.as_ref())
        .unwrap();
    eprintln!(
        "best {} {:?} on {:?} lugs, unit {:?} (optimum {:?})\n{}",
        best.name,
        best.section,
        best.lug_count,
        best.unit,
        a.optimum_u,
        r.search.log.join("\n")
    );
    let du = best.unit[0] - a.optimum_u[0];
    let true_slip = 0.05 + 0.4 * 0.25 + 0.3 * du;
    assert!(true_slip <= 0.105 + 0.01, "true mean slip {true_slip:.4}");
    let constrained = Design {
        section: a.family.at_unit({
            let mut u = a.optimum_u;
            u[0] -= 0.15;
            u
        }),
        lug_count: Some(17),
    };
    let peak = true_objective(&a, &conditions, &constrained, Statistic::Mean);
    let got = true_objective(&a, &conditions, &best.design(), Statistic::Mean);
    assert!(
        got >= peak - 0.02,
        "true mean F/T {got:.4} against {peak:.4}"
    );
    // some candidate left the race breaking it, and the confirmation checks it on fresh beds
    assert!(r
        .search
        .candidates
        .iter()
        .any(|c| matches!(c.status, Status::Breaks { .. })));
    let c = r.confirmation.unwrap();
    assert_eq!(c.limits.len(), 1);
    assert_eq!(c.limits[0].limit, "slip ≤ 0.105");
}

/// The stand-in's power efficiency peaks at ξ* = 0.4 of a 2–20 N span: 9.2 N. Over five pulls on
/// fresh beds the best's operating point is found there, within its own 95 % interval and 0.5 N.
#[test]
fn the_operating_point_of_power_efficiency_is_found_within_its_interval() {
    let (a, _) = ranged();
    let conditions = pulls(&[2.0, 6.5, 11.0, 15.5, 20.0], &[1.0; 5]);
    let config = StudyConfig {
        family: count_family(),
        search: SearchConfig {
            initial: 8,
            beds_first: 3,
            beds_max: 6,
            budget: 8 * 3 * 5,
            ..SearchConfig::default()
        },
        confirm_beds: Some(8),
        ..StudyConfig::default()
    };
    let r = study::run(&a, &setup(config, conditions));
    let best = r.best.clone().unwrap();
    let op = r
        .operating_points
        .iter()
        .find(|p| p.design == best && p.figure == Figure::PowerEfficiency)
        .unwrap();
    let at = op.peak_at.unwrap();
    let h = at.ci95.unwrap();
    assert_eq!(at.n, 8, "an interior peak on every fresh bed");
    assert!(
        (at.mean - 9.2).abs() <= h.max(0.05) && (at.mean - 9.2).abs() <= 0.5,
        "peak at {:.3} ± {h:.3} N against 9.2 N",
        at.mean
    );
    assert_eq!(op.variable, "pull_n");
    // the report's curves: the best's and the built-in's, each figure over the five pulls
    let c = r.confirmation.unwrap();
    assert!(c
        .curves
        .iter()
        .all(|cv| cv.points.len() == 5 && cv.points.iter().all(|p| p.estimate.n == 8)));
    assert_eq!(c.by_condition.len(), 5);
}
