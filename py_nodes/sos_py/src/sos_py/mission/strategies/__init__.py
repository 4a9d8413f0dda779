"""Search strategies by name (001 Fig. 10 and the modern peer): one class each behind
``base.Strategy``; evaluation strategies (the oracle) live with the evaluation code."""
from __future__ import annotations

import importlib

from ..model import STRATEGIES, MissionInputError

# name -> "module:Class"; the order and names are model.STRATEGIES
REGISTRY = {
    "greedy": "sos_py.mission.strategies.simple:Greedy",
    "gmm": "sos_py.mission.strategies.simple:Gmm",
    "gmm_vop": "sos_py.mission.strategies.simple:GmmVop",
    "multiview": "sos_py.mission.strategies.multiview:Multiview",
    "full": "sos_py.mission.strategies.full:Full",
    "pomdp": "sos_py.mission.strategies.pomdp:Pomdp",
    "oracle": "sos_py.evaluation.oracle:Oracle",
}
assert tuple(REGISTRY) == STRATEGIES


def strategy_class(name: str):
    if name not in REGISTRY:
        raise MissionInputError(f"unknown strategy '{name}'; one of {', '.join(REGISTRY)}")
    module, cls = REGISTRY[name].split(":")
    return getattr(importlib.import_module(module), cls)


def make(name: str, params):
    return strategy_class(name)(params)
