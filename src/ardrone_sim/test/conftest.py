"""Shared by the scenario tests: a scenario text that must be refused with a message naming its fault."""
import re

import pytest

from ardrone_sim.scenario import ScenarioError, load_scenario


@pytest.fixture
def refused(tmp_path):
    """refused(text, named): loading a scenario file holding `text` raises ScenarioError whose message has `named`."""
    def check(text: str, named: str) -> None:
        path = tmp_path / 'bad.yaml'
        path.write_text(text + '\n')
        with pytest.raises(ScenarioError, match=re.escape(named)):
            load_scenario(path)
    return check
