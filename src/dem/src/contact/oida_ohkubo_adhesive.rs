//! The modified normal law of Oida & Ohkubo ("Application of DEM to simulate interaction between
//! soil and tire lug"), which adds a tension spring to represent the adhesion of a cohesive soil,
//! in two forms. Notation: d the centre distance, R = r_i + r_j, δ = R − d > 0 (overlap; no force at
//! all once δ ≤ 0, and the history is then cleared), kn the compression and kt = `tension_ratio`·kn
//! the tension stiffness, d_min the smallest d reached since the contact began, v_n the relative
//! normal velocity (> 0 separating), c(k) = 2·ζ·sqrt(m_eff·k). f_n > 0 is repulsive.
//!
//! # `modified`: the seed's law to the letter
//! The normal spring is a compression spring (natural length R) while the discs approach and a
//! tension spring (natural length d_min) while they move apart; "approach" and "move apart" are the
//! sign of v_n at this step:
//!
//! * v_n ≤ 0: f_n = kn·(R − d) − c(kn)·v_n
//! * v_n > 0: f_n = −kt·(d − d_min) − c(kt)·v_n
//!
//! When the motion reverses from approach to separation the force jumps from kn·(R − d_min)
//! (repulsive) to about zero and then grows as a pull; when it reverses back, the compression
//! spring with natural length R takes over again at once. Undamped, a press to d_min followed by a
//! pull apart dissipates ½·(kn + kt)·(R − d_min)².
//!
//! This law cannot hold a loaded contact at rest: at rest v_n is round-off noise, and every sign
//! change switches the force between the full load and zero. A settled bed switched to it starts
//! to rattle and creep from a single kick and never comes back to rest (measured with
//! `cargo run --release -p lugdem-dem --example law_stability`).
//!
//! # `modified_continuous`: the same two springs, without the jumps (the presets' law)
//! The compression spring (natural length R) acts throughout the overlap, and the tension spring
//! (natural length d_min) acts whenever the pair has moved apart from its closest approach:
//!
//! f_n = kn·(R − d) − kt·(d − d_min) − c·v_n,   c = c(kn) at d = d_min, c(kn + kt) for d > d_min.
//!
//! First loading follows kn·δ; unloading and reloading follow the steeper line of slope kn + kt
//! through the turning point, which crosses zero before separation, so the contact pulls
//! (adhesion) over the last kn/(kn + kt) of its unloading, up to kt·(R − d_min) just before it
//! parts. The force is continuous, so resting contacts stay at rest. Undamped, a press to d_min
//! followed by a pull apart dissipates ½·kt·(R − d_min)².

use super::{LawFactors, PairContact, PairHistory};

/// The literal law: returns f_n and advances d_min.
#[inline(always)]
pub fn normal(f: &LawFactors, c: &PairContact, h: &mut PairHistory) -> f64 {
    let d = c.d_m;
    if h.d_min_m == 0.0 || d < h.d_min_m {
        h.d_min_m = d;
    }
    let kn = c.kn_n_m;
    if c.vn_m_s <= 0.0 {
        kn * (c.r_sum_m - d) - c.cn_n_s_m * c.vn_m_s
    } else {
        let kt = f.p.tension_ratio * kn;
        -kt * (d - h.d_min_m) - f.c_tension_over_cn * c.cn_n_s_m * c.vn_m_s
    }
}

/// The continuous variant: f_n = kn·(R − d) − kt·(d − d_min) − c·v_n, with c = c(kn) at the loading
/// front (d = d_min) and c(kn + kt) behind it.
#[inline(always)]
pub fn normal_continuous(f: &LawFactors, c: &PairContact, h: &mut PairHistory) -> f64 {
    let d = c.d_m;
    if h.d_min_m == 0.0 || d < h.d_min_m {
        h.d_min_m = d;
    }
    let kn = c.kn_n_m;
    let stretch = d - h.d_min_m;
    let (kt, c_factor) = if stretch > 0.0 {
        (f.p.tension_ratio * kn, f.c_behind_over_cn)
    } else {
        (0.0, 1.0)
    };
    kn * (c.r_sum_m - d) - kt * stretch - c_factor * c.cn_n_s_m * c.vn_m_s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{ContactLaw, ContactParams};

    fn contact(d: f64, vn: f64) -> PairContact {
        PairContact {
            d_m: d,
            r_sum_m: 0.004,
            r_eff_m: 0.001,
            vn_m_s: vn,
            vt_m_s: 0.0,
            spin_rel_rad_s: 0.0,
            kn_n_m: 1000.0,
            cn_n_s_m: 0.0,
        }
    }

    fn params() -> LawFactors {
        LawFactors::new(&ContactParams {
            law: ContactLaw::Modified,
            damping_ratio: 0.0,
            tension_ratio: 0.5,
            ..ContactParams::default()
        })
    }

    #[test]
    fn literal_compression_uses_natural_length_r_sum_while_approaching() {
        let mut h = PairHistory::EMPTY;
        let f = normal(&params(), &contact(0.0039, -0.1), &mut h);
        assert!((f - 1000.0 * 1e-4).abs() < 1e-12, "f = {f}");
        let f = normal(&params(), &contact(0.0038, -0.1), &mut h);
        assert!((f - 0.2).abs() < 1e-12);
    }

    #[test]
    fn literal_tension_uses_natural_length_d_min_while_separating() {
        let mut h = PairHistory::EMPTY;
        normal(&params(), &contact(0.0039, -0.1), &mut h);
        normal(&params(), &contact(0.0036, -0.1), &mut h);
        let f = normal(&params(), &contact(0.0037, 0.1), &mut h);
        // tension 500 N/m · (0.0037 − 0.0036) = 0.05 N, attractive
        assert!((f + 0.05).abs() < 1e-12, "f = {f}");
    }

    #[test]
    fn literal_re_approach_switches_back_to_compression_with_natural_length_r_sum() {
        let mut h = PairHistory::EMPTY;
        normal(&params(), &contact(0.0036, -0.1), &mut h);
        normal(&params(), &contact(0.0038, 0.1), &mut h);
        let f = normal(&params(), &contact(0.0037, -0.1), &mut h);
        assert!((f - 1000.0 * (0.004 - 0.0037)).abs() < 1e-12, "f = {f}");
        assert!((h.d_min_m - 0.0036).abs() < 1e-15);
    }

    #[test]
    fn continuous_force_adds_the_tension_spring_behind_the_closest_approach() {
        let mut h = PairHistory::EMPTY;
        let f = normal_continuous(&params(), &contact(0.0036, -0.1), &mut h);
        assert!((f - 0.4).abs() < 1e-12, "virgin loading kn·δ: {f}");
        // moving apart by 0.1 mm: kn·(R − d) − kt·(d − d_min) = 0.3 − 0.05
        let f = normal_continuous(&params(), &contact(0.0037, 0.1), &mut h);
        assert!((f - 0.25).abs() < 1e-12, "{f}");
        // reloading follows the same line: no jump when the motion reverses
        let f_back = normal_continuous(&params(), &contact(0.0037, -0.1), &mut h);
        assert!((f_back - f).abs() < 1e-12);
        // just before parting: pull of kt·(R − d_min) = 0.2 N
        let f = normal_continuous(&params(), &contact(0.004 - 1e-12, 0.1), &mut h);
        assert!((f + 0.2).abs() < 1e-8, "{f}");
    }
}
