//! The search over Ξ: one UAV's three parameters, then M UAVs' 3M.
//!
//! **Parameters** of each UAV, scaled to be of order one for the search:
//! τf = L · ξ1 (L the straight-line distance), κ0 = κ_ref · ξ2 (κ_ref =
//! g tan φmax / V0², the tightest turn at the start), and ξ3: τT* = τf · ξ3 (throttle
//! law) or the speed polynomial's free coefficients (`speed_free_coefficients` of
//! them, 1 by default), 160 m/s · ξ each (one unit of the first moves the mid-path
//! airspeed by 10 m/s); then 3 × `free_coefficients` path coefficients ℵ, L · ξ.
//! Each is clamped to a box, the excess penalised.
//!
//! **Order of the search** (deterministic):
//! 1. The landing order (given, or by the estimated time to go, see
//!    [`crate::problem::LandingOrder::ByTimeToGo`]).
//! 2. For each UAV in landing order, its own 3-parameter search with those before
//!    it fixed: its constraints, its separation from those before it, and its slot
//!    (t_first + k Δ, t_first the first UAV's arrival unless the schedule fixes it).
//!    The first UAV's minimizes J outright. Starts tried in turn until one ends
//!    feasible: the heuristic start (τf from the turns, or from the slot time at the
//!    mean of the start and arrival airspeeds; κ0 toward the line of sight), the same
//!    with κ0 mirrored, and with τf × 1.5.
//! 3. With M > 1, the joint 3M-parameter search of the whole problem (every
//!    constraint, every pair, every slot; J summed), started at step 2's answer, so
//!    it can only improve on it.
//! 4. The answer flown again, every constraint reported against its limits.

use crate::constraints::{Limits, Tally, Who};
use crate::dynamics::{Flown, Leg, Model};
use crate::error::PlanError;
use crate::plan::{Constraint, HoldPlan, LeastSeparation, Node, PhaseStats, Plan, SolverStats, UavPlan};
use crate::problem::{Arrival, Cost, Hold, LandingOrder, Problem};
use crate::search::{self, Score, SearchSettings};
use crate::separation::{SeparationCheck, Track};
use shipland_aircraft::aero::G;
use shipland_framework::math;

type V3 = [f64; 3];

fn unit(a: V3) -> V3 {
    let n = math::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    [a[0] / n, a[1] / n, a[2] / n]
}

/// Searches started from the best points of the scan, at most (until one ends feasible).
const STARTS: usize = 3;

/// Initial step of the searches, in the scaled parameters.
const INITIAL_STEP: f64 = 0.15;

/// Everything fixed during one solve.
pub(crate) struct Planner<'p> {
    pub problem: &'p Problem,
    pub model: Model,
    pub legs: Vec<Leg>,
    /// Indices of the UAVs in landing order.
    pub order: Vec<usize>,
    limits: Limits,
    separation_check: SeparationCheck,
    /// The same, every sample taken (for the report).
    separation_exact: SeparationCheck,
    /// Turn estimates per UAV: (time to go [s], signed heading change to the line of sight [rad]).
    estimates: Vec<(f64, f64, f64)>,
    /// Each UAV's holding orbits, if it holds: what the plan reports, and their samples.
    holds: Vec<Option<(HoldPlan, Vec<Node>)>>,
}

/// The estimated time to go of `leg` (straight line plus the two turns at the
/// tightest radius, at the start airspeed), the signed heading change to the line
/// of sight, and that path's length.
fn estimate_of(leg: &Leg) -> (f64, f64, f64) {
    let d = [
        leg.end[0] - leg.start[0],
        leg.end[1] - leg.start[1],
        leg.end[2] - leg.start[2],
    ];
    let los = math::atan2(d[1], d[0]);
    let chi0 = math::atan2(leg.tangent0[1], leg.tangent0[0]);
    let chif = math::atan2(leg.tangent_f[1], leg.tangent_f[0]);
    let turn0 = math::wrap_pi(los - chi0);
    let turnf = math::wrap_pi(chif - los);
    let radius = 1.0 / leg.kappa_ref;
    let path_estimate = leg.distance + radius * (turn0.abs() + turnf.abs());
    (path_estimate / leg.airspeed0, turn0, path_estimate)
}

impl<'p> Planner<'p> {
    pub fn new(problem: &'p Problem) -> Result<Self, PlanError> {
        problem.validate()?;
        let model = Model::new(problem)?;
        let v = &problem.vehicle;
        let end = problem.arrival_point_m();
        let follow_on_m = match &problem.arrival {
            Arrival::Glideslope { length_m, .. } => *length_m,
            Arrival::Coordinated { .. } => 0.0,
        };
        let mut legs = Vec::with_capacity(problem.uavs.len());
        let mut estimates = Vec::with_capacity(problem.uavs.len());
        for (i, u) in problem.uavs.iter().enumerate() {
            let (sg, cg) = math::sin_cos(u.gamma_deg.to_radians());
            let (sm, cm) = math::sin_cos(u.mu_deg.to_radians());
            let va = [u.airspeed_mps * cg * cm, u.airspeed_mps * cg * sm, u.airspeed_mps * sg];
            let vg = [
                va[0] + problem.wind_mps[0],
                va[1] + problem.wind_mps[1],
                va[2] + problem.wind_mps[2],
            ];
            let h = math::hypot(vg[0], vg[1]);
            if h < 1.0 {
                return Err(PlanError::Invalid {
                    field: format!("uavs[{i}]"),
                    message: "its ground velocity at the start has no horizontal part; the path needs a heading"
                        .to_string(),
                });
            }
            let tangent0 = unit(vg);
            let left0 = [-vg[1] / h, vg[0] / h, 0.0];
            // The arrival direction exists: `validate` checked every UAV has one.
            let tangent_f = unit(problem.arrival_direction(&u.name).unwrap_or([1.0, 0.0, 0.0]));
            let d = [
                end[0] - u.position_m[0],
                end[1] - u.position_m[1],
                end[2] - u.position_m[2],
            ];
            let distance = math::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).max(1.0);
            let kappa_ref = G * math::tan(v.phi_max_deg.to_radians()) / (u.airspeed_mps * u.airspeed_mps);
            let drag = model.level_drag(u.airspeed_mps, u.position_m[2]);
            let nu0 = math::sqrt((drag / v.thrust_max_n).clamp(0.0, 1.0));
            let leg = Leg {
                name: u.name.clone(),
                start: u.position_m,
                tangent0,
                left0,
                airspeed0: u.airspeed_mps,
                nu0,
                end,
                tangent_f,
                airspeed_f: problem.arrival_airspeed_mps(),
                airspeed_rate_f: model.arrival_rate(
                    tangent_f,
                    problem.arrival_airspeed_mps(),
                    end[2],
                    v.delta_t_min + 2.0 * problem.margin * (v.delta_t_max - v.delta_t_min),
                ),
                distance,
                kappa_ref,
                follow_on_m,
                t0_s: 0.0,
                kappa0: None,
            };
            estimates.push(estimate_of(&leg));
            legs.push(leg);
        }
        let order = match &problem.schedule.order {
            LandingOrder::Given(names) => names
                .iter()
                // `validate` checked the names are exactly the UAVs'.
                .map(|n| problem.uavs.iter().position(|u| &u.name == n).unwrap_or(0))
                .collect(),
            LandingOrder::ByTimeToGo => {
                let mut idx: Vec<usize> = (0..legs.len()).collect();
                idx.sort_by(|&a, &b| {
                    estimates[a]
                        .0
                        .total_cmp(&estimates[b].0)
                        .then_with(|| legs[a].name.cmp(&legs[b].name))
                });
                idx
            }
        };
        let limits = Limits::new(problem, &Tally::new(problem.margin));
        let separation_check = SeparationCheck {
            e: problem.separation_m,
            allowance: problem.separation_allowance_m,
            step: problem.separation_step_s,
            exempt: match &problem.arrival {
                Arrival::Coordinated {
                    point_m,
                    exempt_radius_m,
                    ..
                } => Some((*point_m, *exempt_radius_m)),
                Arrival::Glideslope { .. } => None,
            },
            exact: false,
        };
        let separation_exact = SeparationCheck {
            exact: true,
            ..separation_check
        };
        Ok(Self {
            separation_check,
            separation_exact,
            problem,
            model,
            legs,
            holds: vec![None; problem.uavs.len()],
            order,
            limits,
            estimates,
        })
    }

    /// `orbits` holding orbits of UAV `i` where it starts (`spec`'s bank, its start
    /// airspeed, turning away from the other UAVs' starts): what the plan reports,
    /// their samples (every 10° of heading), and the leg it then flies.
    fn hold_for(&self, i: usize, orbits: usize, spec: &Hold) -> (HoldPlan, Vec<Node>, Leg) {
        let u = &self.problem.uavs[i];
        let leg = &self.legs[i];
        let w = self.problem.wind_mps;
        let va = u.airspeed_mps;
        let z = u.position_m[2];
        // Away from the others: the side their starts are not on, on the average.
        let side: f64 = self
            .problem
            .uavs
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != i)
            .map(|(_, o)| {
                (0..3)
                    .map(|c| (o.position_m[c] - u.position_m[c]) * leg.left0[c])
                    .sum::<f64>()
            })
            .sum();
        // +1 turning left (μ increasing; φ negative, the left wing down).
        let s = if side < 0.0 { 1.0 } else { -1.0 };
        let phi = spec.bank_deg.to_radians();
        let omega = G * math::tan(phi) / va;
        let period = 2.0 * core::f64::consts::PI / omega;
        let n_z = 1.0 / math::cos(phi);
        let (drag, cl) = self.model.turn_drag(va, z, n_z);
        let v = &self.problem.vehicle;
        let delta_t = math::sqrt((drag / v.thrust_max_n).clamp(0.0, 1.0));
        let mu0 = u.mu_deg.to_radians();
        let (s0, c0) = math::sin_cos(mu0);
        let r = va / (s * omega);
        let at = |t: f64| {
            let mu = mu0 + s * omega * t;
            let (sm, cm) = math::sin_cos(mu);
            let p = [
                u.position_m[0] + r * (sm - s0) + w[0] * t,
                u.position_m[1] - r * (cm - c0) + w[1] * t,
                u.position_m[2] + w[2] * t,
            ];
            let vg = [va * cm + w[0], va * sm + w[1], w[2]];
            (p, vg, mu)
        };
        const PER_ORBIT: usize = 36;
        let nodes: Vec<Node> = (0..=PER_ORBIT * orbits)
            .map(|j| {
                let t = period * j as f64 / PER_ORBIT as f64;
                let (p, vg, mu) = at(t);
                Node {
                    tau_m: 0.0,
                    time_s: t,
                    position_m: p,
                    velocity_mps: vg,
                    airspeed_mps: va,
                    airspeed_rate_mps2: 0.0,
                    gamma_rad: 0.0,
                    mu_rad: math::wrap_pi(mu),
                    phi_rad: -s * phi,
                    n_z,
                    n_x: 0.0,
                    thrust_n: drag,
                    delta_t,
                    lift_coefficient: cl,
                }
            })
            .collect();
        let exit_s = period * orbits as f64;
        let (p, vg, mu_exit) = at(exit_s);
        let h = math::hypot(vg[0], vg[1]);
        // The ground track's curvature as the orbits leave it (positive left).
        let (se, ce) = math::sin_cos(mu_exit);
        let accel = [-s * omega * va * se, s * omega * va * ce];
        let speed = math::sqrt(vg[0] * vg[0] + vg[1] * vg[1] + vg[2] * vg[2]);
        let kappa = (vg[0] * accel[1] - vg[1] * accel[0]) / (speed * speed * speed);
        let d = [leg.end[0] - p[0], leg.end[1] - p[1], leg.end[2] - p[2]];
        let held = Leg {
            start: p,
            tangent0: unit(vg),
            left0: [-vg[1] / h, vg[0] / h, 0.0],
            airspeed0: va,
            nu0: delta_t,
            distance: math::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).max(1.0),
            t0_s: exit_s,
            kappa0: Some(kappa),
            ..leg.clone()
        };
        let plan = HoldPlan {
            orbits,
            bank_deg: (-s * phi).to_degrees(),
            airspeed_mps: va,
            period_s: period,
            exit_s,
            exit_m: p,
            samples: nodes.len(),
        };
        (plan, nodes, held)
    }

    /// Holds UAV `i` (landing position `k` ≥ 1, slot `slot`) if its slot is far
    /// enough after its direct flight ([`Hold`]): the most whole orbits (at most
    /// `max_orbits`) after which its direct flight, the first UAV's planned flight
    /// `first_s` scaled by the ratio of the two legs' estimated times to go, and
    /// the slack still reach the slot. Whole orbits leave it on its heading at the
    /// start: its path then starts as the direct one would, from further back.
    fn decide_hold(&mut self, i: usize, slot: f64, first_s: f64) {
        let Some(spec) = self.problem.schedule.hold else { return };
        let est_first = self.estimates[self.order[0]].0;
        if est_first <= 0.0 {
            return;
        }
        for n in (1..=spec.max_orbits).rev() {
            let (plan, nodes, leg) = self.hold_for(i, n, &spec);
            let direct = first_s * estimate_of(&leg).0 / est_first;
            if plan.exit_s + direct + spec.slack_s <= slot {
                self.estimates[i] = estimate_of(&leg);
                self.legs[i] = leg;
                self.holds[i] = Some((plan, nodes));
                return;
            }
        }
    }

    fn settings(&self, budget: usize, stop_when_feasible: bool) -> SearchSettings {
        let s = &self.problem.solver;
        SearchSettings {
            method: s.method,
            epsilon: s.epsilon,
            max_evaluations: budget,
            initial_step: INITIAL_STEP,
            tolerance: s.tolerance,
            restarts: s.restarts,
            stop_when_feasible,
        }
    }

    fn cost_of(&self, f: &Flown) -> f64 {
        match self.problem.cost {
            Cost::TimeOfFlight => f.arrival_s(),
            Cost::PathLength => f.length_m,
            Cost::Fuel => f.fuel_kg,
        }
    }

    /// The heuristic start of UAV `i`, optionally aiming at arrival time `target_s`.
    fn start_point(&self, i: usize, target_s: Option<f64>) -> Vec<f64> {
        let leg = &self.legs[i];
        let (_, turn0, path_estimate) = self.estimates[i];
        let mut tau = 1.05 * path_estimate / leg.distance;
        if let Some(t) = target_s {
            let mean_speed = 0.5 * (leg.airspeed0 + leg.airspeed_f);
            tau = tau.max((t - leg.t0_s) * mean_speed / leg.distance);
        }
        let kappa = 0.5 * turn0.signum() * (turn0.abs() / core::f64::consts::FRAC_PI_2).min(1.0);
        let v = &self.problem.vehicle;
        let mut x = match self.model.law {
            crate::dynamics::Law::Throttle { .. } => vec![tau, kappa, 0.5],
            crate::dynamics::Law::Polynomial => vec![tau, kappa, 0.0],
            // The plateau at the start airspeed, ramps over a fifth of the path each.
            crate::dynamics::Law::Plateau => vec![
                tau,
                kappa,
                ((leg.airspeed0 - v.airspeed_min_mps) / (v.airspeed_max_mps - v.airspeed_min_mps)).clamp(0.0, 1.0),
                0.2,
                0.2,
            ],
        };
        x.resize(self.model.parameters_per_uav(), 0.0);
        x
    }

    /// The coarse scan around the heuristic start `x0`: τf × {1, 1.25, 1.6},
    /// κ0 ∈ {−0.9, −0.45, 0, 0.45, 0.9} + the heuristic's, the third parameter at
    /// three values; the heuristic start itself first.
    fn scan_points(&self, x0: &[f64]) -> Vec<Vec<f64>> {
        let thirds: [f64; 3] = match self.model.law {
            crate::dynamics::Law::Throttle { .. } => [0.2, 0.5, 0.8],
            crate::dynamics::Law::Polynomial => [-0.4, 0.0, 0.4],
            // Plateau airspeeds: 22, 28 and 33 m/s for the Silver Fox.
            crate::dynamics::Law::Plateau => [0.3, 0.6, 0.9],
        };
        let mut points = vec![x0.to_vec()];
        for tau in [1.0, 1.25, 1.6] {
            for kappa in [-0.9, -0.45, 0.0, 0.45, 0.9] {
                for third in thirds {
                    let mut x = x0.to_vec();
                    x[0] *= tau;
                    x[1] = (x0[1] + kappa).clamp(-1.0, 1.0);
                    x[2] = third;
                    points.push(x);
                }
            }
        }
        points
    }

    /// The slot time of landing position `k`, given the first arrival `first_s`.
    fn slot_s(&self, k: usize, first_s: f64) -> f64 {
        self.problem.schedule.first_arrival_s.unwrap_or(first_s) + k as f64 * self.problem.schedule.interval_s
    }

    /// Scores a set of flights (`flown[i]` None: UAV i not in the problem yet).
    /// With `focus`, only what involves that UAV is counted (the others are fixed).
    fn assess(
        &self,
        flown: &[Option<&Flown>],
        focus: Option<usize>,
        tally: &mut Tally,
        least: Option<&mut Option<LeastSeparation>>,
    ) -> f64 {
        let involved = |i: usize| focus.is_none_or(|f| f == i);
        let mut cost = 0.0;
        for (i, f) in flown.iter().enumerate() {
            if let Some(f) = f
                && involved(i)
            {
                self.limits.check_uav(f, Who::Uav(i), tally);
                tally.add_penalty(f.domain_excess);
                cost += self.cost_of(f);
            }
        }
        // The schedule, relative to the first in landing order.
        let first = flown[self.order[0]].map(Flown::arrival_s);
        let tol = self.problem.schedule.tolerance_s;
        for (k, &i) in self.order.iter().enumerate() {
            let Some(f) = flown[i] else { continue };
            if !involved(i) || (k == 0 && self.problem.schedule.first_arrival_s.is_none()) {
                continue;
            }
            let Some(first) = first else { continue };
            let slot = self.slot_s(k, first);
            let limit = crate::constraints::Limit {
                lo: slot - tol,
                hi: slot + tol,
                lo_search: slot - 0.5 * tol,
                hi_search: slot + 0.5 * tol,
                span: 1.0,
            };
            tally.sample(
                Constraint::ArrivalSlot,
                f.arrival_s(),
                &limit,
                Who::Uav(i),
                f.arrival_s(),
            );
        }
        self.separation(flown, focus, tally, least);
        cost
    }

    fn separation(
        &self,
        flown: &[Option<&Flown>],
        focus: Option<usize>,
        tally: &mut Tally,
        mut least: Option<&mut Option<LeastSeparation>>,
    ) {
        if self.problem.separation_m <= 0.0 {
            return;
        }
        let tracks: Vec<Option<Track<'_>>> = flown
            .iter()
            .enumerate()
            .map(|(i, f)| {
                f.map(|f| {
                    let prefix = self.holds[i].as_ref().map_or(&[][..], |(_, n)| &n[..]);
                    Track::new(prefix, &f.samples, self.legs[i].tangent_f, self.legs[i].follow_on_m)
                })
            })
            .collect();
        for a in 0..tracks.len() {
            for b in a + 1..tracks.len() {
                if focus.is_some_and(|f| f != a && f != b) {
                    continue;
                }
                let (Some(ta), Some(tb)) = (&tracks[a], &tracks[b]) else {
                    continue;
                };
                let names = [self.legs[a].name.as_str(), self.legs[b].name.as_str()];
                match least.as_deref_mut() {
                    Some(least) => self.separation_exact.pair(a, b, ta, tb, names, tally, least),
                    None => self.separation_check.pair(a, b, ta, tb, names, tally, &mut None),
                }
            }
        }
    }

    /// The score of UAV `i` alone at scaled parameters `x` (the others ignored).
    pub fn score_one(&self, i: usize, x: &[f64]) -> Score {
        let f = self.fly(i, x);
        let mut set: Vec<Option<&Flown>> = vec![None; self.legs.len()];
        set[i] = Some(&f);
        let mut tally = Tally::new(self.problem.margin);
        let cost = self.assess(&set, Some(i), &mut tally, None);
        Score {
            cost,
            penalty: tally.penalty,
        }
    }

    /// Flies UAV `i` at scaled parameters `x`.
    fn fly(&self, i: usize, x: &[f64]) -> Flown {
        self.model.fly(&self.legs[i], x, false)
    }

    /// Runs the whole search; see the module doc.
    pub fn solve(&mut self) -> Plan {
        let m = self.legs.len();
        let p = self.model.parameters_per_uav();
        let eps = self.problem.solver.epsilon;
        let mut phases = Vec::new();
        let mut xs: Vec<Vec<f64>> = vec![Vec::new(); m];
        let mut fixed: Vec<Option<Flown>> = vec![None; m];
        let mut first_arrival = None;
        let order = self.order.clone();
        for (k, &i) in order.iter().enumerate() {
            let target = match (k, self.problem.schedule.first_arrival_s, first_arrival) {
                (0, Some(t), _) => Some(t),
                (0, None, _) => None,
                (_, _, Some(first)) => Some(self.slot_s(k, first)),
                (_, _, None) => None,
            };
            if let (true, Some(slot), Some(first)) = (k > 0, target, first_arrival) {
                self.decide_hold(i, slot, first);
            }
            let x0 = self.start_point(i, target);
            let mut objective = |x: &[f64]| {
                let f = self.fly(i, x);
                let mut set: Vec<Option<&Flown>> = fixed.iter().map(Option::as_ref).collect();
                set[i] = Some(&f);
                let mut tally = Tally::new(self.problem.margin);
                let cost = self.assess(&set, Some(i), &mut tally, None);
                Score {
                    cost,
                    penalty: tally.penalty,
                }
            };
            // The coarse scan: the heuristic start and a grid around it, ranked.
            let mut scanned: Vec<(Vec<f64>, Score)> = self
                .scan_points(&x0)
                .into_iter()
                .map(|x| {
                    let sc = objective(&x);
                    (x, sc)
                })
                .collect();
            let mut evaluations = scanned.len();
            scanned.sort_by(|a, b| {
                if a.1.better_than(&b.1, eps) {
                    std::cmp::Ordering::Less
                } else if b.1.better_than(&a.1, eps) {
                    std::cmp::Ordering::Greater
                } else {
                    std::cmp::Ordering::Equal
                }
            });
            // After the first, any feasible point will do: the slot fixes its time.
            let settings = self.settings(self.problem.solver.max_evaluations_per_uav, k > 0);
            let mut best: Option<search::SearchResult> = None;
            let mut iterations = 0;
            for (start, _) in scanned.iter().take(STARTS) {
                let r = search::minimize(&mut objective, start, &settings);
                iterations += r.iterations;
                evaluations += r.evaluations;
                let done = r.score.feasible(eps);
                if best.as_ref().is_none_or(|b| r.score.better_than(&b.score, eps)) {
                    best = Some(r);
                }
                if done {
                    break;
                }
            }
            // At least one start ran, so `best` is set.
            let best = best.expect("one start at least");
            phases.push(PhaseStats {
                phase: self.legs[i].name.clone(),
                parameters: p,
                iterations,
                evaluations,
                converged: best.converged,
                feasible: best.score.feasible(eps),
            });
            let x = self.model.clamp_scaled(&best.x);
            let f = self.fly(i, &x);
            if k == 0 {
                first_arrival = Some(f.arrival_s());
            }
            fixed[i] = Some(f);
            xs[i] = x;
        }
        if m > 1 {
            let x0: Vec<f64> = xs.concat();
            let mut objective = |x: &[f64]| {
                let flown: Vec<Flown> = (0..m).map(|i| self.fly(i, &x[i * p..(i + 1) * p])).collect();
                let set: Vec<Option<&Flown>> = flown.iter().map(Some).collect();
                let mut tally = Tally::new(self.problem.margin);
                let cost = self.assess(&set, None, &mut tally, None);
                Score {
                    cost,
                    penalty: tally.penalty,
                }
            };
            let r = search::minimize(
                &mut objective,
                &x0,
                &self.settings(self.problem.solver.max_evaluations, false),
            );
            phases.push(PhaseStats {
                phase: "joint".to_string(),
                parameters: m * p,
                iterations: r.iterations,
                evaluations: r.evaluations,
                converged: r.converged,
                feasible: r.score.feasible(eps),
            });
            for (i, xi) in xs.iter_mut().enumerate() {
                *xi = self.model.clamp_scaled(&r.x[i * p..(i + 1) * p]);
            }
        }
        self.report(&xs, phases)
    }

    /// Flies the answer `xs` again and writes the plan.
    fn report(&self, xs: &[Vec<f64>], phases: Vec<PhaseStats>) -> Plan {
        let flown: Vec<Flown> = xs
            .iter()
            .enumerate()
            .map(|(i, x)| self.model.fly(&self.legs[i], x, true))
            .collect();
        let set: Vec<Option<&Flown>> = flown.iter().map(Some).collect();
        let mut tally = Tally::new(self.problem.margin);
        let mut least = None;
        let cost = self.assess(&set, None, &mut tally, Some(&mut least));
        let names: Vec<&str> = self.legs.iter().map(|l| l.name.as_str()).collect();
        let violations = tally.violations(&names);
        let first = flown[self.order[0]].arrival_s();
        let uavs = flown
            .into_iter()
            .enumerate()
            .map(|(i, f)| {
                let slot = self.order.iter().position(|&o| o == i).unwrap_or(0);
                let last = f.samples[f.samples.len() - 1];
                UavPlan {
                    name: self.legs[i].name.clone(),
                    landing_slot: slot,
                    arrival_time_s: f.arrival_s(),
                    slot_time_s: self.slot_s(slot, first),
                    time_of_flight_s: f.arrival_s(),
                    path_length_m: f.length_m,
                    fuel_kg: f.fuel_kg,
                    parameters: f.parameters.clone(),
                    tau_f_m: f.path[0].tau_f(),
                    path_coefficients: std::array::from_fn(|a| f.path[a].coefficients()),
                    speed: f.speed.clone(),
                    follow_on_direction: self.legs[i].tangent_f,
                    follow_on_speed_mps: math::sqrt(last.velocity_mps.iter().map(|v| v * v).sum()),
                    follow_on_m: self.legs[i].follow_on_m,
                    hold: self.holds[i].as_ref().map(|(h, _)| *h),
                    nodes: self.holds[i]
                        .iter()
                        .flat_map(|(_, n)| n.iter().copied())
                        .chain(f.nodes().copied())
                        .collect(),
                }
            })
            .collect();
        Plan {
            feasible: violations.is_empty(),
            cost,
            cost_kind: self.problem.cost,
            penalty: tally.penalty,
            violations,
            landing_order: self.order.iter().map(|&i| self.legs[i].name.clone()).collect(),
            least_separation: least,
            uavs,
            solver: SolverStats {
                method: self.problem.solver.method,
                iterations: phases.iter().map(|p| p.iterations).sum(),
                evaluations: phases.iter().map(|p| p.evaluations).sum(),
                phases,
            },
        }
    }
}
