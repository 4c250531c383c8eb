//! Shared helpers of the aircraft crate's end-to-end tests: two test-only source
//! kinds, and a runner that loads a graph of `tests/graphs/` with this crate's kinds.
#![allow(dead_code, reason = "each test binary uses a different subset")]

use serde::{Deserialize, Serialize};
use shipland_framework::component::{Builder, Component, OutputCtx, OutputPort, StepError, Vec3};
use shipland_framework::exec::{NoObserver, Simulation};
use shipland_framework::graph::build::{LoadOptions, load};
use shipland_framework::registry::{Kind, Registry};
use shipland_framework::value::Value;
use std::path::PathBuf;

/// `test_schedule`: a piecewise-constant scalar, `values[i].1` from time `values[i].0` on.
pub struct Schedule {
    y: OutputPort<f64>,
    values: Vec<(f64, f64)>,
}

#[derive(Serialize, Deserialize, Default, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct ScheduleParams {
    /// (from time s, value), sorted by time; before the first time the output is 0.
    pub values: Vec<(f64, f64)>,
    pub unit: String,
}

impl Kind for Schedule {
    const NAME: &'static str = "test_schedule";
    const SUMMARY: &'static str = "test only: a piecewise-constant scalar";
    type Params = ScheduleParams;
    fn defaults() -> String {
        shipland_framework::registry::defaults_of::<ScheduleParams>()
    }
    fn build(p: ScheduleParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        let y = b.output::<f64>("y", &p.unit, "the scheduled value");
        Ok(Box::new(Schedule { y, values: p.values }))
    }
}

impl Component for Schedule {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        let t = ctx.time_s();
        let v = self
            .values
            .iter()
            .rev()
            .find(|(t0, _)| t >= *t0 - 1e-9)
            .map_or(0.0, |x| x.1);
        ctx.set(self.y, v);
        Ok(())
    }
    shipland_framework::stateless!();
}

/// `test_ground_station`: the commands a ground station sends, as scheduled values,
/// with `cmd_seq` counting up by one per tick from `start_s` to `stop_s` (the link
/// is alive) and frozen after (the link is lost).
pub struct GroundStation {
    p: GroundStationParams,
    ports: [OutputPort<f64>; 4],
    seq: OutputPort<i64>,
}

#[derive(Serialize, Deserialize, Default, Clone, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct GroundStationParams {
    /// (from time s, value) schedules, as in `test_schedule`.
    pub turn_rate: Vec<(f64, f64)>,
    pub climb_rate: Vec<(f64, f64)>,
    pub pitch_rate: Vec<(f64, f64)>,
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
            b.output::<f64>("pitch_rate_cmd", "rad/s", ""),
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
        for (port, v) in self
            .ports
            .iter()
            .zip([&p.turn_rate, &p.climb_rate, &p.pitch_rate, &p.airspeed])
        {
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

/// This crate's kinds and the test sources.
pub fn registry() -> Registry {
    let mut r = shipland_aircraft::registry();
    r.register::<Schedule>().register::<GroundStation>();
    r
}

/// A graph of `tests/graphs/` being run step by step.
pub struct Run {
    pub sim: Simulation,
}

impl Run {
    /// Loads `tests/graphs/<name>` with `component.parameter=value` overrides.
    pub fn new(name: &str, sets: &[String]) -> Run {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("tests/graphs")
            .join(name);
        let opts = LoadOptions::with_sets(None, sets.to_vec());
        let model = load(&path, &registry(), &opts).unwrap_or_else(|e| panic!("{name}: {e}"));
        Run {
            sim: Simulation::new(model),
        }
    }

    /// One base step; the signals then hold the outputs of the step just taken.
    pub fn step(&mut self) {
        let r = self.sim.step_once(&mut NoObserver).unwrap();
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

    /// Steps until the outputs show time `t_s` (within half a base step).
    pub fn run_to(&mut self, t_s: f64) {
        while self.sim.time().as_secs_f64() <= t_s + 0.5 * self.sim.model().base_ns as f64 * 1e-9 {
            self.step();
        }
    }
}
