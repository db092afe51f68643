"""Frame timers: rolling statistics, GL timestamp queries read late without stalling, the fenced fallback and
the software-renderer warning (the llvmpipe trap: a query around a draw misses the rasterisation)."""

import json
import time

import numpy as np
import pytest

from lookdev.viewer import timers as timers_mod
from lookdev.viewer.timers import FrameTimers, RollingStats


def test_rolling_stats_window():
    s = RollingStats(capacity=4)
    assert s.mean is None and s.min is None and s.last is None
    for v in (1.0, 2.0, 3.0, 4.0, 10.0):
        s.add(v)
    assert list(s.history()) == [2.0, 3.0, 4.0, 10.0]
    assert s.mean == pytest.approx(4.75) and s.min == 2.0 and s.max == 10.0 and s.last == 10.0
    assert s.count == 5 and s.summary()["n"] == 4


@pytest.fixture
def heavy_pass(gl_ctx):
    """A full-screen pass with real per-pixel work at 640x360."""
    ctx = gl_ctx
    prog = ctx.program(
        vertex_shader="#version 450 core\nvoid main(){vec2 p=vec2((gl_VertexID<<1)&2,gl_VertexID&2);"
                      "gl_Position=vec4(p*2.0-1.0,0.0,1.0);}",
        fragment_shader="#version 450 core\nout vec4 c;\nvoid main(){float s=0.0;"
                        "for(int i=0;i<48;++i) s+=sin(gl_FragCoord.x*0.01*float(i)+gl_FragCoord.y);"
                        "c=vec4(s);}")
    vao = ctx.vertex_array(prog, [])
    tex = ctx.texture((640, 360), 4)
    fbo = ctx.framebuffer(color_attachments=[tex])

    def draw():
        fbo.use()
        vao.render(vertices=3)

    yield draw
    fbo.release(), tex.release(), vao.release(), prog.release()


@pytest.mark.gpu
def test_sections_nest_and_fenced_times_are_positive(gl_ctx, heavy_pass):
    t = FrameTimers(gl_ctx, fence_every=1)
    for _ in range(3):
        t.begin_frame()
        with t.section("lane0"):
            with t.section("surface"):
                heavy_pass()
        t.end_frame()
    assert set(t.fenced) == {"lane0", "lane0/surface"}
    assert t.fenced["lane0/surface"].min > 0.0
    assert t.fenced["lane0"].mean >= t.fenced["lane0/surface"].mean * 0.9
    t.flush_blocking()
    assert t.gpu["lane0/surface"].count == 3 and t.gpu["lane0/surface"].min >= 0.0
    t.release()


@pytest.mark.gpu
def test_queries_are_read_late_and_never_waited_for(gl_ctx, heavy_pass, monkeypatch):
    t = FrameTimers(gl_ctx, fence_every=0, depth=3)
    t.begin_frame()
    with t.section("pass"):
        heavy_pass()
    t.end_frame()
    assert "pass" not in t.gpu           # nothing is read in the frame that issued the query
    gl_ctx.finish()
    t.begin_frame()                       # the next frame collects it (available now)
    assert t.gpu["pass"].count == 1 and t.read_late.last >= 1
    t.end_frame()

    # results never become available: frames beyond the ring's depth are dropped, nothing waits
    real_gl = timers_mod._gl()

    class NeverAvailable:
        def __getattr__(self, name):
            return getattr(real_gl, name)

        def glGetQueryObjectiv(self, q, pname, out):
            out._obj.value = 0

    monkeypatch.setattr(timers_mod, "_gl", lambda: NeverAvailable())
    t0 = time.perf_counter()
    for _ in range(6):
        t.begin_frame()
        with t.section("pass"):
            pass
        t.end_frame()
    assert len(t.pending) <= t.depth and t.dropped >= 3
    assert time.perf_counter() - t0 < 1.0
    t.release()


@pytest.mark.gpu
def test_software_renderer_says_the_query_is_untrustworthy(gl_ctx, heavy_pass):
    t = FrameTimers(gl_ctx, fence_every=1)
    for _ in range(3):
        t.begin_frame()
        with t.section("pass"):
            heavy_pass()
        t.end_frame()
    t.flush_blocking()
    report = t.report()
    json.dumps(report)
    assert report["renderer"] and report["methods"]["fenced"].startswith("finish-fenced")
    if not t.software:
        assert t.query_trusted and t.primary == "gpu-query" and report["warning"] is None
        return
    assert not t.query_trusted and t.primary == "fenced"
    assert "llvmpipe rasterises at flush" in report["warning"]
    assert report["shown_method"] == "fenced"
    entry = report["sections_ms"]["pass"]
    assert entry["fenced"]["min"] > 0.0
    assert isinstance(entry["gpu-query"], str) and "untrusted" in entry["gpu-query"]
    # the trap itself, measured: the query misses most of the pass's real cost (medians: the first frame's query
    # can catch a program's first flush)
    assert np.median(t.gpu["pass"].history()) < 0.5 * np.median(t.fenced["pass"].history())


@pytest.mark.gpu
def test_render_timings_say_whether_the_query_can_be_trusted(tmp_path):
    from lookdev.cli import main
    from lookdev.render.context import headless_context, is_software

    out = tmp_path / "t.json"
    assert main(["render", "--mesh", "bunny", "--env", "none", "--size", "64x36", "--out",
                 str(tmp_path / "x.png"), "--timings", str(out)]) == 0
    report = json.loads(out.read_text())
    assert report["method"].startswith("finish-fenced") and all(v >= 0 for v in report["frame_ms"].values())
    assert report["gpu_timer_query"]["trusted"] is (not is_software(headless_context()))


def test_the_drawn_frame_rate_counts_the_frames_that_drew_not_the_waits_between_them():
    from lookdev.viewer.timers import DrawnFrameRate

    rate = DrawnFrameRate(capacity=4)
    assert rate.fps is None and rate.text().startswith("- fps")
    interval = RollingStats()
    last = 0.0
    for start in (0.0, 1.0, 5.0, 5.1):          # 40 ms frames, drawn now and then, the loop asleep between them
        rate.add(40.0)
        if start:
            interval.add((start - last) * 1e3)
        last = start
    assert rate.fps == pytest.approx(25.0) and "25.0 fps (40.0 ms" in rate.text()
    assert 1000.0 / interval.mean < 1.0          # what the header showed before: the present interval's rate
    rate.add(float("nan")), rate.add(0.0)        # not a frame's time: ignored
    assert rate.fps == pytest.approx(25.0)
    for _ in range(4):
        rate.add(10.0)                           # a rolling window: the recent frames
    assert rate.fps == pytest.approx(100.0)


def test_the_timers_strip_gives_the_table_what_its_text_needs_and_the_text_its_least_width():
    from lookdev.viewer.timers_window import PLOT_MIN, TEXT_MIN, column_widths, section_rows, table_width

    rows = section_rows(["frame/lane0/surface", "frame", "frame/lane0", "frame/present"])
    assert rows == [("frame", "frame"), ("frame/lane0", "  lane0"), ("frame/lane0/surface", "    surface"),
                    ("frame/present", "  present")]
    needs = table_width(98.0, 42.0, 4.0, 14.0)
    assert needs == pytest.approx(98.0 + 3 * 42.0 + 4 * 9.0 + 14.0 + 2.0)
    for width in (480.0, 640.0, 1280.0):
        text, table, plot = column_widths(width, 8.0, needs)
        assert table == pytest.approx(needs) and text >= TEXT_MIN
        assert plot == 0.0 or plot >= PLOT_MIN
        assert text + table + plot <= width - 2 * 8.0 + 8.0 + 1e-9   # the columns and their gaps fit the strip
    assert column_widths(480.0, 8.0, needs)[2] == 0.0     # too narrow for a readable plot: none
    assert column_widths(1280.0, 8.0, needs)[2] > PLOT_MIN
    assert column_widths(300.0, 8.0, needs)[1] < needs   # a strip too narrow: the table gives way (it scrolls)
