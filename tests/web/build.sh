#!/usr/bin/env bash
# Build the browser version into dist/ (index.html, safe_lirl.js, safe_lirl_bg.wasm), ready for
# any static host. Installs what it needs when missing: the wasm32 target (rustup) and
# wasm-bindgen-cli at the exact version of the wasm-bindgen crate in Cargo.lock. (No wasm-opt:
# Debian's binaryen 108 breaks wasm-bindgen's reference-type tables; the gzip size is in budget.)
set -euo pipefail
cd "$(dirname "$0")/../.."
# `cargo install` puts wasm-bindgen here.
export PATH="${CARGO_HOME:-$HOME/.cargo}/bin:$PATH"

if ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
    rustup target add wasm32-unknown-unknown
fi
want=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print }' Cargo.lock)
have=$(wasm-bindgen --version 2>/dev/null | awk '{ print $2 }' || true)
if [ "$have" != "$want" ]; then
    echo "web: installing wasm-bindgen-cli $want (found: ${have:-none})"
    # (a tool, not ours: not through the test command's lints, tests/run.sh). Only the
    # `wasm-bindgen` binary, without the default TLS feature (its test runner's downloads, and
    # the C build of aws-lc-sys): 3 min 42 s of a cold 2-core run instead of 6 min 3 s.
    env -u RUSTC_WORKSPACE_WRAPPER cargo install wasm-bindgen-cli --version "$want" \
        --no-default-features --bin wasm-bindgen
fi

# WebAssembly SIMD (simd128, in every current browser; the page checks for it before loading):
# the core's loops vectorise to f64x2. The same IEEE operations in the same order (no relaxed
# SIMD, no fused multiply-add), so the same trace digests as native (tests/web/browser.mjs
# checks). WASM_SIMD=0 builds the scalar module instead, to measure against.
if [ "${WASM_SIMD:-1}" != 0 ]; then
    export CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUSTFLAGS="${CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUSTFLAGS:-} -C target-feature=+simd128"
fi
echo "web: building the wasm module"
cargo rustc --locked --profile web --lib --target wasm32-unknown-unknown --crate-type cdylib
wasm=target/wasm32-unknown-unknown/web/safe_lirl.wasm
rm -rf dist
mkdir -p dist
wasm-bindgen --target web --no-typescript --remove-name-section --remove-producers-section \
    --out-dir dist "$wasm"
cp assets/web/index.html dist/index.html
raw=$(stat -c %s dist/safe_lirl_bg.wasm)
gz=$(gzip -9 -c dist/safe_lirl_bg.wasm | wc -c)
simd=$([ "${WASM_SIMD:-1}" != 0 ] && echo "with simd128" || echo "without SIMD")
echo "web: dist/ built ($simd); safe_lirl_bg.wasm $raw bytes raw, $gz bytes gzip -9"
