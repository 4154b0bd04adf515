"""Planners: ``fahp`` and ``fahp-cgt`` (ours, after the paper) and the baselines, one
interface (``base.Planner``), registered by name (``registry``)."""

from .base import Planner
from .registry import PLANNERS, make_planner, planner_for, planner_names

__all__ = ["Planner", "PLANNERS", "make_planner", "planner_for", "planner_names"]
