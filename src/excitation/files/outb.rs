//! OpenFAST binary output, `.outb`, FileID 1 to 4: packed int16 or int32 channels with their
//! scales and offsets, or float64, and time either packed or from a start and an increment.

use super::binary::{count, exact_size, f32s, f64s, i16s, i32s, labels, Cursor};
use super::series::{bare_unit, check_time, FileChannel, SeriesFile};
use crate::error::{Error, InputError, Result};

/// What an .outb header says, kept for the tests.
#[cfg_attr(not(test), allow(dead_code))]
#[derive(Debug, Clone, PartialEq)]
pub(super) struct OutbHeader {
    file_id: i16,
    name_len: usize,
    /// Without time.
    n_channels: usize,
    nt: usize,
    /// TimeScl, TimeOff for FileID 1; TimeOut1, TimeIncr otherwise.
    time_info: [f64; 2],
    description: String,
    /// With time first.
    names: Vec<String>,
    units: Vec<String>,
    header_bytes: usize,
    data_bytes: usize,
}

pub(super) fn parse_outb(src: &str, bytes: &[u8]) -> Result<(OutbHeader, SeriesFile)> {
    let fail = |m: String| -> Error { InputError::new(src, m).into() };
    let mut c = Cursor { src, bytes, pos: 0 };
    let file_id = c.i16("the FileID")?;
    if !(1..=4).contains(&file_id) {
        return Err(fail(format!(
            "the FileID is {file_id}, but OpenFAST binary output has 1, 2, 3 or 4: the file is \
             not an .outb file, or it is corrupt"
        )));
    }
    let name_len = if file_id == 4 {
        let n = c.i16("the channel-name length")?;
        count(src, n.into(), "the channel-name length", 1)?
    } else {
        10
    };
    let n_channels = count(
        src,
        c.i32("the channel count")?,
        "the channel count NumOutChans",
        1,
    )?;
    let nt = count(
        src,
        c.i32("the number of time steps")?,
        "the number of time steps NT",
        2,
    )?;
    let time_info = [c.f64("the time scaling")?, c.f64("the time scaling")?];
    let (scl, off): (Vec<f64>, Vec<f64>) = if file_id == 3 {
        (Vec::new(), Vec::new())
    } else {
        let s = c.array(n_channels, 4, "the channel scales ColScl")?;
        let o = c.array(n_channels, 4, "the channel offsets ColOff")?;
        (
            f32s(s).map(f64::from).collect(),
            f32s(o).map(f64::from).collect(),
        )
    };
    let desc_len = count(
        src,
        c.i32("the description length")?,
        "the description length",
        0,
    )?;
    let description = String::from_utf8_lossy(c.take(desc_len, "the description")?)
        .trim()
        .to_string();
    let names = c.array(n_channels + 1, name_len, "the channel names")?;
    let names = labels(src, names, name_len, "channel name")?;
    let units = c.array(n_channels + 1, name_len, "the channel units")?;
    let units: Vec<String> = labels(src, units, name_len, "unit")?
        .iter()
        .map(|u| bare_unit(u))
        .collect();
    let packed_time = if file_id == 1 {
        Some(c.array(nt, 4, "the packed times")?)
    } else {
        None
    };
    let width = if file_id == 3 { 8 } else { 2 };
    let header_bytes = c.pos;
    let kind = if file_id == 3 { "float64" } else { "int16" };
    exact_size(
        src,
        nt.checked_mul(n_channels)
            .and_then(|v| v.checked_mul(width)),
        c.left(),
        &format!("the header's {nt} time steps × {n_channels} channels of {kind}"),
    )?;
    let data = c.take(c.left(), "the data")?;

    let time: Vec<f64> = match packed_time {
        Some(p) => {
            let [scale, offset] = time_info;
            if !(scale.is_finite() && scale != 0.0 && offset.is_finite()) {
                return Err(fail(format!(
                    "the time scale {scale} and offset {offset} cannot unpack times: the header \
                     is corrupt"
                )));
            }
            i32s(p).map(|v| (f64::from(v) - offset) / scale).collect()
        }
        None => {
            let [t0, dt] = time_info;
            if !(t0.is_finite() && dt.is_finite() && dt > 0.0) {
                return Err(fail(format!(
                    "the first time {t0} s and time step {dt} s are not usable: the header is \
                     corrupt"
                )));
            }
            (0..nt).map(|k| t0 + k as f64 * dt).collect()
        }
    };

    let mut values: Vec<Vec<f64>> = (0..n_channels).map(|_| Vec::with_capacity(nt)).collect();
    if file_id == 3 {
        for (i, v) in f64s(data).enumerate() {
            if !v.is_finite() {
                return Err(fail(format!(
                    "channel {} holds {v} at time step {}: drivelanes needs finite values",
                    names[1 + i % n_channels],
                    i / n_channels + 1
                )));
            }
            values[i % n_channels].push(v);
        }
    } else {
        for (j, (s, o)) in scl.iter().zip(&off).enumerate() {
            // OpenFAST scales each channel's range onto the int16 range and writes a scale of 1
            // for a constant channel, so a scale that is NaN (openfast_toolbox reads that as
            // "constant, zero") comes from a channel that was not finite: refused rather than
            // read as zeros that would drive the model.
            if !(s.is_finite() && *s != 0.0 && o.is_finite()) {
                return Err(fail(format!(
                    "channel {} has scale {s} and offset {o}, which cannot unpack its values: \
                     OpenFAST wrote it from non-finite values, or the header is corrupt",
                    names[1 + j]
                )));
            }
        }
        for (i, p) in i16s(data).enumerate() {
            let j = i % n_channels;
            values[j].push((f64::from(p) - off[j]) / scl[j]);
        }
    }
    check_time(src, &time, &[])?;
    let channels = values
        .into_iter()
        .zip(names.iter().zip(&units).skip(1))
        .map(|(values, (name, unit))| FileChannel {
            name: name.clone(),
            unit: unit.clone(),
            values,
        })
        .collect();
    let header = OutbHeader {
        file_id,
        name_len,
        n_channels,
        nt,
        time_info,
        description,
        names,
        units,
        header_bytes,
        data_bytes: data.len(),
    };
    Ok((
        header,
        SeriesFile {
            source: src.to_string(),
            time_s: time,
            channels,
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::super::read_series;
    use super::super::test_support::*;
    use super::*;

    #[test]
    fn fastoutbin_binary_header_and_values() {
        let path = fixture("FASTOutBin.outb");
        let bytes = std::fs::read(&path).unwrap();
        // The header read by hand: FileID 2 (int16, no packed time, 10-character names),
        // NumOutChans 10, NT 201, TimeOut1 0, TimeIncr 0.005, LenDesc 328 at byte 106.
        assert_eq!(i16::from_le_bytes([bytes[0], bytes[1]]), 2);
        assert_eq!(i32_at(&bytes, 2), 10);
        assert_eq!(i32_at(&bytes, 6), 201);
        assert_eq!(i32_at(&bytes, 26 + 80), 328);
        // FileID, counts, time, scales and offsets, LenDesc, description, names and units of
        // 11 × 10 characters, 201 × 10 int16: the whole file, nothing left over.
        assert_eq!(
            2 + 4 + 4 + 16 + 8 * 10 + 4 + 328 + 2 * 11 * 10 + 201 * 10 * 2,
            bytes.len()
        );

        let (h, s) = parse_outb(&path.display().to_string(), &bytes).unwrap();
        assert_eq!(
            (h.file_id, h.name_len, h.n_channels, h.nt),
            (2, 10, 10, 201)
        );
        assert_eq!(h.time_info, [0.0, 0.005]);
        assert_eq!(h.header_bytes + h.data_bytes, bytes.len());
        assert_eq!(h.data_bytes, 201 * 10 * 2);
        assert!(h
            .description
            .starts_with("Predictions were generated on 18-Oct-2018"));
        let names: Vec<&str> = h.names.iter().map(String::as_str).collect();
        assert_eq!(
            names,
            [
                "Time",
                "Wind1VelX",
                "Wind1VelY",
                "Wind1VelZ",
                "RotSpeed",
                "BldPitch1",
                "RtTSR",
                "RtAeroCp",
                "RtAeroCt",
                "RtSkew",
                "GenPwr"
            ]
        );
        let units: Vec<&str> = h.units.iter().map(String::as_str).collect();
        assert_eq!(
            units,
            ["s", "m/s", "m/s", "m/s", "rpm", "deg", "-", "-", "-", "deg", "kW"]
        );

        let read = read_series(&path).unwrap();
        assert_eq!(read, s);
        assert_eq!(s.time_s.len(), 201);
        assert_eq!(s.channels.len(), 10);
        // TimeOut1 + k·TimeIncr: the mean step carries only f64 rounding.
        assert!(rel(s.dt_s(), 0.005) < 1e-12);
        assert!(rel(s.time_s[200], 1.0) < 1e-12);
        // Expected values decoded independently (a separate script, (int16 − ColOff)/ColScl in
        // f64 from the file's float32 constants). Same arithmetic, so 1e-12 covers only the
        // order of operations.
        let wind = s.channel("Wind1VelX").unwrap();
        assert!(rel(wind.values[0], 7.2114907791960094) < 1e-12);
        assert!(rel(wind.values[1], 7.2029390065217616) < 1e-12);
        assert!(rel(wind.values[200], 6.46398541585656) < 1e-12);
        let rot = s.channel("rotspeed").unwrap();
        assert!(rel(rot.values[0], 34.24999974183974) < 1e-12);
        let power = s.channel("GenPwr").unwrap();
        assert_eq!(power.unit, "kW");
        assert!(rel(power.values[200], 40.57663190807828) < 1e-12);
        // The SWiFT rotor near 34.25 rpm throughout, so the mean sits there; 1e-3 rpm is above
        // the int16 quantisation of this channel (range/65535 ≈ 1e-6 rpm) by far.
        let mean = rot.values.iter().sum::<f64>() / 201.0;
        assert!((mean - 34.24040729770144).abs() < 1e-3, "mean {mean}");
    }
}
