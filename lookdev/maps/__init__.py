"""Texture maps: their declaration in scenes and their decoding."""
