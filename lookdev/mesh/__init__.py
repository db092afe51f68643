"""Meshes: loading, parts and their glTF/MTL materials, up axis, the viewer's proxy level of detail."""
