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

# The command line the round-trip tests compare against: the binary `cargo test --workspace` built
# (SOAR_BIN=path to choose another), as deploy/slurm/ci-test.sh uses it; built here only when
# missing.
soar_bin=${SOAR_BIN:-$target/debug/soar}
if [[ ! -x $soar_bin ]]; then
  cargo build --package soar --quiet
fi

rm -rf "$venv"
python3 -m venv "$venv"
MATURIN_PEP517_ARGS="--profile dev" \
  "$venv/bin/pip" install --quiet --disable-pip-version-check ./python pytest gymnasium numpy
echo "python/ci.sh: venv and pip install ./python took $((SECONDS - start_s)) s"

SOAR_BIN="$soar_bin" "$venv/bin/python" -m pytest python/tests -q
echo "python/ci.sh: done in $((SECONDS - start_s)) s"
