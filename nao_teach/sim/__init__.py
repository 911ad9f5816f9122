"""sim layer (DESIGN.md §2): scenario files, the pymunk world, the walking NAO and its sensors.

The only layer that imports pymunk. :mod:`~nao_teach.sim.scenario` holds the file schema and its
parser (no pymunk), :mod:`~nao_teach.sim.world` the physics, :mod:`~nao_teach.sim.nao` the
walking NAO and :mod:`~nao_teach.sim.sensors` its laser, sonar and camera.
"""

from .nao import SimNao, WalkErrorModel, WalkLimits
from .scenario import (
    LANDMARK_PALETTE,
    OBSTACLE_PALETTE,
    ROBOT_RADIUS,
    Landmark,
    Obstacle,
    Scenario,
    ScenarioError,
    ScenarioWarning,
    Shape,
    landmark_color,
    load_scenario,
    scenario_names,
)
from .world import Geometry, World

__all__ = [
    "LANDMARK_PALETTE",
    "OBSTACLE_PALETTE",
    "ROBOT_RADIUS",
    "Geometry",
    "Landmark",
    "Obstacle",
    "Scenario",
    "ScenarioError",
    "ScenarioWarning",
    "Shape",
    "SimNao",
    "WalkErrorModel",
    "WalkLimits",
    "World",
    "landmark_color",
    "load_scenario",
    "scenario_names",
]
