//! The wheel as a rigid boundary of the DEM step: disc–rim and disc–lug contacts.
//!
//! For a disc of centre P and radius r:
//! * rim: with D = |P − C|, overlap δ = R + r − D > 0, normal n = (C − P)/D (from the disc towards
//!   the wheel), contact point Q = C + R·(P − C)/D;
//! * lug edges: Q the closest point of the edge to P, δ = r − |P − Q| > 0, n = (Q − P)/|Q − P|. A
//!   vertex shared by two edges is counted once (as the start of its second edge), so a convex
//!   corner gives one contact and a concave notch two. A centre that has got inside a lug is pushed
//!   out through the nearest edge: δ = r + |P − Q|, n = (P − Q)/|P − Q|.
//!
//! Each contact uses the conventional spring–dashpot law with Coulomb friction of the DEM core
//! ([`crate::dem::contact::disc_wall`]) with the disc's stiffness and the wheel–soil friction
//! coefficient (the seed's adhesion acts between soil elements, not on the wheel):
//!
//! f_n = kn·δ − c_n·v_n,   c_n = 2·ζ_wheel·sqrt(m·kn),   c_t = c_n·sqrt(ks/kn),
//!
//! m the disc's mass (the wheel is rigid and driven) and ζ_wheel = `wheel.damping_ratio`, by
//! default the soil's `damping_ratio`: the rebound of a disc from the steel lug need not be that
//! between two grains. The stable time step takes the largest ζ in force, ζ_wheel included. The surface
//! velocity of the wheel at Q is v_C + ω_z ẑ × (Q − C), ω_z = −ω (clockwise). Tangential springs are
//! kept per (disc, feature): feature 0 is the rim, lug k edge e is 1 + 2·(k·64 + e), its start
//! vertex one more.
//!
//! The per-disc contact code works on plain `[f64; 2]` records, not nalgebra's types: it is the
//! hot path (every disc near the wheel, every step), its arithmetic order is the one the golden
//! results were recorded with, and the frames it needs are already applied once per step by
//! [`WheelBody::set_pose`] through [`WheelShape::lug_vertices_into`].

use crate::dem::contact::disc_wall;
use crate::dem::{BodyHistory, Boundary, ContactParams, Disc};

use super::geometry::WheelShape;
use super::lug::MAX_VERTICES;
use super::lug_grid::LugGrid;
use super::polygon::{closest_on_segment, contains, dot, sub, vertex_mean, P2};

/// What one disc did to the wheel during a step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WheelRecord {
    /// Force of the disc on the wheel (N), world x and y.
    pub force_n: P2,
    /// Moment of that force about the wheel centre (N·m, counter-clockwise positive).
    pub moment_nm: f64,
    /// Part of `force_n` that acted on the rim.
    pub rim_force_n: P2,
    /// Up to two lugs touched, `u32::MAX` for none, and the force on each.
    pub lugs: [(u32, P2); 2],
}

/// No lug in a [`WheelRecord`] slot.
pub const NO_LUG: u32 = u32::MAX;

/// The wheel at one instant, as the DEM step sees it.
pub struct WheelBody<'a> {
    shape: &'a WheelShape,
    contact: ContactParams,
    friction: f64,
    /// ζ of the disc–wheel dashpots.
    damping_ratio: f64,
    centre_m: P2,
    velocity_m_s: P2,
    /// ω_z (rad/s), counter-clockwise positive: a forward-driven wheel has ω_z < 0.
    omega_z_rad_s: f64,
    /// Lug vertices in world coordinates, and the centre of each lug's bounding circle (its
    /// radius is `lug_radius_m`, the same for every lug).
    lugs: Vec<(Vec<P2>, P2)>,
    outer_m: f64,
    /// A bound on the distance of a lug's vertices from their centroid: the lug is rigid, so this
    /// is computed once, in the lug's frame, and padded for the rounding of its turning. The
    /// circle only decides which lugs' edges are tested: one a little larger than the tightest
    /// lets through lugs whose every edge test then finds no contact, so the forces are those of
    /// the tightest circle, bit for bit.
    lug_radius_m: f64,
    /// Which lugs a disc may touch, by grid cell of the wheel's frame ([`super::lug_grid`]).
    lug_grid: LugGrid,
    /// cos θ and sin θ: P′ = Rot(θ)·(P − C) turns a disc into the wheel's frame.
    turn: (f64, f64),
}

impl<'a> WheelBody<'a> {
    /// The wheel of `shape` centred at `centre_m`, turned clockwise by `theta_rad`, moving at
    /// `velocity_m_s` and turning clockwise at `omega_rad_s`. Its contacts are damped with the
    /// soil's `contact.damping_ratio` unless [`WheelBody::with_damping_ratio`] says otherwise.
    pub fn new(
        shape: &'a WheelShape,
        contact: ContactParams,
        friction: f64,
        centre_m: P2,
        velocity_m_s: P2,
        theta_rad: f64,
        omega_rad_s: f64,
    ) -> WheelBody<'a> {
        let mut body = WheelBody {
            shape,
            contact,
            friction,
            damping_ratio: contact.damping_ratio,
            centre_m,
            velocity_m_s,
            omega_z_rad_s: -omega_rad_s,
            lugs: (0..shape.lug_count)
                .map(|_| (Vec::with_capacity(shape.lug.vertices_m().len()), [0.0; 2]))
                .collect(),
            outer_m: shape.outer_radius_m(),
            lug_radius_m: lug_radius_bound_m(shape),
            lug_grid: LugGrid::default(),
            turn: (1.0, 0.0),
        };
        body.set_pose(centre_m, velocity_m_s, theta_rad, omega_rad_s);
        body
    }

    /// The same wheel told that no disc is larger than `r_max_m`, so that it can look up the lugs
    /// near a disc in a grid instead of testing all of them (a larger disc is still tested
    /// against every lug).
    pub fn with_disc_radius_bound(mut self, r_max_m: f64) -> Self {
        let circles: Vec<(P2, f64)> = (0..self.shape.lug_count)
            .map(|k| {
                let v = self.shape.lug_vertices(k, [0.0, 0.0], 0.0);
                (vertex_mean(&v), self.lug_radius_m)
            })
            .collect();
        self.lug_grid = LugGrid::new(self.outer_m, r_max_m, &circles);
        self
    }

    /// Moves the wheel to a new pose and motion, reusing the lug buffers: a pass builds its body
    /// once and calls this every step instead of allocating N vertex lists per step. The numbers
    /// are those [`WheelBody::new`] would compute (it calls this).
    pub fn set_pose(&mut self, centre_m: P2, velocity_m_s: P2, theta_rad: f64, omega_rad_s: f64) {
        self.centre_m = centre_m;
        self.velocity_m_s = velocity_m_s;
        self.omega_z_rad_s = -omega_rad_s;
        for (k, (v, c)) in self.lugs.iter_mut().enumerate() {
            self.shape.lug_vertices_into(k, centre_m, theta_rad, v);
            *c = vertex_mean(v);
        }
        let (sin, cos) = theta_rad.sin_cos();
        self.turn = (cos, sin);
    }

    /// The same wheel with disc–wheel damping ratio `zeta` (`wheel.damping_ratio`).
    pub fn with_damping_ratio(mut self, zeta: f64) -> Self {
        self.damping_ratio = zeta;
        self
    }

    /// One contact: returns the force on the disc (x, y, torque) and on the wheel, with its moment.
    #[allow(clippy::too_many_arguments)]
    fn contact(
        &self,
        d: &Disc,
        kn: f64,
        xi: &mut f64,
        overlap: f64,
        n: P2,
        q: P2,
        dt: f64,
    ) -> ([f64; 3], P2, f64) {
        let t = [-n[1], n[0]];
        let rq = sub(q, self.centre_m);
        let surf = [
            self.velocity_m_s[0] - self.omega_z_rad_s * rq[1],
            self.velocity_m_s[1] + self.omega_z_rad_s * rq[0],
        ];
        let cp = [d.vx + d.w * d.r * t[0], d.vy + d.w * d.r * t[1]];
        let rel = sub(surf, cp);
        let f = disc_wall(
            &self.contact,
            self.damping_ratio,
            self.friction,
            kn,
            1.0 / d.inv_m,
            overlap,
            dot(rel, n),
            dot(rel, t),
            xi,
            dt,
        );
        let on_disc = [
            -f.fn_n * n[0] + f.ft_n * t[0],
            -f.fn_n * n[1] + f.ft_n * t[1],
        ];
        let on_wheel = [-on_disc[0], -on_disc[1]];
        let moment = rq[0] * on_wheel[1] - rq[1] * on_wheel[0];
        ([on_disc[0], on_disc[1], d.r * f.ft_n], on_wheel, moment)
    }
}

/// A bound on the distance of a lug's vertices from their centroid, from the lug's own frame
/// (vertex (x, R + y)): the largest such distance, padded by 1e-12 relative and 1e-12 m for the
/// rounding of the turned vertices and their centroid in world coordinates (~1e-16 of the
/// coordinates, which are metres).
fn lug_radius_bound_m(shape: &WheelShape) -> f64 {
    let pts: Vec<P2> = shape
        .lug
        .points_m()
        .map(|p| [p.x, shape.rim_radius_m + p.y])
        .collect();
    if pts.is_empty() {
        return 0.0;
    }
    let c = vertex_mean(&pts);
    let tight = pts
        .iter()
        .map(|p| (p[0] - c[0]).hypot(p[1] - c[1]))
        .fold(0.0, f64::max);
    tight * (1.0 + 1e-12) + 1e-12
}

impl Boundary for WheelBody<'_> {
    type Output = WheelRecord;

    /// The bounding test, inlined into the world's disc pass: of a seed bed's 8,379 discs only
    /// the few dozen within the lug tips' circle go on to [`WheelBody::near_disc_force`], so the
    /// others cost a distance test instead of a call (callgrind: the call was ~6% of a pass's
    /// instructions).
    #[inline(always)]
    fn disc_force(
        &self,
        d: &Disc,
        kn: f64,
        h: &mut BodyHistory,
        dt: f64,
    ) -> Option<([f64; 3], WheelRecord)> {
        let rc = sub([d.x, d.y], self.centre_m);
        let reach = self.outer_m + d.r;
        let dist2 = dot(rc, rc);
        if dist2 >= reach * reach {
            if h.key != [0; 4] {
                *h = BodyHistory::default();
            }
            return None;
        }
        self.near_disc_force(d, kn, h, dt, rc, dist2)
    }

    /// Within the lug tips' circle grown by the disc's radius and `margin_m`.
    #[inline(always)]
    fn may_touch(&self, d: &Disc, margin_m: f64) -> bool {
        let rc = sub([d.x, d.y], self.centre_m);
        let reach = self.outer_m + d.r + margin_m;
        dot(rc, rc) < reach * reach
    }

    /// The box's point nearest the centre within the lug tips' circle grown by `margin_m`.
    #[inline(always)]
    fn may_reach_box(&self, lo: [f64; 2], hi: [f64; 2], margin_m: f64) -> bool {
        let [cx, cy] = self.centre_m;
        let near = sub(
            [cx.clamp(lo[0], hi[0]), cy.clamp(lo[1], hi[1])],
            self.centre_m,
        );
        let reach = self.outer_m + margin_m;
        dot(near, near) < reach * reach
    }
}

impl WheelBody<'_> {
    /// [`Boundary::disc_force`] for a disc within reach of the lug tips: `rc` = P − C and
    /// `dist2` = |P − C|² as the bounding test computed them.
    #[inline(never)]
    fn near_disc_force(
        &self,
        d: &Disc,
        kn: f64,
        h: &mut BodyHistory,
        dt: f64,
        rc: P2,
        dist2: f64,
    ) -> Option<([f64; 3], WheelRecord)> {
        let p = [d.x, d.y];
        let mut total = [0.0; 3];
        let mut rec = WheelRecord {
            lugs: [(NO_LUG, [0.0; 2]); 2],
            ..WheelRecord::default()
        };
        let mut touched = [u32::MAX; 8];
        let mut n_touched = 0;
        let mut add = |body: &Self,
                       h: &mut BodyHistory,
                       feature: u32,
                       lug: u32,
                       overlap: f64,
                       n: P2,
                       q: P2| {
            let Some(xi) = h.slot(feature) else { return };
            let (f, on_wheel, moment) = body.contact(d, kn, xi, overlap, n, q, dt);
            if n_touched < touched.len() {
                touched[n_touched] = feature;
                n_touched += 1;
            }
            for i in 0..3 {
                total[i] += f[i];
            }
            rec.force_n[0] += on_wheel[0];
            rec.force_n[1] += on_wheel[1];
            rec.moment_nm += moment;
            if lug == NO_LUG {
                rec.rim_force_n[0] += on_wheel[0];
                rec.rim_force_n[1] += on_wheel[1];
            } else if let Some(slot) = rec.lugs.iter_mut().find(|(l, _)| *l == lug || *l == NO_LUG)
            {
                slot.0 = lug;
                slot.1[0] += on_wheel[0];
                slot.1[1] += on_wheel[1];
            }
        };

        // rim
        let dist = dist2.sqrt();
        let r_rim = self.shape.rim_radius_m;
        if dist < r_rim + d.r && dist > 0.0 {
            let u = [rc[0] / dist, rc[1] / dist];
            let q = [
                self.centre_m[0] + r_rim * u[0],
                self.centre_m[1] + r_rim * u[1],
            ];
            add(self, h, 0, NO_LUG, r_rim + d.r - dist, [-u[0], -u[1]], q);
        }
        // lugs: those of the disc's grid cell (in increasing order), or all of them
        let (cos, sin) = self.turn;
        let turned = [cos * rc[0] - sin * rc[1], sin * rc[0] + cos * rc[1]];
        let near = self.lug_grid.near(turned, d.r);
        let candidates = near.map_or(self.lugs.len(), <[u32]>::len);
        for i in 0..candidates {
            let k = near.map_or(i, |ks| ks[i] as usize);
            let (v, c) = &self.lugs[k];
            let to_c = sub(p, *c);
            let reach = self.lug_radius_m + d.r;
            if dot(to_c, to_c) >= reach * reach {
                continue;
            }
            let m = v.len();
            let feature_base = 1 + 2 * (k * MAX_VERTICES) as u32;
            if contains(v, p) {
                // deep: out through the nearest edge
                let (mut best, mut best_e, mut best_q) = (f64::INFINITY, 0, p);
                for e in 0..m {
                    let (_, q) = closest_on_segment(p, v[e], v[(e + 1) % m]);
                    let dq = sub(q, p);
                    let l = dot(dq, dq);
                    if l < best {
                        (best, best_e, best_q) = (l, e, q);
                    }
                }
                let l = best.sqrt();
                if l > 0.0 {
                    let n = [(p[0] - best_q[0]) / l, (p[1] - best_q[1]) / l];
                    add(
                        self,
                        h,
                        feature_base + 2 * best_e as u32,
                        k as u32,
                        d.r + l,
                        n,
                        best_q,
                    );
                }
                continue;
            }
            for e in 0..m {
                let (t, q) = closest_on_segment(p, v[e], v[(e + 1) % m]);
                if t >= 1.0 {
                    continue; // the end vertex is the next edge's start
                }
                let dq = sub(q, p);
                let l2 = dot(dq, dq);
                if l2 >= d.r * d.r || l2 == 0.0 {
                    continue;
                }
                let l = l2.sqrt();
                let feature = feature_base + 2 * e as u32 + u32::from(t <= 0.0);
                add(
                    self,
                    h,
                    feature,
                    k as u32,
                    d.r - l,
                    [dq[0] / l, dq[1] / l],
                    q,
                );
            }
        }
        let touched = &touched[..n_touched];
        h.retain(|f| touched.contains(&f));
        if n_touched == 0 {
            None
        } else {
            Some((total, rec))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wheel::lug::LugShape;

    fn disc_at(x: f64, y: f64) -> Disc {
        Disc::new(x, y, 0.002, 1e-3)
    }

    fn shape() -> WheelShape {
        WheelShape::new(0.21, 20, LugShape::builtin("type-1").unwrap()).unwrap()
    }

    fn body(shape: &WheelShape) -> WheelBody<'_> {
        let contact = ContactParams {
            damping_ratio: 0.0,
            ..ContactParams::default()
        };
        WheelBody::new(shape, contact, 0.5, [0.0, 0.0], [0.0, 0.0], 0.0, 0.0)
    }

    #[test]
    fn disc_pressed_onto_the_rim_is_pushed_out_radially_with_kn_times_overlap() {
        let s = shape();
        let b = body(&s);
        // between lugs 0 and 1, at angle −81° (lug 0 at −90°, lug 1 at −72°)
        let a = (-81.0f64).to_radians();
        let dist = 0.21 + 0.002 - 1e-4;
        let d = disc_at(dist * a.cos(), dist * a.sin());
        let mut h = BodyHistory::default();
        let (f, rec) = b.disc_force(&d, 1000.0, &mut h, 1e-4).unwrap();
        let expected = 1000.0 * 1e-4;
        assert!((f[0].hypot(f[1]) - expected).abs() < 1e-9, "{f:?}");
        assert!(
            (f[0] * a.cos() + f[1] * a.sin() - expected).abs() < 1e-9,
            "radially outward"
        );
        assert_eq!(rec.lugs[0].0, NO_LUG);
        assert!(
            (rec.force_n[0] + f[0]).abs() < 1e-15,
            "the wheel feels the opposite"
        );
    }

    #[test]
    fn disc_against_the_leading_face_of_the_bottom_lug_is_pushed_backwards() {
        let s = shape();
        let b = body(&s);
        // lug 0 at BDC spans world x ∈ [−5, 5] mm, y ∈ [−230, −210] mm; its leading face is x = −5 mm
        let d = disc_at(-0.005 - 0.002 + 1e-4, -0.22);
        let mut h = BodyHistory::default();
        let (f, rec) = b.disc_force(&d, 1000.0, &mut h, 1e-4).unwrap();
        assert!((f[0] + 0.1).abs() < 1e-9 && f[1].abs() < 1e-9, "{f:?}");
        assert_eq!(rec.lugs[0].0, 0);
        assert!(
            (rec.lugs[0].1[0] - 0.1).abs() < 1e-9,
            "the lug is pushed forward: thrust"
        );
        // a disc far away does not touch and clears its history
        let mut h2 = h;
        assert!(b
            .disc_force(&disc_at(0.5, 0.5), 1000.0, &mut h2, 1e-4)
            .is_none());
        assert_eq!(h2, BodyHistory::default());
    }

    #[test]
    fn the_lug_grid_gives_the_forces_records_and_histories_of_testing_every_lug_bit_for_bit() {
        // issue 14: the grid only skips lugs out of reach, and keeps the lugs' order
        for lug in ["type-1", "type-3", "type-4"] {
            let s = WheelShape::new(0.21, 20, LugShape::builtin(lug).unwrap()).unwrap();
            let contact = ContactParams::default();
            let (c, v) = ([0.31, 0.25], [0.05, -0.01]);
            let mut all = WheelBody::new(&s, contact, 0.5, c, v, 0.0, 1.4);
            let mut grid =
                WheelBody::new(&s, contact, 0.5, c, v, 0.0, 1.4).with_disc_radius_bound(0.0025);
            let mut contacts = 0;
            // a few poses, one after many turns (the grid lives in the wheel's turned frame)
            for theta in [0.0137, 0.0847, 0.1557, 1.9, -0.7, 123.4567] {
                all.set_pose(c, v, theta, 1.4);
                grid.set_pose(c, v, theta, 1.4);
                // a lattice of discs over the lower part of the wheel, rim and lugs included
                for ix in 0..160 {
                    for iy in 0..45 {
                        let p = [
                            0.31 - 0.16 + 0.002 * ix as f64,
                            0.25 - 0.245 + 0.0011 * iy as f64,
                        ];
                        for r in [0.002, 0.0025] {
                            let mut d = Disc::new(p[0], p[1], r, 1e-3);
                            (d.vx, d.vy, d.w) = (0.01, -0.02, 0.3);
                            let (mut ha, mut hg) = (BodyHistory::default(), BodyHistory::default());
                            for _ in 0..2 {
                                let fa = all.disc_force(&d, 1800.0, &mut ha, 1e-4);
                                let fg = grid.disc_force(&d, 1800.0, &mut hg, 1e-4);
                                let bits = |f: &Option<([f64; 3], WheelRecord)>| {
                                    f.map(|(f, r)| {
                                        (
                                            f.map(f64::to_bits),
                                            r.force_n.map(f64::to_bits),
                                            r.moment_nm.to_bits(),
                                            r.lugs.map(|(k, f)| (k, f.map(f64::to_bits))),
                                        )
                                    })
                                };
                                assert_eq!(bits(&fa), bits(&fg), "{lug} at {p:?}, r {r}");
                                assert_eq!(ha, hg);
                                contacts += usize::from(fa.is_some());
                            }
                        }
                    }
                }
            }
            assert!(
                contacts > 2000,
                "{lug}: the lattice touches the wheel ({contacts})"
            );
        }
    }

    #[test]
    fn rim_dashpot_uses_the_wheel_damping_ratio_not_the_soils() {
        let s = shape();
        let soil = ContactParams {
            damping_ratio: 0.1,
            ..ContactParams::default()
        };
        let zeta = 0.7;
        let b = WheelBody::new(&s, soil, 0.5, [0.0, 0.0], [0.0, 0.0], 0.0, 0.0)
            .with_damping_ratio(zeta);
        // a disc approaching the rim radially at 0.1 m/s, with an overlap of 1e-4 m
        let a = (-81.0f64).to_radians();
        let (u, dist) = ([a.cos(), a.sin()], 0.21 + 0.002 - 1e-4);
        let d = Disc {
            vx: -0.1 * u[0],
            vy: -0.1 * u[1],
            ..disc_at(dist * u[0], dist * u[1])
        };
        let mut h = BodyHistory::default();
        let (f, _) = b.disc_force(&d, 1000.0, &mut h, 1e-4).unwrap();
        // f_n = kn·δ − c·v_n, v_n = −0.1 m/s (approaching), c = 2·ζ·sqrt(m·kn)
        let c = 2.0 * zeta * (1e-3f64 * 1000.0).sqrt();
        let expected = 1000.0 * 1e-4 + c * 0.1;
        let radial = f[0] * u[0] + f[1] * u[1];
        assert!(
            (radial - expected).abs() < 1e-9 * expected,
            "{radial} vs kn·δ + 2·ζ_wheel·sqrt(m·kn)·|v_n| = {expected}"
        );
    }

    #[test]
    fn a_convex_lug_corner_is_one_contact_not_two() {
        let s = shape();
        let b = body(&s);
        // diagonally off the lug tip corner (−5 mm, −230 mm)
        let off = (0.002 - 1e-4) / 2f64.sqrt();
        let d = disc_at(-0.005 - off, -0.23 - off);
        let mut h = BodyHistory::default();
        let (f, _) = b.disc_force(&d, 1000.0, &mut h, 1e-4).unwrap();
        assert!(
            (f[0].hypot(f[1]) - 0.1).abs() < 1e-9,
            "one contact of 0.1 N: {f:?}"
        );
        assert_eq!(h.key.iter().filter(|&&k| k != 0).count(), 1);
    }
}
