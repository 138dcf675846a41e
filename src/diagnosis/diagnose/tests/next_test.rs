//! The next test to run ([`crate::diagnosis::diagnose::next_test`]) on the analytic stand-in:
//! the top next test lies where two candidates differ, measured points are never proposed, z
//! follows its formula, and `next_tests: 0` runs nothing more.

use std::sync::Mutex;

use nalgebra::DVector;
use serde_json::json;

use super::super::diagnose;
use super::analytic::{params, synth, ANALYTIC};
use super::{adhesion, settings};
use crate::diagnosis::data::{PointMode, Split};
use crate::diagnosis::diagnose::baseline::simulate_baseline;
use crate::diagnosis::diagnose::next_test::grid::{feasible, space_filling, RigPoint, TOLERANCE};
use crate::diagnosis::diagnose::next_test::{
    measures, prediction, propose, repeats, separation, Pair,
};
use crate::diagnosis::diagnose::plan::{point_scenarios, Plan};
use crate::diagnosis::diagnose::Model;
use crate::diagnosis::effects::{Effect, ProfileForm};
use crate::diagnosis::gap::Observable;
use crate::diagnosis::observe::{SimObservables, Simulator};
use crate::diagnosis::report_schema::{CandidateSpec, DiagnosisReport, Settings};
use crate::diagnosis::synth::{synthesize, Observe, SynthPoint, SynthSpec};
use crate::diagnosis::{DiagnosisError, MeasuredData};
use crate::wheel::spec::{Mode, Scenario};

/// The stand-in with adhesion (t) and rolling resistance (μr) given the same signature in slip
/// mode, drawbar pull +2t or +4μr and sinkage −0.004t or −0.008μr (t = 0.5 and μr = 0.25 are
/// alike) and the torque of neither, except a drawbar pull t·(s − 0.3)⁺·(W − 40 N)⁺ that adhesion alone adds at high slip
/// s and high load W.
pub(super) struct Corner;

impl Simulator for Corner {
    fn simulate(
        &self,
        sc: &Scenario,
        cancelled: &(dyn Fn() -> bool + Sync),
    ) -> Result<SimObservables, DiagnosisError> {
        let mut o = ANALYTIC.simulate(sc, cancelled)?;
        let (t, _, mu_r) = params(sc);
        if sc.wheel.mode == Mode::Slip {
            let (s, w) = (sc.wheel.slip, sc.wheel.vertical_load_n);
            // the stand-in's own adhesion term, 16·s·t, replaced
            o.drawbar_pull_n +=
                -16.0 * s * t + 2.0 * t + 4.0 * mu_r + t * (s - 0.3).max(0.0) * (w - 40.0).max(0.0);
            // the stand-in's −0.006t − 0.008μr made −0.004t − 0.008μr
            o.sinkage_m += 0.002 * t;
            // and its torque 1 + 6·s·(1 + 0.5t) left without adhesion's part
            o.torque_nm -= 3.0 * s * t;
        }
        Ok(o)
    }
}

/// Slip-mode data on the type-1 lug, drawbar pull and sinkage observed: slips 0.1, 0.2, 0.3 and
/// 0.5 at 30 and 40 N, and 0.1 only at 50 N.
fn corner_data() -> MeasuredData {
    let mut points = Vec::new();
    for (load, slips) in [
        (30.0, &[0.1, 0.2, 0.3, 0.5][..]),
        (40.0, &[0.1, 0.2, 0.3, 0.5][..]),
        (50.0, &[0.1][..]),
    ] {
        for &s in slips {
            points.push(synth_point(PointMode::Slip, "type-1", load, s));
        }
    }
    synth_data(points, false)
}

pub(super) fn synth_point(mode: PointMode, lug: &str, load: f64, control: f64) -> SynthPoint {
    SynthPoint {
        id: String::new(),
        mode,
        lug: Some(json!(lug)),
        vertical_load_n: load,
        pull_n: (mode == PointMode::Pull).then_some(control),
        slip: (mode == PointMode::Slip).then_some(control),
        conditions: None,
    }
}

fn synth_data(points: Vec<SynthPoint>, slip: bool) -> MeasuredData {
    let spec = SynthSpec {
        schema: crate::diagnosis::synth::SYNTH_SCHEMA.into(),
        description: String::new(),
        baseline: json!({"preset": "quick-standard", "soil": {"contact": {"law": "conventional"}}}),
        truth: Vec::new(),
        points,
        observe: Observe {
            slip,
            sinkage: true,
            drawbar_pull: true,
            torque: false,
            lug_force_angles_deg: vec![],
            rut_x_m: vec![],
        },
        noise: Default::default(),
        seed: 3,
        bed_seed: 1001,
        split: Split::PullExtremes,
        repeats: 1,
    };
    synthesize(&spec, &ANALYTIC, &|_| {}, &|| false).unwrap().0
}

#[test]
fn the_top_next_test_lies_where_the_two_candidates_differ_at_high_slip_and_high_load() {
    let data = corner_data();
    let settings = Settings {
        next_test_points: 48,
        ..Settings::default()
    };
    let plan = Plan::new(&data).unwrap();
    let mut runner = plan.runner(
        &settings,
        point_scenarios(&data).unwrap(),
        &Corner,
        &|_| {},
        &|| false,
    );
    let scatter = simulate_baseline(&runner, &plan).unwrap().prelim;
    let pair = Pair {
        names: ["adhesion".into(), "rolling_resistance".into()],
        models: [
            Model::with(
                Effect::Adhesion,
                DVector::from_vec(vec![0.5]),
                ProfileForm::Linear,
            ),
            Model::with(
                Effect::RollingResistance,
                DVector::from_vec(vec![0.25]),
                ProfileForm::Linear,
            ),
        ],
    };
    let before = runner.simulations();
    let nt = propose(&mut runner, &data, &plan, &settings, &pair, &scatter).unwrap();
    // the grid: 2 lugs (type-1 and the smooth wheel a slip rig adds) × loads 30, 40, 50 N × slips
    // 0.1, 0.3, 0.5, 0.7, less the 7 measured; each simulated for both models on 2 seeds
    assert_eq!(nt.points, 24 - 7, "{nt:?}");
    assert_eq!(runner.simulations() - before, 2 * 17 * 2);
    assert_eq!(nt.rows.len(), 5);
    // the corner: slip 0.7 at 50 N, where adhesion adds 0.5·0.4·10 = 2 N of drawbar pull, on
    // either lug, then slip 0.5 at 50 N (1 N)
    for (row, slip) in nt.rows.iter().zip([0.7, 0.7, 0.5, 0.5]) {
        assert_eq!(row.mode, "slip");
        assert_eq!(row.observable, "drawbar_pull");
        assert_eq!(
            (row.slip, row.vertical_load_n),
            (Some(slip), 50.0),
            "{row:?}"
        );
    }
    let top = &nt.rows[0];
    assert!(
        (top.a.mean - top.b.mean - 2.0).abs() < 1e-9,
        "{} {}",
        top.a.mean,
        top.b.mean
    );
    // σ_meas the data's drawbar-pull σ (0.3 N): z about 2/0.3
    assert_eq!(top.sigma_meas, 0.3);
    assert!(top.z > 6.0 && top.z < 2.0 / 0.3, "{}", top.z);
    assert_eq!(top.repeats, Some(1));
    assert!(
        top.a.lower < top.a.mean && top.a.mean < top.a.upper && top.a.n == 2,
        "{:?}",
        top.a
    );
    assert!(
        nt.summary.starts_with(
            "To tell adhesion from rolling_resistance, measure drawbar_pull at slip 0.7, 50 N"
        ),
        "{}",
        nt.summary
    );
    // the rows after the corner's: the models agree (common random numbers: exactly)
    assert!(nt.rows[4].z < 1e-6, "{:?}", nt.rows[4]);
}

fn is_measured(data: &MeasuredData, p: &RigPoint) -> bool {
    let max_load = data
        .points
        .iter()
        .map(|q| q.vertical_load_n)
        .fold(0.0, f64::max);
    data.points.iter().any(|q| {
        q.mode == p.mode
            && q.lug_name(&data.baseline) == p.lug
            && (q.vertical_load_n - p.vertical_load_n).abs() <= TOLERANCE * max_load
            && (q.control_value() - p.control).abs() <= TOLERANCE * p.control.max(1e-9)
    })
}

#[test]
fn points_already_measured_are_not_proposed() {
    // pulls 4, 8, 12, 16 N at 40 N: min 4, mid 10, max 16 and one step (6 N) beyond, 22 N
    let pull = synth(None);
    let g = feasible(&pull);
    let got: Vec<(PointMode, &str, f64, f64)> = g
        .iter()
        .map(|p| (p.mode, p.lug.as_str(), p.vertical_load_n, p.control))
        .collect();
    assert_eq!(
        got,
        vec![
            (PointMode::Pull, "type-1", 40.0, 10.0),
            (PointMode::Pull, "type-1", 40.0, 22.0)
        ]
    );
    // a smooth/lugged slip pair at 0.1, 0.2, 0.3, 0.5: only slip 0.7 on each is new
    let mut points = Vec::new();
    for lug in ["type-1", "none"] {
        for s in [0.1, 0.2, 0.3, 0.5] {
            points.push(synth_point(PointMode::Slip, lug, 40.0, s));
        }
    }
    let pair = synth_data(points, false);
    let g = feasible(&pair);
    let got: Vec<(&str, f64)> = g.iter().map(|p| (p.lug.as_str(), p.control)).collect();
    assert_eq!(got, vec![("type-1", 0.7), ("none", 0.7)]);
    // three loads and a slip beyond the schema's 0.95 clipped to it; nothing measured proposed,
    // and a space-filling subset of 5 keeps the farthest corner
    let corner = corner_data();
    let g = feasible(&corner);
    assert_eq!(g.len(), 17);
    assert!(g.iter().all(|p| !is_measured(&corner, p)));
    let sub = space_filling(&corner, g.clone(), 5);
    assert_eq!(sub.len(), 5);
    assert!(sub.iter().all(|p| g.contains(p)));
    assert!(
        sub.iter()
            .any(|p| p.lug == "none" && p.vertical_load_n == 50.0 && p.control == 0.7),
        "{sub:?}"
    );
    let mut high = corner_data();
    for p in &mut high.points {
        if let Some(crate::diagnosis::data::SlipValue::Prescribed(s)) = &mut p.slip {
            *s = (*s + 0.4).min(0.9);
        }
    }
    assert!(feasible(&high).iter().all(|p| p.control <= 0.95));
    assert!(feasible(&high).iter().any(|p| p.control == 0.95));
}

#[test]
fn z_and_the_repeats_follow_their_formulas_on_a_hand_built_case() {
    // A over two seeds 10.0, 10.2; B 9.0, 9.4; the diagnosis's pooled sd 0.1 on 8 dof
    let a = prediction(&[10.0, 10.2], 0.1, 8);
    let b = prediction(&[9.0, 9.4], 0.1, 8);
    // s_A² = (0.02 + 8·0.01)/9, s_B² = (0.08 + 8·0.01)/9
    assert!((a.sd.powi(2) - 0.1 / 9.0).abs() < 1e-12, "{a:?}");
    assert!((b.sd.powi(2) - 0.16 / 9.0).abs() < 1e-12, "{b:?}");
    // 95 % interval of the mean: t(9, 0.975) = 2.262157
    assert!((a.upper - a.mean - 2.262157 * a.sd / 2f64.sqrt()).abs() < 1e-6);
    // z = 0.9 / sqrt(0.3² + (0.1/9)/2 + (0.16/9)/2)
    let z = separation(&a, &b, 0.3, 0.0);
    let want = 0.9 / (0.09f64 + 0.26 / 18.0).sqrt();
    assert!(
        (z - want).abs() < 1e-12 && (z - 2.784837).abs() < 1e-6,
        "{z}"
    );
    // with the bed's 0.1 one test adds: 0.9 / sqrt(0.09 + 0.01 + 0.26/18)
    let zb = separation(&a, &b, 0.3, 0.1);
    assert!((zb - 0.9 / (0.1f64 + 0.26 / 18.0).sqrt()).abs() < 1e-12);
    // ((1.959964 + 0.841621)/2.7848)² = 1.012: 2 tests; z ≥ 2.8016 needs one; none if equal
    assert_eq!(repeats(z), Some(2));
    assert_eq!(repeats(2.81), Some(1));
    assert_eq!(repeats(0.5), Some(32));
    assert_eq!(repeats(0.0), None);
    // σ_meas: the median of the data's σ of the observable at points of the mode (0.2, 0.4, 0.3)
    let mut data = synth(None);
    data.points.truncate(3);
    data.split = Split::Explicit {
        withheld: vec![data.points[2].id.clone()],
    };
    for (p, s) in data.points.iter_mut().zip([0.2, 0.4, 0.3]) {
        p.measured_slip_mut().unwrap().sigma = Some(s);
    }
    let plan = Plan::new(&data).unwrap();
    let slip = measures(&data, &plan, PointMode::Pull)
        .into_iter()
        .find(|m| m.observable == Observable::Slip)
        .unwrap();
    assert_eq!(slip.sigma_meas, 0.3);
    // the torque the data lack: the data set's default uncertainty, 0.1 N·m; the lug forces at
    // the data's 7 angles, horizontal and vertical
    let all = measures(&data, &plan, PointMode::Pull);
    assert_eq!(all[2].observable, Observable::Torque);
    assert_eq!(all[2].sigma_meas, 0.1);
    assert_eq!(all.len(), 3 + 2 * 7);
    // a slip rig measures the drawbar pull there (default σ 0.3 N), not the slip
    let slip_mode = measures(&data, &plan, PointMode::Slip);
    assert_eq!(
        (slip_mode[0].observable, slip_mode[0].sigma_meas),
        (Observable::DrawbarPull, 0.3)
    );
    assert!(slip_mode.iter().all(|m| m.observable != Observable::Slip));
}

/// Counts the simulations and records each one's (pull, load).
struct Counting(Mutex<Vec<(f64, f64)>>);

impl Simulator for Counting {
    fn simulate(
        &self,
        sc: &Scenario,
        cancelled: &(dyn Fn() -> bool + Sync),
    ) -> Result<SimObservables, DiagnosisError> {
        self.0
            .lock()
            .unwrap()
            .push((sc.wheel.pull_n, sc.wheel.vertical_load_n));
        ANALYTIC.simulate(sc, cancelled)
    }
}

#[test]
fn next_tests_zero_runs_no_extra_simulations_and_one_candidate_is_set_against_the_baseline() {
    let data = synth(adhesion(0.6));
    let run = |s: &Settings| {
        let sim = Counting(Mutex::new(Vec::new()));
        let r = diagnose(&data, s, &sim, &|_| {}, &|| false).unwrap();
        (r, sim.0.into_inner().unwrap())
    };
    let off = Settings {
        next_tests: 0,
        ..settings()
    };
    let (r_off, calls_off) = run(&off);
    assert!(r_off.next_tests.rows.is_empty() && r_off.next_tests.points == 0);
    assert!(r_off.next_tests.note.contains("switched off"));
    assert_eq!(calls_off.len(), r_off.simulations);
    // every simulation at a measured pull (4, 8, 12, 16 N)
    assert!(calls_off
        .iter()
        .all(|&(pull, load)| load == 40.0 && data.points.iter().any(|p| p.pull_n == Some(pull))));
    let (r_on, calls_on) = run(&settings());
    assert_eq!(calls_on.len(), r_on.simulations);
    // the same diagnosis plus two models × 2 points (10 and 22 N) × 2 seeds
    let fits = |r: &DiagnosisReport| {
        r.candidates
            .iter()
            .map(|c| (c.effect, c.params.clone(), c.score))
            .collect::<Vec<_>>()
    };
    assert_eq!(fits(&r_on), fits(&r_off));
    assert_eq!(r_on.next_tests.points, 2);
    assert_eq!(r_on.simulations - r_off.simulations, 2 * 2 * 2);
    assert_eq!(
        calls_on
            .iter()
            .filter(|c| c.0 == 10.0 || c.0 == 22.0)
            .count(),
        8
    );
    assert_eq!(r_on.next_tests.candidates, ["adhesion", "wheel_friction"]);
    assert!(!r_on.next_tests.rows.is_empty() && r_on.next_tests.rows.len() <= 5);
    assert!(r_on.next_tests.rows.windows(2).all(|w| w[0].z >= w[1].z));
    // the report page and the CLI say it in a sentence, then the table
    let html = crate::artefacts::diagnosis::html(&r_on, &[]);
    assert!(
        html.contains("<h2>The next test to run</h2>")
            && html.contains("To tell adhesion from wheel_friction, measure "),
        "{html}"
    );
    let lines = crate::artefacts::diagnosis::next_test_lines(&r_on.next_tests);
    assert!(lines[0].starts_with("next tests: To tell adhesion from wheel_friction"));
    assert_eq!(lines.len(), 1 + r_on.next_tests.rows.len());
    let off_html = crate::artefacts::diagnosis::html(&r_off, &[]);
    assert!(off_html.contains("No next test: switched off (settings.next_tests = 0)."));
    // one candidate: set against the baseline
    let one = Settings {
        candidates: vec![CandidateSpec::Name(Effect::Adhesion)],
        ..settings()
    };
    let (r1, _) = run(&one);
    assert_eq!(r1.next_tests.candidates, ["adhesion", "baseline"]);
    // adhesion 0.6 against none: slip 0.03·pull·0.36 apart, at 22 N 0.24 against σ 0.02
    assert_eq!(
        (
            r1.next_tests.rows[0].observable.as_str(),
            r1.next_tests.rows[0].pull_n
        ),
        ("slip", Some(22.0))
    );
    // a report made before the next tests reads back with none
    let mut v = serde_json::to_value(&r_on).unwrap();
    v.as_object_mut().unwrap().remove("next_tests");
    let old: DiagnosisReport = serde_json::from_value(v).unwrap();
    assert!(old.next_tests.rows.is_empty() && old.next_tests.candidates.is_empty());
}

#[test]
fn next_test_settings_are_checked_by_field() {
    for (s, field) in [
        (
            Settings {
                next_tests: 51,
                ..Settings::default()
            },
            "settings.next_tests",
        ),
        (
            Settings {
                next_test_points: 0,
                ..Settings::default()
            },
            "settings.next_test_points",
        ),
        (
            Settings {
                next_test_points: 49,
                ..Settings::default()
            },
            "settings.next_test_points",
        ),
    ] {
        assert_eq!(s.validate().unwrap_err().field().as_deref(), Some(field));
    }
    let off = Settings {
        next_tests: 0,
        ..Settings::default()
    };
    assert!(off.validate().is_ok());
}
