//! Which lugs a disc near the wheel can touch: a grid over the wheel, rebuilt at every pose.
//!
//! A disc of centre P and radius r can touch lug k only if it is within its bounding circle
//! (centre c_k, radius ρ_k) grown by r: |P − c_k| < ρ_k + r. Testing that for all N lugs costs
//! N distance tests for every disc within reach of the lug tips (20 lugs: callgrind put those tests
//! at ~6 % of a quick pass's instructions). Instead each lug is listed in every cell of a square
//! grid that its circle grown by the largest disc radius r_max (plus a margin for the rounding
//! of the box's corners) overlaps,
//!
//! cells ⌊(c_k,x − ρ_k − r_max − ε − x₀)/w⌋ ..= ⌊(c_k,x + ρ_k + r_max + ε − x₀)/w⌋ (and so in y),
//!
//! and a disc looks only at the lugs of its own cell. Since |P_x − c_k,x| < ρ_k + r ≤ ρ_k + r_max,
//! and (x − x₀)·(1/w) is monotone in x in floating point too, every lug that passes the distance test
//! is in the disc's cell. Each cell lists its lugs in increasing k, so a disc meets its lugs in
//! the order the full loop would, and the forces are summed in the same order: the states are
//! bitwise those of testing every lug. A disc larger than r_max, or outside the grid, gets every
//! lug (`None`).

use super::polygon::P2;

/// Relative margin of a lug's box over its grown circle (covers the rounding of c ± (ρ + r)).
const MARGIN: f64 = 1e-9;

/// The lugs of each grid cell, for one pose of the wheel.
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
    /// Cell range (x0, x1, y0, y1) of each lug, kept between the counting and the filling pass.
    ranges: Vec<[usize; 4]>,
    /// Fill cursor of each cell while filling (kept to reuse its allocation).
    fill: Vec<u32>,
}

impl LugGrid {
    /// Rebuilds the grid for lugs with bounding circles `circles` (centre, radius), a wheel centred
    /// at `centre_m` whose lugs reach `outer_m` from it, and discs of radius at most `r_max_m`.
    pub fn rebuild(
        &mut self,
        centre_m: P2,
        outer_m: f64,
        r_max_m: f64,
        circles: impl Iterator<Item = (P2, f64)> + Clone,
    ) {
        self.r_max_m = r_max_m;
        self.items.clear();
        self.ranges.clear();
        let widest = circles.clone().map(|c| c.1).fold(0.0, f64::max);
        let half = outer_m + r_max_m;
        // (a NaN radius builds no grid either: every lug is then tested)
        let usable = r_max_m > 0.0 && half > 0.0;
        if circles.clone().next().is_none() || !usable {
            self.side = 0;
            self.cell_start.clear();
            return;
        }
        // a cell as wide as a grown circle: a lug lies in at most 2 × 2 cells
        let cell_m = 2.0 * (widest + r_max_m);
        self.inv_cell_m = 1.0 / cell_m;
        self.side = ((2.0 * half / cell_m) as usize + 1).max(1);
        self.origin_m = [centre_m[0] - half, centre_m[1] - half];
        let ncell = self.side * self.side;
        self.cell_start.clear();
        self.cell_start.resize(ncell + 1, 0);
        for (c, rad) in circles {
            let grow = (rad + r_max_m) * (1.0 + MARGIN);
            let x0 = self.clamped(c[0] - grow, 0);
            let x1 = self.clamped(c[0] + grow, 0);
            let y0 = self.clamped(c[1] - grow, 1);
            let y1 = self.clamped(c[1] + grow, 1);
            for cy in y0..=y1 {
                for cx in x0..=x1 {
                    self.cell_start[cy * self.side + cx + 1] += 1;
                }
            }
            self.ranges.push([x0, x1, y0, y1]);
        }
        for c in 0..ncell {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.items.resize(self.cell_start[ncell] as usize, 0);
        self.fill.clear();
        self.fill.extend_from_slice(&self.cell_start[..ncell]);
        for (k, &[x0, x1, y0, y1]) in self.ranges.iter().enumerate() {
            for cy in y0..=y1 {
                for cx in x0..=x1 {
                    let c = cy * self.side + cx;
                    self.items[self.fill[c] as usize] = k as u32;
                    self.fill[c] += 1;
                }
            }
        }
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

    /// The lugs a disc at `p` of radius `r_m` may touch, in increasing order; `None` when the grid
    /// cannot tell (no grid, a disc larger than the grid was built for, or outside it): then
    /// every lug must be tested.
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
                ([0.3 + 0.22 * a.cos(), 0.25 + 0.22 * a.sin()], 0.012)
            })
            .collect()
    }

    #[test]
    fn every_lug_a_disc_is_within_reach_of_is_in_its_cell_in_increasing_order() {
        // the grid's promise, checked against the full distance test on a dense lattice of disc
        // centres around the wheel, at several poses and radii up to r_max
        let r_max = 0.0025;
        let mut grid = LugGrid::default();
        for step in 0..7 {
            let cs = circles(0.1 * step as f64 + 0.013);
            grid.rebuild([0.3, 0.25], 0.235, r_max, cs.iter().copied());
            let mut checked = 0;
            // the lattice spans the grid's square, C ± (0.235 + r_max)
            for ix in 0..236 {
                for iy in 0..236 {
                    let p = [
                        0.3 - 0.235 + 0.002 * ix as f64,
                        0.25 - 0.235 + 0.002 * iy as f64,
                    ];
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
        let mut grid = LugGrid::default();
        grid.rebuild([0.3, 0.25], 0.235, 0.0025, circles(0.0).into_iter());
        // the lowest lug at (0.3, 0.03): its cell lists it and at most 3 others
        let near = grid.near([0.3, 0.03], 0.002).unwrap();
        assert!(near.contains(&15) && near.len() <= 4, "{near:?}");
        assert!(
            grid.near([0.3, 0.03], 0.003).is_none(),
            "a disc above r_max"
        );
        assert!(grid.near([-1.0, 0.03], 0.002).is_none(), "outside the grid");
        assert!(
            grid.near([f64::NAN, 0.03], 0.002).is_none(),
            "not a position"
        );
        let mut none = LugGrid::default();
        none.rebuild([0.3, 0.25], 0.21, 0.0025, std::iter::empty());
        assert!(none.near([0.3, 0.03], 0.002).is_none(), "a smooth wheel");
    }
}
