#!/usr/bin/env bash
# The Python package's CI step (called by .ci/run after the cargo steps): a fresh virtual
# environment under the cargo target folder, `pip install ./python` (pip fetches maturin from
# PyPI as the build backend, which builds crates/soar-python), then pytest.
#
# The extension is built with cargo's dev profile (MATURIN_PEP517_ARGS), which reuses the
# dependencies `cargo test` compiled (opt-level 3 for dependencies, Cargo.toml; the feature pins
# of crates/soar-python keep its feature set the workspace's); speed is measured separately, in
# release: `python examples/python/bench_env.py`.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

target="${CARGO_TARGET_DIR:-$PWD/target}"
venv="$target/py-ci"
start_s=$SECONDS

# The command line the round-trip tests compare against (SOAR_BIN=path to choose another): the
# binary `cargo test --workspace` builds for the CLI's integration tests. After .ci/run's tests
# this is a freshness check that compiles nothing; run alone, it builds what those tests need,
# which they then reuse. (`cargo build --package soar` would resolve a smaller feature set and
# compile nalgebra and every crate above it a second time.)
if [[ -z ${SOAR_BIN:-} ]]; then
  cargo test --workspace --no-run --quiet
fi
soar_bin=${SOAR_BIN:-$target/debug/soar}

rm -rf "$venv"
python3 -m venv "$venv"
MATURIN_PEP517_ARGS="--profile dev" \
  "$venv/bin/pip" install --quiet --disable-pip-version-check ./python pytest gymnasium numpy
echo "python/ci.sh: venv and pip install ./python took $((SECONDS - start_s)) s"

SOAR_BIN="$soar_bin" "$venv/bin/python" -m pytest python/tests -q
echo "python/ci.sh: done in $((SECONDS - start_s)) s"
