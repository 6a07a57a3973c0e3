//! Rotor aerodynamics: Cq tables in ROSCO's rotor-performance format, Cp(lambda, pitch) tables
//! from CSV, or Heier's formula.

use crate::error::{InputError, Result};
use crate::program::RotorAero;

/// A Cq surface on a uniform (TSR, pitch) grid, as the kernel reads it.
#[derive(Debug, Clone)]
pub struct AeroSurface {
    pub model: RotorAero,
    pub n_tsr: usize,
    pub n_pitch: usize,
    pub tsr0: f64,
    pub dtsr: f64,
    pub pitch0_rad: f64,
    pub dpitch_rad: f64,
    pub cq: Vec<f64>,
    /// Ct on the same grid where the file gives it (ROSCO's "Thrust coefficient" rows), else
    /// empty: the thrust then comes from momentum theory on Cp.
    pub ct: Vec<f64>,
    pub heier_tsr_scale: f64,
}

impl AeroSurface {
    pub fn heier(tsr_scale: f64) -> Self {
        AeroSurface {
            model: RotorAero::Heier,
            n_tsr: 2,
            n_pitch: 2,
            tsr0: 0.0,
            dtsr: 1.0,
            pitch0_rad: 0.0,
            dpitch_rad: 1.0,
            cq: vec![0.0; 4],
            ct: vec![],
            heier_tsr_scale: tsr_scale,
        }
    }

    /// Parses ROSCO's `Cp_Ct_Cq.*.txt` (rosco/toolbox/utilities.py `load_from_txt`): the line
    /// after a header with "Pitch angle" or "TSR" holds that vector; after "Torque coefficient"
    /// one line is skipped and then one row per TSR follows. Pitch is in degrees.
    pub fn parse_rosco(text: &str, source: &str) -> Result<Self> {
        let lines: Vec<&str> = text.lines().collect();
        let err = |line: Option<usize>, msg: String| -> crate::error::Error {
            InputError::new(source, msg)
                .line(line)
                .help("expected ROSCO's rotor-performance text format (Cp_Ct_Cq.*.txt)")
                .into()
        };
        let numbers = |i: usize| -> Result<Vec<f64>> {
            let l = lines
                .get(i)
                .ok_or_else(|| err(Some(i + 1), "the file ends early".into()))?;
            l.split_whitespace()
                .map(|w| {
                    w.parse::<f64>()
                        .map_err(|_| err(Some(i + 1), format!("`{w}` is not a number")))
                })
                .collect()
        };
        let find = |needle: &str| {
            lines
                .iter()
                .position(|l| l.trim_start().starts_with('#') && l.contains(needle))
        };
        let pitch_at = find("Pitch angle")
            .ok_or_else(|| err(None, "no `# Pitch angle vector` header".into()))?;
        let tsr_at =
            find("TSR vector").ok_or_else(|| err(None, "no `# TSR vector` header".into()))?;
        let cq_at = find("Torque coefficient")
            .ok_or_else(|| err(None, "no `# Torque coefficient` header".into()))?;
        let pitch_deg = numbers(pitch_at + 1)?;
        let tsr = numbers(tsr_at + 1)?;
        if pitch_deg.len() < 2 || tsr.len() < 2 {
            return Err(err(
                Some(pitch_at + 2),
                "the TSR and pitch vectors need at least 2 entries each".into(),
            ));
        }
        let mut cq = Vec::with_capacity(tsr.len() * pitch_deg.len());
        for r in 0..tsr.len() {
            let row = numbers(cq_at + 2 + r)?;
            if row.len() != pitch_deg.len() {
                return Err(err(
                    Some(cq_at + 3 + r),
                    format!(
                        "Cq row has {} values, the pitch vector {}",
                        row.len(),
                        pitch_deg.len()
                    ),
                ));
            }
            if row.iter().any(|v| !v.is_finite()) {
                return Err(err(
                    Some(cq_at + 3 + r),
                    "Cq row has a non-finite value".into(),
                ));
            }
            cq.extend(row);
        }
        // Ct rows, where the file has them, read as the Cq rows are.
        let mut ct = vec![];
        if let Some(ct_at) = find("Thrust coefficient") {
            for r in 0..tsr.len() {
                let row = numbers(ct_at + 2 + r)?;
                if row.len() != pitch_deg.len() || row.iter().any(|v| !v.is_finite()) {
                    return Err(err(
                        Some(ct_at + 3 + r),
                        format!(
                            "Ct row has {} finite values, the pitch vector {}",
                            row.iter().filter(|v| v.is_finite()).count(),
                            pitch_deg.len()
                        ),
                    ));
                }
                ct.extend(row);
            }
        }
        let uniform = |v: &[f64], what: &str, line: usize| -> Result<f64> {
            uniform_step(v).ok_or_else(|| {
                err(
                    Some(line),
                    format!("the {what} vector is not uniformly spaced and increasing"),
                )
            })
        };
        let dtsr = uniform(&tsr, "TSR", tsr_at + 2)?;
        let dpitch = uniform(&pitch_deg, "pitch", pitch_at + 2)?;
        Ok(AeroSurface {
            model: RotorAero::CqTable,
            n_tsr: tsr.len(),
            n_pitch: pitch_deg.len(),
            tsr0: tsr[0],
            dtsr,
            pitch0_rad: pitch_deg[0].to_radians(),
            dpitch_rad: dpitch.to_radians(),
            cq,
            ct,
            heier_tsr_scale: 1.0,
        })
    }
}

/// The step of a grid axis that increases uniformly (to 1e-6 of the step, or of 1 where the step
/// is smaller: the tables' printed digits), or None.
fn uniform_step(v: &[f64]) -> Option<f64> {
    let d = v[1] - v[0];
    let even = v
        .windows(2)
        .all(|w| ((w[1] - w[0]) - d).abs() <= 1e-6 * d.abs().max(1.0));
    (d > 0.0 && even).then_some(d)
}

impl AeroSurface {
    /// A Cp(lambda, pitch) table as CSV in long form, a header naming the columns `tsr`,
    /// `pitch_deg` and `cp` (any order, other columns ignored) and one row per grid point of a
    /// uniform grid, as a Cq = Cp / lambda surface. Lambda must be positive: Cq is undefined
    /// at 0, and below the grid the table holds its lowest row.
    pub fn parse_cp_csv(text: &str, source: &str) -> Result<Self> {
        let err = |line: Option<usize>, msg: String| -> crate::error::Error {
            InputError::new(source, msg)
                .line(line)
                .help("expected CSV with a header `tsr,pitch_deg,cp` and one row per point of a uniform (tsr, pitch) grid, tsr > 0")
                .into()
        };
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
        let (_, header) = lines
            .next()
            .ok_or_else(|| err(None, "the file is empty".into()))?;
        let names: Vec<String> = header
            .split(',')
            .map(|c| c.trim().trim_matches('"').to_ascii_lowercase())
            .collect();
        let col = |want: &str| {
            names.iter().position(|n| n == want).ok_or_else(|| {
                err(
                    Some(1),
                    format!("no `{want}` column (columns: {})", names.join(", ")),
                )
            })
        };
        let (ct, cpitch, ccp) = (col("tsr")?, col("pitch_deg")?, col("cp")?);
        let mut points = vec![];
        for (i, l) in lines {
            let cells: Vec<&str> = l.split(',').map(str::trim).collect();
            let get = |c: usize, what: &str| -> Result<f64> {
                let cell = cells.get(c).copied().unwrap_or("");
                cell.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        err(
                            Some(i + 1),
                            format!("{what} `{cell}` is not a finite number"),
                        )
                    })
            };
            let (t, p, cp) = (get(ct, "tsr")?, get(cpitch, "pitch_deg")?, get(ccp, "cp")?);
            if t <= 0.0 {
                return Err(err(
                    Some(i + 1),
                    format!("tsr {t} is not positive: Cq = Cp / tsr is undefined"),
                ));
            }
            points.push((i + 1, t, p, cp));
        }
        let axis = |v: Vec<f64>, what: &str| -> Result<(f64, f64, usize)> {
            let mut v = v;
            v.sort_by(f64::total_cmp);
            v.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * b.abs().max(1.0));
            if v.len() < 2 {
                return Err(err(
                    None,
                    format!("the {what} values need at least 2 distinct entries"),
                ));
            }
            let d = uniform_step(&v)
                .ok_or_else(|| err(None, format!("the {what} values are not uniformly spaced")))?;
            Ok((v[0], d, v.len()))
        };
        let (t0, dt, nt) = axis(points.iter().map(|p| p.1).collect(), "tsr")?;
        let (p0, dp, np) = axis(points.iter().map(|p| p.2).collect(), "pitch_deg")?;
        let mut cq = vec![f64::NAN; nt * np];
        for &(line, t, p, cp) in &points {
            let (i, j) = (
                ((t - t0) / dt).round() as usize,
                ((p - p0) / dp).round() as usize,
            );
            if !cq[i * np + j].is_nan() {
                return Err(err(
                    Some(line),
                    format!("tsr {t}, pitch {p} deg is given twice"),
                ));
            }
            cq[i * np + j] = cp / t;
        }
        if let Some(k) = cq.iter().position(|c| c.is_nan()) {
            return Err(err(
                None,
                format!(
                    "the grid has no value at tsr {}, pitch {} deg: every (tsr, pitch) of the grid needs one",
                    t0 + (k / np) as f64 * dt,
                    p0 + (k % np) as f64 * dp
                ),
            ));
        }
        Ok(AeroSurface {
            model: RotorAero::CqTable,
            n_tsr: nt,
            n_pitch: np,
            tsr0: t0,
            dtsr: dt,
            pitch0_rad: p0.to_radians(),
            dpitch_rad: dp.to_radians(),
            cq,
            ct: vec![],
            heier_tsr_scale: 1.0,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::program::laws::cq_table;
    use crate::program::Header;
    use bytemuck::Zeroable;

    const NREL: &str = include_str!("../../scenarios/data/Cp_Ct_Cq.NREL5MW.txt");

    fn header(s: &AeroSurface) -> Header {
        let mut h = Header::zeroed();
        h.cq_n_tsr = s.n_tsr as u32;
        h.cq_n_pitch = s.n_pitch as u32;
        h.cq_tsr0 = s.tsr0;
        h.cq_dtsr = s.dtsr;
        h.cq_pitch0_rad = s.pitch0_rad;
        h.cq_dpitch_rad = s.dpitch_rad;
        h
    }

    #[test]
    fn nrel_table_reads_the_published_values() {
        let s = AeroSurface::parse_rosco(NREL, "nrel").unwrap();
        assert_eq!((s.n_tsr, s.n_pitch), (26, 36));
        let h = header(&s);
        // excitation_models.md 2.3, beta = 0 column: Cq(8) = 0.0582, Cq(6) = 0.0725, Cq(12) = 0.0307,
        // quoted to 4 decimals, so 5e-5 is the rounding of the quotation.
        for (tsr, want) in [(8.0, 0.0582), (6.0, 0.0725), (12.0, 0.0307), (4.0, 0.0532)] {
            let got = cq_table::<f64>(&h, &s.cq[..], tsr, 0.0);
            assert!((got - want).abs() < 5e-5, "Cq({tsr}) = {got}, want {want}");
        }
        // Worked example: 11.4 m/s, lambda = 8, beta = 0 gives T_aero = 3.64 MN m.
        let t = 0.5
            * 1.225
            * std::f64::consts::PI
            * 63f64.powi(3)
            * cq_table::<f64>(&h, &s.cq[..], 8.0, 0.0)
            * 11.4
            * 11.4;
        assert!((t - 3.64e6).abs() < 0.01e6, "T = {t}");
    }

    #[test]
    fn heier_maximum_is_the_published_one() {
        // Cp_max = 0.480 at lambda = 8.1, beta = 0 (excitation_models.md 2.2).
        let (mut best, mut at) = (0.0, 0.0);
        for i in 0..2000 {
            let lam = 4.0 + i as f64 * 0.004;
            let cp = crate::program::laws::cq_heier(1.0, lam, 0.0) * lam;
            if cp > best {
                best = cp;
                at = lam;
            }
        }
        assert!(
            (best - 0.480).abs() < 1e-3 && (at - 8.1).abs() < 0.05,
            "Cp_max {best} at {at}"
        );
    }

    #[test]
    fn malformed_tables_are_refused_with_a_line() {
        let bad = NREL.replacen("0.0   1.0   2.0", "0.0   1.5   2.0", 1);
        let e = AeroSurface::parse_rosco(&bad, "t.txt")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("not uniformly spaced") && e.contains("t.txt:5"),
            "{e}"
        );
        let e = AeroSurface::parse_rosco("# nothing", "t.txt")
            .unwrap_err()
            .to_string();
        assert!(e.contains("Pitch angle"), "{e}");
    }
}
