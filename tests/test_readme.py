"""Every code block of the README runs as written, from a fresh clone's layout."""

from __future__ import annotations

import concurrent.futures
import os
import re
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


@pytest.mark.slow
def test_shell_examples_run(clone_dir):
    commands = [line for block in blocks("sh") for line in block.splitlines()
                if line.startswith("morph ")]
    assert len(commands) >= 4
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}"}

    def run(command: str):
        return command, subprocess.run(["bash", "-c", command], capture_output=True, text=True,
                                       env=env, timeout=300)

    # Independent commands (each writes its own output): two at a time, as on two cores.
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        for command, result in pool.map(run, commands):
            assert result.returncode == 0, (command, result.stderr)
            assert result.stderr == "", (command, result.stderr)
    for name in ("tube.mp4", "cmp.gif", "tube-frames"):
        assert (clone_dir / name).exists()
