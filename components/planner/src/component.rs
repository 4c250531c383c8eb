//! `formation_planner`: the planner on the ground station, as a block of the graph.
//!
//! It plans once, from what the ground station knows: at `plan_at_s` it takes each
//! UAV's DGPS track over the second before (its position and ground velocity), its
//! airspeed from telemetry, and the glideslope's top, direction and velocity from
//! the glideslope estimate; it predicts every UAV straight on to the instant the
//! plan is published, `solve_delay_s` later (the solve's time, fixed so that runs
//! stay deterministic: the solve itself is a pure function of those numbers), and
//! solves the problem of `problem_file` (its vehicle, limits, schedule, separation
//! and solver; its `uavs`, `arrival` and `wind_mps` are replaced by the measured
//! ones) in the ship's frame ([`crate`]: the glideslope stands still there, and
//! the wind is the assumed wind `wind_mps` less the net's velocity).
//!
//! From the publication on, output `referenceK` is UAV K's planned point at the
//! current time in {U} (the plan's cubic Hermite interpolation between nodes,
//! carried along with the net), which its path follower tracks in segment 1; at its
//! arrival at the glideslope's top the reference ends (`valid` false) and the
//! follower captures the glideslope.
//!
//! **Re-planning on a wave-off.** When a UAV that waved off starts its new approach
//! (its path follower's `segment` goes from 3, going around, to 1), the planner
//! measures the tracks again over the next second and re-plans, from their states
//! at the new publication `solve_delay_s` later, every UAV then on segment 1 that
//! has not reached the glideslope: the one that went around, and those still on
//! their way whose slot is at least one slot interval after the publication (one
//! nearer its slot keeps its reference: too near the end to re-plan). Those on their
//! way keep their slots, in their old order, at the slot interval of the plan
//! before (the first of them fixes the new plan's first arrival); the UAV that went
//! around takes the next slot after them; with none on their way it takes the first
//! slot at least one interval after the last slot given (a later one if it cannot
//! make that). UAVs on the glideslope or going around are not in the re-plan (the
//! latter re-plan when they start their own new approach), so the re-plan's
//! separation constraint covers the UAVs in it only; the separation monitor
//! measures every pair. A re-plan that is not feasible is not sent: every UAV keeps
//! the reference it had, and those without one (the one that went around, one
//! added) are re-planned alone into the slots after the last one given
//! (`replanN.alone.*`); if that is not feasible either, they fly their straight
//! lines to the glideslope's top. Each re-plan is reported (`replans`,
//! `replanN.*`); the per-UAV slot reports are the last slot each was given.
//!
//! **A UAV added.** The first plan is made for the UAVs heard in the second
//! before it (one heard for less than half of it is waited for); one not heard at
//! all (out of radio range, not yet launched) is planned without and, when it is
//! first heard, the planner measures the tracks again for 1 s and re-plans as after
//! a wave-off, the UAV added taking the next slot after the last one given
//! (`uavK.added_at_s`). The graph fixes how many UAVs there can be.
//!
//! **Holding.** With the problem's `schedule.hold`, a UAV whose slot is far later
//! than it could arrive flies whole orbits where it starts (in the ship's frame
//! they drift aft with the air), turning away from the others, before its planned
//! path ([`crate::problem::Hold`]); the reference follows the orbits, and each
//! UAV's `hold_orbits` (and `hold_exit_s`) is reported.
//!
//! **A plan that cannot meet the constraints is never sent as good.** The planner
//! then tries it without the problem's separation allowance (judged against E
//! either way), then widens the slots (Δ × 1.5, twice at most, each again with the
//! allowance, then without); if no plan is feasible, every
//! reference stays invalid (each path follower flies its own straight line to the
//! glideslope's top, the documented behaviour without a plan), `plan_valid` stays
//! false, and the log and `summary.json` name each violated constraint and by how
//! much.

use crate::plan::{Plan, UavPlan};
use crate::problem::{Arrival, Direction, LandingOrder, Problem, UavStart};
use serde::{Deserialize, Serialize};
use shipland_framework::component::{
    Builder, Component, FinishCtx, InputPort, LogLevel, Message, OutputCtx, OutputPort, StepError, UpdateCtx, Vec3,
};
use shipland_framework::math;
use shipland_framework::registry::Kind;
use shipland_framework::value::{Value, ValueType};
use shipland_guidance::reference::{self, ReferencePoint};

/// Parameters of [`FormationPlanner`].
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FormationPlannerParams {
    /// The planning problem (vehicle, limits, schedule, separation, solver), relative
    /// to the graph file; its `uavs`, `arrival` and `wind_mps` are replaced. Default:
    /// the shipped `models/planning/formation_3uav_problem.ron`.
    #[serde(default)]
    pub problem_file: Option<String>,
    /// UAVs planned for (ports `position1`… `positionN`).
    #[schemars(extend("unit" = "1", "range" = "[1, 5]"))]
    pub uavs: u32,
    /// When to plan (each UAV's track is measured over the second before).
    #[schemars(extend("unit" = "s", "range" = "[1, 1e5]"))]
    pub plan_at_s: f64,
    /// From planning to publication: the time the solve is taken to need.
    #[schemars(extend("unit" = "s", "range" = "[0, 60]"))]
    pub solve_delay_s: f64,
    /// The wind the ground station assumes (where the air blows to), in {U}.
    #[schemars(extend("unit" = "m/s", "range" = "[-50, 50]"))]
    pub wind_mps: [f64; 3],
}

/// One UAV's two fixes: the first at or after `plan_at_s − 1`, and the latest.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, Default, PartialEq)]
struct Track {
    first: Option<([f64; 3], f64)>,
    last: Option<([f64; 3], f64)>,
}

/// A UAV's plan as published: from `t0` on, carried along with the net's velocity
/// at that instant (the plan is made in the ship's frame).
#[derive(Serialize, Deserialize, Clone, Debug)]
struct Flown {
    plan: UavPlan,
    t0: f64,
    net_velocity: [f64; 3],
}

#[derive(Serialize, Deserialize, Clone, Debug, Default)]
struct PlannerState {
    tracks: Vec<Track>,
    /// The first plan's publication instant (None until a feasible one is made).
    published_at: Option<f64>,
    /// Each UAV's reference: its part of the last feasible plan that included it.
    #[serde(default)]
    refs: Vec<Option<Flown>>,
    planned: bool,
    /// When each UAV's path follower captured the glideslope (cleared when it goes
    /// around: it arrives again).
    arrived: Vec<Option<f64>>,
    /// Each UAV's path-follower segment at the last update.
    #[serde(default)]
    segments: Vec<i64>,
    /// Each UAV's slot (absolute time, s), as the last plan that included it gave.
    #[serde(default)]
    slots: Vec<Option<f64>>,
    /// The slot interval of the plan in use.
    #[serde(default)]
    interval_s: f64,
    /// The start of the tracks' window, and when a re-plan is due.
    #[serde(default)]
    track_from_s: f64,
    #[serde(default)]
    replan_at: Option<f64>,
    #[serde(default)]
    replans: u32,
    /// Whether the ground station has heard each UAV: it had a track when the
    /// first plan was made, or was heard since (a UAV added).
    #[serde(default)]
    known: Vec<bool>,
}

/// Kind `formation_planner`; see the module doc.
///
/// | port | type | unit | feedthrough |
/// |---|---|---|---|
/// | in `positionK`, `measured_atK`, `validK` | the UAV's DGPS fix, as the ground station has it | `m`, `s`, `1` | no |
/// | in `airspeedK` | `f64` | `m/s` | no |
/// | in `segmentK` (optional, 0) | `i64` | `1` | no (its path follower's segment: the arrival is reported against the slot; 3 → 1, a new approach after a wave-off, starts a re-plan) |
/// | in `p0`, `p_t`, `tangent`, `net_velocity`, `glideslope_valid`, `v_c` | the glideslope estimate | | no |
/// | out `referenceK` | message `ReferencePoint` | `1` | from the state |
/// | out `plan_valid` | `bool` | `1` | from the state |
pub struct FormationPlanner {
    p: FormationPlannerParams,
    problem: Problem,
    names: Vec<String>,
    position: Vec<InputPort<Vec3>>,
    measured_at: Vec<InputPort<f64>>,
    valid: Vec<InputPort<bool>>,
    airspeed: Vec<InputPort<f64>>,
    segment: Vec<InputPort<i64>>,
    p0: InputPort<Vec3>,
    p_t: InputPort<Vec3>,
    tangent: InputPort<Vec3>,
    net_velocity: InputPort<Vec3>,
    glideslope_valid: InputPort<bool>,
    v_c: InputPort<f64>,
    reference: Vec<OutputPort<Message>>,
    plan_valid: OutputPort<bool>,
    state: PlannerState,
}

impl Kind for FormationPlanner {
    const NAME: &'static str = "formation_planner";
    const SUMMARY: &'static str = "The near-optimal, deconflicted, scheduled plan of up to five UAVs to the glideslope's top (the paper's direct method)";
    const DEFAULT_RATE_HZ: Option<f64> = Some(20.0);
    type Params = FormationPlannerParams;
    fn defaults() -> String {
        "(problem_file: None, uavs: 3, plan_at_s: 2.0, solve_delay_s: 1.0, wind_mps: (0.0, 0.0, 0.0))".into()
    }

    fn build(p: FormationPlannerParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        let n = p.uavs as usize;
        if !(1..=5).contains(&n) {
            return Err(format!("uavs must be within [1, 5] (got {n})"));
        }
        let (file, text) = match &p.problem_file {
            Some(f) => {
                let bytes = b.read_file("problem_file", f)?;
                let text = std::str::from_utf8(&bytes).map_err(|_| format!("problem_file {f}: not UTF-8 text"))?;
                (f.clone(), text.to_string())
            }
            None => (
                "formation_3uav_problem.ron (built in)".to_string(),
                include_str!("../../../models/planning/formation_3uav_problem.ron").to_string(),
            ),
        };
        // A vehicle definition the problem names is read as the problem file is
        // (relative to it); the built-in problem's is the shipped Silver Fox.
        let built_in = p.problem_file.is_none();
        let dir = std::path::Path::new(&file)
            .parent()
            .map(std::path::Path::to_path_buf)
            .unwrap_or_default();
        let mut read = |rel: &str| -> Result<String, String> {
            if built_in {
                return match rel {
                    "../vehicles/silver_fox.ron" => Ok(shipland_aircraft::vehicle::SILVER_FOX.to_string()),
                    _ => Err("the built-in problem names only the shipped vehicle".to_string()),
                };
            }
            let path = dir.join(rel).display().to_string();
            let bytes = b.read_file("problem_file", &path)?;
            String::from_utf8(bytes.to_vec()).map_err(|_| format!("{path}: not UTF-8 text"))
        };
        let problem = Problem::from_ron_str_with(&text, &file, &mut read).map_err(|e| format!("problem_file: {e}"))?;
        if !matches!(problem.arrival, Arrival::Glideslope { .. }) {
            return Err(format!(
                "problem_file {file}: its arrival must be a Glideslope (the planner block plans to the glideslope's top)"
            ));
        }
        let names: Vec<String> = (1..=n).map(|k| format!("uav{k}")).collect();
        let mut position = Vec::new();
        let mut measured_at = Vec::new();
        let mut valid = Vec::new();
        let mut airspeed = Vec::new();
        let mut segment = Vec::new();
        for k in 1..=n {
            position.push(b.input::<Vec3>(&format!("position{k}"), "m", "the UAV's DGPS fix"));
            measured_at.push(b.input::<f64>(&format!("measured_at{k}"), "s", "instant of validity of the fix"));
            valid.push(b.input::<bool>(&format!("valid{k}"), "1", "the fix is valid"));
            airspeed.push(b.input::<f64>(&format!("airspeed{k}"), "m/s", "the UAV's airspeed (telemetry)"));
            segment.push(b.optional_input::<i64>(
                &format!("segment{k}"),
                "1",
                "the UAV's path-following segment (2: on the glideslope), to report its arrival against its slot",
                Value::I64(0),
            ));
        }
        let p0 = b.input::<Vec3>("p0", "m", "the glideslope's top");
        let p_t = b.input::<Vec3>("p_t", "m", "the net's centre (the glideslope's end)");
        let tangent = b.input::<Vec3>("tangent", "1", "unit vector down the glideslope");
        let net_velocity = b.input::<Vec3>("net_velocity", "m/s", "the net's velocity");
        let glideslope_valid = b.input::<bool>("glideslope_valid", "1", "the glideslope estimate is valid");
        let v_c = b.input::<f64>("v_c", "m/s", "airspeed along the glideslope");
        let ty = ValueType::Message(reference::message_type());
        let reference = (1..=n)
            .map(|k| b.output_of::<Message>(&format!("reference{k}"), ty.clone(), "1", "the UAV's planned point now"))
            .collect();
        let plan_valid = b.output::<bool>("plan_valid", "1", "a feasible plan is published");
        Ok(Box::new(FormationPlanner {
            state: PlannerState {
                tracks: vec![Track::default(); n],
                arrived: vec![None; n],
                segments: vec![0; n],
                slots: vec![None; n],
                refs: vec![None; n],
                known: vec![false; n],
                track_from_s: p.plan_at_s - 1.0,
                ..PlannerState::default()
            },
            p,
            problem,
            names,
            position,
            measured_at,
            valid,
            airspeed,
            segment,
            p0,
            p_t,
            tangent,
            net_velocity,
            glideslope_valid,
            v_c,
            reference,
            plan_valid,
        }))
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn add_scaled(a: [f64; 3], b: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]]
}

fn norm(a: [f64; 3]) -> f64 {
    math::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
}

impl FormationPlanner {
    /// The problem at the planning instant `t`, from the inputs; `None` while a
    /// track or the glideslope is not ready.
    fn problem_now(&self, ctx: &UpdateCtx<'_>, t_pub: f64, which: &[usize]) -> Option<(Problem, [f64; 3])> {
        if !ctx.input(self.glideslope_valid) {
            return None;
        }
        let mut pr = self.problem.clone();
        let v_net = ctx.input(self.net_velocity);
        let mut uavs = Vec::new();
        for &k in which {
            let tr = &self.state.tracks[k];
            let ((p1, t1), (p2, t2)) = (tr.first?, tr.last?);
            if t2 - t1 < 0.5 {
                return None;
            }
            let v = [
                (p2[0] - p1[0]) / (t2 - t1),
                (p2[1] - p1[1]) / (t2 - t1),
                (p2[2] - p1[2]) / (t2 - t1),
            ];
            // Straight on to the publication; the air-relative heading and path angle.
            let start = add_scaled(p2, v, t_pub - t2);
            let air = sub(v, self.p.wind_mps);
            let horizontal = math::sqrt(air[0] * air[0] + air[1] * air[1]);
            uavs.push(UavStart {
                name: self.names[k].clone(),
                position_m: start,
                airspeed_mps: ctx.input(self.airspeed[k]),
                gamma_deg: math::atan2(air[2], horizontal).to_degrees(),
                mu_deg: math::atan2(air[1], air[0]).to_degrees(),
            });
        }
        // The glideslope at the publication, in the ship's frame (which is {U} at
        // that instant and moves with the net from then on).
        let (p0, p_t, tangent) = (ctx.input(self.p0), ctx.input(self.p_t), ctx.input(self.tangent));
        let dt = t_pub - ctx.time_s();
        pr.uavs = uavs;
        pr.arrival = Arrival::Glideslope {
            top_m: add_scaled(p0, v_net, dt),
            direction: Direction {
                course_deg: math::atan2(tangent[1], tangent[0]).to_degrees(),
                gamma_deg: math::asin(tangent[2].clamp(-1.0, 1.0)).to_degrees(),
            },
            airspeed_mps: ctx.input(self.v_c),
            length_m: norm(sub(p0, p_t)),
        };
        pr.wind_mps = sub(self.p.wind_mps, v_net);
        Some((pr, v_net))
    }

    /// Publishes `plan` (feasible) at `t_pub`, carried with the net's velocity
    /// `v_net`: each UAV's reference and slot, reported and logged.
    fn adopt(
        &mut self,
        ctx: &mut UpdateCtx<'_>,
        what: &str,
        plan: Plan,
        (t_pub, v_net, interval): (f64, [f64; 3], f64),
    ) {
        ctx.log(
            LogLevel::Info,
            format!(
                "{what} published at {t_pub} s: landing order {}, slots {interval} s apart",
                plan.landing_order.join(", ")
            ),
        );
        for u in plan.uavs {
            ctx.report(&format!("{}.slot_time_s", u.name), t_pub + u.slot_time_s);
            ctx.report(&format!("{}.planned_arrival_s", u.name), t_pub + u.arrival_time_s);
            ctx.report(
                &format!("{}.hold_orbits", u.name),
                u.hold.map_or(0, |h| h.orbits) as u64,
            );
            if let Some(h) = &u.hold {
                ctx.report(&format!("{}.hold_exit_s", u.name), t_pub + h.exit_s);
                ctx.log(
                    LogLevel::Info,
                    format!(
                        "{} holds: {} orbit(s) at {:.0}° bank, {:.1} s each, leaving them at {:.1} s",
                        u.name,
                        h.orbits,
                        h.bank_deg,
                        h.period_s,
                        t_pub + h.exit_s
                    ),
                );
            }
            if let Some(k) = self.names.iter().position(|n| *n == u.name) {
                self.state.slots[k] = Some(t_pub + u.slot_time_s);
                self.state.refs[k] = Some(Flown {
                    plan: u,
                    t0: t_pub,
                    net_velocity: v_net,
                });
            }
        }
        self.state.published_at.get_or_insert(t_pub);
        self.state.interval_s = interval;
    }

    /// The re-plan after a wave-off (see the module doc), at `t`; waits while a
    /// track or the glideslope is not ready.
    fn replan(&mut self, ctx: &mut UpdateCtx<'_>, t: f64) -> Result<(), StepError> {
        let t_pub = t + self.p.solve_delay_s;
        let s = &self.state;
        let interval = if s.interval_s > 0.0 {
            s.interval_s
        } else {
            self.problem.schedule.interval_s
        };
        // On segment 1 and not due at its slot within an interval (those keep their
        // references: too near the end to re-plan).
        let which: Vec<usize> = (0..self.names.len())
            .filter(|&k| s.known[k] && s.segments[k] == 1 && s.arrived[k].is_none())
            .filter(|&k| s.slots[k].is_none_or(|slot| slot <= t || slot - t_pub >= interval))
            .collect();
        if which.is_empty() {
            self.state.replan_at = None;
            return Ok(());
        }
        let Some((problem, v_net)) = self.problem_now(ctx, t_pub, &which) else {
            return Ok(());
        };
        self.state.replan_at = None;
        self.state.replans += 1;
        let n = self.state.replans;
        ctx.report(&format!("replan{n}.at_s"), t);
        ctx.report(&format!("replan{n}.published_at_s"), t_pub);
        ctx.report("replans", n);
        let plan = self.replan_of(ctx, n, "", problem, &which, (t_pub, interval))?;
        // Not feasible with those on their way: the ones without a reference (the
        // one that went around, the one added) alone, the others keeping theirs.
        let alone: Vec<usize> = which
            .iter()
            .copied()
            .filter(|&k| self.state.refs[k].is_none())
            .collect();
        let plan = match plan {
            Some(p) => Some(p),
            None if !alone.is_empty() && alone.len() < which.len() => match self.problem_now(ctx, t_pub, &alone) {
                Some((problem, _)) => self.replan_of(ctx, n, ".alone", problem, &alone, (t_pub, interval))?,
                None => None,
            },
            None => None,
        };
        if let Some((plan, interval)) = plan {
            self.adopt(ctx, &format!("re-plan {n}"), plan, (t_pub, v_net, interval));
        }
        Ok(())
    }

    /// One attempt of re-plan `n` for the UAVs `which` (reported under
    /// `replan{n}{suffix}.*`): the plan and its slot interval if it is feasible.
    fn replan_of(
        &mut self,
        ctx: &mut UpdateCtx<'_>,
        n: u32,
        suffix: &str,
        mut problem: Problem,
        which: &[usize],
        (t_pub, interval): (f64, f64),
    ) -> Result<Option<(Plan, f64)>, StepError> {
        let s = &self.state;
        // Those on their way keep their slots, in their order; the others follow.
        let mut kept: Vec<(f64, usize)> = which
            .iter()
            .filter_map(|&k| s.slots[k].filter(|&slot| slot > t_pub).map(|slot| (slot, k)))
            .collect();
        kept.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut order: Vec<usize> = kept.iter().map(|&(_, k)| k).collect();
        let rest: Vec<usize> = which.iter().copied().filter(|k| !order.contains(k)).collect();
        order.extend(rest);
        // The first slot at least one interval after the last slot given to a UAV
        // not in this plan.
        let earliest = (0..self.names.len())
            .filter(|k| !which.contains(k))
            .filter_map(|k| s.slots[k])
            .fold(f64::NEG_INFINITY, f64::max)
            + interval;
        problem.schedule.interval_s = interval;
        problem.schedule.order = LandingOrder::Given(order.iter().map(|&k| self.names[k].clone()).collect());
        problem.schedule.first_arrival_s = kept.first().map(|&(slot, _)| slot - t_pub);
        let names: Vec<String> = which.iter().map(|&k| self.names[k].clone()).collect();
        let key = format!("replan{n}{suffix}");
        ctx.report(&format!("{key}.uavs"), names.join(", "));
        let (mut plan, mut interval) = self.solve(problem.clone(), ctx)?;
        if problem.schedule.first_arrival_s.is_none()
            && let Some(first) = plan.uavs.iter().map(|u| u.slot_time_s).reduce(f64::min)
            && t_pub + first < earliest
        {
            // Free, it would arrive too soon after the last slot given: fix its slot.
            problem.schedule.first_arrival_s = Some(earliest - t_pub);
            (plan, interval) = self.solve(problem, ctx)?;
        }
        ctx.report(&format!("{key}.feasible"), plan.feasible);
        ctx.report(&format!("{key}.landing_order"), plan.landing_order.join(", "));
        ctx.report(&format!("{key}.slot_interval_s"), interval);
        if let Some(l) = &plan.least_separation {
            ctx.report(&format!("{key}.planned_least_separation_m"), l.distance_m);
        }
        if plan.feasible {
            return Ok(Some((plan, interval)));
        }
        let why = describe(&plan);
        ctx.report(&format!("{key}.violations"), why.clone());
        ctx.log(
            LogLevel::Error,
            format!(
                "re-plan {n}{} is not feasible: {why}; the plan before stays, and {} fly their straight lines unless planned alone",
                if suffix.is_empty() { "" } else { " (those without a reference alone)" },
                names.join(", ")
            ),
        );
        Ok(None)
    }

    /// Solves, widening the slots up to twice if it must; the last plan tried. At
    /// each slot interval the problem's separation allowance is tried first, then
    /// none (a plan is judged against E alone, and one that keeps E is better than
    /// none: without a plan the UAVs fly straight lines that nothing deconflicts).
    fn solve(&self, mut pr: Problem, ctx: &mut UpdateCtx<'_>) -> Result<(Plan, f64), StepError> {
        let interval0 = pr.schedule.interval_s;
        let allowance = pr.separation_allowance_m;
        let allowances: &[f64] = if allowance > 0.0 { &[allowance, 0.0] } else { &[0.0] };
        let mut last = None;
        for attempt in 0..3 {
            let interval = interval0 * 1.5f64.powi(attempt);
            for &a in allowances {
                pr.schedule.interval_s = interval;
                pr.separation_allowance_m = a;
                let plan = crate::solve(&pr).map_err(|e| StepError(format!("the plan cannot be made: {e}")))?;
                if plan.feasible {
                    if a < allowance {
                        ctx.log(
                            LogLevel::Warning,
                            format!(
                                "the plan with slots {interval} s apart keeps E = {} m but not the {allowance} m allowance beyond it",
                                pr.separation_m
                            ),
                        );
                    }
                    return Ok((plan, interval));
                }
                ctx.log(
                    LogLevel::Warning,
                    format!(
                        "no feasible plan with slots {interval} s apart and {a} m of separation allowance ({})",
                        describe(&plan)
                    ),
                );
                last = Some((plan, interval));
            }
        }
        last.ok_or_else(|| StepError("no plan was tried".into()))
    }
}

/// The violations of a plan, one line.
fn describe(plan: &Plan) -> String {
    let v: Vec<String> = plan
        .violations
        .iter()
        .map(|v| {
            format!(
                "{:?} of {} at {:.1} s: {:.3} against {:.3} {}",
                v.constraint, v.uav, v.time_s, v.value, v.limit, v.unit
            )
        })
        .collect();
    if v.is_empty() { "none".into() } else { v.join("; ") }
}

impl Component for FormationPlanner {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        let t = ctx.time_s();
        let s = &self.state;
        for (k, &port) in self.reference.iter().enumerate() {
            let point = s.refs[k].as_ref().filter(|f| t >= f.t0).and_then(|f| {
                // Ends at the arrival: the follower captures the glideslope there.
                let tau = t - f.t0;
                (tau <= f.plan.arrival_time_s)
                    .then(|| crate::plan::state_at(&f.plan.nodes, tau))
                    .flatten()
                    .map(|(p, v, airspeed)| ReferencePoint {
                        position: add_scaled(p, f.net_velocity, tau),
                        velocity: add_scaled(v, f.net_velocity, 1.0),
                        time_s: t,
                        valid: true,
                        airspeed,
                    })
            });
            let value = point.map_or_else(
                || ValueType::Message(reference::message_type()).zero(),
                |p| p.to_value(),
            );
            if let Value::Message(fields) = value {
                ctx.set(port, &fields);
            }
        }
        let live = s.published_at.is_some_and(|t0| t >= t0);
        ctx.set(self.plan_valid, live);
        Ok(())
    }

    fn update(&mut self, ctx: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        let t = ctx.time_s();
        for k in 0..self.segment.len() {
            let seg = ctx.input(self.segment[k]);
            let before = std::mem::replace(&mut self.state.segments[k], seg);
            if seg == 3 {
                // Going around: it will arrive again, and its reference is spent (so
                // that a re-plan that is not feasible plans it alone, into a slot
                // after the last one given, rather than leaving it unscheduled).
                self.state.arrived[k] = None;
                self.state.refs[k] = None;
            }
            if self.state.arrived[k].is_none() && seg == 2 {
                self.state.arrived[k] = Some(t);
            }
            if before == 3 && seg == 1 && self.state.planned && self.state.replan_at.is_none() {
                // A new approach after a wave-off: measure the tracks again, then re-plan.
                ctx.log(
                    LogLevel::Info,
                    format!("{} starts a new approach: re-planning in 1 s", self.names[k]),
                );
                self.state.replan_at = Some(t + 1.0);
                self.state.track_from_s = t;
                self.state.tracks.iter_mut().for_each(|tr| *tr = Track::default());
            }
        }
        if self.state.planned && self.state.replan_at.is_none() {
            // A UAV heard for the first time since the plan (it came into radio
            // range, or was launched): measure the tracks again, then re-plan with it.
            if let Some(k) = (0..self.names.len()).find(|&k| !self.state.known[k] && ctx.input(self.valid[k])) {
                ctx.log(
                    LogLevel::Info,
                    format!(
                        "{} heard for the first time: a UAV added, re-planning in 1 s",
                        self.names[k]
                    ),
                );
                ctx.report(&format!("{}.added_at_s", self.names[k]), t);
                self.state.known[k] = true;
                self.state.replan_at = Some(t + 1.0);
                self.state.track_from_s = t;
                self.state.tracks.iter_mut().for_each(|tr| *tr = Track::default());
            } else {
                return Ok(());
            }
        }
        // The tracks: the first fix of the last second before planning, the latest.
        for k in 0..self.state.tracks.len() {
            if !ctx.input(self.valid[k]) {
                continue;
            }
            let fix = (ctx.input(self.position[k]), ctx.input(self.measured_at[k]));
            let tr = &mut self.state.tracks[k];
            if fix.1 >= self.state.track_from_s {
                if tr.first.is_none() {
                    tr.first = Some(fix);
                }
                tr.last = Some(fix);
            }
        }
        if let Some(at) = self.state.replan_at {
            if t + 1e-9 >= at {
                self.replan(ctx, t)?;
            }
            return Ok(());
        }
        if t + 1e-9 < self.p.plan_at_s {
            return Ok(());
        }
        let t_pub = t + self.p.solve_delay_s;
        // The UAVs heard over the last second; one heard only just, wait for; none
        // heard at all, plan without (it is added when it is heard).
        let tracks = &self.state.tracks;
        if tracks.iter().any(|tr| {
            tr.first
                .is_some_and(|(_, t1)| tr.last.is_some_and(|(_, t2)| t2 - t1 < 0.5))
        }) {
            return Ok(());
        }
        let heard: Vec<usize> = (0..self.names.len()).filter(|&k| tracks[k].first.is_some()).collect();
        if heard.is_empty() {
            return Ok(());
        }
        let Some((problem, v_net)) = self.problem_now(ctx, t_pub, &heard) else {
            return Ok(());
        };
        for &k in &heard {
            self.state.known[k] = true;
        }
        for k in (0..self.names.len()).filter(|k| !heard.contains(k)) {
            ctx.log(
                LogLevel::Warning,
                format!(
                    "{} not heard in the second before the plan: planned without it, and re-planned when it is heard",
                    self.names[k]
                ),
            );
        }
        let (plan, interval) = self.solve(problem, ctx)?;
        self.state.planned = true;
        ctx.report("planned_at_s", t);
        ctx.report("published_at_s", t_pub);
        ctx.report("slot_interval_s", interval);
        ctx.report("feasible", plan.feasible);
        ctx.report("cost", plan.cost);
        ctx.report("penalty", plan.penalty);
        ctx.report("evaluations", plan.solver.evaluations as u64);
        ctx.report("landing_order", plan.landing_order.join(", "));
        if let Some(l) = &plan.least_separation {
            ctx.report("planned_least_separation_m", l.distance_m);
        }
        if plan.feasible {
            self.adopt(ctx, "plan", plan, (t_pub, v_net, interval));
        } else {
            // The slots it could not meet (`adopt` reports a feasible plan's).
            for u in &plan.uavs {
                ctx.report(&format!("{}.slot_time_s", u.name), t_pub + u.slot_time_s);
                ctx.report(&format!("{}.planned_arrival_s", u.name), t_pub + u.arrival_time_s);
            }
            let why = describe(&plan);
            ctx.report("violations", why.clone());
            ctx.log(
                LogLevel::Error,
                format!("no feasible plan, even with slots {interval} s apart: {why}; every UAV flies its straight line to the glideslope's top"),
            );
        }
        Ok(())
    }

    fn finish(&mut self, ctx: &mut FinishCtx<'_>) {
        // Each UAV's arrival at the glideslope's top (its capture, at the planner's
        // rate) against its slot.
        for (k, name) in self.names.iter().enumerate() {
            if let (Some(t), Some(slot)) = (self.state.arrived[k], self.state.slots[k]) {
                ctx.report(&format!("{name}.arrived_s"), t);
                ctx.report(&format!("{name}.slot_error_s"), t - slot);
            }
        }
        if !self.state.planned {
            ctx.report("feasible", false);
            ctx.report("violations", "never planned: a track or the glideslope was not ready");
        }
    }

    shipland_framework::state_in_field!(state);
}
