//! `drivelanes scenarios`: the embedded studies listed, one exported with its data files, or the
//! reference of every study key.

use crate::error::Result;
use crate::scenario;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct ScenariosArgs {
    /// Write this embedded scenario to OUT/NAME.toml, with the data files it reads, to edit
    /// and run as a file.
    #[arg(long, value_name = "NAME")]
    pub export: Option<String>,
    /// The folder --export writes into (default: the current folder).
    #[arg(long, requires = "export")]
    pub out: Option<PathBuf>,
    /// List as JSON: [{"name", "summary"}].
    #[arg(long, conflicts_with = "export")]
    pub json: bool,
    /// Print the reference of every study key (type, unit, default, allowed values,
    /// meaning) as Markdown: docs/reference.md is this output.
    #[arg(long, conflicts_with_all = ["export", "json"])]
    pub reference: bool,
}

pub fn command(a: ScenariosArgs) -> Result<ExitCode> {
    if a.reference {
        print!("{}", scenario::keys::reference_markdown());
    } else if let Some(name) = a.export {
        let dir = a.out.unwrap_or_else(|| PathBuf::from("."));
        for p in scenario::export(&name, &dir)? {
            println!("wrote {}", p.display());
        }
    } else if a.json {
        let list: Vec<serde_json::Value> = scenario::EMBEDDED
            .iter()
            .map(|(name, text)| serde_json::json!({"name": name, "summary": scenario::summary(text)}))
            .collect();
        println!("{}", serde_json::Value::Array(list));
    } else {
        for (name, text) in scenario::EMBEDDED {
            println!("{name:<18} {}", scenario::summary(text));
        }
    }
    Ok(ExitCode::SUCCESS)
}
