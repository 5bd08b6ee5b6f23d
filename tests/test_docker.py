"""The Docker files are kept correct by test, since no image can be built here (no daemon, no registry):
every COPY source exists and reaches the build, the image sets up with the README's script and runs the demo,
and the compose file builds that image."""
from __future__ import annotations

import fnmatch
import re
import shlex
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
DOCKERFILE = ROOT / "docker" / "Dockerfile"
SETUP = "ros2_ws/bootstrap.sh"


def instructions(path: Path) -> list[tuple[str, str]]:
    """(instruction, arguments) of a Dockerfile, continuation lines joined, comments left out."""
    joined, current = [], ""
    for line in path.read_text().splitlines():
        if not current and (not line.strip() or line.lstrip().startswith("#")):
            continue
        current += line.rstrip()
        if current.endswith("\\"):
            current = current[:-1] + " "
            continue
        word, _, rest = current.strip().partition(" ")
        joined.append((word.upper(), rest.strip()))
        current = ""
    return joined


def ignored(relative: str, patterns: list[str]) -> bool:
    """Whether ``.dockerignore`` keeps ``relative`` (or a folder above it) out of the build context."""
    parts = relative.split("/")
    prefixes = ["/".join(parts[:i]) for i in range(1, len(parts) + 1)]
    keep_out = False
    for pattern in patterns:
        negate, pattern = pattern.startswith("!"), pattern.lstrip("!")
        if any(fnmatch.fnmatch(p, pattern) or fnmatch.fnmatch(p, pattern.removeprefix("**/"))
               or fnmatch.fnmatch(p.split("/")[-1], pattern.removeprefix("**/")) for p in prefixes):
            keep_out = not negate
    return keep_out


def dockerignore() -> list[str]:
    path = ROOT / ".dockerignore"
    return [line.strip() for line in path.read_text().splitlines()
            if line.strip() and not line.startswith("#")] if path.exists() else []


def copy_sources() -> list[str]:
    sources = []
    for word, args in instructions(DOCKERFILE):
        if word in ("COPY", "ADD"):
            parts = [p for p in shlex.split(args) if not p.startswith("--")]
            sources += parts[:-1]
    return sources


def test_every_copy_source_exists_and_is_in_the_build_context() -> None:
    sources = copy_sources()
    assert len(sources) >= 5, sources
    patterns = dockerignore()
    for source in sources:
        if source == ".":
            continue
        assert (ROOT / source).exists(), f"COPY {source}: not in the repository"
        assert not ignored(source, patterns), f"COPY {source}: left out of the build by .dockerignore"


def test_the_build_context_leaves_out_the_hosts_venv_and_build_outputs() -> None:
    patterns = dockerignore()
    for path in ("ros2_ws/venv", "ros2_ws/build", "ros2_ws/install", "ros2_ws/log", "runs",
                 "src/cephalopod_sim/cephalopod_sim/__pycache__"):
        assert ignored(path, patterns), path
    for path in ("src/cephalopod_sim/cephalopod_sim/vehicle.py", "ros2_ws/bootstrap.sh", "requirements.txt"):
        assert not ignored(path, patterns), path


def test_the_image_sets_up_with_the_readmes_script_and_runs_the_demo() -> None:
    steps = instructions(DOCKERFILE)
    runs = [args for word, args in steps if word == "RUN"]
    assert any(re.search(rf"(^|[\s;&]){re.escape(SETUP)}(\s|$)", run) for run in runs), runs
    copied = copy_sources()
    assert SETUP in copied or "ros2_ws" in copied, "the set-up script is copied before it runs"
    assert steps[-1] == ("CMD", '["make", "demo"]')
    readme = (ROOT / "README.md").read_text()
    assert f"`{SETUP}`" in readme and "make demo" in readme
    makefile = (ROOT / "Makefile").read_text()
    assert re.search(r"^setup:\n\t@\$\(WS\)/bootstrap\.sh$", makefile, re.M), "make setup runs the same script"
    assert steps[0][0] == "FROM" and "python:3.11" in steps[0][1], "the CPython the ROS 2 Jazzy wheels need"


def test_compose_builds_that_image_from_the_repository() -> None:
    compose = yaml.safe_load((ROOT / "docker" / "compose.yaml").read_text())
    for name, service in compose["services"].items():
        build = service["build"]
        context = (ROOT / "docker" / build["context"]).resolve()
        assert context == ROOT and (context / build["dockerfile"]).resolve() == DOCKERFILE, name
        assert "source ros2_ws/env.sh" in service["command"], name


def test_the_ignore_check_can_fail() -> None:
    assert ignored("ros2_ws/venv/bin/python", ["ros2_ws/venv"])
    assert ignored("a/b/__pycache__/x.pyc", ["**/__pycache__"])
    assert not ignored("src/x.py", ["ros2_ws/venv", "**/__pycache__"])
    assert not ignored("keep.txt", ["*.txt", "!keep.txt"])
