"""Guess from far: appearance features, per-object GMMs, pose from far, existential-probability belief."""
