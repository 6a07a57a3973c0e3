//! A run's OpenFAST exports read as OpenFAST's users read them: the `.out` by line number, as
//! MLife and other readers that count lines do (names on line 7, units on line 8), and the
//! `.outb` by a reader written here from the published layout (reference 4.3), both against
//! the run's own series.parquet.

mod common;
use common::*;

/// Prints the .outb's FileID, channel and sample counts, the .out's row count and the
/// description; the time's deviation from series.parquet's and the .outb's; and per channel the
/// .out's name (line 7) and unit (line 8), the largest deviation of the .outb (int16) from the
/// .out (11 digits), the channel's packing level ((max - min) / 65535) and its largest value.
const READ_BY_LAYOUT: &str = r#"
import sys, struct, numpy as np, pyarrow.parquet as pq
run, case = sys.argv[1], sys.argv[2]
lines = open(f"{run}/openfast/{case}.out").read().split("\n")
names, units = lines[6].split(), lines[7].split()
rows = np.array([[float(v) for v in l.split()] for l in lines[8:] if l.strip()])
b = open(f"{run}/openfast/{case}.outb", "rb").read()
file_id, = struct.unpack_from("<h", b, 0); p = 2
name_len = 10
if file_id == 4:
    name_len, = struct.unpack_from("<h", b, p); p += 2
nc, nt = struct.unpack_from("<ii", b, p); p += 8
t0, dt = struct.unpack_from("<dd", b, p); p += 16
scl = np.frombuffer(b, "<f4", nc, p); p += 4 * nc
off = np.frombuffer(b, "<f4", nc, p); p += 4 * nc
nd, = struct.unpack_from("<i", b, p); p += 4
desc = b[p:p + nd].decode(); p += nd
bnames = [b[p + i * name_len:p + (i + 1) * name_len].decode().strip() for i in range(nc + 1)]; p += (nc + 1) * name_len
bunits = [b[p + i * name_len:p + (i + 1) * name_len].decode().strip() for i in range(nc + 1)]; p += (nc + 1) * name_len
packed = np.frombuffer(b, "<i2", nt * nc, p).reshape(nt, nc); p += 2 * nt * nc
assert p == len(b), (p, len(b))
values = (packed - off.astype(np.float64)) / scl.astype(np.float64)
print("header", file_id, nc, nt, len(rows), repr(desc))
s = pq.read_table(f"{run}/series").to_pandas()
s = s[s.case_id == case]
t_run = np.sort(s[s.channel == s.channel.iloc[0]].t_s.to_numpy())
print("time", abs(rows[:, 0] - (t_run - t_run[0] + rows[0, 0])).max(), abs(t0 + dt * np.arange(nt) - rows[:, 0]).max())
for k, (name, unit) in enumerate(zip(names[1:], units[1:])):
    assert bnames[k + 1] == name and bunits[k + 1] == unit, (bnames, bunits, names, units)
    level = (values[:, k].max() - values[:, k].min()) / 65535 or 1.0
    text = rows[:, k + 1]
    print("channel", name, unit, abs(values[:, k] - text).max(), level, np.abs(text).max())
"#;

#[test]
fn openfast_exports_read_by_their_published_layout() {
    if python_with("pyarrow, numpy").is_none() {
        return;
    }
    // The channels OpenFAST has, under its names, and one it has not.
    let run = run_study(
        "openfast-files",
        "nrel5mw-steady",
        &[
            "--series",
            "all",
            "--set",
            "study.duration_s=5",
            "--set",
            "study.transient_s=4",
            "--set",
            "series.openfast=true",
            "--set",
            "series.openfast_binary=true",
            "--set",
            "series.channels=[\"aero_torque_nm\",\"generator_torque_nm\",\"rotor_speed_rpm\",\"generator_speed_rpm\",\"hss_torque_nm\",\"hss_mesh_force_n\"]",
            "--set",
            "series.spectra=[]",
        ],
    );
    let case = "LC0-DT1-ws16-s1";
    let out = python(READ_BY_LAYOUT, &[run.to_str().unwrap(), case]);
    let line = |tag: &str| -> Vec<String> {
        out.lines()
            .filter(|l| l.starts_with(tag))
            .map(String::from)
            .collect()
    };
    let header: Vec<String> = line("header ")[0]
        .split_whitespace()
        .map(String::from)
        .collect();
    // hss_mesh_force_n keeps its name, longer than 10 characters: FileID 4, which gives the
    // name length, so nothing is cut.
    assert_eq!(&header[1..5], ["4", "6", "2000", "2000"], "{out}");
    assert!(out.contains(&format!("case {case}")), "{out}");
    let time: Vec<f64> = line("time ")[0]
        .split_whitespace()
        .skip(1)
        .map(|v| v.parse().unwrap())
        .collect();
    // Sixteen digits of time in the .out; the .outb's start and step in f64.
    assert!(time[0] < 1e-9 && time[1] < 1e-9, "{out}");
    let channels = line("channel ");
    let mut want = vec![
        ("RtAeroMxh", "(N-m)"),
        ("GenTq", "(kN-m)"),
        ("RotSpeed", "(rpm)"),
        ("GenSpeed", "(rpm)"),
        ("HSShftTq", "(kN-m)"),
        ("hss_mesh_force_n", "(N)"),
    ];
    let mut got = vec![];
    for l in &channels {
        let v: Vec<&str> = l.split_whitespace().collect();
        got.push((v[1], v[2]));
        let [deviation, level, largest]: [f64; 3] =
            std::array::from_fn(|i| v[3 + i].parse().unwrap());
        // The int16 .outb against the 11-digit .out: half a packing level, plus what the f32
        // ColScl and ColOff of the format carry, 6e-8 of the value each (it dominates where a
        // channel barely moves, as the rotor speed in steady wind).
        assert!(
            deviation <= 0.51 * level + 2e-7 * largest,
            "{}: {deviation} against a level of {level}: {out}",
            v[1]
        );
    }
    got.sort();
    want.sort();
    assert_eq!(got, want, "{out}");
    // drivelanes reads the .outb back with the same channels.
    let o = drivelanes(&[
        "inspect",
        run.join(format!("openfast/{case}.outb")).to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["samples"], 2000);
    assert_eq!(j["channels"].as_array().unwrap().len(), 6);
}
