"""sim layer (DESIGN.md §2): the pymunk world, the walking NAO and its sensors.

The only layer that imports pymunk. See ``docs/interfaces.md`` (sim section) for the interface.
"""

from .nao import SimNao, WalkErrorModel, WalkLimits
from .world import (
    LANDMARK_PALETTE,
    OBSTACLE_PALETTE,
    ROBOT_RADIUS,
    Geometry,
    Landmark,
    Obstacle,
    Scenario,
    ScenarioError,
    Shape,
    World,
    landmark_color,
    load_scenario,
    scenario_names,
)

__all__ = [
    "LANDMARK_PALETTE",
    "OBSTACLE_PALETTE",
    "ROBOT_RADIUS",
    "Geometry",
    "Landmark",
    "Obstacle",
    "Scenario",
    "ScenarioError",
    "Shape",
    "SimNao",
    "WalkErrorModel",
    "WalkLimits",
    "World",
    "landmark_color",
    "load_scenario",
    "scenario_names",
]
