//! Running a built model: the execution, and the driver's calls.
//!
//! # One base step `n`, at time `t_n = n · base_step`
//! 1. **Inputs**: the driver sets the model's external inputs for `t_n`
//!    ([`Simulation::set_input`]); a graph run alone has none.
//! 2. **Output pass** ([`Simulation::output`]): each due block (`n` a multiple of its
//!    decimation), in the model's feedthrough order, writes its outputs for `t_n`.
//!    Every float it wrote is checked: NaN or infinity stops the run with the block,
//!    port and time. The driver may now read any output ([`Simulation::read`]).
//! 3. **Observe**: record groups due at `n` sample their signals.
//! 4. **Update pass**: each due block, in path order, advances its state to
//!    `t_n + period` from its inputs as of `t_n`. It runs at the last step too, so
//!    that sinks (which read their inputs here) see the values at the stop time.
//! 5. **Stop check**: the run ends here if `t_n` reached the stop time or a stop
//!    signal is true.
//!
//! Steps 3–5 are [`Simulation::update`]; it runs the output pass first if the driver
//! did not. [`Simulation::advance`] takes `k` such steps, a communication step of `k`
//! base steps with the inputs held, and [`Simulation::run`] steps until the stop.
//! These calls are the whole of a run: a graph run by `shipland run`, a part
//! replayed from a record, the bench [`crate::harness::Harness`] and an exported
//! FMU all step through them, so a part driven from outside with the values it saw
//! inside its parent reproduces its outputs bit for bit.
//!
//! # Calling `output` again
//! The output pass may run any number of times at one instant: after the driver
//! changes an input, or just again. Its result is a function of the blocks' states
//! (which only the update pass changes) and the inputs, so the same inputs give the
//! same outputs, bit for bit, however often it runs. Every component honours this:
//! [`crate::component::Component::output`] writes outputs from its state and its
//! feedthrough inputs and changes nothing else (a test checks every built-in kind).
//!
//! Nothing here reads a clock or iterates a hash map: the same model and seed give
//! the same sequence of values on every run and machine.

use crate::component::{Around, FinishCtx, Inputs, Log, LogLine, OutputCtx, Reports, StepError, UpdateCtx};
use crate::error::Error;
use crate::graph::build::Model;
use crate::time::Time;
use crate::value::{Value, ValueType};
use std::collections::BTreeMap;

/// Receives samples of record groups as the run goes.
pub trait Observer {
    /// Group `group` is due at `time`; `values` are its signals in group order.
    fn sample(&mut self, model: &Model, group: usize, time: Time, values: &[&Value]) -> Result<(), Error>;
}

/// An observer that keeps nothing.
pub struct NoObserver;

impl Observer for NoObserver {
    fn sample(&mut self, _: &Model, _: usize, _: Time, _: &[&Value]) -> Result<(), Error> {
        Ok(())
    }
}

/// Why a run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum StopReason {
    /// The stop time was reached.
    Time,
    /// A stop signal became true (its name).
    Signal(String),
    /// An error stopped it (its message).
    Error(String),
    /// The driver ended it, saying why (a split run's peer ended).
    Ended(String),
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StopReason::Time => write!(f, "stop time reached"),
            StopReason::Signal(s) => write!(f, "{s} became true"),
            StopReason::Error(e) => write!(f, "error: {e}"),
            StopReason::Ended(why) => write!(f, "{why}"),
        }
    }
}

/// What a finished run gives.
#[derive(Debug)]
pub struct Outcome {
    pub stop_time: Time,
    /// Base steps taken (update passes).
    pub steps: u64,
    /// Component updates made.
    pub component_steps: u64,
    pub reason: StopReason,
    /// The error, when `reason` is `Error`.
    pub error: Option<Error>,
}

/// Where the current base step is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
enum Phase {
    /// Before the output pass of this step (or the inputs changed since).
    Inputs,
    /// The output pass has run: outputs are those of this instant.
    Outputs,
}

/// Calls a component, turning a panic into its error (`panicked in update(): …`):
/// a bug in one block stops the run like any other error, with its block, call and
/// time, and the record and summary are closed as for any other error.
fn catch(call: impl FnOnce() -> Result<(), StepError>, name: &str) -> Result<(), StepError> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(call)) {
        Ok(r) => r,
        Err(p) => {
            let what = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "(no message)".into());
            Err(StepError(format!("panicked in {name}(): {what}")))
        }
    }
}

/// An empty packet: what a record holds for a byte-packet signal not written at a step.
static NO_PACKET: Value = Value::Bytes(Vec::new());

/// A model being run.
pub struct Simulation {
    model: Model,
    signals: Vec<Value>,
    /// The base step each slot was last written at (`u64::MAX`: never).
    written: Vec<u64>,
    next_due: Vec<u64>,
    due: Vec<bool>,
    reports: Vec<Reports>,
    /// What components wrote to the run's log, in order.
    log: Vec<LogLine>,
    step: u64,
    phase: Phase,
    component_steps: u64,
    /// The error that stopped the run: every later call gives it again.
    failed: Option<String>,
    finished: bool,
    /// For each record group, whether it holds byte packets (sampled as sent, not held).
    group_has_bytes: Vec<bool>,
}

impl Simulation {
    pub fn new(model: Model) -> Simulation {
        let n = model.blocks.len();
        let group_has_bytes = model
            .record
            .iter()
            .map(|g| {
                g.signals
                    .iter()
                    .any(|&s| matches!(model.signals[s].ty, ValueType::Bytes { .. }))
            })
            .collect();
        Simulation {
            signals: model.initial.clone(),
            written: vec![u64::MAX; model.initial.len()],
            next_due: vec![0; n],
            due: vec![false; n],
            reports: vec![Reports::new(); n],
            log: Vec::new(),
            model,
            step: 0,
            phase: Phase::Inputs,
            component_steps: 0,
            failed: None,
            finished: false,
            group_has_bytes,
        }
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The time of the current step.
    pub fn time(&self) -> Time {
        Time(self.step * self.model.base_ns)
    }

    /// The index of the current base step.
    pub fn step_index(&self) -> u64 {
        self.step
    }

    /// Current signal values (output slots, then external inputs, then constants).
    pub fn signals(&self) -> &[Value] {
        &self.signals
    }

    /// The value of signal `i` (an index into [`Model::signals`]) as last written.
    #[inline]
    pub fn read(&self, signal: usize) -> &Value {
        &self.signals[signal]
    }

    /// The value of external output `i` ([`Model::output`]) as last written.
    pub fn read_output(&self, i: usize) -> &Value {
        &self.signals[self.model.outputs[i].signal]
    }

    /// Whether signal `i` was written at the current step.
    pub fn is_fresh(&self, signal: usize) -> bool {
        self.written[signal] == self.step
    }

    fn check_running(&self) -> Result<(), Error> {
        match &self.failed {
            Some(e) => Err(Error::invalid(
                None,
                format!("the simulation stopped on an error earlier and cannot go on: {e}"),
            )),
            None => Ok(()),
        }
    }

    /// Sets external input `i` ([`Model::input`]) for the current instant; it holds
    /// until set again and counts as fresh at this step. The value must have the
    /// input's type; NaN and infinities are refused. The outputs are recomputed at the
    /// next [`Simulation::output`] or [`Simulation::update`].
    pub fn set_input(&mut self, i: usize, v: &Value) -> Result<(), Error> {
        self.check_running()?;
        let ext = self.model.inputs.get(i).ok_or_else(|| {
            Error::invalid(
                None,
                format!(
                    "the model has {} external inputs, not {}",
                    self.model.inputs.len(),
                    i + 1
                ),
            )
        })?;
        let slot = &mut self.signals[ext.slot];
        let same_type = match (&ext.ty, v) {
            (ValueType::Any, _) => true,
            (ValueType::Array(n), Value::Array(a)) => a.len() == *n,
            (ValueType::Bytes { max_len }, Value::Bytes(b)) => b.len() <= *max_len,
            (ValueType::Message(m), Value::Message(f)) => {
                f.len() == m.fields.len()
                    && f.iter()
                        .zip(&m.fields)
                        .all(|(x, t)| std::mem::discriminant(x) == std::mem::discriminant(&t.ty.zero()))
            }
            _ => std::mem::discriminant(slot) == std::mem::discriminant(v),
        };
        if !same_type {
            return Err(Error::invalid(
                None,
                format!(
                    "at t = {}: input `{}` of the model is {} [{}]; it cannot take {v}",
                    self.time(),
                    ext.name,
                    ext.ty,
                    ext.unit
                ),
            ));
        }
        if let Some((k, x)) = v.first_non_finite() {
            let index = if matches!(v, Value::F64(_)) {
                String::new()
            } else {
                format!("[{k}]")
            };
            return Err(Error::invalid(
                None,
                format!(
                    "at t = {}: input `{}`{index} of the model is {x}; give it a finite number",
                    self.time(),
                    ext.name
                ),
            ));
        }
        slot.clone_from(v);
        self.written[ext.slot] = self.step;
        self.phase = Phase::Inputs;
        Ok(())
    }

    /// Sets external input `i` without the checks of [`Simulation::set_input`] beyond
    /// its type: for hand-wired loops (benchmarks). A value of the wrong type is ignored.
    #[inline]
    pub fn set_input_unchecked(&mut self, i: usize, v: &Value) {
        if let Some(ext) = self.model.inputs.get(i) {
            let slot = &mut self.signals[ext.slot];
            if std::mem::discriminant(slot) == std::mem::discriminant(v) {
                slot.clone_from(v);
                self.written[ext.slot] = self.step;
                self.phase = Phase::Inputs;
            }
        }
    }

    /// Sets external input `name`.
    pub fn set_input_named(&mut self, name: &str, v: &Value) -> Result<(), Error> {
        let i = self.model.input(name).ok_or_else(|| {
            let names: Vec<&str> = self.model.inputs.iter().map(|x| x.name.as_str()).collect();
            Error::UnknownName {
                loc: None,
                message: format!(
                    "the model has no input `{name}`{}",
                    crate::registry::did_you_mean(&crate::registry::closest(name, names))
                ),
            }
        })?;
        self.set_input(i, v)
    }

    /// The output pass at the current instant (see the module doc): may be called
    /// again, with the same result for the same inputs.
    pub fn output(&mut self) -> Result<(), Error> {
        self.check_running()?;
        let r = self.output_pass();
        if let Err(e) = &r {
            self.failed = Some(e.to_string());
        } else {
            self.phase = Phase::Outputs;
        }
        r
    }

    /// The output pass of only the blocks marked in `only` (indexed by block), in
    /// the model's order: for a driver that needs some outputs before it can set the
    /// inputs of the same instant (a split run's boundary: the outputs that do not
    /// depend on the inputs within a step, computed by the blocks that feed them).
    /// The whole pass still runs at [`Simulation::update`].
    pub fn output_some(&mut self, only: &[bool]) -> Result<(), Error> {
        self.check_running()?;
        let r = self.output_pass_of(Some(only));
        if let Err(e) = &r {
            self.failed = Some(e.to_string());
        }
        r
    }

    fn output_pass(&mut self) -> Result<(), Error> {
        self.output_pass_of(None)
    }

    fn output_pass_of(&mut self, only: Option<&[bool]>) -> Result<(), Error> {
        let n = self.step;
        let t = self.time();
        let model = &mut self.model;
        for &bi in &model.order {
            if only.is_some_and(|o| !o.get(bi).copied().unwrap_or(false)) {
                continue;
            }
            let block = &mut model.blocks[bi];
            let due = self.next_due[bi] == n;
            self.due[bi] = due;
            if !due {
                continue;
            }
            let start = block.out_start;
            let len = block.decl.outputs.len();
            let (lo, rest) = self.signals.split_at_mut(start);
            let (outs, hi) = rest.split_at_mut(len);
            let (wlo, wrest) = self.written.split_at_mut(start);
            let (wouts, whi) = wrest.split_at_mut(len);
            let inputs = Inputs::new(
                Around {
                    lo,
                    hi,
                    hole_start: start,
                    hole_len: len,
                },
                Around {
                    lo: wlo,
                    hi: whi,
                    hole_start: start,
                    hole_len: len,
                },
                &block.inputs,
                n,
                t,
                block.rate,
                true,
            );
            let mut ctx = OutputCtx {
                inputs,
                outputs: outs,
                written: wouts,
                reports: &mut self.reports[bi],
                log: Log {
                    lines: &mut self.log,
                    component: &block.path,
                    time: t,
                },
            };
            let r = catch(|| block.comp.output(&mut ctx), "output");
            let violation = ctx.inputs.violation();
            r.map_err(|e| Error::Component {
                time: t,
                component: block.path.clone(),
                message: e.0,
            })?;
            if let Some(i) = violation {
                return Err(Error::Component {
                    time: t,
                    component: block.path.clone(),
                    message: format!(
                        "output() read input `{}`, which it does not declare as feedthrough; declare it with `feedthrough(...)` or read it in update()",
                        block.decl.inputs[i as usize].port.name
                    ),
                });
            }
            for (j, v) in outs.iter().enumerate() {
                // The common cases inline: a number or a vector that is finite.
                let finite = match v {
                    Value::F64(x) => x.is_finite(),
                    Value::Vec3(a) => a.iter().all(|x| x.is_finite()),
                    _ => false,
                };
                if finite {
                    continue;
                }
                if let Some((k, x)) = v.first_non_finite() {
                    let index = if matches!(v, Value::F64(_)) {
                        String::new()
                    } else {
                        format!("[{k}]")
                    };
                    return Err(Error::NonFinite {
                        time: t,
                        component: block.path.clone(),
                        port: block.decl.outputs[j].name.clone(),
                        index,
                        value: x,
                    });
                }
            }
        }
        Ok(())
    }

    /// Finishes the current base step: the output pass if it has not run since the
    /// inputs were set, then observe, the update pass and the stop check; time moves
    /// on one base step. `Some(reason)` when the run's stop is reached.
    pub fn update(&mut self, observer: &mut dyn Observer) -> Result<Option<StopReason>, Error> {
        self.check_running()?;
        let r = self.update_inner(observer);
        if let Err(e) = &r {
            self.failed = Some(e.to_string());
        }
        r
    }

    fn update_inner(&mut self, observer: &mut dyn Observer) -> Result<Option<StopReason>, Error> {
        if self.phase == Phase::Inputs {
            self.output_pass()?;
        }
        let n = self.step;
        let t = self.time();
        let model = &mut self.model;
        // Observe.
        let mut buf: Vec<&Value> = Vec::new();
        for (gi, g) in model.record.iter().enumerate() {
            if g.rate.is_due(n) {
                buf.clear();
                if self.group_has_bytes[gi] {
                    for &s in &g.signals {
                        let stale = matches!(model.signals[s].ty, ValueType::Bytes { .. }) && self.written[s] != n;
                        buf.push(if stale { &NO_PACKET } else { &self.signals[s] });
                    }
                } else {
                    buf.extend(g.signals.iter().map(|&s| &self.signals[s]));
                }
                observer.sample(model, gi, t, &buf)?;
            }
        }
        drop(buf);
        // Update pass, in path order.
        for (bi, block) in model.blocks.iter_mut().enumerate() {
            if !self.due[bi] {
                continue;
            }
            self.next_due[bi] = n + block.rate.decimation;
            let inputs = Inputs::new(
                Around::all(&self.signals),
                Around::all(&self.written),
                &block.inputs,
                n,
                t,
                block.rate,
                false,
            );
            let mut ctx = UpdateCtx {
                inputs,
                reports: &mut self.reports[bi],
                log: Log {
                    lines: &mut self.log,
                    component: &block.path,
                    time: t,
                },
            };
            catch(|| block.comp.update(&mut ctx), "update").map_err(|e| Error::Component {
                time: t,
                component: block.path.clone(),
                message: e.0,
            })?;
            self.component_steps += 1;
        }
        self.step += 1;
        self.phase = Phase::Inputs;
        // Stop check.
        for (s, name) in &model.stop_when {
            if matches!(self.signals[*s], Value::Bool(true)) {
                return Ok(Some(StopReason::Signal(name.clone())));
            }
        }
        if model.stop_time.is_some_and(|st| t >= st) {
            return Ok(Some(StopReason::Time));
        }
        Ok(None)
    }

    /// A communication step of `k` base steps (`k ≥ 1`) with the external inputs held:
    /// [`Simulation::update`] `k` times. Stops early, with the reason, at the run's stop.
    pub fn advance(&mut self, k: u64, observer: &mut dyn Observer) -> Result<Option<StopReason>, Error> {
        for _ in 0..k {
            if let Some(r) = self.update(observer)? {
                return Ok(Some(r));
            }
        }
        Ok(None)
    }

    /// One base step: [`Simulation::update`].
    pub fn step_once(&mut self, observer: &mut dyn Observer) -> Result<Option<StopReason>, Error> {
        self.update(observer)
    }

    /// Runs to the end, feeding `observer`.
    pub fn run(&mut self, observer: &mut dyn Observer) -> Outcome {
        self.run_with_progress(observer, &mut |_| {})
    }

    /// Runs to the end; calls `progress(t)` about every 1 % of the stop time.
    pub fn run_with_progress(&mut self, observer: &mut dyn Observer, progress: &mut dyn FnMut(Time)) -> Outcome {
        let stride = self
            .model
            .stop_time
            .map_or(u64::MAX, |t| (t.0 / self.model.base_ns / 100).max(1));
        loop {
            let t = self.time();
            match self.update(observer) {
                Ok(Some(reason)) => return self.finish_at(t, reason, None),
                Ok(None) => {}
                Err(e) => return self.finish_at(t, StopReason::Error(e.to_string()), Some(e)),
            }
            if self.step.is_multiple_of(stride) {
                progress(t);
            }
        }
    }

    /// Ends a run the driver stops itself, for `reason`: components report their
    /// results (once), and the outcome names the last step taken.
    pub fn end(&mut self, reason: StopReason, error: Option<Error>) -> Outcome {
        let t = Time(self.step.saturating_sub(1) * self.model.base_ns);
        self.finish_at(t, reason, error)
    }

    /// Ends a run the driver stops itself: components report their results. Once.
    pub fn finish(&mut self) {
        let t = Time(self.step.saturating_sub(1) * self.model.base_ns);
        self.call_finish(t);
    }

    fn call_finish(&mut self, t: Time) {
        if !self.finished {
            self.finished = true;
            for (b, r) in self.model.blocks.iter_mut().zip(&mut self.reports) {
                // A panic in `finish` loses only that block's final reports.
                let log = &mut self.log;
                let _ = catch(
                    || {
                        b.comp.finish(&mut FinishCtx {
                            time: t,
                            reports: r,
                            log: Log {
                                lines: log,
                                component: &b.path,
                                time: t,
                            },
                        });
                        Ok(())
                    },
                    "finish",
                );
            }
        }
    }

    fn finish_at(&mut self, t: Time, reason: StopReason, error: Option<Error>) -> Outcome {
        self.call_finish(t);
        Outcome {
            stop_time: t,
            steps: self.step,
            component_steps: self.component_steps,
            reason,
            error,
        }
    }

    /// The results block `b` reported so far.
    pub fn block_reports(&self, b: usize) -> &Reports {
        &self.reports[b]
    }

    /// Results reported by components, by path (sorted), leaving out those that reported nothing.
    pub fn reports(&self) -> BTreeMap<String, Reports> {
        self.model
            .blocks
            .iter()
            .zip(&self.reports)
            .filter(|(_, r)| !r.is_empty())
            .map(|(b, r)| (b.path.clone(), r.clone()))
            .collect()
    }

    /// The run's log so far (what components wrote with `ctx.log`).
    pub fn log(&self) -> &[LogLine] {
        &self.log
    }

    /// Takes the log lines written so far (a long run's writer drains them as it goes).
    pub fn take_log(&mut self) -> Vec<LogLine> {
        std::mem::take(&mut self.log)
    }

    /// The whole simulation state: the step and where in it, every component's state,
    /// every signal and when it was written, what is due, the reports so far. Restored
    /// into the same model it gives a run that goes on exactly as this one would.
    /// Fails when a component cannot save its state (the reason names it).
    pub fn save_state(&self) -> Result<Vec<u8>, Error> {
        let mut comps = Vec::with_capacity(self.model.blocks.len());
        for b in &self.model.blocks {
            let mut v = Vec::new();
            b.comp
                .save_state(&mut v)
                .map_err(|e| Error::invalid(None, format!("the state of {} cannot be saved: {e}", b.path)))?;
            comps.push(v);
        }
        let snapshot = Snapshot {
            graph: self.model.fingerprint.clone(),
            step: self.step,
            phase: self.phase,
            next_due: self.next_due.clone(),
            due: self.due.clone(),
            written: self.written.clone(),
            signals: self.signals.clone(),
            reports: self
                .reports
                .iter()
                .map(|r| r.iter().map(|(k, v)| (k.clone(), v.to_string())).collect())
                .collect(),
            component_steps: self.component_steps,
            components: comps,
        };
        let mut out = Vec::new();
        crate::state::save(&snapshot, &mut out).map_err(|e| Error::invalid(None, format!("simulation state: {e}")))?;
        Ok(out)
    }

    /// SHA-256 (hex) of [`Simulation::save_state`]: equal hashes mean equal states.
    pub fn state_hash(&self) -> Result<String, Error> {
        Ok(crate::state::hash(&self.save_state()?))
    }

    /// Restores a state saved by [`Simulation::save_state`] of the same model.
    pub fn load_state(&mut self, bytes: &[u8]) -> Result<(), Error> {
        let s: Snapshot =
            crate::state::load(bytes).map_err(|e| Error::invalid(None, format!("simulation state: {e}")))?;
        if s.graph != self.model.fingerprint
            || s.components.len() != self.model.blocks.len()
            || s.signals.len() != self.signals.len()
        {
            return Err(Error::invalid(
                None,
                format!(
                    "simulation state: saved from a different graph (fingerprint {} here, {} in the state); restore it into the graph, parameters and rates it was saved from",
                    &self.model.fingerprint[..12],
                    s.graph.get(..12).unwrap_or(&s.graph)
                ),
            ));
        }
        let mut reports = Vec::with_capacity(s.reports.len());
        for r in &s.reports {
            let mut m = Reports::new();
            for (k, v) in r {
                let v = serde_json::from_str(v)
                    .map_err(|e| Error::invalid(None, format!("simulation state: a report does not decode: {e}")))?;
                m.insert(k.clone(), v);
            }
            reports.push(m);
        }
        // All or nothing: a component that refuses its state leaves every one as it was.
        let before = self.save_state()?;
        for (b, bytes) in self.model.blocks.iter_mut().zip(&s.components) {
            if let Err(e) = b.comp.load_state(bytes) {
                let path = b.path.clone();
                let old: Snapshot =
                    crate::state::load(&before).map_err(|e| Error::invalid(None, format!("simulation state: {e}")))?;
                for (b, bytes) in self.model.blocks.iter_mut().zip(&old.components) {
                    let _ = b.comp.load_state(bytes);
                }
                return Err(Error::invalid(None, format!("simulation state of {path}: {e}")));
            }
        }
        self.step = s.step;
        self.phase = s.phase;
        self.next_due = s.next_due;
        self.due = s.due;
        self.written = s.written;
        self.signals = s.signals;
        self.reports = reports;
        self.component_steps = s.component_steps;
        self.failed = None;
        self.finished = false;
        Ok(())
    }
}

#[derive(serde::Serialize, serde::Deserialize)]
struct Snapshot {
    /// [`Model::fingerprint`] of the graph it was saved from.
    graph: String,
    step: u64,
    phase: Phase,
    next_due: Vec<u64>,
    due: Vec<bool>,
    written: Vec<u64>,
    signals: Vec<Value>,
    /// Each block's reports so far, values as JSON text (postcard cannot hold JSON values).
    reports: Vec<Vec<(String, String)>>,
    component_steps: u64,
    components: Vec<Vec<u8>>,
}
