"""The debug_view choice's pieces (lookdev/registry/models.py): the numpy twin of shaders/material/view.glsl."""

from __future__ import annotations


def view_sum(diffuse_part, specular_part):
    """The shaded image: diffuse part + specular part."""
    return diffuse_part + specular_part


def view_part(part):
    """One part alone."""
    return part
