"""Fixtures for the preplanner tests."""
import pytest

from preplan_helpers import EXAMPLES


@pytest.fixture(scope="session")
def lack_kit():
    from ikeabot.preplan.spec import load_kit
    return load_kit(EXAMPLES / "lack_table" / "parts.yaml")


@pytest.fixture(scope="session")
def lack_result(lack_kit):
    from ikeabot.preplan.search import plan_assembly
    return plan_assembly(lack_kit)
