//! `net_impact`: the evaluation of an autoland, on the truth side. It watches the
//! UAV's true position against the moving net's true plane, finds the instant the
//! UAV crosses it (interpolated between steps), and reports where it hit, whether
//! the net caught it, and how fast it closed; or, when it never crosses, that it
//! missed and by how much.
//!
//! Calls, at each of the block's steps at time t:
//! - `output` reads its inputs (feedthrough: they are the aircraft's and the
//!   ship's state and the UAV's span, so this makes no loop), refuses a span that
//!   does not fit the net, compares them with the sample of the
//!   previous step, and on the step of the crossing writes `impact` = true and
//!   reports the `impact.*` results. `crashed` is true once the UAV is below the
//!   sea (z < 0). Neither changes the state: `output` is a function of the state
//!   and the inputs.
//! - `update` does the same comparison, latches the impact and the crash, keeps
//!   the closest approach to the net's centre, and stores the sample.
//! - `finish`, when no impact was seen, reports the miss.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use shipland_framework::check;
use shipland_framework::component::{
    Builder, Component, FinishCtx, InputPort, LogLevel, OutputCtx, OutputPort, StepError, UpdateCtx, Vec3,
};
use shipland_framework::math;
use shipland_framework::registry::Kind;

/// Parameters of [`NetImpact`]; defaults in `models/guidance/net_impact.ron`.
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct NetImpactParams {
    /// The net's width W, the ship's `net.width_m`.
    ///
    /// It must be the ship's: the block checks it against the net's corners.
    #[schemars(extend("unit" = "m", "range" = "(0, 100]"))]
    pub net_width_m: f64,
    /// The net's height H, the ship's `net.height_m`.
    #[schemars(extend("unit" = "m", "range" = "(0, 100]"))]
    pub net_height_m: f64,
    /// Half the ship's width at the net: a crossing of the net's plane farther to
    /// the side than this plus half the UAV's span passes beside the hull.
    #[schemars(extend("unit" = "m", "range" = "(0, 1000]"))]
    pub clear_half_width_m: f64,
    /// Height above the net's centre over everything on the ship: a crossing
    /// higher than this plus half the UAV's span passes over it.
    #[schemars(extend("unit" = "m", "range" = "(0, 1000]"))]
    pub clear_height_m: f64,
}

/// One step's geometry: the UAV relative to the net, in {U} and in net axes.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
struct Sample {
    t_s: f64,
    /// r = p_UAV − c [m], {U}.
    r: Vector3<f64>,
    /// Signed distance to the net's plane, positive aft of it [m].
    plane: f64,
    /// Along the net's width from its centre, positive to starboard [m].
    lateral: f64,
    /// Along the net's height from its centre, positive up [m].
    vertical: f64,
}

/// The crossing of the net's plane.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct Crossing {
    pub time_s: f64,
    pub lateral_m: f64,
    pub vertical_m: f64,
    /// Speed of the UAV relative to the net along the net's normal, toward it, m/s.
    pub closure_speed_mps: f64,
}

/// What the block remembers between steps.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
struct ImpactState {
    previous: Option<Sample>,
    impact: Option<Crossing>,
    crashed: bool,
    /// Closest approach to the net's centre so far: (distance [m], time [s]).
    closest: Option<(f64, f64)>,
    /// The UAV's span at the last update [m], for the results at `finish`.
    span: Option<f64>,
    /// Crossings of the net's plane clear of the ship so far.
    passes: u32,
}

/// Kind `net_impact`: where and how the UAV meets the moving net.
///
/// # Geometry
/// From the ship's true net points: normal n̂ (aft), centre c, antennas p1 (lower
/// starboard corner) and p2 (upper port corner). The net's axes follow from the
/// diagonal u = p2 − p1 = W ŷ + H ẑ (ŷ to port, ẑ up along the net, both ⟂ n̂):
/// with x̂ = −n̂, ŷ = (W u − H x̂ × u)/(W² + H²), ẑ = x̂ × ŷ. (‖u‖ must be
/// √(W² + H²): a mismatch between this block's W, H and the ship's is an error.)
/// For the UAV at p, r = p − c and
///
/// ```text
/// plane distance δ = n̂ᵀ r  (> 0 aft of the net),   lateral = −ŷᵀ r,   vertical = ẑᵀ r
/// ```
///
/// **lateral** is positive to starboard: to the right as the approaching UAV
/// sees the net (it comes from astern). **vertical** is positive up.
///
/// # The crossing
/// The UAV crosses when δ goes from > 0 at the previous step to ≤ 0 at this one.
/// With f = δ₀ / (δ₀ − δ₁) the instant is t₀ + f (t₁ − t₀), and the lateral and
/// vertical coordinates are interpolated with the same f; the closure speed is
/// (δ₀ − δ₁)/(t₁ − t₀). For straight-line motion relative to a net that
/// translates without turning, r is linear in t over the step, so all of this is
/// exact; with the net rolling, the error is of second order in the step.
///
/// **Captured** when |lateral| ≤ (W − b)/2 and |vertical| ≤ H/2: laterally the
/// whole span must be inside the net's width (est.: no source found); b is the UAV's
/// own, input `wing_span` (a UAV subgraph's, from its airframe's parameter file),
/// and one outside [0, W) stops the run with the port's name; vertically the
/// UAV's centre must be within the net's height. The vertical rule takes the UAV
/// as flat: its wing and fuselage are a few tens of centimetres deep, so a
/// centre inside the net's height puts the wing into the mesh, and a centre
/// outside it puts most of the aircraft over or under the net.
///
/// **Missed.** A UAV that never crosses (it hits the water, turns away, or the
/// run ends first) is reported at `finish` as a miss: `impact.missed_plane`
/// true, `impact.captured` false, its closest approach to the net's centre
/// `impact.closest_approach_m` (and as `impact.error_m`, so that campaigns count
/// it as a miss of that size) and when it was (`impact.closest_approach_time_s`).
/// A crossing outside the net is an impact, not captured, with its coordinates,
/// unless it is clear of the ship: farther to the side than `clear_half_width_m`
/// (half the ship's beam) plus half the span, or higher than `clear_height_m`
/// plus half the span. Such a crossing (a go-around's turn in a tailwind carries
/// the UAV past the net's plane well beside or above the ship) is a **pass**: it
/// is logged, counted (`impact.passes`), and the block keeps watching for the
/// crossing that meets the ship.
///
/// # Results (`summary.json`: `results.<path>.impact.*`)
/// At the crossing: `error_m` (√(lateral² + vertical²)), `lateral_m`,
/// `vertical_m`, `captured`, `closure_speed_mps`, `time_s`, `missed_plane`
/// (false), `crashed` (false), `net_width_m`, `net_height_m`, `wing_span_m`. At
/// `finish` with no crossing: `error_m`, `captured` (false), `missed_plane` (true),
/// `closest_approach_m`, `closest_approach_time_s`, `crashed`, `net_width_m`,
/// `net_height_m`, `wing_span_m`. At `finish` in either case: `passes`.
///
/// # Ports
/// | port | type | unit | rate | feedthrough |
/// |---|---|---|---|---|
/// | in `position` | `Vec3` | `m` | the block's (the UAV's truth) | → every output |
/// | in `net_center` | `Vec3` | `m` | the block's (the ship's truth) | → every output |
/// | in `net_p1`, `net_p2` | `Vec3` | `m` | the block's | → every output |
/// | in `net_normal` | `Vec3` | `1` | the block's | → every output |
/// | in `wing_span` | `f64` | `m` | any (the UAV's) | → `impact`, `captured` |
/// | out `impact` | `bool` | `1` | the block's | true from the crossing's step on |
/// | out `captured` | `bool` | `1` | the block's | true from a capturing crossing on |
/// | out `crashed` | `bool` | `1` | the block's | true once z < 0 |
/// | out `plane_distance` | `f64` | `m` | the block's | δ now |
/// | out `lateral` | `f64` | `m` | the block's | the UAV's lateral coordinate now |
/// | out `vertical` | `f64` | `m` | the block's | the UAV's vertical coordinate now |
///
/// # Example
/// A UAV closing at 10 m/s on a net at rest crosses between two steps:
/// ```
/// # use shipland_framework::{harness::Harness, value::Value};
/// # let registry = shipland_guidance::registry();
/// let mut h = Harness::new(&registry, "net_impact", "()", 100.0)?;
/// h.set_input("net_center", Value::Vec3([0.0, 0.0, 9.0]))?;
/// h.set_input("net_p1", Value::Vec3([0.0, -3.0, 7.0]))?;
/// h.set_input("net_p2", Value::Vec3([0.0, 3.0, 11.0]))?;
/// h.set_input("net_normal", Value::Vec3([-1.0, 0.0, 0.0]))?;
/// h.set_input("wing_span", Value::F64(2.4))?; // the UAV's
/// for k in 0..10 {
///     // x = −0.455 + 0.1 k: through the plane x = 0 at t = 45.5 ms; 0.5 m to port, 0.2 m up.
///     h.set_input("position", Value::Vec3([-0.455 + 0.1 * k as f64, 0.5, 9.2]))?;
///     h.step()?;
/// }
/// assert_eq!(h.output("impact")?, &Value::Bool(true));
/// let r = h.reports();
/// assert!((r["impact.time_s"].as_f64().unwrap() - 0.0455).abs() < 1e-12);
/// assert!((r["impact.lateral_m"].as_f64().unwrap() + 0.5).abs() < 1e-12); // port is negative
/// assert_eq!(r["impact.captured"], true);
/// # Ok::<(), String>(())
/// ```
pub struct NetImpact {
    width: f64,
    height: f64,
    /// `clear_half_width_m`, `clear_height_m`.
    clear: (f64, f64),
    state: ImpactState,
    inputs: Inputs,
    outputs: Outputs,
}

struct Inputs {
    position: InputPort<Vec3>,
    net_center: InputPort<Vec3>,
    net_p1: InputPort<Vec3>,
    net_p2: InputPort<Vec3>,
    net_normal: InputPort<Vec3>,
    wing_span: InputPort<f64>,
}

struct Outputs {
    impact: OutputPort<bool>,
    captured: OutputPort<bool>,
    crashed: OutputPort<bool>,
    plane_distance: OutputPort<f64>,
    lateral: OutputPort<f64>,
    vertical: OutputPort<f64>,
}

impl Kind for NetImpact {
    const NAME: &'static str = "net_impact";
    const SUMMARY: &'static str =
        "Evaluation: crossing of the moving net's plane, impact point in net axes, capture, closure speed; misses";
    const DEFAULT_RATE_HZ: Option<f64> = Some(100.0);
    type Params = NetImpactParams;
    fn defaults() -> String {
        include_str!("../../../models/guidance/net_impact.ron").to_string()
    }

    fn build(p: NetImpactParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        // The schema checked every number against its range; the UAV's span is
        // checked against the width when it arrives (`span`).
        let (width, height) = (p.net_width_m, p.net_height_m);
        let clear = (p.clear_half_width_m, p.clear_height_m);
        let inputs = Inputs {
            position: b.input::<Vec3>("position", "m", "the UAV's true position in {U}"),
            net_center: b.input::<Vec3>("net_center", "m", "the net's true centre in {U}"),
            net_p1: b.input::<Vec3>("net_p1", "m", "the net's lower starboard corner in {U}"),
            net_p2: b.input::<Vec3>("net_p2", "m", "the net's upper port corner in {U}"),
            net_normal: b.input::<Vec3>("net_normal", "1", "the net's unit normal, aft"),
            wing_span: b.input::<f64>("wing_span", "m", "the UAV's wing span (its airframe's)"),
        };
        let outputs = Outputs {
            impact: b.output::<bool>("impact", "1", "true from the step the UAV crosses the net's plane"),
            captured: b.output::<bool>("captured", "1", "true from a crossing inside the capture area"),
            crashed: b.output::<bool>("crashed", "1", "true once the UAV is below the sea surface (z < 0)"),
            plane_distance: b.output::<f64>("plane_distance", "m", "signed distance to the net's plane, aft > 0"),
            lateral: b.output::<f64>(
                "lateral",
                "m",
                "UAV along the net's width from its centre, starboard > 0",
            ),
            vertical: b.output::<f64>("vertical", "m", "UAV along the net's height from its centre, up > 0"),
        };
        for input in [
            inputs.position,
            inputs.net_center,
            inputs.net_p1,
            inputs.net_p2,
            inputs.net_normal,
        ] {
            b.feedthrough(input, outputs.impact);
            b.feedthrough(input, outputs.captured);
            b.feedthrough(input, outputs.plane_distance);
            b.feedthrough(input, outputs.lateral);
            b.feedthrough(input, outputs.vertical);
        }
        b.feedthrough(inputs.position, outputs.crashed);
        // The span decides the capture; a bad one stops the run at the first output.
        b.feedthrough(inputs.wing_span, outputs.impact);
        b.feedthrough(inputs.wing_span, outputs.captured);
        Ok(Box::new(NetImpact {
            width,
            height,
            clear,
            state: ImpactState {
                previous: None,
                impact: None,
                crashed: false,
                closest: None,
                span: None,
                passes: 0,
            },
            inputs,
            outputs,
        }))
    }
}

/// The crossing between two samples, if δ goes from > 0 to ≤ 0 (see the kind's doc).
pub fn crossing(t0: f64, plane0: f64, at0: (f64, f64), t1: f64, plane1: f64, at1: (f64, f64)) -> Option<Crossing> {
    if !(plane0 > 0.0 && plane1 <= 0.0) {
        return None;
    }
    let f = plane0 / (plane0 - plane1);
    Some(Crossing {
        time_s: t0 + f * (t1 - t0),
        lateral_m: at0.0 + f * (at1.0 - at0.0),
        vertical_m: at0.1 + f * (at1.1 - at0.1),
        closure_speed_mps: (plane0 - plane1) / (t1 - t0),
    })
}

/// The least distance from the origin to the segment from `a` to `b`, and where
/// on it (0 at `a`, 1 at `b`).
fn closest_on_segment(a: Vector3<f64>, b: Vector3<f64>) -> (f64, f64) {
    let d = b - a;
    let dd = d.norm_squared();
    let s = if dd > 0.0 {
        (-a.dot(&d) / dd).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ((a + d * s).norm(), s)
}

/// Whether a crossing at (`lateral`, `vertical`) \[m\] of a net `width` × `height`
/// captures a UAV of span `span`: |lateral| ≤ (W − b)/2 and |vertical| ≤ H/2.
pub fn captures(width: f64, height: f64, span: f64, lateral: f64, vertical: f64) -> bool {
    lateral.abs() <= 0.5 * (width - span) && vertical.abs() <= 0.5 * height
}

impl NetImpact {
    /// The UAV's span from input `wing_span`, refused unless in [0, W): a UAV as
    /// wide as the net is never captured.
    fn span(&self, inputs: &shipland_framework::component::Inputs<'_>) -> Result<f64, StepError> {
        let b = inputs.input(self.inputs.wing_span);
        if (0.0..self.width).contains(&b) {
            return Ok(b);
        }
        Err(StepError(format!(
            "input `wing_span` is {} m, but it must be in [0, net_width_m) = [0, {}) m: a UAV as wide as the net is \
             never captured; check what feeds it (a UAV's `wing_span`, its airframe's `span_m`) and net_width_m",
            check::short_number(b),
            check::short_number(self.width)
        )))
    }

    /// This step's sample from the inputs.
    fn sample(&self, t_s: f64, inputs: &shipland_framework::component::Inputs<'_>) -> Result<Sample, StepError> {
        let i = &self.inputs;
        let input = |port: InputPort<Vec3>| Vector3::from(inputs.input(port));
        let (p, c) = (input(i.position), input(i.net_center));
        let (p1, p2, n) = (input(i.net_p1), input(i.net_p2), input(i.net_normal));
        let u = p2 - p1;
        let (w, h) = (self.width, self.height);
        let want = math::sqrt(w * w + h * h);
        if (u.norm() - want).abs() > 1e-6 * want || (n.norm() - 1.0).abs() > 1e-6 {
            return Err(StepError(format!(
                "the net's diagonal net_p2 − net_p1 is {:.6} m long and its normal {:.6}, but net_width_m {w} and \
                 net_height_m {h} give a diagonal of {want:.6} m and the normal must be a unit vector: set this \
                 block's net size to the ship's (ship.net.width_m, ship.net.height_m)",
                u.norm(),
                n.norm()
            )));
        }
        let x = -n;
        let y = (u * w - x.cross(&u) * h) * (w * w + h * h).recip();
        let z = x.cross(&y);
        let r = p - c;
        Ok(Sample {
            t_s,
            r,
            plane: n.dot(&r),
            lateral: -y.dot(&r),
            vertical: z.dot(&r),
        })
    }

    /// Whether crossing `c` of a UAV of span `span` is clear of the ship.
    fn passes_clear(&self, c: &Crossing, span: f64) -> bool {
        let (half_width, height) = self.clear;
        c.lateral_m.abs() > half_width + 0.5 * span || c.vertical_m > height + 0.5 * span
    }

    /// The crossing between the stored sample and `now`, unless one was seen already.
    fn new_crossing(&self, now: &Sample) -> Option<Crossing> {
        if self.state.impact.is_some() {
            return None;
        }
        let prev = self.state.previous?;
        crossing(
            prev.t_s,
            prev.plane,
            (prev.lateral, prev.vertical),
            now.t_s,
            now.plane,
            (now.lateral, now.vertical),
        )
    }
}

impl Component for NetImpact {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        let span = self.span(ctx)?;
        let (w, h) = (self.width, self.height);
        let now = self.sample(ctx.time_s(), ctx)?;
        let fresh = self.new_crossing(&now).filter(|c| !self.passes_clear(c, span));
        if let Some(c) = fresh {
            let captured = captures(w, h, span, c.lateral_m, c.vertical_m);
            ctx.report("impact.error_m", math::hypot(c.lateral_m, c.vertical_m));
            ctx.report("impact.lateral_m", c.lateral_m);
            ctx.report("impact.vertical_m", c.vertical_m);
            ctx.report("impact.captured", captured);
            ctx.report("impact.closure_speed_mps", c.closure_speed_mps);
            ctx.report("impact.time_s", c.time_s);
            ctx.report("impact.missed_plane", false);
            ctx.report("impact.crashed", false);
            ctx.report("impact.net_width_m", self.width);
            ctx.report("impact.net_height_m", self.height);
            ctx.report("impact.wing_span_m", span);
        }
        let impact = fresh.or(self.state.impact);
        let o = &self.outputs;
        ctx.set(o.impact, impact.is_some());
        ctx.set(
            o.captured,
            impact.is_some_and(|c| captures(w, h, span, c.lateral_m, c.vertical_m)),
        );
        let p = ctx.input(self.inputs.position);
        ctx.set(o.crashed, self.state.crashed || p[2] < 0.0);
        ctx.set(o.plane_distance, now.plane);
        ctx.set(o.lateral, now.lateral);
        ctx.set(o.vertical, now.vertical);
        Ok(())
    }

    fn update(&mut self, ctx: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        let span = self.span(ctx)?;
        let now = self.sample(ctx.time_s(), ctx)?;
        if let Some(c) = self.new_crossing(&now) {
            if self.passes_clear(&c, span) {
                self.state.passes += 1;
                ctx.log(
                    LogLevel::Info,
                    format!(
                        "passed the net's plane clear of the ship at {:.2} s ({:.1} m to starboard, {:.1} m up): not an impact",
                        c.time_s, c.lateral_m, c.vertical_m
                    ),
                );
            } else {
                self.state.impact = Some(c);
            }
        }
        let s = &mut self.state;
        s.span = Some(span);
        s.crashed |= ctx.input(self.inputs.position)[2] < 0.0;
        let (d, t) = match s.previous {
            Some(prev) => {
                let (d, f) = closest_on_segment(prev.r, now.r);
                (d, prev.t_s + f * (now.t_s - prev.t_s))
            }
            None => (now.r.norm(), now.t_s),
        };
        if s.closest.is_none_or(|(best, _)| d < best) {
            s.closest = Some((d, t));
        }
        s.previous = Some(now);
        Ok(())
    }

    fn finish(&mut self, ctx: &mut FinishCtx<'_>) {
        let s = &self.state;
        ctx.report("impact.passes", s.passes);
        if s.impact.is_some() {
            return;
        }
        let (d, t) = s.closest.unwrap_or((f64::INFINITY, 0.0));
        // JSON has no infinity: a block that never ran reports no distance.
        if d.is_finite() {
            ctx.report("impact.error_m", d);
            ctx.report("impact.closest_approach_m", d);
            ctx.report("impact.closest_approach_time_s", t);
        }
        ctx.report("impact.captured", false);
        ctx.report("impact.missed_plane", true);
        ctx.report("impact.crashed", s.crashed);
        ctx.report("impact.net_width_m", self.width);
        ctx.report("impact.net_height_m", self.height);
        if let Some(b) = s.span {
            ctx.report("impact.wing_span_m", b);
        }
    }

    shipland_framework::state_in_field!(state);
}

#[cfg(test)]
mod tests {
    use super::*;
    use shipland_framework::harness::Harness;
    use shipland_framework::value::Value;

    /// A bench with a level net of 6 × 4 m, normal aft along −x.
    fn bench() -> Harness {
        Harness::new(&crate::registry(), "net_impact", "()", 100.0).unwrap()
    }

    fn set_net(h: &mut Harness, c: Vec3) {
        h.set_input("net_center", Value::Vec3(c)).unwrap();
        h.set_input("net_p1", Value::Vec3([c[0], c[1] - 3.0, c[2] - 2.0]))
            .unwrap();
        h.set_input("net_p2", Value::Vec3([c[0], c[1] + 3.0, c[2] + 2.0]))
            .unwrap();
        h.set_input("net_normal", Value::Vec3([-1.0, 0.0, 0.0])).unwrap();
        h.set_input("wing_span", Value::F64(2.4)).unwrap();
    }

    fn report(h: &Harness, key: &str) -> f64 {
        let v = h.reports().get(key).unwrap_or_else(|| panic!("no report {key}"));
        v.as_f64().or(v.as_bool().map(f64::from)).unwrap()
    }

    /// Runs the UAV at `c(t) + r(t)` until `impact` or `crashed`, or `t_end`.
    fn fly(h: &mut Harness, c: impl Fn(f64) -> Vec3, r: impl Fn(f64) -> Vec3, t_end: f64) {
        while h.time().as_secs_f64() < t_end {
            let t = h.time().as_secs_f64();
            let (c, r) = (c(t), r(t));
            set_net(h, c);
            h.set_input("position", Value::Vec3([c[0] + r[0], c[1] + r[1], c[2] + r[2]]))
                .unwrap();
            h.step().unwrap();
            if h.output("impact").unwrap() == &Value::Bool(true) || h.output("crashed").unwrap() == &Value::Bool(true) {
                return;
            }
        }
    }

    #[test]
    fn the_crossing_of_a_moving_net_is_exact_for_straight_line_motion() {
        // The net moves East at 10 m/s; the UAV, relative to it, starts 100.024 m
        // aft, 1 m to port and 0.5 m up, and closes at 8 m/s while drifting
        // 0.4 m/s to starboard (−y) and sinking 0.3 m/s. By hand: it crosses at
        // t* = 100.024 / 8 = 12.503 s (between the 10 ms steps at 12.50 and 12.51),
        // at y = 1 − 0.4 t* = −4.0012 m (lateral +4.0012 m, starboard) and
        // z = 0.5 − 0.3 t* = −3.2509 m. The motion is linear: the interpolation is
        // exact, so only rounding (≈ 1e-13 relative) is left.
        let mut h = bench();
        let net = |t: f64| [-45.0 + 10.0 * t, 0.0, 9.0];
        let rel = |t: f64| [-100.024 + 8.0 * t, 1.0 - 0.4 * t, 0.5 - 0.3 * t];
        fly(&mut h, net, rel, 20.0);
        assert!((report(&h, "impact.time_s") - 12.503).abs() < 1e-11);
        assert!((report(&h, "impact.lateral_m") - 4.0012).abs() < 1e-11);
        assert!((report(&h, "impact.vertical_m") + 3.2509).abs() < 1e-11);
        assert!((report(&h, "impact.error_m") - 4.0012f64.hypot(3.2509)).abs() < 1e-11);
        assert!((report(&h, "impact.closure_speed_mps") - 8.0).abs() < 1e-11);
        // 4 m to starboard is outside (6 − 2.4)/2 = 1.8 m: not captured.
        assert_eq!(report(&h, "impact.captured"), 0.0);
        assert_eq!(report(&h, "impact.missed_plane"), 0.0);
        assert_eq!(report(&h, "impact.net_width_m"), 6.0);
        // The run stops on `impact` (the step at 12.51 s); were it to go on, the
        // output stays up and nothing is reported again.
        assert_eq!(h.time().as_secs_f64(), 12.52);
        fly(&mut h, net, |t| [8.0 * (t - 12.503), -4.0, -3.0], 12.6);
        assert_eq!(h.output("impact").unwrap(), &Value::Bool(true));
        assert!((report(&h, "impact.time_s") - 12.503).abs() < 1e-11);
    }

    #[test]
    fn a_crossing_clear_of_the_ship_is_a_pass_and_the_block_keeps_watching() {
        // Beside the hull (30 m to starboard: beyond 6.85 + 1.2 m), then over the
        // ship (25 m up: above 20 + 1.2 m), each time going back aft of the
        // plane; then into the net, 1 m to starboard.
        let mut h = bench();
        let rel = |t: f64| -> Vec3 {
            // 5 m aft to 5 m forward of the plane and back every 2 s: forward
            // crossings at 0.5, 2.5 and 4.5 s.
            let x = -5.0 + 10.0 * (1.0 - ((t % 2.0) - 1.0).abs());
            match t {
                t if t < 1.5 => [x, -30.0, 0.0],
                t if t < 3.5 => [x, 0.0, 25.0],
                _ => [x, -1.0, 0.5],
            }
        };
        fly(&mut h, |_| [0.0, 0.0, 9.0], rel, 10.0);
        assert!((report(&h, "impact.lateral_m") - 1.0).abs() < 1e-9);
        assert_eq!(report(&h, "impact.captured"), 1.0);
        let t = report(&h, "impact.time_s");
        assert!((t - 4.5).abs() < 1e-9, "the impact is the third crossing, at {t} s");
        h.finish();
        assert_eq!(report(&h, "impact.passes"), 2.0);
    }

    #[test]
    fn a_uav_in_the_capture_area_is_captured_and_one_outside_it_is_not() {
        // The rule: |lateral| ≤ (W − b)/2 = 1.8 m and |vertical| ≤ H/2 = 2 m.
        assert!(captures(6.0, 4.0, 2.4, 1.8, 2.0) && captures(6.0, 4.0, 2.4, -1.8, -2.0));
        assert!(!captures(6.0, 4.0, 2.4, 1.81, 0.0) && !captures(6.0, 4.0, 2.4, 0.0, -2.01));
        // And through the block: a crossing 1 m to starboard, 1.5 m up.
        let mut h = bench();
        fly(&mut h, |_| [0.0, 0.0, 9.0], |t| [-5.0 + 10.0 * t, -1.0, 1.5], 2.0);
        assert_eq!(report(&h, "impact.captured"), 1.0);
        assert_eq!(h.output("captured").unwrap(), &Value::Bool(true));
        assert!((report(&h, "impact.lateral_m") - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_uav_that_never_crosses_is_a_miss_with_its_closest_approach() {
        // Net at rest at (0, 0, 9). The UAV flies along the net's plane 20 m aft
        // of it, North at 10 m/s from 30 m South, sinking 1 m/s from the net's
        // height, into the sea at t = 9 s. |r|² = 400 + (10t − 30)² + t² is least
        // where its derivative 20 (10t − 30) + 2t vanishes, t = 600/202 s. Linear
        // motion: the closest point on each step's segment is exact.
        let mut h = bench();
        fly(&mut h, |_| [0.0, 0.0, 9.0], |t| [-20.0, -30.0 + 10.0 * t, -t], 20.0);
        assert_eq!(h.output("crashed").unwrap(), &Value::Bool(true));
        assert!((h.time().as_secs_f64() - 9.02).abs() < 1e-9, "stopped at {}", h.time());
        h.finish();
        let t_min: f64 = 600.0 / 202.0;
        let d_min = (400.0f64 + (10.0 * t_min - 30.0).powi(2) + t_min * t_min).sqrt();
        assert!((report(&h, "impact.closest_approach_m") - d_min).abs() < 1e-9);
        assert!((report(&h, "impact.closest_approach_time_s") - t_min).abs() < 1e-9);
        assert_eq!(report(&h, "impact.error_m"), report(&h, "impact.closest_approach_m"));
        assert_eq!(report(&h, "impact.missed_plane"), 1.0);
        assert_eq!(report(&h, "impact.captured"), 0.0);
        assert_eq!(report(&h, "impact.crashed"), 1.0);
        assert!(!h.reports().contains_key("impact.lateral_m"));
    }

    #[test]
    fn a_net_size_unlike_the_ships_is_an_error_naming_the_fix() {
        let mut h = Harness::new(&crate::registry(), "net_impact", "(net_width_m: 8.0)", 100.0).unwrap();
        set_net(&mut h, [0.0, 0.0, 9.0]);
        assert_eq!(
            h.step().unwrap_err(),
            "the net's diagonal net_p2 − net_p1 is 7.211103 m long and its normal 1.000000, but net_width_m 8 and \
             net_height_m 4 give a diagonal of 8.944272 m and the normal must be a unit vector: set this block's net \
             size to the ship's (ship.net.width_m, ship.net.height_m)"
        );
    }

    #[test]
    fn the_span_is_the_uav_s_and_one_as_wide_as_the_net_stops_the_run() {
        // The same crossing, 2 m to starboard: inside (6 − 1.6)/2 = 2.2 m for a
        // 1.6 m span, outside (6 − 2.8956)/2 = 1.55 m for the Aerosonde's.
        for (span, captured) in [(1.6, 1.0), (2.8956, 0.0)] {
            let mut h = bench();
            let c = [0.0, 0.0, 9.0];
            set_net(&mut h, c);
            h.set_input("wing_span", Value::F64(span)).unwrap();
            for k in 0..100 {
                let x = -5.0 + 0.1 * k as f64;
                h.set_input("position", Value::Vec3([x, -2.0, 9.0])).unwrap();
                h.step().unwrap();
            }
            h.finish();
            assert_eq!(report(&h, "impact.captured"), captured, "span {span}");
            assert_eq!(report(&h, "impact.wing_span_m"), span);
        }
        let mut h = bench();
        set_net(&mut h, [0.0, 0.0, 9.0]);
        h.set_input("wing_span", Value::F64(6.0)).unwrap();
        assert_eq!(
            h.step().unwrap_err(),
            "input `wing_span` is 6 m, but it must be in [0, net_width_m) = [0, 6) m: a UAV as wide as the net is \
             never captured; check what feeds it (a UAV's `wing_span`, its airframe's `span_m`) and net_width_m"
        );
    }

    #[test]
    fn bad_parameters_are_refused_by_name() {
        let err = |p: &str| Harness::new(&crate::registry(), "net_impact", p, 100.0).err().unwrap();
        // The span is the UAV's now (input `wing_span`), no longer a parameter.
        assert_eq!(err("(wing_span_m: 2.4)"), "unknown parameter `wing_span_m`");
        assert_eq!(
            err("(net_height_m: 0.0)"),
            "net_height_m must be within (0, 100] m (got 0); the net's height H, the ship's `net.height_m`"
        );
    }

    #[test]
    fn a_restored_state_resumes_bit_for_bit() {
        let net = |t: f64| [10.0 * t, 0.0, 9.0];
        let rel = |t: f64| [-30.0 + 8.0 * t, 0.2, -0.1];
        let mut a = bench();
        fly(&mut a, net, rel, 1.0);
        let mut b = bench();
        fly(&mut b, net, rel, 1.0);
        b.load_state(&a.save_state().unwrap()).unwrap();
        fly(&mut a, net, rel, 5.0);
        fly(&mut b, net, rel, 5.0);
        assert_eq!(a.component_state().unwrap(), b.component_state().unwrap());
        assert_eq!(a.reports(), b.reports());
    }
}
