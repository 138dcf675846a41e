//! The diagnosis on an analytic stand-in for the DEM ([`analytic`]), whose effects have known
//! signatures: the blind hit, the control, overfitting and cancellation here; the gate's power and
//! false-positive rate in [`power`]; intervals, resolution, profile forms and seeds in [`fits`];
//! slip-controlled data in [`slip`]; the next tests to run in [`next_test`].
use super::diagnose;
use crate::diagnosis::effects::{Effect, ProfileForm};
use crate::diagnosis::report_schema::{CandidateSpec, DiagnosisReport, Settings};
use crate::diagnosis::DiagnosisError;

mod analytic;
mod fits;
mod next_test;
mod power;
mod slip;

use analytic::{synth, ANALYTIC};

fn settings() -> Settings {
    Settings {
        candidates: vec![
            CandidateSpec::Name(Effect::Adhesion),
            CandidateSpec::Name(Effect::WheelFriction),
        ],
        evaluations: 16,
        ..Settings::default()
    }
}

fn adhesion(t: f64) -> Option<crate::diagnosis::synth::TruthEffect> {
    analytic::truth(Effect::Adhesion, "tension_ratio", t, ProfileForm::Linear)
}

#[test]
fn blind_adhesion_is_named_and_the_withheld_gap_shrinks_by_half() {
    let data = synth(adhesion(0.6));
    let r = diagnose(&data, &settings(), &ANALYTIC, &|_| {}, &|| false).unwrap();
    assert_eq!(
        r.verdict.effect,
        Some(Effect::Adhesion),
        "{}",
        r.verdict.reason
    );
    assert!(r.verdict.shrink >= 0.5, "{:?}", r.verdict);
    // the optimiser's final step is 1/64 of the bounds
    assert!(
        (r.verdict.params["tension_ratio"] - 0.6).abs() < 0.05,
        "{:?}",
        r.verdict
    );
    assert_eq!(r.candidates[0].effect, Effect::Adhesion);
    assert!(r.verdict.pattern.as_ref().unwrap().matches);
    // the test, the interval and the resolution of every candidate, in the report and its page
    let c = &r.candidates[0];
    assert!(c.lr.as_ref().unwrap().significant);
    let iv = &c.intervals[0];
    assert!(iv.lower <= 0.6 && 0.6 <= iv.upper, "{iv:?}");
    assert!(c.resolution.as_ref().unwrap().min_detectable.unwrap() < 0.1);
    let html = crate::artefacts::diagnosis::html(&r, &[]);
    assert!(
        html.contains("<th>Holm p</th>") && html.contains("±0.0"),
        "{html}"
    );
    // report.json reads back, failed values and all
    let json = serde_json::to_string(&r).unwrap();
    let back: DiagnosisReport = serde_json::from_str(&json).unwrap();
    assert_eq!(back.verdict.effect, r.verdict.effect);
    // progress counts every planned simulation at most once: the baseline, two candidates' fits
    // and withheld runs, and the next tests (two models at pulls 10 and 22 N, two seeds each)
    assert_eq!(r.next_tests.points, 2);
    assert!(r.simulations <= 2 * (4 + 2 * (16 * 2 + 2)) + 2 * 2 * 2);
}

#[test]
fn control_without_an_effect_finds_none() {
    let data = synth(None);
    let r = diagnose(&data, &settings(), &ANALYTIC, &|_| {}, &|| false).unwrap();
    assert_eq!(r.verdict.effect, None, "{}", r.verdict.reason);
    assert!(r.verdict.reason.starts_with("no unmodelled effect found"));
    assert!(
        r.baseline_gap <= r.noise_gap,
        "{} {}",
        r.baseline_gap,
        r.noise_gap
    );
}

#[test]
fn a_candidate_that_only_helps_the_calibration_points_is_overfitting() {
    // slip raised by 0.1 at the calibration pulls only: a constant wheel-friction shift fits
    // them and then misses the withheld extremes
    let mut data = synth(None);
    for p in &mut data.points {
        if p.pull_n == Some(8.0) || p.pull_n == Some(12.0) {
            p.measured_slip_mut().unwrap().value += 0.1;
        }
    }
    let s = Settings {
        candidates: vec![CandidateSpec::Name(Effect::WheelFriction)],
        ..settings()
    };
    let r = diagnose(&data, &s, &ANALYTIC, &|_| {}, &|| false).unwrap();
    assert_eq!(r.verdict.effect, None, "{}", r.verdict.reason);
    assert_eq!(
        r.candidates[0].status, "overfitting",
        "{:?}",
        r.candidates[0]
    );
    assert!(r.candidates[0].gap_calibration < r.baseline_gap_calibration);
}

#[test]
fn cancellation_stops_the_diagnosis() {
    let data = synth(adhesion(0.6));
    let e = diagnose(&data, &settings(), &ANALYTIC, &|_| {}, &|| true).unwrap_err();
    assert!(matches!(e, DiagnosisError::Cancelled));
}
