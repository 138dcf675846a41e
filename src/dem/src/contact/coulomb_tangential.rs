//! Tangential spring–dashpot with the Coulomb limit (Cundall & Strack 1979).
//!
//! ξ ← ξ + v_t·dt,   f_t* = ks·ξ + c_t·v_t,   c_t = 2·ζ·sqrt(m_eff·ks);
//! if |f_t*| ≤ μ·|f_n| the contact sticks and f_t = f_t*; otherwise it slides with
//! f_t = μ·|f_n|·sign(f_t*) and the spring is reset to hold exactly that force, ξ = f_t/ks.
//!
//! The limit uses |f_n| so that a contact held in tension by the adhesive law also resists shear in
//! proportion to its bond force. In 2D ξ is a scalar along t, so it follows the contact's rotation
//! without the explicit rotation a 3D code needs.

/// Returns f_t on i along t (spring ks, damping coefficient c_t) and updates the spring elongation.
#[inline(always)]
pub fn force(ks: f64, mu: f64, fn_n: f64, vt_m_s: f64, ct: f64, xi_m: &mut f64, dt_s: f64) -> f64 {
    *xi_m += vt_m_s * dt_s;
    let trial = ks * *xi_m + ct * vt_m_s;
    let limit = mu * fn_n.abs();
    if trial.abs() <= limit {
        trial
    } else {
        let ft = limit.copysign(trial);
        *xi_m = ft / ks;
        ft
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sticking_spring_force_is_ks_times_accumulated_slip() {
        let mut xi = 0.0;
        let f = force(100.0, 1.0, 10.0, 0.01, 0.0, &mut xi, 0.1);
        assert!((xi - 1e-3).abs() < 1e-15);
        assert!((f - 0.1).abs() < 1e-12);
    }

    #[test]
    fn sliding_force_is_capped_at_mu_fn_and_spring_reset() {
        let mut xi = 0.0;
        let f = force(100.0, 0.5, 0.1, 1.0, 0.0, &mut xi, 0.1);
        assert!((f - 0.05).abs() < 1e-15);
        assert!((xi - 5e-4).abs() < 1e-15);
    }
}
