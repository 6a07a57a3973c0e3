//! `drivelanes report`: one run folder's HTML page, opened in the desktop's browser if asked.

use crate::error::Result;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct ReportArgs {
    /// The run folder.
    pub run: PathBuf,
    /// The HTML file (default: RUN/report.html).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Open the report in the desktop's browser (xdg-open, or $BROWSER) once written.
    #[arg(long)]
    pub open: bool,
}

pub fn command(a: ReportArgs) -> Result<ExitCode> {
    let r = crate::report::report(&a.run, a.out.as_deref())?;
    println!("{r}");
    if a.open {
        let opener = std::env::var("BROWSER").unwrap_or_else(|_| "xdg-open".into());
        if let Err(e) = std::process::Command::new(&opener).arg(&r.path).spawn() {
            eprintln!(
                "could not start `{opener}` to open the report ({e}); open {} yourself",
                r.path.display()
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}
