//! TurbSim full-field binary, `.bts`: the grid header, then int16 u, v, w per point and time
//! step; drivelanes keeps the hub point as channels `u`, `v`, `w`.

use super::binary::{count, exact_size, Cursor};
use super::series::{check_time, FileChannel, SeriesFile};
use crate::error::{Error, InputError, Result};

/// What a .bts header says, kept for the tests.
#[cfg_attr(not(test), allow(dead_code))]
#[derive(Debug, Clone, PartialEq)]
pub(super) struct BtsHeader {
    id: i16,
    nz: usize,
    ny: usize,
    n_tower: usize,
    nt: usize,
    dz: f64,
    dy: f64,
    dt: f64,
    u_hub: f64,
    z_hub: f64,
    z_bottom: f64,
    slope: [f64; 3],
    offset: [f64; 3],
    description: String,
    /// The grid point read as the hub point: (row in z, column in y).
    hub: (usize, usize),
}

/// TurbSim stores the user's decimal inputs (dt = 0.05) as float32; the shortest decimal that
/// round-trips the float32 recovers them, where widening would give 0.05000000074505806 and
/// times that drift from k·dt.
fn decimal(x: f32) -> f64 {
    x.to_string().parse().unwrap_or(f64::from(x))
}

fn nearest_index(n: usize, dist: impl Fn(usize) -> f64) -> usize {
    (0..n)
        .min_by(|&a, &b| dist(a).total_cmp(&dist(b)))
        .unwrap_or(0)
}

pub(super) fn parse_bts(src: &str, bytes: &[u8]) -> Result<(BtsHeader, SeriesFile)> {
    let fail = |m: String| -> Error { InputError::new(src, m).into() };
    let mut c = Cursor { src, bytes, pos: 0 };
    let id = c.i16("the file ID")?;
    if id != 7 && id != 8 {
        return Err(fail(format!(
            "the file ID is {id}, but TurbSim full-field files have 7 (non-periodic) or 8 \
             (periodic): the file is not a .bts file, or it is corrupt"
        )));
    }
    let nz = count(
        src,
        c.i32("NumGrid_Z")?,
        "the grid points in z NumGrid_Z",
        1,
    )?;
    let ny = count(
        src,
        c.i32("NumGrid_Y")?,
        "the grid points in y NumGrid_Y",
        1,
    )?;
    let n_tower = count(src, c.i32("the tower point count")?, "the tower points", 0)?;
    let nt = count(src, c.i32("the time-step count")?, "the time steps", 2)?;
    let dz = decimal(c.f32("dz")?);
    let dy = decimal(c.f32("dy")?);
    let dt = decimal(c.f32("dt")?);
    let u_hub = decimal(c.f32("U_hub")?);
    let z_hub = decimal(c.f32("the hub height")?);
    let z_bottom = decimal(c.f32("the grid bottom")?);
    let mut slope = [0.0; 3];
    let mut offset = [0.0; 3];
    for (s, o) in slope.iter_mut().zip(offset.iter_mut()) {
        *s = f64::from(c.f32("the velocity scales")?);
        *o = f64::from(c.f32("the velocity offsets")?);
    }
    let spacing_ok = |d: f64, n: usize| d.is_finite() && (d > 0.0 || (n == 1 && d >= 0.0));
    if !(dt.is_finite() && dt > 0.0) {
        return Err(fail(format!(
            "the time step is {dt} s: the header is corrupt"
        )));
    }
    if !spacing_ok(dz, nz) || !spacing_ok(dy, ny) {
        return Err(fail(format!(
            "the grid spacing is dz = {dz} m, dy = {dy} m: the header is corrupt"
        )));
    }
    if !(u_hub.is_finite() && z_hub.is_finite() && z_bottom.is_finite()) {
        return Err(fail(format!(
            "U_hub = {u_hub} m/s, hub height {z_hub} m, grid bottom {z_bottom} m: the header is \
             corrupt"
        )));
    }
    if let Some(k) =
        (0..3).find(|&k| !(slope[k].is_finite() && slope[k] != 0.0 && offset[k].is_finite()))
    {
        return Err(fail(format!(
            "the scale {} and offset {} of velocity component {} cannot unpack values: the \
             header is corrupt",
            slope[k],
            offset[k],
            ["u", "v", "w"][k]
        )));
    }
    let desc_len = count(
        src,
        c.i32("the description length")?,
        "the description length",
        0,
    )?;
    let description = String::from_utf8_lossy(c.take(desc_len, "the description")?)
        .trim()
        .to_string();
    let per_step = nz
        .checked_mul(ny)
        .and_then(|g| g.checked_add(n_tower))
        .and_then(|p| p.checked_mul(3));
    exact_size(
        src,
        per_step
            .and_then(|p| p.checked_mul(nt))
            .and_then(|v| v.checked_mul(2)),
        c.left(),
        &format!(
            "the header's {nt} time steps × ({nz} × {ny} grid + {n_tower} tower points) × 3 \
             components of int16"
        ),
    )?;
    // exact_size has just checked that this product fits.
    let per_step = per_step.unwrap_or(0);
    let iz = nearest_index(nz, |i| (z_bottom + i as f64 * dz - z_hub).abs());
    let y_mid = (ny - 1) as f64 * dy / 2.0;
    let iy = nearest_index(ny, |j| (j as f64 * dy - y_mid).abs());
    let data = &bytes[c.pos..];
    // Per step the grid comes first, component fastest, then y, then z.
    let point = 3 * (iy + ny * iz);
    let mut uvw: [Vec<f64>; 3] = std::array::from_fn(|_| Vec::with_capacity(nt));
    for k in 0..nt {
        let at = 2 * (k * per_step + point);
        for (comp, series) in uvw.iter_mut().enumerate() {
            let b = at + 2 * comp;
            let raw = i16::from_le_bytes([data[b], data[b + 1]]);
            series.push((f64::from(raw) - offset[comp]) / slope[comp]);
        }
    }
    let time: Vec<f64> = (0..nt).map(|k| k as f64 * dt).collect();
    check_time(src, &time, &[])?;
    let channels = ["u", "v", "w"]
        .into_iter()
        .zip(uvw)
        .map(|(name, values)| FileChannel {
            name: name.into(),
            unit: "m/s".into(),
            values,
        })
        .collect();
    let header = BtsHeader {
        id,
        nz,
        ny,
        n_tower,
        nt,
        dz,
        dy,
        dt,
        u_hub,
        z_hub,
        z_bottom,
        slope,
        offset,
        description,
        hub: (iz, iy),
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
    fn turbsim_bts_header_and_hub_point() {
        let path = fixture("TurbSim_FAST.bts");
        let bytes = std::fs::read(&path).unwrap();
        // By hand: ID 8 (periodic), NumGrid_Z 3, NumGrid_Y 3, no tower points, 100 steps.
        assert_eq!(i16::from_le_bytes([bytes[0], bytes[1]]), 8);
        assert_eq!([2, 6, 10, 14].map(|at| i32_at(&bytes, at)), [3, 3, 0, 100]);
        // ID, four counts, twelve float32, nChar, 102 characters, 100 × 27 int16.
        assert_eq!(2 + 16 + 48 + 4 + 102 + 100 * 27 * 2, bytes.len());

        let (h, s) = parse_bts(&path.display().to_string(), &bytes).unwrap();
        assert_eq!((h.id, h.nz, h.ny, h.n_tower, h.nt), (8, 3, 3, 0, 100));
        // The header's float32 decimals recovered exactly (see `decimal`).
        assert_eq!((h.dz, h.dy, h.dt), (75.0, 75.0, 0.05));
        assert_eq!((h.u_hub, h.z_hub, h.z_bottom), (8.0, 90.0, 15.0));
        assert!(h
            .description
            .starts_with("This full-field file was generated by TurbSim"));
        // Rows at z = 15, 90, 165 m and columns at y = −75, 0, 75 m: the middle point is the hub.
        assert_eq!(h.hub, (1, 1));

        assert_eq!(read_series(&path).unwrap(), s);
        assert_eq!(s.time_s.len(), 100);
        assert!(rel(s.dt_s(), 0.05) < 1e-12);
        let names: Vec<(&str, &str)> = s
            .channels
            .iter()
            .map(|c| (c.name.as_str(), c.unit.as_str()))
            .collect();
        assert_eq!(names, [("u", "m/s"), ("v", "m/s"), ("w", "m/s")]);
        // Decoded independently at grid index (z 1, y 1), same arithmetic: 1e-12 as above.
        let u = &s.channel("u").unwrap().values;
        assert!(rel(u[0], 7.954870187168397) < 1e-12);
        assert!(rel(u[99], 7.996550050121129) < 1e-12);
        assert!(rel(s.channel("v").unwrap().values[0], -1.3093897896016475) < 1e-12);
        // TurbSim sets the hub point's mean to U_hub; what is left is int16 quantisation,
        // range/65535 ≈ 1.5e-4 m/s for u here, so 1e-3 m/s.
        let mean = |c: &str| s.channel(c).unwrap().values.iter().sum::<f64>() / 100.0;
        assert!((mean("u") - h.u_hub).abs() < 1e-3, "u mean {}", mean("u"));
        assert!(mean("v").abs() < 1e-3 && mean("w").abs() < 1e-3);
    }
}
