//! The OpenFAST export of series cases: `series/<case_id>.out` in OpenFAST's text format, the
//! channels OpenFAST has under its own names and units, for users' existing post-processing.

use crate::error::{Error, Result};
use crate::model::ChannelInfo;
use crate::reduce::LaneResult;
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
    crate::excitation::files::write_openfast_out(
        &dir.join(format!("{case_id}.out")),
        description,
        &time,
        &refs,
    )
}
