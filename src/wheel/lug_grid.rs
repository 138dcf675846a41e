//! Which lugs a disc near the wheel can touch: a grid over the wheel, in the wheel's own frame.
//!
//! A disc of centre P and radius r can touch lug k only if it is within its bounding circle
//! (centre c_k, radius ρ_k) grown by r: |P − c_k| < ρ_k + r. Testing that for all N lugs costs
//! N distance tests for every disc within reach of the lug tips (20 lugs: callgrind put those tests
//! at ~6 % of a quick pass's instructions). The lugs do not move in the wheel's frame (the wheel
//! turned back by θ, centred at the origin), so a grid is built there once: each lug is listed in
//! every cell that its circle grown by the largest disc radius r_max, plus a margin ε, overlaps,
//!
//! cells ⌊(c_k,x − g_k − x₀)/w⌋ ..= ⌊(c_k,x + g_k − x₀)/w⌋ (and so in y),   g_k = (ρ_k + r_max)(1 + 10⁻⁹) + 10⁻⁹ m,
//!
//! and a disc looks only at the lugs of the cell of P turned into that frame,
//! P′ = Rot(θ)·(P − C). Since |P′_x − c_k,x| < ρ_k + r ≤ ρ_k + r_max up to the rounding of the
//! turn and of the world vertices (~10⁻¹⁶ of the coordinates, and ~10⁻¹⁶·θ of a lug's angle:
//! 2·10⁻¹¹ m after a million radians, still inside ε), and (x − x₀)·(1/w)
//! is monotone in x in floating point too, every lug that passes the world-frame distance test
//! is in the disc's cell. Each cell lists its lugs in increasing k, so a disc meets its lugs in
//! the order the full loop would, and the forces are summed in the same order: the states are
//! bitwise those of testing every lug. A disc larger than r_max, or outside the grid, gets every
//! lug (`None`).

use super::polygon::P2;

/// Relative and absolute (m) margin of a lug's box over its grown circle (covers the rounding
/// of the turn into the wheel's frame and of c ± (ρ + r)).
const MARGIN: f64 = 1e-9;

/// The lugs of each grid cell, in the wheel's frame.
#[derive(Debug, Clone, Default)]
pub struct LugGrid {
    /// Lower-left corner of the grid (m).
    origin_m: P2,
    /// 1 / cell width (1/m): both the lugs' cells and a disc's are (x − x₀)·this, monotone in x.
    inv_cell_m: f64,
    /// Cells along each side.
    side: usize,
    /// Largest disc radius the grid is valid for (m).
    r_max_m: f64,
    /// Start of each cell's lugs in `items` (length side² + 1).
    cell_start: Vec<u32>,
    /// Lug indices, cell by cell, increasing within a cell.
    items: Vec<u32>,
}

impl LugGrid {
    /// The grid for lugs with bounding circles `circles` (centre, radius) in the wheel's frame
    /// (centre at the origin), whose lugs reach `outer_m` from the centre, and discs of radius at
    /// most `r_max_m`. No lugs, or no positive r_max, give an empty grid (every lug is tested).
    pub fn new(outer_m: f64, r_max_m: f64, circles: &[(P2, f64)]) -> LugGrid {
        let widest = circles.iter().map(|c| c.1).fold(0.0, f64::max);
        let half = outer_m + r_max_m;
        // (a NaN radius builds no grid either)
        let usable = r_max_m > 0.0 && half > 0.0;
        if circles.is_empty() || !usable {
            return LugGrid::default();
        }
        // a cell as wide as a grown circle: a lug lies in at most 2 × 2 cells
        let cell_m = 2.0 * (widest + r_max_m);
        let mut grid = LugGrid {
            origin_m: [-half, -half],
            inv_cell_m: 1.0 / cell_m,
            side: ((2.0 * half / cell_m) as usize + 1).max(1),
            r_max_m,
            cell_start: Vec::new(),
            items: Vec::new(),
        };
        let ranges: Vec<[usize; 4]> = circles
            .iter()
            .map(|&(c, rad)| {
                let grow = (rad + r_max_m) * (1.0 + MARGIN) + MARGIN;
                [
                    grid.clamped(c[0] - grow, 0),
                    grid.clamped(c[0] + grow, 0),
                    grid.clamped(c[1] - grow, 1),
                    grid.clamped(c[1] + grow, 1),
                ]
            })
            .collect();
        let cells = |[x0, x1, y0, y1]: [usize; 4], side: usize| {
            (y0..=y1).flat_map(move |cy| (x0..=x1).map(move |cx| cy * side + cx))
        };
        let ncell = grid.side * grid.side;
        let mut lists: Vec<Vec<u32>> = vec![Vec::new(); ncell];
        for (k, &r) in ranges.iter().enumerate() {
            for c in cells(r, grid.side) {
                lists[c].push(k as u32);
            }
        }
        grid.cell_start.push(0);
        for list in &lists {
            grid.items.extend_from_slice(list);
            grid.cell_start.push(grid.items.len() as u32);
        }
        grid
    }

    /// The cell index along axis `axis` of coordinate `v`, clamped to the grid: ⌊(v − x₀)/w⌋ as
    /// [`LugGrid::near`] computes it (truncation is the floor above 0; below, the clamp's 0).
    fn clamped(&self, v: f64, axis: usize) -> usize {
        let f = (v - self.origin_m[axis]) * self.inv_cell_m;
        if f > 0.0 {
            (f as usize).min(self.side - 1)
        } else {
            0
        }
    }

    /// The lugs a disc at `p` (in the wheel's frame) of radius `r_m` may touch, in increasing
    /// order; `None` when the grid cannot tell (no grid, a disc larger than the grid was built
    /// for, or outside it): then every lug must be tested.
    #[inline]
    pub fn near(&self, p: P2, r_m: f64) -> Option<&[u32]> {
        if self.side == 0 || r_m > self.r_max_m {
            return None;
        }
        let fx = (p[0] - self.origin_m[0]) * self.inv_cell_m;
        let fy = (p[1] - self.origin_m[1]) * self.inv_cell_m;
        // NaN fails both comparisons
        if !(fx >= 0.0 && fy >= 0.0) {
            return None;
        }
        let (cx, cy) = (fx as usize, fy as usize);
        if cx >= self.side || cy >= self.side {
            return None;
        }
        let c = cy * self.side + cx;
        Some(&self.items[self.cell_start[c] as usize..self.cell_start[c + 1] as usize])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 20 lug circles of radius 12 mm on a 0.22 m circle, as a wheel's lugs sit.
    fn circles(theta: f64) -> Vec<(P2, f64)> {
        (0..20)
            .map(|k| {
                let a = theta + k as f64 * std::f64::consts::TAU / 20.0;
                ([0.22 * a.cos(), 0.22 * a.sin()], 0.012)
            })
            .collect()
    }

    #[test]
    fn every_lug_a_disc_is_within_reach_of_is_in_its_cell_in_increasing_order() {
        // the grid's promise, checked against the full distance test on a dense lattice of disc
        // centres around the wheel, at several poses and radii up to r_max
        let r_max = 0.0025;
        for step in 0..7 {
            let cs = circles(0.1 * step as f64 + 0.013);
            let grid = LugGrid::new(0.235, r_max, &cs);
            let mut checked = 0;
            // the lattice spans the grid's square, ±(0.235 + r_max) about the centre
            for ix in 0..236 {
                for iy in 0..236 {
                    let p = [-0.235 + 0.002 * ix as f64, -0.235 + 0.002 * iy as f64];
                    for r in [0.0015, r_max] {
                        let want: Vec<u32> = (0..cs.len() as u32)
                            .filter(|&k| {
                                let (c, rad) = cs[k as usize];
                                let d = [p[0] - c[0], p[1] - c[1]];
                                d[0] * d[0] + d[1] * d[1] < (rad + r) * (rad + r)
                            })
                            .collect();
                        let near = grid.near(p, r).expect("inside the grid");
                        assert!(near.windows(2).all(|w| w[0] < w[1]), "{near:?}");
                        for k in &want {
                            assert!(near.contains(k), "lug {k} missing at {p:?}: {near:?}");
                        }
                        checked += want.len();
                    }
                }
            }
            assert!(checked > 1000, "the lattice meets the lugs: {checked}");
        }
    }

    #[test]
    fn a_cell_holds_few_lugs_and_the_grid_declines_what_it_cannot_answer() {
        let grid = LugGrid::new(0.235, 0.0025, &circles(0.0));
        // the lowest lug at (0, −0.22): its cell lists it and at most 3 others
        let near = grid.near([0.0, -0.22], 0.002).unwrap();
        assert!(near.contains(&15) && near.len() <= 4, "{near:?}");
        assert!(
            grid.near([0.0, -0.22], 0.003).is_none(),
            "a disc above r_max"
        );
        assert!(
            grid.near([-1.0, -0.22], 0.002).is_none(),
            "outside the grid"
        );
        assert!(
            grid.near([f64::NAN, -0.22], 0.002).is_none(),
            "not a position"
        );
        let none = LugGrid::new(0.21, 0.0025, &[]);
        assert!(none.near([0.0, -0.22], 0.002).is_none(), "a smooth wheel");
    }
}
