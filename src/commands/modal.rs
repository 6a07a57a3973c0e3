//! `drivelanes modal`: the linearised model of each variant at its operating point (mean mesh
//! stiffness, no backlash, every mesh in contact), its modes, and the Campbell check of the
//! excitations against them; written as Parquet, printed as tables or JSON.

use crate::error::{Error, Result};
use crate::model::campbell::{self, Crossing, Excitation, OperatingRange};
use crate::model::modal::{self, Mode};
use crate::output::layout::RunFolder;
use crate::output::{tables, utc_now, Column, TableWriter};
use crate::pipeline::prepare;
use std::path::{Path, PathBuf};

pub use crate::model::campbell::MESH_HARMONICS;

#[derive(clap::Args, Debug)]
pub struct ModalArgs {
    pub scenario: String,
    /// Only this variant (default: every variant of the study).
    #[arg(long)]
    pub variant: Option<String>,
    /// Output folder for the modes, mode_shapes and campbell tables (one dataset folder each)
    /// (default: results/<study>/modal-<UTC timestamp>/).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print {"modes", "excitations", "crossings"} as JSON (keyed by variant when several).
    #[arg(long)]
    pub json: bool,
    /// A crossing within this many percent of rated speed is flagged.
    #[arg(long, default_value_t = 5.0, allow_negative_numbers = true, value_parser = super::args::zero_or_more)]
    pub margin: f64,
    /// Override a study key, e.g. --set study.duration_s=10 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = crate::scenario::parse_override)]
    pub set: Vec<(String, String)>,
}

pub fn command(a: ModalArgs) -> Result<std::process::ExitCode> {
    let r = modal(
        &a.scenario,
        &a.set,
        a.variant.as_deref(),
        a.out.as_deref(),
        a.margin,
    )?;
    if a.json {
        println!("{}", report_json(&r));
    } else {
        print!("{}", report_text(&r));
    }
    Ok(std::process::ExitCode::SUCCESS)
}

/// The modes and the Campbell crossings of each variant as the terminal shows them.
pub fn report_text(r: &ModalReport) -> String {
    use std::fmt::Write as _;
    let mut o = String::new();
    let _ = writeln!(
        o,
        "tables modes/, mode_shapes/ and campbell/ in {}",
        r.out.display()
    );
    for v in &r.variants {
        let _ = writeln!(o);
        let _ = writeln!(
            o,
            "variant {}: {} DOFs; operating range {:.2} to {:.2} rpm at the rotor (rated)",
            v.variant,
            v.dof_names.len(),
            v.range.min_rpm,
            v.range.rated_rpm
        );
        for m in &v.meshes {
            let _ = writeln!(o, "mesh {}", m.describe());
        }
        let _ = writeln!(o, "generator damping: {}", v.generator_damping);
        let _ = writeln!(
            o,
            "{:>4} {:>12} {:>8}  dominant DOFs (kinetic energy)",
            "mode", "f [Hz]", "zeta"
        );
        for (k, (m, l)) in v.modes.iter().zip(&v.labels).enumerate() {
            let _ = writeln!(
                o,
                "{k:>4} {:>12.3} {:>8.4}  {l}",
                m.frequency_hz, m.damping_ratio
            );
        }
        let near = v.crossings.iter().filter(|x| x.near_rated).count();
        let _ = writeln!(o);
        let _ = writeln!(
            o,
            "{} crossings inside the operating range (+- {} %), {near} within {} % of rated speed:",
            v.crossings.len(),
            r.margin_pct,
            r.margin_pct
        );
        let _ = writeln!(
            o,
            "{:<28} {:>4} {:>12} {:>12} {:>10}",
            "excitation", "mode", "f mode [Hz]", "speed [rpm]", "margin"
        );
        for x in &v.crossings {
            let _ = writeln!(
                o,
                "{:<28} {:>4} {:>12.3} {:>12.3} {:>9.2}%{}",
                x.excitation,
                x.mode,
                x.mode_frequency_hz,
                x.speed_rpm,
                x.margin_pct,
                if x.near_rated { "  <- near rated" } else { "" }
            );
        }
    }
    o
}

pub struct VariantModes {
    pub variant: String,
    pub dof_names: Vec<String>,
    pub modes: Vec<Mode>,
    /// What the generator model adds to the linearisation, as a sentence (included or not, why).
    pub generator_damping: String,
    pub labels: Vec<String>,
    pub excitations: Vec<Excitation>,
    pub range: OperatingRange,
    pub crossings: Vec<Crossing>,
    /// The stages' mesh stiffnesses that the linearisation takes the means of.
    pub meshes: Vec<crate::model::MeshLaw>,
}

pub struct ModalReport {
    pub study: String,
    pub out: PathBuf,
    pub margin_pct: f64,
    pub variants: Vec<VariantModes>,
}

/// Analyses the study's variants (or one) and writes the modes, mode_shapes and campbell tables
/// to `out` (default `results/<study>/modal-<UTC>/`), each as `out/<table>/data.parquet`.
pub fn modal(
    scenario: &str,
    overrides: &[(String, String)],
    variant: Option<&str>,
    out: Option<&Path>,
    margin_pct: f64,
) -> Result<ModalReport> {
    if !(margin_pct.is_finite() && margin_pct > 0.0 && margin_pct < 100.0) {
        return Err(Error::Usage(format!(
            "--margin {margin_pct}: give a percentage between 0 and 100 (exclusive)"
        )));
    }
    let prep = prepare(Some(scenario), overrides, None, None)?;
    let names: Vec<&str> = prep.variants.iter().map(|v| v.name.as_str()).collect();
    if let Some(v) = variant {
        if !names.contains(&v) {
            return Err(Error::Usage(format!(
                "--variant {v}: the study's variants are {}",
                names.join(", ")
            )));
        }
    }
    let mut variants = vec![];
    for v in prep
        .variants
        .iter()
        .filter(|v| variant.is_none_or(|n| n == v.name))
    {
        let a = &v.model;
        let (damper, generator_damping) = modal::generator_damping(&a.program);
        let modes = modal::damped_modes(&a.program, damper.as_slice());
        let labels = modes
            .iter()
            .map(|m| modal::mode_label(m, &a.dof_names))
            .collect();
        let excitations = campbell::excitations(a, &a.ripple.excited, MESH_HARMONICS);
        let range = OperatingRange::of(a);
        let crossings = campbell::crossings(&excitations, &modes, range, margin_pct);
        variants.push(VariantModes {
            variant: v.name.clone(),
            dof_names: a.dof_names.clone(),
            modes,
            generator_damping,
            labels,
            excitations,
            range,
            crossings,
            meshes: a.mesh_laws.clone(),
        });
    }
    let study = prep.study.base.study.name.clone();
    let out = match out {
        Some(p) => p.to_path_buf(),
        None => PathBuf::from("results")
            .join(&study)
            .join(format!("modal-{}", utc_now().0)),
    };
    std::fs::create_dir_all(&out).map_err(|e| Error::output(&out, e))?;
    let meta = vec![
        (
            "drivelanes.version".to_string(),
            env!("CARGO_PKG_VERSION").to_string(),
        ),
        ("drivelanes.study".to_string(), study.clone()),
        (
            "drivelanes.scenario_sha256".to_string(),
            prep.study.hash.clone(),
        ),
        (
            "drivelanes.modal".to_string(),
            serde_json::json!({
                "linearisation": "mean mesh stiffness, no backlash, every mesh in contact",
                "damping": "modal projection phi^T C phi / (2 omega) of the springs' and meshes' damping; with the generator's torque-speed slope (an induction machine's slip law) the complex eigenvalues of the damped first-order system instead",
                "generator_damping": variants
                    .iter()
                    .map(|v| (v.variant.clone(), v.generator_damping.clone()))
                    .collect::<std::collections::BTreeMap<_, _>>(),
                "margin_pct": margin_pct,
                "mesh_harmonics": MESH_HARMONICS,
            })
            .to_string(),
        ),
    ];
    write_tables(&out, &meta, &variants)?;
    Ok(ModalReport {
        study,
        out,
        margin_pct,
        variants,
    })
}

fn write_tables(out: &Path, meta: &[(String, String)], variants: &[VariantModes]) -> Result<()> {
    let (mut mv, mut mi, mut mf, mut md, mut ml) = (vec![], vec![], vec![], vec![], vec![]);
    let (mut sv, mut si, mut sd, mut sa, mut se) = (vec![], vec![], vec![], vec![], vec![]);
    let mut c: [Vec<String>; 3] = Default::default();
    let mut ch: Vec<i64> = vec![];
    let mut cf: [Vec<f64>; 4] = Default::default();
    let mut co: [Vec<Option<f64>>; 4] = Default::default();
    let mut cn: Vec<i64> = vec![];
    for v in variants {
        for (k, (m, label)) in v.modes.iter().zip(&v.labels).enumerate() {
            mv.push(v.variant.clone());
            mi.push(k as i64);
            mf.push(m.frequency_hz);
            md.push(m.damping_ratio);
            ml.push(label.clone());
            for (i, name) in v.dof_names.iter().enumerate() {
                sv.push(v.variant.clone());
                si.push(k as i64);
                sd.push(name.clone());
                sa.push(m.shape[i]);
                se.push(m.energy[i]);
            }
        }
        for e in &v.excitations {
            let mine: Vec<&Crossing> = v
                .crossings
                .iter()
                .filter(|x| x.excitation == e.name)
                .collect();
            let rows: Vec<Option<&Crossing>> = if mine.is_empty() {
                vec![None]
            } else {
                mine.into_iter().map(Some).collect()
            };
            for x in rows {
                c[0].push(v.variant.clone());
                c[1].push(e.name.clone());
                c[2].push(e.kind.to_string());
                ch.push(e.harmonic as i64);
                cf[0].push(e.hz_per_rotor_rpm);
                cf[1].push(e.frequency_hz(v.range.rated_rpm));
                cf[2].push(v.range.rated_rpm);
                cf[3].push(v.range.min_rpm);
                co[0].push(x.map(|x| x.mode as f64));
                co[1].push(x.map(|x| x.mode_frequency_hz));
                co[2].push(x.map(|x| x.speed_rpm));
                co[3].push(x.map(|x| x.margin_pct));
                cn.push(i64::from(x.is_some_and(|x| x.near_rated)));
            }
        }
    }
    let mut t = TableWriter::create(
        &RunFolder::whole(out).table("modes"),
        "modes",
        tables::MODES,
        meta,
    )?;
    t.write(&[
        Column::Str(mv),
        Column::I64(mi),
        Column::F64(mf),
        Column::F64(md),
        Column::Str(ml),
    ])?;
    t.finish()?;
    let mut t = TableWriter::create(
        &RunFolder::whole(out).table("mode_shapes"),
        "mode_shapes",
        tables::MODE_SHAPES,
        meta,
    )?;
    t.write(&[
        Column::Str(sv),
        Column::I64(si),
        Column::Str(sd),
        Column::F64(sa),
        Column::F64(se),
    ])?;
    t.finish()?;
    let [c0, c1, c2] = c;
    let [f0, f1, f2, f3] = cf;
    let [o0, o1, o2, o3] = co;
    let mut t = TableWriter::create(
        &RunFolder::whole(out).table("campbell"),
        "campbell",
        tables::CAMPBELL,
        meta,
    )?;
    t.write(&[
        Column::Str(c0),
        Column::Str(c1),
        Column::Str(c2),
        Column::I64(ch),
        Column::F64(f0),
        Column::F64(f1),
        Column::F64(f2),
        Column::F64(f3),
        Column::OptF64(o0),
        Column::OptF64(o1),
        Column::OptF64(o2),
        Column::OptF64(o3),
        Column::I64(cn),
    ])?;
    t.finish()?;
    Ok(())
}

/// The JSON of one variant: modes, excitations at rated speed, crossings.
pub fn variant_json(v: &VariantModes) -> serde_json::Value {
    serde_json::json!({
        "generator_damping": v.generator_damping,
        "meshes": v.meshes.iter().map(|m| m.to_json()).collect::<Vec<_>>(),
        "modes": v.modes.iter().zip(&v.labels).map(|(m, l)| serde_json::json!({
            "frequency_hz": m.frequency_hz,
            "damping_ratio": m.damping_ratio,
            "label": l,
        })).collect::<Vec<_>>(),
        "excitations": v.excitations.iter().map(|e| serde_json::json!({
            "name": e.name,
            "frequency_hz_at_rated": e.frequency_hz(v.range.rated_rpm),
        })).collect::<Vec<_>>(),
        "crossings": v.crossings.iter().map(|x| serde_json::json!({
            "excitation": x.excitation,
            "mode": x.mode,
            "speed_rpm": x.speed_rpm,
            "margin_pct": x.margin_pct,
        })).collect::<Vec<_>>(),
    })
}

/// `--json`: the variant's object when there is one, else an object keyed by variant.
pub fn report_json(r: &ModalReport) -> serde_json::Value {
    if r.variants.len() == 1 {
        return variant_json(&r.variants[0]);
    }
    serde_json::Value::Object(
        r.variants
            .iter()
            .map(|v| (v.variant.clone(), variant_json(v)))
            .collect(),
    )
}
