//! Sleeping soil ([`lugdem_dem::sleep`]): a bed at rest sleeps without moving or losing its
//! weight on the floor, an indenter wakes the soil it presses and meets the awake bed's
//! reaction, and 1 and 2 threads still give the same bits. With a far field (the moving
//! window), the creeping bed away from the indenter sleeps too, and the indenter's force holds.

use lugdem_dem::{presets, BodyHistory, Boundary, Disc, SleepRule, World};

/// A rigid circle pressed into the bed: a linear spring k·overlap along the normal, no friction;
/// its record is the force on it (N).
struct Indenter {
    centre_m: [f64; 2],
    radius_m: f64,
    k_n_m: f64,
    /// Whether it answers `may_reach_box` (else the default: every block is read).
    boxes: bool,
}

impl Boundary for Indenter {
    type Output = [f64; 2];

    fn disc_force(
        &self,
        d: &Disc,
        _kn: f64,
        _h: &mut BodyHistory,
        _dt: f64,
    ) -> Option<([f64; 3], [f64; 2])> {
        let (dx, dy) = (d.x - self.centre_m[0], d.y - self.centre_m[1]);
        let dist = (dx * dx + dy * dy).sqrt();
        let overlap = self.radius_m + d.r - dist;
        if overlap <= 0.0 {
            return None;
        }
        let f = self.k_n_m * overlap / dist;
        Some(([f * dx, f * dy, 0.0], [-f * dx, -f * dy]))
    }

    fn may_touch(&self, d: &Disc, margin_m: f64) -> bool {
        let (dx, dy) = (d.x - self.centre_m[0], d.y - self.centre_m[1]);
        let reach = self.radius_m + d.r + margin_m;
        dx * dx + dy * dy < reach * reach
    }

    fn may_reach_box(&self, lo: [f64; 2], hi: [f64; 2], margin_m: f64) -> bool {
        if !self.boxes {
            return true;
        }
        let [cx, cy] = self.centre_m;
        let (dx, dy) = (cx.clamp(lo[0], hi[0]) - cx, cy.clamp(lo[1], hi[1]) - cy);
        let reach = self.radius_m + margin_m;
        dx * dx + dy * dy < reach * reach
    }
}

fn settled() -> World {
    presets::bed("quick-standard").unwrap().prepare().unwrap().0
}

fn on_threads<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

/// The indenter pressed down at 0.1 m/s for 0.08 s from 2 mm into the bed's top, after
/// `rest` steps of the bed alone: the mean vertical force on it over the last half (N), and the
/// world.
fn indent(w: World, rest: u64) -> (f64, World) {
    indent_with(w, rest, true)
}

/// [`indent`], the indenter answering `may_reach_box` or not (`boxes`).
fn indent_with(mut w: World, rest: u64, boxes: bool) -> (f64, World) {
    w.run(rest).unwrap();
    let top = w.discs().iter().map(|d| d.y + d.r).fold(0.0, f64::max);
    let dt = w.params().time_step_s;
    let (radius_m, speed) = (0.02, 0.1);
    let steps = (0.08 / dt).round() as u64;
    let mut body = Indenter {
        centre_m: [0.5 * w.params().bin.width_m, top + radius_m - 0.002],
        radius_m,
        k_n_m: 2.0 * w.stiffness().iter().fold(0.0, |a: f64, &b| a.max(b)),
        boxes,
    };
    let mut records = Vec::new();
    let (mut sum, mut n) = (0.0, 0);
    for s in 0..steps {
        body.centre_m[1] -= speed * dt;
        w.step_with(&body, &mut records).unwrap();
        if 2 * s >= steps {
            sum += records.iter().map(|(_, f)| f[1]).sum::<f64>();
            n += 1;
        }
    }
    (sum / n as f64, w)
}

#[test]
fn a_bed_at_rest_sleeps_stays_put_within_a_twentieth_radius_and_keeps_its_weight_on_the_floor() {
    let mut w = settled();
    let before = w.discs_by_id();
    let r_min = before.iter().map(|d| d.r).fold(f64::INFINITY, f64::min);
    let steps0 = w.disc_steps();
    w.set_sleep(Some(SleepRule::default())).unwrap();
    w.run(1000).unwrap();
    let n = w.discs().len();
    assert!(
        w.asleep_count() * 10 >= 9 * n,
        "{} of {n} discs asleep",
        w.asleep_count()
    );
    let steps = w.disc_steps();
    let share = (steps.integrated - steps0.integrated) as f64 / (steps.total - steps0.total) as f64;
    assert!(share < 0.6, "{share} of the disc-steps integrated");
    let moved = w
        .discs_by_id()
        .iter()
        .zip(&before)
        .map(|(a, b)| ((a.x - b.x).powi(2) + (a.y - b.y).powi(2)).sqrt())
        .fold(0.0, f64::max);
    assert!(moved < 0.05 * r_min, "a disc moved {moved} m");
    let r = w.wall_reactions();
    let vertical = -(r.floor_n[1] + r.sides_n[1]);
    let weight = w.weight_n();
    assert!(
        (vertical - weight).abs() / weight < 0.01,
        "floor and walls carry {vertical} N of a {weight} N bed (1 %)"
    );
    // without a rule every disc is integrated
    let mut awake = settled();
    awake.run(10).unwrap();
    assert_eq!(
        awake.disc_steps().share(),
        1.0,
        "every step integrated every disc"
    );
    assert_eq!(awake.asleep_count(), 0);
}

#[test]
fn an_indenter_wakes_the_soil_it_presses_and_meets_the_awake_beds_force_within_5_percent() {
    let (awake_n, _) = indent(settled(), 1000);
    let mut sleeping = settled();
    sleeping.set_sleep(Some(SleepRule::default())).unwrap();
    let (asleep_n, w) = indent(sleeping, 1000);
    assert!(awake_n > 0.0, "the indenter is pushed up: {awake_n} N");
    assert!(
        (asleep_n - awake_n).abs() < 0.05 * awake_n,
        "sleeping bed {asleep_n} N against awake {awake_n} N (5 %)"
    );
    // the far bed sleeps (more than 0.2 m across from the indenter), the discs it touches not
    let x_c = 0.5 * w.params().bin.width_m;
    let (mut far, mut far_asleep) = (0, 0);
    for (d, &a) in w.discs().iter().zip(w.asleep()) {
        if (d.x - x_c).abs() > 0.2 {
            far += 1;
            far_asleep += usize::from(a);
        }
    }
    assert!(
        far_asleep * 10 >= 8 * far,
        "{far_asleep} of the {far} far discs asleep (80 %)"
    );
    assert!(
        w.asleep_count() < w.discs().len(),
        "the pressed soil is awake"
    );
}

/// The default rule with a far field of `far_m`.
fn far_rule(far_m: f64) -> SleepRule {
    SleepRule {
        far_m: Some(far_m),
        ..SleepRule::default()
    }
}

/// Panics unless the two worlds hold the same discs in the same slots, bit for bit.
fn assert_same_bits(one: &World, two: &World) {
    assert_eq!(one.ids(), two.ids());
    assert_eq!(one.asleep_count(), two.asleep_count());
    for (s, (a, b)) in one.discs().iter().zip(two.discs()).enumerate() {
        for (u, v) in [
            (a.x, b.x),
            (a.y, b.y),
            (a.vx, b.vx),
            (a.vy, b.vy),
            (a.w, b.w),
        ] {
            assert_eq!(u.to_bits(), v.to_bits(), "slot {s}");
        }
    }
}

#[test]
fn a_far_field_puts_the_creeping_bed_to_sleep_and_the_indenter_meets_the_awake_force_within_5_percent(
) {
    let (awake_n, _) = indent(settled(), 300);
    let mut plain = settled();
    plain.set_sleep(Some(SleepRule::default())).unwrap();
    let (_, plain) = indent(plain, 300);
    let mut windowed = settled();
    windowed.set_sleep(Some(far_rule(0.05))).unwrap();
    let (far_n, w) = indent(windowed, 300);
    assert!(
        (far_n - awake_n).abs() < 0.05 * awake_n,
        "bed with a far field {far_n} N against awake {awake_n} N (5 %)"
    );
    let (share, plain_share) = (w.disc_steps().share(), plain.disc_steps().share());
    // measured: 0.835 against 0.897 over these 1,100 steps, the first 200 of them all awake
    assert!(
        share + 0.04 < plain_share,
        "the far field integrates {share} of the disc-steps, the rule alone {plain_share}"
    );
    // beyond W = 0.05 m of the indenter's reach nearly every disc sleeps at the end
    let x_c = 0.5 * w.params().bin.width_m;
    let (mut far, mut far_asleep) = (0, 0);
    for (d, &a) in w.discs().iter().zip(w.asleep()) {
        if (d.x - x_c).abs() > 0.02 + 0.05 + 0.01 {
            far += 1;
            far_asleep += usize::from(a);
        }
    }
    assert!(
        far_asleep * 100 >= 95 * far,
        "{far_asleep} of the {far} discs beyond the window asleep (95 %)"
    );
}

#[test]
fn the_wake_pass_skipping_blocks_out_of_the_bodys_reach_changes_no_bit() {
    let run = |boxes: bool| {
        let mut w = settled();
        w.set_sleep(Some(far_rule(0.05))).unwrap();
        indent_with(w, 300, boxes).1
    };
    let (read_all, skipped) = (run(false), run(true));
    assert!(read_all.asleep_count() > 0, "some discs sleep");
    assert_same_bits(&read_all, &skipped);
}

#[test]
fn with_a_far_field_one_and_two_threads_give_bitwise_equal_states() {
    let make = || {
        let mut w = settled();
        w.set_sleep(Some(far_rule(0.05))).unwrap();
        indent(w, 300).1
    };
    assert_same_bits(&on_threads(1, make), &on_threads(2, make));
}

#[test]
fn with_sleeping_discs_one_and_two_threads_give_bitwise_equal_states() {
    let make = || {
        let mut w = settled();
        w.set_sleep(Some(SleepRule::default())).unwrap();
        indent(w, 300).1
    };
    assert_same_bits(&on_threads(1, make), &on_threads(2, make));
}
