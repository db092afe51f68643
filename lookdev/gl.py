"""OpenGL contexts: the headless EGL context and helpers shared by every front door.

The renderer never creates a context itself; it is handed one (this module's `headless_context`, or the
context of a glfw window in `lookdev.window`).
"""

from __future__ import annotations

import functools

from .errors import LookdevError

GL_VERSION = 450


@functools.lru_cache(maxsize=1)
def headless_context():
    """A standalone OpenGL 4.5 core context on EGL: no display, no environment variables needed."""
    import moderngl

    try:
        ctx = moderngl.create_standalone_context(require=GL_VERSION, backend="egl")
    except Exception as exc:  # no EGL driver, or no GL 4.5
        raise LookdevError(f"cannot create a headless OpenGL {GL_VERSION // 100}.{GL_VERSION % 100 // 10} "
                           f"context through EGL: {exc}") from None
    return ctx


def renderer_string(ctx) -> str:
    info = ctx.info
    return f"{info.get('GL_RENDERER', '?')} | {info.get('GL_VERSION', '?')} | {info.get('GL_VENDOR', '?')}"


def is_software(ctx) -> bool:
    """llvmpipe / softpipe: GL timer queries there miss rasterisation, which happens at flush."""
    name = ctx.info.get("GL_RENDERER", "").lower()
    return any(s in name for s in ("llvmpipe", "softpipe", "swrast", "lavapipe"))
