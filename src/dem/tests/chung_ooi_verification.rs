//! Analytic verification of the DEM core, after Chung & Ooi (2011), "Benchmark tests for verifying
//! discrete element modelling codes at particle impact level", and the seed's modified law.
//! Every test states the law it checks and its tolerance.

use lugdem_dem::contact::{disc_disc, LawFactors, PairContact, PairHistory};
use lugdem_dem::{Bin, ContactLaw, ContactParams, DiscInit, World, WorldParams};

const R: f64 = 0.002;
const RHO: f64 = 50_000.0;
const KN: f64 = 12_500.0;
const T: f64 = 0.01;

fn mass() -> f64 {
    RHO * std::f64::consts::PI * R * R * T
}

/// A world without gravity, a large bin, a fine step (≈ 400 steps per contact).
fn world(contact: ContactParams, discs: &[DiscInit]) -> World {
    let params = WorldParams {
        bin: Bin {
            width_m: 1.0,
            height_m: 1.0,
        },
        gravity_m_s2: 0.0,
        time_step_s: 2e-6,
        contact,
        ..WorldParams::default()
    };
    World::new(params, discs).unwrap()
}

fn conventional(zeta: f64, mu: f64, ks_ratio: f64) -> ContactParams {
    ContactParams {
        law: ContactLaw::Conventional,
        damping_ratio: zeta,
        friction_disc: mu,
        friction_wall: mu,
        tangential_ratio: ks_ratio,
        ..ContactParams::default()
    }
}

fn moving(x: f64, y: f64, vx: f64, vy: f64) -> DiscInit {
    DiscInit {
        vx_m_s: vx,
        vy_m_s: vy,
        ..DiscInit::at_rest(x, y, R, RHO, KN)
    }
}

/// Runs until the discs have separated again; returns (final world, contact duration in s).
fn collide(mut w: World, touching: impl Fn(&World) -> bool) -> (World, f64) {
    let dt = w.params().time_step_s;
    let mut steps_in_contact = 0u64;
    let mut began = false;
    for _ in 0..200_000 {
        w.step().unwrap();
        if touching(&w) {
            began = true;
            steps_in_contact += 1;
        } else if began {
            return (w, steps_in_contact as f64 * dt);
        }
    }
    panic!("contact never ended");
}

fn on_floor(w: &World) -> bool {
    w.discs()[0].y < R
}

fn discs_touch(w: &World) -> bool {
    let (a, b) = (&w.discs()[0], &w.discs()[1]);
    ((b.x - a.x).powi(2) + (b.y - a.y).powi(2)).sqrt() < a.r + b.r
}

#[test]
fn elastic_disc_on_wall_rebounds_at_impact_speed_after_pi_sqrt_m_over_k() {
    let v0 = 0.1;
    let w = world(
        conventional(0.0, 0.0, 0.25),
        &[moving(0.5, R + 1e-5, 0.0, -v0)],
    );
    let (w, duration) = collide(w, on_floor);
    let v = w.discs()[0].vy;
    assert!((v - v0).abs() / v0 < 1e-3, "rebound {v} vs {v0} (0.1%)");
    let expected = std::f64::consts::PI * (mass() / KN).sqrt();
    assert!(
        (duration - expected).abs() / expected < 0.01,
        "duration {duration} vs {expected} (1%)"
    );
}

#[test]
fn elastic_disc_on_disc_rebounds_at_impact_speed_after_pi_sqrt_m_eff_over_k() {
    let v0 = 0.1;
    let w = world(
        conventional(0.0, 0.0, 0.25),
        &[
            moving(0.5 - R - 1e-5, 0.5, v0, 0.0),
            moving(0.5 + R + 1e-5, 0.5, -v0, 0.0),
        ],
    );
    let (w, duration) = collide(w, discs_touch);
    let (a, b) = (w.discs()[0], w.discs()[1]);
    let (a, b) = if a.x < b.x { (a, b) } else { (b, a) };
    assert!(
        (a.vx + v0).abs() / v0 < 1e-3,
        "left disc rebounds: {}",
        a.vx
    );
    assert!(
        (b.vx - v0).abs() / v0 < 1e-3,
        "right disc rebounds: {}",
        b.vx
    );
    let expected = std::f64::consts::PI * (0.5 * mass() / KN).sqrt();
    assert!(
        (duration - expected).abs() / expected < 0.01,
        "duration {duration} vs {expected} (1%)"
    );
}

#[test]
fn restitution_matches_exp_minus_pi_zeta_over_sqrt_one_minus_zeta_squared() {
    for zeta in [0.05, 0.2, 0.4, 0.6] {
        let v0 = 0.1;
        let w = world(
            conventional(zeta, 0.0, 0.25),
            &[moving(0.5, R + 1e-5, 0.0, -v0)],
        );
        let (w, _) = collide(w, on_floor);
        let e = w.discs()[0].vy / v0;
        let expected = (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
        assert!(
            (e - expected).abs() < 0.01 * expected,
            "zeta {zeta}: e = {e}, expected {expected} (1%)"
        );
    }
    // disc on disc: the same law with the reduced mass
    let zeta = 0.3;
    let w = world(
        conventional(zeta, 0.0, 0.25),
        &[
            moving(0.5 - R - 1e-5, 0.5, 0.1, 0.0),
            moving(0.5 + R + 1e-5, 0.5, -0.1, 0.0),
        ],
    );
    let (w, _) = collide(w, discs_touch);
    let rel = (w.discs()[0].vx - w.discs()[1].vx).abs() / 0.2;
    let expected = (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
    assert!(
        (rel - expected).abs() < 0.01 * expected,
        "disc–disc e = {rel}, expected {expected}"
    );
}

#[test]
fn oblique_sliding_impact_loses_two_mu_vn_of_tangential_speed_and_spins_four_mu_vn_over_r() {
    // Undamped (e = 1), sliding throughout: tangential impulse = μ·(1+e)·m·vn.
    let (vn, u0, mu) = (0.1, 1.0, 0.1);
    let w = world(
        conventional(0.0, mu, 0.25),
        &[moving(0.5, R + 1e-5, u0, -vn)],
    );
    let (w, _) = collide(w, on_floor);
    let d = w.discs()[0];
    let vx_expected = u0 - 2.0 * mu * vn;
    let w_expected = -4.0 * mu * vn / R;
    assert!(
        (d.vx - vx_expected).abs() < 1e-3 * u0,
        "vx {} vs {vx_expected}",
        d.vx
    );
    assert!(
        (d.w - w_expected).abs() < 0.01 * w_expected.abs(),
        "spin {} vs {w_expected} (1%)",
        d.w
    );
    assert!((d.vy - vn).abs() < 1e-3 * vn, "normal rebound {}", d.vy);
}

#[test]
fn oblique_sticking_impact_reverses_contact_point_velocity_when_tangential_and_normal_periods_match(
) {
    // ks = kn/3 makes the tangential oscillation of the contact point, ω_t = sqrt(3·ks/m), equal to
    // ω_n = sqrt(kn/m): over one contact (half a period) the contact-point velocity u = vx + ω·r goes
    // from u0 to −u0, so vx' = u0/3 and ω'·r = −4·u0/3. It sticks throughout when u0 ≤ 3·μ·vn.
    let (vn, u0, mu) = (0.1, 0.05, 0.5);
    let w = world(
        conventional(0.0, mu, 1.0 / 3.0),
        &[moving(0.5, R + 1e-5, u0, -vn)],
    );
    let (w, _) = collide(w, on_floor);
    let d = w.discs()[0];
    assert!(
        (d.vx - u0 / 3.0).abs() < 0.01 * u0,
        "vx {} vs {} (1% of u0)",
        d.vx,
        u0 / 3.0
    );
    assert!(
        (d.w * R + 4.0 * u0 / 3.0).abs() < 0.01 * u0,
        "ω·r {} vs {} (1% of u0)",
        d.w * R,
        -4.0 * u0 / 3.0
    );
}

fn kernel_contact(d: f64, vn: f64) -> PairContact {
    PairContact {
        d_m: d,
        r_sum_m: 2.0 * R,
        r_eff_m: 0.5 * R,
        vn_m_s: vn,
        vt_m_s: 0.0,
        spin_rel_rad_s: 0.0,
        kn_n_m: KN,
        cn_n_s_m: 0.0,
    }
}

#[test]
fn modified_law_cycle_pulls_with_kt_times_d_minus_dmin_and_dissipates_half_kn_plus_kt_delta_squared(
) {
    let p = LawFactors::new(&ContactParams {
        law: ContactLaw::Modified,
        damping_ratio: 0.0,
        tension_ratio: 0.2,
        ..ContactParams::default()
    });
    let kt = 0.2 * KN;
    let delta_max = 0.2 * R;
    let n = 20_000;
    let step = delta_max / n as f64;
    let mut h = PairHistory::EMPTY;
    let mut work_in = 0.0; // work done on the pair by whoever moves the discs: −∫ f_n dd
                           // load: d from 2R down to 2R − δmax
    let mut d = 2.0 * R;
    for _ in 0..n {
        let d_next = d - step;
        let f = disc_disc(&p, &kernel_contact(d_next, -1.0), &mut h, 1e-6).fn_n;
        work_in += f * step;
        d = d_next;
    }
    let d_min = d;
    // unload and pull apart: d from d_min up to 2R, then beyond
    for i in 0..n + 100 {
        let d_next = d + step;
        let touching = d_next < 2.0 * R;
        let f = if touching {
            disc_disc(&p, &kernel_contact(d_next, 1.0), &mut h, 1e-6).fn_n
        } else {
            0.0
        };
        if touching {
            let expected = -kt * (d_next - d_min);
            assert!(
                (f - expected).abs() < 1e-12 + 1e-9 * expected.abs(),
                "step {i}: tension {f} vs {expected}"
            );
        } else {
            assert_eq!(f, 0.0, "no force after separation");
        }
        work_in -= f * step;
        d = d_next;
    }
    let expected = 0.5 * (KN + kt) * delta_max * delta_max;
    assert!(
        (work_in - expected).abs() / expected < 1e-3,
        "dissipated {work_in} J vs ½(kn+kt)δ² = {expected} J (0.1%)"
    );
}

#[test]
fn time_step_above_a_fifth_of_critical_or_a_tenth_over_zeta_is_refused_with_the_bound() {
    // 2·sqrt(m/k) for this disc: 1.418e-3 s
    let critical = 2.0 * (mass() / KN).sqrt();
    let disc = [DiscInit::at_rest(0.5, 0.5, R, RHO, KN)];
    let with = |dt: f64, zeta: f64| {
        let mut params = WorldParams {
            time_step_s: dt,
            ..WorldParams::default()
        };
        params.contact.damping_ratio = zeta;
        World::new(params, &disc)
    };
    // light damping: 0.2 of critical is the limit
    assert!(with(0.19 * critical, 0.3).is_ok());
    let msg = with(0.21 * critical, 0.3).unwrap_err().to_string();
    assert!(msg.contains("critical step"), "{msg}");
    assert!(msg.contains(&format!("{:e}", 0.2 * critical)), "{msg}");
    // ζ = 1: 0.1 of critical
    assert!(with(0.09 * critical, 1.0).is_ok());
    let msg = with(0.11 * critical, 1.0).unwrap_err().to_string();
    assert!(msg.contains(&format!("{:e}", 0.1 * critical)), "{msg}");
}

#[test]
fn blow_up_is_reported_with_the_disc_and_the_time() {
    let w = world(
        conventional(0.0, 0.0, 0.25),
        &[moving(0.5, 0.5, 0.0, 0.0), moving(0.2, 0.5, 0.0, 1e4)],
    );
    let mut w = w;
    let err = (0..1000)
        .find_map(|_| w.step().err())
        .expect("the fast disc leaves the bin");
    let msg = err.to_string();
    assert!(msg.contains("disc 1 left the bin"), "{msg}");
    assert!(msg.contains("t = "), "{msg}");
}

#[test]
fn continuous_modified_law_cycle_adds_kt_times_d_minus_dmin_and_dissipates_half_kt_delta_squared() {
    let p = LawFactors::new(&ContactParams {
        law: ContactLaw::ModifiedContinuous,
        damping_ratio: 0.0,
        tension_ratio: 0.2,
        ..ContactParams::default()
    });
    let kt = 0.2 * KN;
    let delta_max = 0.2 * R;
    let n = 20_000;
    let step = delta_max / n as f64;
    let mut h = PairHistory::EMPTY;
    let mut work_in = 0.0;
    let mut d = 2.0 * R;
    for _ in 0..n {
        d -= step;
        work_in += disc_disc(&p, &kernel_contact(d, -1.0), &mut h, 1e-6).fn_n * step;
    }
    let d_min = d;
    let mut peak_pull: f64 = 0.0;
    while d + step < 2.0 * R {
        d += step;
        let f = disc_disc(&p, &kernel_contact(d, 1.0), &mut h, 1e-6).fn_n;
        let expected = KN * (2.0 * R - d) - kt * (d - d_min);
        assert!((f - expected).abs() < 1e-9, "at d = {d}: {f} vs {expected}");
        peak_pull = peak_pull.min(f);
        work_in -= f * step;
    }
    assert!(
        (peak_pull + kt * delta_max).abs() / (kt * delta_max) < 1e-3,
        "pull before parting {peak_pull} vs kt·δmax"
    );
    let expected = 0.5 * kt * delta_max * delta_max;
    assert!(
        (work_in - expected).abs() / expected < 2e-3,
        "dissipated {work_in} J vs ½·kt·δ² = {expected} J (0.2%)"
    );
}

fn restitution(zeta: f64) -> f64 {
    (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp()
}

#[test]
fn floor_rebound_follows_the_wall_damping_ratio_while_disc_disc_follows_its_own() {
    let (zeta_disc, zeta_wall) = (0.05, 0.4);
    let contact = ContactParams {
        damping_ratio_wall: Some(zeta_wall),
        ..conventional(zeta_disc, 0.0, 0.25)
    };
    let v0 = 0.1;
    // a disc dropped on the floor: e from ζ_wall
    let w = world(contact, &[moving(0.5, R + 1e-5, 0.0, -v0)]);
    let (w, _) = collide(w, on_floor);
    let e = w.discs()[0].vy / v0;
    let expected = restitution(zeta_wall);
    assert!(
        (e - expected).abs() / expected < 0.01,
        "floor: e = {e} vs exp(−πζ_wall/sqrt(1 − ζ_wall²)) = {expected} (1%)"
    );
    // two discs colliding head-on in the same world: e from ζ_disc
    let w = world(
        contact,
        &[
            moving(0.5 - R - 1e-5, 0.5, v0, 0.0),
            moving(0.5 + R + 1e-5, 0.5, -v0, 0.0),
        ],
    );
    let (w, _) = collide(w, discs_touch);
    let (a, b) = (w.discs()[0], w.discs()[1]);
    let e = (a.vx - b.vx).abs() / (2.0 * v0);
    let expected = restitution(zeta_disc);
    assert!(
        (e - expected).abs() / expected < 0.01,
        "disc–disc: e = {e} vs exp(−πζ/sqrt(1 − ζ²)) = {expected} (1%)"
    );
}

#[test]
fn time_step_bound_takes_the_largest_damping_ratio_in_force() {
    let critical = 2.0 * (mass() / KN).sqrt();
    let disc = [DiscInit::at_rest(0.5, 0.5, R, RHO, KN)];
    let params = |dt: f64, zeta_wall: Option<f64>| {
        let mut p = WorldParams {
            time_step_s: dt,
            ..WorldParams::default()
        };
        p.contact.damping_ratio = 0.3;
        p.contact.damping_ratio_wall = zeta_wall;
        p
    };
    // ζ = 0.3 alone: 0.2 of critical; with ζ_wall = 2 the bound is 0.1/2 = 0.05 of it
    assert!(World::new(params(0.15 * critical, None), &disc).is_ok());
    let err = World::new(params(0.15 * critical, Some(2.0)), &disc).unwrap_err();
    assert_eq!(err.field(), Some("time_step_s"));
    let msg = err.to_string();
    assert!(msg.contains(&format!("{:e}", 0.05 * critical)), "{msg}");
    // a boundary (the wheel) with ζ = 4 lowers it to 0.025 of critical
    let mut w = World::new(params(0.02 * critical, None), &disc).unwrap();
    assert!(w.set_time_step_with_boundary(0.02 * critical, 4.0).is_ok());
    let err = w
        .set_time_step_with_boundary(0.03 * critical, 4.0)
        .unwrap_err();
    assert!(
        err.to_string().contains(&format!("{:e}", 0.025 * critical)),
        "{err}"
    );
    assert!((w.max_time_step_s(4.0) - 0.025 * critical).abs() < 1e-12 * critical);
}
