"""OpenGL contexts: the headless EGL context and helpers shared by every front door.

The renderer never creates a context itself; it is handed one (this module's `headless_context`, or the
context of a glfw window in `lookdev.viewer.window`).
"""

from __future__ import annotations

import ctypes
import functools

from ..errors import LookdevError

GL_VERSION = 450


def headless_context():
    """The process's standalone OpenGL 4.5 core context on EGL (no display, no environment variables needed),
    made the calling thread's current context.

    It is created once and kept; every call makes it current again, because a thread has one current context
    and a glfw window's (the viewer's) replaces it: GL calls would then reach the window's context, where the
    programs and textures kept from earlier headless work (the shared program cache of `lookdev report`, the
    Monte Carlo integrator's) do not exist (GL_INVALID_OPERATION, an image drawn with nothing)."""
    ctx = _standalone_context()
    _release_glx_context()
    ctx.__enter__()     # glcontext's EGL backend: eglMakeCurrent of its own display, surface and context
    return ctx


def headless_context_exists() -> bool:
    """Whether this process has created its headless context (without creating one)."""
    return _standalone_context.cache_info().currsize > 0


def _release_glx_context() -> None:
    """Release a current GLX context (a glfw window's on X11): glvnd refuses eglMakeCurrent, silently for
    glcontext, while the thread holds one. The window makes its own current again before it draws
    (lookdev/viewer/window.py `make_current`)."""
    glx = _glx()
    if glx is not None and glx.glXGetCurrentContext():
        glx.glXMakeCurrent(glx.glXGetCurrentDisplay(), 0, None)


@functools.lru_cache(maxsize=1)
def _glx():
    try:
        glx = ctypes.CDLL("libGLX.so.0")
    except OSError:
        return None
    glx.glXGetCurrentContext.restype = ctypes.c_void_p
    glx.glXGetCurrentDisplay.restype = ctypes.c_void_p
    glx.glXMakeCurrent.argtypes = [ctypes.c_void_p, ctypes.c_ulong, ctypes.c_void_p]
    glx.glXMakeCurrent.restype = ctypes.c_int
    return glx


@functools.lru_cache(maxsize=1)
def _standalone_context():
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
