"""The wheel and the dependency metadata: what `pip install` from a clone gets."""

from __future__ import annotations

import importlib.metadata as md
import os
import shutil
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest

import splinecad

ROOT = Path(__file__).resolve().parents[1]
OCP_PAIR = ("cadquery-ocp", "cadquery-ocp-novtk")


def _pins() -> dict[str, str]:
    pins = {}
    for line in (ROOT / "constraints.txt").read_text().splitlines():
        line = line.split("#")[0].strip()
        if "==" in line:
            name, version = line.split("==")
            pins[name.strip().lower().replace("_", "-")] = version.strip()
    return pins


def _pyproject() -> dict:  # type: ignore[type-arg]
    return tomllib.loads((ROOT / "pyproject.toml").read_text())


def _source_copy(dest: Path) -> Path:
    """The tracked files only (what a clean clone has), plus a stray report folder."""
    try:
        files = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True,
                               check=True).stdout.decode().split("\0")
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("needs git to list the tracked files")
    for f in filter(None, files):
        src = ROOT / f
        if src.is_symlink():  # splinecad/validation -> ../validation
            (dest / f).parent.mkdir(parents=True, exist_ok=True)
            os.symlink(os.readlink(src), dest / f)
        elif src.is_file():
            (dest / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / f)
    stray = dest / "validation-report"  # a report a user left in the clone
    stray.mkdir()
    (stray / "results.json").write_text("{}")
    return dest


@pytest.fixture(scope="module")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> zipfile.ZipFile:
    for mod in ("setuptools", "wheel"):
        try:
            __import__(mod)
        except ImportError:
            pytest.skip(f"{mod} is not installed: cannot build the wheel offline")
    src = _source_copy(tmp_path_factory.mktemp("src"))
    dist = tmp_path_factory.mktemp("dist")
    # --no-build-isolation: the installed setuptools builds it, no network needed
    res = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps",
                          "--no-build-isolation", "--no-index", "-q", "-w", str(dist), str(src)],
                         capture_output=True, text=True, timeout=600, check=False)
    assert res.returncode == 0, res.stderr[-3000:]
    (path,) = dist.glob("splinecad-*.whl")
    return zipfile.ZipFile(path)


def _dist_file(whl: zipfile.ZipFile, name: str) -> str:
    (path,) = [n for n in whl.namelist() if n.endswith(f".dist-info/{name}")]
    return whl.read(path).decode()


def test_wheel_holds_the_packages_and_nothing_else(wheel: zipfile.ZipFile) -> None:
    names = set(wheel.namelist())
    # the repository's validation/ is installed as splinecad.validation
    packages = [(p.parent, top, prefix)
                for top, prefix in (("splinecad", "splinecad"),
                                    ("validation", "splinecad/validation"))
                for p in (ROOT / top).rglob("__init__.py")
                if top == "validation" or "validation" not in p.relative_to(ROOT / top).parts]
    assert len(packages) >= 3
    for pkg, top, prefix in packages:
        tracked = {f"{prefix}/{p.relative_to(ROOT / top)}" for p in pkg.glob("*.py")}
        assert tracked and tracked <= names, sorted(tracked - names)
    assert "splinecad/py.typed" in names
    tops = {n.split("/")[0] for n in names}
    assert not any(t.startswith(("tests", "benchmarks", "examples", "validation-report"))
                   for t in tops), tops
    assert {t for t in tops if not t.endswith(".dist-info")} == {"splinecad"}


def test_wheel_metadata(wheel: zipfile.ZipFile) -> None:
    top = _dist_file(wheel, "top_level.txt").split()
    assert "validation-report" not in top and "splinecad" in top
    meta = _dist_file(wheel, "METADATA")
    assert f"Version: {splinecad.__version__}" in meta
    assert "Requires-Python: >=3.11" in meta
    assert "Provides-Extra: cad" in meta and "Provides-Extra: viz" in meta
    for line in meta.splitlines():
        if line.startswith("Requires-Dist:") and "extra ==" in line:
            assert "==" not in line.split(";")[0], f"an extra pins an exact version: {line}"
    entry = _dist_file(wheel, "entry_points.txt")
    assert "splinecad = splinecad.cli:main" in entry


def test_no_top_level_package_other_than_splinecad(wheel: zipfile.ZipFile) -> None:
    assert _dist_file(wheel, "top_level.txt").split() == ["splinecad"]


def test_extras_are_ranges_that_hold_the_tested_pins() -> None:
    from packaging.requirements import Requirement

    pins = _pins()
    extras = _pyproject()["project"]["optional-dependencies"]
    assert {"cad", "viz", "test", "all"} <= set(extras)
    for extra, reqs in extras.items():
        for text in reqs:
            req = Requirement(text)
            name = req.name.lower().replace("_", "-")
            if name == "splinecad":
                continue
            assert not any(s.operator == "==" for s in req.specifier), text
            assert name in pins, f"{text} ({extra}) has no pin in constraints.txt"
            assert req.specifier.contains(pins[name], prereleases=True), (text, pins[name])
    # a user may ask for an older build123d next to the cad extra
    cad = {Requirement(t).name: Requirement(t) for t in extras["cad"]}
    assert cad["build123d"].specifier.contains("0.11.0")


def test_the_two_ocp_wheels_are_pinned_and_installed_identical() -> None:
    pins = _pins()
    assert pins["cadquery-ocp"] == pins["cadquery-ocp-novtk"], "they share the OCP/ folder"
    installed = {}
    for dist in OCP_PAIR:
        try:
            installed[dist] = md.version(dist)
        except md.PackageNotFoundError:
            pass
    if len(installed) == 2:
        assert installed["cadquery-ocp"] == installed["cadquery-ocp-novtk"], installed


def test_readme_install_section() -> None:
    text = (ROOT / "README.md").read_text()
    assert "## Installing" in text
    section = text.split("## Installing", 1)[1].split("\n## ", 1)[0]
    for needle in ("pip install", "-c constraints.txt", ".[cad,viz]", "[cad]", "[viz]",
                   "Python 3.11", "--without-occt"):
        assert needle in section, needle


@pytest.mark.slow
@pytest.mark.skipif(not os.environ.get("SPLINECAD_FRESH_VENV"),
                    reason="a fresh venv install takes 1-2 min and ~2.3 GB; set"
                           " SPLINECAD_FRESH_VENV=1 to run it")
def test_wheel_installs_and_validates_in_a_fresh_venv(wheel: zipfile.ZipFile,
                                                      tmp_path: Path) -> None:
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    py = venv / "bin" / "python"
    subprocess.run([str(py), "-m", "pip", "install", "-q", "-c", str(ROOT / "constraints.txt"),
                    f"{wheel.filename}[cad,viz]"], check=True, timeout=1800)
    res = subprocess.run([str(venv / "bin" / "splinecad"), "validate", "--cases", "2",
                          "--report", str(tmp_path / "report")], capture_output=True,
                         text=True, cwd=tmp_path, timeout=1800, check=False)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    assert "PASS" in res.stdout and (tmp_path / "report" / "report.html").is_file()


def test_nothing_imports_the_top_level_validation_name() -> None:
    # validation/ is installed as splinecad.validation only; importing it under a second
    # name would load every module twice (two CheckResult classes, two caches)
    import re

    rx = re.compile(r"^\s*(from|import)\s+validation\b", re.M)
    offenders = [str(p.relative_to(ROOT))
                 for top in ("splinecad", "validation", "tests", "benchmarks", "examples")
                 for p in (ROOT / top).rglob("*.py")
                 if "splinecad/validation" not in p.as_posix() and rx.search(p.read_text())]
    assert offenders == []
