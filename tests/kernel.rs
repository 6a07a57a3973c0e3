//! The generated WGSL kernel, checked without an adapter: naga (wgpu's shader compiler front
//! end) parses and validates the kernel of every variant of every shipped scenario in both
//! precisions, so that CPU-only CI still proves the kernels compile; and the host's uniform
//! block matches the kernel's `Params` struct member by member.

use drivelanes::pipeline::prepare;
use drivelanes::solve::gpu::codegen::{generate, Specialisation};
use drivelanes::solve::Precision;

fn validate(src: &str, what: &str) -> naga::Module {
    let module = naga::front::wgsl::parse_str(src)
        .unwrap_or_else(|e| panic!("{what}: {}", e.emit_to_string(src)));
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{what}: {}", e.emit_to_string(src)));
    module
}

fn shipped_scenarios() -> Vec<std::path::PathBuf> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios");
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    v
}

#[test]
fn every_shipped_scenarios_kernel_passes_naga_validation() {
    let scenarios = shipped_scenarios();
    assert!(scenarios.len() >= 10, "{scenarios:?}");
    let mut kernels = 0;
    for path in &scenarios {
        let prep = prepare(Some(path.to_str().unwrap()), &[], None, None)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let plan = &prep.plan;
        let spec = Specialisation {
            steps_per_sample: plan.steps_per_wind_sample,
            series_every: plan.series_every.max(1),
            rainflow_channels: plan.rainflow_channels.clone(),
            rainflow_every: plan.rainflow_every.max(1),
        };
        for v in &prep.variants {
            for precision in [Precision::F32, Precision::F64] {
                let src = generate(&v.model.program, precision, &spec);
                let what = format!("{} {} {}", path.display(), v.name, precision.name());
                validate(&src, &what);
                kernels += 1;
            }
        }
    }
    println!("{kernels} kernels validated");
}

/// The uniform block the host writes (solve::gpu::Params, 16 u32) against the kernel's struct:
/// the same members at the same offsets, so that a field added on one side only fails here.
#[test]
fn params_layout_matches_the_kernel() {
    let prep = prepare(None, &[], None, None).unwrap();
    let spec = Specialisation {
        steps_per_sample: prep.plan.steps_per_wind_sample,
        series_every: 1,
        rainflow_channels: vec![],
        rainflow_every: 1,
    };
    let src = generate(&prep.variants[0].model.program, Precision::F32, &spec);
    let module = validate(&src, "default study");
    let params = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some("Params"))
        .expect("the kernel declares Params")
        .1;
    let naga::TypeInner::Struct { members, span } = &params.inner else {
        panic!("Params is a struct");
    };
    let kernel: Vec<(String, u32)> = members
        .iter()
        .map(|m| (m.name.clone().unwrap(), m.offset))
        .collect();
    let host = drivelanes::solve::gpu::params_layout();
    assert_eq!(*span as usize, host.size, "size of Params");
    let host: Vec<(String, u32)> = host
        .fields
        .iter()
        .map(|(n, o)| (n.to_string(), *o as u32))
        .collect();
    assert_eq!(kernel, host);
}
