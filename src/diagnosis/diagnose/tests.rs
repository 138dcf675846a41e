//! The diagnosis on an analytic stand-in for the DEM, whose effects have known signatures.
//!
//! Pull mode (pull P): adhesion (tension ratio t) lowers slip in proportion to the pull and
//! sinkage by a constant, wheel friction μ shifts slip by a constant; slip carries a seed-dependent
//! scatter of ±0.005.
//!
//! Slip mode (prescribed slip s), a drawbar-pull law DP = 20·s·(1 + 0.8·t) − 2 + 5·(μ − 0.52) N
//! (adhesion steepens the pull-slip curve, wheel friction shifts it), a drive torque
//! T = 1 + 6·s·(1 + 0.5·t) N·m and a sinkage 0.002 + 0.02·s − 0.006·t m, with scatters of
//! ±0.05 N, ±0.02 N·m and ±0.2 mm.
use super::diagnose;
use crate::dem::ContactLaw;
use crate::diagnosis::data::{PointMode, Split};
use crate::diagnosis::effects::{Effect, ProfileForm};
use crate::diagnosis::observe::{SimObservables, Simulator};
use crate::diagnosis::report_schema::{CandidateSpec, DiagnosisReport, Settings};
use crate::diagnosis::synth::Observe;
use crate::diagnosis::synth::{synthesize, SynthPoint, SynthSpec, TruthEffect};
use crate::diagnosis::{DiagnosisError, MeasuredData};
use crate::wheel::measure::LugForceBin;
use crate::wheel::spec::{Mode, Scenario};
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
        let (slip, sinkage, drawbar_pull_n, torque_nm) = match sc.wheel.mode {
            Mode::Pull => (
                0.03 * pull * (1.0 - 0.6 * t) + 0.2 * (mu - 0.52) + 0.005 * jitter(seed, 1),
                0.002 + 0.001 * pull - 0.006 * t + 0.0002 * jitter(seed, 2),
                pull,
                1.0 + 0.2 * pull + 0.02 * jitter(seed, 4),
            ),
            Mode::Slip => {
                let s = sc.wheel.slip;
                (
                    s,
                    0.002 + 0.02 * s - 0.006 * t + 0.0002 * jitter(seed, 2),
                    20.0 * s * (1.0 + 0.8 * t) - 2.0 + 5.0 * (mu - 0.52) + 0.05 * jitter(seed, 3),
                    1.0 + 6.0 * s * (1.0 + 0.5 * t) + 0.02 * jitter(seed, 4),
                )
            }
        };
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
            drawbar_pull_n,
            torque_nm,
            lug_forces,
            rut_x_m: vec![],
            rut_depth_m: vec![],
        })
    }
}

fn synth(truth: Option<TruthEffect>) -> MeasuredData {
    let points = [4.0, 8.0, 12.0, 16.0]
        .iter()
        .map(|&pull| SynthPoint {
            id: String::new(),
            mode: PointMode::Pull,
            lug: None,
            vertical_load_n: 40.0,
            pull_n: Some(pull),
            slip: None,
            conditions: None,
        })
        .collect();
    synth_points(truth, points, Default::default())
}

/// A slip-controlled testbed: slips 0.1, 0.2, 0.3 and 0.5 on a lugged and a smooth wheel,
/// measuring drawbar pull and sinkage only.
fn synth_slip(truth: Option<TruthEffect>) -> MeasuredData {
    let mut points = Vec::new();
    for lug in ["type-1", "none"] {
        for s in [0.1, 0.2, 0.3, 0.5] {
            points.push(SynthPoint {
                id: String::new(),
                mode: PointMode::Slip,
                lug: Some(json!(lug)),
                vertical_load_n: 40.0,
                pull_n: None,
                slip: Some(s),
                conditions: None,
            });
        }
    }
    let observe = Observe {
        slip: false,
        sinkage: true,
        drawbar_pull: true,
        torque: false,
        lug_force_angles_deg: vec![],
        rut_x_m: vec![],
    };
    synth_points(truth, points, observe)
}

fn synth_points(
    truth: Option<TruthEffect>,
    points: Vec<SynthPoint>,
    observe: Observe,
) -> MeasuredData {
    let spec = SynthSpec {
        schema: crate::diagnosis::synth::SYNTH_SCHEMA.into(),
        description: String::new(),
        baseline: json!({"preset": "quick-standard", "soil": {"contact": {"law": "conventional"}}}),
        truth,
        points,
        observe,
        noise: Default::default(),
        seed: 3,
        bed_seed: 1001,
        split: Split::PullExtremes,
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
        if p.pull_n == Some(8.0) || p.pull_n == Some(12.0) {
            p.measured_slip_mut().unwrap().value += 0.1;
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

#[test]
fn blind_adhesion_on_slip_controlled_data_is_named_from_drawbar_pull_and_sinkage() {
    let data = synth_slip(adhesion(0.6));
    assert!(data.points.iter().all(|p| p.mode == PointMode::Slip
        && p.measured_slip().is_none()
        && p.drawbar_pull_n.is_some()
        && p.torque_nm.is_none()));
    let r = diagnose(&data, &settings(), &Analytic, &|_| {}, &|| false).unwrap();
    assert_eq!(
        r.verdict.effect,
        Some(Effect::Adhesion),
        "{}",
        r.verdict.reason
    );
    assert!(r.verdict.shrink >= 0.5, "{:?}", r.verdict);
    assert!(
        (r.verdict.params["tension_ratio"] - 0.6).abs() < 0.05,
        "{:?}",
        r.verdict
    );
    // the gap lies in the drawbar pull at high slip, where adhesion steepens the curve
    assert_eq!(
        r.breakdown[0].observable, "drawbar_pull",
        "{:?}",
        r.breakdown
    );
    assert_eq!(r.breakdown[0].range, "high_slip", "{:?}", r.breakdown);
    // the point table carries the mode, the prescribed slip and the smooth wheel's lug
    let p = &r.points[4];
    assert_eq!(
        (p.mode.as_str(), p.slip, p.pull_n),
        ("slip", Some(0.1), None)
    );
    assert_eq!(p.lug, "none");
    assert_eq!(p.split, "withheld");
}

#[test]
fn slip_controlled_control_without_an_effect_finds_none() {
    let data = synth_slip(None);
    let r = diagnose(&data, &settings(), &Analytic, &|_| {}, &|| false).unwrap();
    assert_eq!(r.verdict.effect, None, "{}", r.verdict.reason);
    assert!(
        r.baseline_gap <= r.noise_gap,
        "{} {}",
        r.baseline_gap,
        r.noise_gap
    );
}

#[test]
fn wheel_friction_on_slip_controlled_data_is_told_from_adhesion() {
    // μ 0.72 shifts the drawbar pull by 1 N at every slip and leaves the sinkage alone
    let truth = Some(TruthEffect {
        effect: Effect::WheelFriction,
        params: [("mu".to_string(), 0.72)].into(),
        form: ProfileForm::Linear,
    });
    let data = synth_slip(truth);
    let r = diagnose(&data, &settings(), &Analytic, &|_| {}, &|| false).unwrap();
    assert_eq!(
        r.verdict.effect,
        Some(Effect::WheelFriction),
        "{}",
        r.verdict.reason
    );
    // a constant shift is no steeper curve: adhesion, which also lowers the sinkage, scores worse
    assert_eq!(r.candidates[1].effect, Effect::Adhesion);
    assert!(
        r.candidates[1].score > r.candidates[0].score + 6.0,
        "{:?}",
        r.candidates
    );
    // 16 evaluations of a compass search over [0.05, 1.5] land within 0.1 of the truth
    assert!(
        (r.verdict.params["mu"] - 0.72).abs() < 0.1,
        "{:?}",
        r.verdict
    );
}
