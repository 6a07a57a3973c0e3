//! The adapters wgpu finds, as the manifest and the notices describe them, and the precision a
//! run takes on each.

use serde::Serialize;

/// What the manifest records of the adapter a run used.
#[derive(Clone, Debug, Serialize)]
pub struct AdapterRecord {
    pub name: String,
    pub driver: String,
    pub driver_info: String,
    /// The graphics API wgpu drives it through (Vulkan, Metal, Dx12).
    pub backend_api: String,
    pub device_type: String,
    pub shader_f64: bool,
}

/// Data-centre GPUs, whose f64 units run at half (or a third of) their f32 rate: an NVIDIA
/// Tesla/Hopper/Blackwell or AMD Instinct part by its name. Consumer and workstation parts run
/// f64 at 1/32 to 1/64 of f32, where f32 and the shadow check are the better choice.
const FULL_RATE_F64_PARTS: &[&str] = &[
    "H100", "H200", "H800", "GH200", "A100", "A800", "A30", "V100", "P100", "B100", "B200",
    "GB200", "MI100", "MI210", "MI250", "MI300",
];

impl AdapterRecord {
    /// The precision a run takes here unless told: f64 where the adapter has SHADER_F64 and is
    /// a data-centre part with full-rate f64 (its f64 costs at most twice f32 and needs no
    /// shadow check), f32 otherwise, software adapters included (they test the f32 kernel).
    pub fn default_precision(&self) -> crate::solve::Precision {
        let full_rate = FULL_RATE_F64_PARTS
            .iter()
            .any(|p| self.name.to_ascii_uppercase().contains(p));
        if self.shader_f64 && full_rate && !self.is_software() {
            crate::solve::Precision::F64
        } else {
            crate::solve::Precision::F32
        }
    }

    pub(super) fn of(a: &wgpu::Adapter) -> Self {
        let i = a.get_info();
        AdapterRecord {
            name: i.name,
            driver: i.driver,
            driver_info: i.driver_info,
            backend_api: format!("{:?}", i.backend),
            device_type: format!("{:?}", i.device_type),
            shader_f64: a.features().contains(wgpu::Features::SHADER_F64),
        }
    }
    /// One line for notices and error messages.
    pub fn describe(&self) -> String {
        format!(
            "{} ({}, {}, {})",
            self.name,
            if self.device_type == "Cpu" {
                "software".to_string()
            } else {
                self.device_type.clone()
            },
            self.backend_api,
            if self.driver_info.is_empty() {
                self.driver.clone()
            } else {
                format!("{} {}", self.driver, self.driver_info)
            }
        )
    }
    pub fn is_software(&self) -> bool {
        self.device_type == "Cpu"
    }
}

pub(super) fn all_adapters() -> (wgpu::Instance, Vec<wgpu::Adapter>) {
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let backends = wgpu::Backends::from_env().unwrap_or(wgpu::Backends::PRIMARY);
    let adapters = pollster::block_on(instance.enumerate_adapters(backends));
    (instance, adapters)
}

/// Every adapter wgpu finds, described.
pub fn list_adapters() -> Vec<AdapterRecord> {
    all_adapters().1.iter().map(AdapterRecord::of).collect()
}
