"""Every code block of the README runs as written, from a fresh clone's layout."""

from __future__ import annotations

import concurrent.futures
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def blocks(lang: str) -> list[str]:
    return re.findall(rf"```{lang}\n(.*?)```", README, flags=re.S)


@pytest.fixture
def clone_dir(tmp_path, monkeypatch):
    """A folder laid out like the repository root (its meshes/), to run snippets in."""
    (tmp_path / "meshes").symlink_to(ROOT / "meshes")
    monkeypatch.chdir(tmp_path)
    return tmp_path


def test_python_blocks_run(clone_dir):
    code = blocks("python")
    assert len(code) >= 2
    namespace: dict = {}
    for block in code:  # in order, sharing names, as a reader would paste them
        exec(compile(block, "README.md", "exec"), namespace)
    assert (clone_dir / "tube-frames" / "frame-0009.ply").exists()
    assert (clone_dir / "tube.gif").exists()


@pytest.fixture(scope="module")
def installed_wheel(tmp_path_factory):
    """morph as a user gets it: a wheel built from the sources (the package and its data
    only), installed into a folder of its own; its ``bin/morph`` runs that copy."""
    tmp = tmp_path_factory.mktemp("wheel")
    src = tmp / "src"
    src.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, src / name)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
    for name in ("morph", "meshes"):
        shutil.copytree(ROOT / name, src / name, ignore=ignore)
    pip = [sys.executable, "-m", "pip", "-q", "--disable-pip-version-check"]
    subprocess.run([*pip, "wheel", "--no-deps", "-w", str(tmp / "dist"), str(src)], check=True,
                   capture_output=True, timeout=600)
    (wheel,) = (tmp / "dist").glob("morph_shapes-*.whl")
    site = tmp / "site"
    subprocess.run([*pip, "install", "--no-deps", "--no-compile", "--target", str(site),
                    str(wheel)], check=True, capture_output=True, timeout=600)
    return site


@pytest.mark.slow
def test_shell_examples_run_after_a_wheel_install_from_an_empty_folder(installed_wheel,
                                                                       tmp_path):
    """Every ``morph`` line of the README's shell blocks, as written, in an empty folder, with
    the installed wheel (no repository around it: the bundled sets by name)."""
    commands = [line for block in blocks("sh") for line in block.splitlines()
                if line.startswith("morph ")]
    assert len(commands) >= 4
    assert not any("meshes/" in c for c in commands)
    empty = tmp_path / "empty"
    empty.mkdir()
    env = {**os.environ, "PYTHONPATH": str(installed_wheel),
           "PATH": f"{installed_wheel / 'bin'}{os.pathsep}{Path(sys.executable).parent}"
                   f"{os.pathsep}{os.environ['PATH']}"}
    where = subprocess.run(["bash", "-c", "command -v morph && python -c 'import morph; "
                            "print(morph.__file__)'"], capture_output=True, text=True,
                           env=env, cwd=empty, check=True).stdout.split()
    assert all(Path(p).is_relative_to(installed_wheel) for p in where), where

    def run(command: str):
        return command, subprocess.run(["bash", "-c", command], capture_output=True, text=True,
                                       env=env, cwd=empty, timeout=300)

    # Independent commands (each writes its own output): two at a time, as on two cores.
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        for command, result in pool.map(run, commands):
            assert result.returncode == 0, (command, result.stderr)
            assert result.stderr == "", (command, result.stderr)
    for name in ("tube.mp4", "cmp.gif", "tube-frames", "limb.png", "fish.gif"):
        assert (empty / name).exists()
