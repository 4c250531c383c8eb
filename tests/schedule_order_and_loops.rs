//! The order of the output pass, and loops.
//!
//! The output pass runs blocks in a topological order of their direct-feedthrough
//! connections, ties broken by path: Kahn's algorithm that always takes the ready
//! block with the smallest path. A connection into an input that is not
//! feedthrough (`first_order_lag.u`, `integrator.u`) adds no ordering, so a loop
//! through such a block is accepted and runs. A cycle of feedthrough connections
//! is an algebraic loop, refused with the hops of one cycle, `a.y -> b.u`.
//!
//! The random graphs are written as RON with random names, so that path order and
//! creation order differ, and the expected order is derived here independently of
//! the framework.

mod common;

use proptest::prelude::*;
use shipland_framework::Error;
use shipland_framework::exec::{NoObserver, Simulation};
use shipland_framework::graph::build::{LoadOptions, Model, load};
use shipland_framework::math;
use shipland_framework::record::Record;
use shipland_framework::run::run_to_dir;
use shipland_framework::value::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// A block of a random graph.
#[derive(Clone, Debug, PartialEq)]
enum Kind {
    Constant,
    Gain,
    /// A sum of this many inputs.
    Sum(usize),
    FirstOrderLag,
    Integrator,
}

impl Kind {
    fn inputs(&self) -> Vec<String> {
        match self {
            Kind::Constant => vec![],
            Kind::Gain | Kind::FirstOrderLag | Kind::Integrator => vec!["u".into()],
            Kind::Sum(n) => (1..=*n).map(|i| format!("u{i}")).collect(),
        }
    }

    /// Whether its inputs feed straight through to its output (from the kinds' docs).
    fn feedthrough(&self) -> bool {
        matches!(self, Kind::Gain | Kind::Sum(_))
    }
}

#[derive(Clone, Debug)]
struct Node {
    name: String,
    kind: Kind,
    /// The node each input reads `y` from, by index into the graph's nodes.
    sources: Vec<usize>,
}

/// A random graph: its nodes in creation order.
#[derive(Clone, Debug)]
struct Graph {
    nodes: Vec<Node>,
    /// Give gains explicit units (so a gain in a rewired loop still has one).
    gain_units: bool,
}

/// One connection, `from.y -> to.port`.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct Conn {
    from: String,
    to: String,
    port: String,
    feedthrough: bool,
}

impl Graph {
    fn conns(&self) -> Vec<Conn> {
        let mut out = Vec::new();
        for n in &self.nodes {
            for (port, &s) in n.kind.inputs().into_iter().zip(&n.sources) {
                out.push(Conn {
                    from: self.nodes[s].name.clone(),
                    to: n.name.clone(),
                    port,
                    feedthrough: n.kind.feedthrough(),
                });
            }
        }
        out
    }

    fn ron(&self) -> String {
        let mut components = String::new();
        for (i, n) in self.nodes.iter().enumerate() {
            let (kind, params) = match &n.kind {
                Kind::Constant => ("constant", format!("(value: {:?}, unit: \"m\")", 0.5 + i as f64)),
                Kind::Gain if self.gain_units => ("gain", "(k: 0.5, unit_in: Some(\"m\"))".to_string()),
                Kind::Gain => ("gain", "(k: 0.5)".to_string()),
                Kind::Sum(k) => {
                    let signs: Vec<&str> = (0..*k).map(|j| if j % 2 == 0 { "0.5" } else { "-0.25" }).collect();
                    ("sum", format!("(signs: [{}])", signs.join(", ")))
                }
                Kind::FirstOrderLag => ("first_order_lag", "(tau_s: 0.05)".to_string()),
                Kind::Integrator => ("integrator", "(unit_in: \"m\", unit_out: \"m\")".to_string()),
            };
            components += &format!("        (name: \"{}\", kind: \"{kind}\", params: {params}),\n", n.name);
        }
        let connections: Vec<String> = self
            .conns()
            .iter()
            .map(|c| format!("        \"{}.y -> {}.{}\",\n", c.from, c.to, c.port))
            .collect();
        format!(
            "Graph(\n    name: \"random\",\n    base_rate_hz: 100,\n    seed: 3,\n    stop: (time_s: 0.2),\n    components: [\n{components}    ],\n    connections: [\n{}    ],\n)\n",
            connections.concat()
        )
    }
}

/// The output pass as the module doc defines it, by names: Kahn's algorithm over
/// the feedthrough connections, always taking the smallest ready path.
fn expected_order(names: &[String], conns: &[Conn]) -> Vec<String> {
    let edges: BTreeSet<(&str, &str)> = conns
        .iter()
        .filter(|c| c.feedthrough)
        .map(|c| (c.from.as_str(), c.to.as_str()))
        .collect();
    let mut indegree: BTreeMap<&str, usize> = names.iter().map(|n| (n.as_str(), 0)).collect();
    for (_, to) in &edges {
        *indegree.get_mut(to).unwrap() += 1;
    }
    let mut ready: BTreeSet<&str> = indegree.iter().filter(|(_, d)| **d == 0).map(|(n, _)| *n).collect();
    let mut order = Vec::new();
    while let Some(n) = ready.pop_first() {
        order.push(n.to_string());
        for (_, to) in edges.iter().filter(|(from, _)| *from == n) {
            let d = indegree.get_mut(to).unwrap();
            *d -= 1;
            if *d == 0 {
                ready.insert(to);
            }
        }
    }
    assert_eq!(order.len(), names.len(), "expected_order was given a cycle");
    order
}

fn order_of(model: &Model) -> Vec<String> {
    model.order.iter().map(|&i| model.blocks[i].path.clone()).collect()
}

#[expect(clippy::result_large_err, reason = "the framework's own error, as `load` returns it")]
fn write_and_load(graph: &Graph, dir: &Path) -> Result<Model, Error> {
    let path = dir.join("random.ron");
    std::fs::write(&path, graph.ron()).unwrap();
    load(&path, &common::registry(), &LoadOptions::default())
}

/// Distinct names, letters, digits, `_` and `-`, in a random order.
fn names(n: usize) -> impl Strategy<Value = Vec<String>> {
    prop::collection::btree_set("[a-z][a-z0-9_-]{0,4}", n)
        .prop_map(Vec::from_iter)
        .prop_shuffle()
}

/// How a node of the random DAG is chosen: a kind, and one raw pick per input.
fn node_choice() -> impl Strategy<Value = (u8, Vec<usize>)> {
    (0u8..5, prop::collection::vec(any::<usize>(), 3))
}

/// A random graph whose feedthrough connections form a DAG: constants first, then
/// blocks whose feedthrough and lag inputs read earlier nodes, and integrators
/// whose input reads any node, itself included (a loop through state).
fn dag() -> impl Strategy<Value = Graph> {
    (1usize..=3, 1usize..=10)
        .prop_flat_map(|(constants, blocks)| {
            (
                Just(constants),
                prop::collection::vec(node_choice(), blocks),
                names(constants + blocks),
            )
        })
        .prop_map(|(constants, choices, names)| {
            let total = constants + choices.len();
            let mut nodes: Vec<Node> = (0..constants)
                .map(|i| Node {
                    name: names[i].clone(),
                    kind: Kind::Constant,
                    sources: vec![],
                })
                .collect();
            for (j, (kind, picks)) in choices.into_iter().enumerate() {
                let i = constants + j;
                let kind = match kind {
                    0 | 1 => Kind::Gain,
                    2 => Kind::Sum(2 + picks[2] % 2),
                    3 => Kind::FirstOrderLag,
                    _ => Kind::Integrator,
                };
                let range = if kind == Kind::Integrator { total } else { i };
                let sources = (0..kind.inputs().len()).map(|k| picks[k] % range).collect();
                nodes.push(Node {
                    name: names[i].clone(),
                    kind,
                    sources,
                });
            }
            Graph {
                nodes,
                gain_units: false,
            }
        })
}

/// A random DAG with a cycle of feedthrough blocks closed through it: each block of
/// the cycle has its first input rewired to the previous one.
fn with_a_cycle() -> impl Strategy<Value = (Graph, Vec<usize>)> {
    dag()
        .prop_filter("needs a feedthrough block", |g| {
            g.nodes.iter().any(|n| n.kind.feedthrough())
        })
        .prop_flat_map(|g| {
            let ft: Vec<usize> = (0..g.nodes.len()).filter(|&i| g.nodes[i].kind.feedthrough()).collect();
            let len = ft.len();
            (Just(g), Just(ft).prop_shuffle(), 1..=len.min(4))
        })
        .prop_map(|(mut g, ft, k)| {
            let cycle: Vec<usize> = ft[..k].to_vec();
            for (i, &b) in cycle.iter().enumerate() {
                let prev = cycle[(i + k - 1) % k];
                g.nodes[b].sources[0] = prev;
            }
            g.gain_units = true;
            (g, cycle)
        })
}

const LOOP_PREFIX: &str = "algebraic loop through direct-feedthrough connections: ";
const LOOP_SUFFIX: &str = ". Break it by making one block in the loop non-feedthrough (a `first_order_lag`, an `integrator` or another block whose output depends only on its state), or by delaying one signal";

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn the_output_pass_is_kahns_order_with_the_smallest_path_first(graph in dag()) {
        let dir = common::scratch("schedule_order_dag");
        let model = write_and_load(&graph, &dir).map_err(|e| TestCaseError::fail(format!("{e}\n{}", graph.ron())))?;
        let order = order_of(&model);
        let conns = graph.conns();

        // Every producer before each consumer of a feedthrough connection.
        let place: BTreeMap<&str, usize> = order.iter().enumerate().map(|(i, n)| (n.as_str(), i)).collect();
        for c in conns.iter().filter(|c| c.feedthrough) {
            prop_assert!(place[c.from.as_str()] < place[c.to.as_str()], "{} runs after {} in {:?}", c.from, c.to, order);
        }
        // And, where nothing constrains two blocks, the smaller path first.
        let names: Vec<String> = graph.nodes.iter().map(|n| n.name.clone()).collect();
        prop_assert_eq!(&order, &expected_order(&names, &conns), "graph:\n{}", graph.ron());

        // Loops through integrators are accepted, and the graph runs.
        let mut sim = Simulation::new(model);
        let outcome = sim.run(&mut NoObserver);
        prop_assert!(outcome.error.is_none(), "{:?}", outcome.error);
        prop_assert_eq!(outcome.steps, 21);
    }

    #[test]
    fn a_cycle_of_feedthrough_blocks_is_refused_hop_by_hop((graph, cycle) in with_a_cycle()) {
        let dir = common::scratch("schedule_order_cycle");
        let e = match write_and_load(&graph, &dir) {
            Ok(_) => return Err(TestCaseError::fail(format!("a graph with the cycle {cycle:?} was accepted:\n{}", graph.ron()))),
            Err(e) => e,
        };
        prop_assert!(matches!(e, Error::AlgebraicLoop { .. }), "{e}");
        let full = e.to_string();
        // `file:line:col: ` of the first connection, then the loop.
        let msg = full.split_once(": ").map_or(full.as_str(), |(_, m)| m);
        prop_assert!(msg.starts_with(LOOP_PREFIX) && msg.ends_with(LOOP_SUFFIX), "{}", msg);
        let hops_text = &msg[LOOP_PREFIX.len()..msg.len() - LOOP_SUFFIX.len()];

        // Each hop a real feedthrough connection; each hop starts where the last one
        // ended, and the last ends where the first started: one simple cycle.
        let conns: BTreeSet<Conn> = graph.conns().into_iter().collect();
        let mut hops = Vec::new();
        for hop in hops_text.split(", ") {
            // Each hop with its place in the file: `a.y -> b.u (12:9)`.
            let (hop, place) = hop.rsplit_once(" (").ok_or_else(|| TestCaseError::fail(format!("hop `{hop}` has no place in {msg}")))?;
            prop_assert!(place.ends_with(')') && place.contains(':'), "place `{}` of hop `{}`", place, hop);
            let (from, to) = hop.split_once(" -> ").ok_or_else(|| TestCaseError::fail(format!("hop `{hop}` in {msg}")))?;
            let (from_block, from_port) = from.rsplit_once('.').unwrap();
            let (to_block, to_port) = to.rsplit_once('.').unwrap();
            prop_assert_eq!(from_port, "y");
            let conn = Conn { from: from_block.into(), to: to_block.into(), port: to_port.into(), feedthrough: true };
            prop_assert!(conns.contains(&conn), "hop `{}` is not a feedthrough connection of\n{}", hop, graph.ron());
            hops.push(conn);
        }
        for (i, h) in hops.iter().enumerate() {
            let next = &hops[(i + 1) % hops.len()];
            prop_assert_eq!(&h.to, &next.from, "the hops do not close a cycle: {}", hops_text);
        }
        let blocks: BTreeSet<&str> = hops.iter().map(|h| h.from.as_str()).collect();
        prop_assert_eq!(blocks.len(), hops.len(), "the cycle passes a block twice: {}", hops_text);
    }
}

#[test]
fn a_self_loop_of_one_gain_is_refused_with_its_one_hop() {
    let dir = common::scratch("schedule_order_self_loop");
    let graph = Graph {
        nodes: vec![
            Node {
                name: "c".into(),
                kind: Kind::Constant,
                sources: vec![],
            },
            Node {
                name: "echo".into(),
                kind: Kind::Gain,
                sources: vec![1],
            },
        ],
        gain_units: true,
    };
    let e = write_and_load(&graph, &dir).err().unwrap();
    let file = dir.join("random.ron").display().to_string();
    assert_eq!(
        e.to_string(),
        format!("{file}:11:9: {LOOP_PREFIX}echo.y -> echo.u (11:9){LOOP_SUFFIX}")
    );
}

fn f64_of(v: &Value) -> f64 {
    match v {
        Value::F64(x) => *x,
        other => panic!("not an f64: {other:?}"),
    }
}

#[test]
fn loops_through_a_lag_and_an_integrator_are_accepted_and_run() {
    let graph = Path::new("tests/graphs/good/loops_through_state_blocks.ron");
    let model = load(graph, &common::registry(), &LoadOptions::default()).unwrap();

    // Only ref → err, lag → err and state → decay order the pass; the connections
    // into lag.u and state.u do not, so lag and state are ready at once.
    let conn = |from: &str, to: &str, port: &str, feedthrough| Conn {
        from: from.into(),
        to: to.into(),
        port: port.into(),
        feedthrough,
    };
    let conns = [
        conn("ref", "err", "u1", true),
        conn("lag", "err", "u2", true),
        conn("err", "lag", "u", false),
        conn("state", "decay", "u", true),
        conn("decay", "state", "u", false),
    ];
    let names: Vec<String> = ["ref", "err", "lag", "state", "decay"].map(String::from).to_vec();
    assert_eq!(order_of(&model), expected_order(&names, &conns));
    assert_eq!(order_of(&model), ["lag", "ref", "err", "state", "decay"]);

    let dir = common::scratch("schedule_order_loops");
    let r = run_to_dir(model, graph, &dir, &mut |_| {}).unwrap();
    assert!(r.outcome.error.is_none(), "{:?}", r.outcome.error);
    let record = Record::open(&dir.join("record")).unwrap();
    let series = |name: &str| -> Vec<f64> {
        record
            .series(name)
            .unwrap()
            .into_iter()
            .map(|(_, v)| f64_of(v))
            .collect()
    };
    let (err, lag, state, decay) = (series("err.y"), series("lag.y"), series("state.y"), series("decay.y"));
    assert_eq!(lag.len(), 501);

    // Step by step, as the components' docs define them (dt = 10 ms): the sum folds
    // from 0.0, the lag decays by exp(−dt/τ) towards its held input, the integrator
    // takes a forward-Euler step on its held input.
    // The graph's parameters: err's signs, ref's value and decay's gain.
    const SIGNS: [f64; 2] = [1.0, -1.0];
    const REF: f64 = 1.0;
    const K_DECAY: f64 = -1.0;
    let dt = 0.01;
    let decay_factor = math::exp(-dt / 0.5);
    let (mut y, mut x) = (0.0f64, 1.0f64);
    for n in 0..lag.len() {
        let e = (0.0 + SIGNS[0] * REF) + SIGNS[1] * y;
        let d = K_DECAY * x;
        assert_eq!(
            (lag[n].to_bits(), err[n].to_bits()),
            (y.to_bits(), e.to_bits()),
            "lag loop at step {n}"
        );
        assert_eq!(
            (state[n].to_bits(), decay[n].to_bits()),
            (x.to_bits(), d.to_bits()),
            "integrator loop at step {n}"
        );
        y = e + (y - e) * decay_factor;
        x = (x + dt * d).clamp(f64::NEG_INFINITY, f64::INFINITY);
    }
    // The physics: τ ẏ = r − 2y settles at r/2 with time constant τ/2 = 0.25 s, so
    // after 5 s (20 time constants) it is there within e^−20; ẋ = −x decays as e^−t,
    // which forward Euler follows to within dt·t/2 in relative terms.
    assert!((lag[500] - 0.5).abs() < 1e-8, "lag settled at {}", lag[500]);
    let exact = math::exp(-5.0);
    assert!(
        (state[500] - exact).abs() < exact * dt * 5.0 / 2.0 * 1.1,
        "x(5 s) = {}, e^-5 = {exact}",
        state[500]
    );
}
