//! `shipland plan PROBLEM.ron` solves a planning problem and writes the plan as JSON;
//! an infeasible plan exits 1 naming what it violates, bad input exits 2 with its
//! place; `shipland plot PLAN.json` draws the plan.

mod common;

use serde_json::Value;
use std::path::{Path, PathBuf};

const SAMPLE: &str = "models/planning/formation_3uav_problem.ron";

fn sample_text() -> String {
    std::fs::read_to_string(common::root().join(SAMPLE)).unwrap()
}

/// Writes the sample problem with `from` replaced by `to` (which must be there).
fn variant(dir: &Path, name: &str, from: &str, to: &str) -> PathBuf {
    let text = sample_text();
    assert!(text.contains(from), "the sample no longer holds `{from}`");
    let p = dir.join(name);
    // The vehicle file it names, where the copy can find it.
    let vehicle = common::root().join("models/vehicles/silver_fox.ron");
    let text = text.replacen(from, to, 1).replace(
        "\"../vehicles/silver_fox.ron\"",
        &format!("{:?}", vehicle.display().to_string()),
    );
    std::fs::write(&p, text).unwrap();
    p
}

fn arg(p: &Path) -> String {
    common::rel(p)
}

#[test]
fn the_sample_problem_solves_and_its_plan_holds_every_node() {
    let dir = common::scratch("plan_sample");
    let json_path = dir.join("plan.json");
    let out = common::shipland(&["plan", SAMPLE, "--out", &arg(&json_path)]);
    let stdout = common::text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}{}", common::text(&out.stderr));
    assert!(
        stdout.starts_with(&format!("plan of {SAMPLE}: 3 UAVs, Nelder–Mead: feasible\n")),
        "{stdout}"
    );
    assert!(stdout.contains(&format!("  plan: {}\n", arg(&json_path))), "{stdout}");

    let plan: Value = serde_json::from_str(&std::fs::read_to_string(&json_path).unwrap()).unwrap();
    assert_eq!(plan["feasible"], Value::Bool(true));
    let uavs = plan["uavs"].as_array().unwrap();
    assert_eq!(uavs.len(), 3);
    for u in uavs {
        let name = u["name"].as_str().unwrap();
        let nodes = u["nodes"].as_array().unwrap();
        assert_eq!(nodes.len(), 30, "{name}: N = 30 nodes");
        for n in nodes {
            for key in ["time_s", "gamma_rad", "mu_rad", "phi_rad", "n_z", "thrust_n"] {
                assert!(
                    n[key].as_f64().is_some_and(f64::is_finite),
                    "{name}: node without {key}: {n}"
                );
            }
            for key in ["position_m", "velocity_mps"] {
                let v = n[key]
                    .as_array()
                    .unwrap_or_else(|| panic!("{name}: node without {key}"));
                assert!(v.len() == 3 && v.iter().all(|x| x.as_f64().is_some_and(f64::is_finite)));
            }
        }
        // The summary's row of this UAV: its order, its arrival and its slot as in
        // the file, and the closest other UAV.
        let row = stdout
            .lines()
            .find(|l| l.starts_with(&format!("  {name} ")))
            .unwrap_or_else(|| panic!("no row for {name}:\n{stdout}"));
        let fields: Vec<&str> = row.split_whitespace().collect();
        let order = u["landing_slot"].as_u64().unwrap() + 1;
        assert_eq!(fields[1], order.to_string(), "{row}");
        assert_eq!(
            fields[2],
            format!("{:.2}", u["arrival_time_s"].as_f64().unwrap()),
            "{row}"
        );
        assert_eq!(fields[3], format!("{:.2}", u["slot_time_s"].as_f64().unwrap()), "{row}");
        assert!(row.contains(" m from uav"), "{row}");
    }
    for line in [
        "  arrival: at the glideslope top; slots 30 s apart, ±0.2 s\n",
        "E = 50 m, searched with 20 m to spare)\n",
        "  solver: Nelder–Mead, ",
        "(wall clock; not in the plan file)\n",
    ] {
        assert!(stdout.contains(line), "missing `{line}`:\n{stdout}");
    }
    assert!(!stdout.contains("violated"), "{stdout}");
    // The wall time is on the terminal only: the file is the same bytes every run.
    let again = dir.join("again.json");
    let out = common::shipland(&["plan", SAMPLE, "--out", &arg(&again)]);
    assert_eq!(out.status.code(), Some(0));
    assert_eq!(std::fs::read(&json_path).unwrap(), std::fs::read(&again).unwrap());
    assert!(plan["solver"]["evaluations"].as_u64().unwrap() > 0);
}

#[test]
fn the_solver_is_chosen_on_the_command_line() {
    let dir = common::scratch("plan_solver");
    let json_path = dir.join("plan.json");
    let out = common::shipland(&["plan", SAMPLE, "--solver", "hooke-jeeves", "--out", &arg(&json_path)]);
    let stdout = common::text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}{}", common::text(&out.stderr));
    assert!(stdout.contains("  solver: Hooke–Jeeves, "), "{stdout}");
    let plan: Value = serde_json::from_str(&std::fs::read_to_string(&json_path).unwrap()).unwrap();
    assert_eq!(plan["solver"]["method"], Value::String("HookeJeeves".into()));

    let out = common::shipland(&["plan", SAMPLE, "--solver", "simplex"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        common::text(&out.stderr).contains("invalid value 'simplex' for '--solver <SOLVER>'"),
        "{}",
        common::text(&out.stderr)
    );
}

#[test]
fn an_infeasible_problem_exits_1_naming_the_constraint_and_its_excess() {
    let dir = common::scratch("plan_infeasible");
    // A ceiling of 45 m: below the glideslope top (51.8 m) and every start.
    let problem = variant(
        &dir,
        "low_ceiling.ron",
        "altitude_ceiling_m: 300.0",
        "altitude_ceiling_m: 45.0",
    );
    let json_path = dir.join("low_ceiling.json");
    let out = common::shipland(&["plan", &arg(&problem), "--out", &arg(&json_path)]);
    let (stdout, stderr) = (common::text(&out.stdout), common::text(&out.stderr));
    assert_eq!(out.status.code(), Some(1), "{stdout}{stderr}");
    assert!(
        stdout.starts_with(&format!(
            "plan of {}: 3 UAVs, Nelder–Mead: INFEASIBLE, 1 constraint violated\n",
            arg(&problem)
        )),
        "{stdout}"
    );
    // The highest point of any plan is the highest start, uav2's 110 m.
    assert!(
        stdout.contains(
            "  violated:\n    Altitude violated by uav2 at t = 0.0 s: 110.0000 m against the limit 45.0000 m (excess 65.0000 m)\n"
        ),
        "{stdout}"
    );
    assert_eq!(
        stderr,
        format!(
            "error: no feasible plan: 1 constraint violated (listed above); {} holds it marked `feasible: false`: do not fly it\n",
            arg(&json_path)
        )
    );
    let plan: Value = serde_json::from_str(&std::fs::read_to_string(&json_path).unwrap()).unwrap();
    assert_eq!(plan["feasible"], Value::Bool(false));
    assert_eq!(plan["violations"][0]["constraint"], Value::String("Altitude".into()));
    // Its figures say so.
    let out = common::shipland(&["plot", &arg(&json_path)]);
    assert_eq!(out.status.code(), Some(0), "{}", common::text(&out.stderr));
    let svg = std::fs::read_to_string(dir.join("low_ceiling_trajectory.svg")).unwrap();
    assert!(
        svg.contains("INFEASIBLE: violates its constraints"),
        "the figure does not say it is infeasible"
    );
}

/// Line and column (1-based) of the first occurrence of `needle` in `text`.
fn line_col(text: &str, needle: &str) -> (usize, usize) {
    let at = text.find(needle).unwrap();
    let line = text[..at].matches('\n').count() + 1;
    let col = at - text[..at].rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, col)
}

#[test]
fn bad_problem_files_exit_2_with_their_place_and_fix() {
    let dir = common::scratch("plan_bad_input");
    let fix = format!("(a complete problem file: {SAMPLE})");

    // A missing comma: the error is at the next field.
    let p = variant(&dir, "comma.ron", "separation_m: 50.0,", "separation_m: 50.0");
    let text = std::fs::read_to_string(&p).unwrap();
    let (line, col) = line_col(&text, "separation_allowance_m");
    let (open, _) = line_col(&text, "(\n    // An ACR");
    let out = common::shipland(&["plan", &arg(&p)]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        common::text(&out.stderr),
        format!(
            "error: {}:{line}:{col}: Expected comma (inside the `(` opened at {open}:1): fix the RON there {fix}\n",
            arg(&p)
        )
    );

    // A misspelt field: the closest names.
    let p = variant(&dir, "field.ron", "separation_m:", "separaton_m:");
    let (line, col) = line_col(&std::fs::read_to_string(&p).unwrap(), "separaton_m");
    let out = common::shipland(&["plan", &arg(&p)]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        common::text(&out.stderr),
        format!(
            "error: {}:{line}:{col}: unknown field `separaton_m`; did you mean `separation_m` or `separation_step_s` or `separation_allowance_m`? {fix}\n",
            arg(&p)
        )
    );

    // A missing field: what to add.
    let p = variant(&dir, "missing.ron", "separation_m: 50.0,", "");
    let out = common::shipland(&["plan", &arg(&p)]);
    assert_eq!(out.status.code(), Some(2));
    let err = common::text(&out.stderr);
    assert!(err.starts_with(&format!("error: {}:", arg(&p))), "{err}");
    assert!(
        err.ends_with(&format!(
            ": Unexpected missing field named `separation_m` in `Problem` (inside the `(` opened at {open}:1): add `separation_m: …` {fix}\n"
        )),
        "{err}"
    );

    // A value out of its range: the field and the range.
    let p = variant(&dir, "nodes.ron", "nodes: 30,", "nodes: 3,");
    let out = common::shipland(&["plan", &arg(&p)]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        common::text(&out.stderr),
        format!("error: {}: problem: nodes: 3 must be within [5, 2000]\n", arg(&p))
    );

    // A missing file: its path.
    let p = dir.join("no_such_problem.ron");
    let out = common::shipland(&["plan", &arg(&p)]);
    assert_eq!(out.status.code(), Some(2));
    let err = common::text(&out.stderr);
    assert!(
        err.starts_with(&format!("error: {}: cannot read the problem file: ", arg(&p))),
        "{err}"
    );

    // An output that is not a plan is not overwritten.
    let foreign = dir.join("notes.json");
    std::fs::write(&foreign, "{\"mine\": true}").unwrap();
    let out = common::shipland(&["plan", SAMPLE, "--out", &arg(&foreign)]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        common::text(&out.stderr),
        format!(
            "error: {} exists and is not a plan file; shipland replaces only its own plans: give another --out\n",
            arg(&foreign)
        )
    );
    assert_eq!(std::fs::read_to_string(&foreign).unwrap(), "{\"mine\": true}");
}

#[test]
fn plot_draws_a_plan_file() {
    let dir = common::scratch("plan_plot");
    let json_path = dir.join("formation.json");
    let out = common::shipland(&["plan", SAMPLE, "--out", &arg(&json_path)]);
    assert_eq!(out.status.code(), Some(0), "{}", common::text(&out.stderr));
    let figures = dir.join("figures");
    let out = common::shipland(&["plot", &arg(&json_path), "--out", &arg(&figures)]);
    assert_eq!(out.status.code(), Some(0), "{}", common::text(&out.stderr));
    let listed = common::text(&out.stdout);
    let names = ["formation_trajectory", "formation_arrivals", "formation_controls"];
    let expected: String = names
        .iter()
        .flat_map(|n| ["png", "svg"].map(|e| format!("{}\n", arg(&figures.join(format!("{n}.{e}"))))))
        .collect();
    assert_eq!(listed, expected);
    for n in names {
        let png = std::fs::read(figures.join(format!("{n}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{n}.png is not a PNG");
        assert!(png.len() > 10_000, "{n}.png is nearly empty");
        let svg = std::fs::read_to_string(figures.join(format!("{n}.svg"))).unwrap();
        assert!(
            svg.contains("<svg") && svg.contains("uav1") && svg.contains("uav3"),
            "{n}.svg lacks its series"
        );
    }
    let svg = std::fs::read_to_string(figures.join("formation_trajectory.svg")).unwrap();
    for text in ["top view", "side view", "front view", "glideslope top"] {
        assert!(svg.contains(text), "the trajectory figure lacks `{text}`");
    }

    // A .json that is not a plan is refused, by its name.
    let foreign = dir.join("notes.json");
    std::fs::write(&foreign, "{\"mine\": true}").unwrap();
    let out = common::shipland(&["plot", &arg(&foreign)]);
    assert_eq!(out.status.code(), Some(2));
    let err = common::text(&out.stderr);
    assert!(
        err.starts_with(&format!(
            "error: {}: not a plan file (`shipland plan` writes them): missing field `feasible`",
            arg(&foreign)
        )),
        "{err}"
    );
}

#[test]
fn help_describes_plan_and_plot_of_a_plan() {
    let top = common::text(&common::shipland(&["--help"]).stdout);
    assert!(
        top.lines()
            .any(|l| l.trim_start().starts_with("plan ") && l.contains("Solve a planning problem")),
        "{top}"
    );
    let help = common::text(&common::shipland(&["plan", "--help"]).stdout);
    for a in [
        "Usage: shipland plan [OPTIONS] <PROBLEM>",
        "--out <OUT>",
        "runs/plans/<problem file stem>.json",
        "--solver <SOLVER>",
        "nelder-mead",
        "hooke-jeeves",
        "Exit 0 for a feasible plan, 1 for an infeasible one",
    ] {
        assert!(help.contains(a), "`shipland plan --help` does not mention {a}:\n{help}");
    }
    let help = common::text(&common::shipland(&["plot", "--help"]).stdout);
    assert!(help.contains("or a plan file (.json)"), "{help}");
}
