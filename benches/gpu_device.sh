#!/usr/bin/env bash
# The GPU figures on a lent machine, in one short call that builds nothing there.
#
# Here (once per build):   bash benches/gpu_device.sh prepare
#   builds the release binary and copies it to .device/, and fetches the Vulkan loader
#   (libvulkan1) as a .deb into .device/gl/ for a machine that has the NVIDIA driver but no
#   loader. .device/ is ignored by git.
# There (the command of the call, carrying .device):
#   bash benches/gpu_device.sh measure "$OUT"
#   unpacks the loader, lists the Vulkan devices, and runs `drivelanes gpu-survey`: DT1 batches
#   of 8k, 32k, 131k and 1M lanes in f32 and f64, the same on the CPU at 8k lanes, and the
#   default study on the GPU, written to OUT/gpu-survey.json (about two minutes on an H100).
set -euo pipefail
cd "$(dirname "$0")/.."
case "${1:-}" in
prepare)
    cargo build --release --quiet
    mkdir -p .device/gl
    grep -qx '/.device/' .git/info/exclude 2>/dev/null || echo '/.device/' >> .git/info/exclude
    cp target/release/drivelanes .device/
    lists="$(mktemp -d)"
    mkdir -p "$lists/partial"
    o="-oAPT::Architecture=amd64 -oAPT::Architectures=amd64 -oDir::State::Lists=$lists"
    apt-get $o update -q > /dev/null
    (cd .device/gl && apt-get $o download libvulkan1 > /dev/null)
    ls -l .device .device/gl
    ;;
measure)
    out="${2:?measure OUT}"
    if ! ldconfig -p | grep -q libvulkan.so.1; then
        for f in .device/gl/*.deb; do dpkg -x "$f" /; done
        ldconfig
    fi
    if [ -z "${VK_DRIVER_FILES:-}" ] && [ -f /usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json ]; then
        export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
    fi
    nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.max.sm --format=csv > "$out/nvidia-smi.csv" 2>&1 || true
    export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp}"
    ./.device/drivelanes gpu-survey --out "$out/gpu-survey.json" 2> "$out/gpu-survey.log"
    cat "$out/gpu-survey.json"
    ;;
*)
    sed -n '2,13p' "$0"
    exit 2
    ;;
esac
