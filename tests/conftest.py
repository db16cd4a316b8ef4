"""Fixtures shared by the tests; the shared models and helpers live in ``helpers.py``."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))  # `import helpers` under any import mode

import sus_cli  # noqa: E402


@pytest.fixture
def quad():
    return sus_cli.load_model("quad")
