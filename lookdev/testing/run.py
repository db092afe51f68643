"""Running a suite: render each case (on any executor backend), compare it with its golden, and sort out goldens
made on another renderer. The same `check_frame` serves the pytest plugin."""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .compare import Comparison, compare_arrays, display_uint8
from ..errors import LookdevError
from .suite import Case, Suite


def renderer_family(renderer: str) -> str:
    """The family a golden is pinned to: the first word of GL_RENDERER ('llvmpipe', 'nvidia', 'amd', ...),
    without a leading 'Mesa'. Goldens made in one family compare with the case's tolerance across driver and
    library versions; across families, with the suite's renderer_tolerance."""
    name = renderer.split("|")[0].strip()
    words = [w for w in re.split(r"[\s(/]+", name) if w]
    if words and words[0].lower() == "mesa" and len(words) > 1:
        words = words[1:]
    return words[0].lower() if words else "?"


@dataclass
class CaseJob:
    """What a worker needs to render and check one case (picklable)."""

    case: Case
    golden: Path | None                      # None: render only (--update)
    renderer_tolerance: dict[str, float] | None = None
    keep_images: bool = True                 # send back the report images of a failing case


@dataclass
class CaseResult:
    name: str
    status: str                              # "pass", "fail" or "rendered" (an --update render)
    renderer: str
    seconds: float
    metrics: dict[str, float] = field(default_factory=dict)
    failures: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    tolerance: dict[str, float] = field(default_factory=dict)
    hdr: np.ndarray | None = None            # the new render (linear), for goldens and reports
    metadata: dict[str, str] = field(default_factory=dict)
    images: dict[str, np.ndarray] = field(default_factory=dict)   # reference / new / flip_map, when failing

    @property
    def passed(self) -> bool:
        return self.status in ("pass", "rendered")


def run_case(job: CaseJob) -> CaseResult:
    """Render one case in this process and compare it with its golden (a task function for the executor)."""
    from ..batch.executor import render_frame

    frame = render_frame(job.case.scene)
    if job.golden is None:
        return CaseResult(job.case.name, "rendered", frame.renderer, frame.seconds, hdr=frame.hdr,
                          metadata=frame.metadata)
    result = check_frame(job.case, frame, job.golden, job.renderer_tolerance, job.keep_images)
    return result


def read_golden(path: Path) -> tuple[np.ndarray, dict[str, str]]:
    from .compare import as_rgb
    from ..io.images import read_image

    pixels, attributes = read_image(path)
    return as_rgb(pixels, str(path)), attributes


def check_frame(case: Case, frame, golden: Path, renderer_tolerance=None, keep_images: bool = True) -> CaseResult:
    """Compare a rendered frame with the golden EXR at `golden` under the case's (or the renderer) tolerance."""
    reference, attributes = read_golden(golden)
    made_on = attributes.get("lookdev:renderer", "an unknown renderer")
    result = CaseResult(case.name, "pass", frame.renderer, frame.seconds, hdr=frame.hdr, metadata=frame.metadata)
    tolerance = case.tolerance
    if made_on != frame.renderer:
        note = f"golden made on {made_on}, running on {frame.renderer}"
        if renderer_family(made_on) == renderer_family(frame.renderer):
            result.notes.append(f"{note} (same family '{renderer_family(made_on)}': the case's tolerance)")
        elif renderer_tolerance:
            tolerance = renderer_tolerance
            result.notes.append(f"{note}: renderer_tolerance applies")
        else:
            result.failures.append(f"{note}; set renderer_tolerance in the suite to compare across renderer "
                                   "families, or run with --update on this renderer")
    result.tolerance = dict(tolerance)
    changed = settings_changes(attributes.get("lookdev:settings"), frame.metadata.get("lookdev:settings"))
    if changed:
        result.notes.append(f"settings differ from the golden's: {', '.join(changed)}")
    if reference.shape != frame.hdr.shape:
        h, w = reference.shape[:2]
        result.failures.append(f"the golden is {w}x{h}, the case renders {frame.hdr.shape[1]}x{frame.hdr.shape[0]}"
                               "; run with --update")
        result.status = "fail"
        return result
    comparison = compare_arrays(reference, frame.hdr, hdr=True, flip_threshold=case.flip_threshold)
    result.metrics = comparison.metrics
    result.failures += comparison.failures(tolerance)
    if result.failures:
        result.status = "fail"
        if keep_images:
            result.images = report_images(case, reference, frame, comparison)
    return result


def report_images(case: Case, reference: np.ndarray, frame, comparison: Comparison) -> dict[str, np.ndarray]:
    """The golden and the new render through the case's display transform, and the FLIP error map."""
    scene = case.scene
    return {"reference": display_uint8(reference, True, 0.0, scene.tonemap),
            "new": display_uint8(frame.hdr, True, 0.0, scene.tonemap),
            "flip_map": comparison.flip_map}


def settings_changes(golden_json: str | None, new_json: str | None) -> list[str]:
    """The settings keys (params.NAME for parameters) whose values differ between a golden and a new render."""
    try:
        old, new = json.loads(golden_json or "{}"), json.loads(new_json or "{}")
    except json.JSONDecodeError:
        return []
    for settings in (old, new):
        if isinstance(settings, dict) and "size" in settings:
            settings.setdefault("samples", 1)    # settings written before supersampling: one sample
    changed = []
    for key in sorted(set(old) | set(new)):
        if key == "params" and isinstance(old.get(key), dict) and isinstance(new.get(key), dict):
            changed += [f"params.{p}" for p in sorted(set(old[key]) | set(new[key]))
                        if old[key].get(p) != new[key].get(p)]
        elif old.get(key) != new.get(key):
            changed.append(key)
    return changed


def golden_samples(path: Path) -> int:
    """The samples per pixel a golden was rendered with (its `lookdev:samples` attribute; a golden made before
    lookdev supersampled has none and was one sample)."""
    import OpenImageIO as oiio

    from ..scene.supersample import SAMPLES

    image = oiio.ImageInput.open(str(path))
    if image is None:
        raise LookdevError(f"{path}: cannot read the golden: {oiio.geterror()}")
    try:
        text = image.spec().get_string_attribute("lookdev:samples", "1")
    finally:
        image.close()
    return SAMPLES.parse(text, f"{path}: lookdev:samples")


def use_golden_samples(case: Case, golden: Path) -> None:
    """A case that names no sample count renders with its golden's."""
    if case.samples_from_golden and golden.is_file():
        case.scene.samples = golden_samples(golden)


def jobs_for(suite: Suite, cases: list[Case], update: bool) -> list[CaseJob]:
    """One job per case; a normal run needs every golden (else the suite is broken: run with --update). A case
    without `samples` renders with its golden's sample count (an --update keeps it)."""
    jobs = []
    for case in cases:
        golden = suite.golden_path(case)
        if golden.exists() and not golden.is_file():
            raise LookdevError(f"{suite.path}: the golden of case '{case.name}' ({golden}) is a folder or "
                               "device, not an EXR file")
        if not update and not golden.is_file():
            raise LookdevError(f"{suite.path}: case '{case.name}' has no golden ({golden}); run with --update")
        use_golden_samples(case, golden)
        jobs.append(CaseJob(case, None if update else golden, suite.renderer_tolerance))
    return jobs


def run_suite(suite: Suite, cases: list[Case], executor, update: bool = False, progress=None) -> list[CaseResult]:
    """Every case's result, in suite order. The cases are handed out by affinity to their environment, mesh and
    configuration (executor.AffinityQueue), so a worker reuses what it has loaded and compiled."""
    jobs = jobs_for(suite, cases, update)
    order = sorted(range(len(jobs)), key=lambda i: locality_key(jobs[i].case))
    results = executor.map(run_case, [jobs[i] for i in order], progress=progress,
                           names=[cases[i].name for i in order], keys=[locality_key(jobs[i].case) for i in order],
                           lost=lost_case)
    out = [None] * len(jobs)
    for i, result in zip(order, results):
        out[i] = result
    return out


def lost_case(job: CaseJob, why: str) -> CaseResult:
    """The result of a case whose worker process died under it: a failure saying so (the run goes on)."""
    return CaseResult(job.case.name, "fail", "unknown renderer", 0.0, failures=[why])


def locality_key(case: Case) -> tuple[str, str, str]:
    scene = case.scene
    return str(scene.environment_path() or ""), str(scene.mesh_path()), scene.config.text


def write_goldens(suite: Suite, results: list[CaseResult]) -> list[Path]:
    """Write each rendered case's golden EXR (atomically), with its settings and renderer in the metadata."""
    from ..io.images import write_exr_atomic

    suite.golden_dir.mkdir(exist_ok=True)
    written = []
    for result in results:
        path = suite.golden_dir / f"{result.name}.exr"
        write_exr_atomic(path, result.hdr, {**result.metadata, "lookdev:case": result.name,
                                            "lookdev:suite": suite.path.name})
        written.append(path)
    return written


def result_line(result: CaseResult, width: int) -> str:
    order = ("flip_mean", "fraction", "rmse", "psnr", "max_abs")
    metrics = "  ".join(f"{k} {v:.4g}" for k, v in ((k, result.metrics[k]) for k in order if k in result.metrics))
    line = f"{result.status.upper():<4}  {result.name:<{width}}  {metrics}  ({result.seconds:.2f} s)"
    if result.failures:
        line += "\n      " + "\n      ".join(result.failures)
    if result.notes:
        line += "\n      note: " + "\n      note: ".join(result.notes)
    return line
