//! Lug cross-sections: validated polygons in the lug's own frame.
//!
//! Frame: x along the rim, positive in the direction of rotation (towards the lug's leading,
//! soil-pushing face); y radially outward, the rim surface at y = 0. A [`LugShape`] is built once
//! through [`LugShape::new`], which refuses any polygon that is not a usable lug, naming the fault
//! and the vertex or edge; everything downstream can trust it. Vertices are stored
//! counter-clockwise.
//!
//! The four built-in sections stand for the seed's Fig. 5 (the figure itself is not in the text);
//! `type-1` is the lug of the seed's experiments, rectangular and 2 cm high:
//!
//! ```text
//!  type-1 rectangle    type-2 trapezoid    type-3 triangle     type-4 inclined
//!  10 mm × 20 mm       base 20, top 8 mm   base 20 mm          10 mm thick, top 10 mm
//!                                                              ahead (leans into rotation)
//!     ┌──┐               ┌──┐                  /\                     ┌──┐
//!     │  │              /    \                /  \                  /  /
//!     │  │             /      \              /    \               /  /
//!  ───┴──┴───       ──┴────────┴──       ──┴──────┴──         ──┴──┴──── → rotation
//! ```

use nalgebra::Point2;
use serde::Serialize;
use thiserror::Error;

use super::polygon::{segments_intersect, signed_area, P2};

/// Most vertices a lug may have.
pub const MAX_VERTICES: usize = 64;
/// How far a lug may stand off the rim (m).
pub const MAX_HEIGHT_M: f64 = 0.10;

/// Why a polygon is not a usable lug.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LugError {
    /// A coordinate is NaN or infinite.
    #[error("vertex {vertex} has a non-finite coordinate")]
    NonFinite {
        /// Index of the vertex.
        vertex: usize,
    },
    /// Fewer than 3 vertices.
    #[error("a lug needs at least 3 vertices, got {count}")]
    TooFewVertices {
        /// Vertices given.
        count: usize,
    },
    /// More than [`MAX_VERTICES`].
    #[error("a lug may have at most {MAX_VERTICES} vertices, got {count}")]
    TooManyVertices {
        /// Vertices given.
        count: usize,
    },
    /// Two vertices coincide.
    #[error("vertices {first} and {second} are the same point")]
    RepeatedVertex {
        /// First index.
        first: usize,
        /// Second index.
        second: usize,
    },
    /// Two non-adjacent edges cross or touch.
    #[error(
        "edge {first} (from vertex {first}) crosses edge {second}: the polygon intersects itself"
    )]
    SelfIntersection {
        /// First edge (from vertex i to i+1).
        first: usize,
        /// Second edge.
        second: usize,
    },
    /// The polygon encloses no area.
    #[error("the polygon has zero area")]
    ZeroArea,
    /// The lowest vertex is above the rim.
    #[error(
        "the lug does not reach the rim: its lowest point is at y = {lowest_y_m} m, it must be ≤ 0"
    )]
    DoesNotReachRim {
        /// The lowest y.
        lowest_y_m: f64,
    },
    /// A vertex stands more than [`MAX_HEIGHT_M`] off the rim.
    #[error("vertex {vertex} stands {y_m} m off the rim, more than {MAX_HEIGHT_M} m")]
    TooTall {
        /// Index of the vertex.
        vertex: usize,
        /// Its height.
        y_m: f64,
    },
    /// A vertex reaches more than [`MAX_HEIGHT_M`] into the rim or along it.
    #[error(
        "vertex {vertex} lies {distance_m} m from the lug's origin, more than {MAX_HEIGHT_M} m"
    )]
    TooFar {
        /// Index of the vertex.
        vertex: usize,
        /// Its distance from (0, 0).
        distance_m: f64,
    },
    /// Neighbouring lugs would overlap at the chosen pitch.
    #[error(
        "with {lug_count} lugs on a {rim_radius_m} m rim, neighbouring lugs overlap: \
         fewer lugs or a narrower section"
    )]
    OverlapsNeighbour {
        /// Lugs on the wheel.
        lug_count: usize,
        /// Rim radius.
        rim_radius_m: f64,
    },
}

impl LugError {
    /// The offending vertex or edge, for error reports (`vertices_m[i]`).
    pub fn vertex(&self) -> Option<usize> {
        match *self {
            LugError::NonFinite { vertex }
            | LugError::TooTall { vertex, .. }
            | LugError::TooFar { vertex, .. } => Some(vertex),
            LugError::RepeatedVertex { second, .. } => Some(second),
            LugError::SelfIntersection { first, .. } => Some(first),
            _ => None,
        }
    }
}

/// A validated lug cross-section.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LugShape {
    name: String,
    vertices_m: Vec<P2>,
}

/// Names of the built-in sections.
pub const BUILTIN: [&str; 4] = ["type-1", "type-2", "type-3", "type-4"];

impl LugShape {
    /// Validates `vertices_m` (in either orientation) into a lug.
    pub fn new(name: impl Into<String>, vertices_m: &[P2]) -> Result<LugShape, LugError> {
        let n = vertices_m.len();
        if n < 3 {
            return Err(LugError::TooFewVertices { count: n });
        }
        if n > MAX_VERTICES {
            return Err(LugError::TooManyVertices { count: n });
        }
        for (i, v) in vertices_m.iter().enumerate() {
            if !(v[0].is_finite() && v[1].is_finite()) {
                return Err(LugError::NonFinite { vertex: i });
            }
        }
        for i in 0..n {
            for j in i + 1..n {
                if vertices_m[i] == vertices_m[j] {
                    return Err(LugError::RepeatedVertex {
                        first: i,
                        second: j,
                    });
                }
            }
        }
        for i in 0..n {
            for j in i + 1..n {
                let adjacent = j == i + 1 || (i == 0 && j == n - 1);
                if adjacent {
                    continue;
                }
                let (a, b) = (vertices_m[i], vertices_m[(i + 1) % n]);
                let (c, d) = (vertices_m[j], vertices_m[(j + 1) % n]);
                if segments_intersect(a, b, c, d) {
                    return Err(LugError::SelfIntersection {
                        first: i,
                        second: j,
                    });
                }
            }
        }
        let area = signed_area(vertices_m);
        let scale = vertices_m
            .iter()
            .map(|v| v[0].abs().max(v[1].abs()))
            .fold(0.0, f64::max);
        if area.abs() <= 1e-12 * scale * scale || area == 0.0 {
            return Err(LugError::ZeroArea);
        }
        let lowest = vertices_m
            .iter()
            .map(|v| v[1])
            .fold(f64::INFINITY, f64::min);
        if lowest > 0.0 {
            return Err(LugError::DoesNotReachRim { lowest_y_m: lowest });
        }
        for (i, v) in vertices_m.iter().enumerate() {
            if v[1] > MAX_HEIGHT_M {
                return Err(LugError::TooTall {
                    vertex: i,
                    y_m: v[1],
                });
            }
            let r = v[0].hypot(v[1]);
            if r > 2.0 * MAX_HEIGHT_M {
                return Err(LugError::TooFar {
                    vertex: i,
                    distance_m: r,
                });
            }
        }
        let mut v = vertices_m.to_vec();
        if area < 0.0 {
            v.reverse();
        }
        Ok(LugShape {
            name: name.into(),
            vertices_m: v,
        })
    }

    /// A built-in section by name (`type-1` … `type-4`).
    pub fn builtin(name: &str) -> Option<LugShape> {
        let v: &[P2] = match name {
            "type-1" => &[[-0.005, 0.0], [0.005, 0.0], [0.005, 0.02], [-0.005, 0.02]],
            "type-2" => &[[-0.01, 0.0], [0.01, 0.0], [0.004, 0.02], [-0.004, 0.02]],
            "type-3" => &[[-0.01, 0.0], [0.01, 0.0], [0.0, 0.02]],
            "type-4" => &[[-0.005, 0.0], [0.005, 0.0], [0.015, 0.02], [0.005, 0.02]],
            _ => return None,
        };
        Some(LugShape::new(name, v).expect("built-in lugs are valid"))
    }

    /// The name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Vertices in the lug frame (m), counter-clockwise.
    pub fn vertices_m(&self) -> &[P2] {
        &self.vertices_m
    }

    /// Vertices as points of the lug frame (m), counter-clockwise: what the wheel's frames
    /// ([`super::geometry::WheelShape::lug_isometry`]) move into the world.
    pub fn points_m(&self) -> impl Iterator<Item = Point2<f64>> + '_ {
        self.vertices_m.iter().map(|&v| Point2::from(v))
    }

    /// Cross-section area (m²).
    pub fn area_m2(&self) -> f64 {
        signed_area(&self.vertices_m)
    }

    /// Height above the rim (m).
    pub fn height_m(&self) -> f64 {
        self.vertices_m.iter().map(|v| v[1]).fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_lugs_are_valid_and_type_1_is_the_seeds_two_centimetre_rectangle() {
        for name in BUILTIN {
            let lug = LugShape::builtin(name).unwrap();
            assert!(lug.area_m2() > 0.0, "{name} is counter-clockwise");
        }
        let t1 = LugShape::builtin("type-1").unwrap();
        assert!((t1.height_m() - 0.02).abs() < 1e-12);
        assert!((t1.area_m2() - 0.01 * 0.02).abs() < 1e-15);
        assert!(LugShape::builtin("type-9").is_none());
    }

    #[test]
    fn clockwise_input_is_stored_counter_clockwise() {
        let lug =
            LugShape::new("cw", &[[0.0, 0.0], [0.0, 0.01], [0.01, 0.01], [0.01, 0.0]]).unwrap();
        assert!(lug.area_m2() > 0.0);
    }

    #[test]
    fn each_bad_polygon_is_refused_with_its_fault_and_place() {
        let e = |v: &[P2]| LugShape::new("x", v).unwrap_err();
        assert_eq!(
            e(&[[0.0, 0.0], [0.01, 0.0]]),
            LugError::TooFewVertices { count: 2 }
        );
        let many: Vec<P2> = (0..65)
            .map(|i| [(i as f64 * 0.1).cos() * 0.01, (i as f64 * 0.1).sin() * 0.01])
            .collect();
        assert_eq!(e(&many), LugError::TooManyVertices { count: 65 });
        assert_eq!(
            e(&[[0.0, 0.0], [f64::NAN, 0.0], [0.0, 0.01]]),
            LugError::NonFinite { vertex: 1 }
        );
        assert_eq!(
            e(&[[0.0, 0.0], [0.01, 0.0], [0.01, 0.01], [0.01, 0.0]]),
            LugError::RepeatedVertex {
                first: 1,
                second: 3
            }
        );
        // a bow tie: edge 0 (0→1) crosses edge 2 (2→3)
        assert_eq!(
            e(&[[0.0, 0.0], [0.01, 0.01], [0.01, 0.0], [0.0, 0.01]]),
            LugError::SelfIntersection {
                first: 0,
                second: 2
            }
        );
        assert_eq!(
            e(&[[0.0, 0.0], [0.01, 0.0], [0.02, 0.0]]),
            LugError::ZeroArea
        );
        assert_eq!(
            e(&[[0.0, 0.001], [0.01, 0.001], [0.0, 0.02]]),
            LugError::DoesNotReachRim { lowest_y_m: 0.001 }
        );
        assert_eq!(
            e(&[[0.0, 0.0], [0.01, 0.0], [0.0, 0.11]]),
            LugError::TooTall {
                vertex: 2,
                y_m: 0.11
            }
        );
        let err = e(&[[0.0, 0.0], [0.01, 0.0], [0.0, 0.11]]);
        assert_eq!(err.vertex(), Some(2));
        assert!(err.to_string().contains("vertex 2"), "{err}");
    }
}
