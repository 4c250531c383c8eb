//! Separation of every pair at every instant, on the planner's time grid.
//!
//! A UAV's position at time t is its nodes' cubic Hermite interpolation (positions
//! and ground velocities), then, after its arrival, the straight follow-on (down
//! the glideslope) at its arrival ground speed, then nothing (it has landed, or
//! reached the coordinated point).
//!
//! The grid has step h (`separation_step_s`). To keep the cost down, a pair found
//! at distance d skips ahead by ⌊(d − E(1 + m) − a) / (v_a + v_b) / h⌋ samples
//! (conservative advancement: v the tracks' largest ground speeds, so no skipped
//! sample can be within E(1 + m) + a, the search's margin and the problem's
//! allowance a for the errors of flying the plan); positions are held at the
//! ends of each motion for this, which move no faster. The report takes every
//! sample.

use crate::constraints::{Tally, Who, hermite};
use crate::plan::{Constraint, LeastSeparation, Node};
use shipland_framework::math;

type V3 = [f64; 3];

/// One UAV's motion in time.
#[derive(Clone, Debug)]
pub(crate) struct Track<'a> {
    /// Holding orbits before the path (empty: none).
    prefix: &'a [Node],
    nodes: &'a [Node],
    follow_dir: V3,
    follow_speed: f64,
    /// Time the follow-on ends, s.
    end_s: f64,
    /// A bound on its ground speed: the nodes' largest, plus 10 % for the
    /// interpolant's overshoot between them.
    max_speed: f64,
}

impl<'a> Track<'a> {
    pub fn new(prefix: &'a [Node], nodes: &'a [Node], follow_dir: V3, follow_m: f64) -> Self {
        let last = nodes[nodes.len() - 1];
        let vg = math::sqrt(last.velocity_mps.iter().map(|v| v * v).sum());
        let follow_s = if vg > 0.0 { follow_m / vg } else { 0.0 };
        Self {
            prefix,
            nodes,
            follow_dir,
            follow_speed: vg,
            end_s: last.time_s + follow_s,
            max_speed: 1.1
                * prefix
                    .iter()
                    .chain(nodes)
                    .map(|n| math::sqrt(n.velocity_mps.iter().map(|v| v * v).sum()))
                    .fold(vg, f64::max),
        }
    }

    /// Position at `t`, held at the ends of its motion.
    pub fn held(&self, t: f64) -> V3 {
        let n = self.nodes;
        let last = &n[n.len() - 1];
        if t < n[0].time_s && self.prefix.len() > 1 {
            let h = self.prefix;
            if t <= h[0].time_s {
                return h[0].position_m;
            }
            let j = h.partition_point(|x| x.time_s < t).clamp(1, h.len() - 1);
            return hermite(&h[j - 1], &h[j], t);
        }
        if t <= n[0].time_s {
            return n[0].position_m;
        }
        if t > last.time_s {
            let d = self.follow_speed * (t.min(self.end_s) - last.time_s);
            return std::array::from_fn(|i| last.position_m[i] + self.follow_dir[i] * d);
        }
        // The first node at or after t (t > 0 = n[0].time_s, so j ≥ 1).
        let j = n.partition_point(|x| x.time_s < t).clamp(1, n.len() - 1);
        hermite(&n[j - 1], &n[j], t)
    }
}

fn distance(a: V3, b: V3) -> f64 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    math::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
}

/// Settings of one separation check.
pub(crate) struct SeparationCheck {
    /// E, m.
    pub e: f64,
    /// What the search keeps beyond E(1 + m), m (the problem's allowance).
    pub allowance: f64,
    /// Grid step h, s.
    pub step: f64,
    /// Pairs both within this sphere (centre, radius) are exempt.
    pub exempt: Option<(V3, f64)>,
    /// Take every sample (for the report's least separation), not only those
    /// that can be below E.
    pub exact: bool,
}

impl SeparationCheck {
    /// Samples the pair (`a`, `b`) into `tally` and `least`.
    #[expect(clippy::too_many_arguments, reason = "the pair, its tracks and the two accumulators")]
    pub fn pair(
        &self,
        a: usize,
        b: usize,
        ta: &Track<'_>,
        tb: &Track<'_>,
        names: [&str; 2],
        tally: &mut Tally,
        least: &mut Option<LeastSeparation>,
    ) {
        let end = ta.end_s.min(tb.end_s);
        let last = (end / self.step).floor() as usize;
        let mut limit = tally.lower(self.e, self.e);
        limit.lo_search += self.allowance;
        let guard = limit.lo_search;
        let closing = ta.max_speed + tb.max_speed;
        let near = |p: &V3| self.exempt.is_some_and(|(c, r)| distance(*p, c) <= r);
        let mut k = 0;
        while k <= last {
            let t = k as f64 * self.step;
            let (pa, pb) = (ta.held(t), tb.held(t));
            let d = distance(pa, pb);
            if t <= ta.end_s && t <= tb.end_s && !(near(&pa) && near(&pb)) {
                tally.sample(Constraint::Separation, d, &limit, Who::Pair(a, b), t);
                if least.as_ref().is_none_or(|l| d < l.distance_m) {
                    *least = Some(LeastSeparation {
                        uavs: [names[0].to_string(), names[1].to_string()],
                        time_s: t,
                        distance_m: d,
                    });
                }
            }
            let skip = if self.exact {
                0.0
            } else {
                ((d - guard) / (closing * self.step)).floor()
            };
            k += (skip as usize).max(1);
        }
    }
}
