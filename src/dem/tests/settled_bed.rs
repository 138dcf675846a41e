//! A settled bed: static equilibrium, packing, determinism across thread counts, saved beds.

use lugdem_dem::{presets, BedSpec, ContactLaw, World};

fn quick(name: &str) -> BedSpec {
    presets::bed(name).unwrap()
}

fn run_on_threads(threads: usize, f: impl FnOnce() -> World + Send) -> World {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

fn assert_bitwise_equal(a: &World, b: &World) {
    assert_eq!(a.ids(), b.ids());
    for (s, (x, y)) in a.discs().iter().zip(b.discs()).enumerate() {
        for (name, u, v) in [
            ("x", x.x, y.x),
            ("y", x.y, y.y),
            ("vx", x.vx, y.vx),
            ("vy", x.vy, y.vy),
            ("w", x.w, y.w),
        ] {
            assert_eq!(u.to_bits(), v.to_bits(), "slot {s} {name}: {u} vs {v}");
        }
    }
}

#[test]
fn settled_bed_reactions_balance_weight_within_one_percent_and_packing_is_a_2d_random_packing() {
    for name in ["quick-standard", "quick-linear"] {
        let (world, report) = quick(name).prepare().unwrap();
        let r = world.wall_reactions();
        let vertical = -(r.floor_n[1] + r.sides_n[1]);
        let weight = world.weight_n();
        assert!(
            (vertical - weight).abs() / weight < 0.01,
            "{name}: floor + walls carry {vertical} N of a {weight} N bed (1%)"
        );
        assert!(
            (0.78..=0.86).contains(&report.packing_fraction),
            "{name}: packing fraction {} outside 0.78–0.86",
            report.packing_fraction
        );
        assert!(
            report.coordination > 2.0,
            "{name}: coordination {}",
            report.coordination
        );
    }
}

#[test]
fn one_and_two_threads_give_bitwise_equal_states_after_1000_steps() {
    let spec = quick("quick-standard");
    let fill = spec.loose_fill().unwrap();
    let make = || {
        let mut w = World::new(spec.world, &fill).unwrap();
        w.run(1000).unwrap();
        w
    };
    let one = run_on_threads(1, make);
    let two = run_on_threads(2, make);
    assert!(
        one.rebuilds() > 1,
        "the fill moved enough to rebuild and re-sort"
    );
    assert_bitwise_equal(&one, &two);

    // and under the conventional law, which takes other branches
    let mut conv = spec.world;
    conv.contact.law = ContactLaw::Conventional;
    let make = || {
        let mut w = World::new(conv, &fill).unwrap();
        w.run(1000).unwrap();
        w
    };
    assert_bitwise_equal(&run_on_threads(1, make), &run_on_threads(2, make));
}

#[test]
fn a_zero_tension_ratio_is_the_conventional_law_and_zero_rolling_resistance_is_none_bit_for_bit() {
    // the diagnosis's nesting values (crate::diagnosis::effects in lugdem): kt = 0 adds
    // −0·(d − d_min) and leaves the damping at sqrt(1 + 0)·cn = cn; μr = 0 caps the rolling torque
    // at ±0, which adds nothing to a disc's torque. So the diagnosis may take the baseline's runs
    // for a candidate at those values; this checks it on 1,500 steps of a bed coming to rest
    // (contacts forming, sliding and opening), on both pair kernels
    use lugdem_dem::RollingResistance;
    let spec = quick("quick-standard");
    let fill = spec.loose_fill().unwrap();
    let mut conventional = spec.world;
    conventional.contact.law = ContactLaw::Conventional;
    conventional.contact.rolling = RollingResistance::Off;
    let mut zero_tension = conventional;
    zero_tension.contact.law = ContactLaw::ModifiedContinuous;
    zero_tension.contact.tension_ratio = 0.0;
    let mut zero_rolling = conventional;
    zero_rolling.contact.rolling = RollingResistance::ElasticPlastic {
        mu_r: 0.0,
        kr_nm_rad: None,
    };
    for scalar in [false, true] {
        let step = |params| {
            let mut w = World::new(params, &fill).unwrap();
            w.set_scalar_kernel(scalar);
            w.run(1500).unwrap();
            w
        };
        let reference = step(conventional);
        assert!(reference.rebuilds() > 1, "the fill moved");
        assert_bitwise_equal(&step(zero_tension), &reference);
        assert_bitwise_equal(&step(zero_rolling), &reference);
    }
}

#[test]
fn with_rolling_resistance_the_vector_and_scalar_pair_kernels_give_bitwise_equal_states() {
    // issue 14: the rolling springs run in the AVX2 kernel too (a no-op check without AVX2)
    use lugdem_dem::RollingResistance;
    let spec = quick("quick-standard");
    let fill = spec.loose_fill().unwrap();
    for rolling in [
        RollingResistance::ElasticPlastic {
            mu_r: 0.2,
            kr_nm_rad: None,
        },
        RollingResistance::Epsd2 { mu_r: 0.3 },
    ] {
        let mut params = spec.world;
        params.contact.rolling = rolling;
        let step = |scalar| {
            let mut w = World::new(params, &fill).unwrap();
            w.set_scalar_kernel(scalar);
            w.run(1500).unwrap();
            w
        };
        assert_bitwise_equal(&step(false), &step(true));
    }
}

#[test]
fn same_seed_same_bed_other_seed_other_bed() {
    let a = quick("quick-standard").loose_fill().unwrap();
    let b = quick("quick-standard").loose_fill().unwrap();
    assert_eq!(a, b);
    let mut other = quick("quick-standard");
    other.seed = 2;
    assert_ne!(a, other.loose_fill().unwrap());
}

#[test]
fn saved_bed_loads_and_steps_bit_for_bit_like_the_original() {
    let spec = quick("quick-preliminary");
    let mut w = World::new(spec.world, &spec.loose_fill().unwrap()).unwrap();
    w.run(700).unwrap();
    let bytes = lugdem_dem::snapshot::save(&w);
    let mut loaded = lugdem_dem::snapshot::load(&bytes).unwrap();
    w.run(500).unwrap();
    loaded.run(500).unwrap();
    assert_bitwise_equal(&w, &loaded);
    assert_eq!(w.time_s().to_bits(), loaded.time_s().to_bits());
}

#[test]
fn corrupt_or_foreign_bed_files_are_refused_not_misread() {
    let spec = quick("quick-preliminary");
    let w = World::new(spec.world, &spec.loose_fill().unwrap()).unwrap();
    let bytes = lugdem_dem::snapshot::save(&w);
    assert!(lugdem_dem::snapshot::load(b"not a bed")
        .unwrap_err()
        .to_string()
        .contains("bad magic"));
    let mut other_version = bytes.clone();
    other_version[8] = 99;
    assert!(lugdem_dem::snapshot::load(&other_version)
        .unwrap_err()
        .to_string()
        .contains("version 99"));
    let truncated = &bytes[..bytes.len() / 2];
    assert!(lugdem_dem::snapshot::load(truncated).is_err());
}

/// A quick-preliminary bed 200 steps into its settling, and its bytes, which are of format
/// version 3 (bytes 8–12 after the magic): what a bed without a bond is saved as.
fn young_bed_saved() -> (BedSpec, World, Vec<u8>) {
    let spec = quick("quick-preliminary");
    let mut w = World::new(spec.world, &spec.loose_fill().unwrap()).unwrap();
    w.run(200).unwrap();
    let bytes = lugdem_dem::snapshot::save(&w);
    assert_eq!(u32::from_le_bytes(bytes[8..12].try_into().unwrap()), 3);
    (spec, w, bytes)
}

#[test]
fn a_version_2_bed_file_still_loads_with_the_new_contact_fields_at_their_defaults() {
    let (spec, mut w, v3) = young_bed_saved();
    // Version 2 had no `damping_ratio_wall`: the parameters are magic (8) + version (4), bin (16),
    // thickness, gravity, step (24), law (1 byte), five ratios (40), rolling `off` (1 byte), and
    // then version 3's option tag of `damping_ratio_wall` (None: one 0 byte), which v2 lacks.
    assert_eq!(
        spec.world.contact.rolling,
        lugdem_dem::RollingResistance::Off
    );
    let at = 12 + 16 + 24 + 1 + 40 + 1;
    assert_eq!(v3[at], 0, "the option tag of damping_ratio_wall = None");
    let mut v2 = v3.clone();
    v2.remove(at);
    v2[8..12].copy_from_slice(&2u32.to_le_bytes());
    let mut loaded = lugdem_dem::snapshot::load(&v2).unwrap();
    assert_eq!(loaded.params(), w.params());
    assert_eq!(loaded.params().contact.damping_ratio_wall, None);
    w.run(100).unwrap();
    loaded.run(100).unwrap();
    assert_bitwise_equal(&w, &loaded);
}

/// A soil bin is compacted to its lab state before a wheel runs on it: a fill deposited without
/// friction packs denser than one poured with a sand's friction and rolling resistance (2D
/// random packings: ~0.82 frictionless against ~0.75 at μ ≈ 0.9), and it is handed over at rest
/// with its own contact, still carrying its weight.
#[test]
fn a_fill_deposited_without_friction_packs_denser_and_is_handed_over_with_its_own_contact() {
    let mut poured = quick("quick-standard");
    poured.world.contact.friction_disc = 0.9;
    poured.world.contact.rolling = lugdem_dem::RollingResistance::Epsd2 { mu_r: 0.3 };
    let mut dense = poured.clone();
    dense.settle.deposit_friction = Some(0.0);
    let (_, loose) = poured.prepare().unwrap();
    let (world, packed) = dense.prepare().unwrap();
    assert!(
        packed.packing_fraction > loose.packing_fraction + 0.02,
        "deposited frictionless {:.3} against poured {:.3}: not denser by 0.02",
        packed.packing_fraction,
        loose.packing_fraction
    );
    assert_eq!(world.params().contact, dense.world.contact);
    let r = world.wall_reactions();
    let vertical = -(r.floor_n[1] + r.sides_n[1]);
    assert!((vertical - world.weight_n()).abs() / world.weight_n() < 0.01);
    assert!(packed.settle_time_s <= dense.settle.max_time_s);
}

/// A bed spec without a deposit friction writes no such key, so the settled beds cached under
/// the digests of earlier specs stay theirs.
#[test]
fn a_settle_without_a_deposit_friction_serialises_as_before() {
    let json = serde_json::to_string(&lugdem_dem::SettleParams::default()).unwrap();
    assert!(!json.contains("deposit_friction"), "{json}");
    let mut spec = quick("quick-standard");
    spec.settle.deposit_friction = Some(-0.1);
    assert!(spec
        .validate()
        .unwrap_err()
        .to_string()
        .contains("settle.deposit_friction"));
}

/// A bonded bed is saved in format version 4 with its bond and steps on bit for bit after
/// loading; the same bed without a bond keeps the version-3 bytes every older bed has.
#[test]
fn a_bonded_bed_is_saved_as_version_4_and_a_bed_without_a_bond_as_version_3() {
    let (spec, mut w, _) = young_bed_saved();
    let mut bonded = spec.world.contact;
    bonded.bond_pa = 2000.0;
    w.set_contact(bonded).unwrap();
    let bytes = lugdem_dem::snapshot::save(&w);
    assert_eq!(u32::from_le_bytes(bytes[8..12].try_into().unwrap()), 4);
    let mut loaded = lugdem_dem::snapshot::load(&bytes).unwrap();
    assert_eq!(loaded.params().contact.bond_pa, 2000.0);
    w.run(300).unwrap();
    loaded.run(300).unwrap();
    assert_bitwise_equal(&w, &loaded);
}

/// The bond's pull holds two touching discs together: a disc pair in overlap δ under a bond
/// σ_b is pulled by F_b = σ_b·t·(r_i + r_j)/2 beside the conventional law's kn·δ, so the pair
/// comes to rest at δ = F_b/kn (the potential ½·kn·δ² − F_b·δ has its minimum there).
#[test]
fn two_bonded_discs_come_to_rest_at_the_overlap_where_the_spring_balances_the_bond() {
    use lugdem_dem::{Bin, DiscInit, WorldParams};
    let (r, kn, t, bond) = (0.002, 1e5, 0.01, 5000.0);
    let mut p = WorldParams {
        bin: Bin {
            width_m: 0.1,
            height_m: 0.1,
        },
        gravity_m_s2: 0.0,
        thickness_m: t,
        ..WorldParams::default()
    };
    p.contact.law = ContactLaw::Conventional;
    p.contact.damping_ratio = 0.5;
    p.contact.bond_pa = bond;
    p.time_step_s = 1e-6;
    let disc = |x_m: f64| DiscInit::at_rest(x_m, 0.05, r, 2650.0, kn);
    // touching at one micrometre of overlap, at rest
    let mut w = World::new(p, &[disc(0.05), disc(0.05 + 2.0 * r - 1e-6)]).unwrap();
    w.run(100_000).unwrap();
    let d = (w.discs()[1].x - w.discs()[0].x).abs();
    let expected = bond * t * r / kn; // F_b = σ_b·t·(2r)/2, δ = F_b/kn
    assert!(
        ((2.0 * r - d) / expected - 1.0).abs() < 1e-3,
        "overlap {} against F_b/kn {expected}",
        2.0 * r - d
    );
}
