"""control layer (DESIGN.md §2): the paper's PI law, sonar avoidance and a laser planner.

numpy only. ``pi`` — the PI law of §2.3 and a path follower built from it; ``avoidance`` — the
stop-and-turn reflex of §3.3; ``planner`` — VFH+ from the laser (the paper's future work).
"""

from nao_teach.control.avoidance import AvoidanceConfig, StopAndTurn, avoid, stopping_distance
from nao_teach.control.pi import (
    NAO_WALK_LIMITS,
    PathFollower,
    PathFollowerConfig,
    PIConfig,
    PIController,
    WalkVelocityLimits,
    path_errors,
    pi_step,
)
from nao_teach.control.planner import VFHConfig, VFHPlanner

__all__ = [
    "pi_step",
    "PIConfig",
    "PIController",
    "WalkVelocityLimits",
    "NAO_WALK_LIMITS",
    "path_errors",
    "PathFollower",
    "PathFollowerConfig",
    "avoid",
    "AvoidanceConfig",
    "StopAndTurn",
    "stopping_distance",
    "VFHConfig",
    "VFHPlanner",
]
