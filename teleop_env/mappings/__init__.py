"""Telelocomotion mappings, one per environment ID: one module each, one line each in MAPPINGS."""

from teleop_env.mappings.base import Mapping
from teleop_env.mappings.dcm import DCMMapping
from teleop_env.mappings.hybrid import HybridMapping
from teleop_env.mappings.manual import ManualMapping
from teleop_env.mappings.velocity import VelocityMapping

MAPPINGS: dict[str, type[Mapping]] = {
    m.name: m for m in (VelocityMapping, DCMMapping, ManualMapping, HybridMapping)
}
"""The registry; ``teleop_env.register_mapping`` adds a mapping defined elsewhere."""

__all__ = ["MAPPINGS", "DCMMapping", "HybridMapping", "ManualMapping", "Mapping", "VelocityMapping"]
