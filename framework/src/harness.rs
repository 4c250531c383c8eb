//! A test bench for one component: set its inputs by name, step it, read its outputs.
//!
//! The bench is a model of one component whose inputs are all external inputs,
//! stepped by the driver calls of [`crate::exec::Simulation`]: the very code a graph
//! run goes through, so a component tested here behaves the same in a graph. For
//! whole graphs use [`crate::graph`].
//!
//! ```
//! # use shipland_framework::{harness::Harness, registry::Registry, value::Value};
//! # fn registry() -> Registry { Registry::new() }
//! // let mut h = Harness::new(&registry(), "gain", "(k: 2.0)", 100.0).unwrap();
//! // h.set_input("u", Value::F64(3.0)).unwrap();
//! // h.step().unwrap();
//! // assert_eq!(h.output("y").unwrap(), &Value::F64(6.0));
//! ```

use crate::component::{Declaration, Reports};
use crate::error::Error;
use crate::exec::{NoObserver, Simulation};
use crate::graph::build::{LoadOptions, StopChoice, load_def};
use crate::graph::def::GraphDef;
use crate::registry::Registry;
use crate::time::Time;
use crate::value::Value;

/// The bench's component path: its random streams are those of a component `bench`.
const PATH: &str = "bench";

/// A bench error as the component's own words: the framework's place (the bench
/// graph, its path) would only repeat what the caller knows.
fn plain(e: Error) -> String {
    match e {
        Error::UnknownKind { kind, hint, .. } => format!("unknown kind `{kind}`{hint}"),
        Error::UnknownParameter { parameter, hint, .. } => format!("unknown parameter `{parameter}`{hint}"),
        Error::BadParameter { message, .. } | Error::BadRate { message, .. } | Error::Component { message, .. } => {
            message
        }
        Error::NonFinite { port, index, value, .. } => format!("output `{port}`{index} is {value}"),
        other => other.to_string(),
    }
}

/// One component on a bench. Time advances by the component's period per [`Harness::step`].
pub struct Harness {
    sim: Simulation,
    /// The component's first output's slot.
    out_start: usize,
}

impl Harness {
    /// Builds kind `kind` from RON `params` at `rate_hz` (which is also the base rate),
    /// with path `bench` and master seed 0.
    pub fn new(registry: &Registry, kind: &str, params: &str, rate_hz: f64) -> Result<Harness, String> {
        Harness::with_seed(registry, kind, params, rate_hz, 0)
    }

    pub fn with_seed(
        registry: &Registry,
        kind: &str,
        params: &str,
        rate_hz: f64,
        seed: u64,
    ) -> Result<Harness, String> {
        let mut g = GraphDef::new("bench");
        // As in a graph: `params` is layered over the kind's defaults.
        g.add(PATH, kind, params).rate_hz(rate_hz);
        let model = load_def(
            &g,
            registry,
            &LoadOptions {
                seed: Some(seed),
                base_rate_hz: Some(rate_hz),
                stop: StopChoice::None,
                expose_open_inputs: true,
                ..LoadOptions::default()
            },
        )
        .map_err(plain)?;
        let out_start = model.blocks[0].out_start;
        Ok(Harness {
            sim: Simulation::new(model),
            out_start,
        })
    }

    pub fn declaration(&self) -> &Declaration {
        &self.sim.model().blocks[0].decl
    }

    /// The time of the next step.
    pub fn time(&self) -> Time {
        self.sim.time()
    }

    /// The simulation under the bench, for what the bench itself does not offer.
    pub fn simulation(&mut self) -> &mut Simulation {
        &mut self.sim
    }

    /// Sets input `name` (held until set again; fresh at the step it is set for).
    pub fn set_input(&mut self, name: &str, v: Value) -> Result<(), String> {
        let i = self
            .declaration()
            .input_index(name)
            .ok_or_else(|| format!("no input `{name}`"))?;
        let ty = &self.declaration().inputs[i].port.ty;
        let any = *ty == crate::value::ValueType::Any;
        if !any && std::mem::discriminant(&v) != std::mem::discriminant(&ty.zero()) {
            return Err(format!("input `{name}` is {ty}, not {v:?}"));
        }
        self.sim.set_input(i, &v).map_err(plain)
    }

    /// Index of input `name`, for the fast `*_at` accessors.
    pub fn input_index(&self, name: &str) -> Option<usize> {
        self.declaration().input_index(name)
    }

    /// Index of output `name`.
    pub fn output_index(&self, name: &str) -> Option<usize> {
        self.declaration().output_index(name)
    }

    /// Sets input `i` without checks beyond its type: for hand-wired loops (benchmarks).
    /// A value of the wrong type is ignored.
    #[inline]
    pub fn set_input_at(&mut self, i: usize, v: &Value) {
        self.sim.set_input_unchecked(i, v);
    }

    /// Output `i` as of the last output call.
    #[inline]
    pub fn output_at(&self, i: usize) -> &Value {
        self.sim.read(self.out_start + i)
    }

    /// Runs the output call only, at the current time (does not advance).
    pub fn output_only(&mut self) -> Result<(), String> {
        self.sim.output().map_err(plain)
    }

    /// One step: output at the current time, then update, then advance time.
    pub fn step(&mut self) -> Result<(), String> {
        self.sim.update(&mut NoObserver).map(|_| ()).map_err(plain)
    }

    /// The value of output `name` as of the last output call.
    pub fn output(&self, name: &str) -> Result<&Value, String> {
        let i = self
            .declaration()
            .output_index(name)
            .ok_or_else(|| format!("no output `{name}`"))?;
        Ok(self.output_at(i))
    }

    /// Output `name` as a `Vec3`.
    pub fn vec3(&self, name: &str) -> Result<crate::component::Vec3, String> {
        match self.output(name)? {
            Value::Vec3(v) => Ok(*v),
            other => Err(format!("output `{name}` is {other}, not a Vec3")),
        }
    }

    /// Output `name` as `f64` (scalars only).
    pub fn f64(&self, name: &str) -> Result<f64, String> {
        self.output(name)?
            .as_f64()
            .ok_or_else(|| format!("output `{name}` is not a scalar"))
    }

    /// Calls the component's `finish` (as at the end of a run) and returns its reports.
    pub fn finish(&mut self) -> &Reports {
        self.sim.finish();
        self.sim.block_reports(0)
    }

    /// The whole bench: the component's state, the step, the inputs as set.
    pub fn save_state(&self) -> Result<Vec<u8>, String> {
        self.sim.save_state().map_err(plain)
    }

    /// Restores a bench state saved by [`Harness::save_state`] of the same kind and parameters.
    pub fn load_state(&mut self, bytes: &[u8]) -> Result<(), String> {
        self.sim.load_state(bytes).map_err(plain)
    }

    /// The component's own saved state (what its `save_state` writes).
    pub fn component_state(&self) -> Result<Vec<u8>, String> {
        let mut v = Vec::new();
        self.sim.model().blocks[0].comp.save_state(&mut v).map_err(|e| e.0)?;
        Ok(v)
    }

    pub fn reports(&self) -> &Reports {
        self.sim.block_reports(0)
    }
}
