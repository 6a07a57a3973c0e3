//! `drivelanes check`: a study validated and costed on this machine, printed as text or JSON.

use crate::error::Result;
use crate::pipeline::{self, CheckReport};
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct CheckArgs {
    pub scenario: String,
    /// Override a study key, e.g. --set study.duration_s=10 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = crate::scenario::parse_override)]
    pub set: Vec<(String, String)>,
    /// Worker threads for the timed probe (default: every core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn command(a: CheckArgs) -> Result<ExitCode> {
    let r = pipeline::check(Some(&a.scenario), &a.set, a.threads)?;
    if a.json {
        println!("{}", r.to_json(&a.scenario));
    } else {
        print!("{}", text(&a.scenario, &r));
    }
    Ok(ExitCode::SUCCESS)
}

/// The check as the terminal shows it: one line per figure, the reference turbine's defaults
/// grouped by their source.
pub fn text(scenario: &str, r: &CheckReport) -> String {
    use std::fmt::Write as _;
    let mut o = String::new();
    let _ = writeln!(o, "scenario        {scenario}: valid");
    let _ = writeln!(o, "cases           {}", r.cases);
    let _ = writeln!(
        o,
        "steps per case  {} (time step {} s)",
        r.steps_per_case, r.time_step_s
    );
    for ((name, dofs, max_step, f_max), meshes) in r.variants.iter().zip(&r.mesh_laws) {
        let _ = writeln!(o, "variant {name:<7} {dofs} DOFs, highest natural frequency {f_max:.1} Hz, largest stable RK4 step {max_step:.3e} s, stability margin {:.2}", max_step / r.time_step_s);
        for m in meshes {
            let _ = writeln!(o, "  mesh {}", m.describe());
        }
    }
    let _ = writeln!(o, "lane-steps      {:.3e}", r.lane_steps as f64);
    let _ = writeln!(
        o,
        "batch memory    {:.1} MiB (one batch in flight)",
        r.batch_memory_bytes as f64 / 1048576.0
    );
    let _ = writeln!(
        o,
        "calibration     {:.3e} lane-steps/s on the CPU in f64",
        r.calibration_lane_steps_per_s
    );
    let _ = writeln!(o, "expected wall   {:.1} s", r.expected_wall_s);
    for n in &r.notes {
        let _ = writeln!(o, "note            {n}");
    }
    if !r.reference_defaults.is_empty() {
        let _ = writeln!(
            o,
            "defaults        {} values of the reference turbine (turbine.reference) that this study does not give:",
            r.reference_defaults.len()
        );
        let mut sources: Vec<&str> = vec![];
        for d in &r.reference_defaults {
            if !sources.contains(&d.source) {
                sources.push(d.source);
            }
        }
        for src in sources {
            let keys: Vec<&str> = r
                .reference_defaults
                .iter()
                .filter(|d| d.source == src)
                .map(|d| d.key.as_str())
                .collect();
            let _ = writeln!(o, "  from {src}: {}", keys.join(", "));
        }
    }
    o
}
