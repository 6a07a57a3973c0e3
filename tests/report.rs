//! `drivelanes report`: the HTML page of the default study (cut to 14 s) has every section and a
//! drawn SVG per figure, its damage table is lifetime.parquet cell for cell, headless Chromium
//! renders it to a picture that is not blank, and bad input is refused without output.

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
                "matrix.seeds=2",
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
        assert_eq!(svg.len(), 1, "figure {i} holds one SVG");
        let drawn = ["<polyline", "<rect", "<circle", "<line", "<path"]
            .iter()
            .map(|e| svg[0].matches(e).count())
            .sum::<usize>();
        // A frame and a background alone are a handful of elements; a plot has axes, ticks
        // and data.
        assert!(drawn > 20, "figure {i} draws {drawn} elements");
        assert!(svg[0].contains("<text"), "figure {i} has labels");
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
    // Two variants: a damage chart and a Campbell diagram each.
    assert_eq!(in_section("damage"), 2);
    assert_eq!(in_section("campbell"), 2);
    // 6 + 6 + 1 gear meshes and 6 bearings with load-duration distributions.
    assert_eq!(in_section("ldd"), 19);
    // Three series cases; per case the channels that vary (wind, speed, torques, mesh force,
    // and pitch at 16 m/s).
    assert!(in_section("series") >= 15, "{}", in_section("series"));
    // One spectrum per series case; the default study's speed varies by less than 10 %, so no
    // spectrogram.
    assert_eq!(in_section("spectra"), 3);
    assert_eq!(in_section("wind"), 2);
    // The summary's case count.
    assert!(h.contains("36 in all: 36 ok"));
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

/// Decodes an 8-bit RGB or RGBA PNG with Python's zlib and prints the share of pixels that
/// differ from the most common colour, and how many colours there are.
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
counts = collections.Counter()
for y in range(h):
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
total = w * h
print(1 - counts.most_common(1)[0][1] / total, len(counts))
"#;

#[test]
fn chromium_renders_the_report() {
    let chromium = ["chromium", "chromium-browser"].into_iter().find(|c| {
        std::process::Command::new(c)
            .arg("--version")
            .output()
            .is_ok_and(|o| o.status.success())
    });
    let Some(chromium) = chromium else {
        if std::env::var("DRIVELANES_REQUIRE_CHROMIUM").as_deref() == Ok("1") {
            panic!("DRIVELANES_REQUIRE_CHROMIUM=1 but no chromium is on PATH");
        }
        eprintln!("skipped: chromium is not installed");
        return;
    };
    let shot = temp_path("report-shot").with_extension("png");
    let url = format!("file://{}", run().join("report.html").display());
    let o = std::process::Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            "--window-size=800,1000",
            &format!("--screenshot={}", shot.display()),
            &url,
        ])
        .output()
        .unwrap();
    assert!(o.status.success() && shot.exists(), "{}", text(&o));
    let o = std::process::Command::new("python3")
        .args(["-c", PNG_STATS, shot.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    let mut it = out.split_whitespace();
    let inked: f64 = it.next().unwrap().parse().unwrap();
    let colours: usize = it.next().unwrap().parse().unwrap();
    // The first 1000 px hold the title, the summary and the top of the damage chart: text and
    // coloured bars cover a few percent of the page, and anti-aliased text alone brings
    // dozens of greys. A blank or failed page is one colour.
    assert!(
        inked > 0.02,
        "only {inked} of the screenshot differs from the background"
    );
    assert!(colours > 50, "only {colours} colours");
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
    let body = between(&h, "<tbody>", "</tbody>")[0];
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
        .filter(|f| f.contains("<figcaption>Spectrogram of hss_mesh_force_n"))
        .collect();
    assert_eq!(spectrogram.len(), 1);
    // 48 segments x 64 bands, and the colour key's 40 steps.
    assert!(spectrogram[0].matches("<rect").count() >= 48 * 64 + 40);
}
