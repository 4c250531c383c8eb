//! `separation_monitor`: the least distance between every pair of UAVs over a run,
//! from their true positions (the evaluation side, like `net_impact`).
//!
//! A UAV counts from the start until its `doneK` input is true (its net impact:
//! a UAV in the net is out of the air). At each of its steps the block measures
//! every pair still flying; `finish` reports, per pair, the least distance and
//! when, and the least over all pairs (`least_m`, `least_pair`, `least_at_s`).

use serde::{Deserialize, Serialize};
use shipland_framework::component::{
    Builder, Component, FinishCtx, InputPort, OutputCtx, OutputPort, StepError, UpdateCtx, Vec3,
};
use shipland_framework::math;
use shipland_framework::registry::Kind;
use shipland_framework::value::Value;

/// Parameters of [`SeparationMonitor`].
#[derive(Serialize, Deserialize, Clone, Debug, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SeparationMonitorParams {
    /// UAVs watched (ports `position1` … `positionN`, `done1` … `doneN`).
    #[schemars(extend("unit" = "1", "range" = "[2, 16]"))]
    pub uavs: u32,
}

#[derive(Serialize, Deserialize, Clone, Debug, Default)]
struct SepState {
    /// Per pair (j < k, in order): least distance and when.
    least: Vec<Option<(f64, f64)>>,
}

/// Kind `separation_monitor`; see the module doc.
///
/// | port | type | unit | feedthrough |
/// |---|---|---|---|
/// | in `positionK` | `Vec3` | `m` | → `least` |
/// | in `doneK` (optional, false) | `bool` | `1` | → `least` |
/// | out `least` | `f64` | `m` | the least distance between two UAVs flying, now (0 with fewer than two) |
pub struct SeparationMonitor {
    n: usize,
    position: Vec<InputPort<Vec3>>,
    done: Vec<InputPort<bool>>,
    least: OutputPort<f64>,
    state: SepState,
}

impl Kind for SeparationMonitor {
    const NAME: &'static str = "separation_monitor";
    const SUMMARY: &'static str = "Least distance between every pair of UAVs still flying, from their true positions";
    const DEFAULT_RATE_HZ: Option<f64> = Some(20.0);
    type Params = SeparationMonitorParams;
    fn defaults() -> String {
        "(uavs: 2)".into()
    }

    fn build(p: SeparationMonitorParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        let n = p.uavs as usize;
        if !(2..=16).contains(&n) {
            return Err(format!("uavs must be within [2, 16] (got {n})"));
        }
        let mut position = Vec::new();
        let mut done = Vec::new();
        for k in 1..=n {
            position.push(b.input::<Vec3>(&format!("position{k}"), "m", "the UAV's true position"));
            done.push(b.optional_input::<bool>(
                &format!("done{k}"),
                "1",
                "the UAV is out of the air (in the net)",
                Value::Bool(false),
            ));
        }
        let least = b.output::<f64>("least", "m", "least distance between two UAVs flying, now");
        for k in 0..n {
            b.feedthrough(position[k], least);
            b.feedthrough(done[k], least);
        }
        Ok(Box::new(SeparationMonitor {
            n,
            position,
            done,
            least,
            state: SepState {
                least: vec![None; n * (n - 1) / 2],
            },
        }))
    }
}

impl SeparationMonitor {
    /// Every pair still flying: (pair index, j, k, distance).
    fn pairs(&self, ctx: &shipland_framework::component::Inputs<'_>) -> Vec<(usize, f64)> {
        let mut out = Vec::new();
        let mut i = 0;
        for j in 0..self.n {
            for k in j + 1..self.n {
                if !ctx.input(self.done[j]) && !ctx.input(self.done[k]) {
                    let (a, b) = (ctx.input(self.position[j]), ctx.input(self.position[k]));
                    let d = math::sqrt((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2));
                    out.push((i, d));
                }
                i += 1;
            }
        }
        out
    }

    fn pair_name(&self, i: usize) -> String {
        let mut n = 0;
        for j in 0..self.n {
            for k in j + 1..self.n {
                if n == i {
                    return format!("uav{}-uav{}", j + 1, k + 1);
                }
                n += 1;
            }
        }
        String::new()
    }
}

impl Component for SeparationMonitor {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        let least = self.pairs(ctx).iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        ctx.set(self.least, if least.is_finite() { least } else { 0.0 });
        Ok(())
    }

    fn update(&mut self, ctx: &mut UpdateCtx<'_>) -> Result<(), StepError> {
        let t = ctx.time_s();
        for (i, d) in self.pairs(ctx) {
            let slot = &mut self.state.least[i];
            if slot.is_none_or(|(m, _)| d < m) {
                *slot = Some((d, t));
            }
        }
        Ok(())
    }

    fn finish(&mut self, ctx: &mut FinishCtx<'_>) {
        let mut best: Option<(f64, f64, usize)> = None;
        for (i, l) in self.state.least.iter().enumerate() {
            if let Some((d, t)) = *l {
                let name = self.pair_name(i);
                ctx.report(&format!("{name}.least_m"), d);
                ctx.report(&format!("{name}.least_at_s"), t);
                if best.is_none_or(|b| d < b.0) {
                    best = Some((d, t, i));
                }
            }
        }
        if let Some((d, t, i)) = best {
            ctx.report("least_m", d);
            ctx.report("least_at_s", t);
            ctx.report("least_pair", self.pair_name(i));
        }
    }

    shipland_framework::state_in_field!(state);
}
