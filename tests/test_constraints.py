"""``requirements/constraints.txt`` pins what a fresh machine installs (issue 17).

``scripts/setup.sh`` and ``scripts/test.sh`` install with ``pip install -c`` that file, so
the quick start gets the versions CI tested. Checked here, from the installed packages'
own metadata: every package splineview needs with any of its extras, direct or transitive,
is pinned to one exact version that ``pyproject.toml`` allows, and this virtualenv holds
exactly that version (unless it was set up with ``SPLINEVIEW_UNPINNED=1``).
"""

from __future__ import annotations

import os
import re
from importlib import metadata
from pathlib import Path

import pytest
from packaging.markers import default_environment
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name
from packaging.version import Version

tomllib = pytest.importorskip("tomllib")  # Python 3.11+, as the pins are
ROOT = Path(__file__).resolve().parent.parent
CONSTRAINTS = ROOT / "requirements" / "constraints.txt"
PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([0-9][^\s;#]*)$")


def pins(text: str) -> dict[str, Version]:
    """``name==version`` lines (comments and blank lines aside) → {canonical name: version}."""
    found: dict[str, Version] = {}
    for number, line in enumerate(text.splitlines(), 1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        match = PIN.match(line)
        assert match, f"constraints.txt:{number}: not an exact pin: {line!r}"
        name = canonicalize_name(match[1])
        assert name not in found, f"constraints.txt:{number}: {name} pinned twice"
        found[name] = Version(match[2])
    return found


def project() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]


def direct_requirements(extras: tuple[str, ...] | None = None) -> list[Requirement]:
    """pyproject.toml's dependencies and those of ``extras`` (default: every extra),
    markers evaluated."""
    table = project()
    chosen = table["optional-dependencies"] if extras is None else {
        name: table["optional-dependencies"][name] for name in extras}
    lines = [*table["dependencies"], *(r for extra in chosen.values() for r in extra)]
    return [r for r in map(Requirement, lines) if r.marker is None or r.marker.evaluate()]


def closure(requirements: list[Requirement]) -> dict[str, set[str]]:
    """Every distribution the requirements need, transitively, from installed metadata:
    {canonical name: the requirements that brought it in}."""
    environment = default_environment()
    needed: dict[str, set[str]] = {}
    queue = [(r, "pyproject.toml") for r in requirements]
    while queue:
        requirement, by = queue.pop()
        name = canonicalize_name(requirement.name)
        first = name not in needed
        needed.setdefault(name, set()).add(by)
        if not first:
            continue
        try:
            dist = metadata.distribution(name)
        except metadata.PackageNotFoundError:
            continue  # reported by the test, which names it
        for line in dist.requires or ():
            child = Requirement(line)
            # NB: a child marked `extra == "x"` is needed only when x was asked for.
            if child.marker is None or any(child.marker.evaluate({**environment, "extra": e})
                                           for e in requirement.extras or {""}):
                queue.append((child, name))
    return needed


@pytest.fixture(scope="module")
def pinned() -> dict[str, Version]:
    return pins(CONSTRAINTS.read_text())


def test_pins_are_exact_and_allowed_by_pyproject(pinned):
    for requirement in direct_requirements():
        name = canonicalize_name(requirement.name)
        assert name in pinned, f"{requirement} (pyproject.toml) is not pinned: bash scripts/lock.sh"
        assert requirement.specifier.contains(pinned[name], prereleases=True), (
            f"constraints.txt pins {name}=={pinned[name]}, which pyproject.toml's "
            f"{requirement} refuses: bash scripts/lock.sh")


def test_every_package_needed_directly_or_not_is_pinned(pinned):
    missing = {name: sorted(by) for name, by in closure(direct_requirements()).items()
               if name not in pinned and name != "splineview"}
    assert not missing, (f"needed but not pinned (regenerate: bash scripts/lock.sh): "
                         f"{missing}")


@pytest.mark.skipif(bool(os.environ.get("SPLINEVIEW_UNPINNED")),
                    reason="set up with SPLINEVIEW_UNPINNED=1: the newest releases, not the pins")
def test_this_venv_holds_the_pinned_versions(pinned):
    # scripts/test.sh installs the test extra: all of that must be here; any other extra's
    # packages only where installed.
    required = closure(direct_requirements(("test",)))
    wrong = {}
    for name in closure(direct_requirements()):
        if name == "splineview":
            continue
        try:
            installed = Version(metadata.version(name))
        except metadata.PackageNotFoundError:
            if name in required:
                wrong[name] = "not installed"
            continue
        if name in pinned and installed != pinned[name]:
            wrong[name] = f"{installed} installed, {pinned[name]} pinned"
    assert not wrong, f"re-run SPLINEVIEW_EXTRAS=test bash scripts/setup.sh: {wrong}"


def test_the_set_up_scripts_install_through_the_constraints():
    for script in ("setup.sh", "test.sh"):
        text = (ROOT / "scripts" / script).read_text()
        installs = [line for line in text.splitlines() if "pip install" in line]
        assert installs and all("pins[@]" in line for line in installs), script
        assert "pins=(-c requirements/constraints.txt)" in text, script
        assert 'SPLINEVIEW_UNPINNED:-}" ] && pins=(--upgrade' in text, script


def test_the_pin_parser_refuses_what_pip_would_not_pin_exactly():
    assert pins("# c\n\nNumPy==2.4.6\nsplines==0.3.3\n") == {
        "numpy": Version("2.4.6"), "splines": Version("0.3.3")}
    for bad in ("numpy>=1.24", "numpy", "numpy==2.4.6\nnumpy==2.4.7"):
        with pytest.raises(AssertionError):
            pins(bad)
