//! A testbed's protocol on a quick bed: the wheel set down before the drive, the measuring window
//! as a travel distance, and the two sinkage definitions.

use lugdem::wheel::run::{run, RunOutput};
use lugdem::wheel::spec::{parse, Scenario};

fn pass(spec: &str) -> RunOutput {
    let scenario: Scenario = parse(spec).unwrap();
    let (settled, _) = scenario.bed_spec().prepare().unwrap();
    run(&scenario, &settled, &mut |_| true).unwrap()
}

#[test]
fn set_down_wheel_sinks_under_its_load_which_the_soil_balances_within_5_percent_and_sinks_further_when_driven(
) {
    let out = pass(
        r#"{"preset": "quick-standard", "run": {"static_s": 0.3, "duration_s": 0.6, "transient_s": 0.2}}"#,
    );
    let r = &out.result;
    let load = r.inputs.wheel.vertical_load_n;
    let static_sinkage = r
        .static_sinkage_m
        .expect("a static phase reports its sinkage");
    let reaction = r.static_vertical_reaction_n.unwrap();
    eprintln!(
        "static sinkage {static_sinkage:.5} m, reaction {reaction:.3} N of {load} N; driven \
         sinkage {:.5} m",
        r.sinkage_m
    );
    // the wheel neither turned nor travelled while set down
    let x0 = r.inputs.wheel.start_x_m;
    for s in r.time_series.iter().filter(|s| s.time_s <= 0.3) {
        assert_eq!(
            s.x_m, x0,
            "no travel in the static phase at t = {}",
            s.time_s
        );
        assert_eq!(s.slip, 0.0);
    }
    assert!(static_sinkage > 0.0, "the wheel sinks under its load");
    // Newton at rest: the soil carries the load (5%)
    assert!(
        (reaction - load).abs() < 0.05 * load,
        "vertical reaction {reaction} N vs load {load} N"
    );
    // slip sinkage: the turning lugs dig the wheel in below its static sinkage (by more than
    // 0.1 mm, well above the step-to-step scatter of the static value)
    assert!(
        r.sinkage_m > static_sinkage + 1e-4,
        "driven {} m vs static {static_sinkage} m",
        r.sinkage_m
    );
    // the window counts from the end of the static phase: 0.3 + 0.2 s to 0.9 s
    assert!(
        (r.steady_window_s[0] - 0.5).abs() < 1e-9,
        "{:?}",
        r.steady_window_s
    );
    assert!((r.steady_window_s[1] - 0.9).abs() < 1e-9);
}

#[test]
fn averaging_starts_when_the_wheel_has_travelled_transient_m_and_both_sinkages_agree_within_a_centimetre(
) {
    let d = 0.03;
    let out = pass(&format!(
        r#"{{"preset": "quick-standard", "run": {{"duration_s": 0.6, "transient_m": {d}}}}}"#
    ));
    let r = &out.result;
    let (x0, dt) = (r.inputs.wheel.start_x_m, r.inputs.run.time_step_s);
    let sample = r.inputs.run.sample_interval_s;
    let from = r.steady_window_s[0];
    // the first averaged step is the first whose centre has travelled d; the first sample that
    // has travelled d is that step or at most one sample interval later
    let first = r
        .time_series
        .iter()
        .find(|s| s.x_m - x0 >= d)
        .expect("the wheel travels 3 cm");
    eprintln!(
        "window from {from:.4} s, first sample past {d} m at {:.4} s",
        first.time_s
    );
    assert!(
        first.time_s >= from + dt - 1e-9,
        "{} < {from}",
        first.time_s
    );
    assert!(first.time_s < from + dt + sample + 1e-9);
    assert!(from > 0.0);
    // the two sinkages measure the same rut from two data a fraction of a disc apart
    let bed = r.sinkage_bed_mean_m.unwrap();
    eprintln!("sinkage local {:.5} m, bed mean {bed:.5} m", r.sinkage_m);
    assert!(r.sinkage_m > 0.0 && bed > 0.0);
    assert!((bed - r.sinkage_m).abs() < 0.01, "{bed} vs {}", r.sinkage_m);
}
