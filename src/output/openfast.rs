//! The OpenFAST export of series cases: `series/<case_id>.out` in OpenFAST's text format, the
//! channels OpenFAST has under its own names and units, for users' existing post-processing,
//! and the writer of OpenFAST text files itself.

use crate::error::{Error, Result};
use crate::excitation::files::time_problem;
use crate::model::ChannelInfo;
use crate::reduce::LaneResult;
use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufWriter, Write as _};
use std::path::Path;

/// OpenFAST's names and units for the drivelanes channels it has (reference 4.4), with the
/// factor from SI; every other channel keeps its own name, in SI.
pub const OPENFAST_NAMES: &[(&str, &str, &str, f64)] = &[
    ("aero_torque_nm", "RtAeroMxh", "N-m", 1.0),
    ("generator_torque_nm", "GenTq", "kN-m", 1e-3),
    ("rotor_speed_rpm", "RotSpeed", "rpm", 1.0),
    ("generator_speed_rpm", "GenSpeed", "rpm", 1.0),
    (
        "pitch_angle_rad",
        "BldPitch1",
        "deg",
        180.0 / std::f64::consts::PI,
    ),
    ("wind_speed_mps", "Wind1VelX", "m/s", 1.0),
    ("lss_torque_nm", "LSShftTq", "kN-m", 1e-3),
    ("generator_power_w", "GenPwr", "kW", 1e-3),
];

/// How a run decimates and which of its channels a series keeps (all when `keep` is empty).
pub struct SeriesSampling<'a> {
    pub series_every: u32,
    pub time_step_s: f64,
    pub keep: &'a [String],
}

/// Writes one series case as OpenFAST text, `out/series/<case_id>.out`, time from 0 at the first
/// block; `description` is the file's second line. A case without series writes nothing.
pub fn write_openfast_series(
    out: &Path,
    case_id: &str,
    description: &str,
    channels: &[ChannelInfo],
    r: &LaneResult,
    sampling: &SeriesSampling,
) -> Result<()> {
    let Some(first) = r.series_first_block else {
        return Ok(());
    };
    let dir = out.join("series");
    std::fs::create_dir_all(&dir).map_err(|e| Error::output(&dir, e))?;
    let nc = channels.len();
    let every = sampling.series_every as f64;
    let dt = sampling.time_step_s;
    let keep = sampling.keep;
    let t0 = (first as f64 * every + 0.5 * (every - 1.0)) * dt;
    let time: Vec<f64> = (0..r.series.len() / nc)
        .map(|b| t0 + b as f64 * every * dt)
        .collect();
    let mut cols: Vec<(String, String, Vec<f64>)> = Vec::new();
    for (c, ch) in channels.iter().enumerate() {
        if !keep.is_empty() && !keep.contains(&ch.name) {
            continue;
        }
        let (name, unit, k) = match OPENFAST_NAMES.iter().find(|m| m.0 == ch.name) {
            Some(&(_, n, u, k)) => (n.to_string(), u.to_string(), k),
            None => (ch.name.clone(), ch.unit.replace(' ', "-"), 1.0),
        };
        cols.push((name, unit, r.series.chunks(nc).map(|b| b[c] * k).collect()));
    }
    let refs: Vec<(&str, &str, &[f64])> = cols
        .iter()
        .map(|(n, u, v)| (n.as_str(), u.as_str(), v.as_slice()))
        .collect();
    write_openfast_out(
        &dir.join(format!("{case_id}.out")),
        description,
        &time,
        &refs,
    )
}

// ---------------------------------------------------------------------------------------------
// Writing OpenFAST text files

/// Fortran ES layout, ` 1.2345678901E+03`: OpenFAST's own, which every .out reader expects; the
/// leading blank keeps columns aligned when signs differ.
fn push_es(out: &mut String, x: f64, decimals: usize) {
    let start = out.len();
    if !x.is_sign_negative() {
        out.push(' ');
    }
    let _ = write!(out, "{x:.decimals$E}");
    // Rust writes `1.5E3`; Fortran writes a signed exponent of at least two digits.
    let Some(e) = out[start..].rfind('E').map(|i| start + i) else {
        return;
    };
    let Ok(exp) = out[e + 1..].parse::<i32>() else {
        return;
    };
    out.truncate(e + 1);
    let sign = if exp < 0 { '-' } else { '+' };
    let _ = write!(out, "{sign}{:02}", exp.unsigned_abs());
}

/// Writes an OpenFAST-style text .out file: a blank line, a "Predictions were generated ..."
/// line, a blank, `description`, a blank, the tab-separated names from `Time`, the units in
/// parentheses from `(s)`, then one row per time. Channels are `(name, unit, values)`.
///
/// Only what `read_series` accepts back is written (uniform time, finite values, names without
/// white space), so a refused series fails here, before a run's results are in an unreadable file.
/// The file appears under its name only once complete: it is written to `path.partial` first.
pub fn write_openfast_out(
    path: &Path,
    description: &str,
    time_s: &[f64],
    channels: &[(&str, &str, &[f64])],
) -> Result<()> {
    let bad = |m: String| Error::output(path, m);
    if let Some((k, m)) = time_problem(time_s) {
        return Err(bad(format!("{m} (at sample {k})")));
    }
    if description.contains(['\n', '\r']) {
        return Err(bad("the description must be a single line".into()));
    }
    for (name, unit, values) in channels {
        if name.is_empty() || name.contains(char::is_whitespace) {
            return Err(bad(format!(
                "the channel name `{name}` is empty or holds white space, which splits it when \
                 read back"
            )));
        }
        if name.eq_ignore_ascii_case("time") {
            return Err(bad(
                "a channel is named `Time`; time is written from the time series".into(),
            ));
        }
        if unit.contains(['\t', '\n', '\r', '(', ')']) {
            return Err(bad(format!(
                "the unit `{unit}` of {name} holds a tab, line end or parenthesis"
            )));
        }
        if values.len() != time_s.len() {
            return Err(bad(format!(
                "channel {name} has {} values for {} times",
                values.len(),
                time_s.len()
            )));
        }
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            return Err(bad(format!(
                "channel {name} is {} at t = {} s; only finite values are written",
                values[k], time_s[k]
            )));
        }
    }
    let Some(file_name) = path.file_name() else {
        return Err(bad("the path has no file name".into()));
    };
    let mut partial_name = file_name.to_os_string();
    partial_name.push(".partial");
    let partial = path.with_file_name(partial_name);
    let written = write_out_body(&partial, description, time_s, channels)
        .and_then(|()| std::fs::rename(&partial, path).map_err(|e| Error::output(path, e)));
    if written.is_err() {
        let _ = std::fs::remove_file(&partial);
    }
    written
}

fn write_out_body(
    partial: &Path,
    description: &str,
    time_s: &[f64],
    channels: &[(&str, &str, &[f64])],
) -> Result<()> {
    let io = |e: std::io::Error| Error::output(partial, e);
    let mut w = BufWriter::new(File::create(partial).map_err(io)?);
    let mut line = String::new();
    line.push('\n');
    let _ = writeln!(
        line,
        "Predictions were generated using drivelanes {}",
        env!("CARGO_PKG_VERSION")
    );
    line.push('\n');
    line.push_str(description);
    line.push_str("\n\nTime");
    for (name, _, _) in channels {
        line.push('\t');
        line.push_str(name);
    }
    line.push_str("\n(s)");
    for (_, unit, _) in channels {
        let _ = write!(line, "\t({unit})");
    }
    line.push('\n');
    w.write_all(line.as_bytes()).map_err(io)?;
    for (k, t) in time_s.iter().enumerate() {
        line.clear();
        // Sixteen digits for time: with eleven, t = 3600 s carries 1e-7 s of rounding, which
        // at a 1 ms step breaks the 1e-6 uniformity the reader demands.
        push_es(&mut line, *t, 15);
        for (_, _, values) in channels {
            line.push('\t');
            // Eleven significant digits: 5e-11 relative, far below any load's uncertainty.
            push_es(&mut line, values[k], 10);
        }
        line.push('\n');
        w.write_all(line.as_bytes()).map_err(io)?;
    }
    let file = w.into_inner().map_err(|e| io(e.into_error()))?;
    // On disk before the rename, so a crash cannot leave a complete-looking empty file.
    file.sync_all().map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::excitation::files::read_series;
    use crate::excitation::files::test_support::{rel, scratch};

    #[test]
    fn written_out_file_reads_back() {
        let dir = scratch("roundtrip");
        let path = dir.join("result.out");
        // Start far from zero with a small step: the time digits must keep the step uniform.
        let time: Vec<f64> = (0..400).map(|k| 3600.0 + k as f64 * 0.001).collect();
        let torque: Vec<f64> = time
            .iter()
            .map(|t| 4.2e6 * (1.0 + 0.1 * (7.0 * t).sin()))
            .collect();
        let speed: Vec<f64> = time.iter().map(|t| -1173.7 + 1e-3 * t.cos()).collect();
        let tiny: Vec<f64> = time.iter().map(|t| 3.3e-9 * (t * 13.0).sin()).collect();
        let zero = vec![0.0; time.len()];
        let chans: [(&str, &str, &[f64]); 4] = [
            ("RtAeroMxh", "N-m", &torque),
            ("GenSpeed", "rpm", &speed),
            ("Tiny", "kN m", &tiny),
            ("Zero", "-", &zero),
        ];
        write_openfast_out(&path, "drivelanes round trip", &time, &chans).unwrap();
        assert!(!dir.join("result.out.partial").exists());

        let text = std::fs::read_to_string(&path).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "");
        assert!(
            lines[1].starts_with("Predictions were generated")
                && lines[1].contains("using drivelanes")
        );
        assert_eq!(
            (lines[2], lines[3], lines[4]),
            ("", "drivelanes round trip", "")
        );
        assert_eq!(lines[5], "Time\tRtAeroMxh\tGenSpeed\tTiny\tZero");
        assert_eq!(lines[6], "(s)\t(N-m)\t(rpm)\t(kN m)\t(-)");
        assert!(
            lines[7].starts_with(" 3.600000000000000E+03\t "),
            "{}",
            lines[7]
        );

        let s = read_series(&path).unwrap();
        assert_eq!(s.time_s.len(), 400);
        // The brief's bound; eleven significant digits give 5e-11 relative.
        for (t, r) in time.iter().zip(&s.time_s) {
            assert!(rel(*r, *t) < 1e-9);
        }
        for (name, unit, values) in chans {
            let c = s.channel(name).unwrap();
            assert_eq!(c.unit, unit);
            for (v, r) in values.iter().zip(&c.values) {
                assert!(
                    *v == 0.0 && *r == 0.0 || rel(*r, *v) < 1e-9,
                    "{name}: {v} read as {r}"
                );
            }
        }
        assert!(rel(s.dt_s(), 0.001) < 1e-9);
    }

    #[test]
    fn writer_refuses_what_the_reader_would_refuse() {
        let dir = scratch("refuse");
        let path = dir.join("bad.out");
        let time = [0.0, 0.1, 0.2];
        let e = |chans: &[(&str, &str, &[f64])], time: &[f64]| {
            write_openfast_out(&path, "x", time, chans)
                .unwrap_err()
                .to_string()
        };
        assert!(e(&[("A", "-", &[1.0, 2.0][..])], &time).contains("2 values for 3 times"));
        assert!(e(&[("A B", "-", &[1.0; 3][..])], &time).contains("white space"));
        assert!(e(&[("A", "-", &[1.0, f64::NAN, 3.0][..])], &time).contains("NaN at t = 0.1 s"));
        assert!(e(&[("A", "-", &[1.0; 3][..])], &[0.0, 0.1, 0.3]).contains("not uniform"));
        assert!(!path.exists() && !dir.join("bad.out.partial").exists());
    }
}
