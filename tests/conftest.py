"""Session-wide test settings shared by every test folder."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
from hypothesis import settings
from hypothesis.database import DirectoryBasedExampleDatabase

ROOT = Path(__file__).resolve().parent.parent
_EXAMPLES = DirectoryBasedExampleDatabase(str(ROOT / ".pytest_cache" / "hypothesis"))

# A silent NaN or overflow anywhere in the reference math fails the test that caused it.
np.seterr(all="raise")


def pytest_configure(config: pytest.Config) -> None:
    np.seterr(all="raise")


def pytest_addoption(parser: pytest.Parser) -> None:
    # Read by tests/gpu/conftest_references.py; registered here because pytest honours
    # pytest_addoption only in conftest files loaded at start-up.
    parser.addoption(
        "--regenerate-references",
        action="store_true",
        default=False,
        help="rewrite the reference images under tests/gpu/reference/ instead of comparing",
    )


def _in_ci() -> bool:
    return os.environ.get("CI", "").lower() in ("1", "true", "yes")


# Hypothesis (property tests): in CI a fixed seed and a bounded example count; locally
# "dev", or HYPOTHESIS_PROFILE=long for a longer search. Examples that failed locally are
# kept under .pytest_cache (ignored by git) and tried first next time.
settings.register_profile("ci", derandomize=True, database=None, max_examples=50,
                          deadline=None, print_blob=True)
settings.register_profile("dev", max_examples=50, deadline=None, database=_EXAMPLES)
settings.register_profile("long", max_examples=1000, deadline=None, database=_EXAMPLES)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE") or ("ci" if _in_ci() else "dev"))


def require(condition: bool, reason: str) -> None:
    """Skip locally when a test's outside tool is missing; in CI that is a failure."""
    if condition:
        return
    if _in_ci():
        pytest.fail(f"{reason} (CI must have it: scripts/test.sh installs it)")
    pytest.skip(reason)


@pytest.fixture(scope="session")
def reference_splines():
    """Call the PyPI ``splines`` package, which lives in its own virtualenv.

    It has our import name, so it runs in a subprocess of ``.venv-reference`` (made by
    scripts/test.sh): ``reference_splines(code, **inputs)`` runs ``code`` with the inputs
    as numpy arrays in scope and returns the JSON it assigns to ``result``.
    """
    python = os.environ.get("SPLINEVIEW_REFERENCE_PYTHON") or str(
        ROOT / ".venv-reference" / "bin" / "python"
    )
    require(Path(python).exists(), f"no reference virtualenv with PyPI splines at {python}")

    def run(code: str, **inputs):
        payload = json.dumps({k: np.asarray(v).tolist() for k, v in inputs.items()})
        program = (
            "import json, sys\nimport numpy as np\nimport splines\n"
            "inputs = {k: np.asarray(v) for k, v in json.loads(sys.stdin.read()).items()}\n"
            "globals().update(inputs)\n"
            f"{code}\n"
            "print(json.dumps(np.asarray(result).tolist()))\n"
        )
        # Run from a neutral folder so our own `splines` is not importable there.
        completed = subprocess.run(
            [python, "-c", program],
            input=payload,
            capture_output=True,
            text=True,
            cwd="/",
            check=False,
        )
        if completed.returncode != 0:
            raise AssertionError(f"reference splines failed:\n{completed.stderr}")
        return np.asarray(json.loads(completed.stdout))

    return run


def shared_data_dir() -> Path:
    """The project's shared real data (``../shared/data`` beside the checkout).

    The teapot, teacup, teaspoon and Gumbo patch models live there and are read from
    there, never copied into the repository; ``SPLINEVIEW_SHARED_DATA`` names another
    folder.
    """
    return Path(os.environ.get("SPLINEVIEW_SHARED_DATA") or ROOT.parent / "shared" / "data")


@pytest.fixture(scope="session")
def shared_data() -> Path:
    """The shared data folder (see :func:`shared_data_dir`); missing is a failure in CI."""
    folder = shared_data_dir()
    require((folder / "teapot.bpt").exists(), f"no shared data (teapot.bpt) in {folder}")
    return folder
