//! The approach's management on the ground station: the airspeed that keeps the
//! closure speed on the net inside a band whatever the wind, the gates that wave
//! an approach off when it cannot succeed, and the go-around that brings the UAV
//! back to a new approach.
//!
//! Order of calls, at each guidance step of the path follower:
//! [`TrackWind::update`] with the UAV's telemetered airspeed and its tracked
//! ground velocity along the line being flown; then, on an approach,
//! [`Approach::airspeed`] for that line and [`Approach::check`] for a reason to
//! wave off; while going around, [`GoAround::step`] for what to fly.
//!
//! # Closure speed
//! Relative to the net, a UAV flying along a line of horizontal direction t̂ at
//! airspeed V closes on it at c = V + W_t − v_t: W_t the wind along t̂, v_t the
//! net's speed along it. In a beam wind at 20 m/s against a ship at 10 m/s c is
//! ≈ 10 m/s; steaming into a 10 m/s wind (how ships recover aircraft) it is 0,
//! and a fixed airspeed never reaches the net. The ground station commands
//! V = clamp(v_c, c_min − Ŵ_t + v_t, c_max − Ŵ_t + v_t), then clamps it into the
//! vehicle's airspeed envelope; Ŵ is its own estimate of the wind.
//!
//! # The wind estimate
//! From what the ground station has: the UAV's ground velocity v_g (its DGPS
//! track) and its airspeed V (telemetry, its horizontal part from the tracked
//! climb rate). Along the line flown, with the heading taken along the track,
//! W_t = t̂ᵀ v_g − V, averaged: a running mean over the first τ_W, then
//! low-passed with time constant τ_W; updated only on an approach (not in a
//! go-around's turns) once the UAV's tracked velocity is known to 1 m/s, and used
//! once it has averaged τ_W. Which is what the closure needs, and
//! errs on the safe side: in a crosswind the UAV crabs, t̂ᵀ v_g = V cos(crab) +
//! W_t, and the estimate takes V (1 − cos crab) more headwind than there is
//! (≈ 1.3 m/s at 7 m/s across 20 m/s), so the airspeed is that much higher and the
//! closure that much faster. (A full wind vector from airspeed alone leaves the
//! part across the air velocity unobserved until the UAV turns; drifting there it
//! turned the along-track part to the unsafe side, and a UAV fell behind the
//! ship.)
//!
//! # Wave-off
//! An approach is waved off, while the UAV is still farther than
//! `commit_distance_m` from the net (inside it a breakaway could reach the net's
//! plane), when:
//! - at a gate's distance to go, the cross-track or vertical error on the
//!   glideslope exceeds the gate's;
//! - the closure the UAV can reach inside its envelope, with the estimated wind,
//!   is at most `wave_off_below_mps` on the glideslope (under the band's low
//!   end: an approach a little slower than the band is slow, not hopeless), or
//!   at most 0 on the way to it (segment 1, higher up, where the wind is
//!   stronger and the UAV still descends into weaker);
//! - on the glideslope, the net estimate is not valid, or the UAV's fix or
//!   barometer is older than `max_estimate_age_s` (on segment 1 guidance goes on
//!   from the last estimates: the autopilot's own lost-link hold covers a gap).
//!
//! Each wave-off is counted with its reason and time; after `max_attempts`
//! approaches the UAV is sent away instead (it climbs out and leaves), and the
//! run's results say so.
//!
//! # The go-around
//! All in the net's frame (it moves with the ship): a breakaway turn to `side`
//! at the bank limit while climbing to the glideslope top's height
//! (+ `height_above_top_m`); a leg back along −t̂, `offset_m` to that side of the
//! glideslope; past the glideslope's top by `extend_m`, a turn back the same way
//! until the UAV heads for the top; then a new segment 1, a straight line to the
//! top, and the glideslope.

use crate::geometry::unit;
use nalgebra::{Vector2, Vector3};
use serde::{Deserialize, Serialize};
use shipland_framework::math;

/// The closure speed on the net that the approach keeps, relative to the net.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ClosureBand {
    /// Slowest closure the airspeed is set for.
    #[schemars(extend("unit" = "m/s", "range" = "[0, 100]"))]
    pub min_mps: f64,
    /// Fastest closure (what the net takes).
    #[schemars(extend("unit" = "m/s", "range" = "(0, 100]"))]
    pub max_mps: f64,
    /// An approach whose closure cannot reach this, at the top airspeed in the
    /// estimated wind, is waved off (at most `min_mps`).
    #[schemars(extend("unit" = "m/s", "range" = "[0, 100]"))]
    pub wave_off_below_mps: f64,
}

/// A wave-off gate: at `to_go_m` from the net, the errors on the glideslope must
/// be within these.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Gate {
    /// Distance to go to the net, along the glideslope.
    #[schemars(extend("unit" = "m", "range" = "(0, 10000]"))]
    pub to_go_m: f64,
    /// Largest cross-track error.
    #[schemars(extend("unit" = "m", "range" = "(0, 1000]"))]
    pub lateral_m: f64,
    /// Largest error above or below the glideslope.
    #[schemars(extend("unit" = "m", "range" = "(0, 1000]"))]
    pub vertical_m: f64,
}

/// Which way the UAV breaks away and flies its go-around.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq, schemars::JsonSchema)]
pub enum Side {
    /// To the left of the approach (counter-clockwise turns).
    Left,
    /// To the right (clockwise turns).
    Right,
}

/// The go-around's pattern.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GoAroundPattern {
    /// Which side the UAV breaks away to.
    pub side: Side,
    /// Distance of the leg back from the glideslope, to that side.
    #[schemars(extend("unit" = "m", "range" = "[0, 10000]"))]
    pub offset_m: f64,
    /// Height of the pattern above the glideslope's top.
    #[schemars(extend("unit" = "m", "range" = "[-1000, 1000]"))]
    pub height_above_top_m: f64,
    /// How far past the glideslope's top (behind it) the leg back goes before the
    /// turn in.
    #[schemars(extend("unit" = "m", "range" = "[0, 10000]"))]
    pub extend_m: f64,
    /// A turn ends when the UAV's track is within this angle of where it is going.
    #[schemars(extend("unit" = "deg", "range" = "(0, 90]"))]
    pub heading_tolerance_deg: f64,
}

/// Parameters of the approach's management; see the module doc.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ApproachParams {
    /// The closure speed on the net the airspeed command keeps.
    pub closure: ClosureBand,
    /// The slowest airspeed of an approach, as a fraction of the vehicle's approach
    /// airspeed v_c (which its own definition gives).
    #[schemars(extend("range" = "(0, 10]"))]
    pub airspeed_min_of_v_c: f64,
    /// The fastest airspeed of an approach, as a fraction of v_c.
    #[schemars(extend("range" = "(0, 10]"))]
    pub airspeed_max_of_v_c: f64,
    /// Time constant of the ground station's wind estimate.
    #[schemars(extend("unit" = "s", "range" = "(0, 10000]"))]
    pub wind_tau_s: f64,
    /// The gates, farthest first.
    pub gates: Vec<Gate>,
    /// Inside this distance to the net an approach is no longer waved off.
    #[schemars(extend("unit" = "m", "range" = "[0, 10000]"))]
    pub commit_distance_m: f64,
    /// Oldest the UAV's fix and barometer may be on an approach.
    #[schemars(extend("unit" = "s", "range" = "(0, 10000]"))]
    pub max_estimate_age_s: f64,
    /// Approaches at most, the first included (1: no go-around).
    #[schemars(extend("range" = "[1, 100]"))]
    pub max_attempts: u32,
    /// The go-around's pattern.
    pub go_around: GoAroundPattern,
}

impl ApproachParams {
    /// What the schema's ranges cannot say: the band and envelope the right way
    /// round, the gates farthest first and outside the commit distance.
    pub fn check(&self) -> Result<(), String> {
        let c = &self.closure;
        if c.min_mps > c.max_mps {
            return Err(format!(
                "approach.closure: min_mps {} is above max_mps {}; give the band low end first",
                c.min_mps, c.max_mps
            ));
        }
        if c.wave_off_below_mps > c.min_mps {
            return Err(format!(
                "approach.closure: wave_off_below_mps {} is above min_mps {}: an approach inside the band would be \
                 waved off",
                c.wave_off_below_mps, c.min_mps
            ));
        }
        if self.airspeed_min_of_v_c > self.airspeed_max_of_v_c {
            return Err(format!(
                "approach: airspeed_min_of_v_c {} is above airspeed_max_of_v_c {}",
                self.airspeed_min_of_v_c, self.airspeed_max_of_v_c
            ));
        }
        for (k, g) in self.gates.iter().enumerate() {
            if g.to_go_m <= self.commit_distance_m {
                return Err(format!(
                    "approach.gates[{k}] at {} m to go is inside commit_distance_m {} m, where an approach is no \
                     longer waved off; put the gate farther out or the commit distance nearer",
                    g.to_go_m, self.commit_distance_m
                ));
            }
            if k > 0 && g.to_go_m >= self.gates[k - 1].to_go_m {
                return Err(format!(
                    "approach.gates[{k}] at {} m to go is not nearer than gates[{}] at {} m: list the gates farthest first",
                    g.to_go_m,
                    k - 1,
                    self.gates[k - 1].to_go_m
                ));
            }
        }
        Ok(())
    }
}

/// The ground station's estimate of the wind along the line flown (module doc).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Default)]
pub struct TrackWind {
    /// W_t \[m/s\], positive with the flight (a tailwind), once a first airspeed
    /// has come.
    pub along_mps: Option<f64>,
    /// How long it has averaged \[s\].
    pub averaged_s: f64,
}

impl TrackWind {
    /// Takes one step of `dt` s along a line of horizontal direction `t_h`: the
    /// UAV's horizontal ground velocity `v_g`, its airspeed `airspeed` and climb
    /// rate `climb` (for the horizontal part of the airspeed), with time
    /// constant `tau`.
    pub fn update(&mut self, t_h: Vector2<f64>, v_g: Vector2<f64>, airspeed: f64, climb: f64, dt: f64, tau: f64) {
        let v_h = math::sqrt((airspeed * airspeed - climb * climb).max(0.0));
        let raw = t_h.dot(&v_g) - v_h;
        // A running mean until τ has been averaged (no prior, no start-up bias),
        // then a first-order low-pass of time constant τ.
        self.averaged_s += dt;
        let a = (dt / self.averaged_s).max(1.0 - math::exp(-dt / tau));
        let w = self.along_mps.unwrap_or(raw);
        self.along_mps = Some(w + (raw - w) * a);
    }

    /// The estimate, once it has averaged `tau` s.
    pub fn along(&self, tau: f64) -> Option<f64> {
        self.along_mps.filter(|_| self.averaged_s >= tau - 1e-9)
    }
}

/// Why an approach was waved off.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct WaveOff {
    pub time_s: f64,
    /// The approach it ended (1 the first).
    pub attempt: u32,
    pub reason: String,
}

/// An approach's management: the airspeed for the closure band and the gates.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Approach {
    /// The approach being flown, 1 the first.
    pub attempt: u32,
    /// The next gate to pass.
    pub next_gate: usize,
}

/// What an approach sees at one step, for its checks.
pub struct Situation {
    /// Distance to go to the net along the glideslope \[m\] (segment 2), or `None`
    /// on segment 1.
    pub to_go_m: Option<f64>,
    /// Cross-track and vertical error on the glideslope \[m\] (segment 2).
    pub lateral_m: f64,
    pub vertical_m: f64,
    /// The closure the UAV can reach within its envelope \[m/s\], when the wind is
    /// estimated, and the top airspeed it takes.
    pub reachable_closure_mps: Option<f64>,
    pub top_airspeed_mps: f64,
    /// What is not valid of the estimates, if anything.
    pub invalid: Option<String>,
}

impl Approach {
    pub fn first() -> Approach {
        Approach {
            attempt: 1,
            next_gate: 0,
        }
    }

    /// The airspeed to command along a line of horizontal direction `t_h`, for the
    /// nominal `v_c`, the net's velocity `v_net` and the wind estimate; and the
    /// largest closure the envelope allows (`None` without a wind estimate: then
    /// `v_c` is commanded).
    pub fn airspeed(
        p: &ApproachParams,
        v_c: f64,
        t_h: Vector2<f64>,
        v_net: Vector2<f64>,
        wind: &TrackWind,
    ) -> (f64, Option<f64>) {
        let Some(w_t) = wind.along(p.wind_tau_s) else {
            return (v_c, None);
        };
        // c = V + W_t − v_t: the airspeed for a closure c is c − W_t + v_t.
        let offset = t_h.dot(&v_net) - w_t;
        let (lo, hi) = (p.airspeed_min_of_v_c * v_c, p.airspeed_max_of_v_c * v_c);
        let v = v_c
            .clamp(p.closure.min_mps + offset, p.closure.max_mps + offset)
            .clamp(lo, hi);
        (v, Some(hi - offset))
    }

    /// A reason to wave off at this step, if there is one (and advances the gates).
    pub fn check(&mut self, p: &ApproachParams, now: &Situation) -> Option<String> {
        if now.to_go_m.is_some_and(|d| d <= p.commit_distance_m) {
            return None;
        }
        if let Some(why) = &now.invalid {
            return Some(why.clone());
        }
        // On segment 1 the UAV still descends into weaker wind (the mean wind
        // grows with height): only no progress at all waves it off there.
        let least = if now.to_go_m.is_some() {
            p.closure.wave_off_below_mps
        } else {
            0.0
        };
        if let Some(c) = now.reachable_closure_mps
            && c <= least
        {
            return Some(format!(
                "the closure speed on the net cannot exceed {least} m/s{}: at most {c:.1} m/s at the top airspeed \
                 {:.1} m/s in the estimated wind",
                if now.to_go_m.is_some() {
                    " on the glideslope"
                } else {
                    " on the way to the glideslope"
                },
                now.top_airspeed_mps
            ));
        }
        let d = now.to_go_m?;
        while let Some(g) = p.gates.get(self.next_gate)
            && d <= g.to_go_m
        {
            self.next_gate += 1;
            if now.lateral_m.abs() > g.lateral_m {
                return Some(format!(
                    "gate at {} m to go: cross-track error {:.1} m beyond ±{} m",
                    g.to_go_m, now.lateral_m, g.lateral_m
                ));
            }
            if now.vertical_m.abs() > g.vertical_m {
                return Some(format!(
                    "gate at {} m to go: {:.1} m {} the glideslope, beyond ±{} m",
                    g.to_go_m,
                    now.vertical_m.abs(),
                    if now.vertical_m > 0.0 { "above" } else { "below" },
                    g.vertical_m
                ));
            }
        }
        None
    }
}

/// Where a go-around is.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Leg {
    /// Turning away at the bank limit.
    Breakaway,
    /// The leg back, beside the glideslope.
    Back,
    /// Turning in toward the glideslope's top.
    TurnIn,
}

/// A go-around in progress.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct GoAround {
    pub leg: Leg,
    /// Sent away for good: the leg back never ends.
    pub leaving: bool,
}

/// What a go-around flies at one step.
pub enum Fly {
    /// A turn at the bank limit (rad/s, the sign the side's), holding the height
    /// of the horizontal line through `height` \[m\] relative to the net.
    Turn { turn_rate_sign: f64, height: f64 },
    /// Follow the line through `p_line` (relative to the net) along `direction`.
    Line {
        p_line: Vector3<f64>,
        direction: Vector3<f64>,
    },
    /// The go-around is over: start a new approach from here.
    Approach,
}

impl GoAround {
    /// One step of the go-around, with the UAV at `r` relative to the net, its
    /// horizontal ground velocity `v_g`, the glideslope's top `r0` relative to
    /// the net and its horizontal direction `t_h` (toward the net).
    pub fn step(
        &mut self,
        p: &GoAroundPattern,
        r: Vector3<f64>,
        v_g: Vector2<f64>,
        r0: Vector3<f64>,
        t_h: Vector2<f64>,
    ) -> Fly {
        let (sign, left) = match p.side {
            Side::Left => (1.0, 1.0),
            Side::Right => (-1.0, -1.0),
        };
        let height = r0.z + p.height_above_top_m;
        let cos_tol = math::cos(p.heading_tolerance_deg.to_radians());
        let track = unit(Vector3::new(v_g.x, v_g.y, 0.0)).map(|u| u.xy());
        let heading_within = |want: Vector2<f64>| track.is_some_and(|u| u.dot(&want) >= cos_tol);
        loop {
            match self.leg {
                Leg::Breakaway => {
                    if !heading_within(-t_h) {
                        return Fly::Turn {
                            turn_rate_sign: sign,
                            height,
                        };
                    }
                    self.leg = Leg::Back;
                }
                Leg::Back => {
                    let behind_top = -t_h.dot(&(r - r0).xy());
                    if self.leaving || behind_top < p.extend_m {
                        let side = Vector2::new(-t_h.y, t_h.x) * (left * p.offset_m);
                        return Fly::Line {
                            p_line: Vector3::new(r0.x + side.x, r0.y + side.y, height),
                            direction: Vector3::new(-t_h.x, -t_h.y, 0.0),
                        };
                    }
                    self.leg = Leg::TurnIn;
                }
                Leg::TurnIn => {
                    let to_top = (r0 - r).xy();
                    let want = if to_top.norm() > 1e-6 { to_top.normalize() } else { t_h };
                    if !heading_within(want) {
                        return Fly::Turn {
                            turn_rate_sign: sign,
                            height,
                        };
                    }
                    return Fly::Approach;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> ApproachParams {
        ApproachParams {
            closure: ClosureBand {
                min_mps: 6.0,
                max_mps: 12.0,
                wave_off_below_mps: 4.0,
            },
            airspeed_min_of_v_c: 0.875,
            airspeed_max_of_v_c: 1.4,
            wind_tau_s: 5.0,
            gates: vec![Gate {
                to_go_m: 150.0,
                lateral_m: 5.0,
                vertical_m: 5.0,
            }],
            commit_distance_m: 100.0,
            max_estimate_age_s: 1.5,
            max_attempts: 3,
            go_around: GoAroundPattern {
                side: Side::Left,
                offset_m: 200.0,
                height_above_top_m: 0.0,
                extend_m: 250.0,
                heading_tolerance_deg: 30.0,
            },
        }
    }

    #[test]
    fn the_wind_estimate_finds_a_steady_wind_along_the_flight() {
        // Heading East at 20 m/s into a 10 m/s headwind: ground speed 10 m/s East.
        let east = Vector2::new(1.0, 0.0);
        let mut w = TrackWind::default();
        for _ in 0..400 {
            w.update(east, Vector2::new(10.0, 0.0), 20.0, 0.0, 0.05, 5.0);
        }
        assert!((w.along_mps.unwrap() + 10.0).abs() < 1e-9);
        // Climbing at 3 m/s at the same airspeed: only the horizontal part counts.
        let mut w = TrackWind::default();
        let v_h = (20f64 * 20.0 - 9.0).sqrt();
        for _ in 0..400 {
            w.update(east, Vector2::new(v_h - 10.0, 0.0), 20.0, 3.0, 0.05, 5.0);
        }
        assert!((w.along_mps.unwrap() + 10.0).abs() < 1e-9);
        // Crabbing into 7 m/s from the right: the track is East at 20 cos(crab);
        // the estimate takes 20 (1 − cos crab) = 1.28 m/s of headwind that is not there.
        let crab = (7.0f64 / 20.0).asin();
        let mut w = TrackWind::default();
        for _ in 0..400 {
            w.update(east, Vector2::new(20.0 * crab.cos(), 0.0), 20.0, 0.0, 0.05, 5.0);
        }
        let bias = 20.0 * (1.0 - crab.cos());
        assert!(
            (w.along_mps.unwrap() + bias).abs() < 1e-9 && (bias - 1.27).abs() < 0.01,
            "{bias}"
        );
    }

    #[test]
    fn the_airspeed_keeps_the_closure_in_the_band_inside_the_envelope() {
        let p = params();
        let east = Vector2::new(1.0, 0.0);
        let ship = Vector2::new(10.0, 0.0);
        let wind = |x: f64| TrackWind {
            along_mps: Some(x),
            averaged_s: 5.0,
        };
        // Beam wind: 20 m/s closes at 10 m/s, in the band: unchanged.
        assert_eq!(Approach::airspeed(&p, 20.0, east, ship, &wind(0.0)).0, 20.0);
        // 10 m/s headwind: 20 m/s would close at 0; 26 m/s closes at 6.
        let (v, reach) = Approach::airspeed(&p, 20.0, east, ship, &wind(-10.0));
        assert_eq!(v, 26.0);
        assert_eq!(reach, Some(8.0));
        // 10 m/s tailwind: 12 m/s would close at 12, but 17.5 is the slowest.
        assert_eq!(Approach::airspeed(&p, 20.0, east, ship, &wind(10.0)).0, 17.5);
        // No estimate yet, or not averaged long enough: the nominal speed.
        assert_eq!(
            Approach::airspeed(&p, 20.0, east, ship, &TrackWind::default()),
            (20.0, None)
        );
        let young = TrackWind {
            averaged_s: 4.9,
            ..wind(-10.0)
        };
        assert_eq!(Approach::airspeed(&p, 20.0, east, ship, &young), (20.0, None));
    }

    fn situation(to_go: Option<f64>, lateral: f64, vertical: f64) -> Situation {
        Situation {
            to_go_m: to_go,
            lateral_m: lateral,
            vertical_m: vertical,
            reachable_closure_mps: Some(8.0),
            top_airspeed_mps: 28.0,
            invalid: None,
        }
    }

    #[test]
    fn a_gate_waves_off_once_at_its_distance_and_never_inside_the_commit_distance() {
        let p = params();
        let mut a = Approach::first();
        // Before the gate, errors do not matter.
        assert_eq!(a.check(&p, &situation(Some(200.0), 9.0, 0.0)), None);
        // At the gate, within it: passed.
        assert_eq!(a.check(&p, &situation(Some(149.9), 4.9, -4.9)), None);
        assert_eq!(a.next_gate, 1);
        let mut a = Approach::first();
        assert_eq!(
            a.check(&p, &situation(Some(149.0), 0.0, -6.0)).as_deref(),
            Some("gate at 150 m to go: 6.0 m below the glideslope, beyond ±5 m")
        );
        let mut a = Approach::first();
        assert_eq!(
            a.check(&p, &situation(Some(149.0), 7.26, 0.0)).as_deref(),
            Some("gate at 150 m to go: cross-track error 7.3 m beyond ±5 m")
        );
        // Inside the commit distance nothing waves off, not even a lost estimate.
        let mut a = Approach::first();
        let mut s = situation(Some(99.0), 50.0, 50.0);
        s.invalid = Some("lost".into());
        s.reachable_closure_mps = Some(0.0);
        assert_eq!(a.check(&p, &s), None);
    }

    #[test]
    fn a_closure_out_of_reach_or_an_invalid_estimate_waves_off_on_either_segment() {
        let p = params();
        // On the glideslope: below the band but above the wave-off, slow, not hopeless.
        let mut s = situation(Some(300.0), 0.0, 0.0);
        s.reachable_closure_mps = Some(5.0);
        assert_eq!(Approach::first().check(&p, &s), None);
        s.reachable_closure_mps = Some(3.5);
        assert_eq!(
            Approach::first().check(&p, &s).as_deref(),
            Some(
                "the closure speed on the net cannot exceed 4 m/s on the glideslope: at most 3.5 m/s at the top airspeed 28.0 m/s in the estimated wind"
            )
        );
        // On segment 1 only no progress at all.
        let mut s = situation(None, 0.0, 0.0);
        s.reachable_closure_mps = Some(0.5);
        assert_eq!(Approach::first().check(&p, &s), None);
        s.reachable_closure_mps = Some(-0.5);
        assert_eq!(
            Approach::first().check(&p, &s).as_deref(),
            Some(
                "the closure speed on the net cannot exceed 0 m/s on the way to the glideslope: at most -0.5 m/s at the top airspeed 28.0 m/s in the estimated wind"
            )
        );
        s.invalid = Some("the net estimate is not valid".into());
        assert_eq!(
            Approach::first().check(&p, &s).as_deref(),
            Some("the net estimate is not valid")
        );
    }

    #[test]
    fn the_go_around_turns_away_flies_back_beside_the_slope_and_turns_in() {
        let p = params().go_around;
        let t_h = Vector2::new(1.0, 0.0);
        let r0 = Vector3::new(-400.0, 0.0, 42.0);
        let mut g = GoAround {
            leg: Leg::Breakaway,
            leaving: false,
        };
        // Still heading for the net: turn left (counter-clockwise, positive).
        let r = Vector3::new(-150.0, 0.0, 16.0);
        assert!(matches!(
            g.step(&p, r, Vector2::new(10.0, 0.0), r0, t_h),
            Fly::Turn {
                turn_rate_sign: 1.0,
                ..
            }
        ));
        // Heading back: the leg back, 200 m to the left (North) at the top's height.
        let r = Vector3::new(-140.0, 150.0, 30.0);
        match g.step(&p, r, Vector2::new(-25.0, 1.0), r0, t_h) {
            Fly::Line { p_line, direction } => {
                assert_eq!(p_line, Vector3::new(-400.0, 200.0, 42.0));
                assert_eq!(direction, Vector3::new(-1.0, 0.0, 0.0));
            }
            _ => panic!("not the leg back"),
        }
        // 250 m behind the top: turn in, until heading for the top.
        let r = Vector3::new(-651.0, 200.0, 42.0);
        assert!(matches!(
            g.step(&p, r, Vector2::new(-25.0, 0.0), r0, t_h),
            Fly::Turn { .. }
        ));
        assert_eq!(g.leg, Leg::TurnIn);
        assert!(matches!(
            g.step(&p, r, Vector2::new(20.0, -10.0), r0, t_h),
            Fly::Approach
        ));
        // Sent away: the leg back goes on.
        let mut g = GoAround {
            leg: Leg::Back,
            leaving: true,
        };
        let r = Vector3::new(-5000.0, 200.0, 42.0);
        assert!(matches!(
            g.step(&p, r, Vector2::new(-25.0, 0.0), r0, t_h),
            Fly::Line { .. }
        ));
    }

    #[test]
    fn parameters_that_contradict_each_other_are_refused() {
        let mut p = params();
        p.gates[0].to_go_m = 80.0;
        assert_eq!(
            p.check().unwrap_err(),
            "approach.gates[0] at 80 m to go is inside commit_distance_m 100 m, where an approach is no longer waved off; put the gate farther out or the commit distance nearer"
        );
        let mut p = params();
        p.gates.push(Gate {
            to_go_m: 200.0,
            lateral_m: 1.0,
            vertical_m: 1.0,
        });
        assert!(p.check().unwrap_err().contains("list the gates farthest first"));
        let mut p = params();
        p.closure.min_mps = 13.0;
        assert!(p.check().unwrap_err().contains("give the band low end first"));
        let mut p = params();
        p.closure.wave_off_below_mps = 7.0;
        assert!(
            p.check()
                .unwrap_err()
                .contains("an approach inside the band would be waved off")
        );
    }
}
