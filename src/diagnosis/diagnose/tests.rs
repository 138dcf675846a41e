//! The diagnosis on an analytic stand-in for the DEM, whose effects have known signatures:
//! adhesion lowers slip in proportion to the pull and sinkage by a constant, wheel friction
//! shifts slip by a constant, and every run carries a seed-dependent scatter of ±0.005.
use super::diagnose;
use crate::dem::ContactLaw;
use crate::diagnosis::effects::{Effect, ProfileForm};
use crate::diagnosis::observe::{SimObservables, Simulator};
use crate::diagnosis::report_schema::{CandidateSpec, DiagnosisReport, Settings};
use crate::diagnosis::synth::{synthesize, SynthPoint, SynthSpec, TruthEffect};
use crate::diagnosis::{DiagnosisError, MeasuredData};
use crate::wheel::measure::LugForceBin;
use crate::wheel::spec::Scenario;
use serde_json::json;

struct Analytic;

/// A deterministic scatter in [−1, 1] from the seed.
fn jitter(seed: u64, salt: u64) -> f64 {
    let h = (seed ^ salt).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 11;
    (h as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

impl Simulator for Analytic {
    fn simulate(
        &self,
        sc: &Scenario,
        _: &(dyn Fn() -> bool + Sync),
    ) -> Result<SimObservables, DiagnosisError> {
        let pull = sc.wheel.pull_n;
        let t = match sc.soil.contact.law {
            ContactLaw::ModifiedContinuous => sc.soil.contact.tension_ratio,
            _ => 0.0,
        };
        let mu = sc.wheel.friction;
        let seed = sc.run.seed;
        let slip = 0.03 * pull * (1.0 - 0.6 * t) + 0.2 * (mu - 0.52) + 0.005 * jitter(seed, 1);
        let sinkage = 0.002 + 0.001 * pull - 0.006 * t + 0.0002 * jitter(seed, 2);
        let lug_forces = (0..90)
            .map(|b| {
                let a = -89.0 + 2.0 * b as f64;
                LugForceBin {
                    angle_deg: a,
                    radial_n: 0.0,
                    tangential_n: 0.0,
                    horizontal_n: 0.1 * pull * (1.0 + t) * (-(a / 30.0).powi(2)).exp(),
                    vertical_n: 2.0 * (-(a / 30.0).powi(2)).exp(),
                    thrust_n: 0.0,
                    rolling_resistance_n: 0.0,
                    samples: 10,
                }
            })
            .collect();
        Ok(SimObservables {
            slip,
            sinkage_m: sinkage,
            lug_forces,
            rut_x_m: vec![],
            rut_depth_m: vec![],
        })
    }
}

fn synth(truth: Option<TruthEffect>) -> MeasuredData {
    let spec = SynthSpec {
        schema: crate::diagnosis::synth::SYNTH_SCHEMA.into(),
        description: String::new(),
        baseline: json!({"preset": "quick-standard", "soil": {"contact": {"law": "conventional"}}}),
        truth,
        points: [4.0, 8.0, 12.0, 16.0]
            .iter()
            .map(|&pull| SynthPoint {
                id: String::new(),
                lug: None,
                vertical_load_n: 40.0,
                pull_n: pull,
                conditions: None,
            })
            .collect(),
        observe: Default::default(),
        noise: Default::default(),
        seed: 3,
        bed_seed: 1001,
        split: Default::default(),
        repeats: 1,
    };
    synthesize(&spec, &Analytic, &|_| {}, &|| false).unwrap().0
}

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

fn adhesion(t: f64) -> Option<TruthEffect> {
    Some(TruthEffect {
        effect: Effect::Adhesion,
        params: [("tension_ratio".to_string(), t)].into(),
        form: ProfileForm::Linear,
    })
}

#[test]
fn blind_adhesion_is_named_and_the_withheld_gap_shrinks_by_half() {
    let data = synth(adhesion(0.6));
    let r = diagnose(&data, &settings(), &Analytic, &|_| {}, &|| false).unwrap();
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
    // report.json reads back, failed values and all
    let json = serde_json::to_string(&r).unwrap();
    let back: DiagnosisReport = serde_json::from_str(&json).unwrap();
    assert_eq!(back.verdict.effect, r.verdict.effect);
    // progress counts every planned simulation at most once
    assert!(r.simulations <= 2 * (4 + 2 * (16 * 2 + 2)));
}

#[test]
fn control_without_an_effect_finds_none() {
    let data = synth(None);
    let r = diagnose(&data, &settings(), &Analytic, &|_| {}, &|| false).unwrap();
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
        if p.pull_n == 8.0 || p.pull_n == 12.0 {
            p.slip.as_mut().unwrap().value += 0.1;
        }
    }
    let s = Settings {
        candidates: vec![CandidateSpec::Name(Effect::WheelFriction)],
        ..settings()
    };
    let r = diagnose(&data, &s, &Analytic, &|_| {}, &|| false).unwrap();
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
    let e = diagnose(&data, &settings(), &Analytic, &|_| {}, &|| true).unwrap_err();
    assert!(matches!(e, DiagnosisError::Cancelled));
}
