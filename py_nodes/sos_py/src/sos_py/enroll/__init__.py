"""Enroll a new object from a short RGB-D capture (``./sos enroll``); see README.md."""
