"""Hot reload: mtime polling of a shader tree, recompiling the programs a change touches, keeping the last good
program (and naming the user's file and line) when the edit does not compile."""

import os
import shutil

import numpy as np
import pytest

from lookdev import SHADER_DIR
from lookdev.errors import ShaderError
from lookdev.render.renderer import Renderer
from lookdev.viewer.hotreload import ReloadingProgramCache, ShaderWatcher

LINEAR = "vec3 tonemap_linear(vec3 x) { return clamp(x, 0.0, 1.0); }"


def touch(path, text):
    """Write and move the mtime forward, so the change shows even within the file system's mtime resolution."""
    before = path.stat().st_mtime_ns if path.exists() else 0
    path.write_text(text)
    os.utime(path, ns=(before + 10**9, before + 10**9))


@pytest.fixture
def root(tmp_path):
    dst = tmp_path / "shaders"
    shutil.copytree(SHADER_DIR, dst)
    return dst


def test_watcher_reports_modified_added_and_removed_files(root):
    w = ShaderWatcher(root, interval_s=10.0)
    assert w.poll(force=True) == set()
    touch(root / "render/tonemap.glsl", (root / "render/tonemap.glsl").read_text() + "\n// edit\n")
    assert w.poll() == set()                     # within the polling interval: not even looked at
    assert w.poll(force=True) == {"render/tonemap.glsl"}
    (root / "viewer" / "extra.glsl").write_text("// new\n")
    (root / "render/fullscreen.vert").unlink()
    (root / "notes.txt").write_text("not a shader")
    assert w.poll(force=True) == {"viewer/extra.glsl", "render/fullscreen.vert"}
    assert w.poll(force=True) == set()


@pytest.fixture
def display(gl_ctx, root):
    """The renderer's display pass (tonemap.frag + tonemap.glsl) over a constant HDR image, from `root`."""
    ctx = gl_ctx
    cache = ReloadingProgramCache(ctx, root, on_replace=lambda program: renderer.forget_program(program))
    renderer = Renderer(ctx, programs=cache)
    hdr = ctx.texture((8, 8), 4, np.full((8, 8, 4), 0.5, np.float32).tobytes(), dtype="f4")
    tex = ctx.texture((8, 8), 4)
    fbo = ctx.framebuffer(color_attachments=[tex])

    def draw(tonemap="linear"):
        renderer.display(hdr, fbo, (8, 8), 0.0, tonemap)
        return np.frombuffer(fbo.read(components=3), np.uint8).reshape(8, 8, 3).copy()

    yield draw, cache
    fbo.release(), tex.release(), hdr.release()


@pytest.mark.gpu
def test_broken_include_keeps_the_last_good_program_and_names_file_and_line(display, root):
    draw, cache = display
    good = draw()
    assert good[0, 0, 0] == 188                  # sRGB(0.5)
    watcher = ShaderWatcher(root)
    lib = root / "render/tonemap.glsl"
    text = lib.read_text()
    line = text.splitlines().index(LINEAR) + 1
    touch(lib, text.replace(LINEAR, "vec3 tonemap_linear(vec3 x) { return clamp(x, 0.0, 1.0) + oops; }"))
    compiles = cache.compile_count
    report = cache.reload(watcher.poll(force=True))
    assert report.changed == {"render/tonemap.glsl"} and not report.recompiled and len(report.failed) == 1
    message = next(iter(report.failed.values()))
    assert f"tonemap.glsl:{line}:" in message and "oops" in message
    assert f"tonemap.glsl:{line}:" in cache.error_text()
    assert cache.compile_count == compiles
    np.testing.assert_array_equal(draw(), good)  # the last good program keeps drawing

    touch(lib, text.replace(LINEAR, "vec3 tonemap_linear(vec3 x) { return clamp(0.5 * x, 0.0, 1.0); }"))
    report = cache.reload(watcher.poll(force=True))
    assert len(report.recompiled) == 1 and not report.failed and cache.error_text() is None
    assert cache.compile_count == compiles + 1
    assert draw()[0, 0, 0] == 137                # sRGB(0.25): the new program draws


@pytest.mark.gpu
def test_a_program_that_never_compiled_is_not_recompiled_every_frame(display, root):
    draw, cache = display
    draw("linear")
    watcher = ShaderWatcher(root)
    entry = root / "render/tonemap.frag"
    text = entry.read_text()
    lines = text.splitlines()
    n = lines.index("out vec4 o_color;") + 1
    lines[n - 1] = "out vec4 o_color = broken;"
    touch(entry, "\n".join(lines) + "\n")
    cache.reload(watcher.poll(force=True))        # the linear program fails: kept
    compiles = cache.compile_count
    for _ in range(3):                            # aces was never built: its error comes back, no recompiling
        with pytest.raises(ShaderError, match=rf"tonemap.frag:{n}:"):
            draw("aces")
    assert cache.compile_count == compiles
    touch(entry, text)
    report = cache.reload(watcher.poll(force=True))
    assert report.recompiled and not report.failed
    assert draw("aces")[0, 0, 0] > 0 and cache.error_text() is None


@pytest.mark.gpu
def test_unrelated_programs_are_not_recompiled(display, root):
    draw, cache = display
    draw("linear")
    watcher = ShaderWatcher(root)
    touch(root / "environment/background.frag", (root / "environment/background.frag").read_text() + "\n// edit\n")
    compiles = cache.compile_count
    report = cache.reload(watcher.poll(force=True))
    assert report.changed == {"environment/background.frag"} and not report.recompiled and cache.compile_count == compiles


def test_identical_errors_are_listed_once_with_the_variants_named():
    from lookdev.render.shaderlib import ProgramSpec
    from lookdev.viewer.hotreload import errors_text, grouped_errors, variant_names

    broken = "compiling material/surface.frag:\nrender/tonemap.glsl:7: error: `oops' undeclared"
    other = "compiling render/tonemap.frag:\nrender/tonemap.frag:3: error: syntax error"
    variants = [ProgramSpec.of("material/surface.vert", "material/surface.frag",
                               {"SPECULAR": s, "LIGHTS": 2, "DIFFUSE": d}) for s, d in ((1, 0), (2, 0), (1, 1))]
    display = ProgramSpec.of("render/fullscreen.vert", "render/tonemap.frag")
    errors = {variants[0]: broken, display: other, variants[1]: broken, variants[2]: broken}
    groups = grouped_errors(errors)
    assert [(len(specs), message) for specs, message in groups] == [(3, broken), (1, other)]
    names = variant_names(errors)
    assert names[display] == "render/fullscreen.vert + render/tonemap.frag"       # alone: its files
    assert names[variants[0]] == "material/surface.vert + material/surface.frag (DIFFUSE=0, SPECULAR=1)"
    assert len(set(names.values())) == 4                                            # each told apart
    text = errors_text(errors)
    assert text.count("oops") == 1 and text.count("syntax error") == 1
    assert "[3 program variants: " in text and "(DIFFUSE=1, SPECULAR=1)" in text and "LIGHTS" not in text
    assert errors_text({}) is None
