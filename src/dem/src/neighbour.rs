//! Neighbour search: a uniform cell grid feeding a Verlet list with a skin.
//!
//! Every pair of discs (i < j) with centre distance below r_i + r_j + skin is listed once, grouped by
//! i (compressed rows, `start[i]..start[i+1]`) and sorted by j within a row. The list stays valid as
//! long as no disc has moved more than skin/2 since it was built, so it is rebuilt only then. Each
//! listed pair carries its contact history ([`PairHistory`]), which a rebuild copies over to the new
//! list by merging the two sorted rows of every disc. A reverse index (`rev_start`, `rev_pair`) lists,
//! for each disc j, the pairs in which it is the second disc, in increasing pair order: the force
//! gather walks both in a fixed order, which keeps the result independent of the thread count.
//!
//! The grid's cells are at least 2·r_max + skin wide, so every neighbour of a disc lies in its own
//! cell or one of the eight around it.

use rayon::prelude::*;

use crate::contact::PairHistory;
use crate::disc::Disc;

/// Discs per parallel task while building.
const BUILD_CHUNK: usize = 512;

/// The Verlet list with its per-pair contact history.
#[derive(Debug, Clone, Default)]
pub struct NeighbourList {
    /// Row starts, length n + 1.
    pub start: Vec<u32>,
    /// First disc of each pair.
    pub pi: Vec<u32>,
    /// Second disc of each pair (> first).
    pub pj: Vec<u32>,
    /// Contact history of each pair.
    pub hist: Vec<PairHistory>,
    /// Reverse rows: for disc j, `rev_pair[rev_start[j]..rev_start[j+1]]` are the pairs (k) with pj = j.
    pub rev_start: Vec<u32>,
    /// See `rev_start`.
    pub rev_pair: Vec<u32>,
    /// Positions at build time, for the skin/2 displacement criterion.
    pub x_ref: Vec<[f64; 2]>,
}

/// A uniform grid of cells over the discs' bounding box.
pub struct CellGrid {
    /// Lower-left corner (m).
    pub origin: [f64; 2],
    /// Cell size (m).
    pub cell_m: f64,
    /// Cells along x and y.
    pub nx: usize,
    /// Cells along y.
    pub ny: usize,
    /// Cell of every disc.
    pub cell_of: Vec<u32>,
    /// Start of each cell's discs in `items` (length nx·ny + 1).
    pub cell_start: Vec<u32>,
    /// Discs sorted by cell, by index within a cell.
    pub items: Vec<u32>,
}

impl CellGrid {
    /// Bins the discs. The cell index runs along the bed's shorter side first, so that discs close in
    /// space stay close in memory once sorted by cell.
    pub fn new(discs: &[Disc], cell_m: f64) -> CellGrid {
        let points: Vec<[f64; 2]> = discs.iter().map(|d| [d.x, d.y]).collect();
        CellGrid::of_points(&points, cell_m)
    }

    /// Bins points (e.g. the discs' reference positions) as [`CellGrid::new`] bins discs.
    pub fn of_points(points: &[[f64; 2]], cell_m: f64) -> CellGrid {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in points {
            lo[0] = lo[0].min(p[0]);
            lo[1] = lo[1].min(p[1]);
            hi[0] = hi[0].max(p[0]);
            hi[1] = hi[1].max(p[1]);
        }
        if points.is_empty() {
            lo = [0.0; 2];
            hi = [0.0; 2];
        }
        let nx = (((hi[0] - lo[0]) / cell_m) as usize + 1).max(1);
        let ny = (((hi[1] - lo[1]) / cell_m) as usize + 1).max(1);
        let column_major = nx >= ny;
        let cell_of: Vec<u32> = points
            .iter()
            .map(|p| {
                let cx = (((p[0] - lo[0]) / cell_m) as usize).min(nx - 1);
                let cy = (((p[1] - lo[1]) / cell_m) as usize).min(ny - 1);
                if column_major {
                    (cx * ny + cy) as u32
                } else {
                    (cy * nx + cx) as u32
                }
            })
            .collect();
        let ncell = nx * ny;
        let mut cell_start = vec![0u32; ncell + 1];
        for &c in &cell_of {
            cell_start[c as usize + 1] += 1;
        }
        for c in 0..ncell {
            cell_start[c + 1] += cell_start[c];
        }
        let mut fill = cell_start.clone();
        let mut items = vec![0u32; points.len()];
        for (i, &c) in cell_of.iter().enumerate() {
            items[fill[c as usize] as usize] = i as u32;
            fill[c as usize] += 1;
        }
        CellGrid {
            origin: lo,
            cell_m,
            nx,
            ny,
            cell_of,
            cell_start,
            items,
        }
    }

    fn coords(&self, cell: u32) -> (usize, usize) {
        let c = cell as usize;
        if self.nx >= self.ny {
            (c / self.ny, c % self.ny)
        } else {
            (c % self.nx, c / self.nx)
        }
    }

    fn index(&self, cx: usize, cy: usize) -> usize {
        if self.nx >= self.ny {
            cx * self.ny + cy
        } else {
            cy * self.nx + cx
        }
    }

    /// Calls `f(j)` for every disc j in the 3×3 block of cells around disc i's cell.
    #[inline]
    pub fn for_each_near(&self, i: usize, mut f: impl FnMut(usize)) {
        let (cx, cy) = self.coords(self.cell_of[i]);
        let x0 = cx.saturating_sub(1);
        let x1 = (cx + 1).min(self.nx - 1);
        let y0 = cy.saturating_sub(1);
        let y1 = (cy + 1).min(self.ny - 1);
        for gx in x0..=x1 {
            for gy in y0..=y1 {
                let c = self.index(gx, gy);
                for &j in &self.items[self.cell_start[c] as usize..self.cell_start[c + 1] as usize]
                {
                    f(j as usize);
                }
            }
        }
    }
}

impl NeighbourList {
    /// Number of listed pairs.
    pub fn len(&self) -> usize {
        self.pi.len()
    }

    /// True when no pair is listed.
    pub fn is_empty(&self) -> bool {
        self.pi.is_empty()
    }

    /// Builds the list for `discs`, carrying over the history of pairs present in `old` (which must
    /// use the same disc indexing).
    pub fn build(discs: &[Disc], skin_m: f64, old: &NeighbourList) -> NeighbourList {
        let n = discs.len();
        let r_max = discs.iter().map(|d| d.r).fold(0.0, f64::max);
        let grid = CellGrid::new(discs, 2.0 * r_max + skin_m);
        let old_has_rows = old.start.len() == n + 1;

        let chunks: Vec<(Vec<u32>, Vec<u32>, Vec<PairHistory>)> = (0..n)
            .collect::<Vec<_>>()
            .par_chunks(BUILD_CHUNK)
            .map(|rows| {
                let mut counts = Vec::with_capacity(rows.len());
                let mut js: Vec<u32> = Vec::with_capacity(rows.len() * 4);
                let mut hs: Vec<PairHistory> = Vec::with_capacity(rows.len() * 4);
                let mut row: Vec<u32> = Vec::with_capacity(16);
                for &i in rows {
                    row.clear();
                    let a = &discs[i];
                    grid.for_each_near(i, |j| {
                        if j > i {
                            let b = &discs[j];
                            let cut = a.r + b.r + skin_m;
                            let (dx, dy) = (b.x - a.x, b.y - a.y);
                            if dx * dx + dy * dy < cut * cut {
                                row.push(j as u32);
                            }
                        }
                    });
                    row.sort_unstable();
                    // merge with the old row to carry the contact history over
                    let (mut k_old, k_end) = if old_has_rows {
                        (old.start[i] as usize, old.start[i + 1] as usize)
                    } else {
                        (0, 0)
                    };
                    for &j in &row {
                        while k_old < k_end && old.pj[k_old] < j {
                            k_old += 1;
                        }
                        let h = if k_old < k_end && old.pj[k_old] == j {
                            old.hist[k_old]
                        } else {
                            PairHistory::EMPTY
                        };
                        js.push(j);
                        hs.push(h);
                    }
                    counts.push(row.len() as u32);
                }
                (counts, js, hs)
            })
            .collect();

        let total: usize = chunks.iter().map(|c| c.1.len()).sum();
        let mut start = Vec::with_capacity(n + 1);
        let mut pi = Vec::with_capacity(total);
        let mut pj = Vec::with_capacity(total);
        let mut hist = Vec::with_capacity(total);
        start.push(0u32);
        let mut i = 0u32;
        for (counts, js, hs) in chunks {
            for c in counts {
                for _ in 0..c {
                    pi.push(i);
                }
                start.push(start.last().unwrap() + c);
                i += 1;
            }
            pj.extend_from_slice(&js);
            hist.extend_from_slice(&hs);
        }

        NeighbourList::indexed(
            start,
            pi,
            pj,
            hist,
            discs.iter().map(|d| [d.x, d.y]).collect(),
        )
    }

    /// A list of these rows with its reverse index built.
    fn indexed(
        start: Vec<u32>,
        pi: Vec<u32>,
        pj: Vec<u32>,
        hist: Vec<PairHistory>,
        x_ref: Vec<[f64; 2]>,
    ) -> NeighbourList {
        let mut nl = NeighbourList {
            start,
            pi,
            pj,
            hist,
            rev_start: Vec::new(),
            rev_pair: Vec::new(),
            x_ref,
        };
        nl.index_reverse();
        nl
    }

    /// The list after the discs flagged in `moved` got new reference positions (their current
    /// ones) while every other disc keeps its own. The list holds exactly the pairs whose
    /// *reference* positions are closer than r_i + r_j + skin, so a pair not listed cannot touch
    /// while every disc stays within skin/2 of its reference: only the moved discs' pairs need a
    /// new search. Histories of surviving pairs are carried over.
    pub fn update_moved(&self, discs: &[Disc], skin_m: f64, moved: &[bool]) -> NeighbourList {
        let n = discs.len();
        let refs: Vec<[f64; 2]> = (0..n)
            .map(|i| {
                if moved[i] {
                    [discs[i].x, discs[i].y]
                } else {
                    self.x_ref[i]
                }
            })
            .collect();
        let r_max = discs.iter().map(|d| d.r).fold(0.0, f64::max);
        let grid = CellGrid::of_points(&refs, 2.0 * r_max + skin_m);
        let movers: Vec<usize> = (0..n).filter(|&i| moved[i]).collect();
        let found: Vec<Vec<(u32, u32)>> = movers
            .par_chunks(64)
            .map(|ms| {
                let mut out = Vec::new();
                for &m in ms {
                    grid.for_each_near(m, |j| {
                        if j == m {
                            return;
                        }
                        let cut = discs[m].r + discs[j].r + skin_m;
                        let (dx, dy) = (refs[j][0] - refs[m][0], refs[j][1] - refs[m][1]);
                        if dx * dx + dy * dy < cut * cut {
                            out.push((m.min(j) as u32, m.max(j) as u32));
                        }
                    });
                }
                out
            })
            .collect();
        let mut new_pairs: Vec<(u32, u32)> = found.into_iter().flatten().collect();
        new_pairs.sort_unstable();
        new_pairs.dedup();

        let mut start = Vec::with_capacity(n + 1);
        let mut pi = Vec::with_capacity(self.len() + new_pairs.len());
        let mut pj = Vec::with_capacity(self.len() + new_pairs.len());
        let mut hist = Vec::with_capacity(self.len() + new_pairs.len());
        start.push(0u32);
        let mut next = 0; // cursor into new_pairs
        let mut row: Vec<(u32, PairHistory)> = Vec::with_capacity(32);
        for i in 0..n {
            let (k0, k1) = (self.start[i] as usize, self.start[i + 1] as usize);
            let old_row = &self.pj[k0..k1];
            let gains = next < new_pairs.len() && new_pairs[next].0 as usize == i;
            if !moved[i] && !gains {
                // most rows: the old one less the pairs of moved discs, still sorted
                for (k, &j) in old_row.iter().enumerate() {
                    if !moved[j as usize] {
                        pi.push(i as u32);
                        pj.push(j);
                        hist.push(self.hist[k0 + k]);
                    }
                }
                start.push(pj.len() as u32);
                continue;
            }
            row.clear();
            let old_hist = |j: u32| match old_row.binary_search(&j) {
                Ok(p) => self.hist[k0 + p],
                Err(_) => PairHistory::EMPTY,
            };
            if !moved[i] {
                for (k, &j) in old_row.iter().enumerate() {
                    if !moved[j as usize] {
                        row.push((j, self.hist[k0 + k]));
                    }
                }
            }
            while next < new_pairs.len() && new_pairs[next].0 as usize == i {
                let j = new_pairs[next].1;
                if moved[i] || moved[j as usize] {
                    row.push((j, old_hist(j)));
                }
                next += 1;
            }
            row.sort_unstable_by_key(|e| e.0);
            for &(j, h) in &row {
                pi.push(i as u32);
                pj.push(j);
                hist.push(h);
            }
            start.push(pj.len() as u32);
        }
        NeighbourList::indexed(start, pi, pj, hist, refs)
    }

    /// Builds the reverse index from the rows (a counting sort, so pairs stay in increasing order).
    pub fn index_reverse(&mut self) {
        let n = self.start.len().saturating_sub(1);
        let mut rev_start = vec![0u32; n + 1];
        for &j in &self.pj {
            rev_start[j as usize + 1] += 1;
        }
        for j in 0..n {
            rev_start[j + 1] += rev_start[j];
        }
        let mut fill = rev_start.clone();
        let mut rev_pair = vec![0u32; self.pj.len()];
        for (k, &j) in self.pj.iter().enumerate() {
            rev_pair[fill[j as usize] as usize] = k as u32;
            fill[j as usize] += 1;
        }
        self.rev_start = rev_start;
        self.rev_pair = rev_pair;
    }

    /// The list re-expressed after the discs were reordered: `new_of_old[s]` is the new slot of the
    /// disc that was in slot s. Rows are re-sorted; the reverse index is left empty (the next
    /// [`NeighbourList::build`] only needs rows and history).
    pub fn remapped(&self, new_of_old: &[u32]) -> NeighbourList {
        let n = new_of_old.len();
        let mut pairs: Vec<(u32, u32, PairHistory)> = (0..self.pi.len())
            .map(|k| {
                let a = new_of_old[self.pi[k] as usize];
                let b = new_of_old[self.pj[k] as usize];
                if a < b {
                    (a, b, self.hist[k])
                } else {
                    (b, a, self.hist[k].swapped())
                }
            })
            .collect();
        pairs.sort_unstable_by_key(|p| (p.0, p.1));
        let mut start = vec![0u32; n + 1];
        for p in &pairs {
            start[p.0 as usize + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        NeighbourList {
            start,
            pi: pairs.iter().map(|p| p.0).collect(),
            pj: pairs.iter().map(|p| p.1).collect(),
            hist: pairs.iter().map(|p| p.2).collect(),
            rev_start: Vec::new(),
            rev_pair: Vec::new(),
            x_ref: Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn disc(x: f64, y: f64, r: f64) -> Disc {
        Disc::new(x, y, r, 1.0)
    }

    fn brute_force(discs: &[Disc], skin: f64) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        for i in 0..discs.len() {
            for j in i + 1..discs.len() {
                let (a, b) = (&discs[i], &discs[j]);
                let cut = a.r + b.r + skin;
                if (b.x - a.x).powi(2) + (b.y - a.y).powi(2) < cut * cut {
                    out.push((i as u32, j as u32));
                }
            }
        }
        out
    }

    fn scattered(n: usize) -> Vec<Disc> {
        // a deterministic scatter with varied radii
        (0..n)
            .map(|i| {
                let f = i as f64;
                disc(
                    (f * 0.618_034).fract() * 0.2,
                    (f * 0.414_214).fract() * 0.1,
                    0.002 + 0.0005 * (i % 2) as f64,
                )
            })
            .collect()
    }

    #[test]
    fn grid_list_equals_brute_force_pair_search() {
        let discs = scattered(2000);
        let nl = NeighbourList::build(&discs, 0.0005, &NeighbourList::default());
        let got: Vec<(u32, u32)> = nl.pi.iter().zip(&nl.pj).map(|(&a, &b)| (a, b)).collect();
        assert_eq!(got, brute_force(&discs, 0.0005));
        // reverse index lists each pair exactly once under its second disc
        for j in 0..discs.len() {
            for &k in &nl.rev_pair[nl.rev_start[j] as usize..nl.rev_start[j + 1] as usize] {
                assert_eq!(nl.pj[k as usize] as usize, j);
            }
        }
        assert_eq!(nl.rev_pair.len(), nl.len());
    }

    #[test]
    fn partial_update_lists_exactly_the_pairs_within_cutoff_of_the_reference_positions() {
        let mut discs = scattered(1500);
        let skin = 0.0005;
        let mut nl = NeighbourList::build(&discs, skin, &NeighbourList::default());
        for (k, h) in nl.hist.iter_mut().enumerate() {
            h.xi_m = k as f64 + 1.0;
        }
        let before: Vec<(u32, u32, f64)> = (0..nl.len())
            .map(|k| (nl.pi[k], nl.pj[k], nl.hist[k].xi_m))
            .collect();
        // move every seventh disc by 0.4 mm, the others by 0.1 mm
        let mut moved = vec![false; discs.len()];
        for (i, d) in discs.iter_mut().enumerate() {
            let step = if i % 7 == 0 { 4e-4 } else { 1e-4 };
            d.x += step;
            d.y -= step * 0.5;
            moved[i] = i % 7 == 0;
        }
        let up = nl.update_moved(&discs, skin, &moved);
        // the expected list: brute force over the reference positions
        let refs: Vec<Disc> = discs
            .iter()
            .enumerate()
            .map(|(i, d)| {
                if moved[i] {
                    *d
                } else {
                    Disc {
                        x: nl.x_ref[i][0],
                        y: nl.x_ref[i][1],
                        ..*d
                    }
                }
            })
            .collect();
        let got: Vec<(u32, u32)> = up.pi.iter().zip(&up.pj).map(|(&a, &b)| (a, b)).collect();
        assert_eq!(got, brute_force(&refs, skin));
        // surviving pairs keep their history
        for (i, j, xi) in before {
            let row = &up.pj[up.start[i as usize] as usize..up.start[i as usize + 1] as usize];
            if let Ok(p) = row.binary_search(&j) {
                assert_eq!(up.hist[up.start[i as usize] as usize + p].xi_m, xi);
            }
        }
        assert_eq!(up.rev_pair.len(), up.len());
    }

    #[test]
    fn rebuild_carries_history_of_surviving_pairs() {
        let discs = scattered(500);
        let mut nl = NeighbourList::build(&discs, 0.0005, &NeighbourList::default());
        for (k, h) in nl.hist.iter_mut().enumerate() {
            h.xi_m = k as f64;
        }
        let marks: Vec<(u32, u32, f64)> = (0..nl.len())
            .map(|k| (nl.pi[k], nl.pj[k], nl.hist[k].xi_m))
            .collect();
        let rebuilt = NeighbourList::build(&discs, 0.0005, &nl);
        for (k, &(i, j, xi)) in marks.iter().enumerate() {
            assert_eq!(
                (rebuilt.pi[k], rebuilt.pj[k], rebuilt.hist[k].xi_m),
                (i, j, xi)
            );
        }
    }

    #[test]
    fn remap_after_reordering_keeps_each_pairs_history() {
        let discs = scattered(300);
        let mut nl = NeighbourList::build(&discs, 0.0005, &NeighbourList::default());
        for (k, h) in nl.hist.iter_mut().enumerate() {
            h.xi_m = k as f64 + 1.0;
            h.roll_nm = 1.0;
        }
        let n = discs.len() as u32;
        let new_of_old: Vec<u32> = (0..n).map(|s| n - 1 - s).collect(); // reverse the order
        let re = nl.remapped(&new_of_old);
        for k in 0..nl.len() {
            let (a, b) = (new_of_old[nl.pi[k] as usize], new_of_old[nl.pj[k] as usize]);
            let (lo, hi) = (a.min(b), a.max(b));
            let row = &re.pj[re.start[lo as usize] as usize..re.start[lo as usize + 1] as usize];
            let pos = row.iter().position(|&j| j == hi).unwrap() + re.start[lo as usize] as usize;
            assert_eq!(re.hist[pos].xi_m, nl.hist[k].xi_m);
            assert_eq!(
                re.hist[pos].roll_nm, -1.0,
                "i and j swapped: rolling torque flips"
            );
        }
    }
}
