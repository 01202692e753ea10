#!/usr/bin/env bash
# The Python package's tests (python/, issue #11): builds the CLI and the
# package's abi3 wheel (maturin, release), installs the wheel in a fresh
# venv with python/requirements-test.txt, and runs pytest on python/tests,
# which compares the package with the CLI and reads ../shared/data.
#
#   scripts/test-python.sh [pytest args...]
#
# CARGO_TARGET_DIR (default target/) holds the builds, the venv
# (python-venv/) and the wheel (wheels/); PYTHON picks the interpreter
# (default python3, CPython >= 3.9); SHANKGAIT_KEEP_VENV=1 reuses the venv
# of the last run when the requirements have not changed.
set -euo pipefail

repo=$(cd "$(dirname "$0")/.." && pwd)
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$repo/target}
mkdir -p "$CARGO_TARGET_DIR"
target=$(cd "$CARGO_TARGET_DIR" && pwd)
venv=$target/python-venv
wheels=$target/wheels

step() { printf '== %s (%ss)\n' "$1" "$SECONDS"; }

# A fresh venv each run, unless SHANKGAIT_KEEP_VENV=1 and the one there was
# made from the same requirements (saves the minute pip takes).
requirements=$repo/python/requirements-test.txt
if [ "${SHANKGAIT_KEEP_VENV:-0}" = 1 ] && cmp -s "$requirements" "$venv/requirements-test.txt"; then
    step "the venv in $venv, kept"
else
    step "fresh venv in $venv"
    rm -rf "$venv"
    "${PYTHON:-python3}" -m venv "$venv"
    "$venv/bin/python" -m pip install -q --disable-pip-version-check -r "$requirements"
    cp "$requirements" "$venv/requirements-test.txt"
fi

step "the CLI the tests compare with (with --features parquet)"
cargo build --release --bin shankgait --features parquet --manifest-path "$repo/Cargo.toml"

step "the wheel"
rm -rf "$wheels"
(cd "$repo/python" && "$venv/bin/maturin" build --release --quiet \
    --interpreter "$venv/bin/python" --out "$wheels")
"$venv/bin/python" -m pip install -q --disable-pip-version-check --no-deps --force-reinstall "$wheels"/shankgait-*.whl

step "pytest"
# From outside the source tree (and -P), so the tests import the installed
# wheel, not python/shankgait.
cd "$target"
SHANKGAIT_CLI="$target/release/shankgait" "$venv/bin/python" -P -m pytest "$repo/python/tests" -q "$@"
step "done"
