"""Evaluation only: what a searching robot cannot know (ground truth), used to measure it.

* ``oracle``: the strategy that knows which objects are the queries and where they lie (a lower
  bound on path length);
* ``ground_truth``: far perception from ground truth (``true_blobs``, ``true_ids``), to measure
  what a mission's path owes to far perception.
"""
