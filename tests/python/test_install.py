"""`cmake --install` puts a package that Debian's python3 imports, without the build tree."""

import os
import pathlib
import subprocess
import sys

import pytest


def test_installed_package_imports(tmp_path):
    build = os.environ.get("STRUX_BINARY_DIR")
    if not build:
        pytest.skip("STRUX_BINARY_DIR (the build folder) is not set")
    prefix = tmp_path / "prefix"
    subprocess.run(["cmake", "--install", build, "--prefix", prefix], check=True,
                   capture_output=True)
    site = prefix / "lib" / f"python{sys.version_info.major}.{sys.version_info.minor}" / "dist-packages"
    assert (site / "strux" / "__init__.py").exists() and (site / "strux" / "_strux.pyi").exists()
    code = ("import strux, sys; print(strux.__file__); "
            "print(len(strux.detect_planes.__doc__) > 0, strux.PipelineConfig().detector.method)")
    env = {"PATH": os.environ.get("PATH", ""), "PYTHONPATH": str(site)}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         cwd=tmp_path, check=True).stdout.split()
    assert pathlib.Path(out[0]).is_relative_to(site) and out[1:] == ["True", "organized"]
