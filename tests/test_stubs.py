"""The hand-written stubs of the extension match the compiled module (mypy.stubtest)."""

import subprocess
import sys

import pytest


@pytest.mark.slow
def test_extension_stubs_match_the_compiled_module():
    pytest.importorskip("mypy")
    run = subprocess.run([sys.executable, "-m", "mypy.stubtest", "gearcore._gearcore"], capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr


@pytest.mark.slow
def test_the_installed_package_type_checks():
    pytest.importorskip("mypy")
    command = [sys.executable, "-m", "mypy", "-p", "gearcore", "--ignore-missing-imports", "--no-incremental"]
    run = subprocess.run(command, capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr
