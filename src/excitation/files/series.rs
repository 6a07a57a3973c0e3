//! What every series format shares: [`SeriesFile`] and [`FileChannel`], and the checks and
//! parsing the readers have in common (uniform time, units in brackets, numbers with Fortran
//! exponents, the time column).

use crate::error::{nearest, Error, InputError, Result};
use std::fmt::Write as _;

/// How far one time step may stray from the mean step, as a fraction of it: tighter than any
/// dropped, repeated or shifted sample, looser than rounding in times printed with enough digits.
const STEP_TOLERANCE: f64 = 1e-6;

const UNIFORM_HELP: &str = "drivelanes needs a uniform time step: resample the series, and print \
     times with enough digits that every step is exact to 1e-6 of itself";

/// One channel of a file.
#[derive(Debug, Clone, PartialEq)]
pub struct FileChannel {
    pub name: String,
    /// As the file spells it, without parentheses or brackets: "rpm", "kN-m", "m/s".
    pub unit: String,
    pub values: Vec<f64>,
}

/// A time series file as drivelanes reads it: uniform time steps, at least two samples, finite
/// values. The time channel is `time_s`, not one of `channels`.
#[derive(Debug, Clone, PartialEq)]
pub struct SeriesFile {
    pub source: String,
    pub time_s: Vec<f64>,
    pub channels: Vec<FileChannel>,
}

impl SeriesFile {
    /// The mean step. The readers refuse files of fewer than two samples, so NaN comes only from
    /// a series built by hand.
    pub fn dt_s(&self) -> f64 {
        match self.time_s.as_slice() {
            [first, .., last] => (last - first) / (self.time_s.len() - 1) as f64,
            _ => f64::NAN,
        }
    }

    /// The channel named `name`, ignoring case: OpenFAST's own channel lists ignore it.
    pub fn channel(&self, name: &str) -> Result<&FileChannel> {
        if let Some(c) = self
            .channels
            .iter()
            .find(|c| c.name.eq_ignore_ascii_case(name))
        {
            return Ok(c);
        }
        let names: Vec<&str> = self.channels.iter().map(|c| c.name.as_str()).collect();
        let lower: Vec<String> = names.iter().map(|n| n.to_ascii_lowercase()).collect();
        let mut message = format!("has no channel `{name}`");
        let guess = nearest(&name.to_ascii_lowercase(), lower.iter().map(String::as_str))
            .and_then(|g| lower.iter().position(|l| l == g));
        if let Some(i) = guess {
            let _ = write!(message, " (did you mean `{}`?)", names[i]);
        }
        let help = if names.is_empty() {
            "the file has no channels besides time".to_string()
        } else {
            format!("the file's channels are: {}", names.join(", "))
        };
        Err(InputError::new(&self.source, message).help(help).into())
    }
}

/// The first bad step and why, or None when the time has a usable uniform step.
pub(crate) fn time_problem(time: &[f64]) -> Option<(usize, String)> {
    let n = time.len();
    if n < 2 {
        let s = if n == 1 { "" } else { "s" };
        return Some((
            0,
            format!("the series holds {n} sample{s}; at least 2 are needed for a time step"),
        ));
    }
    if let Some(k) = time.iter().position(|t| !t.is_finite()) {
        return Some((k, format!("time {} is not a finite number", time[k])));
    }
    let dt = (time[n - 1] - time[0]) / (n - 1) as f64;
    if dt.is_nan() || dt <= 0.0 {
        return Some((
            n - 1,
            format!(
                "time does not increase: it runs from {} s to {} s",
                time[0],
                time[n - 1]
            ),
        ));
    }
    // The worst step, not the first beyond tolerance: against the mean step, one gap makes every
    // step deviate, and only the worst points at the gap.
    let (k, dev) = time
        .windows(2)
        .map(|w| ((w[1] - w[0]) - dt).abs() / dt)
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(&b.1))?;
    // Times printed to a fixed number of decimals (OpenFAST's F10.4: 0.00625 s steps print as
    // 0.0063, 0.0125, 0.0188) stray from the grid by up to half a printed digit each, so a step
    // by up to one digit; the readers resample on the uniform grid t0 + k dt, not the printed
    // times. A dropped or repeated sample strays by a whole step and is still refused.
    let printed = printed_resolution(time).map_or(0.0, |r| r * (1.0 + 1e-9) / dt);
    if dev <= STEP_TOLERANCE.max(printed) {
        return None;
    }
    let (a, b) = (time[k], time[k + 1]);
    Some((
        k + 1,
        format!(
            "time steps are not uniform: from t = {a} s to {b} s the step is {} s, but the mean \
             step is {dt} s (relative deviation {dev:.1e}, at most {STEP_TOLERANCE:.0e} allowed)",
            b - a
        ),
    ))
}

/// The decimal resolution the times were printed with (1e-4 for 0.0063), when it is at most a
/// tenth of the mean step; None for times held to more digits than 1e-9 s.
pub(super) fn printed_resolution(time: &[f64]) -> Option<f64> {
    let dt = (time[time.len() - 1] - time[0]) / (time.len() - 1) as f64;
    (0..=9).map(|d| 10f64.powi(-d)).find(|&r| {
        r <= 0.1 * dt
            && time.iter().all(|t| {
                let q = t / r;
                (q - q.round()).abs() <= 1e-6 * q.abs().max(1.0)
            })
    })
}

/// `lines` maps sample k to its 1-based line, for text files.
pub(super) fn check_time(src: &str, time: &[f64], lines: &[usize]) -> Result<()> {
    match time_problem(time) {
        None => Ok(()),
        Some((k, message)) => Err(InputError::new(src, message)
            .line(lines.get(k).copied())
            .help(UNIFORM_HELP)
            .into()),
    }
}

/// Strips one layer of parentheses or brackets: "(kN-m)" -> "kN-m".
pub(super) fn bare_unit(s: &str) -> String {
    let t = s.trim();
    let inner = t
        .strip_prefix('(')
        .and_then(|r| r.strip_suffix(')'))
        .or_else(|| t.strip_prefix('[').and_then(|r| r.strip_suffix(']')))
        .unwrap_or(t);
    inner.trim().to_string()
}

pub(super) fn is_bracketed(s: &str) -> bool {
    (s.starts_with('(') && s.ends_with(')')) || (s.starts_with('[') && s.ends_with(']'))
}

pub(super) fn number(tok: &str) -> Option<f64> {
    tok.parse::<f64>().ok().or_else(|| {
        // Fortran double-precision exponents: 1.5D+03.
        if tok.contains(['D', 'd']) {
            tok.replace(['D', 'd'], "E").parse().ok()
        } else {
            None
        }
    })
}

/// A number for a row, refused with its line when it is no number or not finite: a NaN from a
/// diverged simulation would otherwise travel silently into the drivetrain.
pub(super) fn value(src: &str, tok: &str, channel: &str, line: usize) -> Result<f64> {
    let fail = |m: String| -> Error { InputError::new(src, m).line(Some(line)).into() };
    let v = number(tok).ok_or_else(|| fail(format!("`{tok}` ({channel}) is not a number")))?;
    if !v.is_finite() {
        return Err(fail(format!(
            "{channel} is `{tok}`: drivelanes needs finite values"
        )));
    }
    Ok(v)
}

/// `name (unit)` or `name [unit]`; quotes around the whole field are dropped.
/// Whether a column named `name` with unit `unit` (as `csv_name_unit` splits a header) holds time
/// in seconds: `time`, `t`, `time_s` or `t_s` without a unit (drivelanes' own tables write
/// `t_s`), or `time` or `t` in s as OpenFAST, weio and pyDatView write it (`Time [s]`,
/// `Time_[s]`, `Time (s)`); any case.
pub fn is_time_column(name: &str, unit: &str) -> bool {
    let base = name.trim().trim_end_matches('_').to_ascii_lowercase();
    match unit.trim().to_ascii_lowercase().as_str() {
        "" => matches!(base.as_str(), "time" | "t" | "time_s" | "t_s"),
        "s" | "sec" => matches!(base.as_str(), "time" | "t"),
        _ => false,
    }
}

/// The time column among `heads` ((name, unit) as `csv_name_unit` splits them): exactly one
/// that `is_time_column` knows. None, or several, is refused with the candidates, never guessed:
/// a duration taken from the wrong column, or from the sample count, gives a wrong DEL silently.
pub(crate) fn time_index(
    src: &str,
    heads: &[(String, String)],
    line: Option<usize>,
    semicolons: bool,
) -> Result<usize> {
    let times: Vec<usize> = (0..heads.len())
        .filter(|&j| is_time_column(&heads[j].0, &heads[j].1))
        .collect();
    let field = |j: usize| match heads[j].1.as_str() {
        "" => format!("`{}`", heads[j].0),
        u => format!("`{} ({u})`", heads[j].0),
    };
    match times.as_slice() {
        [ti] => Ok(*ti),
        [] => {
            if let Some(j) = (0..heads.len()).find(|&j| is_time_column(&heads[j].0, "")) {
                return Err(InputError::new(
                    src,
                    format!(
                        "the time column {} is in `{}`; drivelanes reads time in seconds (s)",
                        field(j),
                        heads[j].1
                    ),
                )
                .line(line)
                .into());
            }
            let names: Vec<String> = (0..heads.len()).map(field).collect();
            let sep = if semicolons {
                " (fields must be separated by commas)"
            } else {
                ""
            };
            Err(InputError::new(
                src,
                format!(
                    "has no time column; its columns are: {}{sep}",
                    names.join(", ")
                ),
            )
            .line(line)
            .help(
                "name the time column time, t, time_s or t_s, or `Time [s]` / `Time (s)`, in \
                 seconds",
            )
            .into())
        }
        many => {
            let names: Vec<String> = many.iter().map(|&j| field(j)).collect();
            Err(InputError::new(
                src,
                format!(
                    "has {} time columns: {}; drivelanes will not guess which one is the time",
                    many.len(),
                    names.join(", ")
                ),
            )
            .line(line)
            .help("keep one time column, or rename the others")
            .into())
        }
    }
}

/// `is_time_column` of a whole header field, its unit in brackets if it has one.
pub fn is_time_header(field: &str) -> bool {
    let (name, unit) = csv_name_unit(field);
    is_time_column(&name, &unit)
}

pub(super) fn csv_name_unit(field: &str) -> (String, String) {
    let f = field.trim();
    let f = f
        .strip_prefix('"')
        .and_then(|r| r.strip_suffix('"'))
        .unwrap_or(f)
        .trim();
    for (open, close) in [('(', ')'), ('[', ']')] {
        if f.ends_with(close) {
            if let Some(i) = f.rfind(open) {
                let unit = &f[i + 1..f.len() - 1];
                return (f[..i].trim().to_string(), unit.trim().to_string());
            }
        }
    }
    (f.to_string(), String::new())
}
