//! The lugged wheel on quick beds: the seed's qualitative findings and the force bookkeeping.

use lugdem::dem::ContactLaw;
use lugdem::wheel::run::{run, RunOutput};
use lugdem::wheel::spec::{parse, Scenario};

fn pass(spec: &str) -> RunOutput {
    let scenario: Scenario = parse(spec).unwrap();
    let (settled, _) = scenario.bed_spec().prepare().unwrap();
    run(&scenario, &settled, &mut |_| true).unwrap()
}

/// Mean displacement of the discs that started within `depth_m` of the surface, in
/// `[x0, x1]` of the initial positions.
fn surface_displacement(out: &RunOutput, x0: f64, x1: f64, depth_m: f64) -> f64 {
    let top = out
        .initial
        .discs
        .iter()
        .map(|d| d.y + d.r)
        .fold(0.0, f64::max);
    let (mut sum, mut n) = (0.0, 0);
    for (d0, d) in out.initial.discs.iter().zip(&out.last.discs) {
        if d0.x >= x0 && d0.x <= x1 && d0.y + d0.r > top - depth_m {
            sum += (d.x - d0.x).hypot(d.y - d0.y);
            n += 1;
        }
    }
    sum / n as f64
}

#[test]
fn fig4_conventional_law_moves_surface_discs_ahead_of_the_wheel_more_than_the_modified_law() {
    let mut disp = Vec::new();
    for law in [ContactLaw::Conventional, ContactLaw::ModifiedContinuous] {
        let law = serde_json::to_string(&law).unwrap();
        let out = pass(&format!(
            r#"{{"preset": "quick-preliminary", "soil": {{"contact": {{"law": {law}}}}}}}"#
        ));
        let x_end = out.last.wheel_centre_m[0];
        let ahead = surface_displacement(&out, x_end + 0.05, x_end + 0.15, 0.01);
        eprintln!(
            "{law}: ahead {ahead:.5} m, slip {:.3}, sinkage {:.4}",
            out.result.slip, out.result.sinkage_m
        );
        disp.push(ahead);
    }
    assert!(
        disp[0] > 2.0 * disp[1],
        "conventional {} m vs modified {} m",
        disp[0],
        disp[1]
    );
}

/// Area (m²) of holes under the surface in `[x0, x1]`: points of a 1 mm grid, below the local
/// surface (the highest disc top within 4 mm) and at least 5 mm above the floor, that lie more than
/// 1 mm outside every disc. Ordinary pores between touching discs are smaller than that; a lug hole
/// is not.
fn hole_area(out: &RunOutput, x0: f64, x1: f64) -> f64 {
    let discs = &out.last.discs;
    let h = 1e-3;
    let mut area = 0.0;
    let mut x = x0;
    while x < x1 {
        let surface = discs
            .iter()
            .filter(|d| (d.x - x).abs() < 4e-3)
            .map(|d| d.y + d.r)
            .fold(0.0, f64::max);
        let mut y = 5e-3;
        while y < surface - 2e-3 {
            let covered = discs.iter().any(|d| (d.x - x).hypot(d.y - y) < d.r + 1e-3);
            if !covered {
                area += h * h;
            }
            y += h;
        }
        x += h;
    }
    area
}

#[test]
fn fig4_lug_holes_remain_in_the_rut_under_the_modified_law_not_under_the_conventional() {
    let mut holes = Vec::new();
    for law in ["conventional", "modified_continuous"] {
        let out = pass(&format!(
            r#"{{"preset": "quick-preliminary", "soil": {{"contact": {{"law": "{law}"}}}}}}"#
        ));
        let start = out.result.inputs.wheel.start_x_m;
        let rear = out.last.wheel_centre_m[0] - 0.1;
        let a = hole_area(&out, start, rear);
        eprintln!(
            "{law}: holes {:.1} cm² over {:.3} m of rut",
            a * 1e4,
            rear - start
        );
        holes.push(a / (rear - start));
    }
    assert!(
        holes[1] > 2.0 * holes[0],
        "hole area per metre of rut: conventional {} m²/m, modified {} m²/m",
        holes[0],
        holes[1]
    );
}

#[test]
fn slip_and_sinkage_rise_with_pull_and_mean_net_traction_balances_the_pull_within_5_percent() {
    let mut last: Option<(f64, f64)> = None;
    for pull in [2.0, 10.0, 18.0] {
        let out = pass(&format!(
            r#"{{"preset": "quick-linear", "wheel": {{"pull_n": {pull}}}}}"#
        ));
        let r = &out.result;
        eprintln!(
            "pull {pull}: slip {:.3} ± {:.3}, sinkage {:.4} ± {:.4}, net traction {:.3}",
            r.slip, r.slip_std, r.sinkage_m, r.sinkage_std_m, r.wheel.net_traction_n
        );
        // Newton: over the steady part the wheel does not accelerate on average
        assert!(
            (r.wheel.net_traction_n - pull).abs() < 0.05 * pull,
            "pull {pull} N: net traction {} N (5%)",
            r.wheel.net_traction_n
        );
        // the lugs' shares and the rim's add up to the wheel's net traction from all contacts
        assert!(
            (r.wheel.lugs_plus_rim_n - r.wheel.net_traction_n).abs() < 1e-9 * pull.max(1.0),
            "lugs + rim {} vs net {}",
            r.wheel.lugs_plus_rim_n,
            r.wheel.net_traction_n
        );
        if let Some((slip, sinkage)) = last {
            assert!(
                r.slip > slip,
                "slip rises with pull: {} after {slip}",
                r.slip
            );
            assert!(
                r.sinkage_m > sinkage,
                "sinkage rises with pull: {} after {sinkage}",
                r.sinkage_m
            );
        }
        last = Some((r.slip, r.sinkage_m));
    }
}

/// In slip mode the slip is prescribed (the wheel's speed is set to (1 − s)·ω·R) and the drawbar
/// pull reported is the measured net traction, so neither can be checked against itself. What can
/// fail: over three slips on the quick linear soil the drawbar pull and the drive torque both rise
/// with the slip (each by more than 5% of the smaller from one slip to the next); the drive supplies
/// at least the drawbar power (0 < P·v/(T·ω) < 1: the soil dissipates, it does not drive the
/// wheel); and the wheel, free vertically, carries its load (mean vertical reaction within 5% of
/// the vertical load).
#[test]
fn slip_mode_drawbar_pull_and_drive_torque_rise_with_slip_and_the_drive_pays_for_the_pull() {
    let mut last: Option<(f64, f64, f64)> = None;
    for slip in [0.1, 0.25, 0.4] {
        let out = pass(&format!(
            r#"{{"preset": "quick-linear", "wheel": {{"mode": "slip", "slip": {slip}}}}}"#
        ));
        let w = &out.result.wheel;
        let load = out.result.inputs.wheel.vertical_load_n;
        eprintln!(
            "slip {slip}: drawbar pull {:.3} N, drive torque {:.4} N·m, efficiency {:.3}, \
             vertical reaction {:.2} N of {load} N, sinkage {:.4} m",
            w.pull_n,
            w.drive_torque_nm,
            w.power_efficiency,
            w.vertical_reaction_n,
            out.result.sinkage_m
        );
        assert!(
            w.power_efficiency > 0.0 && w.power_efficiency < 1.0,
            "slip {slip}: drawbar power over drive power {} (pull {} N at {} m/s, torque {} N·m)",
            w.power_efficiency,
            w.pull_n,
            w.speed_m_s,
            w.drive_torque_nm
        );
        assert!(
            (w.vertical_reaction_n - load).abs() < 0.05 * load,
            "slip {slip}: vertical reaction {} N, load {load} N (5%)",
            w.vertical_reaction_n
        );
        if let Some((s0, pull0, torque0)) = last {
            assert!(
                w.pull_n > pull0 + 0.05 * pull0.abs(),
                "more slip, more drawbar pull: {} N at slip {slip} after {pull0} N at {s0}",
                w.pull_n
            );
            assert!(
                w.drive_torque_nm > torque0 + 0.05 * torque0.abs(),
                "more slip, more drive torque: {} N·m at slip {slip} after {torque0} N·m at {s0}",
                w.drive_torque_nm
            );
        }
        last = Some((slip, w.pull_n, w.drive_torque_nm));
    }
}
