//! The calibration's words and files: the verdict sentence, and what `lugdem calibrate` writes.
//!
//! * `soil.json`: the calibrated soil in full (disc radii, density, kn, contact law, slice), the
//!   form [`crate::soiltest::soil`] reads: any soil test takes it as its `soil`;
//! * `scenario.json`: a wheel scenario on it (its start preset, or `quick-standard`, with the
//!   preset's `soil` overridden field by field by the calibrated discs and the run's time step set
//!   to the soil's stable one); `lugdem run scenario.json` runs it as is;
//! * `calibration.json`: [`super::run::Calibration`]: the verdict, targets against reached with
//!   intervals, the parameters with theirs, every test with its parameters and figures, the
//!   surrogate's convergence;
//! * `calibration.csv`: targets against reached, one row a figure; `tests.csv`: one row a test;
//! * `plots/targets.svg`: each figure reached against its target with both intervals, in units of
//!   the target's half-width (so φ and a density share one axis: the band ±1 is the target's
//!   interval); `plots/convergence.svg`: the least misfit χ² of the tested points by test.

use serde_json::{json, Value};

use crate::render::error_bars::{error_bars_svg, BarGroup, Line};
use crate::render::plot::notice_svg;
use crate::render::ReportError;

use super::fit::Reached;
use super::params::Parameter;
use super::run::Calibration;
use super::spec::CalibrationSpec;
use super::targets::Figure;
use crate::dem::ContactLaw;
use crate::soiltest::soil::Soil;

/// Whether every target is within its interval, and the verdict in words: "calibrated: every
/// target within its interval", or one clause per target that is not (out of reach, naming the
/// extreme reached, where, and what would be needed; or reached outside its interval).
pub fn verdict(targets: &[Reached]) -> (bool, String) {
    let misses: Vec<String> = targets.iter().filter(|r| !r.within).map(miss).collect();
    if misses.is_empty() {
        let all: Vec<String> = targets
            .iter()
            .map(|r| format!("{} {}", r.target.figure.label(), reached(r)))
            .collect();
        (
            true,
            format!(
                "calibrated: every target within its interval ({})",
                all.join("; ")
            ),
        )
    } else {
        (false, misses.join("; "))
    }
}

/// What a user must know besides the targets: when a cohesion target is met through the tension
/// spring (a `modified_*` law with a tension ratio above 0), that the c reached holds at the shear
/// tests' confinement only, since the spring's pull grows with how hard each contact was pressed
/// (static/docs/calibration.md, "At the stresses the soil will carry"); a bed's first centimetre
/// carries ρ·g·z of about 0.2 kPa.
pub fn cautions(spec: &CalibrationSpec, soil: &Soil) -> Vec<String> {
    let cohesion_targeted = spec.targets.iter().any(|t| t.figure == Figure::CohesionPa);
    let adhesive =
        !matches!(soil.contact.law, ContactLaw::Conventional) && soil.contact.tension_ratio > 0.0;
    let sigma = &spec.tests.shear.confining_pa;
    let (lo, hi) = sigma.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &s| {
        (lo.min(s), hi.max(s))
    });
    if !(cohesion_targeted && adhesive && lo.is_finite()) {
        return Vec::new();
    }
    vec![format!(
        "c comes from the tension spring, whose pull grows with how hard the contacts were \
         pressed: it holds at the shear tests' σ₃ of {} to {} kPa, and less remains at lower \
         stresses (a bed's first centimetre carries about 0.2 kPa); test the soil at the \
         stresses it will carry (`lugdem soiltest` with \"soil\": {{\"file\": \"soil.json\"}} and \
         those shear.confining_pa) or calibrate there",
        kpa(lo),
        kpa(hi)
    )]
}

/// A stress in kPa, as few digits as it needs: "0.5", "20".
fn kpa(pa: f64) -> String {
    let k = pa / 1000.0;
    let s = format!("{k:.2}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// "25.1° ± 0.8°".
fn reached(r: &Reached) -> String {
    let f = r.target.figure;
    match r.ci95 {
        Some(h) => format!("{} ± {}", f.show(r.value), f.show(h)),
        None => f.show(r.value),
    }
}

fn miss(r: &Reached) -> String {
    let f = r.target.figure;
    let t = &r.target;
    match &r.reach {
        Some(reach) if reach.out_of_reach => {
            let (word, e) = if t.value > reach.largest.value {
                ("largest", &reach.largest)
            } else {
                ("smallest", &reach.smallest)
            };
            let at: Vec<String> =
                e.at.iter()
                    .map(|(p, v)| format!("{} {}", p.symbol(), p.show(*v)))
                    .collect();
            format!(
                "{} {} is out of reach: the {word} {} reached is {} at {} ({})",
                f.label(),
                f.show(t.value),
                f.label(),
                f.show(e.value),
                at.join(", "),
                reach.needed.join("; ")
            )
        }
        _ if r.consistent => format!(
            "{} reached {}, outside its target {} but not told apart from it ({}): confirm on \
             more beds (`budget.confirm`)",
            f.label(),
            reached(r),
            t.describe().trim_start_matches(f.label()).trim(),
            r.source
        ),
        _ => format!(
            "{} reached {}, outside its target {}: give more tests or narrower bounds",
            f.label(),
            reached(r),
            t.describe().trim_start_matches(f.label()).trim()
        ),
    }
}

/// Every file of a calibration, as (path relative to its directory, content).
pub fn files(c: &Calibration) -> serde_json::Result<Vec<(String, String)>> {
    Ok(vec![
        ("soil.json".into(), serde_json::to_string_pretty(&c.soil)?),
        (
            "scenario.json".into(),
            serde_json::to_string_pretty(&scenario(c))?,
        ),
        ("calibration.json".into(), serde_json::to_string_pretty(c)?),
        ("calibration.csv".into(), targets_csv(c)),
        ("tests.csv".into(), tests_csv(c)),
        ("plots/targets.svg".into(), targets_svg(c)),
        ("plots/convergence.svg".into(), convergence_svg(c)),
    ])
}

/// A wheel scenario on the calibrated soil (module docs).
pub fn scenario(c: &Calibration) -> Value {
    let s = &c.soil;
    json!({
        "preset": c.start.preset.as_deref().unwrap_or("quick-standard"),
        "soil": {"radii_m": s.radii_m, "density_kg_m3": s.density_kg_m3, "kn_n_m": s.kn_n_m,
                 "contact": s.contact, "thickness_m": s.thickness_m,
                 "gravity_m_s2": s.gravity_m_s2, "settle": s.settle},
        "run": {"time_step_s": s.time_step_s(s.contact.wall_damping_ratio())}
    })
}

fn csv_text(rows: Vec<Vec<String>>) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.write_record(&r).expect("writing to memory does not fail");
    }
    String::from_utf8(w.into_inner().expect("in memory")).expect("UTF-8 fields")
}

fn num(v: Option<f64>) -> String {
    v.filter(|v| v.is_finite())
        .map(|v| format!("{v}"))
        .unwrap_or_default()
}

fn targets_csv(c: &Calibration) -> String {
    let mut rows = vec![[
        "figure",
        "target",
        "target_half_width_95",
        "reached",
        "reached_ci95",
        "within",
        "out_of_reach",
        "largest_reached",
        "smallest_reached",
    ]
    .map(String::from)
    .to_vec()];
    for r in &c.targets {
        let reach = r.reach.as_ref();
        rows.push(vec![
            r.target.figure.key().into(),
            num(Some(r.target.value)),
            num(Some(r.target.half_width)),
            num(Some(r.value)),
            num(r.ci95),
            r.within.to_string(),
            reach.is_some_and(|x| x.out_of_reach).to_string(),
            num(reach.map(|x| x.largest.value)),
            num(reach.map(|x| x.smallest.value)),
        ]);
    }
    csv_text(rows)
}

fn tests_csv(c: &Calibration) -> String {
    let params: Vec<Parameter> = c.free.iter().map(|f| f.parameter).collect();
    let figures: Vec<Figure> = c
        .targets
        .iter()
        .map(|r| r.target.figure)
        .filter(|f| *f != Figure::BulkDensityKgM3)
        .collect();
    let mut header = vec!["test".to_string(), "seed".into(), "phase".into()];
    header.extend(params.iter().map(|p| p.key().to_string()));
    header.extend(figures.iter().map(|f| f.key().to_string()));
    header.push("problems".into());
    header.push("untargeted_problems".into());
    let mut rows = vec![header];
    for t in &c.tests {
        let mut row = vec![
            t.index.to_string(),
            t.seed.to_string(),
            serde_json::to_value(t.phase)
                .ok()
                .and_then(|v| v.as_str().map(String::from))
                .unwrap_or_default(),
        ];
        row.extend(
            params
                .iter()
                .map(|p| num(t.parameters.iter().find(|(q, _)| q == p).map(|(_, v)| *v))),
        );
        row.extend(t.figures.iter().map(|f| num(*f)));
        row.push(t.problems.len().to_string());
        row.push(t.untargeted.len().to_string());
        rows.push(row);
    }
    csv_text(rows)
}

fn drawn(title: &str, svg: Result<String, ReportError>) -> String {
    match svg {
        Ok(svg) => svg,
        Err(ReportError::NoData(_)) => notice_svg(title, "no finite data"),
        Err(e) => notice_svg(title, &format!("cannot be drawn: {e}")),
    }
}

fn targets_svg(c: &Calibration) -> String {
    let title = "Reached against target, in target half-widths (the band ±1 is the target's 95 % \
                 interval); x: 1 = first figure of calibration.csv";
    let x = |i: usize| (i + 1) as f64;
    let target = BarGroup {
        name: "target ± its 95 % interval".into(),
        points: (0..c.targets.len())
            .map(|i| (x(i), 0.0, Some(1.0)))
            .collect(),
    };
    let reached = BarGroup {
        name: "reached ± its 95 % interval".into(),
        points: c
            .targets
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let h = r.target.half_width;
                (
                    x(i) + 0.15,
                    (r.value - r.target.value) / h,
                    r.ci95.map(|c| c / h),
                )
            })
            .collect(),
    };
    let band = |y: f64| Line {
        name: String::new(),
        points: vec![(0.5, y), (c.targets.len() as f64 + 0.5, y)],
        colour: None,
        width: 1,
    };
    drawn(
        title,
        error_bars_svg(
            title,
            "figure",
            "(figure − target) / target half-width",
            &[target, reached],
            &[band(-1.0), band(1.0)],
        ),
    )
}

fn convergence_svg(c: &Calibration) -> String {
    let title = "Convergence: the least misfit χ² of the tested points (the surrogates' means, refitted after each test), by test";
    let line = Line {
        name: "least χ² of the tested points, surrogates refitted".into(),
        points: c
            .convergence
            .iter()
            .map(|i| (i.tests as f64, i.best_misfit))
            .collect(),
        colour: Some(0),
        width: 2,
    };
    let points = BarGroup {
        name: "at each choice".into(),
        points: c
            .convergence
            .iter()
            .map(|i| (i.tests as f64, i.best_misfit, None))
            .collect(),
    };
    drawn(
        title,
        error_bars_svg(title, "virtual tests run", "χ²", &[points], &[line]),
    )
}

#[cfg(test)]
mod tests {
    use serde_json::json;

    use super::*;

    fn spec(law: &str, targets: Value) -> CalibrationSpec {
        CalibrationSpec::from_value(json!({
            "soil": {"preset": "quick-standard", "contact": {"law": law, "tension_ratio": 0.3}},
            "targets": targets,
            "free": ["friction_disc"],
            "tests": {"shear": {"confining_pa": [1000, 2000, 5000]}}
        }))
        .unwrap()
    }

    /// The tension spring's pull is kt·(R − d_min), in proportion to the contact's preload: a c
    /// reached through it is stated with the confinement it was reached at.
    #[test]
    fn a_cohesion_reached_through_the_tension_spring_is_stated_with_its_tests_confinement() {
        let s = spec(
            "modified_continuous",
            json!({"cohesion_pa": {"value": 1700, "pm": 500}}),
        );
        let c = cautions(&s, &s.soil);
        assert_eq!(c.len(), 1, "{c:?}");
        assert!(c[0].contains("σ₃ of 1 to 5 kPa"), "{}", c[0]);
    }

    /// Without a cohesion target, or without a tension spring, there is nothing to state.
    #[test]
    fn without_a_cohesion_target_or_a_tension_spring_there_is_no_caution() {
        let phi = json!({"peak_phi_deg": {"value": 30, "pm": 2}});
        let s = spec("modified_continuous", phi);
        assert!(cautions(&s, &s.soil).is_empty());
        let s = spec(
            "conventional",
            json!({"cohesion_pa": {"value": 1700, "pm": 500}}),
        );
        assert!(cautions(&s, &s.soil).is_empty());
    }

    #[test]
    fn a_stress_in_kpa_takes_the_digits_it_needs() {
        assert_eq!(
            (kpa(500.0), kpa(1000.0), kpa(20_000.0), kpa(1250.0)),
            ("0.5".into(), "1".into(), "20".into(), "1.25".into())
        );
    }
}
