"""A glfw window with an OpenGL 4.5 core context, wrapped in moderngl: the viewer's front door to the GPU.

The renderer never sees this module: the viewer hands `Window.ctx` (from `moderngl.create_context()` once the
window's context is current) to `Renderer`, exactly as the headless job hands it its EGL context.

glfw is imported after `imgui_bundle`, which points the glfw package at the libglfw it ships, so that the
imgui platform backend (C++) and this module (Python) drive the same glfw library and the same window.
"""

from __future__ import annotations

import ctypes
import functools
import os

from ..errors import LookdevError
from ..render.context import GL_VERSION


def display_available() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def screen_size() -> tuple[int, int] | None:
    """The primary monitor's work area (the screen less task bars), or None when glfw knows no monitor."""
    glfw = _glfw()
    if not display_available() or not glfw.init():
        return None
    _register_terminate(glfw)
    monitor = glfw.get_primary_monitor()
    if not monitor:
        return None
    _, _, w, h = glfw.get_monitor_workarea(monitor)
    return (int(w), int(h)) if w > 0 and h > 0 else None


def _glfw():
    import imgui_bundle  # noqa: F401  (must come first: selects the libglfw both sides use)
    import glfw

    return glfw


class Window:
    """One top-level window. `dropped` collects the paths of files dropped on it (glfw drop callback)."""

    def __init__(self, width: int = 1280, height: int = 720, title: str = "lookdev", *, visible: bool = True,
                 vsync: bool = True, resizable: bool = True):
        if not display_available():
            raise LookdevError("no display to open a window on (DISPLAY is not set); on a machine without one "
                               "run under Xvfb: xvfb-run -a -s \"-screen 0 1920x1080x24\" lookdev view ...")
        glfw = self.glfw = _glfw()
        self._errors: list[str] = []
        glfw.set_error_callback(lambda code, text: self._errors.append(
            f"glfw error {code}: {text.decode() if isinstance(text, bytes) else text}"))
        if not glfw.init():     # a no-op after the first window: glfw stays initialised (see _terminate)
            raise LookdevError(f"cannot initialise glfw: {'; '.join(self._errors) or 'unknown error'}")
        _register_terminate(glfw)
        glfw.default_window_hints()
        glfw.window_hint(glfw.CONTEXT_VERSION_MAJOR, GL_VERSION // 100)
        glfw.window_hint(glfw.CONTEXT_VERSION_MINOR, GL_VERSION % 100 // 10)
        glfw.window_hint(glfw.OPENGL_PROFILE, glfw.OPENGL_CORE_PROFILE)
        glfw.window_hint(glfw.OPENGL_FORWARD_COMPAT, True)
        glfw.window_hint(glfw.VISIBLE, bool(visible))
        glfw.window_hint(glfw.RESIZABLE, bool(resizable))
        glfw.window_hint(glfw.DEPTH_BITS, 0)        # the renderer draws into its own targets
        glfw.window_hint(glfw.STENCIL_BITS, 0)
        _release_egl_context()
        handle = glfw.create_window(int(width), int(height), title, None, None)
        if not handle:
            raise LookdevError(f"cannot open a {width}x{height} window with an OpenGL "
                               f"{GL_VERSION // 100}.{GL_VERSION % 100 // 10} core context: "
                               f"{'; '.join(self._errors) or 'unknown error'}")
        self.handle = handle
        glfw.make_context_current(handle)
        glfw.swap_interval(1 if vsync else 0)
        import moderngl

        self.closed = False
        try:
            self.ctx = moderngl.create_context(require=GL_VERSION)
        except Exception as exc:
            self.close()
            raise LookdevError(f"cannot use the window's OpenGL context: {exc}") from None
        self.dropped: list[str] = []
        self.events = 0          # input and window events seen (before imgui's own callbacks, which chain)
        glfw.set_drop_callback(handle, self._on_drop)
        self._count = lambda *args: self._count_event()
        for setter in (glfw.set_cursor_pos_callback, glfw.set_mouse_button_callback, glfw.set_scroll_callback,
                       glfw.set_key_callback, glfw.set_char_callback, glfw.set_window_size_callback,
                       glfw.set_framebuffer_size_callback, glfw.set_window_focus_callback,
                       glfw.set_window_refresh_callback, glfw.set_cursor_enter_callback):
            setter(handle, self._count)

    def _count_event(self) -> None:
        self.events += 1

    def _on_drop(self, _window, paths) -> None:
        self.dropped.extend(str(p) for p in paths)
        self.events += 1

    def take_dropped(self) -> list[str]:
        paths, self.dropped = self.dropped, []
        return paths

    @property
    def address(self) -> int:
        """The GLFWwindow* as an integer, for the imgui glfw backend."""
        return ctypes.cast(self.handle, ctypes.c_void_p).value

    def framebuffer_size(self) -> tuple[int, int]:
        return tuple(self.glfw.get_framebuffer_size(self.handle))

    def set_size(self, width: int, height: int) -> None:
        self.glfw.set_window_size(self.handle, int(width), int(height))

    def set_title(self, title: str) -> None:
        self.glfw.set_window_title(self.handle, title)

    def should_close(self) -> bool:
        return bool(self.glfw.window_should_close(self.handle))

    def request_close(self) -> None:
        self.glfw.set_window_should_close(self.handle, True)

    def poll(self) -> None:
        self.glfw.poll_events()

    def wait(self, timeout_s: float) -> None:
        self.glfw.wait_events_timeout(timeout_s)

    def swap(self) -> None:
        self.glfw.swap_buffers(self.handle)

    def time(self) -> float:
        return float(self.glfw.get_time())

    def make_current(self) -> None:
        """Make this window's context the thread's current one (the viewer calls it every frame: headless
        work in the same thread, such as a comparison render, makes its EGL context current)."""
        _release_egl_context()
        self.glfw.make_context_current(self.handle)

    def close(self) -> None:
        if self.closed:
            return
        self.closed = True
        self.make_current()      # glfw releases a current window's context: not while EGL's is current
        self.glfw.destroy_window(self.handle)
        self.handle = None
        _restore_headless_context()


@functools.lru_cache(maxsize=1)
def _register_terminate(glfw) -> None:
    """glfw is terminated at exit, not when a window closes: terminating closes the X connection, and an Xvfb
    started without -noreset resets when its last client leaves, refusing the next window for a moment."""
    import atexit

    atexit.register(glfw.terminate)


def _restore_headless_context() -> None:
    """A thread has one current GL context (glvnd, GLX and EGL alike): making the window's current released
    the headless EGL context, if one exists. Make it current again, as it was before the window opened."""
    from ..render import context as gl

    if gl.headless_context_exists():
        gl.headless_context()


def _release_egl_context() -> None:
    """Release a current EGL context (the headless one) before a GLX context is made current: Mesa refuses
    glXMakeCurrent (BadAccess) while the thread holds a current EGL context."""
    egl = _egl()
    if egl is not None and egl.eglGetCurrentContext():
        egl.eglMakeCurrent(egl.eglGetCurrentDisplay(), None, None, None)


@functools.lru_cache(maxsize=1)
def _egl():
    try:
        egl = ctypes.CDLL("libEGL.so.1")
    except OSError:
        return None
    egl.eglGetCurrentContext.restype = ctypes.c_void_p
    egl.eglGetCurrentDisplay.restype = ctypes.c_void_p
    egl.eglMakeCurrent.argtypes = [ctypes.c_void_p] * 4
    egl.eglMakeCurrent.restype = ctypes.c_uint
    return egl
