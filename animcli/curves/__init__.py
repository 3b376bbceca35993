"""Interpolation curves: scalar/vector channels and rotation channels, pure numpy."""
