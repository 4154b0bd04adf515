"""navground's behaviours (HRVO, HL, SocialForce, ORCA) as baseline planners (extra
``[navground]``): ``planners`` wraps them, ``configs`` holds their parameters, ``geometry``
the static world in the forms each honours."""

from .planners import (
    NAVGROUND_PLANNERS,
    HlPlanner,
    HrvoPlanner,
    NavgroundOrcaPlanner,
    SocialForcePlanner,
)

__all__ = ["NAVGROUND_PLANNERS", "HlPlanner", "HrvoPlanner", "NavgroundOrcaPlanner",
           "SocialForcePlanner"]
