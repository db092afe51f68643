"""Shading models: parameter declarations, structural choices and the numpy twins of every GLSL model."""
