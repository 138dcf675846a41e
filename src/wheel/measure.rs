//! What a run measures, and the sign conventions.
//!
//! * slip s = 1 − v/(ω·R), R the rim radius, v the forward travel speed;
//! * sinkage, two definitions, both z = (an initial bed surface height) − (lowest rim point,
//!   y_C − R), the lugs not counted, in m, sampled every step at the wheel's centre before it moves:
//!   - local (`sinkage_m`, the seed's): the surface is the initial surface profile (columns
//!     4·r_max wide, each the top of its highest disc) averaged over the columns whose centres lie
//!     within ±1 cm of the centre's x ([`super::placement::Surface::local_m`]): what a gauge on the
//!     rig reads against the bed it ran on, with the bed's local humps and hollows;
//!   - bed mean (`sinkage_bed_mean_m`): the surface is the mean of all the columns farther than
//!     5 cm from either wall ([`super::placement::Surface::bed_mean_m`]): one datum for the whole
//!     pass, as a rut depth measured against the levelled bed;
//!
//!   the two differ by the local surface's departure from the bed mean, a fraction of a disc
//!   diameter on a settled bed;
//! * net traction: the horizontal force of the soil on the wheel, forward positive; in the steady
//!   part of a pull-mode run its mean balances the pull;
//! * each lug's reaction F (force of the soil on the lug) in the world frame (horizontal F_x,
//!   vertical F_y) and in the wheel frame: radial F_r = F·e_r (outward positive) and tangential
//!   F_t = F·e_t (positive along the direction of rotation), against the lug's angle φ from bottom
//!   dead centre (positive on the entry side);
//! * a lug's thrust is the forward horizontal component of its tangential reaction,
//!   T = (F_t·e_t)·x̂, its rolling resistance the backward horizontal component of its radial
//!   reaction, R = −(F_r·e_r)·x̂, so that F_x = T − R. Integrated over a passage and divided by the
//!   pitch Δ, ∫T dφ/Δ = (ω/Δ)·∫T dt; averaged over the passages of the steady part this equals the
//!   time mean of Σ_k T_k, which is what is accumulated. Tractive force F = T − R, tractive
//!   efficiency F/T.
//! * the lugs' shares plus the rim's horizontal force add up to the wheel's net traction; the
//!   result reports both sides of that sum, summed independently.

use serde::{Deserialize, Serialize};

/// Angle bins of the lug force distributions (degrees): [−90°, 90°) in 2° bins.
pub const BIN_DEG: f64 = 2.0;
/// Number of bins.
pub const BINS: usize = 90;

/// Mean reaction on a lug at one angle band.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LugForceBin {
    /// Centre of the band: angle from bottom dead centre (°), entry side positive.
    pub angle_deg: f64,
    /// Radial reaction F_r (N), outward positive.
    pub radial_n: f64,
    /// Tangential reaction F_t (N), along the direction of rotation positive.
    pub tangential_n: f64,
    /// Horizontal reaction F_x (N), forward positive.
    pub horizontal_n: f64,
    /// Vertical reaction F_y (N), up positive.
    pub vertical_n: f64,
    /// Thrust T (N).
    pub thrust_n: f64,
    /// Rolling resistance R (N).
    pub rolling_resistance_n: f64,
    /// Lug-steps averaged.
    pub samples: u64,
}

/// Running sums over the steady part of a run.
#[derive(Debug, Clone, Default)]
pub struct Steady {
    /// Steps accumulated.
    pub steps: u64,
    /// Σ over steps of Σ_k T_k, R_k (N).
    pub thrust: f64,
    /// See `thrust`.
    pub rolling: f64,
    /// Σ net traction (N), rim horizontal force (N), vertical force (N), drive torque (N·m).
    pub net_traction: f64,
    /// See `net_traction`.
    pub rim_traction: f64,
    /// See `net_traction`.
    pub vertical: f64,
    /// See `net_traction`.
    pub torque: f64,
    /// Σ slip, slip², sinkage, sinkage², speed.
    pub slip: [f64; 2],
    /// See `slip`.
    pub sinkage: [f64; 2],
    /// Σ sinkage below the bed-mean surface and its square (m, m²).
    pub sinkage_bed_mean: [f64; 2],
    /// Σ forward speed (m/s).
    pub speed: f64,
    /// Per bin: Σ F_r, F_t, F_x, F_y, T, R and the count.
    pub bins: Vec<([f64; 6], u64)>,
}

impl Steady {
    /// Empty sums.
    pub fn new() -> Steady {
        Steady {
            bins: vec![([0.0; 6], 0); BINS],
            ..Steady::default()
        }
    }

    /// Adds one lug's reaction `f` (world frame) at direction α (rad) and angle φ from BDC (rad);
    /// returns (T, R).
    pub fn add_lug(&mut self, f: [f64; 2], alpha_rad: f64, phi_rad: f64) -> (f64, f64) {
        let (s, c) = alpha_rad.sin_cos();
        let (er, et) = ([c, s], [s, -c]);
        let fr = f[0] * er[0] + f[1] * er[1];
        let ft = f[0] * et[0] + f[1] * et[1];
        let thrust = ft * et[0];
        let rolling = -fr * er[0];
        let deg = phi_rad.to_degrees();
        if (-90.0..90.0).contains(&deg) {
            let b = (((deg + 90.0) / BIN_DEG) as usize).min(BINS - 1);
            let (sums, count) = &mut self.bins[b];
            for (acc, v) in sums.iter_mut().zip([fr, ft, f[0], f[1], thrust, rolling]) {
                *acc += v;
            }
            *count += 1;
        }
        (thrust, rolling)
    }

    /// The mean distributions, bins with samples only.
    pub fn distribution(&self) -> Vec<LugForceBin> {
        self.bins
            .iter()
            .enumerate()
            .filter(|(_, (_, n))| *n > 0)
            .map(|(b, (s, n))| {
                let m = |i: usize| s[i] / *n as f64;
                LugForceBin {
                    angle_deg: -90.0 + (b as f64 + 0.5) * BIN_DEG,
                    radial_n: m(0),
                    tangential_n: m(1),
                    horizontal_n: m(2),
                    vertical_n: m(3),
                    thrust_n: m(4),
                    rolling_resistance_n: m(5),
                    samples: *n,
                }
            })
            .collect()
    }
}

/// Mean and standard deviation from Σx and Σx² over n samples.
pub fn mean_std(sums: [f64; 2], n: u64) -> (f64, f64) {
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let n = n as f64;
    let mean = sums[0] / n;
    let var = (sums[1] / n - mean * mean).max(0.0);
    (mean, var.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lug_at_bdc_pushed_forward_gives_pure_thrust() {
        let mut s = Steady::new();
        let alpha = -std::f64::consts::FRAC_PI_2;
        let (t, r) = s.add_lug([2.0, 0.0], alpha, 0.0);
        assert!((t - 2.0).abs() < 1e-12 && r.abs() < 1e-12);
    }

    #[test]
    fn a_lug_on_the_entry_side_pushed_up_and_back_gives_rolling_resistance_and_fx_is_t_minus_r() {
        let mut s = Steady::new();
        let phi = 30f64.to_radians();
        let alpha = phi - std::f64::consts::FRAC_PI_2;
        let f = [-1.0, 3.0];
        let (t, r) = s.add_lug(f, alpha, phi);
        assert!(r > 0.0, "radial push from the soil ahead resists: R = {r}");
        assert!((t - r - f[0]).abs() < 1e-12, "F_x = T − R");
        let d = s.distribution();
        assert_eq!(d.len(), 1);
        assert!((d[0].angle_deg - 31.0).abs() < 1e-12);
        assert!((d[0].horizontal_n + 1.0).abs() < 1e-12);
    }

    #[test]
    fn mean_and_standard_deviation_of_sums() {
        let (m, s) = mean_std([6.0, 14.0], 3); // 1, 2, 3
        assert!((m - 2.0).abs() < 1e-12);
        assert!((s - (2.0f64 / 3.0).sqrt()).abs() < 1e-12);
    }
}
