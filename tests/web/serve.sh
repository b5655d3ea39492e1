#!/usr/bin/env bash
# Serve dist/ (built by tests/web/build.sh) on http://127.0.0.1:PORT/ (default 8080).
set -euo pipefail
cd "$(dirname "$0")/../.."
port=${1:-8080}
[ -f dist/index.html ] || { echo "serve: no dist/index.html; run ./tests/web/build.sh first" >&2; exit 1; }
echo "serving dist/ on http://127.0.0.1:$port/"
exec python3 -m http.server --bind 127.0.0.1 --directory dist "$port"
