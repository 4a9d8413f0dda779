"""The decision-theoretic planner over viewpoints (decision tree / decision-analysis graph).

Papers 001 III-F (eq. 7-12, Fig. 4) and 000 3.7 (Fig. 5-6). ROS-free; see README.md.
"""
from .model import (Candidate, PlanInputError, PlannerConfig, Viewpoint, build_problem,  # noqa: F401
                    load_config)
from .paths import GridPathLengths, euclidean_lengths  # noqa: F401
from .planner import CHANCE, DECISION, LEAF, Plan, PlanNode, plan_search  # noqa: F401
