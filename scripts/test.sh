#!/usr/bin/env bash
# Every test of the project: the native suite (unit, integration against the
# simulator and the real recordings in ../shared/data, property tests,
# doc tests), bounded fuzzing of every parser (scripts/fuzz.sh), the Python
# package's tests (scripts/test-python.sh: wheel in a fresh venv, pytest,
# a Dask cluster of two workers), then the browser tests (wasm-bindgen tests in headless Chromium, Playwright
# end-to-end tests of the page). Installs what it needs.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --release
# Fuzzing: every protocol decoder, the CSV reader and the whole analysis,
# FUZZ_SECONDS (default 40) each; 5.5 minutes from a cold build here.
scripts/fuzz.sh
scripts/test-python.sh
scripts/test-web.sh
