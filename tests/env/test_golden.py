"""Whole scripted-expert episodes of every ID equal, bit for bit, those of the release the hashes
were taken at (``tests/env/golden.py``): refactors keep behaviour."""

import json

import pytest

import teleop_env
from tests.env.golden import PATH, episode_hashes

GOLDEN = json.loads(PATH.read_text())


@pytest.mark.slow
@pytest.mark.parametrize("env_id", teleop_env.ENV_IDS)
def test_episode_is_bit_identical(env_id):
    assert episode_hashes(env_id) == GOLDEN[env_id]
