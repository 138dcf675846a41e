//! The modified normal law of Oida & Ohkubo ("Application of DEM to simulate interaction between
//! soil and tire lug"): the normal spring acts as a compression spring while the discs approach and
//! as a tension spring while they move apart, so that the normal force always opposes the relative
//! normal displacement; it represents the adhesion of a cohesive soil. No force acts once the discs
//! no longer overlap.
//!
//! # Equations implemented
//! Let d be the centre distance, R = r_i + r_j, kn the compression and kt = `tension_ratio`·kn the
//! tension stiffness, ε = `reversal_tolerance`·R/2 the reversal dead band. Each contact carries
//! d_min (the smallest d reached since the contact began) and a mode with its turning point d_turn.
//!
//! 1. Contact begins (first step with d < R): d_min = d, mode = compression, d_turn = d.
//! 2. Every step in overlap: d_min ← min(d_min, d).
//! 3. Reversal, by displacement against the current direction:
//!    * compression: d_turn ← min(d_turn, d); if d > d_turn + ε → tension, d_turn = d;
//!    * tension: d_turn ← max(d_turn, d); if d < d_turn − ε → compression, d_turn = d.
//! 4. Force (> 0 repulsive), with c(k) = 2·ζ·sqrt(m_eff·k):
//!    * compression: f_n = kn·(R − d) − c(kn)·v_n        (natural length R);
//!    * tension:     f_n = −kt·(d − d_min) − c(kt)·v_n   (natural length d_min).
//! 5. d ≥ R: f_n = 0 and the history is cleared; a later touch is a new contact.
//!
//! When the motion reverses from approach to separation the force therefore jumps from kn·(R − d_min)
//! (repulsive) to about zero and then grows as a pull; when it reverses back the compression spring
//! (natural length R) takes over again. With ε = 0 and no damping, one cycle (press to d_min, pull
//! apart) dissipates ½·(kn + kt)·(R − d_min)²: the compression energy is never returned and the work
//! done against the tension spring is lost at separation.

use super::{damping_coefficient, PairContact, PairHistory};
use crate::params::ContactParams;

/// Returns f_n and advances the contact's mode and d_min.
#[inline(always)]
pub fn normal(p: &ContactParams, c: &PairContact, h: &mut PairHistory, tolerance_m: f64) -> f64 {
    let d = c.d_m;
    if h.d_min_m == 0.0 {
        h.d_min_m = d;
        h.turn_m = -d;
    }
    if d < h.d_min_m {
        h.d_min_m = d;
    }
    if h.turn_m < 0.0 {
        let turn = (-h.turn_m).min(d);
        h.turn_m = if d > turn + tolerance_m { d } else { -turn };
    } else {
        let turn = h.turn_m.max(d);
        h.turn_m = if d < turn - tolerance_m { -d } else { turn };
    }
    if h.turn_m < 0.0 {
        let k = c.kn_n_m;
        let cd = damping_coefficient(p.damping_ratio, c.m_eff_kg, k);
        k * (c.r_sum_m - d) - cd * c.vn_m_s
    } else {
        let k = p.tension_ratio * c.kn_n_m;
        let cd = damping_coefficient(p.damping_ratio, c.m_eff_kg, k);
        -k * (d - h.d_min_m) - cd * c.vn_m_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn contact(d: f64) -> PairContact {
        PairContact {
            d_m: d,
            r_sum_m: 0.004,
            r_eff_m: 0.001,
            vn_m_s: 0.0,
            vt_m_s: 0.0,
            spin_rel_rad_s: 0.0,
            m_eff_kg: 1e-3,
            kn_n_m: 1000.0,
        }
    }

    fn params() -> ContactParams {
        ContactParams {
            damping_ratio: 0.0,
            tension_ratio: 0.5,
            reversal_tolerance: 0.0,
            ..ContactParams::default()
        }
    }

    #[test]
    fn compression_uses_natural_length_r_sum_while_approaching() {
        let mut h = PairHistory::EMPTY;
        let f = normal(&params(), &contact(0.0039), &mut h, 0.0);
        assert!((f - 1000.0 * 1e-4).abs() < 1e-12, "f = {f}");
        let f = normal(&params(), &contact(0.0038), &mut h, 0.0);
        assert!((f - 0.2).abs() < 1e-12);
    }

    #[test]
    fn tension_uses_natural_length_d_min_while_separating() {
        let mut h = PairHistory::EMPTY;
        normal(&params(), &contact(0.0039), &mut h, 0.0);
        normal(&params(), &contact(0.0036), &mut h, 0.0);
        let f = normal(&params(), &contact(0.0037), &mut h, 0.0);
        // tension 500 N/m · (0.0037 − 0.0036) = 0.05 N, attractive
        assert!((f + 0.05).abs() < 1e-12, "f = {f}");
    }

    #[test]
    fn re_approach_switches_back_to_compression_with_natural_length_r_sum() {
        let mut h = PairHistory::EMPTY;
        for d in [0.0039, 0.0036, 0.0038, 0.0037] {
            normal(&params(), &contact(d), &mut h, 0.0);
        }
        let f = normal(&params(), &contact(0.00365), &mut h, 0.0);
        assert!((f - 1000.0 * (0.004 - 0.00365)).abs() < 1e-12, "f = {f}");
        assert!((h.d_min_m - 0.0036).abs() < 1e-15);
    }

    #[test]
    fn dead_band_keeps_compression_for_sub_tolerance_rebound() {
        let mut h = PairHistory::EMPTY;
        normal(&params(), &contact(0.0038), &mut h, 1e-6);
        let f = normal(&params(), &contact(0.0038 + 5e-7), &mut h, 1e-6);
        assert!(f > 0.19, "still compression: f = {f}");
        let f = normal(&params(), &contact(0.0038 + 2e-6), &mut h, 1e-6);
        assert!(f < 0.0, "tension after the dead band: f = {f}");
    }
}
