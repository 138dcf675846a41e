//! Rolling resistance between discs, off by default: torques that resist the relative rolling of
//! grains, a stand-in for non-round particle shape and for interlocking.
//!
//! Notation: ω_i − ω_j the relative spin (the kernel's `spin_rel_rad_s`), Δθ = (ω_i − ω_j)·dt its
//! increment over a step, r* = r_i·r_j/(r_i + r_j) the effective radius, f_n the normal force,
//! kn the pair's compression and kt = `tangential_ratio`·kn its tangential stiffness. M_r is the
//! torque on disc i; j receives −M_r.
//!
//! * Constant torque (Ai, Chen, Rotter & Ooi 2011, model A):
//!   M_r = −μr·r*·|f_n|·sign(ω_i − ω_j).
//! * `elastic_plastic` (Ai et al. 2011, model C, without its viscous part):
//!   M_r ← M_r − kr·Δθ,   kr = 2.25·kn·μr²·r*²  (or the given `kr_nm_rad`),   |M_r| ≤ μr·r*·|f_n|.
//! * `epsd2` (the elastic–plastic spring–sliding model of LIGGGHTS' `rolling_friction epsd2`,
//!   after Iwashita & Oda 1998): the same incremental spring and cap with kr = kt·r*²:
//!   M_r ← M_r − kt·r*²·Δθ,   |M_r| ≤ μr·r*·|f_n|,   and no rolling dashpot.
//!
//! The spring models store M_r per contact ([`super::PairHistory::roll_nm`]); a capped spring is
//! held at the cap, so that a reversal unloads elastically at once. Below the cap a spring model
//! is conservative; on a cycle that reaches the cap it dissipates the area of its hysteresis
//! loop, 4·M_max·(A − M_max/kr) for an amplitude A of Δθ.

use super::PairContact;
use crate::params::RollingResistance;

/// Returns the rolling torque on i and advances the spring torque `roll_nm` (spring models);
/// `ks_n_m` is the pair's tangential stiffness kt.
#[inline(always)]
pub fn torque(
    model: &RollingResistance,
    c: &PairContact,
    ks_n_m: f64,
    fn_n: f64,
    roll_nm: &mut f64,
    dt_s: f64,
) -> f64 {
    let spring = |kr: f64, mu_r: f64, roll_nm: &mut f64| {
        let limit = mu_r * c.r_eff_m * fn_n.abs();
        let m = *roll_nm - kr * c.spin_rel_rad_s * dt_s;
        *roll_nm = m.clamp(-limit, limit);
        *roll_nm
    };
    match *model {
        RollingResistance::Off => 0.0,
        RollingResistance::ConstantTorque { mu_r } => {
            if c.spin_rel_rad_s == 0.0 {
                0.0
            } else {
                -(mu_r * c.r_eff_m * fn_n.abs()).copysign(c.spin_rel_rad_s)
            }
        }
        RollingResistance::ElasticPlastic { mu_r, kr_nm_rad } => {
            let kr = match kr_nm_rad {
                Some(kr) => kr,
                None => 2.25 * c.kn_n_m * mu_r * mu_r * c.r_eff_m * c.r_eff_m,
            };
            spring(kr, mu_r, roll_nm)
        }
        RollingResistance::Epsd2 { mu_r } => spring(ks_n_m * c.r_eff_m * c.r_eff_m, mu_r, roll_nm),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const KS: f64 = 250.0;

    fn contact(spin: f64) -> PairContact {
        PairContact {
            d_m: 0.0039,
            r_sum_m: 0.004,
            r_eff_m: 0.001,
            vn_m_s: 0.0,
            vt_m_s: 0.0,
            spin_rel_rad_s: spin,
            kn_n_m: 1000.0,
            cn_n_s_m: 0.0,
        }
    }

    #[test]
    fn constant_torque_opposes_relative_spin_with_magnitude_mu_r_r_eff_fn() {
        let mut m = 0.0;
        let t = torque(
            &RollingResistance::ConstantTorque { mu_r: 0.1 },
            &contact(2.0),
            KS,
            1.0,
            &mut m,
            1e-4,
        );
        assert!((t + 1e-4).abs() < 1e-15);
    }

    #[test]
    fn elastic_plastic_torque_grows_with_kr_then_saturates() {
        let model = RollingResistance::ElasticPlastic {
            mu_r: 0.1,
            kr_nm_rad: None,
        };
        let mut m = 0.0;
        // kr = 2.25·1000·0.01·1e-6 = 2.25e-5 N·m/rad; one step of 1 rad/s·1e-3 s → −2.25e-8 N·m
        let t = torque(&model, &contact(1.0), KS, 1.0, &mut m, 1e-3);
        assert!((t + 2.25e-8).abs() < 1e-20);
        for _ in 0..100_000 {
            torque(&model, &contact(1.0), KS, 1.0, &mut m, 1e-3);
        }
        assert!((m + 1e-4).abs() < 1e-15, "saturates at μr·r_eff·fn: {m}");
    }

    #[test]
    fn elastic_plastic_stiffness_override_replaces_the_kn_mu_r_formula() {
        let model = RollingResistance::ElasticPlastic {
            mu_r: 0.1,
            kr_nm_rad: Some(1e-3),
        };
        let mut m = 0.0;
        // kr·Δθ = 1e-3 N·m/rad · 1 rad/s · 1e-3 s = 1e-6 N·m, below the cap 1e-4 N·m (0.1%)
        let t = torque(&model, &contact(1.0), KS, 1.0, &mut m, 1e-3);
        assert!((t + 1e-6).abs() < 1e-3 * 1e-6, "{t}");
    }

    #[test]
    fn epsd2_below_the_cap_torque_is_kt_r_eff_squared_times_relative_rotation() {
        let model = RollingResistance::Epsd2 { mu_r: 0.1 };
        // kr = kt·r*² = 250·1e-6 = 2.5e-4 N·m/rad; 100 steps of 0.2 rad/s·1e-3 s: Δθ = 0.02 rad
        // → M = −5e-6 N·m, far below the cap μr·|Fn|·r* = 1e-4 N·m
        let (mut m, mut t) = (0.0, 0.0);
        for _ in 0..100 {
            t = torque(&model, &contact(0.2), KS, 1.0, &mut m, 1e-3);
        }
        let expected = -2.5e-4 * 0.02;
        assert!(
            (t - expected).abs() < 1e-3 * expected.abs(),
            "{t} vs kr·Δθ = {expected} (0.1%)"
        );
    }

    #[test]
    fn epsd2_at_the_cap_torque_is_mu_r_times_normal_force_times_r_eff() {
        let model = RollingResistance::Epsd2 { mu_r: 0.1 };
        let fn_n = 2.0;
        let mut m = 0.0;
        // yield at M_max/kr = 2e-4/2.5e-4 = 0.8 rad; turn 2 rad
        for _ in 0..1000 {
            torque(&model, &contact(2.0), KS, fn_n, &mut m, 1e-3);
        }
        let cap = 0.1 * fn_n * 0.001;
        assert!(
            (m + cap).abs() < 1e-3 * cap,
            "{m} vs −μr·|Fn|·r* = {} (0.1%)",
            -cap
        );
        // the cap follows |Fn|: a tensile (adhesive) normal force caps by its magnitude
        let t = torque(&model, &contact(2.0), KS, -fn_n, &mut m, 1e-3);
        assert!((t + cap).abs() < 1e-3 * cap);
    }

    #[test]
    fn epsd2_reversal_cycle_dissipates_the_hysteresis_loop_area() {
        let model = RollingResistance::Epsd2 { mu_r: 0.1 };
        let (kr, cap) = (2.5e-4, 1e-4);
        let (amplitude, n, dt) = (2.0, 20_000, 1e-3);
        let spin = amplitude / (n as f64 * dt);
        let mut m = 0.0;
        // load to +A, then one closed cycle +A → −A → +A; work on the discs Σ M·Δθ
        for _ in 0..n {
            torque(&model, &contact(spin), KS, 1.0, &mut m, dt);
        }
        let mut work = 0.0;
        for s in [-spin, spin] {
            for _ in 0..2 * n {
                let t = torque(&model, &contact(s), KS, 1.0, &mut m, dt);
                work += t * s * dt;
            }
        }
        let dissipated = -work;
        let expected = 4.0 * cap * (amplitude - cap / kr);
        assert!(dissipated > 0.0, "a capped cycle dissipates energy");
        assert!(
            (dissipated - expected).abs() < 1e-2 * expected,
            "dissipated {dissipated} J vs 4·M_max·(A − M_max/kr) = {expected} J (1%)"
        );
    }
}
