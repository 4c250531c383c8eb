//! `shipland plan PROBLEM.ron`: solve a planning problem with `shipland_planner`,
//! write the plan as JSON and say what it is, feasible or not.
//!
//! Order: read and check the problem (a RON error located, with its fix) → apply
//! `--solver` → solve (timed on the wall clock, for the terminal only) → write the
//! plan (`runs/plans/<problem stem>.json` by default) → print the summary. Exit 0
//! for a feasible plan; 1 for an infeasible one (written, marked `feasible: false`,
//! every violated constraint listed: never presented as good); 2 for input that
//! cannot be used.
//!
//! The plan file is a pure function of the problem (and `--solver`): the same
//! bytes on every run. The solve time is not in it.

mod separation;

use shipland_framework::Error;
use shipland_framework::graph::file::ron_message;
use shipland_framework::graph::source::SourceFile;
use shipland_planner::{Arrival, Method, Plan, PlanError, Problem};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `--solver`: the zero-order method of the search.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SolverChoice {
    /// Nelder–Mead downhill simplex.
    NelderMead,
    /// Hooke–Jeeves pattern search.
    HookeJeeves,
}

impl From<SolverChoice> for Method {
    fn from(c: SolverChoice) -> Method {
        match c {
            SolverChoice::NelderMead => Method::NelderMead,
            SolverChoice::HookeJeeves => Method::HookeJeeves,
        }
    }
}

fn method_name(m: Method) -> &'static str {
    match m {
        Method::NelderMead => "Nelder–Mead",
        Method::HookeJeeves => "Hooke–Jeeves",
    }
}

/// The sample problem, named in the fix of a problem file that does not parse.
const SAMPLE: &str = "models/planning/formation_3uav_problem.ron";

/// Reads and checks a problem file; every refusal names the file.
pub fn load_problem(path: &Path) -> Result<Problem, Error> {
    match Problem::load(path) {
        Ok(p) => Ok(p),
        Err(PlanError::Syntax { file, line, column, .. }) => {
            // The planner gives the parser's words; say them as for a graph file
            // (closest field names, the bracket left open) and how to fix them.
            let text = std::fs::read_to_string(path).unwrap_or_default();
            // A vehicle definition it cannot read: that message as it is.
            let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
            let text = match shipland_planner::problem::resolve_vehicle(&text, &file, &mut |rel| {
                std::fs::read_to_string(dir.join(rel)).map_err(|e| format!("{}: {e}", dir.join(rel).display()))
            }) {
                Ok(t) => t,
                Err(e) => return Err(Error::invalid(None, e.to_string())),
            };
            let src = SourceFile::new(path, text);
            let message = match shipland_framework::graph::file::ron_options().from_str::<Problem>(&src.text) {
                Err(e) => {
                    let said = ron_message(&src, &e);
                    match &e.code {
                        ron::error::Error::MissingStructField { field, .. } => {
                            format!("{said}: add `{field}: …` (a complete problem file: {SAMPLE})")
                        }
                        // The closest names are the fix.
                        ron::error::Error::NoSuchStructField { .. } => {
                            format!("{said} (a complete problem file: {SAMPLE})")
                        }
                        _ => format!("{said}: fix the RON there (a complete problem file: {SAMPLE})"),
                    }
                }
                Ok(_) => "the file changed while it was read; run again".to_string(),
            };
            Err(Error::invalid(None, format!("{file}:{line}:{column}: {message}")))
        }
        Err(e @ PlanError::Io { .. }) => Err(Error::invalid(None, e.to_string())),
        Err(e) => Err(Error::invalid(None, format!("{}: {e}", path.display()))),
    }
}

/// The plan file's default place: `runs/plans/<problem file stem>.json`.
pub fn default_out(problem: &Path) -> PathBuf {
    let stem = problem
        .file_stem()
        .map_or("plan".into(), |s| s.to_string_lossy().into_owned());
    Path::new("runs").join("plans").join(format!("{stem}.json"))
}

/// Whether `text` is a plan file (what `shipland plan` writes).
pub fn read_plan(text: &str) -> Result<Plan, String> {
    serde_json::from_str::<Plan>(text).map_err(|e| e.to_string())
}

/// Writes `plan` to `out`, refusing to write over the problem or over a file that
/// is not a plan.
fn write_plan(plan: &Plan, problem: &Path, out: &Path) -> Result<(), Error> {
    shipland_framework::output::refuse_same_file(out, &[problem], "plan")?;
    if out.is_dir() {
        return Err(Error::invalid(
            None,
            format!("{}: is a folder; give --out a file name ending in .json", out.display()),
        ));
    }
    if let Ok(text) = std::fs::read_to_string(out)
        && read_plan(&text).is_err()
    {
        return Err(Error::invalid(
            None,
            format!(
                "{} exists and is not a plan file; shipland replaces only its own plans: give another --out",
                out.display()
            ),
        ));
    }
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(Error::io("create the folder", dir))?;
    }
    let json = plan.to_json().map_err(|e| Error::invalid(None, e.to_string()))?;
    shipland_framework::output::write_atomic(out, (json + "\n").as_bytes())
}

/// `shipland plan`.
pub fn run(problem_path: &Path, out: Option<PathBuf>, solver: Option<SolverChoice>) -> Result<ExitCode, Error> {
    let mut problem = load_problem(problem_path)?;
    if let Some(s) = solver {
        problem.solver.method = s.into();
    }
    let start = std::time::Instant::now();
    let plan = shipland_planner::solve(&problem)
        .map_err(|e| Error::invalid(None, format!("{}: {e}", problem_path.display())))?;
    let wall = start.elapsed();
    let out = out.unwrap_or_else(|| default_out(problem_path));
    write_plan(&plan, problem_path, &out)?;
    print!("{}", summary(problem_path, &problem, &plan));
    println!(
        "  solve time {:.1} ms (wall clock; not in the plan file)",
        wall.as_secs_f64() * 1e3
    );
    println!("  plan: {}", out.display());
    if plan.feasible {
        Ok(ExitCode::SUCCESS)
    } else {
        eprintln!(
            "error: no feasible plan: {} constraint{} violated (listed above); {} holds it marked `feasible: false`: do not fly it",
            plan.violations.len(),
            if plan.violations.len() == 1 { "" } else { "s" },
            out.display()
        );
        Ok(ExitCode::from(1))
    }
}

/// The readable summary of `plan` (everything but the wall time and the file).
pub fn summary(path: &Path, problem: &Problem, plan: &Plan) -> String {
    let mut s = String::new();
    let n = plan.violations.len();
    let verdict = if plan.feasible {
        "feasible".to_string()
    } else {
        format!("INFEASIBLE, {n} constraint{} violated", if n == 1 { "" } else { "s" })
    };
    let (place, exempt) = match &problem.arrival {
        Arrival::Glideslope { .. } => ("glideslope top", None),
        Arrival::Coordinated {
            point_m,
            exempt_radius_m,
            ..
        } => ("arrival point", Some((*point_m, *exempt_radius_m))),
    };
    let _ = writeln!(
        s,
        "plan of {}: {} UAV{}, {}: {verdict}",
        path.display(),
        plan.uavs.len(),
        if plan.uavs.len() == 1 { "" } else { "s" },
        method_name(plan.solver.method),
    );
    let _ = writeln!(s, "  landing order: {}", plan.landing_order.join(", "));
    let _ = writeln!(
        s,
        "  {:<10} {:>5} {:>11} {:>9} {:>9} {:>10} {:>9}  closest other (every {} s)",
        "UAV", "order", "arrival[s]", "slot[s]", "error[s]", "flight[s]", "path[m]", problem.separation_step_s
    );
    let closest = separation::closest(&plan.uavs, problem.separation_step_s, exempt);
    let mut rows: Vec<(&shipland_planner::UavPlan, &Option<separation::Closest>)> =
        plan.uavs.iter().zip(&closest).collect();
    rows.sort_by_key(|(u, _)| u.landing_slot);
    for (u, c) in rows {
        let near = c.as_ref().map_or("—".to_string(), |c| {
            format!("{:.1} m from {} at {:.1} s", c.distance_m, c.other, c.time_s)
        });
        let _ = writeln!(
            s,
            "  {:<10} {:>5} {:>11.2} {:>9.2} {:>+9.2} {:>10.2} {:>9.0}  {near}",
            u.name,
            u.landing_slot + 1,
            u.arrival_time_s,
            u.slot_time_s,
            u.arrival_time_s - u.slot_time_s,
            u.time_of_flight_s,
            u.path_length_m,
        );
    }
    let _ = writeln!(
        s,
        "  arrival: at the {place}; slots {} s apart, ±{} s",
        problem.schedule.interval_s, problem.schedule.tolerance_s
    );
    if let Some(l) = &plan.least_separation {
        let _ = writeln!(
            s,
            "  least separation {:.1} m ({} & {} at {:.1} s; E = {} m{})",
            l.distance_m,
            l.uavs[0],
            l.uavs[1],
            l.time_s,
            problem.separation_m,
            if problem.separation_allowance_m > 0.0 {
                format!(", searched with {} m to spare", problem.separation_allowance_m)
            } else {
                String::new()
            }
        );
    }
    let unit = match plan.cost_kind {
        shipland_planner::Cost::TimeOfFlight => "s",
        shipland_planner::Cost::PathLength => "m",
        shipland_planner::Cost::Fuel => "kg",
    };
    let _ = writeln!(
        s,
        "  cost J = {:.3} {unit} ({:?}, summed over the UAVs), penalty G = {:.3e} (ε = {:e})",
        plan.cost, plan.cost_kind, plan.penalty, problem.solver.epsilon
    );
    if !plan.feasible {
        let _ = writeln!(s, "  violated:");
        for v in &plan.violations {
            let _ = writeln!(s, "    {v}");
        }
    }
    let st = &plan.solver;
    let _ = writeln!(
        s,
        "  solver: {}, {} iterations, {} evaluations",
        method_name(st.method),
        st.iterations,
        st.evaluations
    );
    for p in &st.phases {
        let _ = writeln!(
            s,
            "    {:<10} {:>2} parameters {:>6} iterations {:>7} evaluations  {}, {}",
            p.phase,
            p.parameters,
            p.iterations,
            p.evaluations,
            if p.converged { "converged" } else { "not converged" },
            // The search's own test, with the problem's margin on every limit; the
            // plan's feasibility is the check of its limits without it.
            if p.feasible {
                "G < ε"
            } else {
                "G ≥ ε (inside a limit's margin)"
            }
        );
    }
    s
}
