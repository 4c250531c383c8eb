//! One component stepped on its own, its inputs and outputs held as plain values:
//! what runs on a plugin's side of the boundary (`shipland-plugin`), where there is
//! no graph around the component.
//!
//! The calls are a graph's, for one block: the caller sets the inputs for step `n`
//! (and says which are fresh), calls [`Standalone::output`], reads the outputs, calls
//! [`Standalone::update`]. The same checks apply: `output` may read only the inputs it
//! declared as feedthrough.

use crate::component::{
    Around, Component, Declaration, FinishCtx, InputMap, Inputs, Log, LogLine, OutputCtx, Reports, StepError, UpdateCtx,
};
use crate::time::{Rate, Time};
use crate::value::Value;

/// A component with its own input and output values.
pub struct Standalone {
    comp: Box<dyn Component>,
    decl: Declaration,
    rate: Rate,
    /// Inputs first, then outputs.
    values: Vec<Value>,
    /// The step each value was last written at (`u64::MAX`: never).
    written: Vec<u64>,
    map: InputMap,
    reports: Reports,
    log: Vec<LogLine>,
    path: String,
}

impl Standalone {
    pub fn new(comp: Box<dyn Component>, decl: Declaration, rate: Rate) -> Standalone {
        let n_in = decl.inputs.len();
        let mut values: Vec<Value> = decl
            .inputs
            .iter()
            .map(|i| i.default.clone().unwrap_or_else(|| i.port.ty.zero()))
            .collect();
        values.extend(decl.outputs.iter().map(|o| o.ty.zero()));
        let map = InputMap {
            signal: (0..n_in as u32).collect(),
            producer: vec![crate::component::EXTERNAL; n_in],
            feedthrough: (0..n_in).map(|i| decl.is_feedthrough(i)).collect(),
        };
        Standalone {
            comp,
            written: vec![u64::MAX; values.len()],
            values,
            decl,
            rate,
            map,
            reports: Reports::new(),
            log: Vec::new(),
            path: String::new(),
        }
    }

    /// Names the component in its log lines (its path in the host's graph).
    pub fn with_path(mut self, path: &str) -> Standalone {
        self.path = path.to_string();
        self
    }

    pub fn declaration(&self) -> &Declaration {
        &self.decl
    }

    pub fn component(&self) -> &dyn Component {
        self.comp.as_ref()
    }

    pub fn component_mut(&mut self) -> &mut dyn Component {
        self.comp.as_mut()
    }

    /// Input `i`'s value, to set it.
    #[inline]
    pub fn input_mut(&mut self, i: usize) -> &mut Value {
        &mut self.values[i]
    }

    /// Marks input `i` as written at `step` (fresh then), or never (`None`).
    #[inline]
    pub fn mark_input(&mut self, i: usize, step: Option<u64>) {
        self.written[i] = step.unwrap_or(u64::MAX);
    }

    /// Output `j` as last written.
    #[inline]
    pub fn output_value(&self, j: usize) -> &Value {
        &self.values[self.decl.inputs.len() + j]
    }

    /// Sets output `j`'s held value (restoring a saved state).
    pub fn set_output(&mut self, j: usize, v: Value) {
        self.values[self.decl.inputs.len() + j] = v;
    }

    /// Takes the log lines written since the last call.
    pub fn take_log(&mut self) -> Vec<LogLine> {
        std::mem::take(&mut self.log)
    }

    /// Whether log lines were written since the last [`Standalone::take_log`].
    #[inline]
    pub fn has_log(&self) -> bool {
        !self.log.is_empty()
    }

    /// Whether reports were made since the last [`Standalone::take_reports`].
    #[inline]
    pub fn has_reports(&self) -> bool {
        !self.reports.is_empty()
    }

    /// The step output `j` was last written at (`u64::MAX`: never).
    #[inline]
    pub fn output_written_at(&self, j: usize) -> u64 {
        self.written[self.decl.inputs.len() + j]
    }

    /// The output call at base step `step`, time `time`.
    pub fn output(&mut self, step: u64, time: Time) -> Result<(), StepError> {
        let n_in = self.decl.inputs.len();
        let (ins, outs) = self.values.split_at_mut(n_in);
        let (wins, wouts) = self.written.split_at_mut(n_in);
        let inputs = Inputs::new(
            Around::all(ins),
            Around::all(wins),
            &self.map,
            step,
            time,
            self.rate,
            true,
        );
        let mut ctx = OutputCtx {
            inputs,
            outputs: outs,
            written: wouts,
            reports: &mut self.reports,
            log: Log {
                lines: &mut self.log,
                component: &self.path,
                time,
            },
        };
        self.comp.output(&mut ctx)?;
        if let Some(i) = ctx.inputs.violation() {
            return Err(StepError(format!(
                "output() read input `{}`, which it does not declare as feedthrough; declare it with `feedthrough(...)` or read it in update()",
                self.decl.inputs[i as usize].port.name
            )));
        }
        Ok(())
    }

    /// The update call at base step `step`, time `time`.
    pub fn update(&mut self, step: u64, time: Time) -> Result<(), StepError> {
        let inputs = Inputs::new(
            Around::all(&self.values),
            Around::all(&self.written),
            &self.map,
            step,
            time,
            self.rate,
            false,
        );
        let mut ctx = UpdateCtx {
            inputs,
            reports: &mut self.reports,
            log: Log {
                lines: &mut self.log,
                component: &self.path,
                time,
            },
        };
        self.comp.update(&mut ctx)
    }

    /// The end of the run: the component reports its results.
    pub fn finish(&mut self, time: Time) {
        self.comp.finish(&mut FinishCtx {
            time,
            reports: &mut self.reports,
            log: Log {
                lines: &mut self.log,
                component: &self.path,
                time,
            },
        });
    }

    /// The reports made since the last call.
    pub fn take_reports(&mut self) -> Reports {
        std::mem::take(&mut self.reports)
    }
}
