//! `lugdem bench --scenario diagnosis`: the blind tests of the diagnosis, in full.
//!
//! For each candidate effect, "measured" data are made by [`synthesize`] from the baseline with that
//! effect switched on (the parameters below), on bed seeds the diagnosis does not use, with
//! measurement noise; then the baseline, which lacks the effect, is diagnosed against all five
//! candidates. A control adds no effect. The cases include weak effects (rolling resistance
//! μr = 0.08, wheel friction 0.3 against the soil's 0.52) besides the strong ones. A case is a
//! **hit** when the verdict names the true effect and the withheld gap is halved or at the noise
//! level (the control: when none is named); each case reports the fitted parameters with their
//! 95 % intervals against the truth, the winner's Holm-adjusted p, and the resolution of the true
//! effect's parameter.
//!
//! The baseline is `quick-standard` with the conventional contact law (no adhesion), uniform soil,
//! no rolling resistance, radii 2.0 and 2.5 mm, and the wheel–soil friction equal to the soil's
//! (0.52). Two rigs:
//! * **pull-controlled**: 40 N load, pulls 4, 8, 12 and 16 N, slip, sinkage, lug forces and the
//!   rut observed; the lowest and highest pulls are withheld;
//! * **slip-controlled** (the carriage sets the slip, as on most single-wheel testbeds): 40 N
//!   load, the lugged wheel at slips 0.1, 0.25 and 0.4 and a smooth wheel (`lug: "none"`) at
//!   0.15 and 0.35; drawbar pull, torque and sinkage observed; the lowest and highest slip (the
//!   lugged wheel's 0.1 and 0.4) are withheld. Its effect strengths differ from the CI slip
//!   test's.
//!
//! Each point is the mean of `repeats` tests. `--cases a,b` runs only the named cases.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Result;
use serde::Serialize;
use serde_json::json;

use crate::diagnosis::data::PointMode;
use crate::diagnosis::effects::ProfileForm;
use crate::diagnosis::synth::{synthesize, SynthPoint, SynthSpec, TruthEffect, SYNTH_SCHEMA};
use crate::diagnosis::{diagnose, Effect, Settings, Simulator};

/// The rig of a blind case.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Rig {
    /// The pull is held, the slip is measured.
    Pull,
    /// The slip is prescribed, the drawbar pull is measured.
    Slip,
}

/// A blind case: the effect in the data (None: a control) and the rig.
#[derive(Debug, Clone, Copy)]
pub struct Case {
    /// The true effect, its parameter and value.
    pub truth: Option<(Effect, &'static str, f64)>,
    /// The rig.
    pub rig: Rig,
}

impl Case {
    /// The case's name: `<effect>-<parameter>-<value>` or `control`, `slip-` first on the slip rig.
    pub fn name(&self) -> String {
        let base = match self.truth {
            Some((e, p, v)) => format!("{}-{p}-{v}", e.name()),
            None => "control".into(),
        };
        match self.rig {
            Rig::Pull => base,
            Rig::Slip => format!("slip-{base}"),
        }
    }
}

/// The blind cases: every candidate effect on the pull rig (rolling resistance and wheel
/// friction also weak), three on the slip rig, and a control on each; in the order they run.
pub fn cases() -> Vec<Case> {
    let pull = |truth| Case {
        truth,
        rig: Rig::Pull,
    };
    let slip = |truth| Case {
        truth,
        rig: Rig::Slip,
    };
    // the weak effects and the slip rig first: they are what this benchmark is for
    vec![
        pull(Some((Effect::RollingResistance, "mu_r", 0.08))),
        pull(Some((Effect::WheelFriction, "mu", 0.3))),
        slip(Some((Effect::Adhesion, "tension_ratio", 0.35))),
        slip(Some((Effect::WheelFriction, "mu", 0.25))),
        slip(Some((Effect::RollingResistance, "mu_r", 0.12))),
        slip(None),
        pull(None),
        pull(Some((Effect::DepthProfile, "ratio", 20.0))),
        pull(Some((Effect::SizeSpread, "ratio", 2.4))),
        pull(Some((Effect::Adhesion, "tension_ratio", 0.5))),
        pull(Some((Effect::RollingResistance, "mu_r", 0.2))),
        pull(Some((Effect::WheelFriction, "mu", 0.1))),
    ]
}

/// The operating points of a rig.
fn rig_points(rig: Rig) -> Vec<SynthPoint> {
    let point =
        |id: String, lug: Option<serde_json::Value>, pull: Option<f64>, slip: Option<f64>| {
            SynthPoint {
                id,
                mode: if slip.is_some() {
                    PointMode::Slip
                } else {
                    PointMode::Pull
                },
                lug,
                vertical_load_n: 40.0,
                pull_n: pull,
                slip,
                conditions: None,
            }
        };
    match rig {
        Rig::Pull => [4.0, 8.0, 12.0, 16.0]
            .iter()
            .map(|&p| point(format!("pull-{p}"), None, Some(p), None))
            .collect(),
        Rig::Slip => {
            let lugged = [0.1, 0.25, 0.4]
                .iter()
                .map(|&s| point(format!("lugged-slip-{s}"), None, None, Some(s)));
            let smooth = [0.15, 0.35].iter().map(|&s| {
                point(
                    format!("smooth-slip-{s}"),
                    Some(json!("none")),
                    None,
                    Some(s),
                )
            });
            lugged.chain(smooth).collect()
        }
    }
}

/// The synthesis spec of one blind case; `noise_seed` varies the noise, `repeats` is the number of
/// tests (beds) averaged per point.
pub fn blind_spec(case: Case, noise_seed: u64, repeats: u32) -> SynthSpec {
    let observe = match case.rig {
        Rig::Pull => crate::diagnosis::synth::Observe {
            rut_x_m: vec![0.2, 0.25, 0.3],
            ..Default::default()
        },
        Rig::Slip => crate::diagnosis::synth::Observe {
            slip: false,
            sinkage: true,
            drawbar_pull: true,
            torque: true,
            lug_force_angles_deg: Vec::new(),
            rut_x_m: Vec::new(),
        },
    };
    SynthSpec {
        schema: SYNTH_SCHEMA.into(),
        description: match case.truth {
            Some((e, _, _)) => format!(
                "blind test ({:?} rig): data made with {}",
                case.rig,
                e.name()
            ),
            None => format!("blind test ({:?} rig): control, no effect added", case.rig),
        },
        baseline: json!({"preset": "quick-standard", "soil": {"contact": {"law": "conventional"}}}),
        truth: case.truth.map(|(effect, name, v)| TruthEffect {
            effect,
            params: [(name.to_string(), v)].into(),
            form: ProfileForm::Linear,
        }),
        points: rig_points(case.rig),
        observe,
        noise: Default::default(),
        seed: noise_seed,
        bed_seed: 1001,
        split: Default::default(),
        repeats,
    }
}

/// One case's line.
#[derive(Debug, Serialize)]
pub struct BlindLine {
    /// The case's name.
    pub case: String,
    /// The rig.
    pub rig: Rig,
    /// The true effect (null: control).
    pub truth: Option<Effect>,
    /// Its parameters.
    pub truth_params: BTreeMap<String, f64>,
    /// The verdict's effect.
    pub found: Option<Effect>,
    /// Named the true effect (the control: none) and the withheld gap halved or at the noise level.
    pub hit: bool,
    /// The true effect's candidate: its fitted parameters, with or without the verdict.
    pub fitted: BTreeMap<String, f64>,
    /// Their 95 % intervals, [lower, upper] by name.
    pub fitted_interval: BTreeMap<String, [f64; 2]>,
    /// The true effect's candidate: its Holm-adjusted p against the baseline.
    pub p_holm: Option<f64>,
    /// The true effect's parameter: the smallest change these data would detect.
    pub resolution: Option<f64>,
    /// Whether the baseline's gap is above the noise level (the old omnibus gate).
    pub gap_exceeds_noise: bool,
    /// Baseline gap (all points).
    pub baseline_gap: f64,
    /// Withheld gap before and after, and the shrink.
    pub gap_withheld_before: f64,
    /// See `gap_withheld_before`.
    pub gap_withheld_after: f64,
    /// 1 − after/before.
    pub shrink: f64,
    /// Candidates by score: effect and withheld gap.
    pub ranking: Vec<(Effect, f64)>,
    /// Wall time of the diagnosis (s).
    pub wall_s: f64,
}

/// Runs every blind case, writing each report under `out/<case>/` and returning the lines.
pub fn run_blind(
    sim: &dyn Simulator,
    settings: &Settings,
    repeats: u32,
    only: &[String],
    out: &Path,
) -> Result<Vec<BlindLine>> {
    let all = cases();
    if let Some(bad) = only.iter().find(|n| !all.iter().any(|c| &c.name() == *n)) {
        let names: Vec<String> = all.iter().map(Case::name).collect();
        anyhow::bail!(
            "--cases: no case `{bad}`; the cases are {}",
            names.join(", ")
        );
    }
    let mut lines = Vec::new();
    for (k, case) in all.into_iter().enumerate() {
        let name = case.name();
        if !only.is_empty() && !only.contains(&name) {
            continue;
        }
        let truth = case.truth;
        let spec = blind_spec(case, 100 + k as u64, repeats);
        let (data, _truth_file) = synthesize(&spec, sim, &|_| {}, &|| false)?;
        let report = diagnose(&data, settings, sim, &|_| {}, &|| false)?;
        crate::artefacts::diagnosis::write_diagnosis(&report, &out.join(&name))?;
        let v = &report.verdict;
        let own = truth.and_then(|t| report.candidates.iter().find(|c| c.effect == t.0));
        let wh_noise = crate::diagnosis::gap::noise_gap(
            report
                .points
                .iter()
                .filter(|p| p.split == "withheld")
                .map(|p| p.observations.len())
                .sum(),
        );
        let named = v.effect == truth.map(|t| t.0);
        let line = BlindLine {
            case: name,
            rig: case.rig,
            truth: truth.map(|t| t.0),
            truth_params: spec.truth.map(|t| t.params).unwrap_or_default(),
            found: v.effect,
            hit: named && (truth.is_none() || v.shrink >= 0.5 || v.gap_withheld_after <= wh_noise),
            fitted: own.map(|c| c.params.clone()).unwrap_or_default(),
            fitted_interval: own
                .map(|c| {
                    c.intervals
                        .iter()
                        .map(|i| (i.parameter.clone(), [i.lower, i.upper]))
                        .collect()
                })
                .unwrap_or_default(),
            p_holm: own.and_then(|c| c.lr.as_ref()).map(|t| t.p_holm),
            resolution: own
                .and_then(|c| c.resolution.as_ref())
                .and_then(|r| r.min_detectable),
            gap_exceeds_noise: v.gap_exceeds_noise,
            baseline_gap: report.baseline_gap,
            gap_withheld_before: v.gap_withheld_before,
            gap_withheld_after: v.gap_withheld_after,
            shrink: v.shrink,
            ranking: report
                .candidates
                .iter()
                .map(|c| (c.effect, c.gap_withheld))
                .collect(),
            wall_s: report.wall_s,
        };
        println!("{}", serde_json::to_string(&line)?);
        lines.push(line);
    }
    Ok(lines)
}
