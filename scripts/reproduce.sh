#!/usr/bin/env bash
# The main job: builds and packages every FMU (target/fmu/*.fmu), then reproduces the thesis's
# full-vehicle results into results/ (REPRODUCTION.md, PNG figures) and prints a summary.
# Extra arguments go to `harness reproduce` (e.g. --quick, --out DIR).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cargo xtask fmu
cargo run --release --quiet -p harness -- reproduce "$@"
