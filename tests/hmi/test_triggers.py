"""The compensation trigger (docs/model.md §2): with ``auto`` it latches on at a grasp and off when the
grip opens (grip < 0.5), and the pilot's own trigger also turns it on; without ``auto`` only the
pilot's trigger does."""

from __future__ import annotations

from teleop_env.hmi import CompensationTrigger


def test_auto_latches_on_at_a_grasp_and_off_when_the_grip_opens():
    """A grasp latches it on; losing the contact keeps it; only grip < 0.5 releases it."""
    t = CompensationTrigger(auto=True)
    assert t.on is False
    assert t.update(grasped=False, grip=1.0, pulled=False) is False  # closed on nothing yet
    assert t.update(grasped=True, grip=1.0, pulled=False) is True  # the grasp
    assert t.on is True
    assert t.update(grasped=False, grip=0.8, pulled=False) is True  # latched: a lost contact keeps it
    assert t.update(grasped=False, grip=0.5, pulled=False) is True  # 0.5 is still closed
    assert t.update(grasped=False, grip=0.49, pulled=False) is False  # the grip opens
    assert t.update(grasped=False, grip=1.0, pulled=False) is False  # closing again needs a new grasp


def test_auto_an_open_grip_wins_over_a_grasp_in_the_same_step():
    """A grasp reported with the grip already open does not turn it on."""
    t = CompensationTrigger(auto=True)
    assert t.update(grasped=True, grip=0.2, pulled=False) is False


def test_auto_the_pilots_trigger_also_turns_it_on_while_pulled():
    """The pilot's trigger turns it on while pulled, without latching it."""
    t = CompensationTrigger(auto=True)
    assert t.update(grasped=False, grip=0.0, pulled=True) is True
    assert t.update(grasped=False, grip=0.0, pulled=False) is False  # the pull does not latch
    t.update(grasped=True, grip=1.0, pulled=False)
    assert t.update(grasped=False, grip=0.0, pulled=True) is True  # open grip, still pulled


def test_reset_on_starts_latched_as_when_an_episode_starts_holding():
    """reset(True) (Carry starts holding) starts latched: on until the grip opens."""
    t = CompensationTrigger(auto=True)
    t.reset(True)
    assert t.on is True
    assert t.update(grasped=False, grip=1.0, pulled=False) is True
    assert t.update(grasped=False, grip=0.0, pulled=False) is False
    t.reset(False)
    assert t.on is False


def test_without_auto_only_the_pilots_trigger_counts():
    """Without auto, grasps and grips are ignored and nothing latches: on exactly while pulled."""
    t = CompensationTrigger(auto=False)
    assert t.update(grasped=True, grip=1.0, pulled=False) is False
    assert t.update(grasped=True, grip=1.0, pulled=True) is True
    assert t.update(grasped=False, grip=0.0, pulled=True) is True
    assert t.update(grasped=True, grip=1.0, pulled=False) is False
    t.reset(True)
    assert t.on is True
    assert t.update(grasped=True, grip=1.0, pulled=False) is False  # no latch without auto
