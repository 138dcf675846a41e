//! The step with sleeping discs ([`crate::sleep`] gives the rule, its equations and why waking is
//! seamless). Per step:
//!
//! 1. the neighbour update of the plain step, if one is due (it searches again only discs that
//!    moved, never a sleeper);
//! 2. the pair pass over the runs of pairs with an awake disc (after a partial update the stored
//!    forces of sleeping pairs are carried into the new order; after a full rebuild, which may
//!    re-sort the discs, every pair is evaluated);
//! 3. the wake pass, read-only and in parallel: every sleeper within reach of the boundary (whole
//!    blocks of slots out of its reach skipped), and the frontier's sleepers (those with an awake
//!    neighbour) by their neighbours' motion and the step's pair forces; the woken slots are
//!    applied in slot order;
//! 4. the disc pass of the plain step for the awake discs (the same arithmetic, in the same
//!    order), each then tested for quiet; a sleeper only adds its wall force to the reactions.
//!
//! Every decision reads only the state before it and is applied in slot order, so 1 and 2
//! threads still give bitwise identical states.

use rayon::prelude::*;

use super::{gather, near_wall, step_disc, ChunkAcc, DiscStepCtx, World, DISC_CHUNK, PAIR_CHUNK};
use crate::boundary::Boundary;
use crate::contact::LawFactors;
use crate::disc::Disc;
use crate::error::DemError;
use crate::pair_kernel::PairForce;
use crate::pair_kernel::{pair_chunk, vector_available, PairChunk};
use crate::sleep::{
    runs_and_frontier, split_runs, DiscSteps, SleepRule, FAR_WAKE_SHARE, FAR_WAKE_SPEED_RATIO,
};
use crate::walls::wall_forces;

/// Slots per block of the wake pass's boundary test ([`block_boxes`]).
pub(super) const BLOCK: usize = 64;

/// For each block of [`BLOCK`] slots, the box of its discs' reference positions grown by `skin`
/// and the largest radius: every disc of the block stays inside it until the next neighbour
/// update (none moves more than skin/2 from its reference before one is due, and a sleeper does
/// not move), so a boundary that cannot reach the box within a margin cannot reach one of its
/// discs within that margin less its radius.
fn block_boxes(x_ref: &[[f64; 2]], discs: &[Disc], skin: f64) -> Vec<([f64; 2], [f64; 2])> {
    let r_max = discs.iter().map(|d| d.r).fold(0.0, f64::max);
    let pad = skin + r_max;
    x_ref
        .chunks(BLOCK)
        .map(|c| {
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for p in c {
                for a in 0..2 {
                    lo[a] = lo[a].min(p[a] - pad);
                    hi[a] = hi[a].max(p[a] + pad);
                }
            }
            (lo, hi)
        })
        .collect()
}

/// What a sleeping step's disc pass found: the first slot that blew up, whether a disc moved
/// more than skin/2, the discs stopped at a wall, those that fell asleep and those integrated.
struct Passed {
    bad: Option<usize>,
    moved_far: bool,
    stops: u64,
    slept: usize,
    integrated: u64,
}

impl World {
    /// Lets discs at rest far from the boundary sleep under `rule`, or (`None`, the default)
    /// integrates every disc at every step. Every disc is awake when this is called.
    pub fn set_sleep(&mut self, rule: Option<SleepRule>) -> Result<(), DemError> {
        if let Some(r) = &rule {
            r.validate()?;
            let r_max = self.discs.iter().map(|d| d.r).fold(0.0, f64::max);
            self.sleep_margin_m = r.body_margin_radii * r_max;
        }
        self.sleep = rule;
        self.asleep.clear();
        self.quiet.clear();
        self.far.clear();
        self.block_boxes.clear();
        self.runs_stale = true;
        Ok(())
    }

    /// The sleep rule, if discs may sleep.
    pub fn sleep_rule(&self) -> Option<&SleepRule> {
        self.sleep.as_ref()
    }

    /// Whether the disc in each storage slot sleeps (empty before the first step with a rule).
    pub fn asleep(&self) -> &[bool] {
        &self.asleep
    }

    /// Discs asleep now.
    pub fn asleep_count(&self) -> usize {
        self.asleep.iter().filter(|&&a| a).count()
    }

    /// Disc-steps integrated and run since the world was built or read.
    pub fn disc_steps(&self) -> DiscSteps {
        self.disc_steps
    }

    /// One step with sleeping discs (module docs).
    pub(super) fn step_sleeping<B: Boundary>(
        &mut self,
        rule: &SleepRule,
        body: &B,
        out: &mut Vec<(u32, B::Output)>,
    ) -> Result<(), DemError> {
        let n = self.discs.len();
        if self.asleep.len() != n {
            self.asleep = vec![false; n];
            self.quiet = vec![0; n];
            self.far = vec![false; n];
            self.runs_stale = true;
            self.block_boxes.clear();
        }
        if self.block_boxes.is_empty() && !self.needs_rebuild {
            self.block_boxes = block_boxes(&self.nl.x_ref, &self.discs, self.skin_m);
        }
        if self.needs_rebuild {
            self.rebuild_sleeping();
        } else if self.runs_stale {
            (self.pair_runs, self.frontier) =
                runs_and_frontier(&self.asleep, &self.nl.pi, &self.nl.pj);
            self.runs_stale = false;
        }
        out.clear();
        self.pair_pass(true);
        let rolling = !matches!(
            self.params.contact.rolling,
            crate::params::RollingResistance::Off
        );
        let woken = if rolling {
            self.wake_pass::<B, true>(rule, body)
        } else {
            self.wake_pass::<B, false>(rule, body)
        };
        for &slot in &woken {
            self.asleep[slot as usize] = false;
            self.quiet[slot as usize] = 0;
            self.far[slot as usize] = false;
        }
        let passed = if rolling {
            self.disc_pass_sleeping::<B, true>(rule, body, out)
        } else {
            self.disc_pass_sleeping::<B, false>(rule, body, out)
        };
        if !woken.is_empty() || passed.slept > 0 {
            self.runs_stale = true;
        }
        self.disc_steps.integrated += passed.integrated;
        self.disc_steps.total += n as u64;
        self.wall_stops += passed.stops;
        self.time_s += self.params.time_step_s;
        self.steps += 1;
        if let Some(slot) = passed.bad {
            return Err(self.blow_up_error(slot));
        }
        if passed.moved_far {
            self.needs_rebuild = true;
        }
        Ok(())
    }

    /// The neighbour update of the plain step, then the runs, the frontier and the blocks' boxes
    /// for the new list. After a partial update the discs keep their slots and every pair of two
    /// sleepers its place in its row, so their stored forces are carried over (both discs at
    /// rest, the kernel would give them again) and only the runs with an awake disc are
    /// evaluated; after a full rebuild, which may re-sort the discs, every pair is.
    fn rebuild_sleeping(&mut self) {
        let any_asleep = self.asleep.iter().any(|&a| a);
        let old = any_asleep.then(|| {
            (
                self.nl.start.clone(),
                self.nl.pj.clone(),
                std::mem::take(&mut self.pair_force),
            )
        });
        let partial_before = self.partial_since_full;
        self.rebuild();
        let partial = self.partial_since_full == partial_before + 1;
        let carried = match old {
            Some((start, pj, forces)) if partial => {
                self.carry_sleeping_forces(&start, &pj, &forces)
            }
            _ => false,
        };
        let (runs, frontier) = runs_and_frontier(&self.asleep, &self.nl.pi, &self.nl.pj);
        self.pair_runs = if carried {
            runs
        } else {
            vec![(0, self.nl.len())]
        };
        self.frontier = frontier;
        self.block_boxes = block_boxes(&self.nl.x_ref, &self.discs, self.skin_m);
        // the runs found here are this step's; they must be found again only if the full pass
        // stands in for them
        self.runs_stale = !carried;
    }

    /// Copies the stored force of every pair of two sleepers from the list before a partial
    /// update (rows `start`, partners `pj`, forces `forces`); false if one is missing there.
    fn carry_sleeping_forces(&mut self, start: &[u32], pj: &[u32], forces: &[PairForce]) -> bool {
        let asleep = &self.asleep;
        let nl = &self.nl;
        for (k, (&i, &j)) in nl.pi.iter().zip(&nl.pj).enumerate() {
            if !(asleep[i as usize] && asleep[j as usize]) {
                continue;
            }
            let (k0, k1) = (start[i as usize] as usize, start[i as usize + 1] as usize);
            match pj[k0..k1].binary_search(&j) {
                Ok(p) => self.pair_force[k] = forces[k0 + p],
                Err(_) => return false,
            }
        }
        true
    }

    /// The pair pass over the pairs of `runs`, cut into tasks of at most `PAIR_CHUNK` pairs (one
    /// run of every pair: the tasks of the plain step).
    pub(super) fn pair_runs_for<const LAW: u8, const ROLLING: bool>(
        &mut self,
        runs: &[(usize, usize)],
    ) {
        let tasks = split_runs(runs, PAIR_CHUNK);
        let discs = &self.discs;
        let nl = &mut self.nl;
        let (pi, pj) = (&nl.pi, &nl.pj);
        let consts = &self.pair_const;
        let law = LawFactors::in_slice(&self.params.contact, self.params.thickness_m);
        let dt = self.params.time_step_s;
        // the vector kernel has no bond: a bonded bed runs the scalar one
        let vector = !self.scalar_kernel && vector_available() && law.bond_n_per_m == 0.0;
        // disjoint slices of the forces and histories, one per task
        let mut pieces = Vec::with_capacity(tasks.len());
        let (mut forces, mut hists) = (&mut self.pair_force[..], &mut nl.hist[..]);
        let mut at = 0;
        for &(a, b) in &tasks {
            let (_, f) = std::mem::take(&mut forces).split_at_mut(a - at);
            let (f, f_rest) = f.split_at_mut(b - a);
            let (_, h) = std::mem::take(&mut hists).split_at_mut(a - at);
            let (h, h_rest) = h.split_at_mut(b - a);
            pieces.push((a, f, h));
            (forces, hists, at) = (f_rest, h_rest, b);
        }
        pieces.into_par_iter().for_each(|(base, forces, hists)| {
            let n = forces.len();
            pair_chunk::<LAW, ROLLING>(
                discs,
                PairChunk {
                    pi: &pi[base..base + n],
                    pj: &pj[base..base + n],
                    consts: &consts[base..base + n],
                    forces,
                    hists,
                },
                &law,
                dt,
                vector,
            );
        });
    }

    /// The slots of the sleepers that wake this step, in slot order ([`crate::sleep`]: the
    /// boundary within the margin (within the far share of W for a far-field sleeper), a moving
    /// awake neighbour, or, with an awake neighbour, a net acceleration above f_w·g).
    fn wake_pass<B: Boundary, const ROLLING: bool>(&self, rule: &SleepRule, body: &B) -> Vec<u32> {
        let (discs, asleep, far, nl) = (&self.discs, &self.asleep, &self.far, &self.nl);
        let params = &self.params;
        let (dt, g, width) = (params.time_step_s, params.gravity_m_s2, params.bin.width_m);
        let margin = self.sleep_margin_m;
        let v_w2 = rule.wake_speed_m_s * rule.wake_speed_m_s;
        let a_w = rule.wake_force_ratio * g;
        let far_wake_m = rule.far_m.unwrap_or(0.0) * FAR_WAKE_SHARE;
        let v_fw = rule.far_speed_m_s * FAR_WAKE_SPEED_RATIO;
        let v_fw2 = v_fw * v_fw;
        let motion2 = |j: usize| {
            let e = &discs[j];
            let rim = e.w * e.r;
            (e.vx * e.vx + e.vy * e.vy).max(rim * rim)
        };
        // a frontier sleeper (the only kind this is asked about) has an awake listed neighbour
        let wakes = |i: usize| {
            let d = &discs[i];
            let row = &nl.start[i..=i + 1];
            let rev = &nl.rev_start[i..=i + 1];
            let mut partners = nl.pj[row[0] as usize..row[1] as usize].iter().chain(
                nl.rev_pair[rev[0] as usize..rev[1] as usize]
                    .iter()
                    .map(|&k| &nl.pi[k as usize]),
            );
            let v2 = if far[i] { v_fw2 } else { v_w2 };
            if partners.any(|&j| !asleep[j as usize] && motion2(j as usize) > v2) {
                return true;
            }
            if far[i] {
                // a far-field sleeper wakes by a neighbour's motion alone
                return false;
            }
            let (mut fx, mut fy, _) =
                gather::<ROLLING>(d, &self.pair_force, &nl.rev_pair, row, rev);
            if near_wall(d, width) {
                let mut h = self.wall_hist[i];
                let wf = wall_forces(&params.bin, &params.contact, d, self.kn[i], &mut h, dt);
                fx += wf[0] + wf[2];
                fy += wf[1] + wf[3];
            }
            let (ax, ay) = (fx * d.inv_m, fy * d.inv_m - g);
            ax * ax + ay * ay > a_w * a_w
        };
        // the boundary's test for every sleeper (a distance), the neighbours' only for the
        // frontier: a sleeper whose listed neighbours all sleep cannot be woken by them
        let near_body = |i: usize| {
            let d = &discs[i];
            body.may_touch(d, margin) || (far[i] && body.may_touch(d, far_wake_m))
        };
        let reach_m = margin.max(far_wake_m);
        let mut woken: Vec<u32> = self
            .block_boxes
            .par_iter()
            .enumerate()
            .filter(|(_, (lo, hi))| body.may_reach_box(*lo, *hi, reach_m))
            .flat_map_iter(|(b, _)| {
                let slots = b * BLOCK..((b + 1) * BLOCK).min(discs.len());
                slots
                    .filter(|&i| asleep[i] && near_body(i))
                    .map(|i| i as u32)
            })
            .collect();
        let by_neighbour: Vec<u32> = self
            .frontier
            .par_iter()
            .with_min_len(DISC_CHUNK / 4)
            .copied()
            .filter(|&i| !near_body(i as usize) && wakes(i as usize))
            .collect();
        if !by_neighbour.is_empty() {
            woken.extend(by_neighbour);
            woken.sort_unstable();
        }
        woken
    }

    /// The disc pass of the plain step for the awake discs, each then tested for quiet
    /// ([`crate::sleep`]); a sleeper adds only its wall force to the reactions.
    fn disc_pass_sleeping<B: Boundary, const ROLLING: bool>(
        &mut self,
        rule: &SleepRule,
        body: &B,
        out: &mut Vec<(u32, B::Output)>,
    ) -> Passed {
        let rebuild_disp2 = 0.25 * self.skin_m * self.skin_m;
        let nl = &self.nl;
        let kn = &self.kn;
        let cx = DiscStepCtx::new(&self.params, &self.pair_force, &nl.rev_pair, body);
        let margin = self.sleep_margin_m;
        let v_s2 = rule.sleep_speed_m_s * rule.sleep_speed_m_s;
        let a_s = rule.sleep_force_ratio * cx.g;
        let v_f2 = rule.far_speed_m_s * rule.far_speed_m_s;
        let n_chunks = self.discs.len().div_ceil(DISC_CHUNK);
        self.wall_force.resize(n_chunks, [0.0; 4]);
        let chunks: Vec<_> = self
            .discs
            .par_chunks_mut(DISC_CHUNK)
            .zip(self.wall_hist.par_chunks_mut(DISC_CHUNK))
            .zip(self.wall_force.par_iter_mut())
            .zip(self.body_hist.par_chunks_mut(DISC_CHUNK))
            .zip(self.asleep.par_chunks_mut(DISC_CHUNK))
            .zip(self.quiet.par_chunks_mut(DISC_CHUNK))
            .zip(self.far.par_chunks_mut(DISC_CHUNK))
            .enumerate()
            .map(
                |(c, ((((((discs, walls), wall_sum), bodies), asleep), quiet), far))| {
                    let mut acc = ChunkAcc::default();
                    let base = c * DISC_CHUNK;
                    let (mut moved_far, mut slept, mut integrated) = (false, 0usize, 0u64);
                    let n = discs.len();
                    let rows = nl.start[base..=base + n].windows(2);
                    let rev_rows = nl.rev_start[base..=base + n].windows(2);
                    let per_disc = discs
                        .iter_mut()
                        .zip(walls.iter_mut())
                        .zip(bodies.iter_mut())
                        .zip(&kn[base..base + n])
                        .zip(&nl.x_ref[base..base + n])
                        .zip(rows.zip(rev_rows))
                        .zip(asleep.iter_mut().zip(quiet.iter_mut()).zip(far.iter_mut()));
                    for (
                        k,
                        (
                            (((((d, wall), body_h), &kn_i), &[x0, y0]), (row, rev)),
                            ((sleeps, q), far_i),
                        ),
                    ) in per_disc.enumerate()
                    {
                        if *sleeps {
                            if near_wall(d, cx.width) {
                                let p = cx.params;
                                let wf = wall_forces(&p.bin, &p.contact, d, kn_i, wall, cx.dt);
                                for (a, f) in acc.wall.iter_mut().zip(&wf[..4]) {
                                    *a += f;
                                }
                            }
                            continue;
                        }
                        integrated += 1;
                        let [fx, fy] = step_disc::<B, ROLLING>(
                            &cx,
                            base + k,
                            d,
                            wall,
                            body_h,
                            kn_i,
                            row,
                            rev,
                            &mut acc,
                        );
                        moved_far |=
                            (d.x - x0) * (d.x - x0) + (d.y - y0) * (d.y - y0) > rebuild_disp2;
                        let rim = d.w * d.r;
                        let (ax, ay) = (fx * d.inv_m, fy * d.inv_m - cx.g);
                        let v2 = d.vx * d.vx + d.vy * d.vy;
                        let in_far = rule.far_m.is_some_and(|w| !body.may_touch(d, w));
                        let still = if in_far {
                            v2 < v_f2 && rim * rim < v_f2
                        } else if !rule.near_sleeps {
                            false
                        } else {
                            v2 < v_s2 && rim * rim < v_s2 && ax * ax + ay * ay < a_s * a_s
                        };
                        *q = if still { q.saturating_add(1) } else { 0 };
                        if *q >= rule.quiet_steps && !body.may_touch(d, margin) {
                            *sleeps = true;
                            *far_i = in_far;
                            *q = 0;
                            (d.vx, d.vy, d.w) = (0.0, 0.0, 0.0);
                            slept += 1;
                        }
                    }
                    *wall_sum = acc.wall;
                    (acc, moved_far, slept, integrated)
                },
            )
            .collect();
        let mut passed = Passed {
            bad: None,
            moved_far: false,
            stops: 0,
            slept: 0,
            integrated: 0,
        };
        for (acc, moved_far, slept, integrated) in chunks {
            out.extend(acc.records);
            passed.bad = passed.bad.or(acc.bad);
            passed.moved_far |= moved_far;
            passed.stops += acc.stops;
            passed.slept += slept;
            passed.integrated += integrated;
        }
        passed
    }
}
