//! The lugged wheel's geometry at an instant: the rim circle and the lugs in world coordinates.
//!
//! The wheel travels towards +x and turns clockwise by θ(t). Lug k points along
//! α_k = −90° + k·Δ − θ (counter-clockwise from +x), Δ = 360°/N the pitch, so lug 0 is at bottom dead
//! centre at θ = 0. With e_r = (cos α, sin α) and the direction of rotation e_t = (sin α, −cos α), a
//! lug vertex (x, y) of the lug frame lies at C + (R + y)·e_r + x·e_t. A lug's angle from bottom dead
//! centre is φ_k = α_k + 90°, wrapped to (−180°, 180°]: positive on the entry side (ahead of the
//! wheel), decreasing as the lug turns through the soil.
//!
//! # Frames
//! Three frames, all right-handed with y up in the world: the lug frame (x along the rim in the
//! direction of rotation, y radially outward, origin on the rim surface), the wheel frame (origin
//! at the centre C, axes parallel to the world's: the wheel's turning is carried by α_k) and the
//! world. The lug frame → world map is the isometry with rotation [e_t e_r] (the rotation by
//! α_k − 90°) and origin C + R·e_r ([`WheelShape::lug_isometry`]). The vertices the DEM sees are
//! computed as C + (R + y)·e_r + x·e_t in that order ([`WheelShape::lug_vertices_into`]): the
//! isometry's rot·p + t sums the same three terms in another order, which moves the last bit of a
//! vertex, and a DEM pass amplifies one ulp into a different trajectory (beyond the 1e-9 of the
//! golden results), so the vertex positions keep the order the results were recorded with.

use nalgebra::{Isometry2, Point2, Translation2, UnitComplex, Vector2};
use serde::Serialize;

use super::lug::{LugError, LugShape};
use super::polygon::{polygons_overlap, P2};

/// Radius, lug count and section: what the wheel looks like.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WheelShape {
    /// Rim radius R (m).
    pub rim_radius_m: f64,
    /// Number of lugs N, evenly spaced.
    pub lug_count: usize,
    /// The lug section.
    pub lug: LugShape,
}

impl WheelShape {
    /// A wheel; refuses lug sections that would overlap their neighbours at this pitch.
    pub fn new(rim_radius_m: f64, lug_count: usize, lug: LugShape) -> Result<WheelShape, LugError> {
        let shape = WheelShape {
            rim_radius_m,
            lug_count,
            lug,
        };
        if lug_count >= 2 {
            let a = shape.lug_vertices(0, [0.0, 0.0], 0.0);
            let b = shape.lug_vertices(1, [0.0, 0.0], 0.0);
            if polygons_overlap(&a, &b) {
                return Err(LugError::OverlapsNeighbour {
                    lug_count,
                    rim_radius_m,
                });
            }
        }
        Ok(shape)
    }

    /// The pitch Δ (rad).
    pub fn pitch_rad(&self) -> f64 {
        if self.lug_count == 0 {
            std::f64::consts::TAU
        } else {
            std::f64::consts::TAU / self.lug_count as f64
        }
    }

    /// Direction α_k of lug k (rad, counter-clockwise from +x) when the wheel has turned θ.
    pub fn lug_direction_rad(&self, k: usize, theta_rad: f64) -> f64 {
        -std::f64::consts::FRAC_PI_2 + k as f64 * self.pitch_rad() - theta_rad
    }

    /// Angle φ_k of lug k from bottom dead centre (rad), in (−π, π], positive on the entry side.
    pub fn lug_angle_from_bdc_rad(&self, k: usize, theta_rad: f64) -> f64 {
        wrap_pi(self.lug_direction_rad(k, theta_rad) + std::f64::consts::FRAC_PI_2)
    }

    /// The unit axes of lug k's frame when the wheel has turned θ: e_r (radially outward, the
    /// lug's y) and e_t (along the direction of rotation, the lug's x).
    pub fn lug_axes(&self, k: usize, theta_rad: f64) -> LugAxes {
        let (s, c) = self.lug_direction_rad(k, theta_rad).sin_cos();
        LugAxes {
            e_r: Vector2::new(c, s),
            e_t: Vector2::new(s, -c),
        }
    }

    /// The map from lug k's frame to the world, wheel centre at `centre_m`, turned by θ: rotation
    /// [e_t e_r], origin C + R·e_r. Equal to [`WheelShape::lug_vertices`] to round-off (the module
    /// docs say why the DEM's vertices are not computed through it).
    pub fn lug_isometry(&self, k: usize, centre_m: Point2<f64>, theta_rad: f64) -> Isometry2<f64> {
        let LugAxes { e_r, e_t } = self.lug_axes(k, theta_rad);
        let origin = centre_m + e_r * self.rim_radius_m;
        Isometry2::from_parts(
            Translation2::from(origin.coords),
            UnitComplex::from_cos_sin_unchecked(e_t.x, e_t.y),
        )
    }

    /// The vertices of lug k in world coordinates, wheel centre at `centre_m`, turned by θ.
    pub fn lug_vertices(&self, k: usize, centre_m: P2, theta_rad: f64) -> Vec<P2> {
        let mut out = Vec::with_capacity(self.lug.vertices_m().len());
        self.lug_vertices_into(k, centre_m, theta_rad, &mut out);
        out
    }

    /// As [`WheelShape::lug_vertices`], into `out` (cleared first), so that a body moved every
    /// step reuses its buffers.
    pub fn lug_vertices_into(&self, k: usize, centre_m: P2, theta_rad: f64, out: &mut Vec<P2>) {
        let LugAxes { e_r, e_t } = self.lug_axes(k, theta_rad);
        let centre = Point2::from(centre_m);
        out.clear();
        out.extend(self.lug.points_m().map(|p| {
            // C + (R + y)·e_r + x·e_t, summed in this order (module docs)
            let w = centre + e_r * (self.rim_radius_m + p.y) + e_t * p.x;
            [w.x, w.y]
        }));
    }

    /// Largest distance of any lug point from the wheel centre (m).
    pub fn outer_radius_m(&self) -> f64 {
        self.lug
            .points_m()
            .map(|p| (self.rim_radius_m + p.y).hypot(p.x))
            .fold(self.rim_radius_m, f64::max)
    }

    /// The lowest point of the wheel below its centre (m, positive), with the wheel turned θ.
    pub fn depth_below_centre_m(&self, theta_rad: f64) -> f64 {
        let mut low = self.rim_radius_m;
        for k in 0..self.lug_count {
            for v in self.lug_vertices(k, [0.0, 0.0], theta_rad) {
                low = low.max(-v[1]);
            }
        }
        low
    }
}

/// The unit axes of a lug's frame in the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LugAxes {
    /// Radially outward (the lug frame's y).
    pub e_r: Vector2<f64>,
    /// Along the direction of rotation (the lug frame's x).
    pub e_t: Vector2<f64>,
}

/// Wraps an angle to (−π, π].
pub fn wrap_pi(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let mut x = a.rem_euclid(t);
    if x > std::f64::consts::PI {
        x -= t;
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wheel() -> WheelShape {
        WheelShape::new(0.21, 20, LugShape::builtin("type-1").unwrap()).unwrap()
    }

    #[test]
    fn lug_zero_hangs_at_bottom_dead_centre_and_its_leading_face_points_backwards() {
        let w = wheel();
        let v = w.lug_vertices(0, [0.0, 0.0], 0.0);
        // type-1: x ∈ [−5, 5] mm, y ∈ [0, 20] mm; at BDC e_r = (0, −1), e_t = (−1, 0)
        let lowest = v.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min);
        assert!((lowest + 0.23).abs() < 1e-12);
        // the leading face (x = +5 mm) is at world x = −5 mm: it sweeps backwards through the soil
        let leading: Vec<&P2> = v.iter().filter(|p| (p[0] + 0.005).abs() < 1e-12).collect();
        assert_eq!(leading.len(), 2);
        assert!((w.depth_below_centre_m(0.0) - 0.23).abs() < 1e-12);
    }

    #[test]
    fn lug_angle_from_bdc_is_positive_ahead_and_decreases_as_the_wheel_turns() {
        let w = wheel();
        let pitch = w.pitch_rad();
        assert!((w.lug_angle_from_bdc_rad(1, 0.0) - pitch).abs() < 1e-12);
        // lug 1 points ahead (+x) of the centre
        let v = w.lug_vertices(1, [0.0, 0.0], 0.0);
        assert!(v.iter().all(|p| p[0] > 0.0));
        assert!((w.lug_angle_from_bdc_rad(1, pitch) - 0.0).abs() < 1e-12);
        assert!((w.lug_angle_from_bdc_rad(0, 0.1) + 0.1).abs() < 1e-12);
    }

    #[test]
    fn the_lug_isometry_maps_the_lug_frame_as_the_rigid_motion_of_the_wheel() {
        // a rigid motion keeps distances: the isometry and the plain vertices agree to round-off,
        // and the lug's origin lies on the rim, R from the centre
        let w = wheel();
        let (c, theta) = (Point2::new(0.3, 0.25), 0.7);
        for k in [0, 3, 11] {
            let iso = w.lug_isometry(k, c, theta);
            let plain = w.lug_vertices(k, [c.x, c.y], theta);
            for (p, q) in w.lug.points_m().zip(&plain) {
                let m = iso * p;
                assert!((m.x - q[0]).abs() < 1e-15 && (m.y - q[1]).abs() < 1e-15);
            }
            let origin = iso * Point2::origin();
            assert!(((origin - c).norm() - 0.21).abs() < 1e-15);
        }
    }

    #[test]
    fn too_many_wide_lugs_overlap_their_neighbours() {
        let wide = LugShape::new(
            "wide",
            &[[-0.04, 0.0], [0.04, 0.0], [0.04, 0.02], [-0.04, 0.02]],
        )
        .unwrap();
        assert!(matches!(
            WheelShape::new(0.21, 20, wide),
            Err(LugError::OverlapsNeighbour { lug_count: 20, .. })
        ));
    }
}
