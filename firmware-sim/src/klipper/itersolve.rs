//! Step times as Klipper's `itersolve.c` places them: a stepper steps at the instant its
//! commanded position crosses the midpoint between two step positions, and the MCU clock of
//! that instant is truncated to an integer.
//!
//! A stepper's commanded position is a weighted sum of *terms*, each one toolhead coordinate
//! combination evaluated at a shifted time: `pos(t) = Σₖ wₖ · p(t + δₖ)` with `p` the toolhead
//! X, Y, Z, E of the [`Trapq`]. Cartesian X is one term (1·x, δ = 0); corexy A is (x + y, 0);
//! an input-shaped axis has one term per shaper impulse (`wᵢ·x`, δᵢ = t_c − Tᵢ, from
//! `kin_shaper.c`). Between the breakpoints of all terms (segment boundaries shifted by −δₖ)
//! the position is one quadratic in time, so instead of Klipper's iterative root search each
//! crossing is solved in closed form; a quadratic piece is split at its extremum, so the
//! position may reverse inside a piece (shaped motion does). On a monotone piece starting at
//! value q₀ with slope c₁ and curvature c₂, the crossing of level L is
//!
//! ```text
//! u = 2(L − q₀) / (c₁ + s·√(c₁² + 4c₂(L − q₀)))      s = +1 rising, −1 falling
//! ```
//!
//! (the root of c₂u² + c₁u + q₀ − L = 0 written without cancellation). Step n's position is
//! n·step_distance from the position the stepper was last set to, as in `itersolve_set_position`;
//! the next step up is at (n + ½)·step, the next step down at (n − ½)·step.
//!
//! Output passes stepcompress's step+dir+step filter: a step undone by the next one within
//! 750 µs is dropped with it (the stepper position carries on unchanged). stepcompress's other
//! freedom, sending a step up to min(25 µs, half the gap) early, is not modelled.

use crate::klipper::trapq::{Segment, Trapq};
use crate::math::sqrt;

/// Most terms of a stepper: two shaped axes of up to five impulses (corexy).
pub const MAX_TERMS: usize = 10;

/// One term of a stepper's position: weights on X, Y, Z, E at time offset `shift_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Term {
    pub weights: [f64; 4],
    pub shift_s: f64,
}

/// A block of generated steps of one stepper: ticks, directions (+1/−1) and G-code lines.
#[derive(Debug)]
pub struct StepBuf<const B: usize> {
    pub ticks: [u64; B],
    pub dirs: [i8; B],
    pub lines: [u32; B],
    pub len: usize,
    /// First step not yet handed on.
    pub read: usize,
}

impl<const B: usize> StepBuf<B> {
    pub fn new() -> Self {
        StepBuf {
            ticks: [0; B],
            dirs: [0; B],
            lines: [0; B],
            len: 0,
            read: 0,
        }
    }

    #[inline(always)]
    pub fn is_full(&self) -> bool {
        self.len == B
    }

    /// Drop the steps already handed on.
    pub fn compact(&mut self) {
        if self.read == 0 {
            return;
        }
        let n = self.len - self.read;
        self.ticks.copy_within(self.read..self.len, 0);
        self.dirs.copy_within(self.read..self.len, 0);
        self.lines.copy_within(self.read..self.len, 0);
        self.len = n;
        self.read = 0;
    }
}

impl<const B: usize> Default for StepBuf<B> {
    fn default() -> Self {
        Self::new()
    }
}

/// Step generator of one stepper over a [`Trapq`].
#[derive(Debug, Clone)]
pub struct StepperCursor {
    terms: [Term; MAX_TERMS],
    term_count: usize,
    /// Segment number each term's shifted time is in.
    seg: [u64; MAX_TERMS],
    /// The term whose segment names a step's G-code line (the one with the smallest |δ|).
    line_term: usize,
    /// Steps are generated up to this time, s.
    t_s: f64,
    /// Current step position (steps from the last set position).
    steps: i64,
    step_mm: f64,
    /// Position the step grid is counted from, mm.
    origin_mm: f64,
    hz: f64,
    last_tick: u64,
    /// The newest step, held back until the next one shows it is not undone within
    /// [`SDS_FILTER_S`] (stepcompress's step+dir+step filter).
    pending: Option<(u64, i8, u32)>,
    sds_ticks: u64,
    pub total_steps: u64,
}

/// stepcompress.c's `SDS_FILTER_TIME`: a step undone by the next one within this time is
/// dropped together with it, s.
pub const SDS_FILTER_S: f64 = 0.000750;

impl StepperCursor {
    pub fn new(terms: &[Term], step_mm: f64, hz: f64, first_segment: u64) -> StepperCursor {
        let mut t = [Term {
            weights: [0.0; 4],
            shift_s: 0.0,
        }; MAX_TERMS];
        let n = terms.len().min(MAX_TERMS);
        t[..n].copy_from_slice(&terms[..n]);
        let line_term = (0..n)
            .min_by(|&a, &b| t[a].shift_s.abs().total_cmp(&t[b].shift_s.abs()))
            .unwrap_or(0);
        StepperCursor {
            terms: t,
            term_count: n,
            seg: [first_segment; MAX_TERMS],
            line_term,
            t_s: f64::NEG_INFINITY,
            steps: 0,
            step_mm,
            origin_mm: 0.0,
            hz,
            last_tick: 0,
            pending: None,
            sds_ticks: (SDS_FILTER_S * hz) as u64,
            total_steps: 0,
        }
    }

    /// Largest term shift, s (how far ahead of t this stepper reads the toolhead).
    pub fn max_shift_s(&self) -> f64 {
        self.terms[..self.term_count]
            .iter()
            .map(|t| t.shift_s)
            .fold(0.0, f64::max)
    }

    /// Oldest segment number still needed.
    pub fn oldest_segment(&self) -> u64 {
        self.seg[..self.term_count]
            .iter()
            .copied()
            .min()
            .unwrap_or(0)
    }

    /// Tick of the step held back by the step+dir+step filter, if any.
    pub fn pending_tick(&self) -> Option<u64> {
        self.pending.map(|p| p.0)
    }

    /// Hand a new step on through the step+dir+step filter: the held step goes to `buf`
    /// (which has room) unless the new one undoes it within the filter time, in which case
    /// both vanish; the new one is held.
    #[inline(always)]
    fn push_step<const B: usize>(&mut self, tick: u64, dir: i8, line: u32, buf: &mut StepBuf<B>) {
        if let Some((pt, pd, pl)) = self.pending.take() {
            if pd != dir && tick - pt < self.sds_ticks {
                return;
            }
            let i = buf.len;
            buf.ticks[i] = pt;
            buf.dirs[i] = pd;
            buf.lines[i] = pl;
            buf.len = i + 1;
            self.total_steps += 1;
        }
        self.pending = Some((tick, dir, line));
    }

    /// Current step position.
    pub fn position_steps(&self) -> i64 {
        self.steps
    }

    /// Restart on a reset queue (`itersolve_set_position`): the stepper is at `position_mm`,
    /// which becomes step 0 of the grid, and steps continue from `at_s`.
    pub fn set_position(&mut self, position_mm: f64, at_s: f64, first_segment: u64) {
        self.origin_mm = position_mm;
        self.steps = 0;
        self.t_s = at_s;
        self.seg = [first_segment; MAX_TERMS];
    }

    /// Continue on a reset queue without moving the step grid (a stepper that
    /// `SET_KINEMATIC_POSITION` does not touch: the extruder).
    pub fn rebase(&mut self, at_s: f64, first_segment: u64) {
        self.t_s = at_s;
        self.seg = [first_segment; MAX_TERMS];
    }

    /// The stepper's commanded position as c₀ + c₁τ + c₂τ² from time `t`, valid up to the
    /// returned time (the first breakpoint of any term after `t`), and the terms that end there.
    #[inline(always)]
    fn piece<const N: usize>(&mut self, q: &Trapq<N>, t: f64) -> ([f64; 3], f64, u32) {
        let last = q.last_index();
        let mut c = [-self.origin_mm, 0.0, 0.0];
        let mut end = f64::INFINITY;
        let mut ending = 0u32;
        for k in 0..self.term_count {
            let term = &self.terms[k];
            let tt = t + term.shift_s;
            let mut idx = self.seg[k];
            let mut s: &Segment = q.get(idx);
            // Move on while this term's segment ends at or before t (in shifted time, or as
            // seen from t after rounding the shift back), so every piece has a length.
            while idx < last && (tt >= s.end_s() || s.end_s() - term.shift_s <= t) {
                idx += 1;
                s = q.get(idx);
            }
            self.seg[k] = idx;
            let w = &term.weights;
            let p0 = w[0] * s.start_mm[0]
                + w[1] * s.start_mm[1]
                + w[2] * s.start_mm[2]
                + w[3] * s.start_mm[3];
            let r =
                w[0] * s.axes_r[0] + w[1] * s.axes_r[1] + w[2] * s.axes_r[2] + w[3] * s.axes_r[3];
            let sigma = tt - s.start_s;
            if idx == last && (sigma >= s.duration_s || s.end_s() - term.shift_s <= t) {
                // After the last segment: holding its end.
                c[0] += p0 + r * s.distance_mm(s.duration_s);
                continue;
            }
            let sigma = sigma.max(0.0);
            c[0] += p0 + r * s.distance_mm(sigma);
            c[1] += r * (s.start_v_mm_s + s.accel_mm_s2 * sigma);
            c[2] += r * 0.5 * s.accel_mm_s2;
            let e = s.end_s() - term.shift_s;
            if e < end {
                end = e;
                ending = 1 << k;
            } else if e == end {
                ending |= 1 << k;
            }
        }
        (c, end, ending)
    }

    /// The steps of one monotone sub-piece (position `c₀ + c₁τ + c₂τ²` of the piece starting
    /// at `t0`, for τ in `ua..ub`, from `qa` to `qb`), into `buf`; `false` when the buffer
    /// filled first (`t_s` is then the instant of the last step).
    ///
    /// All steps of a sub-piece share one direction, so only its first step can meet the
    /// step+dir+step filter (against the step held from before); after it, each step
    /// releases the one held before it, which is done here with the held step in a local.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn solve_run<const B: usize>(
        &mut self,
        c: [f64; 3],
        t0: f64,
        ua: f64,
        ub: f64,
        qa: f64,
        qb: f64,
        up: bool,
        line: u32,
        buf: &mut StepBuf<B>,
    ) -> bool {
        let c1 = c[1] + 2.0 * c[2] * ua;
        let (c2, inv_c1) = (c[2], 1.0 / c1);
        let (s, dir, offset) = if up {
            (1.0, 1i8, 0.5 * self.step_mm)
        } else {
            (-1.0, -1i8, -0.5 * self.step_mm)
        };
        let (hz, step_mm, span, base) = (self.hz, self.step_mm, ub - ua, t0 + ua);
        let (mut steps, mut last_tick, mut t_last) = (self.steps, self.last_tick, self.t_s);
        let mut total = self.total_steps;
        // The held step of this sub-piece, once its first step is through the filter.
        let mut held: Option<u64> = None;
        let mut complete = true;
        loop {
            let level = steps as f64 * step_mm + offset;
            if (up && level >= qb) || (!up && level <= qb) {
                break;
            }
            if buf.len == B {
                complete = false;
                break;
            }
            let dl = level - qa;
            let u = if c2 == 0.0 {
                // Constant speed: a line.
                dl * inv_c1
            } else {
                let disc = (c1 * c1 + 4.0 * c2 * dl).max(0.0);
                let den = c1 + s * sqrt(disc);
                if den != 0.0 {
                    2.0 * dl / den
                } else {
                    0.0
                }
            };
            let t = base + u.clamp(0.0, span);
            // Truncation to the clock (t ≥ 0 and far below 2⁶³ ticks: a cast is the floor).
            let mut tick = (t * hz).max(0.0) as i64 as u64;
            if tick < last_tick {
                tick = last_tick;
            }
            last_tick = tick;
            match held {
                Some(prev) => {
                    let i = buf.len;
                    buf.ticks[i] = prev;
                    buf.dirs[i] = dir;
                    buf.lines[i] = line;
                    buf.len = i + 1;
                    total += 1;
                    held = Some(tick);
                }
                None => {
                    self.total_steps = total;
                    self.push_step(tick, dir, line, buf);
                    total = self.total_steps;
                    held = self.pending.take().map(|(t, _, _)| t);
                }
            }
            steps += i64::from(dir);
            // A resumed call restarts from this step's instant.
            t_last = t;
        }
        if let Some(t) = held {
            self.pending = Some((t, dir, line));
        }
        self.steps = steps;
        self.last_tick = last_tick;
        self.t_s = t_last;
        self.total_steps = total;
        complete
    }

    /// Generate the steps before `t_lim_s` into `buf`; returns false when `buf` filled up first
    /// (call again after draining it). `t_lim_s` must not pass the end of the known motion
    /// minus [`StepperCursor::max_shift_s`].
    pub fn generate<const N: usize, const B: usize>(
        &mut self,
        q: &Trapq<N>,
        t_lim_s: f64,
        buf: &mut StepBuf<B>,
    ) -> bool {
        if self.t_s == f64::NEG_INFINITY {
            self.t_s = q.get(q.first_index()).start_s;
        }
        while self.t_s < t_lim_s {
            let t0 = self.t_s;
            let (c, seg_end, ending) = self.piece(q, t0);
            let t1 = seg_end.min(t_lim_s).max(t0);
            let line = q.get(self.seg[self.line_term]).line;
            if c[1] != 0.0 || c[2] != 0.0 {
                let len = t1 - t0;
                // Split at the extremum, if it lies inside.
                let mut cuts = [0.0, len, len];
                let mut n_sub = 1;
                if c[2] != 0.0 {
                    let te = -c[1] / (2.0 * c[2]);
                    if te > 0.0 && te < len {
                        cuts = [0.0, te, len];
                        n_sub = 2;
                    }
                }
                for sub in 0..n_sub {
                    let (ua, ub) = (cuts[sub], cuts[sub + 1]);
                    let qa = c[0] + (c[1] + c[2] * ua) * ua;
                    let qb = if ub.is_finite() {
                        c[0] + (c[1] + c[2] * ub) * ub
                    } else {
                        qa
                    };
                    let up = qb > qa;
                    if !self.solve_run(c, t0, ua, ub, qa, qb, up, line, buf) {
                        // The buffer is full: resume from the last step (`t_s`), or from t0.
                        return false;
                    }
                }
            }
            // The piece is done: continue from its end; the terms whose segment ended move on.
            self.t_s = t1;
            if t1 == seg_end {
                let last = q.last_index();
                for k in 0..self.term_count {
                    if ending & (1 << k) != 0 && self.seg[k] < last {
                        self.seg[k] += 1;
                    }
                }
            }
            if t1 == f64::INFINITY {
                break;
            }
        }
        // The held step is final once nothing before `t_lim_s` undid it within the filter time.
        if let Some((pt, pd, pl)) = self.pending {
            let lim_tick = t_lim_s * self.hz;
            if lim_tick >= (pt + self.sds_ticks) as f64 {
                if buf.is_full() {
                    return false;
                }
                let i = buf.len;
                buf.ticks[i] = pt;
                buf.dirs[i] = pd;
                buf.lines[i] = pl;
                buf.len = i + 1;
                self.total_steps += 1;
                self.pending = None;
            }
        }
        true
    }
}
