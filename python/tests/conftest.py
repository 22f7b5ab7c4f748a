"""Shared fixtures: the repository's scenarios and the `soar` command-line binary."""

import os
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"
SACHS = SCENARIOS / "sachs-albatross-log-shear.ron"
THESIS = SCENARIOS / "thesis-albatross-uav-log-shear.ron"


@pytest.fixture(scope="session")
def soar_bin() -> str:
    """The CLI: $SOAR_BIN, else target/{debug,release}/soar (CARGO_TARGET_DIR honoured)."""
    candidates = [os.environ.get("SOAR_BIN")]
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    candidates += [str(target / "debug" / "soar"), str(target / "release" / "soar")]
    candidates.append(shutil.which("soar"))
    for candidate in candidates:
        if candidate and Path(candidate).is_file():
            return candidate
    pytest.skip("the soar binary is not built (cargo build -p soar, or set SOAR_BIN)")
