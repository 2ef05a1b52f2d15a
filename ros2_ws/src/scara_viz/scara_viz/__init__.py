"""Seeing the SCARA: the Meshcat viewer and the Foxglove bridge."""
