//! The conventional DEM normal law (Cundall & Strack 1979): a linear spring on the overlap and a
//! viscous dashpot,
//!
//! f_n = kn·δ − c_n·v_n,   δ = r_i + r_j − d > 0,   c_n = 2·ζ·sqrt(m_eff·kn),
//!
//! and no force once δ ≤ 0. The spring only pushes; the dashpot may pull slightly at the very end of
//! a damped contact (as in LIGGGHTS' hooke model), which is what makes the coefficient of
//! restitution exactly e = exp(−π·ζ/sqrt(1 − ζ²)) for ζ < 1.

/// Returns f_n for stiffness `kn`, overlap δ, normal velocity v_n and damping coefficient c_n.
#[inline(always)]
pub fn normal(kn: f64, overlap_m: f64, vn_m_s: f64, cn_n_s_m: f64) -> f64 {
    kn * overlap_m - cn_n_s_m * vn_m_s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spring_force_is_kn_times_overlap_at_rest() {
        let f = normal(1000.0, 1e-4, 0.0, 31.6);
        assert!((f - 0.1).abs() < 1e-15);
    }

    #[test]
    fn dashpot_opposes_separation_with_critical_coefficient() {
        // zeta = 1, m = 1 kg, k = 100 N/m: c = 2·sqrt(m·k) = 20 N·s/m; v_n = 0.5 m/s → −10 N.
        let c = crate::contact::damping_coefficient(1.0, 1.0, 100.0);
        let f = normal(100.0, 0.0, 0.5, c);
        assert!((f + 10.0).abs() < 1e-12);
    }
}
