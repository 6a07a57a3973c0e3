//! The report's charts, written as SVG by hand so that every part says what it is: the plot
//! area carries its axis ranges (`data-x0` ...), every drawn datum is `class="data"` with a
//! `<title>` that a browser shows on hover, and legends sit outside the plot area, right of it.
//! Axes are sized to cover what is drawn. Text is at least [`FONT_PX`] pixels. Colours are the
//! Okabe-Ito palette (Okabe and Ito 2008, "Color Universal Design"), distinguishable under the
//! common colour-vision deficiencies; the spectrogram uses a viridis-like ramp for the same
//! reason.

use std::fmt::Write as _;

/// Tick labels, legend and axis titles.
pub const FONT_PX: f64 = 13.0;
const TITLE_PX: f64 = 15.0;
/// A generous average glyph width of sans-serif at FONT_PX, to size label areas.
const CHAR_PX: f64 = 0.62 * FONT_PX;

const PALETTE: [&str; 8] = [
    "#0072b2", // blue
    "#e69f00", // orange
    "#009e73", // bluish green
    "#cc79a7", // reddish purple
    "#56b4e9", // sky blue
    "#d55e00", // vermillion
    "#f0e442", // yellow
    "#000000", // black
];

pub fn colour(i: usize) -> &'static str {
    PALETTE[i % PALETTE.len()]
}

/// A viridis-like ramp, t in [0, 1].
pub fn ramp(t: f64) -> String {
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
    format!(
        "#{:02x}{:02x}{:02x}",
        lerp(a.0, b.0),
        lerp(a.1, b.1),
        lerp(a.2, b.2)
    )
}

pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scale {
    Linear,
    Log,
}

/// One axis: its title, its range (which covers what is drawn) and its scale.
#[derive(Debug, Clone)]
pub struct Axis {
    pub title: String,
    pub lo: f64,
    pub hi: f64,
    pub scale: Scale,
}

fn finite_bounds(values: impl Iterator<Item = f64>, positive: bool) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && (!positive || *v > 0.0))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    (lo <= hi).then_some((lo, hi))
}

/// A step of 1, 2, 2.5 or 5 times a power of ten near `span / 5`.
fn nice_step(span: f64) -> f64 {
    let raw = span / 5.0;
    let p = 10f64.powf(raw.log10().floor());
    let m = raw / p;
    let k = if m <= 1.0 {
        1.0
    } else if m <= 2.0 {
        2.0
    } else if m <= 2.5 {
        2.5
    } else if m <= 5.0 {
        5.0
    } else {
        10.0
    };
    k * p
}

impl Axis {
    /// A linear axis from the ticks at or beyond the values' extremes, so that every value
    /// lies inside it.
    pub fn linear(title: &str, values: impl Iterator<Item = f64>) -> Axis {
        let (lo, hi) = finite_bounds(values, false).unwrap_or((0.0, 1.0));
        let (lo, hi) = if hi > lo {
            (lo, hi)
        } else {
            let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
            (lo - d, hi + d)
        };
        let step = nice_step(hi - lo);
        Axis {
            title: title.into(),
            lo: (lo / step).floor() * step,
            hi: (hi / step).ceil() * step,
            scale: Scale::Linear,
        }
    }

    /// [`Axis::linear`] with room beyond the extremes, for markers drawn at them.
    pub fn linear_padded(title: &str, values: impl Iterator<Item = f64>) -> Axis {
        let v: Vec<f64> = values.collect();
        let (lo, hi) = finite_bounds(v.iter().copied(), false).unwrap_or((0.0, 1.0));
        let pad = 0.03 * (hi - lo).max(1e-12 * hi.abs().max(1.0));
        // A quantity that is never negative (a speed, a frequency, a wind) gets no negative axis.
        let floor = if lo >= 0.0 { 0.0 } else { f64::NEG_INFINITY };
        Axis::linear(title, [(lo - pad).max(floor), hi + pad].into_iter())
    }

    /// A log axis over the whole decades that hold the positive values.
    pub fn log(title: &str, values: impl Iterator<Item = f64>) -> Axis {
        let (lo, hi) = finite_bounds(values, true).unwrap_or((1.0, 10.0));
        let (a, mut b) = (lo.log10().floor(), hi.log10().ceil());
        if b <= a {
            b = a + 1.0;
        }
        Axis {
            title: title.into(),
            lo: 10f64.powf(a),
            hi: 10f64.powf(b),
            scale: Scale::Log,
        }
    }

    /// Where `v` falls along the axis, 0 at `lo` and 1 at `hi`.
    fn frac(&self, v: f64) -> f64 {
        match self.scale {
            Scale::Linear => (v - self.lo) / (self.hi - self.lo),
            Scale::Log => (v.log10() - self.lo.log10()) / (self.hi.log10() - self.lo.log10()),
        }
    }

    /// Tick values and labels, all inside the range.
    fn ticks(&self) -> Vec<(f64, String)> {
        match self.scale {
            Scale::Linear => {
                let step = nice_step(self.hi - self.lo);
                let first = (self.lo / step - 1e-9).ceil() as i64;
                let last = (self.hi / step + 1e-9).floor() as i64;
                (first..=last)
                    .map(|k| {
                        let v = k as f64 * step;
                        (v, number_label(v, step))
                    })
                    .collect()
            }
            Scale::Log => {
                let (a, b) = (
                    self.lo.log10().round() as i32,
                    self.hi.log10().round() as i32,
                );
                let every = ((b - a) as f64 / 8.0).ceil().max(1.0) as i32;
                (a..=b)
                    .filter(|e| (e - a) % every == 0)
                    .map(|e| (10f64.powi(e), decade_label(e)))
                    .collect()
            }
        }
    }
}

fn number_label(v: f64, step: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let mag = v.abs().max(step.abs());
    if (1e-3..1e6).contains(&mag) {
        let p = step.log10().floor();
        // 2.5 needs a decimal, 25 none.
        let decimals = (-p).max(0.0) as usize + usize::from(step_has_half(step) && p <= 0.0);
        format!("{v:.decimals$}")
    } else {
        let s = format!("{v:.3e}");
        // 2.500e5 -> 2.5e5
        match s.split_once('e') {
            Some((m, e)) => {
                let m = m.trim_end_matches('0').trim_end_matches('.');
                format!("{m}e{e}")
            }
            None => s,
        }
    }
}

/// A step like 2.5 or 0.25 needs one decimal more than its power of ten.
fn step_has_half(step: f64) -> bool {
    let m = step / 10f64.powf(step.log10().floor());
    (m - 2.5).abs() < 1e-9
}

fn decade_label(e: i32) -> String {
    match e {
        0 => "1".into(),
        1 => "10".into(),
        2 => "100".into(),
        -1 => "0.1".into(),
        -2 => "0.01".into(),
        _ => format!("1e{e}"),
    }
}

/// What a legend entry's key looks like.
#[derive(Debug, Clone)]
pub enum Key {
    Line(String),
    Dashed(String),
    Dot(String),
    Box(String),
}

/// One drawn thing, in data coordinates.
#[derive(Debug, Clone)]
pub enum Mark {
    /// A polyline through the points.
    Line {
        colour: String,
        width: f64,
        points: Vec<(f64, f64)>,
        title: String,
    },
    /// A point each, with its own hover text.
    Dots {
        colour: String,
        radius: f64,
        hollow: bool,
        points: Vec<(f64, f64)>,
        titles: Vec<String>,
    },
    /// A rectangle between two corners (bars, the spectrogram's cells; `title` empty for none).
    Rect {
        colour: String,
        from: (f64, f64),
        to: (f64, f64),
        title: String,
    },
    /// An interval: a line between two points with end ticks across it.
    Whisker {
        from: (f64, f64),
        to: (f64, f64),
        title: String,
    },
    /// A reference line across the whole plot area at x (vertical) or y (horizontal); its
    /// label shows on hover and, with `written`, beside a vertical line's top.
    Rule {
        vertical: bool,
        at: f64,
        colour: String,
        dashed: bool,
        label: String,
        written: bool,
    },
    /// A shaded x-range across the plot area's height.
    Band {
        from: f64,
        to: f64,
        colour: String,
        title: String,
    },
}

/// A chart: title, size, axes, what is drawn, legend, and optional row names in place of the
/// y-axis ticks (row i centred at y = i + 0.5, the first row at the top).
#[derive(Debug, Clone)]
pub struct Chart {
    pub title: String,
    pub width: f64,
    pub height: f64,
    pub x: Axis,
    pub y: Axis,
    pub marks: Vec<Mark>,
    pub legend: Vec<(Key, String)>,
    pub rows: Option<Vec<String>>,
}

fn text_px(s: &str) -> f64 {
    s.chars().count() as f64 * CHAR_PX
}

fn num(v: f64) -> String {
    format!("{:.1}", v)
}

impl Chart {
    pub fn new(title: &str, size: (f64, f64), x: Axis, y: Axis) -> Chart {
        Chart {
            title: title.into(),
            width: size.0,
            height: size.1,
            x,
            y,
            marks: vec![],
            legend: vec![],
            rows: None,
        }
    }

    /// The plot area's left, top, right and bottom edges, px.
    fn frame(&self) -> (f64, f64, f64, f64) {
        let tick_w = match &self.rows {
            Some(rows) => rows.iter().map(|r| text_px(r)).fold(0.0, f64::max),
            None => self
                .y
                .ticks()
                .iter()
                .map(|t| text_px(&t.1))
                .fold(0.0, f64::max),
        };
        let y_title = if self.rows.is_some() {
            0.0
        } else {
            FONT_PX + 10.0
        };
        let left = 10.0 + y_title + tick_w + 8.0;
        let legend_w = self
            .legend
            .iter()
            .map(|(_, t)| text_px(t) + 30.0)
            .fold(0.0, f64::max);
        let right = self.width - 12.0 - if legend_w > 0.0 { legend_w + 16.0 } else { 0.0 };
        let top = 10.0 + TITLE_PX + 14.0;
        let bottom = self.height - (FONT_PX + 8.0) - (FONT_PX + 12.0);
        (left, top, right.max(left + 40.0), bottom.max(top + 40.0))
    }

    /// The SVG, inline-ready.
    pub fn svg(&self) -> String {
        let (l, t, r, b) = self.frame();
        let px = |x: f64| l + self.x.frac(x) * (r - l);
        let py = |y: f64| b - self.y.frac(y) * (b - t);
        let mut s = String::new();
        let _ = write!(
            s,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\" font-size=\"{FONT_PX}\">",
            w = self.width,
            h = self.height
        );
        let _ = write!(
            s,
            "<rect width=\"{}\" height=\"{}\" fill=\"white\"/>",
            self.width, self.height
        );
        let _ = write!(
            s,
            "<text class=\"title\" x=\"{}\" y=\"{}\" text-anchor=\"middle\" font-size=\"{TITLE_PX}\">{}</text>",
            num(0.5 * (l + r)),
            num(10.0 + TITLE_PX),
            esc(&self.title)
        );
        // The plot area, with what its axes span, for whoever checks the drawing.
        let _ = write!(
            s,
            "<rect class=\"plot-area\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#444\" data-x0=\"{}\" data-x1=\"{}\" data-y0=\"{}\" data-y1=\"{}\" data-x-scale=\"{:?}\" data-y-scale=\"{:?}\"/>",
            num(l),
            num(t),
            num(r - l),
            num(b - t),
            self.x.lo,
            self.x.hi,
            self.y.lo,
            self.y.hi,
            self.x.scale,
            self.y.scale
        );
        s.push_str("<g class=\"axes\" stroke=\"#ddd\">");
        for (v, _) in self.x.ticks() {
            let x = px(v);
            let _ = write!(
                s,
                "<line x1=\"{0}\" x2=\"{0}\" y1=\"{1}\" y2=\"{2}\"/>",
                num(x),
                num(t),
                num(b)
            );
        }
        if self.rows.is_none() {
            for (v, _) in self.y.ticks() {
                let y = py(v);
                let _ = write!(
                    s,
                    "<line x1=\"{}\" x2=\"{}\" y1=\"{2}\" y2=\"{2}\"/>",
                    num(l),
                    num(r),
                    num(y)
                );
            }
        }
        s.push_str("</g><g class=\"tick-labels\" fill=\"#222\">");
        for (v, label) in self.x.ticks() {
            let _ = write!(
                s,
                "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
                num(px(v)),
                num(b + FONT_PX + 4.0),
                esc(&label)
            );
        }
        match &self.rows {
            Some(rows) => {
                for (i, name) in rows.iter().enumerate() {
                    let y = py(rows.len() as f64 - i as f64 - 0.5);
                    let _ = write!(
                        s,
                        "<text x=\"{}\" y=\"{}\" text-anchor=\"end\" dominant-baseline=\"middle\">{}</text>",
                        num(l - 6.0),
                        num(y),
                        esc(name)
                    );
                }
            }
            None => {
                for (v, label) in self.y.ticks() {
                    let _ = write!(
                        s,
                        "<text x=\"{}\" y=\"{}\" text-anchor=\"end\" dominant-baseline=\"middle\">{}</text>",
                        num(l - 6.0),
                        num(py(v)),
                        esc(&label)
                    );
                }
            }
        }
        s.push_str("</g>");
        let _ = write!(
            s,
            "<text class=\"axis-title\" x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
            num(0.5 * (l + r)),
            num(self.height - 8.0),
            esc(&self.x.title)
        );
        if self.rows.is_none() {
            let (x, y) = (10.0 + FONT_PX, 0.5 * (t + b));
            let _ = write!(
                s,
                "<text class=\"axis-title\" x=\"{0}\" y=\"{1}\" text-anchor=\"middle\" transform=\"rotate(-90 {0} {1})\">{2}</text>",
                num(x),
                num(y),
                esc(&self.y.title)
            );
        }
        for m in &self.marks {
            self.mark(&mut s, m, (l, t, r, b), &px, &py);
        }
        self.legend_svg(&mut s, r + 16.0, t);
        s.push_str("</svg>");
        s
    }

    fn mark(
        &self,
        s: &mut String,
        m: &Mark,
        (l, t, r, b): (f64, f64, f64, f64),
        px: &dyn Fn(f64) -> f64,
        py: &dyn Fn(f64) -> f64,
    ) {
        match m {
            Mark::Line {
                colour,
                width,
                points,
                title,
            } => {
                if points.is_empty() {
                    return;
                }
                let pts: Vec<String> = points
                    .iter()
                    .map(|&(x, y)| format!("{},{}", num(px(x)), num(py(y))))
                    .collect();
                let _ = write!(
                    s,
                    "<polyline class=\"data\" points=\"{}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"{width}\"><title>{}</title></polyline>",
                    pts.join(" "),
                    esc(title)
                );
            }
            Mark::Dots {
                colour,
                radius,
                hollow,
                points,
                titles,
            } => {
                for (i, &(x, y)) in points.iter().enumerate() {
                    let fill = if *hollow { "white" } else { colour.as_str() };
                    let _ = write!(
                        s,
                        "<circle class=\"data\" cx=\"{}\" cy=\"{}\" r=\"{radius}\" fill=\"{fill}\" stroke=\"{colour}\" stroke-width=\"1.5\"><title>{}</title></circle>",
                        num(px(x)),
                        num(py(y)),
                        esc(titles.get(i).map_or("", String::as_str))
                    );
                }
            }
            Mark::Rect {
                colour,
                from,
                to,
                title,
            } => {
                let (x0, x1) = (px(from.0).min(px(to.0)), px(from.0).max(px(to.0)));
                let (y0, y1) = (py(from.1).min(py(to.1)), py(from.1).max(py(to.1)));
                let _ = write!(
                    s,
                    "<rect class=\"data\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{colour}\">",
                    num(x0),
                    num(y0),
                    num((x1 - x0).max(0.5)),
                    num((y1 - y0).max(0.5))
                );
                if !title.is_empty() {
                    let _ = write!(s, "<title>{}</title>", esc(title));
                }
                s.push_str("</rect>");
            }
            Mark::Whisker { from, to, title } => {
                let (x0, y0, x1, y1) = (px(from.0), py(from.1), px(to.0), py(to.1));
                let horizontal = (y1 - y0).abs() < (x1 - x0).abs();
                let cap = |x: f64, y: f64| {
                    if horizontal {
                        format!("M{},{}V{}", num(x), num(y - 4.0), num(y + 4.0))
                    } else {
                        format!("M{},{}H{}", num(x - 4.0), num(y), num(x + 4.0))
                    }
                };
                let _ = write!(
                    s,
                    "<path class=\"data\" d=\"M{},{}L{},{}{}{}\" stroke=\"#222\" stroke-width=\"1.2\" fill=\"none\"><title>{}</title></path>",
                    num(x0),
                    num(y0),
                    num(x1),
                    num(y1),
                    cap(x0, y0),
                    cap(x1, y1),
                    esc(title)
                );
            }
            Mark::Rule {
                vertical,
                at,
                colour,
                dashed,
                label,
                written,
            } => {
                let dash = if *dashed {
                    " stroke-dasharray=\"6 4\""
                } else {
                    ""
                };
                if *vertical {
                    let x = px(*at);
                    let _ = write!(
                        s,
                        "<line class=\"rule\" x1=\"{0}\" x2=\"{0}\" y1=\"{1}\" y2=\"{2}\" stroke=\"{colour}\" stroke-width=\"1.5\"{dash}><title>{3}</title></line>",
                        num(x),
                        num(t),
                        num(b),
                        esc(label)
                    );
                    if *written {
                        let _ = write!(
                            s,
                            "<text class=\"rule-label\" x=\"{}\" y=\"{}\" fill=\"{colour}\">{}</text>",
                            num(x + 4.0),
                            num(t + FONT_PX + 2.0),
                            esc(label)
                        );
                    }
                } else {
                    let y = py(*at);
                    let _ = write!(
                        s,
                        "<line class=\"rule\" x1=\"{}\" x2=\"{}\" y1=\"{2}\" y2=\"{2}\" stroke=\"{colour}\" stroke-width=\"1.2\"{dash}><title>{3}</title></line>",
                        num(l),
                        num(r),
                        num(y),
                        esc(label)
                    );
                }
            }
            Mark::Band {
                from,
                to,
                colour,
                title,
            } => {
                let (x0, x1) = (px(*from), px(*to));
                let _ = write!(
                    s,
                    "<rect class=\"band\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{colour}\" fill-opacity=\"0.15\"><title>{}</title></rect>",
                    num(x0.min(x1)),
                    num(t),
                    num((x1 - x0).abs()),
                    num(b - t),
                    esc(title)
                );
            }
        }
    }

    fn legend_svg(&self, s: &mut String, x: f64, top: f64) {
        if self.legend.is_empty() {
            return;
        }
        s.push_str("<g class=\"legend\">");
        for (i, (key, text)) in self.legend.iter().enumerate() {
            let y = top + 8.0 + i as f64 * (FONT_PX + 8.0);
            match key {
                Key::Line(c) | Key::Dashed(c) => {
                    let dash = if matches!(key, Key::Dashed(_)) {
                        " stroke-dasharray=\"6 4\""
                    } else {
                        ""
                    };
                    let _ = write!(
                        s,
                        "<line x1=\"{}\" x2=\"{}\" y1=\"{2}\" y2=\"{2}\" stroke=\"{c}\" stroke-width=\"2\"{dash}/>",
                        num(x),
                        num(x + 20.0),
                        num(y)
                    );
                }
                Key::Dot(c) => {
                    let _ = write!(
                        s,
                        "<circle cx=\"{}\" cy=\"{}\" r=\"4\" fill=\"{c}\"/>",
                        num(x + 10.0),
                        num(y)
                    );
                }
                Key::Box(c) => {
                    let _ = write!(
                        s,
                        "<rect x=\"{}\" y=\"{}\" width=\"16\" height=\"10\" fill=\"{c}\"/>",
                        num(x + 2.0),
                        num(y - 5.0)
                    );
                }
            }
            let _ = write!(
                s,
                "<text x=\"{}\" y=\"{}\" dominant-baseline=\"middle\">{}</text>",
                num(x + 26.0),
                num(y),
                esc(text)
            );
        }
        s.push_str("</g>");
    }
}

/// A legend alone, for a grid of small multiples that share it.
pub fn legend_strip(entries: &[(Key, String)]) -> String {
    let width: f64 = entries.iter().map(|(_, t)| text_px(t) + 46.0).sum::<f64>() + 10.0;
    let mut s = String::new();
    let _ = write!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"28\" viewBox=\"0 0 {w} 28\" font-family=\"sans-serif\" font-size=\"{FONT_PX}\"><g class=\"legend\">",
        w = num(width)
    );
    let mut x = 6.0;
    for (key, text) in entries {
        let c = match key {
            Key::Line(c) | Key::Dashed(c) | Key::Dot(c) | Key::Box(c) => c,
        };
        let _ = write!(
            s,
            "<line x1=\"{}\" x2=\"{}\" y1=\"14\" y2=\"14\" stroke=\"{c}\" stroke-width=\"3\"/><text x=\"{}\" y=\"14\" dominant-baseline=\"middle\">{}</text>",
            num(x),
            num(x + 20.0),
            num(x + 26.0),
            esc(text)
        );
        x += text_px(text) + 46.0;
    }
    s.push_str("</g></svg>");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_cover_their_values_with_ticks_inside() {
        let a = Axis::linear("x", [-17.3, 4.2, 0.0].into_iter());
        assert!(a.lo <= -17.3 && a.hi >= 4.2, "{a:?}");
        assert!(a.ticks().iter().all(|(v, _)| *v >= a.lo && *v <= a.hi));
        assert!(a.ticks().len() >= 3);
        let l = Axis::log("d", [3.4, 2e-7, 0.0, -1.0].into_iter());
        assert_eq!((l.lo, l.hi), (1e-7, 10.0));
        let labels: Vec<String> = l.ticks().into_iter().map(|t| t.1).collect();
        assert_eq!(labels.first().unwrap(), "1e-7");
        assert_eq!(labels.last().unwrap(), "10");
        // A constant stays drawable.
        let c = Axis::linear("c", std::iter::once(5.0));
        assert!(c.lo < 5.0 && c.hi > 5.0);
    }

    #[test]
    fn a_datum_sits_where_its_value_says() {
        let mut c = Chart::new(
            "t",
            (400.0, 300.0),
            Axis::linear("x", [0.0, 10.0].into_iter()),
            Axis::log("y", [1.0, 100.0].into_iter()),
        );
        c.marks.push(Mark::Dots {
            colour: colour(0).into(),
            radius: 3.0,
            hollow: false,
            points: vec![(5.0, 10.0)],
            titles: vec!["mid".into()],
        });
        let (l, t, r, b) = c.frame();
        let svg = c.svg();
        let want = format!(
            "cx=\"{}\" cy=\"{}\"",
            num(0.5 * (l + r)),
            num(0.5 * (t + b))
        );
        assert!(svg.contains(&want), "{want} in {svg}");
        assert!(svg.contains("<title>mid</title>"));
    }

    #[test]
    fn tick_labels_read_as_numbers() {
        assert_eq!(number_label(2.5, 2.5), "2.5");
        assert_eq!(number_label(20000.0, 5000.0), "20000");
        assert_eq!(number_label(225000.0, 25000.0), "225000");
        assert_eq!(number_label(0.25, 0.25), "0.25");
        assert_eq!(number_label(2.5e6, 5e5), "2.5e6");
    }
}
