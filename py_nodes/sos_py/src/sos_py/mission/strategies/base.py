"""The strategy interface: a strategy decides *where to look next*, the mission does the rest."""
from __future__ import annotations


class Strategy:
    """One search strategy, chosen by name (``strategies.make``).

    ``step(m, candidates, blobs_by_id)`` makes one control (navigate, approach, recognise
    through ``m.execute``) and returns True, or returns False when it has nothing to do, and the
    mission explores. ``search(m)`` is the whole search; only an evaluation strategy that knows
    where the queries are (the oracle) replaces it.
    """
    name = ""
    uses_far_guess = True      # EPs from the far guess; else every blob may be any query
    needs_vops = True          # VOPs of every query (viewpoints from CVOPs)
    looks_once = False         # every object it looked at is checked: not a candidate again

    def __init__(self, params):
        self.p = params

    def step(self, m, candidates: list, blobs_by_id: dict) -> bool:
        raise NotImplementedError

    def search(self, m) -> tuple[str, str]:
        """(status, message) of the search loop; the mission turns cancel and errors into status."""
        if m.p.look_around:
            m.exploration.look_around()
        return m.search_loop()

    def on_phase(self, phase) -> None:
        """The mission entered ``phase`` (``phases.Phase``): drop what depended on the old one."""
