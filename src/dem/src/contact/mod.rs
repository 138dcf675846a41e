//! Contact laws between two discs, and between a disc and a rigid wall.
//!
//! # Frame and sign conventions (2D, z out of the plane)
//! For a contact between body *i* (a disc) and body *j* (a disc or a wall), n is the unit vector
//! from i's centre towards j, t = ẑ × n = (−n_y, n_x). The relative velocity of j with respect to i
//! at the contact point is
//!
//! v_rel = v_j − v_i − (ω_i·r_i + ω_j·r_j)·t           (disc–disc; a wall has v_j = 0, r_j·ω_j = 0)
//!
//! with v_n = v_rel·n (> 0: separating) and v_t = v_rel·t. The laws return the scalar normal force
//! f_n (> 0: repulsive) and tangential force f_t, and the force and torque on i are
//!
//! F_i = −f_n·n + f_t·t,   τ_i = r_i·f_t + M_r,
//! F_j = −F_i,             τ_j = r_j·f_t − M_r,
//!
//! M_r being the rolling-resistance torque on i. Every law lives in its own file with its equations.

pub mod coulomb_tangential;
pub mod linear_spring_dashpot;
pub mod oida_ohkubo_adhesive;
pub mod rolling_resistance;

use serde::{Deserialize, Serialize};

use crate::params::ContactParams;

/// History that a disc–disc contact carries from step to step (and across neighbour-list rebuilds).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[repr(C)]
pub struct PairHistory {
    /// Tangential spring elongation ξ (m), along t.
    pub xi_m: f64,
    /// Smallest centre distance reached in this contact (m); 0 = no contact yet.
    pub d_min_m: f64,
    /// Elastic–plastic rolling torque on i (N·m).
    pub roll_nm: f64,
}

impl PairHistory {
    /// History of a pair that is not in contact.
    pub const EMPTY: PairHistory = PairHistory {
        xi_m: 0.0,
        d_min_m: 0.0,
        roll_nm: 0.0,
    };

    /// The contact's history with i and j swapped (used when a spatial sort reorders discs):
    /// n and t both flip, so v_t and ξ keep their sign; the rolling torque on i becomes that on j.
    pub fn swapped(self) -> PairHistory {
        PairHistory {
            roll_nm: -self.roll_nm,
            ..self
        }
    }
}

/// Per-step constants of the contact law, derived once from [`ContactParams`] so that the pair
/// kernel multiplies instead of taking square roots: every damping coefficient is the normal one,
/// c_n = 2·ζ·sqrt(m_eff·kn), times sqrt(k/kn) for the spring k acting.
#[derive(Debug, Clone, Copy)]
pub struct LawFactors {
    /// The parameters themselves.
    pub p: ContactParams,
    /// sqrt(ks/kn): tangential over normal damping.
    pub ct_over_cn: f64,
    /// sqrt(kt/kn): damping of the literal law's tension spring.
    pub c_tension_over_cn: f64,
    /// sqrt((kn + kt)/kn): damping of the continuous law behind the closest approach.
    pub c_behind_over_cn: f64,
    /// The bond's pull per metre of radii sum, σ_b·t/2 (N/m): F_b = this·(r_i + r_j)
    /// ([`crate::params`]); 0 without a bond or without a thickness ([`LawFactors::new`]).
    pub bond_n_per_m: f64,
}

impl LawFactors {
    /// The factors of `p`, without its bond (which needs the slice's thickness:
    /// [`LawFactors::in_slice`]).
    pub fn new(p: &ContactParams) -> LawFactors {
        LawFactors {
            p: *p,
            ct_over_cn: p.tangential_ratio.sqrt(),
            c_tension_over_cn: p.tension_ratio.sqrt(),
            c_behind_over_cn: (1.0 + p.tension_ratio).sqrt(),
            bond_n_per_m: 0.0,
        }
    }

    /// The factors of `p` in a slice `thickness_m` thick, its bond included.
    pub fn in_slice(p: &ContactParams, thickness_m: f64) -> LawFactors {
        LawFactors {
            bond_n_per_m: 0.5 * p.bond_pa * thickness_m,
            ..LawFactors::new(p)
        }
    }
}

/// The kinematics and constants of one disc–disc contact in overlap, as the pair kernel sees it.
#[derive(Debug, Clone, Copy)]
pub struct PairContact {
    /// Centre distance d (m), 0 < d < r_i + r_j.
    pub d_m: f64,
    /// Sum of radii r_i + r_j (m).
    pub r_sum_m: f64,
    /// Effective radius r_i·r_j/(r_i + r_j) (m), for rolling resistance.
    pub r_eff_m: f64,
    /// Relative normal velocity v_n (m/s), > 0 separating.
    pub vn_m_s: f64,
    /// Relative tangential velocity v_t (m/s).
    pub vt_m_s: f64,
    /// Relative spin ω_i − ω_j (rad/s).
    pub spin_rel_rad_s: f64,
    /// Compression stiffness of the pair (N/m).
    pub kn_n_m: f64,
    /// Normal damping coefficient c_n = 2·ζ·sqrt(m_eff·kn) (N·s/m).
    pub cn_n_s_m: f64,
}

/// What a contact law returns.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactForce {
    /// Normal force f_n (N), > 0 repulsive.
    pub fn_n: f64,
    /// Tangential force f_t on i along t (N).
    pub ft_n: f64,
    /// Rolling-resistance torque on i (N·m).
    pub mr_nm: f64,
}

/// Compile-time law codes for [`disc_disc_for`]: the world's pair loop is compiled once per law,
/// so that the law's branch is decided outside the loop.
pub mod law_code {
    /// [`crate::ContactLaw::Conventional`].
    pub const CONVENTIONAL: u8 = 0;
    /// [`crate::ContactLaw::Modified`].
    pub const MODIFIED: u8 = 1;
    /// [`crate::ContactLaw::ModifiedContinuous`].
    pub const MODIFIED_CONTINUOUS: u8 = 2;

    /// The code of `law`.
    pub fn of(law: crate::ContactLaw) -> u8 {
        match law {
            crate::ContactLaw::Conventional => CONVENTIONAL,
            crate::ContactLaw::Modified => MODIFIED,
            crate::ContactLaw::ModifiedContinuous => MODIFIED_CONTINUOUS,
        }
    }
}

/// Evaluates one disc–disc contact in overlap and advances its history by `dt_s`.
#[inline(always)]
pub fn disc_disc(f: &LawFactors, c: &PairContact, h: &mut PairHistory, dt_s: f64) -> ContactForce {
    use law_code::*;
    let rolling = !matches!(f.p.rolling, crate::params::RollingResistance::Off);
    match (law_code::of(f.p.law), rolling) {
        (CONVENTIONAL, false) => disc_disc_for::<CONVENTIONAL, false>(f, c, h, dt_s),
        (CONVENTIONAL, true) => disc_disc_for::<CONVENTIONAL, true>(f, c, h, dt_s),
        (MODIFIED, false) => disc_disc_for::<MODIFIED, false>(f, c, h, dt_s),
        (MODIFIED, true) => disc_disc_for::<MODIFIED, true>(f, c, h, dt_s),
        (_, false) => disc_disc_for::<MODIFIED_CONTINUOUS, false>(f, c, h, dt_s),
        (_, true) => disc_disc_for::<MODIFIED_CONTINUOUS, true>(f, c, h, dt_s),
    }
}

/// [`disc_disc`] for a law (and rolling resistance on or off) fixed at compile time; `f.p.law`
/// must be the law of `LAW`.
#[inline(always)]
pub fn disc_disc_for<const LAW: u8, const ROLLING: bool>(
    f: &LawFactors,
    c: &PairContact,
    h: &mut PairHistory,
    dt_s: f64,
) -> ContactForce {
    let p = &f.p;
    let fn_n = match LAW {
        law_code::CONVENTIONAL => {
            linear_spring_dashpot::normal(c.kn_n_m, c.r_sum_m - c.d_m, c.vn_m_s, c.cn_n_s_m)
        }
        law_code::MODIFIED => oida_ohkubo_adhesive::normal(f, c, h),
        _ => oida_ohkubo_adhesive::normal_continuous(f, c, h),
    };
    // the bond's pull while the discs overlap (crate::params); without one the law's force as is
    let fn_n = if f.bond_n_per_m > 0.0 {
        fn_n - f.bond_n_per_m * c.r_sum_m
    } else {
        fn_n
    };
    let ks = p.tangential_ratio * c.kn_n_m;
    let ft_n = coulomb_tangential::force(
        ks,
        p.friction_disc,
        fn_n,
        c.vt_m_s,
        f.ct_over_cn * c.cn_n_s_m,
        &mut h.xi_m,
        dt_s,
    );
    let mr_nm = if ROLLING {
        rolling_resistance::torque(&p.rolling, c, ks, fn_n, &mut h.roll_nm, dt_s)
    } else {
        0.0
    };
    ContactForce { fn_n, ft_n, mr_nm }
}

/// Evaluates a disc–wall contact (conventional law, walls are rigid) and advances the tangential
/// spring `xi_m`. `overlap_m` > 0; velocities as in the module docs with the wall at rest or moving.
/// `zeta` is the contact's damping ratio: the bin's walls and the wheel each have their own
/// (see [`ContactParams::wall_damping_ratio`]), so it is given apart from `p`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn disc_wall(
    p: &ContactParams,
    zeta: f64,
    friction: f64,
    kn_n_m: f64,
    m_kg: f64,
    overlap_m: f64,
    vn_m_s: f64,
    vt_m_s: f64,
    xi_m: &mut f64,
    dt_s: f64,
) -> ContactForce {
    let cn = damping_coefficient(zeta, m_kg, kn_n_m);
    let fn_n = linear_spring_dashpot::normal(kn_n_m, overlap_m, vn_m_s, cn);
    let ks = p.tangential_ratio * kn_n_m;
    let ft_n = coulomb_tangential::force(
        ks,
        friction,
        fn_n,
        vt_m_s,
        cn * p.tangential_ratio.sqrt(),
        xi_m,
        dt_s,
    );
    ContactForce {
        fn_n,
        ft_n,
        mr_nm: 0.0,
    }
}

/// c = 2·ζ·sqrt(m·k): the viscous coefficient of a spring k acting on mass m.
#[inline(always)]
pub fn damping_coefficient(zeta: f64, m_kg: f64, k_n_m: f64) -> f64 {
    2.0 * zeta * (m_kg * k_n_m).sqrt()
}
