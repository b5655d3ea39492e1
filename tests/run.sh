#!/usr/bin/env bash
# Every test of safe-lirl. Installs what the tests need when it is missing (Mesa's software
# Vulkan driver for the headless renderer), then runs formatting, lints and the test suite in
# release mode (the claims tests simulate whole 50 s runs).
set -euo pipefail
cd "$(dirname "$0")/.."

need_apt=()
[ -e /usr/share/vulkan/icd.d/lvp_icd.x86_64.json ] || ls /usr/share/vulkan/icd.d/lvp_icd*.json >/dev/null 2>&1 || need_apt+=(mesa-vulkan-drivers)
ldconfig -p 2>/dev/null | grep -q libvulkan.so.1 || need_apt+=(libvulkan1)
if [ ${#need_apt[@]} -gt 0 ]; then
  echo "installing: ${need_apt[*]}"
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${need_apt[@]}"
fi

export WGPU_BACKEND="${WGPU_BACKEND:-vulkan}"
cargo fmt --check
cargo clippy --release --all-targets --locked -- -D warnings
# Library, binary and integration tests (doc-tests: none; benches: `cargo bench`).
log=$(mktemp)
cargo test --release --locked --lib --bins --tests 2>&1 | tee "$log"
passed=$(grep -Eo '[0-9]+ passed' "$log" | awk '{s += $1} END {print s + 0}')
failed=$(grep -Eo '[0-9]+ failed' "$log" | awk '{s += $1} END {print s + 0}')
rm -f "$log"
echo "tests: $passed passed, $failed failed"
