//! Command line: parse arguments, run the command, map errors to exit codes. Each command's
//! arguments and handler live in `drivelanes::commands`.

use clap::Parser;
use drivelanes::commands::{self, Command};
use drivelanes::Error;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "drivelanes",
    version,
    about = "Monte Carlo and fatigue batch runner for wind-turbine drivetrain load studies",
    after_help = "Examples:
  drivelanes run                                   the default study (nrel5mw-ripple)
  drivelanes check nrel5mw-ripple                  validate and estimate the wall time
  drivelanes run study.toml --set matrix.seeds=8   a study file with one key changed
  drivelanes run --resume results/nrel5mw-ripple/2026-12-13T09-20-01Z
  drivelanes report results/nrel5mw-ripple/2026-12-13T09-20-01Z
  drivelanes rate shaft --series RUN/series --case LC0-DT1-ws8-s1 --channel hss_torque_nm -m 4

Exit status:
  0  done
  1  a run, device or file write failed (results already written are kept)
  2  bad input: the study, a flag or a file, with where and what is allowed; nothing written
  3  the run finished, but some cases failed, diverged or left their [guards] bounds
     (the cases table, RUN/cases, says which)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Every batch builds its tables in large, short-lived blocks. glibc raises its mmap threshold
/// each time such a block is freed, so that later ones come from the heap, where the small
/// blocks that outlive a batch pin them: a run's peak memory then creeps up with its number of
/// batches. A fixed threshold (128 kB, glibc's initial value) returns every large block to the
/// system when it is freed, and keeps the peak flat however many cases a study has.
fn fixed_mmap_threshold() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        extern "C" {
            fn mallopt(param: i32, value: i32) -> i32;
        }
        const M_MMAP_THRESHOLD: i32 = -3;
        // SAFETY: mallopt only sets an allocator parameter; called before any other thread.
        unsafe {
            mallopt(M_MMAP_THRESHOLD, 128 * 1024);
        }
    }
}

/// Output piped into `head` and closed early ends the process quietly, as for other Unix
/// tools, rather than in a panic on the next print.
fn default_sigpipe() {
    #[cfg(unix)]
    {
        extern "C" {
            fn signal(signum: i32, handler: usize) -> usize;
        }
        const SIGPIPE: i32 = 13;
        const SIG_DFL: usize = 0;
        // SAFETY: restores the default disposition of one signal, before any other thread.
        unsafe {
            signal(SIGPIPE, SIG_DFL);
        }
    }
}

fn main() -> ExitCode {
    default_sigpipe();
    // Mesa's Vulkan drivers print "error: XDG_RUNTIME_DIR is invalid or not set" whenever an
    // instance is created without it (containers, CI, cron), which reads like a drivelanes error
    // in every run that looks for a GPU. Still single-threaded here, so setting it is sound.
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir());
    }
    fixed_mmap_threshold();
    let cli = Cli::parse();
    match commands::dispatch(cli.command) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            match e {
                // Model errors are the drivetrain data the study gave: bad input too.
                Error::Input(_) | Error::Usage(_) | Error::Model(_) => ExitCode::from(2),
                // The shell's convention for a process a signal ended: 128 + its number.
                Error::Interrupted(sig) => ExitCode::from((128 + sig) as u8),
                _ => ExitCode::from(1),
            }
        }
    }
}
