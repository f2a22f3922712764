# Shared fixtures of the binding tests. ctest sets PYTHONPATH to the folder of the built module,
# SHAPETRACK_BIN to the command-line program and SHAPETRACK_SOURCE_DIR to the checkout
# (python/CMakeLists.txt).
import os
import pathlib
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("SHAPETRACK_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))


@pytest.fixture(scope="session")
def source_dir():
    return SOURCE_DIR


@pytest.fixture(scope="session")
def scenarios():
    return SOURCE_DIR / "scenarios"


@pytest.fixture(scope="session")
def cli():
    """Runs the shapetrack program; returns the CompletedProcess (text)."""
    binary = os.environ.get("SHAPETRACK_BIN")
    if not binary:
        pytest.fail("SHAPETRACK_BIN is not set (run the tests through ctest)")

    def run(*args, check=True):
        result = subprocess.run([binary, *map(str, args)], capture_output=True, text=True, cwd=SOURCE_DIR)
        if check and result.returncode != 0:
            raise AssertionError(f"shapetrack {' '.join(map(str, args))} exited {result.returncode}:\n{result.stderr}")
        return result

    return run
