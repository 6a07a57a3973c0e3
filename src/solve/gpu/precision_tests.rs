//! Tests of the default precision choice: f64 by default only on data-centre adapters that
//! support shader f64, from adapter records built by hand (no adapter needed).

use super::AdapterRecord;
use crate::solve::Precision;

fn adapter(name: &str, device_type: &str, shader_f64: bool) -> AdapterRecord {
    AdapterRecord {
        name: name.into(),
        driver: String::new(),
        driver_info: String::new(),
        backend_api: "Vulkan".into(),
        device_type: device_type.into(),
        shader_f64,
    }
}

#[test]
fn f64_by_default_only_on_data_centre_parts_that_have_it() {
    let cases = [
        ("NVIDIA H100 80GB HBM3", "DiscreteGpu", true, Precision::F64),
        ("NVIDIA H200", "DiscreteGpu", true, Precision::F64),
        ("AMD Instinct MI300X", "DiscreteGpu", true, Precision::F64),
        (
            "NVIDIA H100 80GB HBM3",
            "DiscreteGpu",
            false,
            Precision::F32,
        ),
        (
            "NVIDIA GeForce RTX 4090",
            "DiscreteGpu",
            true,
            Precision::F32,
        ),
        (
            "llvmpipe (LLVM 15.0.6, 256 bits)",
            "Cpu",
            true,
            Precision::F32,
        ),
    ];
    for (name, kind, f64_, want) in cases {
        assert_eq!(
            adapter(name, kind, f64_).default_precision(),
            want,
            "{name}"
        );
    }
}
