"""The traits each mapping declares for the pilots and the loop (docs/model.md §4's table): what the
lean sets, whether the right trigger switches, whether theta* balances the payload, where the DCM
weight starts; and each mapping's record is a numba type of its own, which the loop dispatches on."""

from __future__ import annotations

import numba
import pytest

from teleop_env.mappings import MAPPINGS, Mapping
from teleop_env.mappings.base import _BY_TYPE
from teleop_env.mappings.dcm import dcm_feedback, dcm_locomotion
from tests.mappings.helpers import make

TRAITS = {  # name: (lean_sets, switchable, payload_in_setpoint, initial DCM weight)
    "Velocity": ("speed", False, True, 0.0),
    "DCM": ("pitch", False, True, 1.0),
    "Manual": ("pitch", False, False, 1.0),
    "Hybrid": ("speed", True, True, 0.0),
}


def test_the_registry_holds_the_four_documented_mappings():
    """MAPPINGS holds Velocity, DCM, Manual and Hybrid, each under its own name."""
    assert set(MAPPINGS) == set(TRAITS)
    assert all(cls.name == name for name, cls in MAPPINGS.items())


@pytest.mark.parametrize("name", sorted(TRAITS))
def test_declared_traits(name):
    """lean_sets, switchable, payload_in_setpoint and the initial DCM weight as docs/model.md §4 says."""
    lean_sets, switchable, in_setpoint, weight = TRAITS[name]
    cls = MAPPINGS[name]
    assert cls.lean_sets == lean_sets
    assert cls.switchable is switchable
    m = make(name)
    assert m.payload_in_setpoint is in_setpoint
    assert m.dcm_weight == weight


def test_each_mapping_has_its_own_record_type():
    """Distinct dtypes, hence distinct numba types, each dispatching to its own class, even where a
    class inherits all its fields (Manual from DCM, Hybrid from Velocity)."""
    types = {name: numba.from_dtype(cls.dtype) for name, cls in MAPPINGS.items()}
    assert len(set(types.values())) == len(MAPPINGS)
    assert len({cls.dtype for cls in MAPPINGS.values()}) == len(MAPPINGS)
    for name, t in types.items():
        assert _BY_TYPE[t] is MAPPINGS[name]


def test_a_mapping_with_a_bad_trait_or_an_uncompiled_law_is_refused():
    """lean_sets must be "speed" or "pitch" and the laws compiled kernels, checked at definition."""
    with pytest.raises(TypeError, match="lean_sets"):

        class Sideways(Mapping):
            name = "Sideways"
            lean_sets = "yaw"
            locomotion_kernel = dcm_locomotion
            feedback_kernel = dcm_feedback

    with pytest.raises(TypeError, match="feedback_kernel"):

        class Plain(Mapping):
            name = "Plain"
            locomotion_kernel = dcm_locomotion
            feedback_kernel = staticmethod(lambda m, body, state, ctl: 0.0)
