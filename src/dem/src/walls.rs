//! The soil bin: a floor at y = 0 and side walls at x = 0 and x = width, all rigid and at rest.
//!
//! A disc of radius r touches the left wall when δ = r − x > 0 (contact normal n = (−1, 0), from the
//! disc towards the wall), the right wall when δ = r − (W − x) > 0 (n = (1, 0)), the floor when
//! δ = r − y > 0 (n = (0, −1)). The wall at rest gives v_rel = −(v + ω·r·t), t = (−n_y, n_x), and the
//! force is the conventional law of [`crate::contact::disc_wall`] with the disc–wall friction and
//! the disc–wall damping ratio ζ_wall (`damping_ratio_wall`, default `damping_ratio`).

use serde::{Deserialize, Serialize};

use crate::contact::disc_wall;
use crate::disc::Disc;
use crate::error::{positive, DemError};
use crate::params::ContactParams;

/// Geometry of the bin.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bin {
    /// Inside width (m); seed: 1.00 m.
    pub width_m: f64,
    /// Height of the bin's walls (m). The top is open; a disc above this height has been thrown out
    /// of the bin, which the world reports as a blow-up.
    pub height_m: f64,
}

impl Bin {
    /// Checks the geometry.
    pub fn validate(&self) -> Result<(), DemError> {
        positive("bin.width_m", self.width_m)?;
        positive("bin.height_m", self.height_m)
    }
}

/// Indices of the walls in a disc's wall history.
pub const LEFT: usize = 0;
/// Right wall.
pub const RIGHT: usize = 1;
/// Floor.
pub const FLOOR: usize = 2;

/// Force of the three walls on one disc: (floor fx, fy, sides fx, fy, torque) — the first four are
/// kept per disc for the reaction report.
#[inline(always)]
pub fn wall_forces(
    bin: &Bin,
    p: &ContactParams,
    d: &Disc,
    kn: f64,
    xi: &mut [f64; 3],
    dt_s: f64,
) -> [f64; 5] {
    let mut out = [0.0; 5];
    let zeta = p.wall_damping_ratio();
    // (wall, overlap, n)
    let walls = [
        (LEFT, d.r - d.x, [-1.0, 0.0]),
        (RIGHT, d.r - (bin.width_m - d.x), [1.0, 0.0]),
        (FLOOR, d.r - d.y, [0.0, -1.0]),
    ];
    for (w, overlap, n) in walls {
        if overlap <= 0.0 {
            xi[w] = 0.0;
            continue;
        }
        let m = 1.0 / d.inv_m;
        let t = [-n[1], n[0]];
        let cpx = d.vx + d.w * d.r * t[0];
        let cpy = d.vy + d.w * d.r * t[1];
        let vn = -(cpx * n[0] + cpy * n[1]);
        let vt = -(cpx * t[0] + cpy * t[1]);
        let f = disc_wall(
            p,
            zeta,
            p.friction_wall,
            kn,
            m,
            overlap,
            vn,
            vt,
            &mut xi[w],
            dt_s,
        );
        let fx = -f.fn_n * n[0] + f.ft_n * t[0];
        let fy = -f.fn_n * n[1] + f.ft_n * t[1];
        let base = if w == FLOOR { 0 } else { 2 };
        out[base] += fx;
        out[base + 1] += fy;
        out[4] += d.r * f.ft_n;
    }
    out
}
