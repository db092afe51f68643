"""One executor for batches of independent headless renders (test suites, and any other batch of frames).

Three backends run the same module-level task functions:

- in-process (`jobs=1`): the calling process's own headless context;
- local processes (`jobs=N`): a pool of N spawned processes;
- Dask distributed (`scheduler="tcp://HOST:PORT"`, or `"local"` for a `LocalCluster` of `jobs` workers): Dask is
  an optional extra (`pip install lookdev[distributed]`), imported only here and only when asked for. Workers
  must see the same files (meshes, environments, goldens) under the same paths, as on a shared file system.

Every process (the caller, a pool process, a Dask worker) keeps one `WorkerState`: its headless EGL context, one
renderer with its cached programs, and the last mesh and environment loaded, so consecutive tasks on one worker
that share a mesh or an environment load it once. Frames come from the same `Offscreen` path `lookdev render`
uses; there is no second renderer.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable, Sequence

import numpy as np

from .errors import LookdevError


# -- the per-process render state --------------------------------------------------------------------------------
@dataclass
class Frame:
    """One rendered frame: linear HDR with the exposure applied (what an .exr holds), the display pixels (what a
    .png holds), the renderer string and the metadata `lookdev render` stamps into its files."""

    hdr: np.ndarray
    rgb: np.ndarray
    renderer: str
    metadata: dict[str, str]
    seconds: float


class WorkerState:
    def __init__(self):
        from .gl import headless_context, renderer_string
        from .renderer import Renderer

        self.ctx = headless_context()
        self.renderer_name = renderer_string(self.ctx)
        self.renderer = Renderer(self.ctx)
        self.mesh_path: Path | None = None
        self.env_path: object = ()          # () = nothing loaded yet; None = no environment
        self.targets = {}

    def load(self, scene) -> None:
        """Load the scene's mesh and environment unless they are the ones already loaded."""
        from .environment import load_environment
        from .mesh import load_mesh

        mesh_path = scene.mesh_path()
        if mesh_path != self.mesh_path:
            self.renderer.set_mesh(load_mesh(mesh_path))
            self.mesh_path = mesh_path
        env_path = scene.environment_path()
        if env_path != self.env_path:
            env = load_environment(env_path) if env_path is not None else None
            if env is not None and any(env.fixed.values()):
                print(env.summary(), file=sys.stderr)       # the texel policy's count, as `lookdev render` says
            self.renderer.set_environment(env)
            self.env_path = env_path

    def render(self, scene) -> Frame:
        from .headless import Offscreen, check_image, metadata

        t0 = time.perf_counter()
        self.load(scene)
        size = (scene.width, scene.height)
        if size not in self.targets:
            for target in self.targets.values():
                target.release()
            self.targets = {size: Offscreen(self.ctx, size)}
        cfg = scene.shader_config()
        rgb = self.targets[size].frame(self.renderer, scene, cfg)
        hdr = self.renderer.read_hdr(size) * np.float32(2.0 ** scene.params["exposure"])
        check_image(hdr, rgb)
        meta = metadata(scene, self.renderer_name, self.renderer.frame_config(cfg, scene).label())
        return Frame(np.ascontiguousarray(hdr, np.float32), rgb, self.renderer_name, meta, time.perf_counter() - t0)


_STATE: WorkerState | None = None

# A batch process that shares the machine with others renders and compares on one thread: llvmpipe's rasteriser
# threads and FLIP's OpenMP threads would otherwise ask for every core in every process.
ONE_THREAD = {"LP_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}


def one_thread_per_process() -> None:
    """The initializer of a pool process (before any GL context or OpenMP runtime exists in it)."""
    import os

    os.environ.update(ONE_THREAD)


def worker_state() -> WorkerState:
    """This process's render state, made on first use."""
    global _STATE
    if _STATE is None:
        _STATE = WorkerState()
    return _STATE


def render_frame(scene) -> Frame:
    """Render one scene in this process (a task function: picklable, runs on any backend)."""
    return worker_state().render(scene)


# -- progress ----------------------------------------------------------------------------------------------------
class Progress:
    """A progress bar on stderr: redrawn in place on a terminal, one line per step otherwise."""

    def __init__(self, total: int, label: str, stream=None, enabled: bool = True):
        self.total, self.label, self.done = total, label, 0
        self.stream = stream or sys.stderr
        self.enabled = enabled and total > 0
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())

    def step(self, what: str = "") -> None:
        self.done += 1
        if not self.enabled:
            return
        if self.tty:
            filled = int(30 * self.done / self.total)
            self.stream.write(f"\r{self.label} [{'#' * filled}{'.' * (30 - filled)}] {self.done}/{self.total} "
                              f"{what[:40]:<40}")
            if self.done == self.total:
                self.stream.write("\n")
        else:
            self.stream.write(f"{self.label} [{self.done}/{self.total}] {what}\n")
        self.stream.flush()


# -- the executor ------------------------------------------------------------------------------------------------
def check_jobs(jobs) -> int:
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise LookdevError(f"--jobs must be a whole number >= 1, got {jobs!r}")
    return jobs


class Executor:
    """Runs `fn(item)` for independent items and returns the results in the items' order."""

    def __init__(self, jobs: int = 1, scheduler: str | None = None):
        self.jobs = check_jobs(jobs)
        self.scheduler = scheduler
        if scheduler is not None and not (scheduler == "local" or scheduler.startswith(("tcp://", "tls://",
                                                                                        "inproc://"))):
            raise LookdevError(f"--scheduler must be tcp://HOST:PORT (a running Dask scheduler) or 'local', "
                               f"got '{scheduler}'")

    def describe(self) -> str:
        if self.scheduler == "local":
            return f"Dask LocalCluster of {self.jobs} workers"
        if self.scheduler:
            return f"Dask scheduler {self.scheduler}"
        return "in-process" if self.jobs == 1 else f"{self.jobs} processes"

    def map(self, fn: Callable, items: Sequence, progress: Progress | None = None,
            names: Iterable[str] | None = None) -> list:
        items = list(items)
        names = list(names) if names is not None else [str(i) for i in range(len(items))]
        progress = progress or Progress(len(items), "", enabled=False)
        if self.scheduler is not None:
            return self._map_dask(fn, items, names, progress)
        if self.jobs == 1 or len(items) <= 1:
            out = []
            for item, name in zip(items, names):
                out.append(fn(item))
                progress.step(name)
            return out
        return self._map_processes(fn, items, names, progress)

    def _map_processes(self, fn, items, names, progress) -> list:
        """N one-process pools, each given a contiguous share of the items: callers order items so that
        neighbours share a mesh and an environment, and a process then loads (and prefilters) each once."""
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor, as_completed

        results = [None] * len(items)
        # spawn, not fork: a forked child would inherit the parent's GL state; each process makes its own context
        context = multiprocessing.get_context("spawn")
        count = min(self.jobs, len(items))
        bounds = [round(k * len(items) / count) for k in range(count + 1)]
        pools = [ProcessPoolExecutor(max_workers=1, mp_context=context, initializer=one_thread_per_process)
                 for _ in range(count)]
        try:
            futures = {pools[k].submit(fn, items[i]): i for k in range(count) for i in range(bounds[k], bounds[k + 1])}
            for future in as_completed(futures):
                i = futures[future]
                results[i] = future.result()
                progress.step(names[i])
        finally:
            for pool in pools:
                pool.shutdown(cancel_futures=True)
        return results

    def _map_dask(self, fn, items, names, progress) -> list:
        try:
            from distributed import Client, LocalCluster, as_completed
        except ImportError:
            raise LookdevError("--scheduler needs Dask distributed: pip install 'lookdev[distributed]'") from None
        cluster = None
        try:
            if self.scheduler == "local":
                cluster = LocalCluster(n_workers=self.jobs, threads_per_worker=1, processes=True,
                                       dashboard_address=None, env=dict(ONE_THREAD))
                client = Client(cluster)
            else:
                client = Client(self.scheduler, timeout=10)
        except OSError as exc:
            if cluster is not None:
                cluster.close()
            raise LookdevError(f"cannot reach the Dask scheduler '{self.scheduler}': {exc}") from None
        try:
            futures = client.map(fn, items, pure=False)
            index = {f.key: i for i, f in enumerate(futures)}
            results = [None] * len(items)
            for future in as_completed(futures):
                i = index[future.key]
                results[i] = future.result()
                progress.step(names[i])
            return results
        finally:
            client.close()
            if cluster is not None:
                cluster.close()


def add_executor_arguments(parser) -> None:
    """--jobs and --scheduler, the same on every batch command."""
    parser.add_argument("--jobs", "-j", type=int, default=1, metavar="N",
                        help="render in N processes, each with its own headless context (default 1: in-process)")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="run the renders on Dask distributed: tcp://HOST:PORT of a running scheduler, or "
                             "'local' for a LocalCluster of --jobs workers (pip install 'lookdev[distributed]')")


def executor_from_args(args) -> Executor:
    return Executor(args.jobs, args.scheduler)
