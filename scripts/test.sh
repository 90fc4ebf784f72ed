#!/usr/bin/env bash
# The whole test suite: builds and packages every FMU (target/fmu/*.fmu), then runs all tests,
# including the third-party checks with FMPy, libcosim and pythonfmu from .venv.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cargo xtask fmu
cargo test --release --workspace --no-fail-fast
