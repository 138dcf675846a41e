//! The pair kernel: the contact force of each listed disc–disc pair, scalar or four pairs at a
//! time with AVX2.
//!
//! For a pair (i, j) with d = |x_j − x_i| < r_i + r_j, n = (x_j − x_i)/d, t = (−n_y, n_x):
//!
//! v_rel = v_j − v_i − (ω_i·r_i + ω_j·r_j)·t,   v_n = v_rel·n,   v_t = v_rel·t,
//!
//! f_n from the normal law ([`crate::contact`]), f_t from the Coulomb-capped tangential spring, and
//! the force on i F_i = −f_n·n + f_t·t. A pair not in overlap gets no force and an empty history.
//!
//! # Why two kernels, and why they agree bit for bit
//! The scalar chain (sqrt, division, the law, the Coulomb cap) is latency-bound: each pair waits
//! for its own square root and division. The AVX2 kernel evaluates four pairs in one chain of
//! 256-bit operations, the branches of the laws taken as blends of both sides. Every lane does
//! the same IEEE operations in the same order as the scalar code (sqrt and division are correctly
//! rounded, there is no fused multiply–add, comparisons treat NaN as the scalar `if` does), so
//! both kernels give bitwise the same forces and histories; a test asserts it, and the choice is
//! made at run time (`is_x86_feature_detected!`), the scalar kernel serving machines without AVX2,
//! the literal `modified` law, the constant-torque rolling resistance, and the last pairs of a
//! chunk that do not fill four lanes. The spring models of rolling resistance (`elastic_plastic`,
//! `epsd2`) run in the vector kernel too: kr (the scalar's product order), the increment
//! −kr·Δω·dt and the cap μr·r*·|f_n| as two blends in `f64::clamp`'s order.

use crate::contact::{disc_disc_for, LawFactors, PairContact, PairHistory};
use crate::disc::Disc;

/// The force of one pair, as the pair pass leaves it for the disc pass.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[repr(C)]
pub(crate) struct PairForce {
    /// Force on i (N).
    pub fx: f64,
    pub fy: f64,
    /// Tangential force f_t (N), for the torques r·f_t.
    pub ft: f64,
    /// Rolling torque on i (N·m).
    pub mr: f64,
}

/// Constants of one listed pair, fixed between neighbour-list builds.
#[derive(Debug, Clone, Copy, Default)]
#[repr(C)]
pub(crate) struct PairConst {
    /// Compression stiffness 2·kn_i·kn_j/(kn_i + kn_j) (N/m).
    pub kn: f64,
    /// Normal damping coefficient 2·ζ·sqrt(m_eff·kn) (N·s/m).
    pub cn: f64,
}

/// The listed pairs of one chunk, with their constants, forces and histories (equal lengths).
pub(crate) struct PairChunk<'a> {
    pub pi: &'a [u32],
    pub pj: &'a [u32],
    pub consts: &'a [PairConst],
    pub forces: &'a mut [PairForce],
    pub hists: &'a mut [PairHistory],
}

/// Evaluates every pair of `chunk` under law `LAW` ([`crate::contact::law_code`]), with the AVX2
/// kernel where it applies and `vector` allows it, else the scalar one; both give the same bits.
pub(crate) fn pair_chunk<const LAW: u8, const ROLLING: bool>(
    discs: &[Disc],
    chunk: PairChunk<'_>,
    law: &LawFactors,
    dt: f64,
    vector: bool,
) {
    let n = chunk.forces.len();
    assert!(
        chunk.pi.len() == n
            && chunk.pj.len() == n
            && chunk.consts.len() == n
            && chunk.hists.len() == n,
        "a pair chunk's arrays have one entry per pair"
    );
    let mut chunk = chunk;
    let done = if vector {
        avx2::run::<LAW, ROLLING>(discs, &mut chunk, law, dt)
    } else {
        0
    };
    let PairChunk {
        pi,
        pj,
        consts,
        forces,
        hists,
    } = chunk;
    for k in done..n {
        forces[k] = pair_force::<LAW, ROLLING>(
            &discs[pi[k] as usize],
            &discs[pj[k] as usize],
            consts[k],
            law,
            &mut hists[k],
            dt,
        );
    }
}

/// Whether this machine runs the AVX2 kernel.
pub(crate) fn vector_available() -> bool {
    avx2::available()
}

/// The scalar kernel: the force of the pair (a, b) with constants `pc`; advances its history.
#[inline(always)]
fn pair_force<const LAW: u8, const ROLLING: bool>(
    a: &Disc,
    b: &Disc,
    pc: PairConst,
    law: &LawFactors,
    h: &mut PairHistory,
    dt: f64,
) -> PairForce {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let r_sum = a.r + b.r;
    let d2 = dx * dx + dy * dy;
    if d2 >= r_sum * r_sum {
        *h = PairHistory::EMPTY;
        return PairForce::default();
    }
    let d = d2.sqrt();
    let (nx, ny) = if d > 1e-12 * r_sum {
        let inv_d = 1.0 / d;
        (dx * inv_d, dy * inv_d)
    } else {
        (1.0, 0.0)
    };
    let (tx, ty) = (-ny, nx);
    let spin = a.w * a.r + b.w * b.r;
    let rvx = b.vx - a.vx - spin * tx;
    let rvy = b.vy - a.vy - spin * ty;
    let contact = PairContact {
        d_m: d,
        r_sum_m: r_sum,
        r_eff_m: if ROLLING { a.r * b.r / r_sum } else { 0.0 },
        vn_m_s: rvx * nx + rvy * ny,
        vt_m_s: rvx * tx + rvy * ty,
        spin_rel_rad_s: a.w - b.w,
        kn_n_m: pc.kn,
        cn_n_s_m: pc.cn,
    };
    let cf = disc_disc_for::<LAW, ROLLING>(law, &contact, h, dt);
    PairForce {
        fx: -cf.fn_n * nx + cf.ft_n * tx,
        fy: -cf.fn_n * ny + cf.ft_n * ty,
        ft: cf.ft_n,
        mr: cf.mr_nm,
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    //! Four pairs per iteration in 256-bit registers. Disc fields are gathered from the 64-byte
    //! records by index; forces are written back as four 32-byte records after a 4×4 transpose.

    use core::arch::x86_64::*;

    use super::{PairChunk, PairConst, PairForce};
    use crate::contact::{law_code, LawFactors, PairHistory};
    use crate::disc::Disc;
    use crate::params::RollingResistance;

    /// The rolling spring of the vector kernel: kr = `factor`·(kn or ks)·r*² ... as the scalar
    /// [`crate::contact::rolling_resistance::torque`] forms it, or a given kr.
    #[derive(Clone, Copy)]
    enum RollingSpring {
        /// kr = 2.25·kn·μr·μr·r*·r*, in that order.
        ElasticPlastic { mu_r: f64 },
        /// kr given.
        Given { mu_r: f64, kr: f64 },
        /// kr = ks·r*·r*.
        Epsd2 { mu_r: f64 },
    }

    impl RollingSpring {
        /// The vector kernel's form of `model`; None for the models it leaves to the scalar one.
        fn of(model: &RollingResistance) -> Option<RollingSpring> {
            match *model {
                RollingResistance::ElasticPlastic {
                    mu_r,
                    kr_nm_rad: None,
                } => Some(RollingSpring::ElasticPlastic { mu_r }),
                RollingResistance::ElasticPlastic {
                    mu_r,
                    kr_nm_rad: Some(kr),
                } => Some(RollingSpring::Given { mu_r, kr }),
                RollingResistance::Epsd2 { mu_r } => Some(RollingSpring::Epsd2 { mu_r }),
                RollingResistance::Off | RollingResistance::ConstantTorque { .. } => None,
            }
        }

        fn mu_r(self) -> f64 {
            match self {
                RollingSpring::ElasticPlastic { mu_r }
                | RollingSpring::Given { mu_r, .. }
                | RollingSpring::Epsd2 { mu_r } => mu_r,
            }
        }
    }

    /// Offsets (in f64) of the fields in a [`Disc`] record.
    const X: usize = 0;
    const Y: usize = 1;
    const VX: usize = 2;
    const VY: usize = 3;
    const W: usize = 4;
    const R: usize = 5;
    const _: () = assert!(std::mem::size_of::<Disc>() == 64);
    const _: () = assert!(std::mem::size_of::<PairForce>() == 32);
    const _: () = assert!(std::mem::size_of::<PairConst>() == 16);
    const _: () = assert!(std::mem::size_of::<PairHistory>() == 24);

    pub(super) fn available() -> bool {
        std::is_x86_feature_detected!("avx2")
    }

    /// Evaluates the longest multiple-of-four prefix of `chunk` (all indices checked against
    /// `discs` first) and returns its length; 0 without AVX2, for the literal law, or when an
    /// index is out of range (the scalar kernel then evaluates, and panics on, everything).
    pub(super) fn run<const LAW: u8, const ROLLING: bool>(
        discs: &[Disc],
        chunk: &mut PairChunk<'_>,
        law: &LawFactors,
        dt: f64,
    ) -> usize {
        if LAW == law_code::MODIFIED || !available() {
            return 0;
        }
        let rolling = if ROLLING {
            match RollingSpring::of(&law.p.rolling) {
                Some(spring) => Some(spring),
                None => return 0,
            }
        } else {
            None
        };
        let n = discs.len();
        let quads = chunk.forces.len() / 4 * 4;
        // the gathers below read discs[pi[k]] and discs[pj[k]] unchecked
        let in_range = chunk.pi[..quads]
            .iter()
            .chain(&chunk.pj[..quads])
            .fold(0u32, |m, &i| m.max(i));
        if quads == 0 || in_range as usize >= n {
            return 0;
        }
        // SAFETY: AVX2 is present (checked above); every index is < discs.len() and every slice
        // holds at least `quads` entries (checked above and by `pair_chunk`).
        unsafe { quads_avx2::<LAW, ROLLING>(discs, chunk, quads, law, rolling, dt) };
        quads
    }

    /// # Safety
    /// AVX2 must be present, every `pi[k]`, `pj[k]` (k < `quads`) below `discs.len()`, and every
    /// slice of `chunk` at least `quads` long.
    #[target_feature(enable = "avx2")]
    unsafe fn quads_avx2<const LAW: u8, const ROLLING: bool>(
        discs: &[Disc],
        chunk: &mut PairChunk<'_>,
        quads: usize,
        law: &LawFactors,
        rolling: Option<RollingSpring>,
        dt: f64,
    ) {
        let base = discs.as_ptr() as *const f64;
        let pi = chunk.pi.as_ptr();
        let pj = chunk.pj.as_ptr();
        let consts = chunk.consts.as_ptr() as *const f64;
        let forces = chunk.forces.as_mut_ptr() as *mut f64;
        let hists = chunk.hists.as_mut_ptr() as *mut f64;

        let sign = _mm256_set1_pd(-0.0);
        let zero = _mm256_setzero_pd();
        let one = _mm256_set1_pd(1.0);
        let tiny = _mm256_set1_pd(1e-12);
        let dt_v = _mm256_set1_pd(dt);
        let p = &law.p;
        let tension = _mm256_set1_pd(p.tension_ratio);
        let behind = _mm256_set1_pd(law.c_behind_over_cn);
        let tangential = _mm256_set1_pd(p.tangential_ratio);
        let ct_over_cn = _mm256_set1_pd(law.ct_over_cn);
        let mu = _mm256_set1_pd(p.friction_disc);
        let mu_r = _mm256_set1_pd(rolling.map_or(0.0, RollingSpring::mu_r));
        let ep_factor = _mm256_set1_pd(2.25);
        // stride of a history record (3 f64) across the four lanes
        let hist_idx = _mm256_set_epi64x(9, 6, 3, 0);

        let mut k = 0;
        while k < quads {
            // disc indices ×8: offsets in f64 of the records
            let vi = _mm256_slli_epi64::<3>(_mm256_cvtepu32_epi64(_mm_loadu_si128(
                pi.add(k) as *const __m128i
            )));
            let vj = _mm256_slli_epi64::<3>(_mm256_cvtepu32_epi64(_mm_loadu_si128(
                pj.add(k) as *const __m128i
            )));
            let ax = _mm256_i64gather_pd::<8>(base.add(X), vi);
            let ay = _mm256_i64gather_pd::<8>(base.add(Y), vi);
            let ar = _mm256_i64gather_pd::<8>(base.add(R), vi);
            let bx = _mm256_i64gather_pd::<8>(base.add(X), vj);
            let by = _mm256_i64gather_pd::<8>(base.add(Y), vj);
            let br = _mm256_i64gather_pd::<8>(base.add(R), vj);
            let dx = _mm256_sub_pd(bx, ax);
            let dy = _mm256_sub_pd(by, ay);
            let r_sum = _mm256_add_pd(ar, br);
            let d2 = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
            // in overlap unless d² ≥ R² (NaN counts as overlap, as in the scalar `if`)
            let touch = _mm256_cmp_pd::<_CMP_NGE_UQ>(d2, _mm256_mul_pd(r_sum, r_sum));
            let h = hists.add(3 * k);
            let f = forces.add(4 * k);
            if _mm256_movemask_pd(touch) == 0 {
                // no pair in overlap: no force, empty histories (12 f64, contiguous)
                for q in 0..4 {
                    _mm256_storeu_pd(f.add(4 * q), zero);
                }
                for q in 0..3 {
                    _mm256_storeu_pd(h.add(4 * q), zero);
                }
                k += 4;
                continue;
            }
            let d = _mm256_sqrt_pd(d2);
            let far = _mm256_cmp_pd::<_CMP_GT_OQ>(d, _mm256_mul_pd(tiny, r_sum));
            let inv_d = _mm256_div_pd(one, d);
            let nx = _mm256_blendv_pd(one, _mm256_mul_pd(dx, inv_d), far);
            let ny = _mm256_and_pd(_mm256_mul_pd(dy, inv_d), far);
            let (tx, ty) = (_mm256_xor_pd(ny, sign), nx);
            let aw = _mm256_i64gather_pd::<8>(base.add(W), vi);
            let bw = _mm256_i64gather_pd::<8>(base.add(W), vj);
            let spin = _mm256_add_pd(_mm256_mul_pd(aw, ar), _mm256_mul_pd(bw, br));
            let avx = _mm256_i64gather_pd::<8>(base.add(VX), vi);
            let avy = _mm256_i64gather_pd::<8>(base.add(VY), vi);
            let bvx = _mm256_i64gather_pd::<8>(base.add(VX), vj);
            let bvy = _mm256_i64gather_pd::<8>(base.add(VY), vj);
            let rvx = _mm256_sub_pd(_mm256_sub_pd(bvx, avx), _mm256_mul_pd(spin, tx));
            let rvy = _mm256_sub_pd(_mm256_sub_pd(bvy, avy), _mm256_mul_pd(spin, ty));
            let vn = _mm256_add_pd(_mm256_mul_pd(rvx, nx), _mm256_mul_pd(rvy, ny));
            let vt = _mm256_add_pd(_mm256_mul_pd(rvx, tx), _mm256_mul_pd(rvy, ty));
            // constants: [kn0 cn0 kn1 cn1], [kn2 cn2 kn3 cn3] → kn, cn in lane order
            let c01 = _mm256_loadu_pd(consts.add(2 * k));
            let c23 = _mm256_loadu_pd(consts.add(2 * k + 4));
            let kn = _mm256_permute4x64_pd::<0b11_01_10_00>(_mm256_unpacklo_pd(c01, c23));
            let cn = _mm256_permute4x64_pd::<0b11_01_10_00>(_mm256_unpackhi_pd(c01, c23));
            let xi0 = _mm256_i64gather_pd::<8>(h, hist_idx);
            let dmin0 = _mm256_i64gather_pd::<8>(h.add(1), hist_idx);
            let roll0 = _mm256_i64gather_pd::<8>(h.add(2), hist_idx);
            let compression = _mm256_mul_pd(kn, _mm256_sub_pd(r_sum, d));
            let (fn_n, dmin) = if LAW == law_code::CONVENTIONAL {
                // f_n = kn·δ − c_n·v_n
                let fn_n = _mm256_sub_pd(compression, _mm256_mul_pd(cn, vn));
                (fn_n, dmin0)
            } else {
                // the continuous modified law: d_min ← d at a new closest approach, then
                // f_n = kn·δ − kt·(d − d_min) − c·v_n with kt, c those behind the front
                let first = _mm256_or_pd(
                    _mm256_cmp_pd::<_CMP_EQ_OQ>(dmin0, zero),
                    _mm256_cmp_pd::<_CMP_LT_OQ>(d, dmin0),
                );
                let dmin = _mm256_blendv_pd(dmin0, d, first);
                let stretch = _mm256_sub_pd(d, dmin);
                let behind_front = _mm256_cmp_pd::<_CMP_GT_OQ>(stretch, zero);
                let kt = _mm256_and_pd(_mm256_mul_pd(tension, kn), behind_front);
                let c_factor = _mm256_blendv_pd(one, behind, behind_front);
                let fn_n = _mm256_sub_pd(
                    _mm256_sub_pd(compression, _mm256_mul_pd(kt, stretch)),
                    _mm256_mul_pd(_mm256_mul_pd(c_factor, cn), vn),
                );
                (fn_n, dmin)
            };
            // Coulomb-capped tangential spring (crate::contact::coulomb_tangential)
            let ks = _mm256_mul_pd(tangential, kn);
            let ct = _mm256_mul_pd(ct_over_cn, cn);
            let xi = _mm256_add_pd(xi0, _mm256_mul_pd(vt, dt_v));
            let trial = _mm256_add_pd(_mm256_mul_pd(ks, xi), _mm256_mul_pd(ct, vt));
            let limit = _mm256_mul_pd(mu, _mm256_andnot_pd(sign, fn_n));
            let sticks = _mm256_cmp_pd::<_CMP_LE_OQ>(_mm256_andnot_pd(sign, trial), limit);
            let slid = _mm256_or_pd(_mm256_and_pd(trial, sign), _mm256_andnot_pd(sign, limit));
            let ft = _mm256_blendv_pd(slid, trial, sticks);
            let xi = _mm256_blendv_pd(_mm256_div_pd(ft, ks), xi, sticks);
            // rolling spring (crate::contact::rolling_resistance): M ← clamp(M − kr·Δω·dt,
            // −μr·r*·|f_n|, μr·r*·|f_n|), each product in the scalar code's order
            let (mr, roll) = match rolling {
                Some(spring) if ROLLING => {
                    let r_eff = _mm256_div_pd(_mm256_mul_pd(ar, br), r_sum);
                    let kr = match spring {
                        RollingSpring::ElasticPlastic { .. } => _mm256_mul_pd(
                            _mm256_mul_pd(
                                _mm256_mul_pd(
                                    _mm256_mul_pd(_mm256_mul_pd(ep_factor, kn), mu_r),
                                    mu_r,
                                ),
                                r_eff,
                            ),
                            r_eff,
                        ),
                        RollingSpring::Given { kr, .. } => _mm256_set1_pd(kr),
                        RollingSpring::Epsd2 { .. } => {
                            _mm256_mul_pd(_mm256_mul_pd(ks, r_eff), r_eff)
                        }
                    };
                    let cap =
                        _mm256_mul_pd(_mm256_mul_pd(mu_r, r_eff), _mm256_andnot_pd(sign, fn_n));
                    let spin_rel = _mm256_sub_pd(aw, bw);
                    let m = _mm256_sub_pd(roll0, _mm256_mul_pd(_mm256_mul_pd(kr, spin_rel), dt_v));
                    // f64::clamp: below the lower bound, then above the upper
                    let low = _mm256_xor_pd(cap, sign);
                    let m = _mm256_blendv_pd(m, low, _mm256_cmp_pd::<_CMP_LT_OQ>(m, low));
                    let m = _mm256_blendv_pd(m, cap, _mm256_cmp_pd::<_CMP_GT_OQ>(m, cap));
                    (m, m)
                }
                _ => (zero, roll0),
            };
            let neg_fn = _mm256_xor_pd(fn_n, sign);
            let fx = _mm256_add_pd(_mm256_mul_pd(neg_fn, nx), _mm256_mul_pd(ft, tx));
            let fy = _mm256_add_pd(_mm256_mul_pd(neg_fn, ny), _mm256_mul_pd(ft, ty));
            // pairs not in overlap: no force, empty history
            let (fx, fy, ft, mr) = (
                _mm256_and_pd(fx, touch),
                _mm256_and_pd(fy, touch),
                _mm256_and_pd(ft, touch),
                _mm256_and_pd(mr, touch),
            );
            let (xi, dmin, roll) = (
                _mm256_and_pd(xi, touch),
                _mm256_and_pd(dmin, touch),
                _mm256_and_pd(roll, touch),
            );
            // 4×4 transpose of (fx, fy, ft, mr) into four PairForce records
            let t0 = _mm256_unpacklo_pd(fx, fy);
            let t1 = _mm256_unpackhi_pd(fx, fy);
            let t2 = _mm256_unpacklo_pd(ft, mr);
            let t3 = _mm256_unpackhi_pd(ft, mr);
            _mm256_storeu_pd(f, _mm256_permute2f128_pd::<0x20>(t0, t2));
            _mm256_storeu_pd(f.add(4), _mm256_permute2f128_pd::<0x20>(t1, t3));
            _mm256_storeu_pd(f.add(8), _mm256_permute2f128_pd::<0x31>(t0, t2));
            _mm256_storeu_pd(f.add(12), _mm256_permute2f128_pd::<0x31>(t1, t3));
            // histories (xi, d_min, roll) × 4 lanes, 12 contiguous f64
            let mut lanes = [[0.0f64; 4]; 3];
            _mm256_storeu_pd(lanes[0].as_mut_ptr(), xi);
            _mm256_storeu_pd(lanes[1].as_mut_ptr(), dmin);
            _mm256_storeu_pd(lanes[2].as_mut_ptr(), roll);
            // q indexes the three lane arrays and the record offsets alike
            #[allow(clippy::needless_range_loop)]
            for q in 0..4 {
                *h.add(3 * q) = lanes[0][q];
                *h.add(3 * q + 1) = lanes[1][q];
                *h.add(3 * q + 2) = lanes[2][q];
            }
            k += 4;
        }
    }
}

#[cfg(not(target_arch = "x86_64"))]
mod avx2 {
    use super::PairChunk;
    use crate::contact::LawFactors;
    use crate::disc::Disc;

    pub(super) fn available() -> bool {
        false
    }

    pub(super) fn run<const LAW: u8, const ROLLING: bool>(
        _: &[Disc],
        _: &mut PairChunk<'_>,
        _: &LawFactors,
        _: f64,
    ) -> usize {
        0
    }
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::contact::law_code;
    use crate::params::{ContactLaw, ContactParams, RollingResistance};

    /// 4,097 pairs among 600 discs in a 6 cm square, radii 1–3 mm: about half the pairs in overlap,
    /// some coincident, with histories that stick, slide, and sit ahead of or behind the
    /// closest approach.
    /// Discs, pairs (i, j), their constants and histories.
    struct Case {
        discs: Vec<Disc>,
        pi: Vec<u32>,
        pj: Vec<u32>,
        consts: Vec<PairConst>,
        hists: Vec<PairHistory>,
    }

    fn case(seed: u64) -> Case {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut discs: Vec<Disc> = (0..600)
            .map(|_| {
                let mut d = Disc::new(
                    rng.random_range(0.0..0.06),
                    rng.random_range(0.0..0.06),
                    rng.random_range(0.001..0.003),
                    rng.random_range(1e-4..1e-3),
                );
                d.vx = rng.random_range(-0.5..0.5);
                d.vy = rng.random_range(-0.5..0.5);
                d.w = rng.random_range(-50.0..50.0);
                d
            })
            .collect();
        discs[1].x = discs[0].x;
        discs[1].y = discs[0].y;
        let (mut pi, mut pj, mut consts, mut hists) = (vec![0], vec![1], Vec::new(), Vec::new());
        while pi.len() < 4097 {
            let i = rng.random_range(0..599u32);
            let a = &discs[i as usize];
            // a partner close enough that most pairs overlap
            let j = (i + 1..600)
                .find(|&j| {
                    let b = &discs[j as usize];
                    (b.x - a.x).hypot(b.y - a.y) < 1.2 * (a.r + b.r) && rng.random_bool(0.5)
                })
                .unwrap_or(599);
            pi.push(i);
            pj.push(j);
        }
        for k in 0..pi.len() {
            let (a, b) = (&discs[pi[k] as usize], &discs[pj[k] as usize]);
            let d = (b.x - a.x).hypot(b.y - a.y);
            consts.push(PairConst {
                kn: rng.random_range(1e3..1e4),
                cn: rng.random_range(0.0..2.0),
            });
            let d_min = match k % 3 {
                0 => 0.0,
                1 => d * rng.random_range(0.9..1.0),
                _ => d * rng.random_range(1.0..1.1),
            };
            hists.push(PairHistory {
                xi_m: rng.random_range(-2e-4..2e-4),
                d_min_m: d_min,
                // half of them past a rolling spring's cap, half below
                roll_nm: rng.random_range(-1e-5..1e-5) * if k % 2 == 0 { 1.0 } else { 300.0 },
            });
        }
        Case {
            discs,
            pi,
            pj,
            consts,
            hists,
        }
    }

    fn run<const LAW: u8, const ROLLING: bool>(
        law: ContactLaw,
        rolling: RollingResistance,
        vector: bool,
    ) -> (Vec<PairForce>, Vec<PairHistory>) {
        let Case {
            discs,
            pi,
            pj,
            consts,
            mut hists,
        } = case(14);
        let mut forces = vec![PairForce::default(); pi.len()];
        let factors = LawFactors::new(&ContactParams {
            law,
            rolling,
            ..ContactParams::default()
        });
        pair_chunk::<LAW, ROLLING>(
            &discs,
            PairChunk {
                pi: &pi,
                pj: &pj,
                consts: &consts,
                forces: &mut forces,
                hists: &mut hists,
            },
            &factors,
            1e-4,
            vector,
        );
        (forces, hists)
    }

    fn assert_kernels_agree<const LAW: u8, const ROLLING: bool>(
        law: ContactLaw,
        rolling: RollingResistance,
    ) {
        let (f_s, h_s) = run::<LAW, ROLLING>(law, rolling, false);
        let (f_v, h_v) = run::<LAW, ROLLING>(law, rolling, true);
        // both sides of the Coulomb cap are exercised: |f_t| = μ·|f_n| (sliding) and below it,
        // f_n² being |F|² − f_t²
        let touching = f_s.iter().filter(|f| f.fx != 0.0 || f.fy != 0.0).count();
        let cap_ratio = |f: &PairForce| {
            f.ft * f.ft / (0.52f64.powi(2) * (f.fx * f.fx + f.fy * f.fy - f.ft * f.ft))
        };
        let sliding = f_s
            .iter()
            .filter(|f| f.ft != 0.0 && (cap_ratio(f) - 1.0).abs() < 1e-9)
            .count();
        let sticking = f_s
            .iter()
            .filter(|f| f.ft != 0.0 && cap_ratio(f) < 1.0 - 1e-6)
            .count();
        assert!(
            touching > 1000 && sliding > 100 && sticking > 100,
            "{touching} pairs in overlap, {sliding} sliding, {sticking} sticking"
        );
        for k in 0..f_s.len() {
            let bits = |f: &PairForce| [f.fx, f.fy, f.ft, f.mr].map(f64::to_bits);
            let hbits = |h: &PairHistory| [h.xi_m, h.d_min_m, h.roll_nm].map(f64::to_bits);
            assert_eq!(bits(&f_s[k]), bits(&f_v[k]), "force of pair {k}");
            assert_eq!(hbits(&h_s[k]), hbits(&h_v[k]), "history of pair {k}");
        }
    }

    #[test]
    fn vector_and_scalar_kernels_give_bitwise_equal_forces_and_histories() {
        if !vector_available() {
            eprintln!("no AVX2 on this machine: only the scalar kernel runs here");
            return;
        }
        let off = RollingResistance::Off;
        assert_kernels_agree::<{ law_code::CONVENTIONAL }, false>(ContactLaw::Conventional, off);
        assert_kernels_agree::<{ law_code::MODIFIED_CONTINUOUS }, false>(
            ContactLaw::ModifiedContinuous,
            off,
        );
    }

    #[test]
    fn the_rolling_springs_give_bitwise_equal_torques_and_histories_in_both_kernels() {
        // issue 14: elastic–plastic (kr from kn, or given) and epsd2 in the vector kernel, under
        // both laws; the torques are both capped at μr·r*·|f_n| and below it
        if !vector_available() {
            eprintln!("no AVX2 on this machine: only the scalar kernel runs here");
            return;
        }
        let models = [
            RollingResistance::ElasticPlastic {
                mu_r: 0.2,
                kr_nm_rad: None,
            },
            RollingResistance::ElasticPlastic {
                mu_r: 0.1,
                kr_nm_rad: Some(2e-3),
            },
            RollingResistance::Epsd2 { mu_r: 0.3 },
        ];
        for model in models {
            assert_kernels_agree::<{ law_code::CONVENTIONAL }, true>(
                ContactLaw::Conventional,
                model,
            );
            assert_kernels_agree::<{ law_code::MODIFIED_CONTINUOUS }, true>(
                ContactLaw::ModifiedContinuous,
                model,
            );
            let (f, _) =
                run::<{ law_code::CONVENTIONAL }, true>(ContactLaw::Conventional, model, true);
            let mu_r = match model {
                RollingResistance::ElasticPlastic { mu_r, .. }
                | RollingResistance::Epsd2 { mu_r } => mu_r,
                _ => unreachable!(),
            };
            let case = case(14);
            let (mut capped, mut below) = (0, 0);
            for (k, f) in f.iter().enumerate().filter(|(_, f)| f.mr != 0.0) {
                let (a, b) = (
                    &case.discs[case.pi[k] as usize],
                    &case.discs[case.pj[k] as usize],
                );
                let fn_abs = (f.fx * f.fx + f.fy * f.fy - f.ft * f.ft).max(0.0).sqrt();
                let cap = mu_r * (a.r * b.r / (a.r + b.r)) * fn_abs;
                if (f.mr.abs() / cap - 1.0).abs() < 1e-6 {
                    capped += 1;
                } else if f.mr.abs() < cap {
                    below += 1;
                }
            }
            assert!(
                capped > 100 && below > 100,
                "{model:?}: {capped} capped, {below} below"
            );
        }
    }
}
