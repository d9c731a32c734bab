"""The ``--regenerate-references`` pytest option for the reference images.

``pytest tests/gpu/test_render_reference.py --regenerate-references`` rewrites every PNG
under ``tests/gpu/reference/`` and ``references.json`` (which records GL_RENDERER and
GL_VERSION of the renderer that made them); without the flag a missing reference fails.
The environment variable ``SPLINEVIEW_REGENERATE_REFERENCES=1`` does the same as the flag.

pytest only honours ``pytest_addoption`` in a conftest loaded at start-up, so the hook is
registered from ``tests/conftest.py``::

    from gpu.conftest_references import pytest_addoption  # noqa: F401
"""

from __future__ import annotations

import os

import pytest

OPTION = "--regenerate-references"
ENVIRONMENT = "SPLINEVIEW_REGENERATE_REFERENCES"


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption(
        OPTION, action="store_true", default=False,
        help="rewrite the reference images under tests/gpu/reference/ instead of comparing",
    )


def regenerate_requested(config: pytest.Config) -> bool:
    """True when the flag (if registered) or the environment variable asks to regenerate."""
    return bool(config.getoption(OPTION, default=False)) or os.environ.get(ENVIRONMENT) == "1"
