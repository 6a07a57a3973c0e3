//! The decoupled method: excitation series read from files (OpenFAST, TurbSim, CSV) and resampled
//! onto the study's wind sample grid, in SI units.

use super::files::{read_series, SeriesFile};
use crate::error::{InputError, Result};
use crate::program::EXC_THRUST;
use crate::scenario::{HubLoadFrame, HubLoads};
use std::path::{Path, PathBuf};

/// Extensions `read_series` understands.
const SERIES_EXTENSIONS: &[&str] = &["out", "outb", "bts", "hh", "csv", "parquet"];

/// The files a `file` wind model names: the file itself, or every series file of a folder in
/// name order (seed s is the s-th).
pub fn series_files(path: &Path) -> Result<Vec<PathBuf>> {
    let shown = path.display().to_string();
    if path.is_dir() {
        let mut files: Vec<PathBuf> = std::fs::read_dir(path)
            .map_err(|e| InputError::new(&shown, format!("cannot list the folder: {e}")))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.extension()
                    .and_then(|x| x.to_str())
                    .is_some_and(|x| SERIES_EXTENSIONS.contains(&x.to_ascii_lowercase().as_str()))
            })
            .collect();
        files.sort();
        if files.is_empty() {
            return Err(InputError::new(&shown, "the folder has no series file")
                .help(format!("extensions read: {}", SERIES_EXTENSIONS.join(", ")))
                .into());
        }
        Ok(files)
    } else if path.exists() {
        Ok(vec![path.to_path_buf()])
    } else {
        Err(InputError::new(&shown, "no such file or folder")
            .help("paths are relative to the scenario file's folder")
            .into())
    }
}

/// Factor from a file's unit to SI (N m, m/s, rad/s), for the quantities the excitation reads.
pub fn si_factor(unit: &str) -> Option<f64> {
    let u: String = unit
        .chars()
        .filter(|c| !c.is_whitespace() && !matches!(c, '-' | '·' | '*' | '.'))
        .collect::<String>()
        .to_ascii_lowercase();
    match u.as_str() {
        "nm" => Some(1.0),
        "knm" => Some(1e3),
        "mnm" => Some(1e6),
        "n" => Some(1.0),
        "kn" => Some(1e3),
        "mn" => Some(1e6),
        "m/s" | "mps" => Some(1.0),
        "rad/s" => Some(1.0),
        "rpm" => Some(std::f64::consts::PI / 30.0),
        _ => None,
    }
}

/// One channel of a file in SI units at the file's own samples.
fn si_values(file: &SeriesFile, name: &str) -> Result<Vec<f64>> {
    let ch = file.channel(name)?;
    let factor = si_factor(&ch.unit).ok_or_else(|| {
        InputError::new(
            &file.source,
            format!(
                "channel `{}` is in `{}`, which drivelanes cannot convert",
                ch.name, ch.unit
            ),
        )
        .help("torques in N m, kN m or MN m; forces in N, kN or MN; speeds in m/s, rad/s or rpm")
    })?;
    Ok(ch.values.iter().map(|v| factor * v).collect())
}

/// An angle channel in radians: OpenFAST writes its azimuth in degrees.
fn angle_values(file: &SeriesFile, name: &str) -> Result<Vec<f64>> {
    let ch = file.channel(name)?;
    let factor = match ch.unit.trim().to_ascii_lowercase().as_str() {
        "deg" | "degree" | "degrees" => std::f64::consts::PI / 180.0,
        "rad" => 1.0,
        _ => {
            return Err(InputError::new(
                &file.source,
                format!("channel `{}` is in `{}`, not an angle", ch.name, ch.unit),
            )
            .help("the azimuth in deg or rad")
            .into())
        }
    };
    Ok(ch.values.iter().map(|v| factor * v).collect())
}

/// Values at the file's samples, linearly interpolated at t = start + i dt, i < n.
fn resample(
    file: &SeriesFile,
    values: &[f64],
    start_s: f64,
    dt: f64,
    n: usize,
) -> Result<Vec<f64>> {
    let t0 = file.time_s[0];
    let fdt = file.dt_s();
    let last = file.time_s[file.time_s.len() - 1];
    // The last two samples of a lane's grid only guard the interpolation of the final step.
    let need = start_s + n.saturating_sub(2) as f64 * dt;
    // Within one file step of either end the first or last value is held: a file of block means
    // stamped at block centres starts half a block after 0.
    if start_s < t0 - fdt - 1e-9 || need > last + fdt + 1e-9 {
        return Err(InputError::new(
            &file.source,
            format!("the file covers {t0} to {last} s, the run needs {start_s} to {need:.3} s"),
        )
        .help("shorten study.duration_s, move wind.model.start_s, or use a longer file")
        .into());
    }
    Ok((0..n)
        .map(|i| {
            let pos = ((start_s + i as f64 * dt - t0) / fdt).clamp(0.0, (values.len() - 1) as f64);
            let j = (pos.floor() as usize).min(values.len() - 2);
            let u = pos - j as f64;
            values[j] + u * (values[j + 1] - values[j])
        })
        .collect())
}

/// One channel of a file in SI units, linearly interpolated at t = start + i dt, i < n.
fn resampled(file: &SeriesFile, name: &str, start_s: f64, dt: f64, n: usize) -> Result<Vec<f64>> {
    resample(file, &si_values(file, name)?, start_s, dt, n)
}

/// The interleaved excitation (wind, rotor torque, generator torque, hub loads) of one case from
/// its file. Absent channels: the wind is the case's mean speed, the generator torque is left to
/// the controller (0 here).
pub struct FileChannels<'a> {
    /// None when the file's wind drives the aerodynamics instead.
    pub rotor_torque: Option<&'a str>,
    pub generator_torque: Option<&'a str>,
    pub wind: Option<&'a str>,
    pub hub_loads: Option<&'a HubLoads>,
    pub start_s: f64,
}

impl<'a> FileChannels<'a> {
    /// The channels a `file` wind model reads; None for every other wind model. The third
    /// excitation channel is the generator torque demand, or the speed to follow when the
    /// generator tracks one.
    pub fn of(model: &'a crate::scenario::WindModel) -> Option<Self> {
        let crate::scenario::WindModel::File {
            drive,
            rotor_torque_channel,
            generator_torque_channel,
            wind_channel,
            start_s,
            generator_speed_channel,
            hub_loads,
            ..
        } = model
        else {
            return None;
        };
        Some(FileChannels {
            rotor_torque: (*drive == crate::scenario::FileDrive::Torque)
                .then_some(rotor_torque_channel.as_str()),
            generator_torque: generator_torque_channel
                .as_deref()
                .or(generator_speed_channel.as_deref()),
            wind: wind_channel.as_deref(),
            hub_loads: hub_loads.as_ref(),
            start_s: *start_s,
        })
    }
}

/// A pair of components (y, z) in OpenFAST's nonrotating shaft frame at the file's samples. The
/// rotating frame `a` is the nonrotating `s` turned about the shaft by the azimuth less
/// AzimB1Up: ElastoDyn writes Azimuth as its generator-azimuth DOF + AzimB1Up + 90 deg and turns
/// its azimuth frame by that DOF + 90 deg, so y_s = y_a cos(psi) - z_a sin(psi) and
/// z_s = y_a sin(psi) + z_a cos(psi). Turned at the file's samples, before resampling: the
/// azimuth wraps at 360 deg and must not be interpolated across the wrap.
fn nonrotating_pair(file: &SeriesFile, names: &[String; 2], h: &HubLoads) -> Result<[Vec<f64>; 2]> {
    let (y, z) = (si_values(file, &names[0])?, si_values(file, &names[1])?);
    if h.frame == HubLoadFrame::Nonrotating {
        return Ok([y, z]);
    }
    let psi = azimuth_values(file, h)?;
    let offset = h.azimuth_offset_deg.to_radians();
    let (mut ys, mut zs) = (vec![0.0; y.len()], vec![0.0; y.len()]);
    for i in 0..y.len() {
        let (sn, cs) = (psi[i] - offset).sin_cos();
        ys[i] = y[i] * cs - z[i] * sn;
        zs[i] = y[i] * sn + z[i] * cs;
    }
    Ok([ys, zs])
}

/// The rotor's azimuth at the file's samples, radians: its own channel, or its speed integrated
/// by the trapezoidal rule from the initial azimuth (the file's speed is printed at its output
/// steps, so between them it is taken as linear).
fn azimuth_values(file: &SeriesFile, h: &HubLoads) -> Result<Vec<f64>> {
    if let Some(azimuth) = &h.azimuth_channel {
        return angle_values(file, azimuth);
    }
    let speed = h
        .rotor_speed_channel
        .as_deref()
        .expect("validation requires an azimuth or a speed channel for rotating hub loads");
    let omega = si_values(file, speed)?;
    let mut psi = Vec::with_capacity(omega.len());
    let mut angle = h.initial_azimuth_deg.to_radians();
    psi.push(angle);
    for i in 1..omega.len() {
        let dt = file.time_s[i] - file.time_s[i - 1];
        angle += 0.5 * (omega[i - 1] + omega[i]) * dt;
        psi.push(angle);
    }
    Ok(psi)
}

/// The hub loads of one file in the excitation's slots EXC_THRUST.. (0 where not given).
fn hub_load_series(
    file: &SeriesFile,
    h: &HubLoads,
    start_s: f64,
    dt: f64,
    n: usize,
) -> Result<[Vec<f64>; 5]> {
    let mut out: [Vec<f64>; 5] = std::array::from_fn(|_| vec![0.0; n]);
    if let Some(c) = &h.thrust_channel {
        out[0] = resampled(file, c, start_s, dt, n)?;
    }
    for (names, first) in [(&h.shear_channels, 1), (&h.moment_channels, 3)] {
        if let Some(names) = names {
            let [y, z] = nonrotating_pair(file, names, h)?;
            out[first] = resample(file, &y, start_s, dt, n)?;
            out[first + 1] = resample(file, &z, start_s, dt, n)?;
        }
    }
    Ok(out)
}

/// What a study reads as hub loads from `path`, in words for `check`: each channel with its
/// unit, the frame and the point.
pub fn describe_hub_loads(path: &Path, h: &HubLoads) -> Result<String> {
    let file = read_series(path)?;
    let unit =
        |name: &str| -> Result<String> { Ok(format!("{name} [{}]", file.channel(name)?.unit)) };
    let mut parts = vec![];
    if let Some(c) = &h.thrust_channel {
        parts.push(format!("thrust {}", unit(c)?));
    }
    for (what, names) in [
        ("shear", &h.shear_channels),
        ("moments", &h.moment_channels),
    ] {
        if let Some([y, z]) = names {
            parts.push(format!("{what} y {}, z {}", unit(y)?, unit(z)?));
        }
    }
    let frame = match (&h.frame, &h.azimuth_channel, &h.rotor_speed_channel) {
        (HubLoadFrame::Rotating, Some(a), _) => format!(
            "rotating, turned into the shaft's fixed frame by {} less {} deg",
            unit(a)?,
            h.azimuth_offset_deg
        ),
        (HubLoadFrame::Rotating, None, Some(w)) => format!(
            "rotating, turned into the shaft's fixed frame by the azimuth integrated from {} \
             deg at the first sample with {} less {} deg",
            h.initial_azimuth_deg,
            unit(w)?,
            h.azimuth_offset_deg
        ),
        _ => "in the shaft's fixed frame".into(),
    };
    let weight = if h.shear_channels.is_some() {
        "; the file carries the rotor's weight, the model weighs the shaft only"
    } else if h.moment_channels.is_some() {
        "; the file carries the rotor's weight in its moments but gives no shear force, so the \
         bearings see the weight's couple, not its net force"
    } else {
        ""
    };
    Ok(format!(
        "hub loads from {}: {} ({frame}, converted to N and N m), at {} m downwind of the hub{weight}",
        file.source,
        parts.join("; "),
        h.point_m
    ))
}

/// `per` values per sample: the program's `LaneProgram::excitation_channels()`, whose hub-load
/// slots these channels fill.
pub fn excitation_from_file(
    path: &Path,
    channels: &FileChannels,
    mean_wind: f64,
    dt: f64,
    n: usize,
    per: usize,
) -> Result<Vec<f64>> {
    let file = read_series(path)?;
    let torque = match channels.rotor_torque {
        Some(c) => resampled(&file, c, channels.start_s, dt, n)?,
        None => vec![0.0; n],
    };
    let gen = match channels.generator_torque {
        Some(c) => resampled(&file, c, channels.start_s, dt, n)?,
        None => vec![0.0; n],
    };
    let wind = match channels.wind {
        Some(c) => resampled(&file, c, channels.start_s, dt, n)?,
        None => vec![mean_wind; n],
    };
    let hub = match channels.hub_loads {
        Some(h) => Some(hub_load_series(&file, h, channels.start_s, dt, n)?),
        None => None,
    };
    let mut out = vec![0.0; n * per];
    for (i, e) in out.chunks_mut(per).enumerate() {
        e[0] = wind[i];
        e[1] = torque[i];
        e[2] = gen[i];
        if let Some(hub) = &hub {
            for (j, series) in hub.iter().enumerate() {
                e[EXC_THRUST as usize + j] = series[i];
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_convert_to_si() {
        assert_eq!(si_factor("kN-m"), Some(1e3));
        assert_eq!(si_factor("N-m"), Some(1.0));
        assert_eq!(si_factor("N m"), Some(1.0));
        assert_eq!(si_factor("kN·m"), Some(1e3));
        assert!((si_factor("rpm").unwrap() - 0.10471975511965977).abs() < 1e-15);
        assert_eq!(si_factor("deg"), None);
    }
}

#[cfg(test)]
mod parquet_tests {
    use crate::excitation::files::read_series;
    use crate::output::writer::{Column, Kind, TableWriter};

    #[test]
    fn wide_parquet_reads_with_units_from_suffixes() {
        let dir =
            std::env::temp_dir().join(format!("drivelanes-parquet-in-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let t: Vec<f64> = (0..50).map(|i| i as f64 * 0.02).collect();
        let q: Vec<f64> = t.iter().map(|x| 3.0e6 + 1e5 * x).collect();
        let mut w = TableWriter::create(
            &dir.join("loads.parquet"),
            "loads",
            &[("time_s", Kind::F64), ("rotor_torque_nm", Kind::F64)],
            &[],
        )
        .unwrap();
        w.write(&[Column::F64(t.clone()), Column::F64(q.clone())])
            .unwrap();
        let path = w.finish().unwrap();
        let s = read_series(&path).unwrap();
        assert_eq!(s.time_s, t);
        let ch = s.channel("rotor_torque_nm").unwrap();
        assert_eq!((ch.unit.as_str(), ch.values.clone()), ("N m", q));
        assert!((s.dt_s() - 0.02).abs() < 1e-12);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
