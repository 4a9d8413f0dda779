"""The phases of a search, in order; each is entered once, when the one before has nothing left.

* ``SEARCH``: candidates are blobs with EP >= ``ep_threshold``; exploration by frontiers.
* ``RELAXED``: nothing left at the threshold: blobs with EP >= ``fallback_ep_threshold``.
* ``COVERAGE``: the map is explored, but its far floor was seen from too far for a small object:
  frontiers of the floor not yet seen from within ``coverage_range_m``.
* ``SWEEP``: a last pass: every blob never seen up close gets EP ``sweep_ep`` for what is left.

A phase that does not apply (no far guess, a threshold or range of 0) is skipped.
"""
from __future__ import annotations

import enum


class Phase(enum.IntEnum):
    SEARCH = 0
    RELAXED = 1
    COVERAGE = 2
    SWEEP = 3


class Phases:
    """Which phases the mission has entered (they accumulate: a sweep is relaxed and covering)."""

    def __init__(self, params, uses_far_guess: bool):
        p = params
        self.applies = {Phase.RELAXED: uses_far_guess and 0 < p.fallback_ep_threshold < p.ep_threshold,
                        Phase.COVERAGE: p.coverage_range_m > 0,
                        Phase.SWEEP: uses_far_guess and p.sweep_ep > 0}
        self.entered = {Phase.SEARCH}

    @property
    def current(self) -> Phase:
        return max(self.entered)

    def __contains__(self, phase: Phase) -> bool:
        return phase in self.entered

    def advance(self) -> Phase | None:
        """Enter the next phase that applies; None when there is none left."""
        for ph in (Phase.RELAXED, Phase.COVERAGE, Phase.SWEEP):
            if ph not in self.entered and self.applies[ph]:
                self.entered.add(ph)
                return ph
        return None
