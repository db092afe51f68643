"""Scenes, presets, cameras and the bundled-name paths."""
