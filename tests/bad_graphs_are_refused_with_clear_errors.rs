//! Every graph under `tests/graphs/bad/` is refused, with exactly the message in
//! the `.expected` file beside it (file:line:col, the component or port, and how
//! to fix it). Set `SHIPLAND_BLESS=1` to print the messages for review instead.

#![expect(
    clippy::result_large_err,
    reason = "the framework's Error carries its places by value"
)]

mod common;

use shipland_framework::graph::build::{LoadOptions, load};
use std::path::Path;

fn message_of(path: &Path) -> String {
    // Paths relative to the repository root, so that messages are stable.
    let rel = path.strip_prefix(common::root()).unwrap();
    match load(rel, &common::registry(), &LoadOptions::default()) {
        Ok(_) => "(accepted)".into(),
        Err(e) => e.to_string(),
    }
}

#[test]
fn each_bad_graph_gives_its_pinned_message() {
    let dir = common::root().join("tests/graphs/bad");
    let mut graphs: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    graphs.sort();
    assert!(graphs.len() >= 15, "the bad graphs are missing");
    let bless = std::env::var_os("SHIPLAND_BLESS").is_some();
    let mut failures = Vec::new();
    for g in &graphs {
        let got = message_of(g);
        let expected_path = g.with_extension("expected");
        if bless {
            println!("== {}\n{got}", g.display());
            std::fs::write(&expected_path, format!("{got}\n")).unwrap();
            continue;
        }
        let want =
            std::fs::read_to_string(&expected_path).unwrap_or_else(|_| panic!("{} has no .expected file", g.display()));
        if got != want.trim_end() {
            failures.push(format!("{}:\n  got:  {got}\n  want: {}", g.display(), want.trim_end()));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_set_that_names_no_component_is_refused() {
    let e = load(
        Path::new("models/examples/signal_chain.ron"),
        &common::registry(),
        &LoadOptions::with_sets(None, vec!["wav.amplitude=3".into()]),
    )
    .err()
    .unwrap();
    assert_eq!(
        e.to_string(),
        "command line `--set wav.amplitude=3`: `--set` names no component `wav`; did you mean `wave`?"
    );
}

#[test]
fn a_set_with_a_bad_value_points_at_the_argument() {
    let e = load(
        Path::new("models/examples/signal_chain.ron"),
        &common::registry(),
        &LoadOptions::with_sets(None, vec!["wave.amplitude=\"big\"".into()]),
    )
    .err()
    .unwrap();
    assert_eq!(
        e.to_string(),
        "command line `--set wave.amplitude=\"big\"` (at character 22): component wave: parameter `amplitude`: expected float, found `\"big\"`"
    );
}

#[test]
fn a_set_of_rate_hz_changes_the_rate_and_a_bad_one_is_refused() {
    let load_with = |set: &str| {
        load(
            Path::new("models/examples/signal_chain.ron"),
            &common::registry(),
            &LoadOptions::with_sets(None, vec![set.into()]),
        )
    };
    let m = load_with("wave.rate_hz=50").unwrap();
    let wave = &m.blocks[m.block("wave").unwrap()];
    assert_eq!(wave.rate.hz(), 50.0);
    assert_eq!(
        load_with("wave.rate_hz=fast").err().unwrap().to_string(),
        "command line `--set wave.rate_hz=fast`: component wave: rate_hz `fast` is not a number of hertz"
    );
}

/// 100 subgraph files, each including the next: refused at the depth limit, with the
/// place, instead of running out of stack.
#[test]
fn subgraphs_nested_too_deep_are_refused() {
    let d = common::scratch("nested_too_deep");
    for i in 0..100 {
        let body = if i == 99 {
            r#"Graph(components: [(name: "c", kind: "constant")])"#.to_string()
        } else {
            format!(r#"Graph(components: [(name: "s", graph: "g{}.ron")])"#, i + 1)
        };
        std::fs::write(d.join(format!("g{i}.ron")), body).unwrap();
    }
    let e = load(
        &d.join("g0.ron"),
        &common::registry(),
        &LoadOptions {
            base_rate_hz: Some(10.0),
            stop: shipland_framework::graph::build::StopChoice::None,
            ..LoadOptions::default()
        },
    )
    .err()
    .unwrap()
    .to_string();
    let path = (0..65).map(|_| "s").collect::<Vec<_>>().join("/");
    assert_eq!(
        e,
        format!(
            "{}:1:27: subgraph `{path}`: subgraphs nest more than 64 deep here; is a file including a chain of others by mistake?",
            d.join("g64.ron").display()
        )
    );
}
