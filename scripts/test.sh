#!/usr/bin/env bash
# The README's test command. On a fresh machine it installs what the tests need and is
# missing (Debian's nodejs and npm for build.rs; Debian's Chromium for tests/browser.rs; a
# venv under target/venv with the pinned Python oracles of tests/oracle/requirements.txt),
# then runs `cargo test --release` with LIEPLAN_PYTHON pointing at that venv, then builds the
# Python package (python/) with maturin into that venv and runs `pytest python/tests` against
# the CLI just built. Extra arguments go to cargo test (`--locked` also to the builds of the
# CLI and the wheel).
#
# A test that cannot run fails, unless its LIEPLAN_SKIP_* variable is set: it then prints
# "SKIPPED" and is listed at the end of this script's output (tests/common/mod.rs, `skip`).
set -euo pipefail
cd "$(dirname "$0")/.."

# 0. node and npm: build.rs installs three.js for the report's 3D view with `npm ci` in web/
if ! command -v npm >/dev/null 2>&1; then
  sudo=""
  [ "$(id -u)" = 0 ] || sudo="sudo"
  echo "scripts/test.sh: installing Debian's nodejs and npm" >&2
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq nodejs npm >/dev/null
fi

# 1. Chromium, the browser of tests/browser.rs
if ! command -v chromium >/dev/null 2>&1 && [ "${LIEPLAN_SKIP_BROWSER:-}" != 1 ]; then
  sudo=""
  [ "$(id -u)" = 0 ] || sudo="sudo"
  echo "scripts/test.sh: installing Debian's chromium" >&2
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq chromium >/dev/null
fi

# 2. the Python oracles, in one venv that every test finds through LIEPLAN_PYTHON
venv="$PWD/target/venv"
req=tests/oracle/requirements.txt
if [ "${LIEPLAN_SKIP_PYTHON:-}" != 1 ]; then
  if [ ! -x "$venv/bin/python" ] || ! cmp -s "$req" "$venv/requirements.txt"; then
    echo "scripts/test.sh: building $venv from $req" >&2
    python3 -m venv "$venv"
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$req"
    cp "$req" "$venv/requirements.txt"
  fi
  export LIEPLAN_PYTHON="$venv/bin/python"
fi

# 3. every test; skips are collected in target/lieplan-skipped.txt
skipped="$PWD/target/lieplan-skipped.txt"
mkdir -p target
rm -f "$skipped"
export LIEPLAN_SKIPPED_FILE="$skipped"
status=0
cargo test --release "$@" || status=$?

# 4. the Python package: its wheel built into the venv, its tests against the CLI's files
locked=()
for a in "$@"; do [ "$a" = --locked ] && locked=(--locked); done
if [ "${LIEPLAN_SKIP_PYTHON:-}" != 1 ]; then
  wheels="$PWD/target/wheels"
  rm -rf "$wheels"
  echo "scripts/test.sh: building the Python package into $venv" >&2
  if cargo build --release --bin lieplan "${locked[@]}" &&
    "$venv/bin/maturin" build --quiet --release "${locked[@]}" --manifest-path python/Cargo.toml \
      --interpreter "$venv/bin/python" -o "$wheels" &&
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check --force-reinstall \
      --no-deps "$wheels"/lieplan-*.whl; then
    LIEPLAN_BIN="${CARGO_TARGET_DIR:-$PWD/target}/release/lieplan" \
      "$venv/bin/python" -m pytest -q python/tests || status=1
  else
    echo "scripts/test.sh: the Python package did not build" >&2
    status=1
  fi
else
  echo "python/tests: the Python package's tests (LIEPLAN_SKIP_PYTHON=1)" >>"$skipped"
  echo "SKIPPED python/tests (LIEPLAN_SKIP_PYTHON=1)" >&2
fi
if [ -s "$skipped" ]; then
  echo "scripts/test.sh: $(sort -u "$skipped" | wc -l) tests SKIPPED (they passed without running):" >&2
  sort -u "$skipped" | sed 's/^/  /' >&2
else
  echo "scripts/test.sh: no test skipped" >&2
fi
exit $status
