//! Plane geometry of simple polygons and segments, in metres.

/// A point or vector in the plane.
pub type P2 = [f64; 2];

/// a − b.
#[inline(always)]
pub fn sub(a: P2, b: P2) -> P2 {
    [a[0] - b[0], a[1] - b[1]]
}

/// a · b.
#[inline(always)]
pub fn dot(a: P2, b: P2) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// a × b (z component).
#[inline(always)]
pub fn cross(a: P2, b: P2) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// Signed area (m²), > 0 for counter-clockwise vertices (the shoelace formula).
pub fn signed_area(v: &[P2]) -> f64 {
    let n = v.len();
    (0..n).map(|i| cross(v[i], v[(i + 1) % n])).sum::<f64>() * 0.5
}

/// The mean of the vertices (the lug's bounding circles are centred there; not the area centroid).
#[inline]
pub fn vertex_mean(v: &[P2]) -> P2 {
    let n = v.len() as f64;
    [
        v.iter().map(|p| p[0]).sum::<f64>() / n,
        v.iter().map(|p| p[1]).sum::<f64>() / n,
    ]
}

/// The closest point to `p` on segment ab and its parameter t ∈ [0, 1] along it.
#[inline(always)]
pub fn closest_on_segment(p: P2, a: P2, b: P2) -> (f64, P2) {
    let ab = sub(b, a);
    let len2 = dot(ab, ab);
    let t = if len2 > 0.0 {
        (dot(sub(p, a), ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (t, [a[0] + t * ab[0], a[1] + t * ab[1]])
}

/// Whether the closed segments ab and cd intersect (touching counts).
pub fn segments_intersect(a: P2, b: P2, c: P2, d: P2) -> bool {
    let d1 = cross(sub(b, a), sub(c, a));
    let d2 = cross(sub(b, a), sub(d, a));
    let d3 = cross(sub(d, c), sub(a, c));
    let d4 = cross(sub(d, c), sub(b, c));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    let on = |p: P2, q: P2, r: P2, d: f64| {
        d == 0.0
            && r[0] >= p[0].min(q[0])
            && r[0] <= p[0].max(q[0])
            && r[1] >= p[1].min(q[1])
            && r[1] <= p[1].max(q[1])
    };
    on(a, b, c, d1) || on(a, b, d, d2) || on(c, d, a, d3) || on(c, d, b, d4)
}

/// Whether `p` lies inside the polygon `v` (even–odd rule; points on an edge may go either way).
pub fn contains(v: &[P2], p: P2) -> bool {
    let mut inside = false;
    let n = v.len();
    let mut j = n - 1;
    for i in 0..n {
        let (a, b) = (v[i], v[j]);
        if (a[1] > p[1]) != (b[1] > p[1])
            && p[0] < (b[0] - a[0]) * (p[1] - a[1]) / (b[1] - a[1]) + a[0]
        {
            inside = !inside;
        }
        j = i;
    }
    inside
}

/// Whether two simple polygons overlap (an edge crossing, or one inside the other).
pub fn polygons_overlap(a: &[P2], b: &[P2]) -> bool {
    for i in 0..a.len() {
        let (p, q) = (a[i], a[(i + 1) % a.len()]);
        for j in 0..b.len() {
            if segments_intersect(p, q, b[j], b[(j + 1) % b.len()]) {
                return true;
            }
        }
    }
    contains(a, b[0]) || contains(b, a[0])
}

#[cfg(test)]
mod tests {
    use super::*;

    const SQUARE: [P2; 4] = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];

    #[test]
    fn shoelace_area_of_unit_square_is_plus_one_ccw_minus_one_cw() {
        assert_eq!(signed_area(&SQUARE), 1.0);
        let mut cw = SQUARE;
        cw.reverse();
        assert_eq!(signed_area(&cw), -1.0);
    }

    #[test]
    fn closest_point_clamps_to_the_segment_ends() {
        assert_eq!(
            closest_on_segment([0.5, 1.0], [0.0, 0.0], [1.0, 0.0]),
            (0.5, [0.5, 0.0])
        );
        assert_eq!(
            closest_on_segment([-1.0, 1.0], [0.0, 0.0], [1.0, 0.0]),
            (0.0, [0.0, 0.0])
        );
        assert_eq!(
            closest_on_segment([3.0, 1.0], [0.0, 0.0], [1.0, 0.0]),
            (1.0, [1.0, 0.0])
        );
    }

    #[test]
    fn crossing_touching_and_parallel_segments() {
        assert!(segments_intersect(
            [0.0, 0.0],
            [1.0, 1.0],
            [0.0, 1.0],
            [1.0, 0.0]
        ));
        assert!(segments_intersect(
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 0.0],
            [2.0, 1.0]
        ));
        assert!(!segments_intersect(
            [0.0, 0.0],
            [1.0, 0.0],
            [0.0, 1.0],
            [1.0, 1.0]
        ));
    }

    #[test]
    fn point_in_polygon_and_polygon_overlap() {
        assert!(contains(&SQUARE, [0.5, 0.5]));
        assert!(!contains(&SQUARE, [1.5, 0.5]));
        let inner = [[0.2, 0.2], [0.4, 0.2], [0.4, 0.4]];
        assert!(polygons_overlap(&SQUARE, &inner), "containment counts");
        let apart = [[2.0, 0.0], [3.0, 0.0], [3.0, 1.0]];
        assert!(!polygons_overlap(&SQUARE, &apart));
    }
}
