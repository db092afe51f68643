"""The `lookdev_snapshot` pytest fixture (registered under the `pytest11` entry point when lookdev is installed).

    def test_red_ball(lookdev_snapshot):
        lookdev_snapshot({"mesh": "shaderball", "params": {"base_color": [0.8, 0.1, 0.1]}, "size": "320x180"},
                         "red_ball", tolerance={"flip_mean": 0.01})

The first argument is a `Scene`, a scene TOML file, or a table of the keys a `lookdev test` case takes
(`samples` among them: jittered samples per pixel; a table without it renders with its golden's count). Goldens
are EXRs in `golden/` beside the test file; `pytest --lookdev-update` (re)writes them. A mismatch fails with the
metrics and the paths of reference | new | FLIP images written in the test's tmp_path. Every process renders in
its own headless context, so `pytest -n auto` (pytest-xdist) works.
"""

from __future__ import annotations

import copy
from pathlib import Path

import pytest

DEFAULT_TOLERANCE = {"flip_mean": 0.01}


def pytest_addoption(parser):
    group = parser.getgroup("lookdev")
    group.addoption("--lookdev-update", action="store_true",
                    help="lookdev_snapshot: render and (re)write the golden images instead of comparing")


class Snapshot:
    def __init__(self, request, tmp_path: Path):
        self.test_file = Path(str(request.node.fspath))
        self.golden_dir = self.test_file.parent / "golden"
        self.update = request.config.getoption("--lookdev-update")
        self.tmp_path = tmp_path

    def case(self, scene_or_kwargs, name: str, tolerance, flip_threshold):
        from .compare import DEFAULT_FLIP_THRESHOLD
        from ..errors import LookdevError
        from ..scene.scene import Scene, load_scene
        from .suite import CASE_KEYS, NAME_RE, Case, build_case

        if not isinstance(name, str) or not NAME_RE.match(name):
            raise LookdevError(f"name must be letters, digits, '_', '-', '.', got {name!r}")
        if isinstance(scene_or_kwargs, dict):
            unknown = set(scene_or_kwargs) - (CASE_KEYS - {"name", "tolerance", "flip_threshold"})
            if unknown:
                raise LookdevError(f"unknown key(s) {', '.join(sorted(unknown))}; allowed: "
                                   f"{', '.join(sorted(CASE_KEYS - {'name', 'tolerance', 'flip_threshold'}))}")
            table = {"tolerance": tolerance or DEFAULT_TOLERANCE, **scene_or_kwargs, "name": name}
            if flip_threshold is not None:
                table["flip_threshold"] = flip_threshold
            return build_case(table, self.test_file)
        from .compare import check_flip_threshold, check_tolerance

        if isinstance(scene_or_kwargs, Scene):
            scene = copy.deepcopy(scene_or_kwargs)
        elif isinstance(scene_or_kwargs, (str, Path)):
            path = Path(scene_or_kwargs)
            scene = load_scene(path if path.is_absolute() else self.test_file.parent / path)
        else:
            raise LookdevError("lookdev_snapshot: give a Scene, a scene TOML file or a table of case keys, "
                               f"got {type(scene_or_kwargs).__name__}")
        threshold = DEFAULT_FLIP_THRESHOLD if flip_threshold is None else flip_threshold
        return Case(name, scene, check_tolerance(tolerance or DEFAULT_TOLERANCE, "tolerance"),
                    check_flip_threshold(threshold, "flip_threshold"))

    def __call__(self, scene_or_kwargs, name: str, tolerance: dict | None = None,
                 renderer_tolerance: dict | None = None, flip_threshold: float | None = None):
        """Render and compare with golden/NAME.exr; returns the CaseResult (metrics, notes). Bad input (an
        unknown key, a missing mesh, an unknown metric) fails the test with lookdev's message."""
        from ..errors import LookdevError

        try:
            return self._snapshot(scene_or_kwargs, name, tolerance, renderer_tolerance, flip_threshold)
        except LookdevError as exc:
            message = str(exc)
        pytest.fail(f"lookdev_snapshot: {message}", pytrace=False)

    def _snapshot(self, scene_or_kwargs, name, tolerance, renderer_tolerance, flip_threshold):
        from .compare import check_tolerance, strip
        from ..batch.executor import render_frame
        from ..io.images import write_exr_atomic, write_png_atomic
        from .run import CaseResult, check_frame, use_golden_samples

        case = self.case(scene_or_kwargs, name, tolerance, flip_threshold)
        if renderer_tolerance is not None:
            renderer_tolerance = check_tolerance(renderer_tolerance, "renderer_tolerance")
        golden = self.golden_dir / f"{name}.exr"
        use_golden_samples(case, golden)
        frame = render_frame(case.scene)
        if self.update:
            self.golden_dir.mkdir(exist_ok=True)
            write_exr_atomic(golden, frame.hdr, {**frame.metadata, "lookdev:case": name})
            return CaseResult(name, "rendered", frame.renderer, frame.seconds, hdr=frame.hdr)
        if not golden.is_file():
            pytest.fail(f"lookdev_snapshot '{name}': no golden at {golden}; run pytest with --lookdev-update",
                        pytrace=False)
        result = check_frame(case, frame, golden, renderer_tolerance)
        if not result.passed:
            paths = [write_exr_atomic(self.tmp_path / f"{name}_new.exr", frame.hdr, frame.metadata)]
            if result.images:
                images = result.images
                paths.insert(0, write_png_atomic(self.tmp_path / f"{name}_diff.png",
                                                 strip(images["reference"], images["new"], images["flip_map"]), {}))
            metrics = ", ".join(f"{k} {v:.6g}" for k, v in result.metrics.items())
            pytest.fail(f"lookdev_snapshot '{name}' differs from {golden}: {'; '.join(result.failures)}\n"
                        f"metrics: {metrics}\n" + "".join(f"note: {n}\n" for n in result.notes) +
                        "reference | new | FLIP error: " + ", ".join(str(p) for p in paths), pytrace=False)
        return result


@pytest.fixture
def lookdev_snapshot(request, tmp_path):
    """lookdev_snapshot(scene_or_kwargs, name, tolerance=None): compare a headless render with golden/NAME.exr."""
    return Snapshot(request, tmp_path)
