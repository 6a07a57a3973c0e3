//! `drivelanes adapters`: the GPU adapters wgpu finds, with their f64 support.

use crate::error::Result;
use std::process::ExitCode;

pub fn command() -> Result<ExitCode> {
    let found = crate::solve::gpu::list_adapters();
    if found.is_empty() {
        println!("no adapters found (a Vulkan driver is needed; Debian: apt install mesa-vulkan-drivers libvulkan1)");
    }
    for a in found {
        println!(
            "{}  (f64: {})",
            a.describe(),
            if a.shader_f64 { "yes" } else { "no" }
        );
    }
    Ok(ExitCode::SUCCESS)
}
