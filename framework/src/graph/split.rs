//! A graph cut in two: the ground station's side and the vehicles' side of one
//! experiment, each a model of its own, for a run in two processes joined at their
//! boundary ([`crate::remote`]).
//!
//! The graph says which components are the ground station's (`split: (ground:
//! ["glideslope", "guidance", "gcs_link"])`, paths with `*`); every other component
//! is on the vehicles' side. Every connection that crosses the cut becomes an
//! exposed port on both sides, named after the output it carries
//! (`gcs_link.tx`): an exposed output on the side that has that output, an exposed
//! input feeding the same inputs on the other. The leaves keep their paths and
//! parameters, so each draws the same random streams and computes what it computes
//! in the whole graph. Record groups keep the signals of their side (a group with
//! none on this side is dropped); the stop time holds for both sides, a stop signal
//! for the side that has it (its end ends the other: [`crate::remote`]).

use super::file::StopSpec;
use super::flatten::{Exposed, Flat};
use crate::error::Error;
use crate::graph::source::Loc;
use crate::record::glob_match;

/// One side of a split graph.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// The components the graph's `split.ground` names.
    Ground,
    /// Every other component.
    Vehicles,
}

impl Side {
    pub fn name(self) -> &'static str {
        match self {
            Side::Ground => "ground",
            Side::Vehicles => "vehicles",
        }
    }

    pub fn other(self) -> Side {
        match self {
            Side::Ground => Side::Vehicles,
            Side::Vehicles => Side::Ground,
        }
    }
}

/// The part of `flat` on `side`, with the cut connections as exposed ports.
pub fn side(flat: &Flat, side: Side) -> Result<Flat, Error> {
    let place = Loc::whole(flat.place.clone());
    let spec = flat.split.as_ref().ok_or_else(|| {
        Error::invalid(
            Some(place.clone()),
            "the graph does not say how it splits; add `split: (ground: [\"…\"])` naming the ground station's components",
        )
    })?;
    for p in &spec.ground {
        if !flat.leaves.iter().any(|l| glob_match(p, &l.path)) {
            let names: Vec<&str> = flat.leaves.iter().map(|l| l.path.as_str()).collect();
            return Err(Error::invalid(
                Some(place.clone()),
                format!(
                    "split.ground names `{p}`, which no component matches{}",
                    crate::registry::did_you_mean(&crate::registry::closest(p, names.into_iter()))
                ),
            ));
        }
    }
    let is_ground = |path: &str| spec.ground.iter().any(|p| glob_match(p, path));
    let here = |path: &str| is_ground(path) == (side == Side::Ground);
    let ground_count = flat.leaves.iter().filter(|l| is_ground(&l.path)).count();
    if ground_count == flat.leaves.len() {
        return Err(Error::invalid(
            Some(place),
            "split.ground names every component: leave the vehicles' side at least one",
        ));
    }
    if !flat.inputs.is_empty() || !flat.outputs.is_empty() {
        return Err(Error::invalid(
            Some(place),
            "a graph with exposed inputs or outputs cannot be split (its boundary would be ambiguous); split the graph that includes it",
        ));
    }

    let mut out = flat.clone();
    out.name = format!("{}.{}", flat.name, side.name());
    out.leaves.retain(|l| here(&l.path));
    out.conns.clear();
    out.campaign = None;
    for c in &flat.conns {
        match (here(&c.from.path), here(&c.to.path)) {
            (true, true) => out.conns.push(c.clone()),
            (false, false) => {}
            // Cut: the output is ours; expose it once.
            (true, false) => {
                let name = c.from.to_string();
                if !out.outputs.iter().any(|e| e.name == name) {
                    out.outputs.push(Exposed {
                        name,
                        ports: vec![c.from.clone()],
                        loc: c.loc.clone(),
                    });
                }
            }
            // Cut: the input is ours; it reads the other side's output.
            (false, true) => {
                let name = c.from.to_string();
                match out.inputs.iter_mut().find(|e| e.name == name) {
                    Some(e) => e.ports.push(c.to.clone()),
                    None => out.inputs.push(Exposed {
                        name,
                        ports: vec![c.to.clone()],
                        loc: c.loc.clone(),
                    }),
                }
            }
        }
    }
    out.inputs.sort_by(|a, b| a.name.cmp(&b.name));
    out.outputs.sort_by(|a, b| a.name.cmp(&b.name));
    out.stop_when.retain(|(r, _)| here(&r.path));
    out.stop = flat.stop.as_ref().map(|s| StopSpec {
        time_s: s.time_s,
        when: s
            .when
            .iter()
            .filter(|w| w.rsplit_once('.').is_some_and(|(p, _)| here(p)))
            .cloned()
            .collect(),
    });
    // Record groups: the patterns that name a component on this side.
    let mut record = Vec::new();
    for (spec, loc) in &flat.record {
        let mut s = spec.clone();
        s.signals.retain(|pat| {
            let comp = pat.rsplit_once('.').map_or(pat.as_str(), |(c, _)| c);
            out.leaves.iter().any(|l| glob_match(comp, &l.path))
        });
        if !s.signals.is_empty() {
            record.push((s, loc.clone()));
        }
    }
    out.record = record;
    Ok(out)
}
