#!/usr/bin/env bash
# How far lavapipe's pictures move with the CPU's code path: runs every image test (frames and
# figures in `render`, the overlay in `frames`, the whole UI in `ui`, the training figures in
# `training_figures`, the arm's frames in `arm_scene`) once per code path below,
# with SAFE_LIRL_IMAGE_SPREAD set so that each comparison measures instead of asserting
# (tests/common/mod.rs), and prints, per reference image, the largest spread seen: the smallest
# per-pixel threshold at which no pixel fails (dify's weighted squared YIQ distance, the unit of
# `threshold` in thresholds.toml) and the failing pixels at each threshold of the sweep.
#
# The code paths: lavapipe's vector width (LP_NATIVE_VECTOR_WIDTH 256 on an AVX CPU, 128), the
# CPU features LLVM may use (GALLIUM_OVERRIDE_CPU_CAPS: `sse4.1` drops AVX, AVX2 and FMA,
# `ssse3` and `sse2` narrow further) and one rasteriser thread (LP_NUM_THREADS=1). Together they
# stand for the x86-64 CPUs a user may have: with or without AVX2/FMA, 128- or 256-bit vectors.
#
#   tests/golden/spread.sh [OUT.tsv]      (default tests/output/spread.tsv; ~2 min on 2 cores)
#
# assets/docs/TESTING.md says how the thresholds follow from the table.
set -euo pipefail
cd "$(dirname "$0")/../.."
export WGPU_BACKEND="${WGPU_BACKEND:-vulkan}"
out="${1:-tests/output/spread.tsv}"
mkdir -p "$(dirname "$out")"
out="$(cd "$(dirname "$out")" && pwd)/$(basename "$out")"
: > "$out"
variants=(
  "native|"
  "vector-128|LP_NATIVE_VECTOR_WIDTH=128"
  "sse4.1|GALLIUM_OVERRIDE_CPU_CAPS=sse4.1"
  "ssse3|GALLIUM_OVERRIDE_CPU_CAPS=ssse3"
  "sse2|GALLIUM_OVERRIDE_CPU_CAPS=sse2"
  "threads-1|LP_NUM_THREADS=1"
)
# The image tests are modules of the one integration test binary (tests/main.rs).
filters=(render:: frames:: ui:: training_figures:: arm_scene::)
cargo test --release --locked --no-run --test integration 2>&1 | tail -n 1
status=0
for v in "${variants[@]}"; do
  name="${v%%|*}"
  vars="${v#*|}"
  echo "== $name ${vars:-(this CPU as it is)}"
  # shellcheck disable=SC2086 # the variables are words on purpose
  if ! env $vars SAFE_LIRL_IMAGE_SPREAD="$out" SAFE_LIRL_IMAGE_VARIANT="$name" \
    cargo test --release --locked -q --test integration -- "${filters[@]}" >"$out.$name.log" 2>&1; then
    echo "   some test failed on this code path (a geometry check?): see $out.$name.log"
    status=1
  fi
done
echo
echo "largest spread per image (threshold at which 0 pixels fail; failing pixels at 0 / 1 / 2 / 3 / 4 / 6):"
sort -k2,2 -k3,3gr "$out" | awk -F'\t' '
  !seen[$2]++ { printf "  %-32s %6.2f  (%s)  %s/%s/%s/%s/%s/%s\n", $2, $3, $1, $4, $6, $8, $9, $10, $11 }'
echo "max over all images and paths: $(cut -f3 "$out" | sort -g | tail -n 1)"
exit "$status"
