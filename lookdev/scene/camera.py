"""An orbit camera around the framed mesh (the unit sphere at the origin), in the +Y-up world."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def perspective(fov_y_deg: float, aspect: float, near: float, far: float) -> np.ndarray:
    f = 1.0 / math.tan(math.radians(fov_y_deg) / 2.0)
    m = np.zeros((4, 4))
    m[0, 0] = f / aspect
    m[1, 1] = f
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def look_at(eye: np.ndarray, target: np.ndarray, up=(0.0, 1.0, 0.0)) -> np.ndarray:
    f = target - eye
    f = f / np.linalg.norm(f)
    s = np.cross(f, up)
    s = s / np.linalg.norm(s)
    u = np.cross(s, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = -m[:3, :3] @ eye
    return m


@dataclass
class OrbitCamera:
    """yaw: degrees about +Y (0 puts the camera on +Z); pitch: degrees above the horizon; distance in units of
    the framed mesh radius (1). The default frames the unit sphere with a margin at a 35 degree field of view."""

    yaw: float = 0.0
    pitch: float = 12.0
    distance: float = 3.6
    fov_y: float = 35.0

    def eye(self) -> np.ndarray:
        yaw, pitch = math.radians(self.yaw), math.radians(self.pitch)
        return self.distance * np.array([math.cos(pitch) * math.sin(yaw), math.sin(pitch),
                                         math.cos(pitch) * math.cos(yaw)])

    def view(self) -> np.ndarray:
        return look_at(self.eye(), np.zeros(3))

    def projection(self, aspect: float) -> np.ndarray:
        return perspective(self.fov_y, aspect, max(0.01, self.distance - 2.0) * 0.5, self.distance + 2.0)

    def view_proj(self, aspect: float) -> np.ndarray:
        return self.projection(aspect) @ self.view()

    def orbit(self, d_yaw: float, d_pitch: float) -> None:
        self.yaw = (self.yaw + d_yaw) % 360.0
        self.pitch = max(-89.0, min(89.0, self.pitch + d_pitch))

    def zoom(self, factor: float) -> None:
        self.distance = max(1.2, min(50.0, self.distance * factor))


def gl_matrix(m: np.ndarray) -> tuple:
    """numpy row-major 4x4 -> the column-major float tuple GLSL mat4 uniforms expect."""
    return tuple(np.asarray(m, np.float32).T.ravel())
