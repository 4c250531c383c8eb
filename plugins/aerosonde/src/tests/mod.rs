//! The crate's own tests of physics against physics and of the closed loop: the
//! helpers here (the shipped parameters, a test ground station, a closed-loop graph
//! run step by step), one file per subject.

mod closed_loop;
mod design;
mod modes;
mod physics;

use crate::params::AerosondeAirframeParams;
use serde::{Deserialize, Serialize};
use shipland_framework::component::{Builder, Component, OutputCtx, OutputPort, StepError, Vec3};
use shipland_framework::exec::{NoObserver, Simulation};
use shipland_framework::graph::build::{LoadOptions, StopChoice, load_def};
use shipland_framework::graph::def::GraphDef;
use shipland_framework::registry::{Kind, Registry};
use shipland_framework::value::Value;

fn parse<T: serde::de::DeserializeOwned>(text: &str) -> T {
    shipland_framework::graph::file::ron_options().from_str(text).unwrap()
}

/// The shipped airframe (section `airframe` of `models/vehicles/aerosonde.ron`).
pub(crate) fn shipped_airframe() -> AerosondeAirframeParams {
    parse(&crate::params::shipped_section("airframe"))
}

/// The shipped autopilot (section `autopilot` of `models/vehicles/aerosonde.ron`).
pub(crate) fn shipped_autopilot() -> crate::autopilot::AerosondeAutopilotParams {
    parse(&crate::params::shipped_section("autopilot"))
}

/// A registry of this crate's kinds and the test ground station.
pub(crate) fn registry() -> Registry {
    let mut r = Registry::new();
    crate::register(&mut r);
    r.register::<GroundStation>();
    r
}

/// `test_ground_station`: the commands a ground station sends, piecewise constant
/// (`values[i].1` from time `values[i].0` on, 0 before the first), with `cmd_seq`
/// counting up by one per tick from `start_s` to `stop_s` (the link is alive) and
/// frozen after (the link is lost).
pub(crate) struct GroundStation {
    p: GroundStationParams,
    ports: [OutputPort<f64>; 3],
    seq: OutputPort<i64>,
}

#[derive(Serialize, Deserialize, Default, Clone, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub(crate) struct GroundStationParams {
    pub turn_rate: Vec<(f64, f64)>,
    pub climb_rate: Vec<(f64, f64)>,
    pub airspeed: Vec<(f64, f64)>,
    pub start_s: f64,
    pub stop_s: f64,
}

fn at(values: &[(f64, f64)], t: f64) -> f64 {
    values.iter().rev().find(|(t0, _)| t >= *t0 - 1e-9).map_or(0.0, |x| x.1)
}

impl Kind for GroundStation {
    const NAME: &'static str = "test_ground_station";
    const SUMMARY: &'static str = "test only: scheduled autopilot commands with a sequence counter";
    type Params = GroundStationParams;
    fn defaults() -> String {
        shipland_framework::registry::defaults_of::<GroundStationParams>()
    }
    fn build(p: GroundStationParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        let ports = [
            b.output::<f64>("turn_rate_cmd", "rad/s", ""),
            b.output::<f64>("climb_rate_cmd", "m/s", ""),
            b.output::<f64>("airspeed_cmd", "m/s", ""),
        ];
        let seq = b.output::<i64>("cmd_seq", "1", "");
        Ok(Box::new(GroundStation { p, ports, seq }))
    }
}

impl Component for GroundStation {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        let t = ctx.time_s();
        let p = &self.p;
        for (port, v) in self.ports.iter().zip([&p.turn_rate, &p.climb_rate, &p.airspeed]) {
            ctx.set(*port, at(v, t));
        }
        let live = t.clamp(p.start_s, p.stop_s);
        let seq = if t + 1e-9 < p.start_s {
            0
        } else {
            1 + ((live - p.start_s) / ctx.dt_s() + 1e-6) as i64
        };
        ctx.set(self.seq, seq);
        Ok(())
    }
    shipland_framework::stateless!();
}

/// The airframe flown by the autopilot, commanded by a test ground station with the
/// RON parameters `station`; `airframe` and `autopilot` override the shipped
/// parameters (`"()"` for none).
pub(crate) fn closed_loop(airframe: &str, autopilot: &str, station: &str) -> Run {
    closed_loop_with(airframe, autopilot, station, &[])
}

/// [`closed_loop`] with `--set`-style overrides (`airframe.aero.cy_delta_r=0.0`).
pub(crate) fn closed_loop_with(airframe: &str, autopilot: &str, station: &str, sets: &[&str]) -> Run {
    let mut g = GraphDef::new("closed_loop");
    g.add("airframe", "aerosonde_airframe", airframe).rate_hz(100.0);
    g.add("autopilot", "aerosonde_autopilot", autopilot).rate_hz(100.0);
    g.add("station", "test_ground_station", station).rate_hz(20.0);
    for port in ["turn_rate_cmd", "climb_rate_cmd", "airspeed_cmd", "cmd_seq"] {
        g.connect(&format!("station.{port} -> autopilot.{port}"));
    }
    for port in ["delta_e", "delta_a", "delta_r", "delta_t"] {
        g.connect(&format!("autopilot.{port} -> airframe.{port}"));
    }
    for port in [
        "airspeed",
        "euler",
        "body_rates",
        "alpha",
        "beta",
        "velocity",
        "position",
        "surfaces",
        "throttle",
    ] {
        g.connect(&format!("airframe.{port} -> autopilot.{port}"));
    }
    g.expose_input("cut", &["airframe.cut", "autopilot.cut"]);
    let opts = LoadOptions {
        base_rate_hz: Some(100.0),
        stop: StopChoice::None,
        seed: Some(1),
        sets: sets.iter().map(|s| s.to_string()).collect(),
        ..LoadOptions::default()
    };
    let model = load_def(&g, &registry(), &opts).unwrap_or_else(|e| panic!("{e}"));
    Run {
        sim: Simulation::new(model),
    }
}

/// A graph being run step by step.
pub(crate) struct Run {
    pub sim: Simulation,
}

impl Run {
    /// One base step; the signals then hold the outputs of the step just taken.
    pub fn step(&mut self) {
        let r = self.sim.step_once(&mut NoObserver).unwrap_or_else(|e| panic!("{e}"));
        assert!(r.is_none(), "the run stopped: {r:?}");
    }

    /// The time of the outputs the signals hold (the step just taken).
    pub fn t(&self) -> f64 {
        self.sim.time().as_secs_f64() - self.sim.model().base_ns as f64 * 1e-9
    }

    fn value(&self, name: &str) -> &Value {
        let i = self
            .sim
            .model()
            .signal(name)
            .unwrap_or_else(|| panic!("no signal {name}"));
        &self.sim.signals()[i]
    }

    pub fn f64(&self, name: &str) -> f64 {
        self.value(name)
            .as_f64()
            .unwrap_or_else(|| panic!("{name} is not a scalar"))
    }

    pub fn vec3(&self, name: &str) -> Vec3 {
        match self.value(name) {
            Value::Vec3(v) => *v,
            v => panic!("{name} is {v:?}"),
        }
    }

    pub fn bool(&self, name: &str) -> bool {
        matches!(self.value(name), Value::Bool(true))
    }

    /// Sets the exposed input `name` from now on.
    pub fn set(&mut self, name: &str, v: Value) {
        self.sim.set_input_named(name, &v).unwrap_or_else(|e| panic!("{e}"));
    }

    /// Steps until the outputs show time `t_s` (within half a base step).
    pub fn run_to(&mut self, t_s: f64) {
        while self.sim.time().as_secs_f64() <= t_s + 0.5 * self.sim.model().base_ns as f64 * 1e-9 {
            self.step();
        }
    }
}

/// Settling time of `series` (time, value) to within `band` of `target`: the time
/// after `t0` of the last sample outside the band (0 if none).
pub(crate) fn settling_time(series: &[(f64, f64)], t0: f64, target: f64, band: f64) -> f64 {
    series
        .iter()
        .rev()
        .find(|(_, v)| (v - target).abs() > band)
        .map_or(0.0, |(t, _)| t - t0)
}

/// Overshoot of `series` beyond `target`, coming from `from`, as a fraction of the step.
pub(crate) fn overshoot(series: &[(f64, f64)], from: f64, target: f64) -> f64 {
    let step = target - from;
    series.iter().map(|(_, v)| (v - target) / step).fold(0.0, f64::max)
}
