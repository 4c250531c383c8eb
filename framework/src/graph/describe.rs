//! Human views of a built model: the `check` listing and Graphviz DOT.

use super::build::Model;
use crate::time::fmt_hz;
use std::fmt::Write;

/// Each component, its kind and rate, and its place in the tick.
pub fn listing(model: &Model) -> String {
    let mut s = String::new();
    let base_hz = 1e9 / model.base_ns as f64;
    let _ = writeln!(
        s,
        "graph {}: {} components, {} connections, base rate {}, seed {}",
        model.name,
        model.blocks.len(),
        model.wires.len(),
        fmt_hz(base_hz),
        model.seed
    );
    match (&model.stop_time, model.stop_when.is_empty()) {
        (Some(t), true) => {
            let _ = writeln!(s, "stop: at t = {t}");
        }
        (Some(t), false) => {
            let _ = writeln!(s, "stop: at t = {t} or when {}", names(&model.stop_when));
        }
        (None, _) => {
            let _ = writeln!(s, "stop: when {}", names(&model.stop_when));
        }
    }
    let _ = writeln!(s, "output pass, in order (the update pass follows in path order):");
    let w = model.blocks.iter().map(|b| b.path.len()).max().unwrap_or(0);
    let kw = model.blocks.iter().map(|b| b.kind.len()).max().unwrap_or(0);
    // Each block's feedthrough producers, gathered in one pass over the wires.
    let mut producers: Vec<std::collections::BTreeSet<&str>> = vec![Default::default(); model.blocks.len()];
    for x in model.wires.iter().filter(|x| x.feedthrough) {
        producers[x.to_block].insert(model.blocks[model.signals[x.signal].block].path.as_str());
    }
    for (place, &bi) in model.order.iter().enumerate() {
        let b = &model.blocks[bi];
        let after: Vec<&str> = producers[bi].iter().copied().collect();
        let dep = if after.is_empty() {
            String::new()
        } else {
            format!("  after {}", after.join(", "))
        };
        let _ = writeln!(
            s,
            "  {:>3}. {:<w$}  {:<kw$} {:>12} (every {} base steps){dep}",
            place + 1,
            b.path,
            b.kind,
            fmt_hz(b.rate.hz()),
            b.rate.decimation
        );
    }
    for (gi, g) in model.record.iter().enumerate() {
        let _ = writeln!(
            s,
            "record group {gi}: {} signals at {}",
            g.signals.len(),
            fmt_hz(g.rate.hz())
        );
    }
    s
}

fn names(v: &[(usize, String)]) -> String {
    v.iter().map(|(_, n)| n.as_str()).collect::<Vec<_>>().join(" or ")
}

fn q(s: &str) -> String {
    format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))
}

fn esc(s: &str) -> String {
    s.replace('\\', "\\\\")
        .replace('"', "\\\"")
        .replace('{', "\\{")
        .replace('}', "\\}")
        .replace('|', "\\|")
        .replace('<', "\\<")
        .replace('>', "\\>")
}

/// The model in Graphviz DOT: one record-shaped node per component, inputs on the
/// left and outputs on the right, edges between ports labelled with type and unit.
/// Feedthrough edges are solid, the others dashed.
pub fn dot(model: &Model) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "digraph {} {{", q(&model.name));
    let _ = writeln!(
        s,
        "  rankdir=LR;\n  node [shape=record, fontname=\"Helvetica\", fontsize=10];\n  edge [fontname=\"Helvetica\", fontsize=8];"
    );
    for (bi, b) in model.blocks.iter().enumerate() {
        let ins: Vec<String> = b
            .decl
            .inputs
            .iter()
            .enumerate()
            .map(|(i, p)| format!("<i{i}> {}", esc(&p.port.name)))
            .collect();
        let outs: Vec<String> = b
            .decl
            .outputs
            .iter()
            .enumerate()
            .map(|(j, p)| format!("<o{j}> {}", esc(&p.name)))
            .collect();
        let label = format!(
            "{{{{{}}}|{}\\n{} @ {}|{{{}}}}}",
            ins.join("|"),
            esc(&b.path),
            esc(&b.kind),
            fmt_hz(b.rate.hz()),
            outs.join("|")
        );
        let _ = writeln!(s, "  n{bi} [label=\"{label}\"];");
    }
    for w in &model.wires {
        let sig = &model.signals[w.signal];
        let style = if w.feedthrough { "" } else { ", style=dashed" };
        let _ = writeln!(
            s,
            "  n{}:o{} -> n{}:i{} [label={}{style}];",
            sig.block,
            sig.port,
            w.to_block,
            w.to_input,
            q(&format!("{} [{}]", sig.ty, sig.unit))
        );
    }
    s.push_str("}\n");
    s
}

/// The port table of kind `name` built with its default parameters.
pub fn describe_kind(registry: &crate::registry::Registry, name: &str) -> Result<String, String> {
    use crate::component::Builder;
    use crate::time::{fit_rate, period_ns_of_hz};
    let k = registry.get(name).ok_or_else(|| format!("unknown kind `{name}`"))?;
    let hz = k.default_rate_hz(&k.default_params()).unwrap_or(100.0);
    let base = period_ns_of_hz(hz).map_err(|e| e.to_string())?;
    let rate = fit_rate(hz, base).map_err(|e| e.to_string())?;
    let mut b = Builder::new("example", rate, 0, None, std::path::Path::new("."));
    k.build(&k.default_params(), &mut b).map_err(|e| match e {
        crate::registry::KindError::Params(e) => e.to_string(),
        crate::registry::KindError::Param { message, .. } | crate::registry::KindError::Invalid(message) => message,
    })?;
    let (decl, _) = b.finish();
    let mut s = String::new();
    let _ = writeln!(s, "ports (with default parameters):");
    let _ = writeln!(
        s,
        "  {:<6} {:<16} {:<14} {:<10} {:<12} description",
        "dir", "name", "type", "unit", "feedthrough"
    );
    for (i, p) in decl.inputs.iter().enumerate() {
        let ft: Vec<&str> = decl
            .feedthrough
            .iter()
            .filter(|(a, _)| *a == i)
            .map(|(_, o)| decl.outputs[*o].name.as_str())
            .collect();
        let ft = if ft.is_empty() {
            "-".to_string()
        } else {
            format!("→ {}", ft.join(", "))
        };
        let opt = if p.default.is_some() { " (optional)" } else { "" };
        let _ = writeln!(
            s,
            "  {:<6} {:<16} {:<14} {:<10} {:<12} {}{opt}",
            "in",
            p.port.name,
            p.port.ty.to_string(),
            p.port.unit.to_string(),
            ft,
            p.port.description
        );
    }
    for p in &decl.outputs {
        let _ = writeln!(
            s,
            "  {:<6} {:<16} {:<14} {:<10} {:<12} {}",
            "out",
            p.name,
            p.ty.to_string(),
            p.unit.to_string(),
            "",
            p.description
        );
    }
    if let Some(r) = k.default_rate_hz(&k.default_params()) {
        let _ = writeln!(s, "default rate: {}", fmt_hz(r));
    }
    Ok(s)
}
