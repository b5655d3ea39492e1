#!/usr/bin/env bash
# Every test of safe-lirl. Installs what the tests need when it is missing (Mesa's software
# Vulkan driver for the headless renderer and the UI tests, Chromium and the npm packages of the
# browser test, the wasm target and wasm-bindgen-cli), then runs the module-boundary checks and
# formatting, builds and runs the test suite in release mode (the claims tests simulate whole
# 50 s runs), builds the browser version into dist/ and tests it in headless Chromium; clippy
# lints both builds (native and wasm) as they compile.
#
# Every stage runs whatever failed before it (cargo's --no-fail-fast too), so one failing suite
# hides nothing. The closing line counts every check: each Rust test, each browser check, and
# each stage that is one check (boundaries, fmt, the two clippy runs, the browser build), or a
# test binary that died without its summary. A failing image test leaves its actual image
# (`.new.png`) and a diff (`.diff.png`) beside the reference; their paths are listed at the end.
set -uo pipefail
cd "$(dirname "$0")/.."

need_apt=()
[ -e /usr/share/vulkan/icd.d/lvp_icd.x86_64.json ] || ls /usr/share/vulkan/icd.d/lvp_icd*.json >/dev/null 2>&1 || need_apt+=(mesa-vulkan-drivers)
ldconfig -p 2>/dev/null | grep -q libvulkan.so.1 || need_apt+=(libvulkan1)
command -v chromium >/dev/null || need_apt+=(chromium)
if [ ${#need_apt[@]} -gt 0 ]; then
  echo "installing: ${need_apt[*]}"
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq || exit 1
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${need_apt[@]}" || exit 1
fi
if ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
  rustup target add wasm32-unknown-unknown || exit 1
fi
export WGPU_BACKEND="${WGPU_BACKEND:-vulkan}"

passed=0
failed=0
failures=()
# One stage that is one check: its name, then the command.
stage() {
  local name="$1"; shift
  if "$@"; then
    passed=$((passed + 1))
  else
    failed=$((failed + 1)); failures+=("$name")
  fi
}

# Leftovers of an earlier failing run would be reported as this run's.
rm -f tests/golden/*.new.png tests/golden/*.diff.png tests/snapshots/*.new.png \
  tests/snapshots/*.diff.png tests/golden/digests.new.tsv

# One-way modules (assets/docs/ARCHITECTURE.md): the simulation core is its own crate
# (src/core), so cargo keeps it from importing the app; it must also have no GPU/UI crate in its
# dependency tree. The window runner does not call into the browser entry point.
boundaries() {
  local tree
  tree=$(cargo tree --locked -p safe-lirl-core -e normal --prefix none) || return 1
  if grep -E '^(wgpu|naga|egui|epaint|emath|winit|glam|pollster|web-sys)[-_a-z0-9]* v' <<<"$tree"; then
    echo "safe-lirl-core must not depend on a GPU or UI crate (see assets/docs/ARCHITECTURE.md)"; return 1
  fi
  # No file imports a file that imports it back, in either crate.
  python3 tests/cycles.py src/core/src || return 1
  python3 tests/cycles.py src --skip core --skip vendor || return 1
  # The runner (src/app.rs) is written against the `Host` trait; the hosts are src/native.rs
  # and src/web.rs, and the runner names neither.
  if grep -n web src/app.rs; then
    echo "src/app.rs must not name web (the browser host is src/web.rs)"; return 1
  fi
}
stage "module boundaries" boundaries
stage "cargo fmt --check" cargo fmt --check

# Clippy lints the workspace's crates while they are built: clippy-driver is the rustc of the
# workspace's members (RUSTC_WORKSPACE_WRAPPER, which is what `cargo clippy` sets), so the
# dependencies are compiled once, for the tests and the browser build, instead of once more in
# check mode for each of the two clippy runs. Their lint warnings are not made errors (that
# would stop the build and hide the tests): a clippy stage fails when its build printed any
# warning, and shows it. (Clippy builds without MIR optimizations; the speeds in the docs are
# measured on a plain `cargo build --release`.)
export RUSTC_WORKSPACE_WRAPPER=clippy-driver
# A build's warnings: cargo prints each, and replays those of a crate built earlier.
lint_clean() {
  if grep -E '^(warning|error)(\[|:)' "$1" | grep -v -E '^warning: .*generated [0-9]+ warnings?'; then
    echo "$2: the lines above are lint warnings or errors (the build above shows where)"; return 1
  fi
}

# Library, binary and integration tests (doc-tests: none; benches: `cargo bench`). Every target
# is built first (benches and examples too, for the lints), then the tests run.
log=$(mktemp)
cargo test --release --locked --workspace --all-targets --no-run 2>&1 | tee "$log"
stage "clippy (native)" lint_clean "$log" "clippy (native)"
cargo test --release --locked --no-fail-fast --workspace --lib --bins --tests --examples 2>&1 | tee "$log"
test_status=${PIPESTATUS[0]}
p=$(grep -E '^test result:' "$log" | grep -Eo '[0-9]+ passed' | awk '{s += $1} END {print s + 0}')
f=$(grep -E '^test result:' "$log" | grep -Eo '[0-9]+ failed' | awk '{s += $1} END {print s + 0}')
passed=$((passed + p)); failed=$((failed + f))
[ "$f" -eq 0 ] || failures+=("cargo test: $f failed")
# A test binary that crashed, or a build that failed, prints no summary of its own.
crashed=$(grep -cE '^error: test failed, to rerun pass|process didn.t exit successfully' "$log" || true)
if [ "$test_status" -ne 0 ] && [ "$f" -eq 0 ]; then
  failed=$((failed + 1)); failures+=("cargo test exited $test_status without a failing test ($crashed binaries)")
fi

# The browser build and its headless-Chromium test.
# (its lints for the wasm target are clippy's too, on what ships: the browser build's SIMD)
wasm_log=$(mktemp)
browser_build() {
  ./tests/web/build.sh 2>&1 | tee "$wasm_log"
  [ "${PIPESTATUS[0]}" -eq 0 ] || return 1
  [ -d tests/web/node_modules/playwright-core ] || npm ci --prefix tests/web --no-audit --no-fund
}
stage "browser build" browser_build
# (what the build of the module printed, after wasm-bindgen-cli's install if there was one)
sed -i -n '/^web: building the wasm module$/,$p' "$wasm_log"
stage "clippy (wasm)" lint_clean "$wasm_log" "clippy (wasm)"
rm -f "$wasm_log"
if [ -f dist/index.html ] && [ -d tests/web/node_modules/playwright-core ]; then
  mkdir -p tests/output
  node tests/web/browser.mjs dist tests/output/browser.png 2>&1 | tee "$log"
  browser_status=${PIPESTATUS[0]}
  bp=$(grep -c '^ok ' "$log" || true)
  bf=$(grep -c '^FAIL' "$log" || true)
  passed=$((passed + bp)); failed=$((failed + bf))
  [ "$bf" -eq 0 ] || failures+=("browser: $bf failed")
  if [ "$browser_status" -ne 0 ] && [ "$bf" -eq 0 ]; then
    failed=$((failed + 1)); failures+=("browser test exited $browser_status")
  fi
fi
rm -f "$log"

if [ ${#failures[@]} -gt 0 ]; then
  echo
  echo "failed:"
  printf '  %s\n' "${failures[@]}"
  shopt -s nullglob
  images=(tests/golden/*.new.png tests/golden/*.diff.png tests/snapshots/*.new.png tests/snapshots/*.diff.png tests/golden/digests.new.ts[v])
  if [ ${#images[@]} -gt 0 ]; then
    echo "what the failing comparisons produced (actual and diff beside each reference):"
    printf '  %s\n' "${images[@]}"
  fi
fi
echo "tests: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
