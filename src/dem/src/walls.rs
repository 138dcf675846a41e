//! The soil bin: a floor at y = 0 and side walls at x = 0 and x = width, all rigid and at rest.
//!
//! A disc of radius r touches the left wall when δ = r − x > 0 (contact normal n = (−1, 0), from the
//! disc towards the wall), the right wall when δ = r − (W − x) > 0 (n = (1, 0)), the floor when
//! δ = r − y > 0 (n = (0, −1)). The wall at rest gives v_rel = −(v + ω·r·t), t = (−n_y, n_x), and the
//! force is the conventional law of [`crate::contact::disc_wall`] with the disc–wall friction and
//! the disc–wall damping ratio ζ_wall (`damping_ratio_wall`, default `damping_ratio`).
//!
//! # No wall lets a disc through
//! The spring is a penalty model of an impenetrable wall. It holds a disc at an overlap of
//! (force)/kn: the settled beds reach 0.37·r at the floor, and a disc scraped along a wall's plane
//! by a rigid lug (the seed's wheel set down 0.12 m from the left wall, whose rear lugs sweep the
//! wall's plane) is pushed up to 0.21·r past the plane and comes back under the spring alone.
//! Something that pushes harder still — a rigid body with a prescribed motion pressing a disc
//! into a wall, or a step that carries a fast disc across — would take the disc through. So after
//! each step's integration ([`keep_inside`]), with s = [`STOP_DEPTH_RADII`]·r:
//!
//! x < −s → x = −s, v_x ← max(v_x, 0);   x > W + s → x = W + s, v_x ← min(v_x, 0);
//! y < −s → y = −s, v_y ← max(v_y, 0)
//!
//! a centre is never more than half a radius past a wall's plane (an overlap of 1.5·r, the disc
//! still mostly in the bin): it is put back at that depth and its velocity into the wall is
//! removed (a perfectly inelastic stop: no energy is created; tangential velocity and spin are
//! kept), and the spring–dashpot, unchanged, pushes it out from there. Below that depth nothing
//! changes: every run that finished before the stop existed gives bit-identical results (the
//! analytic and bed tests, the golden results, the Fig. 4 passes). The stop's impulse is not part of
//! [`crate::WallReactions`]; every stop is counted ([`crate::World::wall_stops`]) so that a caller
//! can tell a run that leaned on it. The open top stays open: a disc thrown above `height_m` is
//! reported as a blow-up.
//!
//! Why not at the plane itself: a stop at x = 0 is a change of the physics for the scraped disc
//! above (0.21·r past the plane), which changes that whole chaotic pass (slip 0.620 → 0.596 on the
//! conventional-law quick-preliminary pass) for no disc that would have been lost.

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

/// How far past a wall's plane a disc's centre may go, in radii (module docs).
pub const STOP_DEPTH_RADII: f64 = 0.5;

/// Keeps the centre of `d` within [`STOP_DEPTH_RADII`]·r of the bin `[0, width_m] × [0, ∞)` after a
/// step's integration (see the module docs); returns whether it had to. A non-finite position
/// fails every comparison and is left for the world's blow-up check.
#[inline(always)]
pub fn keep_inside(d: &mut Disc, width_m: f64) -> bool {
    let s = STOP_DEPTH_RADII * d.r;
    let mut stopped = false;
    if d.x < -s {
        d.x = -s;
        d.vx = d.vx.max(0.0);
        stopped = true;
    } else if d.x > width_m + s {
        d.x = width_m + s;
        d.vx = d.vx.min(0.0);
        stopped = true;
    }
    if d.y < -s {
        d.y = -s;
        d.vy = d.vy.max(0.0);
        stopped = true;
    }
    stopped
}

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

#[cfg(test)]
mod tests {
    use crate::boundary::{BodyHistory, Boundary};
    use crate::{Disc, DiscInit, World, WorldParams};

    /// A body that pushes every disc with a constant force, touching or not.
    struct Press([f64; 2]);

    impl Boundary for Press {
        type Output = ();
        fn disc_force(
            &self,
            _disc: &Disc,
            _kn_n_m: f64,
            _history: &mut BodyHistory,
            _dt_s: f64,
        ) -> Option<([f64; 3], ())> {
            Some(([self.0[0], self.0[1], 0.0], ()))
        }
    }

    #[test]
    fn a_disc_driven_into_a_wall_far_beyond_the_springs_capacity_stays_within_half_a_radius_of_it()
    {
        let (r, kn) = (0.002, 1.0e4);
        // 1000·kn·r: the spring would need an overlap of a thousand radii to hold it, and one
        // step of it moves a free disc some 50 radii
        let push = 1000.0 * kn * r;
        let params = WorldParams {
            time_step_s: 1e-5,
            ..WorldParams::default()
        };
        let width = params.bin.width_m;
        for (name, at, force) in [
            ("left wall", [r, 0.5], [-push, 0.0]),
            ("right wall", [width - r, 0.5], [push, 0.0]),
            ("floor", [0.5, r], [0.0, -push]),
            ("floor corner", [r, r], [-push, -push]),
        ] {
            let disc = DiscInit::at_rest(at[0], at[1], r, 2650.0, kn);
            let mut world = World::new(params, &[disc]).unwrap();
            let mut out = Vec::new();
            for step in 0..2000 {
                world
                    .step_with(&Press(force), &mut out)
                    .unwrap_or_else(|e| panic!("{name}, step {step}: {e}"));
                let d = world.discs()[0];
                let s = super::STOP_DEPTH_RADII * r;
                assert!(
                    (-s..=width + s).contains(&d.x) && d.y >= -s,
                    "{name}, step {step}: the centre went past a wall at ({}, {})",
                    d.x,
                    d.y
                );
            }
            assert!(world.wall_stops() > 0, "{name}: the stop acted");
        }
    }

    #[test]
    fn below_the_stop_depth_the_wall_is_the_spring_alone_even_past_the_plane() {
        // 1.2·kn·r: the spring holds the disc at an overlap of 1.2·r, its centre 0.2·r past the
        // plane (as a lug scraping a disc along a wall does), and the stop never acts
        let (r, kn) = (0.002, 1.0e4);
        let params = WorldParams {
            time_step_s: 1e-5,
            gravity_m_s2: 0.0,
            ..WorldParams::default()
        };
        for (load, overlap) in [(0.5, 0.5), (1.2, 1.2)] {
            let disc = DiscInit::at_rest(r, 0.5, r, 2650.0, kn);
            let mut world = World::new(params, &[disc]).unwrap();
            let mut out = Vec::new();
            for _ in 0..20_000 {
                world
                    .step_with(&Press([-load * kn * r, 0.0]), &mut out)
                    .unwrap();
            }
            let x = world.discs()[0].x;
            assert!(
                (x - (r - overlap * r)).abs() < 1e-3 * r,
                "kn·δ = {load}·kn·r holds it at δ = {overlap}·r: x = {x}"
            );
            assert_eq!(world.wall_stops(), 0);
        }
    }
}
