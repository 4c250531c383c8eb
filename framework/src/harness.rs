//! A test bench for one component: set its inputs by name, step it, read its outputs.
//!
//! It drives the component through exactly the calls a graph run makes (output, then
//! update, at each step of the component's own period), so a component tested here
//! behaves the same in a graph. For whole graphs use [`crate::graph`].
//!
//! ```
//! # use shipland_framework::{harness::Harness, registry::Registry, value::Value};
//! # fn registry() -> Registry { Registry::new() }
//! // let mut h = Harness::new(&registry(), "gain", "(k: 2.0)", 100.0).unwrap();
//! // h.set_input("u", Value::F64(3.0)).unwrap();
//! // h.step().unwrap();
//! // assert_eq!(h.output("y").unwrap(), &Value::F64(6.0));
//! ```

use crate::component::{Builder, Component, Declaration, InputMap, Inputs, OutputCtx, Reports, UpdateCtx};

use crate::registry::{KindError, Registry, did_you_mean};
use crate::time::{Rate, Time, fit_rate, period_ns_of_hz};
use crate::value::Value;
use std::path::Path;

/// `params` (a RON struct) merged field by field over `defaults`.
fn layered(defaults: &str, params: &str) -> Result<String, String> {
    use crate::graph::params::{Origin, Override, merge, split};
    let s = split(params).map_err(|e| format!("parameters: {} (at byte {})", e.message, e.offset))?;
    let overrides: Vec<Override> = s
        .entries
        .iter()
        .map(|e| Override {
            key: vec![e.key.to_string()],
            key_origin: Origin::Generated,
            value: e.value.to_string(),
            origin: Origin::Generated,
        })
        .collect();
    merge(defaults, &Origin::Generated, &overrides)
        .map(|m| m.text)
        .map_err(|(_, m)| format!("parameters: {m}"))
}

/// One component on a bench. Time advances by the component's period per [`Harness::step`].
pub struct Harness {
    comp: Box<dyn Component>,
    decl: Declaration,
    rate: Rate,
    /// Inputs first, then outputs.
    signals: Vec<Value>,
    map: InputMap,
    step_index: u64,
    last_run: Vec<u64>,
    reports: Reports,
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
        let factory = registry
            .get(kind)
            .ok_or_else(|| format!("unknown kind `{kind}`{}", did_you_mean(&registry.closest(kind))))?;
        let base = period_ns_of_hz(rate_hz).map_err(|e| e.to_string())?;
        let rate = fit_rate(rate_hz, base).map_err(|e| e.to_string())?;
        let mut b = Builder::new("bench", rate, seed, None, Path::new("."));
        // As in a graph: `params` is layered over the kind's defaults.
        let params = layered(&factory.default_params(), params)?;
        let comp = factory.build(&params, &mut b).map_err(|e| match e {
            KindError::Params(e) => format!("parameters: {e}"),
            KindError::Param { message, .. } | KindError::Invalid(message) => message,
        })?;
        let (decl, problems) = b.finish();
        if !problems.is_empty() {
            return Err(problems.join("; "));
        }
        let n_in = decl.inputs.len();
        let mut signals: Vec<Value> = decl
            .inputs
            .iter()
            .map(|i| i.default.clone().unwrap_or_else(|| i.port.ty.zero()))
            .collect();
        signals.extend(decl.outputs.iter().map(|o| o.ty.zero()));
        let map = InputMap {
            signal: (0..n_in as u32).collect(),
            // Every input counts as written by a producer that runs at every step.
            producer: vec![0; n_in],
            feedthrough: (0..n_in).map(|i| decl.is_feedthrough(i)).collect(),
        };
        Ok(Harness {
            comp,
            decl,
            rate,
            signals,
            map,
            step_index: 0,
            last_run: vec![0],
            reports: Reports::new(),
        })
    }

    pub fn declaration(&self) -> &Declaration {
        &self.decl
    }

    /// The time of the next step.
    pub fn time(&self) -> Time {
        Time(self.step_index * self.rate.period_ns())
    }

    /// Sets input `name` (held until set again).
    pub fn set_input(&mut self, name: &str, v: Value) -> Result<(), String> {
        let i = self
            .decl
            .input_index(name)
            .ok_or_else(|| format!("no input `{name}`"))?;
        let any = self.decl.inputs[i].port.ty == crate::value::ValueType::Any;
        if !any && std::mem::discriminant(&v) != std::mem::discriminant(&self.signals[i]) {
            return Err(format!("input `{name}` is {}, not {v:?}", self.decl.inputs[i].port.ty));
        }
        self.signals[i] = v;
        Ok(())
    }

    /// Index of input `name`, for the fast `*_at` accessors.
    pub fn input_index(&self, name: &str) -> Option<usize> {
        self.decl.input_index(name)
    }

    /// Index of output `name`.
    pub fn output_index(&self, name: &str) -> Option<usize> {
        self.decl.output_index(name)
    }

    /// Sets input `i` without checks beyond its type: for hand-wired loops (benchmarks).
    /// A value of the wrong type is ignored.
    #[inline]
    pub fn set_input_at(&mut self, i: usize, v: &Value) {
        let slot = &mut self.signals[i];
        if std::mem::discriminant(slot) == std::mem::discriminant(v) {
            slot.clone_from(v);
        }
    }

    /// Output `i` as of the last output call.
    #[inline]
    pub fn output_at(&self, i: usize) -> &Value {
        &self.signals[self.decl.inputs.len() + i]
    }

    /// Runs the output call only, at the current time (does not advance).
    pub fn output_only(&mut self) -> Result<(), String> {
        let n_in = self.decl.inputs.len();
        self.last_run[0] = self.step_index;
        let now = self.time();
        let (ins, outs) = self.signals.split_at_mut(n_in);
        let inputs = Inputs::new(
            ins,
            &[],
            (n_in, outs.len()),
            &self.map,
            &self.last_run,
            self.step_index,
            now,
            self.rate,
            true,
        );
        let mut ctx = OutputCtx {
            inputs,
            outputs: outs,
            reports: &mut self.reports,
        };
        self.comp.output(&mut ctx).map_err(|e| e.0)?;
        if let Some(i) = ctx.inputs.violation() {
            return Err(format!(
                "output() read input `{}`, which is not declared feedthrough",
                self.decl.inputs[i as usize].port.name
            ));
        }
        for (k, v) in self.signals[n_in..].iter().enumerate() {
            if let Some((j, x)) = v.first_non_finite() {
                return Err(format!("output `{}`[{j}] is {x}", self.decl.outputs[k].name));
            }
        }
        Ok(())
    }

    /// One step: output at the current time, then update, then advance time.
    pub fn step(&mut self) -> Result<(), String> {
        self.output_only()?;
        let inputs = Inputs::new(
            &self.signals,
            &[],
            (self.signals.len(), 0),
            &self.map,
            &self.last_run,
            self.step_index,
            self.time(),
            self.rate,
            false,
        );
        let mut ctx = UpdateCtx {
            inputs,
            reports: &mut self.reports,
        };
        self.comp.update(&mut ctx).map_err(|e| e.0)?;
        self.step_index += 1;
        Ok(())
    }

    /// The value of output `name` as of the last output call.
    pub fn output(&self, name: &str) -> Result<&Value, String> {
        let i = self
            .decl
            .output_index(name)
            .ok_or_else(|| format!("no output `{name}`"))?;
        Ok(&self.signals[self.decl.inputs.len() + i])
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
        let time = self.time();
        self.comp.finish(&mut crate::component::FinishCtx {
            time,
            reports: &mut self.reports,
        });
        &self.reports
    }

    pub fn save_state(&self) -> Vec<u8> {
        let mut v = Vec::new();
        self.comp.save_state(&mut v);
        v
    }

    pub fn load_state(&mut self, bytes: &[u8]) -> Result<(), String> {
        self.comp.load_state(bytes).map_err(|e| e.0)
    }

    pub fn reports(&self) -> &Reports {
        &self.reports
    }
}
