//! A study in words: the one sentence a designer acts on, written from the study's numbers and its
//! recommendation ([`super::recommend`], which decides; nothing is decided or tested here). The
//! page, the API (`verdict`), the command line and the report (the recommendation's `lead`) all
//! show this sentence.
//!
//! The confirmation on fresh beds decides (the search's own figures favour its winner), through
//! the recommendation's `adopt`: with d the paired difference best − best built-in there, signed
//! so that positive is better, and h the half-width of its 95 % interval,
//!
//! * adopt: `cand-7 beats type-3: F/T 85.1 ± 0.8 % against 83.5 ± 0.9 % on 5 fresh beds, 1.6 ±
//!   0.7 points better (p = 0.002); at its worst condition, 19.8 N, …; against type-3: slip …,
//!   sinkage …` — and the section is the one to save (`found_better`);
//! * better but breaking a limit of the spec: `keep type-3: cand-7 is better (…) but breaks …`;
//! * otherwise: `keep type-3: no section found beats it here by more than 1.6 points` (d + h, the
//!   most the interval leaves it; `is worse` when even that is ≤ 0), with the figures behind it.
//!   The best found is then never called the best section, and saving it is an option, not the
//!   recommendation.
//!
//! The worst condition (more than one) and the costs are the recommendation's: the condition
//! where the best gains least, and its slip, sinkage and power efficiency against the built-in,
//! paired on the fresh beds. Without a confirmation (`confirm_beds` 0) the search's own comparison
//! with the built-ins is said, marked as unconfirmed, and nothing is recommended; with no
//! survivor, which built-in to keep and why ([`no_survivor`]). Figures are in the objective's
//! display unit ([`crate::figures`]), each with its ± and n.

use serde::Serialize;

use super::recommend::{shown_figure, Recommendation};
use super::search::{Candidate, Status};
use super::study::{Difference, Estimate, StudyResult};
use crate::compare::verdict::{amount, list, name, value, with_n};
use crate::compare::Estimate as Shown;
use crate::figures::Figure;

/// What a study says a designer should do.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StudyVerdict {
    /// In words (module docs).
    pub sentence: String,
    /// Whether the best section found beats the best built-in on fresh beds and meets the
    /// spec's limits: only then is it the section to save.
    pub found_better: bool,
}

/// The verdict of study `r` (module docs).
pub fn verdict(r: &StudyResult) -> StudyVerdict {
    let rec = r.recommendation.as_ref();
    let f = r.config.objective.value_figure();
    let sign = r.config.objective.sign();
    let Some(best) = &r.best else {
        let sentence = match rec {
            Some(rec) if !rec.lead.is_empty() => rec.lead.clone(),
            _ => "no section survived the search (every candidate failed or did not hold the \
                  pull): keep the built-in sections"
                .to_string(),
        };
        return StudyVerdict {
            sentence,
            found_better: false,
        };
    };
    let Some(c) = &r.confirmation else {
        return StudyVerdict {
            sentence: unconfirmed(r, best, f),
            found_better: false,
        };
    };
    let d = &c.difference;
    let gain = sign * d.mean;
    let better = d.significant && gain > 0.0;
    // the recommendation decides (it keeps a better section that breaks a limit); a study from
    // before it, the confirmation alone
    let adopt = better && rec.is_none_or(|rec| rec.adopt);
    let broken = rec.map_or(String::new(), |rec| list(&rec.broken));
    let figures = format!(
        "{} {} against {} on {} fresh beds",
        name(f),
        value(f, &shown(&c.best)),
        value(f, &shown(&c.builtin_objective)),
        d.n
    );
    let worst = rec.map_or(String::new(), |rec| worst(rec, &c.builtin));
    let cost = rec.map_or(String::new(), |rec| cost(rec, f, &c.builtin));
    let by = amount(f, d.mean, d.ci95);
    let sentence = if adopt {
        format!(
            "{best} beats {}: {figures}, {by} better ({}){worst}{cost}",
            c.builtin,
            p(d)
        )
    } else if better && !broken.is_empty() {
        format!(
            "keep {}: the best section found, {best}, is better ({figures}, {by} better, {}) \
             but breaks {broken}{cost}",
            c.builtin,
            p(d)
        )
    } else {
        match d.ci95.map(|h| gain + h) {
            Some(b) if b > 0.0 => format!(
                "keep {}: no section found beats it here by more than {} (the best found, \
                 {best}: {figures}, {}){worst}{cost}",
                c.builtin,
                amount(f, b, None),
                p(d)
            ),
            _ => {
                let (is, word) = if d.significant {
                    ("is worse", "worse")
                } else {
                    ("is no better", "behind")
                };
                format!(
                    "keep {}: the best section found, {best}, {is} ({figures}, {by} {word}, \
                     {}){worst}{cost}",
                    c.builtin,
                    p(d)
                )
            }
        }
    };
    StudyVerdict {
        sentence,
        found_better: adopt,
    }
}

/// Where over the range the best gains least: `; at its worst condition, 19.8 N, F/T −1.2 ± 0.8
/// points against type-3`.
fn worst(rec: &Recommendation, builtin: &str) -> String {
    rec.worst.as_ref().map_or(String::new(), |w| {
        format!(
            "; at its worst condition, {}, {} {} against {builtin}",
            w.condition,
            name(w.figure),
            shown_figure(w.figure, &w.difference)
        )
    })
}

/// What the best costs against the built-in, paired on the fresh beds (the recommendation's
/// costs, less the objective's own figure): `; against type-3: slip +0.232 ± 0.011, …`.
fn cost(rec: &Recommendation, f: Figure, builtin: &str) -> String {
    let parts: Vec<String> = rec
        .costs
        .iter()
        .filter(|c| c.figure != f && c.difference.mean.is_finite())
        .map(|c| {
            format!(
                "{} {}",
                name(c.figure),
                shown_figure(c.figure, &c.difference)
            )
        })
        .collect();
    if parts.is_empty() {
        return String::new();
    }
    format!("; against {builtin}: {}", list(&parts))
}

/// The search's own comparison with the built-ins, when no confirmation was run.
fn unconfirmed(r: &StudyResult, best: &str, f: Figure) -> String {
    let sign = r.config.objective.sign();
    let mut s = format!("{best}: {}", name(f));
    if let Some(e) = &r.best_objective {
        s.push_str(&format!(" {}", with_n(f, &shown(e))));
    }
    let top = r
        .builtins
        .iter()
        .filter(|b| b.objective.mean.is_finite())
        .max_by(|a, b| (sign * a.objective.mean).total_cmp(&(sign * b.objective.mean)));
    if let Some(b) = top {
        let d = &b.difference;
        let word = if sign * d.mean > 0.0 {
            "above"
        } else {
            "below"
        };
        s.push_str(&format!(
            ", {} {word} the best built-in, {} ({})",
            amount(f, d.mean, d.ci95),
            b.name,
            p(d)
        ));
    }
    s.push_str(
        ", on the search's own beds; not confirmed on fresh beds, where a search's winner \
         usually does worse: run it with confirm_beds before adopting it",
    );
    s
}

/// The sentence of a study where no candidate survived the search: keep `builtin` (the best
/// built-in on the search's beds, with its objective there), or nothing to recommend; it counts
/// why the candidates left (failed, did not hold a condition).
pub fn no_survivor(
    candidates: &[Candidate],
    objective: &str,
    builtin: Option<(&str, Estimate)>,
) -> String {
    let failed = candidates
        .iter()
        .filter(|c| matches!(c.status, Status::Failed { .. }))
        .count();
    let not_held = candidates
        .iter()
        .filter(|c| matches!(c.status, Status::NotHeld { .. }))
        .count();
    let why = format!(
        "no candidate survived the search ({} of {}: {failed} failed in a condition, \
         {not_held} did not hold one)",
        failed + not_held,
        candidates.len(),
    );
    match builtin {
        Some((name, s)) => {
            let ci = s.ci95.map_or(String::new(), |h| format!(" ± {h:.4}"));
            format!(
                "keep {name}: {why}; {name}'s {} is {:.4}{ci} over the range (n = {} beds)",
                objective.replace('_', " "),
                s.mean,
                s.n
            )
        }
        None => format!(
            "nothing to recommend: {why}, and no built-in measured in every condition either"
        ),
    }
}

/// A study's estimate as the comparison's words take it.
fn shown(e: &Estimate) -> Shown {
    Shown {
        mean: e.mean,
        ci95: e.ci95,
        n: e.n,
        group: String::new(),
    }
}

/// `p = 0.018`, `p < 0.001` (Holm-adjusted where it was).
fn p(d: &Difference) -> String {
    match d.p_holm.or(d.p) {
        Some(p) if p < 0.001 => "p < 0.001".to_string(),
        Some(p) => format!("p = {p:.3}"),
        None => "no test".to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optimise::analytic::Analytic;
    use crate::optimise::confirm::{ConditionDifference, Confirmation, FigureDifference};
    use crate::optimise::design::{Space, Wheel};
    use crate::optimise::family::Family;
    use crate::optimise::range::pulls;
    use crate::optimise::study::{self, Setup, StudyConfig};

    /// The stand-in's study over `pulls` (N), equally weighted.
    fn run(xs: &[f64]) -> StudyResult {
        let a = Analytic::centred(Family::default());
        let config = StudyConfig::default();
        let setup = Setup {
            space: Space {
                family: config.family,
                wheel: Wheel {
                    rim_radius_m: 0.21,
                    thickness_m: 0.01,
                    lug_count: 20,
                },
            },
            config,
            conditions: pulls(xs, &vec![1.0; xs.len()]),
        };
        study::run(&a, &setup)
    }

    /// A study's result whose numbers the tests then set by hand.
    fn result() -> StudyResult {
        let mut r = run(&[7.4]);
        // the sentences below are the confirmation's alone, set by hand; the costs too
        if let Some(rec) = r.recommendation.as_mut() {
            rec.costs.clear();
        }
        r
    }

    fn difference(mean: f64, ci: f64, p: f64) -> Difference {
        Difference {
            n: 5,
            mean,
            ci95: Some(ci),
            p: Some(p),
            p_holm: Some(p),
            significant: p <= 0.05,
        }
    }

    fn confirmation(best: (f64, f64), builtin: (f64, f64), d: (f64, f64, f64)) -> Confirmation {
        let e = |(mean, ci): (f64, f64)| Estimate {
            n: 5,
            mean,
            ci95: Some(ci),
        };
        Confirmation {
            seeds: (100..105).collect(),
            best: e(best),
            builtin: "type-3".into(),
            builtin_objective: e(builtin),
            difference: Difference {
                n: 5,
                mean: d.0,
                ci95: Some(d.1),
                p: Some(d.2),
                p_holm: Some(d.2),
                significant: d.2 <= 0.05,
            },
            left_out: 0,
            by_condition: Vec::new(),
            sides: Vec::new(),
            limits: Vec::new(),
            curves: Vec::new(),
            best_runs: Vec::new(),
            builtin_runs: Vec::new(),
        }
    }

    /// Issue 26: the page called a section "best section" and offered "Save as lug" when on fresh
    /// beds it was significantly worse than type-3 (0.812 ± 0.030 against 0.835 ± 0.024, p =
    /// 0.018): the verdict is to keep type-3.
    #[test]
    fn a_section_worse_on_fresh_beds_says_keep_the_built_in() {
        let mut r = result();
        r.best = Some("cand-7".into());
        r.confirmation = Some(confirmation(
            (0.812, 0.030),
            (0.835, 0.024),
            (-0.023, 0.016, 0.018),
        ));
        let v = verdict(&r);
        assert!(!v.found_better);
        assert_eq!(
            v.sentence,
            "keep type-3: the best section found, cand-7, is worse (F/T 81.2 ± 3.0 % against \
             83.5 ± 2.4 % on 5 fresh beds, 2.3 ± 1.6 points worse, p = 0.018)"
        );
    }

    #[test]
    fn a_section_that_cannot_be_told_from_the_built_in_says_by_how_much_it_could_beat_it() {
        let mut r = result();
        r.best = Some("cand-7".into());
        r.confirmation = Some(confirmation(
            (0.839, 0.02),
            (0.835, 0.024),
            (0.004, 0.012, 0.41),
        ));
        let v = verdict(&r);
        assert!(!v.found_better);
        assert_eq!(
            v.sentence,
            "keep type-3: no section found beats it here by more than 1.6 points (the best \
             found, cand-7: F/T 83.9 ± 2.0 % against 83.5 ± 2.4 % on 5 fresh beds, p = 0.410)"
        );
    }

    #[test]
    fn a_section_better_on_fresh_beds_is_the_one_to_save_and_says_what_it_costs() {
        let mut r = result();
        let best = r.best.clone().unwrap();
        r.confirmation = Some(confirmation(
            (0.851, 0.008),
            (0.835, 0.009),
            (0.016, 0.007, 0.002),
        ));
        let v = verdict(&r);
        assert!(v.found_better);
        let want = format!(
            "{best} beats type-3: F/T 85.1 ± 0.8 % against 83.5 ± 0.9 % on 5 fresh beds, \
             1.6 ± 0.7 points better (p = 0.002)"
        );
        assert!(v.sentence.starts_with(&want), "{}", v.sentence);
    }

    #[test]
    fn without_a_confirmation_or_a_best_nothing_is_recommended() {
        let mut r = result();
        r.confirmation = None;
        let v = verdict(&r);
        assert!(!v.found_better);
        assert!(
            v.sentence.contains("not confirmed on fresh beds"),
            "{}",
            v.sentence
        );
        assert!(v.sentence.contains("the best built-in"), "{}", v.sentence);
        // no survivor and (a study from before the recommendation) nothing recommended
        r.best = None;
        r.recommendation = None;
        assert!(verdict(&r)
            .sentence
            .starts_with("no section survived the search"));
    }

    /// Review finding: the page's verdict and the report's lead both said adopt or keep, and the
    /// verdict recomputed slip and sinkage from the search's beds where the recommendation held
    /// the confirmed, paired costs. One sentence: the worst condition and the costs are the
    /// recommendation's, against the built-in.
    #[test]
    fn the_sentence_of_an_adopted_section_names_its_worst_condition_and_its_paired_costs() {
        let mut r = result();
        let best = r.best.clone().unwrap();
        r.confirmation = Some(confirmation(
            (0.851, 0.008),
            (0.835, 0.009),
            (0.016, 0.007, 0.002),
        ));
        let rec = r.recommendation.as_mut().unwrap();
        rec.adopt = true;
        let side = |figure, mean, ci| FigureDifference {
            figure,
            best: Estimate {
                n: 5,
                mean: 0.0,
                ci95: None,
            },
            builtin: Estimate {
                n: 5,
                mean: 0.0,
                ci95: None,
            },
            difference: difference(mean, ci, 0.001),
        };
        rec.costs = vec![
            side(Figure::Slip, 0.232, 0.011),
            side(Figure::SinkageM, 0.0062, 0.0008),
            side(Figure::TractiveEfficiency, 0.016, 0.007),
        ];
        rec.worst = Some(ConditionDifference {
            condition: "19.8 N".into(),
            x: 19.8,
            angular_velocity_deg_s: 80.0,
            figure: Figure::TractiveEfficiency,
            best: rec.costs[0].best,
            builtin: rec.costs[0].builtin,
            difference: difference(-0.012, 0.008, 0.03),
        });
        let v = verdict(&r);
        assert!(v.found_better);
        assert_eq!(
            v.sentence,
            format!(
                "{best} beats type-3: F/T 85.1 ± 0.8 % against 83.5 ± 0.9 % on 5 fresh beds, \
                 1.6 ± 0.7 points better (p = 0.002); at its worst condition, 19.8 N, F/T \
                 -1.2 ± 0.8 points against type-3; against type-3: slip +0.232 ± 0.011 and \
                 sinkage +6.20 ± 0.80 mm"
            )
        );
        // a section better on fresh beds that breaks a limit of the spec is kept out
        let rec = r.recommendation.as_mut().unwrap();
        rec.adopt = false;
        rec.broken = vec!["slip ≤ type-3's".into()];
        let v = verdict(&r);
        assert!(!v.found_better);
        assert!(
            v.sentence.starts_with(&format!(
                "keep type-3: the best section found, {best}, is better (F/T 85.1 ± 0.8 % \
                 against 83.5 ± 0.9 % on 5 fresh beds, 1.6 ± 0.7 points better, p = 0.002) but \
                 breaks slip ≤ type-3's; against type-3: slip +0.232"
            )),
            "{}",
            v.sentence
        );
    }

    #[test]
    fn the_recommendation_s_sentence_is_the_verdict_s() {
        let r = run(&[7.4, 13.6]);
        let rec = r.recommendation.as_ref().unwrap();
        let v = verdict(&r);
        assert_eq!(rec.lead, v.sentence);
        assert_eq!(rec.adopt, v.found_better);
    }
}
