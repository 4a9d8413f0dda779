"""One answer of the near recognizer (the ``near_recognizer`` node's sos_msgs/Recognize or
``sos_near_classify``'s JSON line, both from sos_cpp's NearPipeline) as the mission's
``Recognition``: the one place that reads what each status means for the mission.

Statuses (sos_msgs/RecognitionResult STATUS_*, sos::near::toString(NearStatus)):

* ``recognized``: an object cluster near the target, classified over every model class;
* ``no_object``: the place was seen but no small object stands there; ``n_points`` then counts
  the returns above the floor near the target (0: the place is empty);
* ``no_depth``: no frame had enough returns near the target (out of view, beyond range);
* ``could_not_look``: no usable cloud (none, empty, all NaN, colourless, no tf, stale);
* ``error``: the recognizer cannot answer (no model, a bad request).
"""
from __future__ import annotations

from sos_py.common.wire import f32
from sos_py.mission.model import Recognition

RECOGNIZED, NO_OBJECT, NO_DEPTH, COULD_NOT_LOOK, ERROR = (
    "recognized", "no_object", "no_depth", "could_not_look", "error")
STATUSES = (RECOGNIZED, NO_OBJECT, NO_DEPTH, COULD_NOT_LOOK, ERROR)


def recognition(status: str, classes, probabilities, n_points: int = 0, n_returns: int = 0,
                frames_used: int = 0, frames_offered: int = 1, centroid=None,
                message: str = "") -> Recognition:
    """The mission's Recognition of one answer. ``classes`` / ``probabilities``: every model
    class and its SVM probability (empty unless recognized); ``centroid``: the object cloud's
    centre in the map frame (x, y[, z]) or None; ``frames_offered``: frames the request gave."""
    if status not in STATUSES:
        return Recognition(None, 0.0, message=f"unknown near recognizer status {status!r}: {message}",
                           failed=True, status=ERROR)
    if status == RECOGNIZED:
        probs = {str(c): f32(p) for c, p in zip(classes, probabilities)}   # as Recognize carries them
        if not probs or centroid is None:
            return Recognition(None, 0.0, message="a recognition without probabilities or centroid",
                               failed=True, status=ERROR)
        best = max(probs, key=probs.get)      # the first of equals, as the C++ argmax
        return Recognition(best, probs[best], probs, int(n_points), int(frames_used),
                           (float(centroid[0]), float(centroid[1])), status=status)
    if status == NO_OBJECT:
        # returns but no cluster (or one too small to describe): not an empty place
        seen = int(n_points) if n_points else int(n_returns)
        return Recognition(None, 0.0, {}, seen, int(frames_offered), None, message, status=status)
    if status == NO_DEPTH:
        return Recognition(None, 0.0, {}, 0, int(frames_offered), None, message, status=status)
    return Recognition(None, 0.0, {}, 0, int(frames_offered), None, message, failed=True, status=status)
