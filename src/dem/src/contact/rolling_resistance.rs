//! Rolling resistance between discs (Ai, Chen, Rotter & Ooi 2011), off by default.
//!
//! * Constant torque (model A): M_r = −μr·r_eff·|f_n|·sign(ω_i − ω_j).
//! * Elastic–plastic spring (model C, without its viscous part):
//!   M_r ← M_r − kr·(ω_i − ω_j)·dt,  kr = 2.25·kn·μr²·r_eff²,  |M_r| ≤ μr·r_eff·|f_n|.
//!
//! M_r is the torque on disc i; j receives −M_r. The torques resist the relative rolling of grains,
//! a stand-in for non-round particle shape and for interlocking.

use super::PairContact;
use crate::params::RollingResistance;

/// Returns the rolling torque on i and advances the spring torque `roll_nm` (model C).
#[inline(always)]
pub fn torque(
    model: &RollingResistance,
    c: &PairContact,
    fn_n: f64,
    roll_nm: &mut f64,
    dt_s: f64,
) -> f64 {
    match *model {
        RollingResistance::Off => 0.0,
        RollingResistance::ConstantTorque { mu_r } => {
            if c.spin_rel_rad_s == 0.0 {
                0.0
            } else {
                -(mu_r * c.r_eff_m * fn_n.abs()).copysign(c.spin_rel_rad_s)
            }
        }
        RollingResistance::ElasticPlastic { mu_r } => {
            let kr = 2.25 * c.kn_n_m * mu_r * mu_r * c.r_eff_m * c.r_eff_m;
            let limit = mu_r * c.r_eff_m * fn_n.abs();
            let m = *roll_nm - kr * c.spin_rel_rad_s * dt_s;
            *roll_nm = m.clamp(-limit, limit);
            *roll_nm
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
            1.0,
            &mut m,
            1e-4,
        );
        assert!((t + 1e-4).abs() < 1e-15);
    }

    #[test]
    fn elastic_plastic_torque_grows_with_kr_then_saturates() {
        let model = RollingResistance::ElasticPlastic { mu_r: 0.1 };
        let mut m = 0.0;
        // kr = 2.25·1000·0.01·1e-6 = 2.25e-5 N·m/rad; one step of 1 rad/s·1e-3 s → −2.25e-8 N·m
        let t = torque(&model, &contact(1.0), 1.0, &mut m, 1e-3);
        assert!((t + 2.25e-8).abs() < 1e-20);
        for _ in 0..100_000 {
            torque(&model, &contact(1.0), 1.0, &mut m, 1e-3);
        }
        assert!((m + 1e-4).abs() < 1e-15, "saturates at μr·r_eff·fn: {m}");
    }
}
