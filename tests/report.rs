//! `drivelanes report`: the HTML page of the default study (cut to 14 s) leads with the verdict,
//! has every section and a drawn SVG per figure, its damage table is the lifetime table cell for
//! cell; in headless Chromium it renders to pictures that are not blank, and its DOM shows every
//! datum inside its axes, no legend over the data, hover titles and no text under 12 px; bad
//! input is refused without output.

mod common;

use common::{drivelanes, rows, run_study, temp_path, text};
use parquet::record::Field;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The default study, 14 s per case (4 s after its 10 s transient), series for the three LC1
/// DT1 seed-1 cases, with `--report`: run once for every test here.
fn run() -> &'static PathBuf {
    static RUN: OnceLock<PathBuf> = OnceLock::new();
    RUN.get_or_init(|| {
        run_study(
            "report",
            "nrel5mw-ripple",
            &[
                "--backend",
                "cpu",
                "--set",
                "matrix.seeds=3",
                "--set",
                "study.duration_s=14",
                "--series",
                "design=LC1,variant=DT1,seed=1",
                "--report",
            ],
        )
    })
}

fn html() -> String {
    std::fs::read_to_string(run().join("report.html")).unwrap()
}

/// The text between each `open` and the next `close`.
fn between<'a>(s: &'a str, open: &str, close: &str) -> Vec<&'a str> {
    let mut out = vec![];
    let mut rest = s;
    while let Some(i) = rest.find(open) {
        let after = &rest[i + open.len()..];
        let j = after.find(close).expect("a closing tag");
        out.push(&after[..j]);
        rest = &after[j + close.len()..];
    }
    out
}

#[test]
fn every_section_and_a_drawn_svg_per_figure() {
    let h = html();
    for id in [
        "verdict",
        "summary",
        "damage",
        "damage-table",
        "ldd",
        "series",
        "spectra",
        "campbell",
        "wind",
    ] {
        assert_eq!(
            h.matches(&format!("<section id=\"{id}\">")).count(),
            1,
            "section {id}"
        );
    }
    // Self-contained: nothing fetched from elsewhere.
    for external in ["http://", "https://", "src=\""] {
        let hits: Vec<&str> = h
            .match_indices(external)
            .map(|(i, _)| &h[i.saturating_sub(40)..(i + 60).min(h.len())])
            .filter(|ctx| !ctx.contains("xmlns=\"http://www.w3.org/2000/svg\""))
            .collect();
        assert!(hits.is_empty(), "external reference: {hits:?}");
    }
    let figures = between(&h, "<figure>", "</figure>");
    for (i, fig) in figures.iter().enumerate() {
        let svg = between(fig, "<svg", "</svg>");
        // One SVG, or one per verdict panel, each wrapped and named by its line.
        let panels = fig.matches("class=\"verdict-panel\"").count();
        assert_eq!(svg.len(), panels.max(1), "figure {i}: one SVG per chart");
        for svg in &svg {
            // A chart: its plot area with its axis ranges, and data drawn in it.
            assert_eq!(svg.matches("class=\"plot-area\"").count(), 1, "figure {i}");
            assert!(svg.contains("class=\"data\""), "figure {i} draws no data");
            assert!(svg.contains("<text"), "figure {i} has labels");
        }
        let caption = between(fig, "<figcaption>", "</figcaption>");
        assert!(
            caption.len() == 1 && caption[0].len() > 20,
            "figure {i} caption"
        );
    }
    let in_section = |id: &str| {
        let s = between(&h, &format!("<section id=\"{id}\">"), "</section>");
        s[0].matches("<figure>").count()
    };
    // Two variants: a verdict chart, a damage chart and a Campbell diagram each.
    assert_eq!(in_section("verdict"), 2);
    assert_eq!(in_section("damage"), 2);
    assert_eq!(in_section("campbell"), 2);
    // Of the 6 + 6 + 1 gear meshes and 6 bearings with load-duration distributions, the 9 whose
    // designs differ most, the others named.
    assert_eq!(in_section("ldd"), 9);
    // The life-limiting bearing (hs_a) and the HSS mesh (of the most damaged root, hss_pinion)
    // are drawn whatever their designs' spread.
    assert!(
        h.contains("the 9 of 19 components, first the baseline's most damaged (")
            && h.contains("then those whose designs differ most"),
        "{}",
        between(&h, "<section id=\"ldd\">", "</p>")[0]
    );
    let ldd = between(&h, "<section id=\"ldd\">", "</section>")[0];
    for pinned in ["hs_a", "hss_mesh"] {
        assert!(
            ldd.contains(&format!(">{pinned}</text>")),
            "no {pinned} panel"
        );
    }
    // Three series cases; per case the channels that vary (wind, speed, torques, mesh force,
    // and pitch at 16 m/s).
    assert!(in_section("series") >= 15, "{}", in_section("series"));
    // One spectrum per series case; the default study's speed varies by less than 10 %, so no
    // spectrogram.
    assert_eq!(in_section("spectra"), 3);
    assert_eq!(in_section("wind"), 2);
    // The summary's case count.
    assert!(h.contains("54 in all: 54 ok"));
    assert!(!run().join("report.html.partial").exists());
}

#[test]
fn damage_table_equals_lifetime_parquet() {
    let h = html();
    let table = between(
        &h,
        "<table class=\"sortable\" id=\"damage-values\">",
        "</table>",
    );
    assert_eq!(table.len(), 1);
    let heads: Vec<&str> = between(table[0], "<th", "</th>")
        .into_iter()
        .map(|t| t.rsplit('>').next().unwrap())
        .collect();
    let body = between(table[0], "<tbody>", "</tbody>")[0];
    let html_rows = between(body, "<tr>", "</tr>");
    let parquet = rows(&run().join("lifetime/data.parquet"));
    assert_eq!(html_rows.len(), parquet.len());
    assert_eq!(
        parquet.len(),
        3 * 2 * 32,
        "designs x variants x component-modes"
    );
    let mut numbers = 0;
    for (i, (tr, row)) in html_rows.iter().zip(&parquet).enumerate() {
        let cells = between(tr, "<td", "</td>");
        assert_eq!(cells.len(), heads.len(), "row {i}");
        for (head, cell) in heads.iter().zip(&cells) {
            let shown = cell.rsplit('>').next().unwrap();
            match &row[*head] {
                Field::Str(s) => assert_eq!(shown, s, "row {i} {head}"),
                Field::Null => assert_eq!(shown, "–", "row {i} {head}"),
                field => {
                    let value = match field {
                        Field::Double(v) => *v,
                        Field::Long(v) => *v as f64,
                        other => panic!("{head} is {other:?}"),
                    };
                    // The exact value travels in data-value: bit for bit.
                    let exact: f64 = between(cell, "data-value=\"", "\"")[0].parse().unwrap();
                    assert_eq!(exact.to_bits(), value.to_bits(), "row {i} {head}");
                    // The shown text is the value to the digits it shows: half a unit in the
                    // fourth decimal of the mantissa (or of a percentage) at most.
                    let shown_value: f64 = shown.parse().unwrap();
                    let tol = if head.ends_with("_pct") {
                        0.005
                    } else {
                        5e-5 * value.abs()
                    };
                    assert!(
                        (shown_value - value).abs() <= tol * (1.0 + 1e-12),
                        "row {i} {head}: shows {shown} for {value}"
                    );
                    numbers += 1;
                }
            }
        }
    }
    // Every row shows at least its equivalent load, load change and seed count, and every gear
    // and bearing row its damage: four numbers a row on average or more, all compared above.
    assert!(numbers >= 4 * parquet.len(), "{numbers}");
}

/// Decodes an 8-bit RGB or RGBA PNG with Python's zlib and prints, for each band of argv[2]
/// rows, the share of pixels that differ from the most common colour and how many colours
/// there are.
const PNG_STATS: &str = r#"
import sys, zlib, struct, collections
data = open(sys.argv[1], 'rb').read()
assert data[:8] == b'\x89PNG\r\n\x1a\n'
pos, idat = 8, b''
while pos < len(data):
    n, kind = struct.unpack('>I4s', data[pos:pos + 8])
    body = data[pos + 8:pos + 8 + n]
    if kind == b'IHDR':
        w, h, depth, ctype = struct.unpack('>IIBB', body[:10])
    elif kind == b'IDAT':
        idat += body
    pos += 12 + n
assert depth == 8 and ctype in (2, 6), (depth, ctype)
bpp = 3 if ctype == 2 else 4
raw = zlib.decompress(idat)
stride = w * bpp
prev = bytearray(stride)
band = int(sys.argv[2])
counts = collections.Counter()
for y in range(h):
    if y % band == 0 and y:
        print(1 - counts.most_common(1)[0][1] / (w * band), len(counts))
        counts = collections.Counter()
    f = raw[y * (stride + 1)]
    line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
    if f == 1:
        for i in range(bpp, stride): line[i] = (line[i] + line[i - bpp]) & 255
    elif f == 2:
        for i in range(stride): line[i] = (line[i] + prev[i]) & 255
    elif f == 3:
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            line[i] = (line[i] + ((a + prev[i]) >> 1)) & 255
    elif f == 4:
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            p = a + b - c
            pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
            pr = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            line[i] = (line[i] + pr) & 255
    for x in range(0, stride, bpp):
        counts[bytes(line[x:x + 3])] += 1
    prev = line
print(1 - counts.most_common(1)[0][1] / (w * (h - (h - 1) // band * band)), len(counts))
"#;

fn chromium() -> Option<&'static str> {
    let found = ["chromium", "chromium-browser"].into_iter().find(|c| {
        std::process::Command::new(c)
            .arg("--version")
            .output()
            .is_ok_and(|o| o.status.success())
    });
    if found.is_none() {
        if std::env::var("DRIVELANES_REQUIRE_CHROMIUM").as_deref() == Ok("1") {
            panic!("DRIVELANES_REQUIRE_CHROMIUM=1 but no chromium is on PATH");
        }
        eprintln!("skipped: chromium is not installed");
    }
    found
}

const HEADLESS: &[&str] = &[
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--hide-scrollbars",
];

#[test]
fn chromium_renders_the_report_with_the_verdict_first() {
    let Some(chromium) = chromium() else { return };
    // Headless Chromium draws a scrolled page blank, so the page is taken whole, 1000 px wide,
    // down to 4000 px, and read band by band as a reader scrolls through it.
    let shot = temp_path("report-shot").with_extension("png");
    let url = format!("file://{}", run().join("report.html").display());
    let o = std::process::Command::new(chromium)
        .args(HEADLESS)
        .args([
            "--window-size=1000,4000",
            &format!("--screenshot={}", shot.display()),
            &url,
        ])
        .output()
        .unwrap();
    assert!(o.status.success() && shot.exists(), "{}", text(&o));
    let o = std::process::Command::new("python3")
        .args(["-c", PNG_STATS, shot.to_str().unwrap(), "1000"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let bands: Vec<(f64, usize)> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(|l| {
            let mut it = l.split_whitespace();
            (
                it.next().unwrap().parse().unwrap(),
                it.next().unwrap().parse().unwrap(),
            )
        })
        .collect();
    assert_eq!(bands.len(), 4);
    // Each 1000 px holds text, tables and coloured charts: a few percent of the pixels are ink
    // and anti-aliased text alone brings dozens of greys. A blank or failed band is one colour.
    for (i, (inked, colours)) in bands.iter().enumerate() {
        assert!(
            *inked > 0.02,
            "band {i}: only {inked} of it differs from the background"
        );
        assert!(*colours > 50, "band {i}: only {colours} colours");
    }
    // What those first bands are: the verdict (table and charts) and the damage charts.
    let dom = dom_check(chromium, &html());
    assert_eq!(dom["sections"][0], "verdict", "{dom}");
    assert_eq!(dom["first_figure_in"], "verdict", "{dom}");
}

/// Renders `page` with tests/report/dom_check.js appended and returns what the script found.
fn dom_check(chromium: &str, page: &str) -> serde_json::Value {
    let script = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/report/dom_check.js"),
    )
    .unwrap();
    let file = temp_path("report-dom").with_extension("html");
    std::fs::write(
        &file,
        page.replace("</body>", &format!("<script>{script}</script></body>")),
    )
    .unwrap();
    let o = std::process::Command::new(chromium)
        .args(HEADLESS)
        .args([
            "--window-size=1000,1000",
            "--dump-dom",
            &format!("file://{}", file.display()),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let dom = String::from_utf8_lossy(&o.stdout).to_string();
    let found = between(&dom, "<pre id=\"dom-check\">", "</pre>");
    let json = found.last().expect("the check ran").replace("&quot;", "\"");
    let json = json
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&");
    serde_json::from_str(&json).unwrap_or_else(|e| panic!("{e}: {json}"))
}

#[test]
fn every_datum_is_inside_its_axes_and_clear_of_the_legends() {
    let Some(chromium) = chromium() else { return };
    let h = html();
    let dom = dom_check(chromium, &h);
    let figures = between(&h, "<figure>", "</figure>").len() as u64;
    // A chart per figure at least (the verdict's figures hold a panel per line), and the LDD
    // grid's shared legend strip.
    assert!(dom["charts"].as_u64().unwrap() >= figures, "{dom}");
    assert!(dom["data"].as_u64().unwrap() >= figures, "{dom}");
    assert!(dom["legends"].as_u64().unwrap() >= 10, "{dom}");
    assert_eq!(dom["problem_count"], 0, "{dom}");
    assert!(dom["min_font_px"].as_f64().unwrap() >= 12.0, "{dom}");
    // DT1 LC1's +0.93 % root change has an interval of 0.007 percentage points: on its own
    // panel's scale it spans at least 20 px (on one axis from 0 to +35 % it was under 1 px).
    let root = dom["verdict_intervals_px"]["DT1 LC1 HSS pinion root (hss_pinion)"]
        .as_f64()
        .unwrap_or_else(|| panic!("no DT1 LC1 root panel: {}", dom["verdict_intervals_px"]));
    assert!(root >= 20.0, "the root change's interval spans {root} px");
    // Speeds, frequencies and wind bins are never negative, nor their axes.
    for a in dom["axes"].as_array().unwrap() {
        let t = a["text"].as_str().unwrap();
        let (x0, y0) = (a["x0"].as_f64().unwrap(), a["y0"].as_f64().unwrap());
        if t.contains("rotor speed (rpm)") {
            assert!(x0 >= 0.0 && y0 >= 0.0, "Campbell axes from {x0}, {y0}: {t}");
        }
        if t.contains("wind-speed bin (m/s)") {
            assert!(x0 >= 0.0, "wind-speed axis from {x0}: {t}");
        }
    }

    // The check itself, on the same page with one legend moved onto its plot: it says so.
    let planted = h.replacen(
        "<g class=\"legend\">",
        "<g class=\"legend\" transform=\"translate(-400 40)\">",
        1,
    );
    let dom = dom_check(chromium, &planted);
    let problems = dom["problems"].to_string();
    assert!(
        dom["problem_count"].as_u64().unwrap() > 0 && problems.contains("legend"),
        "{dom}"
    );
}

#[test]
fn report_command_rewrites_and_refuses_bad_input() {
    // The report command on the finished run gives the same page as `run --report`.
    let again = temp_path("report-again").with_extension("html");
    let o = drivelanes(&[
        "report",
        run().to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(std::fs::read_to_string(&again).unwrap(), html());

    let missing = temp_path("report-missing");
    let o = drivelanes(&["report", missing.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("is not a folder"), "{}", text(&o));

    // A folder that is not a finished run: no manifest, and nothing written into it.
    let empty = temp_path("report-empty");
    std::fs::create_dir_all(&empty).unwrap();
    let o = drivelanes(&["report", empty.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("no _manifest.json"), "{}", text(&o));
    assert_eq!(std::fs::read_dir(&empty).unwrap().count(), 0);

    // --report with --shard is refused before anything runs.
    let o = drivelanes(&[
        "run",
        "--shard",
        "1/2",
        "--report",
        "--out",
        "/nonexistent/x",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(!Path::new("/nonexistent/x").exists());
}

#[test]
fn a_sharded_run_reports_its_parts_together() {
    // The default study cut to 11 s, in two shards with series for one case, aggregated: the
    // page counts both parts' cases and its damage table is the aggregated lifetime.parquet.
    let dir = temp_path("report-sharded");
    for shard in ["1/2", "2/2"] {
        let o = drivelanes(&[
            "run",
            "--shard",
            shard,
            "--out",
            dir.to_str().unwrap(),
            "-q",
            "--backend",
            "cpu",
            "--set",
            "matrix.seeds=2",
            "--set",
            "study.duration_s=11",
            "--series",
            "LC2-DT2-ws16-s2",
        ]);
        assert!(o.status.success(), "{}", text(&o));
    }
    // Before aggregation there is no lifetime table to report.
    let o = drivelanes(&["report", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("drivelanes aggregate"), "{}", text(&o));
    let o = drivelanes(&["aggregate", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    let o = drivelanes(&["report", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    let h = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(h.contains("36 in all: 36 ok"), "both parts' cases");
    assert!(h.contains("<dt>parts</dt><dd>2</dd>"));
    let table = between(&h, "id=\"damage-values\">", "</table>")[0];
    let body = between(table, "<tbody>", "</tbody>")[0];
    assert_eq!(
        between(body, "<tr>", "</tr>").len(),
        rows(&dir.join("lifetime/data.parquet")).len()
    );
    // The one series case, found in whichever part ran it.
    assert!(h.contains("<h3>LC2-DT2-ws16-s2 "));
}

#[test]
fn an_emergency_stop_is_drawn_around_its_event_with_a_spectrogram() {
    // emergency-stop's braked case at rated wind, cut to 24 s: the brake comes on at
    // brake_start_s = 20.1 s and the rotor runs down from 12.3 rpm, so the traces start 2 s
    // before it and the mesh force gets a spectrogram.
    let out = run_study(
        "report-estop",
        "emergency-stop",
        &[
            "--backend",
            "cpu",
            "--set",
            "study.duration_s=24",
            "--cases",
            "variant=DT1,wind_speed_mps=11.4",
            "--series",
            "fault=estop",
            "--report",
        ],
    );
    let h = std::fs::read_to_string(out.join("report.html")).unwrap();
    let series = between(&h, "<section id=\"series\">", "</section>")[0];
    let captions = between(series, "<figcaption>", "</figcaption>");
    assert!(!captions.is_empty());
    for c in &captions {
        // Series samples are 1 ms block means, stamped at their start.
        assert!(c.contains("around the event, 18.10 s to 24.00 s"), "{c}");
    }
    let spectra = between(&h, "<section id=\"spectra\">", "</section>")[0];
    let figures = between(spectra, "<figure>", "</figure>");
    let spectrogram: Vec<&&str> = figures
        .iter()
        .filter(|f| f.contains("<figcaption>Spectrogram of hss_mesh_force_n "))
        .collect();
    assert_eq!(spectrogram.len(), 1);
    // 48 segments x 64 bands, each a datum, and the five-step colour key.
    assert_eq!(
        spectrogram[0].matches("<rect class=\"data\"").count(),
        48 * 64
    );
    assert!(spectrogram[0].contains("4 decades below"));
}
