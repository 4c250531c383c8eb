//! The constraints, the penalty G and the report of what is violated.
//!
//! Every sampled value v of a constraint with limits [lo, hi] (span s = hi − lo,
//! or the limit's own size for a one-sided one) adds to G
//!
//! ```text
//! G += (excess of v over [lo + m s, hi − m s] / s)²
//! ```
//!
//! with m the problem's `margin`: the search keeps the nodes a little inside the
//! limits, so that the path between nodes (checked densely by the tests) stays
//! within them. Not the height and the airspeed of the first and the last sample:
//! the boundary conditions fix them, so there they meet the limits themselves (an
//! arrival 12.6 m up, 7.6 m above a 5 m floor, is inside a 3 % margin of a 295 m
//! span, and would hold G above ε whatever the search did). Separately, the worst excess of v over [lo, hi] itself is kept per
//! constraint, with the UAV and the time: that is what the plan reports.
//!
//! Samples: at each node n_z, φ, δT, V, V̇, C_L, height and climb rate; between
//! consecutive nodes the rates ṅ_z, φ̇, δ̇T; per UAV the ground-speed shortfall and
//! (throttle law) the final airspeed; per UAV its arrival against its slot; per
//! pair and per instant of the time grid their distance against E.

use crate::dynamics::Flown;
use crate::plan::{CONSTRAINTS, Constraint, Violation};
use crate::problem::Problem;
use shipland_framework::math;

/// Who a sample belongs to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Who {
    Uav(usize),
    Pair(usize, usize),
}

#[derive(Clone, Copy, Debug)]
struct Worst {
    excess: f64,
    value: f64,
    limit: f64,
    who: Who,
    time_s: f64,
}

/// Penalty and worst violations, accumulated sample by sample.
#[derive(Clone, Debug)]
pub(crate) struct Tally {
    pub penalty: f64,
    margin: f64,
    worst: [Option<Worst>; CONSTRAINTS],
}

/// One sample's limits: the true ones and those the search aims within.
pub(crate) struct Limit {
    pub lo: f64,
    pub hi: f64,
    pub lo_search: f64,
    pub hi_search: f64,
    pub span: f64,
}

impl Tally {
    pub fn new(margin: f64) -> Self {
        Self {
            penalty: 0.0,
            margin,
            worst: [None; CONSTRAINTS],
        }
    }

    /// [lo, hi] with the margin inside both ends.
    pub fn both(&self, lo: f64, hi: f64) -> Limit {
        let span = hi - lo;
        Limit {
            lo,
            hi,
            lo_search: lo + self.margin * span,
            hi_search: hi - self.margin * span,
            span,
        }
    }

    /// (−∞, hi] with the margin of `span` inside.
    pub fn upper(&self, hi: f64, span: f64) -> Limit {
        Limit {
            lo: f64::NEG_INFINITY,
            hi,
            lo_search: f64::NEG_INFINITY,
            hi_search: hi - self.margin * span,
            span,
        }
    }

    /// [lo, ∞) with the margin of `span` inside.
    pub fn lower(&self, lo: f64, span: f64) -> Limit {
        Limit {
            lo,
            hi: f64::INFINITY,
            lo_search: lo + self.margin * span,
            hi_search: f64::INFINITY,
            span,
        }
    }

    /// Adds one sample.
    #[inline]
    pub fn sample(&mut self, c: Constraint, value: f64, l: &Limit, who: Who, time_s: f64) {
        let search_excess = (l.lo_search - value).max(value - l.hi_search).max(0.0);
        if search_excess > 0.0 || value.is_nan() {
            let r = if value.is_nan() { 1e3 } else { search_excess / l.span };
            self.penalty += r * r;
        }
        let (excess, limit) = if value < l.lo {
            (l.lo - value, l.lo)
        } else if value > l.hi {
            (value - l.hi, l.hi)
        } else if value.is_nan() {
            (f64::INFINITY, l.hi)
        } else {
            return;
        };
        let slot = &mut self.worst[c as usize];
        if slot.is_none_or(|w| excess > w.excess) {
            *slot = Some(Worst {
                excess,
                value,
                limit,
                who,
                time_s,
            });
        }
    }

    /// Adds a penalty that is not a constraint (the search domain's excess).
    pub fn add_penalty(&mut self, g: f64) {
        self.penalty += g;
    }

    /// The violations, in [`Constraint::ALL`] order.
    pub fn violations(&self, names: &[&str]) -> Vec<Violation> {
        Constraint::ALL
            .iter()
            .filter_map(|&c| {
                self.worst[c as usize].map(|w| Violation {
                    constraint: c,
                    uav: match w.who {
                        Who::Uav(i) => names[i].to_string(),
                        Who::Pair(a, b) => format!("{} & {}", names[a], names[b]),
                    },
                    time_s: w.time_s,
                    value: w.value,
                    limit: w.limit,
                    excess: w.excess,
                    unit: c.unit().to_string(),
                })
            })
            .collect()
    }
}

/// The limits of one problem, ready for sampling.
pub(crate) struct Limits {
    n_z: Limit,
    n_z_rate: Limit,
    bank_deg: Limit,
    roll_rate_deg_s: Limit,
    throttle: Limit,
    throttle_rate: Limit,
    airspeed: Limit,
    acceleration: Limit,
    lift_coefficient: Limit,
    altitude: Limit,
    /// The altitude and airspeed limits without the margin: at the first and the last
    /// sample, where the problem's boundary conditions fix both and no search can
    /// move them inside a margin.
    altitude_exact: Limit,
    airspeed_exact: Limit,
    climb_rate: Limit,
    ground_speed: Limit,
    final_airspeed: Limit,
    /// Whether the final airspeed is a penalty term (throttle law).
    check_final_airspeed: bool,
    arrival_airspeed: f64,
}

impl Limits {
    pub fn new(p: &Problem, t: &Tally) -> Self {
        let v = &p.vehicle;
        let tol = p.final_airspeed_tolerance_mps;
        Self {
            n_z: t.both(v.n_z_min, v.n_z_max),
            n_z_rate: t.both(-v.n_z_rate_max_per_s, v.n_z_rate_max_per_s),
            bank_deg: t.both(-v.phi_max_deg, v.phi_max_deg),
            roll_rate_deg_s: t.both(-v.roll_rate_max_deg_s, v.roll_rate_max_deg_s),
            throttle: t.both(v.delta_t_min, v.delta_t_max),
            throttle_rate: t.both(-v.delta_t_rate_max_per_s, v.delta_t_rate_max_per_s),
            airspeed: t.both(v.airspeed_min_mps, v.airspeed_max_mps),
            acceleration: t.both(-v.acceleration_max_mps2, v.acceleration_max_mps2),
            lift_coefficient: t.upper(v.cl_max, v.cl_max),
            altitude: t.both(p.altitude_floor_m, p.altitude_ceiling_m),
            altitude_exact: Tally::new(0.0).both(p.altitude_floor_m, p.altitude_ceiling_m),
            airspeed_exact: Tally::new(0.0).both(v.airspeed_min_mps, v.airspeed_max_mps),
            climb_rate: t.both(-v.sink_rate_max_mps, v.climb_rate_max_mps),
            ground_speed: Limit {
                lo: f64::NEG_INFINITY,
                hi: 0.0,
                lo_search: f64::NEG_INFINITY,
                hi_search: 0.0,
                span: 1.0,
            },
            // Penalised beyond half the tolerance, reported beyond it.
            final_airspeed: Limit {
                lo: f64::NEG_INFINITY,
                hi: tol,
                lo_search: f64::NEG_INFINITY,
                hi_search: 0.5 * tol,
                span: 1.0,
            },
            check_final_airspeed: matches!(p.speed_law, crate::problem::SpeedLaw::Throttle { .. }),
            arrival_airspeed: p.arrival_airspeed_mps(),
        }
    }

    /// Samples every constraint of one UAV's flight.
    pub fn check_uav(&self, f: &Flown, who: Who, t: &mut Tally) {
        let nodes = &f.samples;
        let last = nodes.len().saturating_sub(1);
        for (j, n) in nodes.iter().enumerate() {
            let time = n.time_s;
            let end = j == 0 || j == last;
            let (airspeed, altitude) = if end {
                (&self.airspeed_exact, &self.altitude_exact)
            } else {
                (&self.airspeed, &self.altitude)
            };
            t.sample(Constraint::LoadFactor, n.n_z, &self.n_z, who, time);
            t.sample(Constraint::Bank, n.phi_rad.to_degrees(), &self.bank_deg, who, time);
            t.sample(Constraint::Throttle, n.delta_t, &self.throttle, who, time);
            t.sample(Constraint::Airspeed, n.airspeed_mps, airspeed, who, time);
            t.sample(
                Constraint::Acceleration,
                n.airspeed_rate_mps2,
                &self.acceleration,
                who,
                time,
            );
            t.sample(
                Constraint::LiftCoefficient,
                n.lift_coefficient,
                &self.lift_coefficient,
                who,
                time,
            );
            t.sample(Constraint::Altitude, n.position_m[2], altitude, who, time);
            t.sample(Constraint::ClimbRate, n.velocity_mps[2], &self.climb_rate, who, time);
        }
        for w in nodes.windows(2) {
            let dt = w[1].time_s - w[0].time_s;
            if dt <= 0.0 {
                continue;
            }
            let time = 0.5 * (w[0].time_s + w[1].time_s);
            t.sample(
                Constraint::LoadFactorRate,
                (w[1].n_z - w[0].n_z) / dt,
                &self.n_z_rate,
                who,
                time,
            );
            let dphi = math::wrap_pi(w[1].phi_rad - w[0].phi_rad).to_degrees();
            t.sample(Constraint::RollRate, dphi / dt, &self.roll_rate_deg_s, who, time);
            t.sample(
                Constraint::ThrottleRate,
                (w[1].delta_t - w[0].delta_t) / dt,
                &self.throttle_rate,
                who,
                time,
            );
        }
        if f.ground_speed_excess > 0.0 {
            t.sample(
                Constraint::GroundSpeed,
                f.ground_speed_excess,
                &self.ground_speed,
                who,
                0.0,
            );
        }
        if self.check_final_airspeed
            && let Some(last) = nodes.last()
        {
            let dv = (last.airspeed_mps - self.arrival_airspeed).abs();
            t.sample(Constraint::FinalAirspeed, dv, &self.final_airspeed, who, last.time_s);
        }
    }
}

/// Cubic Hermite interpolation of the position between two nodes at time `t`.
pub(crate) fn hermite(a: &crate::plan::Node, b: &crate::plan::Node, t: f64) -> [f64; 3] {
    let h = b.time_s - a.time_s;
    if h <= 0.0 {
        return a.position_m;
    }
    let s = ((t - a.time_s) / h).clamp(0.0, 1.0);
    let (s2, s3) = (s * s, s * s * s);
    let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
    let h10 = s3 - 2.0 * s2 + s;
    let h01 = -2.0 * s3 + 3.0 * s2;
    let h11 = s3 - s2;
    std::array::from_fn(|i| {
        h00 * a.position_m[i] + h10 * h * a.velocity_mps[i] + h01 * b.position_m[i] + h11 * h * b.velocity_mps[i]
    })
}
