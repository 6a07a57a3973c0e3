//! The report's figures, each a [`Chart`]: what is drawn, on which axes, with which legend.

use super::chart::{colour, ramp, Axis, Chart, Key, Mark};

/// Rows of a row chart (verdict, damage) are this many px apart per drawn item.
const ROW_ITEM_PX: f64 = 11.0;

/// The y of row `row` (0 at the top) of `n`, shifted within the row for item `k` of `of`.
fn row_y(n: usize, row: usize, k: usize, of: usize) -> f64 {
    let centre = n as f64 - row as f64 - 0.5;
    let spread = 0.7;
    if of <= 1 {
        centre
    } else {
        centre + spread * (0.5 - (k as f64 + 0.5) / of as f64)
    }
}

fn row_axis(n: usize) -> Axis {
    Axis {
        title: String::new(),
        lo: 0.0,
        hi: n.max(1) as f64,
        scale: super::chart::Scale::Linear,
    }
}

fn row_height(rows: usize, per_row: usize) -> f64 {
    90.0 + rows.max(1) as f64 * (per_row.max(1) as f64 * ROW_ITEM_PX + 10.0)
}

/// One headline change of the verdict, drawn in a panel of its own.
pub struct ChangePanel {
    /// "DT1 LC1 HSS pinion root (hss_pinion)": what the panel is, for its title and the page.
    pub label: String,
    pub colour: &'static str,
    pub change_pct: f64,
    pub interval_pct: Option<(f64, f64)>,
    pub distinct: Option<bool>,
    pub title: String,
}

/// The panel's x-range: the change and its interval with room either side, and zero where
/// taking it in leaves the interval at least an eighth of the axis (else zero is off-scale, and
/// the axis title says on which side).
fn panel_axis(p: &ChangePanel) -> (Axis, Option<&'static str>) {
    let (lo, hi) = p.interval_pct.unwrap_or((p.change_pct, p.change_pct));
    let (lo, hi) = (lo.min(p.change_pct), hi.max(p.change_pct));
    let width = (hi - lo).max(1e-3 * p.change_pct.abs()).max(1e-9);
    let with_zero = (hi.max(0.0) - lo.min(0.0)) <= 8.0 * width;
    let (a, b) = if with_zero {
        (lo.min(0.0), hi.max(0.0))
    } else {
        (lo - width, hi + width)
    };
    let off = (!with_zero).then(|| if lo > 0.0 { "left" } else { "right" });
    let title = match off {
        None => "change against the baseline (%)".to_string(),
        Some(side) => format!("change against the baseline (%); 0 is off the scale to the {side}"),
    };
    (Axis::linear_padded(&title, [a, b].into_iter()), off)
}

/// The verdict as small multiples: one panel per headline change, each on its own scale so
/// that its change and interval are readable however small (a 0.007-point interval at +0.93 %
/// and a 5e-4 % change alike), zero drawn where it is on the scale, and changes whose interval
/// includes zero in grey. Returns one SVG per panel, in the order given.
pub fn verdict_panels(panels: &[ChangePanel]) -> Vec<String> {
    panels
        .iter()
        .map(|p| {
            let (x, _) = panel_axis(p);
            let mut c = Chart::new(&p.label, (900.0, 132.0), x, row_axis(1));
            c.rows = Some(vec![String::new()]);
            if c.x.lo <= 0.0 && c.x.hi >= 0.0 {
                c.marks.push(Mark::Rule {
                    vertical: true,
                    at: 0.0,
                    colour: "#444".into(),
                    dashed: false,
                    label: "no change".into(),
                    written: false,
                });
            }
            if let Some((lo, hi)) = p.interval_pct {
                c.marks.push(Mark::Whisker {
                    from: (lo, 0.5),
                    to: (hi, 0.5),
                    title: p.title.clone(),
                });
            }
            let colour = if p.distinct == Some(true) {
                p.colour
            } else {
                "#9a9a9a"
            };
            c.marks.push(Mark::Dots {
                colour: colour.into(),
                radius: 4.5,
                hollow: false,
                points: vec![(p.change_pct, 0.5)],
                titles: vec![p.title.clone()],
            });
            c.svg()
        })
        .collect()
}

pub struct DamageBar {
    pub row: usize,
    pub series: usize,
    pub damage: f64,
    pub ci: Option<(f64, f64)>,
    pub title: String,
}

/// Horizontal bars of lifetime damage on a log axis, one row per component and mode, one bar
/// per design, the seeds' interval as error bars, and the line D = 1 where the design life is
/// used up.
pub fn damage_bars(title: &str, rows: &[String], series: &[String], bars: &[DamageBar]) -> String {
    let x = Axis::log(
        "lifetime damage (Miner sum, log scale)",
        bars.iter()
            .flat_map(|b| {
                let (lo, hi) = b.ci.unwrap_or((b.damage, b.damage));
                [b.damage, lo, hi]
            })
            .chain(std::iter::once(1.0)),
    );
    let x0 = x.lo;
    let n = rows.len();
    let mut c = Chart::new(title, (900.0, row_height(n, series.len())), x, row_axis(n));
    c.rows = Some(rows.to_vec());
    let half = 0.7 / series.len().max(1) as f64 * 0.42;
    for b in bars {
        let y = row_y(n, b.row, b.series, series.len());
        c.marks.push(Mark::Rect {
            colour: colour(b.series).into(),
            from: (x0, y - half),
            to: (b.damage, y + half),
            title: b.title.clone(),
        });
    }
    for b in bars {
        if let Some((lo, hi)) = b.ci {
            let y = row_y(n, b.row, b.series, series.len());
            c.marks.push(Mark::Whisker {
                from: (lo, y),
                to: (hi, y),
                title: b.title.clone(),
            });
        }
    }
    c.marks.push(Mark::Rule {
        vertical: true,
        at: 1.0,
        colour: colour(5).into(),
        dashed: true,
        label: "D = 1".into(),
        written: true,
    });
    for (k, s) in series.iter().enumerate() {
        c.legend.push((Key::Box(colour(k).into()), s.clone()));
    }
    if bars.iter().any(|b| b.ci.is_some()) {
        c.legend
            .push((Key::Line("#222".into()), "95 % interval over seeds".into()));
    }
    c.legend.push((
        Key::Dashed(colour(5).into()),
        "D = 1: design life used up".into(),
    ));
    c.svg()
}

/// One small panel of a load-duration distribution: per design, the load against the
/// revolutions at or above it; its legend is the grid's (see [`super::chart::legend_strip`]).
pub fn load_duration(
    title: &str,
    unit: &str,
    lines: &[(usize, String, Vec<(f64, f64)>)],
) -> String {
    let x = Axis::log(
        "revolutions at or above, per hour",
        lines.iter().flat_map(|l| l.2.iter().map(|p| p.0)),
    );
    let y = Axis::linear(
        &format!("load ({unit})"),
        lines.iter().flat_map(|l| l.2.iter().map(|p| p.1)),
    );
    let mut c = Chart::new(title, (300.0, 240.0), x, y);
    for (k, name, pts) in lines {
        c.marks.push(Mark::Line {
            colour: colour(*k).into(),
            width: 2.0,
            points: pts.iter().copied().filter(|p| p.0 > 0.0).collect(),
            title: format!("{name}: {title}"),
        });
    }
    c.svg()
}

/// A time trace.
pub fn trace(title: &str, y_title: &str, pts: &[(f64, f64)]) -> String {
    let x = Axis::linear("time (s)", pts.iter().map(|p| p.0));
    let y = Axis::linear(y_title, pts.iter().map(|p| p.1));
    let mut c = Chart::new(title, (460.0, 230.0), x, y);
    c.marks.push(Mark::Line {
        colour: colour(0).into(),
        width: 1.0,
        points: pts.to_vec(),
        title: title.into(),
    });
    c.svg()
}

/// An amplitude spectrum on a log axis up to `top_hz`, the excitation orders marked at their
/// lines (their names on hover).
pub fn spectrum(
    title: &str,
    y_title: &str,
    pts: &[(f64, f64)],
    marks: &[(f64, String)],
    top_hz: f64,
) -> String {
    let peak = pts.iter().map(|p| p.1).fold(0.0f64, f64::max);
    // Amplitudes below a millionth of the peak are numerical floor, not signal.
    let floor = peak * 1e-6;
    let kept: Vec<(f64, f64)> = pts.iter().copied().filter(|p| p.1 > floor).collect();
    let x = Axis::linear(
        "frequency (Hz)",
        kept.iter().map(|p| p.0).chain([0.0, top_hz]),
    );
    let y = Axis::log(y_title, kept.iter().map(|p| p.1));
    let mut c = Chart::new(title, (900.0, 320.0), x, y);
    for (f, name) in marks {
        c.marks.push(Mark::Rule {
            vertical: true,
            at: *f,
            colour: colour(5).into(),
            dashed: true,
            // Shown on hover only: the names are long and the marks close together.
            label: format!("{f:.1} Hz: {name}"),
            written: false,
        });
    }
    c.marks.push(Mark::Line {
        colour: colour(0).into(),
        width: 1.0,
        points: kept,
        title: title.into(),
    });
    c.legend
        .push((Key::Line(colour(0).into()), "amplitude".into()));
    if !marks.is_empty() {
        c.legend.push((
            Key::Dashed(colour(5).into()),
            "mesh, shaft, ripple order".into(),
        ));
    }
    c.svg()
}

/// A spectrogram: `cells[i][j]` is the amplitude in time segment i (starting at `times[i]`) and
/// frequency band j (starting at `freqs[j]`); colour is the amplitude in decades below the peak.
pub fn spectrogram(
    title: &str,
    times: &[f64],
    dt: f64,
    freqs: &[f64],
    df: f64,
    cells: &[Vec<f64>],
) -> String {
    let peak = cells
        .iter()
        .flatten()
        .fold(0.0f64, |a, v| a.max(*v))
        .max(1e-300);
    const DECADES: f64 = 4.0;
    let t1 = times.last().map_or(1.0, |t| t + dt);
    let f1 = freqs.last().map_or(1.0, |f| f + df);
    let x = Axis::linear("time (s)", [times[0], t1].into_iter());
    let y = Axis::linear("frequency (Hz)", [freqs[0], f1].into_iter());
    let mut c = Chart::new(title, (900.0, 360.0), x, y);
    let level = |v: f64| 1.0 + (v.max(1e-300) / peak).log10() / DECADES;
    for (i, row) in cells.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            c.marks.push(Mark::Rect {
                colour: ramp(level(*v)),
                from: (times[i], freqs[j]),
                to: (times[i] + dt, freqs[j] + df),
                title: String::new(),
            });
        }
    }
    for d in 0..=DECADES as usize {
        c.legend.push((
            Key::Box(ramp(1.0 - d as f64 / DECADES)),
            match d {
                0 => "peak".to_string(),
                1 => "1 decade below".to_string(),
                _ => format!("{d} decades below"),
            },
        ));
    }
    c.svg()
}

pub struct CampbellExcitation {
    pub kind: String,
    pub name: String,
    pub hz_per_rotor_rpm: f64,
}

/// Excitation lines against rotor speed, natural frequencies as horizontal lines, the operating
/// range shaded, crossings marked (filled when flagged within the margin of rated speed).
pub fn campbell(
    title: &str,
    excitations: &[CampbellExcitation],
    modes: &[f64],
    range: (f64, f64),
    crossings: &[(f64, f64, bool)],
) -> String {
    let (min_rpm, rated) = range;
    let x1 = rated * 1.15;
    let top_mode = modes.iter().cloned().fold(0.0f64, f64::max);
    let top_exc = excitations
        .iter()
        .map(|e| e.hz_per_rotor_rpm * x1)
        .fold(0.0f64, f64::max);
    let y1 = top_mode.min(top_exc).max(1.0) * 1.1;
    let x = Axis::linear("rotor speed (rpm)", [0.0, x1].into_iter());
    // Room below zero and above the top for the crossing markers drawn at them.
    let y = Axis::linear_padded("frequency (Hz)", [0.0, y1].into_iter());
    let (x1, y1) = (x.hi, y.hi);
    let mut c = Chart::new(title, (900.0, 480.0), x, y);
    c.marks.push(Mark::Band {
        from: min_rpm,
        to: rated,
        colour: colour(4).into(),
        title: format!("operating range {min_rpm:.1} to {rated:.1} rpm"),
    });
    for (i, f) in modes.iter().enumerate().filter(|(_, f)| **f <= y1) {
        c.marks.push(Mark::Rule {
            vertical: false,
            at: *f,
            colour: "#777".into(),
            dashed: false,
            label: format!("mode {}: {f:.2} Hz", i + 1),
            written: false,
        });
    }
    let mut kinds: Vec<&str> = excitations.iter().map(|e| e.kind.as_str()).collect();
    kinds.sort_unstable();
    kinds.dedup();
    c.legend
        .push((Key::Box(colour(4).into()), "operating range".into()));
    c.legend
        .push((Key::Line("#777".into()), "natural frequency".into()));
    for (k, kind) in kinds.iter().enumerate() {
        for e in excitations.iter().filter(|e| e.kind == *kind) {
            // The line ends where it leaves the plot: at the top or at the right edge.
            let x_end = if e.hz_per_rotor_rpm > 0.0 {
                x1.min(y1 / e.hz_per_rotor_rpm)
            } else {
                x1
            };
            c.marks.push(Mark::Line {
                colour: colour(k).into(),
                width: 1.0,
                points: vec![(0.0, 0.0), (x_end, e.hz_per_rotor_rpm * x_end)],
                title: format!("{}: {:.4} Hz per rpm", e.name, e.hz_per_rotor_rpm),
            });
        }
        c.legend
            .push((Key::Line(colour(k).into()), format!("{kind} excitation")));
    }
    let inside: Vec<&(f64, f64, bool)> = crossings.iter().filter(|x| x.0 <= y1).collect();
    for (flag, hollow, legend) in [
        (false, true, "crossing in the operating range"),
        (true, false, "within the margin of rated speed"),
    ] {
        let pts: Vec<&&(f64, f64, bool)> = inside.iter().filter(|x| x.2 == flag).collect();
        if pts.is_empty() {
            continue;
        }
        let col = if flag { colour(5) } else { "#000000" };
        c.marks.push(Mark::Dots {
            colour: col.into(),
            radius: if flag { 6.0 } else { 4.0 },
            hollow,
            points: pts.iter().map(|(f, n, _)| (*n, *f)).collect(),
            titles: pts
                .iter()
                .map(|(f, n, _)| format!("{f:.2} Hz at {n:.2} rpm"))
                .collect(),
        });
        c.legend.push((Key::Dot(col.into()), legend.into()));
    }
    c.svg()
}

/// Realised values per case (points) against a target line over the wind-speed bins.
pub fn wind(
    title: &str,
    y_title: &str,
    points: &[(f64, f64)],
    target: Option<(&str, Vec<(f64, f64)>)>,
) -> String {
    let titles = points
        .iter()
        .map(|(b, v)| format!("bin {b} m/s: {v:.4}"))
        .collect();
    scatter(
        title,
        ("wind-speed bin (m/s)", y_title),
        points,
        ("realised, per case", titles),
        target,
    )
}

/// Points (each with its hover title) and, where given, a line over them.
pub fn scatter(
    title: &str,
    (x_title, y_title): (&str, &str),
    points: &[(f64, f64)],
    (label, titles): (&str, Vec<String>),
    line: Option<(&str, Vec<(f64, f64)>)>,
) -> String {
    let x = Axis::linear_padded(x_title, points.iter().map(|p| p.0));
    let y = Axis::linear_padded(
        y_title,
        points
            .iter()
            .map(|p| p.1)
            .chain(line.iter().flat_map(|t| t.1.iter().map(|p| p.1)))
            .chain(std::iter::once(0.0)),
    );
    let mut c = Chart::new(title, (460.0, 300.0), x, y);
    c.marks.push(Mark::Dots {
        colour: colour(0).into(),
        radius: 3.0,
        hollow: false,
        points: points.to_vec(),
        titles,
    });
    c.legend.push((Key::Dot(colour(0).into()), label.into()));
    if let Some((name, line)) = line {
        c.marks.push(Mark::Line {
            colour: colour(5).into(),
            width: 2.0,
            points: line,
            title: name.into(),
        });
        c.legend.push((Key::Line(colour(5).into()), name.into()));
    }
    c.svg()
}
