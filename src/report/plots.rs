//! The report's charts, drawn with plotters' SVG backend into strings that the page inlines.
//! Colours are the Okabe-Ito palette (Okabe and Ito 2008, "Color Universal Design"), which stays
//! distinguishable under the common colour-vision deficiencies; the spectrogram uses a
//! viridis-like ramp for the same reason.

use crate::error::{Error, Result};
use plotters::coord::{CoordTranslate, Shift};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),   // blue
    RGBColor(230, 159, 0),   // orange
    RGBColor(0, 158, 115),   // bluish green
    RGBColor(204, 121, 167), // reddish purple
    RGBColor(86, 180, 233),  // sky blue
    RGBColor(213, 94, 0),    // vermillion
    RGBColor(240, 228, 66),  // yellow
    RGBColor(0, 0, 0),       // black
];

pub fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

fn err<E: std::fmt::Debug>(e: E) -> Error {
    Error::Usage(format!("report: drawing a plot failed: {e:?}"))
}

const FONT: &str = "sans-serif";

/// Draws into a fresh SVG string of `size` pixels.
fn svg(
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<SVGBackend, Shift>) -> Result<()>,
) -> Result<String> {
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, size).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        draw(&root)?;
        root.present().map_err(err)?;
    }
    Ok(s)
}

/// A chart with its caption of `font` px and [margin, x label area, y label area] in px.
fn chart<'a, 'b>(
    area: &'a DrawingArea<SVGBackend<'b>, Shift>,
    title: &str,
    font: u32,
    [margin, x_area, y_area]: [u32; 3],
) -> ChartBuilder<'a, 'b, SVGBackend<'b>> {
    let mut b = ChartBuilder::on(area);
    b.caption(title, (FONT, font))
        .margin(margin)
        .x_label_area_size(x_area)
        .y_label_area_size(y_area);
    b
}

/// The series' legend on a translucent white box at `position`, in `font` px.
fn legend<'a, 'b: 'a, CT: CoordTranslate>(
    c: &mut ChartContext<'a, SVGBackend<'b>, CT>,
    position: SeriesLabelPosition,
    font: u32,
) -> Result<()> {
    c.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(position)
        .label_font((FONT, font))
        .draw()
        .map_err(err)
}

/// A positive range around `lo..hi` for a log axis, widened to whole decades.
fn log_range(lo: f64, hi: f64) -> (f64, f64) {
    let lo = if lo > 0.0 && lo.is_finite() {
        lo
    } else {
        1e-12
    };
    let hi = if hi > lo && hi.is_finite() {
        hi
    } else {
        lo * 10.0
    };
    (
        10f64.powf(lo.log10().floor()),
        10f64.powf(hi.log10().ceil()),
    )
}

/// A linear range around the data with 5 % headroom, never empty.
fn lin_range(lo: f64, hi: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    let span = (hi - lo)
        .abs()
        .max(1e-9 * lo.abs().max(hi.abs()))
        .max(1e-300);
    (lo - 0.05 * span, hi + 0.05 * span)
}

fn bounds(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        })
}

fn sci(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if (1e-3..1e5).contains(&x.abs()) {
        format!("{}", (x * 1e4).round() / 1e4)
    } else {
        // Enough digits that neighbouring ticks of a narrow range stay apart.
        format!("{x:.4e}")
    }
}

/// One line per design (or design and variant): load against the cycles at or above it.
pub fn load_duration(
    title: &str,
    unit: &str,
    lines: &[(String, Vec<(f64, f64)>)],
) -> Result<String> {
    let (x0, x1) = bounds(lines.iter().flat_map(|l| l.1.iter().map(|p| p.0)));
    let (y0, y1) = bounds(lines.iter().flat_map(|l| l.1.iter().map(|p| p.1)));
    let (x0, x1) = log_range(x0, x1);
    let (y0, y1) = lin_range(y0, y1);
    svg((560, 340), |root| {
        let mut c = chart(root, title, 16, [10, 40, 70])
            .build_cartesian_2d((x0..x1).log_scale(), y0..y1)
            .map_err(err)?;
        c.configure_mesh()
            .x_desc("revolutions at or above the load, per hour of operation")
            .y_desc(format!("load ({unit})"))
            .x_label_formatter(&|x| format!("{x:.0e}"))
            .y_label_formatter(&|y| sci(*y))
            .draw()
            .map_err(err)?;
        for (i, (name, pts)) in lines.iter().enumerate() {
            let col = colour(i);
            c.draw_series(LineSeries::new(
                pts.iter().copied().filter(|p| p.0 > 0.0),
                col.stroke_width(2),
            ))
            .map_err(err)?
            .label(name.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], col.stroke_width(2)));
        }
        legend(&mut c, SeriesLabelPosition::UpperRight, 12)?;
        Ok(())
    })
}

pub struct DamageBar {
    pub row: usize,
    pub series: usize,
    pub damage: f64,
    pub ci: Option<(f64, f64)>,
    pub label: Option<String>,
}

/// Horizontal bars of lifetime damage on a log axis, one row per component and mode, one bar
/// per design, with the seeds' confidence interval as error bars and the change against the
/// baseline as a label.
pub fn damage_bars(
    title: &str,
    rows: &[String],
    series: &[String],
    bars: &[DamageBar],
) -> Result<String> {
    let (lo, hi) = bounds(
        bars.iter()
            .flat_map(|b| [Some(b.damage), b.ci.map(|c| c.0), b.ci.map(|c| c.1)])
            .flatten()
            .filter(|v| *v > 0.0),
    );
    // Room on the right for the change labels: two decades.
    let (x0, x1) = log_range(lo, hi * 100.0);
    // Three empty rows at the bottom hold the legend clear of the bars.
    let n_rows = rows.len().max(1) + 3;
    let per_bar = 9.0;
    let height = (70.0 + n_rows as f64 * (series.len() as f64 * per_bar + 8.0)) as u32;
    let label_area = 10 + 7 * rows.iter().map(|r| r.len()).max().unwrap_or(4) as u32;
    svg((900, height), |root| {
        let mut c = ChartBuilder::on(root)
            .caption(title, (FONT, 16))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(label_area)
            .build_cartesian_2d((x0..x1).log_scale(), 0f64..n_rows as f64)
            .map_err(err)?;
        c.configure_mesh()
            .disable_y_mesh()
            .y_labels(0)
            .x_desc("lifetime damage (Miner sum, log scale)")
            .x_label_formatter(&|x| format!("{x:.0e}"))
            .draw()
            .map_err(err)?;
        let s = series.len().max(1) as f64;
        let slot = |b: &DamageBar| {
            // Row 0 at the top.
            let top = n_rows as f64 - b.row as f64 - 0.1;
            let h = 0.8 / s;
            (top - h * (b.series as f64 + 1.0), top - h * b.series as f64)
        };
        for (k, name) in series.iter().enumerate() {
            let col = colour(k);
            c.draw_series(
                bars.iter()
                    .filter(|b| b.series == k && b.damage > 0.0)
                    .map(|b| {
                        let (y0, y1) = slot(b);
                        Rectangle::new([(x0, y0), (b.damage, y1)], col.filled())
                    }),
            )
            .map_err(err)?
            .label(name.as_str())
            .legend(move |(x, y)| Rectangle::new([(x, y - 4), (x + 12, y + 4)], col.filled()));
        }
        c.draw_series(bars.iter().filter_map(|b| {
            let (lo, hi) = b.ci?;
            let (y0, y1) = slot(b);
            let y = 0.5 * (y0 + y1);
            (lo > 0.0 && hi > 0.0).then(|| PathElement::new(vec![(lo, y), (hi, y)], BLACK))
        }))
        .map_err(err)?
        .label("confidence interval over seeds")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 14, y)], BLACK));
        let style = TextStyle::from((FONT, 10).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
        c.draw_series(bars.iter().filter_map(|b| {
            let label = b.label.clone()?;
            let (y0, y1) = slot(b);
            let x = b.ci.map_or(b.damage, |c| c.1.max(b.damage)) * 1.3;
            (x > 0.0).then(|| Text::new(label, (x, 0.5 * (y0 + y1)), style.clone()))
        }))
        .map_err(err)?;
        let row_style =
            TextStyle::from((FONT, 11).into_font()).pos(Pos::new(HPos::Right, VPos::Center));
        for (r, name) in rows.iter().enumerate() {
            let (px, py) = c.backend_coord(&(x0, n_rows as f64 - r as f64 - 0.5));
            root.draw(&Text::new(name.clone(), (px - 6, py), row_style.clone()))
                .map_err(err)?;
        }
        legend(&mut c, SeriesLabelPosition::LowerRight, 12)?;
        Ok(())
    })
}

/// A time trace, `note` saying how it was decimated.
pub fn trace(title: &str, y_desc: &str, pts: &[(f64, f64)], note: &str) -> Result<String> {
    let (x0, x1) = bounds(pts.iter().map(|p| p.0));
    let (y0, y1) = bounds(pts.iter().map(|p| p.1));
    let (x0, x1) = if x1 > x0 { (x0, x1) } else { (0.0, 1.0) };
    let (y0, y1) = lin_range(y0, y1);
    svg((900, 220), |root| {
        let mut c = chart(root, title, 14, [8, 36, 80])
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        c.configure_mesh()
            .x_desc("time (s)")
            .y_desc(y_desc)
            .y_label_formatter(&|y| sci(*y))
            .draw()
            .map_err(err)?;
        c.draw_series(LineSeries::new(
            pts.iter().copied(),
            colour(0).stroke_width(1),
        ))
        .map_err(err)?
        .label(note)
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], colour(0)));
        legend(&mut c, SeriesLabelPosition::UpperRight, 10)?;
        Ok(())
    })
}

/// An amplitude spectrum on a log axis with the excitation orders marked at their lines.
pub fn spectrum(
    title: &str,
    y_desc: &str,
    pts: &[(f64, f64)],
    marks: &[(f64, String)],
) -> Result<String> {
    let (x0, x1) = bounds(pts.iter().map(|p| p.0));
    let (y0, y1) = bounds(pts.iter().map(|p| p.1).filter(|v| *v > 0.0));
    let (x0, x1) = if x1 > x0 { (x0, x1) } else { (0.0, 1.0) };
    // Amplitudes below a millionth of the peak are numerical floor, not signal.
    let (y0, y1) = log_range(y0.max(y1 * 1e-6), y1);
    svg((900, 320), |root| {
        let mut c = chart(root, title, 14, [8, 36, 80])
            .build_cartesian_2d(x0..x1, (y0..y1).log_scale())
            .map_err(err)?;
        c.configure_mesh()
            .x_desc("frequency (Hz)")
            .y_desc(y_desc)
            .y_label_formatter(&|y| format!("{y:.0e}"))
            .draw()
            .map_err(err)?;
        c.draw_series(LineSeries::new(
            pts.iter().copied().filter(|p| p.1 > 0.0),
            colour(0).stroke_width(1),
        ))
        .map_err(err)?
        .label("amplitude")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], colour(0)));
        let mark = colour(5);
        c.draw_series(
            marks
                .iter()
                .map(|(f, _)| PathElement::new(vec![(*f, y0), (*f, y1)], mark.mix(0.6))),
        )
        .map_err(err)?
        .label("mesh, shaft and ripple orders")
        .legend(move |(x, y)| PathElement::new(vec![(x + 8, y - 6), (x + 8, y + 6)], mark));
        let style = TextStyle::from((FONT, 9).into_font())
            .color(&mark)
            .pos(Pos::new(HPos::Left, VPos::Top))
            .transform(FontTransform::Rotate90);
        c.draw_series(
            marks
                .iter()
                .map(|(f, name)| Text::new(name.clone(), (*f, y1), style.clone())),
        )
        .map_err(err)?;
        legend(&mut c, SeriesLabelPosition::LowerRight, 12)?;
        Ok(())
    })
}

/// A viridis-like ramp, t in [0, 1].
fn ramp(t: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 5] = [
        (68, 1, 84),
        (59, 82, 139),
        (33, 145, 140),
        (94, 201, 98),
        (253, 231, 37),
    ];
    let x = t.clamp(0.0, 1.0) * (STOPS.len() - 1) as f64;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - i as f64;
    let lerp = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    RGBColor(lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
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
    unit: &str,
) -> Result<String> {
    let peak = cells
        .iter()
        .flatten()
        .fold(0.0f64, |a, v| a.max(*v))
        .max(1e-300);
    let decades = 4.0;
    let (t0, t1) = (times[0], times[times.len() - 1] + dt);
    let (f0, f1) = (freqs[0], freqs[freqs.len() - 1] + df);
    svg((900, 360), |root| {
        let (plot, key) = root.split_horizontally(800);
        let mut c = chart(&plot, title, 14, [8, 36, 70])
            .build_cartesian_2d(t0..t1, f0..f1)
            .map_err(err)?;
        c.configure_mesh()
            .disable_mesh()
            .x_desc("time (s)")
            .y_desc("frequency (Hz)")
            .draw()
            .map_err(err)?;
        let level = |v: f64| 1.0 + (v.max(1e-300) / peak).log10() / decades;
        c.draw_series(cells.iter().enumerate().flat_map(|(i, row)| {
            row.iter().enumerate().map(move |(j, v)| {
                Rectangle::new(
                    [(times[i], freqs[j]), (times[i] + dt, freqs[j] + df)],
                    ramp(level(*v)).filled(),
                )
            })
        }))
        .map_err(err)?;
        // The colour key: decades below the peak.
        let mut k = ChartBuilder::on(&key)
            .margin_top(40)
            .margin_bottom(44)
            .margin_right(30)
            .y_label_area_size(30)
            .build_cartesian_2d(0f64..1.0, -decades..0.0)
            .map_err(err)?;
        k.configure_mesh()
            .disable_mesh()
            .x_labels(0)
            .y_labels(5)
            .y_label_style((FONT, 11))
            .y_label_formatter(&|y| format!("{y:.0}"))
            .draw()
            .map_err(err)?;
        let n = 40;
        k.draw_series((0..n).map(|i| {
            let a = -decades + decades * i as f64 / n as f64;
            let b = a + decades / n as f64;
            Rectangle::new([(0.0, a), (1.0, b)], ramp(1.0 + a / decades).filled())
        }))
        .map_err(err)?;
        let style = TextStyle::from((FONT, 10).into_font()).pos(Pos::new(HPos::Center, VPos::Top));
        key.draw(&Text::new(
            format!("decades of {unit}"),
            (50, 14),
            style.clone(),
        ))
        .map_err(err)?;
        key.draw(&Text::new("below peak".to_string(), (50, 26), style))
            .map_err(err)?;
        Ok(())
    })
}

pub struct CampbellExcitation {
    pub kind: String,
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
) -> Result<String> {
    let (min_rpm, rated) = range;
    let x1 = rated * 1.15;
    let top_mode = modes.iter().cloned().fold(0.0f64, f64::max);
    let top_exc = excitations
        .iter()
        .map(|e| e.hz_per_rotor_rpm * x1)
        .fold(0.0f64, f64::max);
    let y1 = top_mode.min(top_exc).max(1.0) * 1.1;
    let kinds: Vec<String> = {
        let mut k: Vec<String> = excitations.iter().map(|e| e.kind.clone()).collect();
        k.sort();
        k.dedup();
        k
    };
    svg((900, 480), |root| {
        let mut c = chart(root, title, 16, [10, 40, 70])
            .build_cartesian_2d(0f64..x1, 0f64..y1)
            .map_err(err)?;
        c.configure_mesh()
            .x_desc("rotor speed (rpm)")
            .y_desc("frequency (Hz)")
            .draw()
            .map_err(err)?;
        let shade = colour(4).mix(0.15);
        c.draw_series(std::iter::once(Rectangle::new(
            [(min_rpm, 0.0), (rated, y1)],
            shade.filled(),
        )))
        .map_err(err)?
        .label("operating range")
        .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], shade.filled()));
        let grey = RGBColor(110, 110, 110);
        c.draw_series(
            modes
                .iter()
                .filter(|f| **f <= y1)
                .map(|f| PathElement::new(vec![(0.0, *f), (x1, *f)], grey.stroke_width(1))),
        )
        .map_err(err)?
        .label("natural frequency")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], grey));
        for (k, kind) in kinds.iter().enumerate() {
            let col = colour(k);
            c.draw_series(excitations.iter().filter(|e| &e.kind == kind).map(|e| {
                PathElement::new(
                    vec![(0.0, 0.0), (x1, e.hz_per_rotor_rpm * x1)],
                    col.stroke_width(1),
                )
            }))
            .map_err(err)?
            .label(format!("{kind} excitation"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], col));
        }
        let flagged = colour(5);
        c.draw_series(
            crossings
                .iter()
                .filter(|x| x.0 <= y1 && !x.2)
                .map(|(f, n, _)| Circle::new((*n, *f), 4, BLACK.stroke_width(1))),
        )
        .map_err(err)?
        .label("crossing in the operating range")
        .legend(|(x, y)| Circle::new((x + 8, y), 4, BLACK.stroke_width(1)));
        c.draw_series(
            crossings
                .iter()
                .filter(|x| x.0 <= y1 && x.2)
                .map(|(f, n, _)| Circle::new((*n, *f), 6, flagged.filled())),
        )
        .map_err(err)?
        .label("flagged: within the margin of rated speed")
        .legend(move |(x, y)| Circle::new((x + 8, y), 5, flagged.filled()));
        legend(&mut c, SeriesLabelPosition::UpperLeft, 12)?;
        Ok(())
    })
}

/// Realised values per case (points) against a target line over the wind-speed bins.
pub fn wind(
    title: &str,
    y_desc: &str,
    points: &[(f64, f64)],
    target: Option<(&str, Vec<(f64, f64)>)>,
) -> Result<String> {
    let (x0, x1) = bounds(points.iter().map(|p| p.0));
    let (y0, y1) = bounds(
        points
            .iter()
            .map(|p| p.1)
            .chain(target.iter().flat_map(|t| t.1.iter().map(|p| p.1))),
    );
    let (x0, x1) = lin_range(x0, x1);
    let (y0, y1) = lin_range(y0.min(0.0), y1);
    svg((440, 320), |root| {
        let mut c = chart(root, title, 14, [10, 40, 60])
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        c.configure_mesh()
            .x_desc("wind-speed bin (m/s)")
            .y_desc(y_desc)
            .y_label_formatter(&|y| sci(*y))
            .draw()
            .map_err(err)?;
        let col = colour(0);
        c.draw_series(points.iter().map(|p| Circle::new(*p, 3, col.filled())))
            .map_err(err)?
            .label("realised, per case")
            .legend(move |(x, y)| Circle::new((x + 8, y), 3, col.filled()));
        if let Some((name, line)) = target {
            let t = colour(5);
            c.draw_series(LineSeries::new(line, t.stroke_width(2)))
                .map_err(err)?
                .label(name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 16, y)], t.stroke_width(2))
                });
        }
        legend(&mut c, SeriesLabelPosition::UpperLeft, 12)?;
        Ok(())
    })
}
