"""One executor for batches of independent headless renders (test suites, and any other batch of frames).

Three backends run the same module-level task functions:

- in-process (`jobs=1`): the calling process's own headless context (its libraries use every core);
- local processes (`jobs=N`): N spawned processes, started once per run, each with cores/N threads for
  llvmpipe, OpenMP (FLIP) and OpenBLAS, fed one item at a time by affinity (`AffinityQueue`: a worker keeps to
  the environment, mesh and program it has loaded; one that runs out takes over the largest group left) and
  sharing each environment's prefiltered chain through a folder that lasts as long as the run;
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

from .affinity import AffinityQueue
from ..errors import LookdevError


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
        from ..render.context import headless_context, renderer_string
        from ..render.renderer import Renderer

        self.ctx = headless_context()
        self.renderer_name = renderer_string(self.ctx)
        self.renderer = Renderer(self.ctx)
        self.mesh_path: Path | None = None
        self.env_path: object = ()          # () = nothing loaded yet; None = no environment
        self.targets = {}

    def load(self, scene) -> None:
        """Load the scene's mesh and environment unless they are the ones already loaded."""
        from ..environment.image import load_environment
        from ..mesh.load import load_mesh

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
        from ..render.headless import Offscreen, check_image, metadata

        from ..registry.config import check_environment_choices

        check_environment_choices(scene.shader_config(), scene.environment_path() is not None)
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

# The thread pools a worker's libraries start: llvmpipe's rasteriser threads, FLIP's OpenMP threads, OpenBLAS's.
THREAD_VARIABLES = ("LP_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS")


def usable_cores() -> int:
    import os

    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:          # not on Linux
        return max(1, os.cpu_count() or 1)


def worker_threads(jobs: int, cores: int | None = None) -> int:
    """Threads per worker so that `jobs` workers together ask for the machine's cores and no more: on 2 cores,
    2 workers get one thread each (llvmpipe and OpenMP threads of two processes contending for two cores spin and
    switch instead of working); on 16 cores, 2 workers get 8."""
    return max(1, (cores or usable_cores()) // jobs)


def worker_environment(jobs: int, run_cache: str | None = None) -> dict[str, str]:
    """The environment variables a batch worker starts with (before any GL context or OpenMP runtime exists in
    it): its thread counts and, for workers on this machine, the run's shared cache folder."""
    from ..io.run_cache import RUN_CACHE_VARIABLE

    env = {name: str(worker_threads(jobs)) for name in THREAD_VARIABLES}
    if run_cache is not None:
        env[RUN_CACHE_VARIABLE] = run_cache
    return env


def start_worker(env: dict[str, str]) -> None:
    """The initializer of a pool process."""
    import os

    os.environ.update(env)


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


def check_scheduler(scheduler: str | None) -> str | None:
    """None, 'local', or the address of a running Dask scheduler: tcp:// or tls:// with a host and a port in
    [1, 65535] (Dask's own parser raises ValueError on a missing or non-numeric port). An inproc:// address lives
    inside the process that made it: no command line can reach one."""
    if scheduler is None or scheduler == "local":
        return scheduler
    usage = f"--scheduler must be tcp://HOST:PORT (a running Dask scheduler) or 'local', got '{scheduler}'"
    if not isinstance(scheduler, str):
        raise LookdevError(usage)
    scheme, sep, rest = scheduler.partition("://")
    if not sep or scheme not in ("tcp", "tls"):
        raise LookdevError(usage)
    host, colon, port = rest.rpartition(":")
    if host.startswith("[") and host.endswith("]"):       # an IPv6 address, [::1]:8786
        host = host[1:-1]
    if not colon or not host or any(c in host for c in "[]/ ") or not port.isdigit() \
            or not 1 <= int(port) <= 65535:
        raise LookdevError(f"{usage}: a host and a port in [1, 65535] are needed")
    return scheduler


class Executor:
    """Runs `fn(item)` for independent items and returns the results in the items' order."""

    def __init__(self, jobs: int = 1, scheduler: str | None = None):
        self.jobs = check_jobs(jobs)
        self.scheduler = check_scheduler(scheduler)

    @property
    def in_process(self) -> bool:
        return self.scheduler is None and self.jobs == 1

    def preflight(self) -> None:
        """Fail before any work when the backend cannot run: Dask not installed, or its scheduler unreachable
        (for commands that do other work before their batch)."""
        if self.scheduler is None:
            return
        _import_distributed()
        if self.scheduler != "local":
            from distributed import Client

            client = self._connect(Client)
            client.close()

    def _connect(self, client_class):
        try:
            return client_class(self.scheduler, timeout=10)
        except (OSError, ValueError, TypeError) as exc:     # unreachable; TLS without a security context
            raise LookdevError(f"cannot reach the Dask scheduler '{self.scheduler}': {exc}") from None

    def describe(self) -> str:
        if self.scheduler == "local":
            return f"Dask LocalCluster of {self.jobs} workers"
        if self.scheduler:
            return f"Dask scheduler {self.scheduler}"
        return "in-process" if self.jobs == 1 else f"{self.jobs} processes"

    def map(self, fn: Callable, items: Sequence, progress: Progress | None = None,
            names: Iterable[str] | None = None, keys: Sequence[tuple] | None = None,
            lost: Callable[[object, str], object] | None = None) -> list:
        """`keys`: each item's affinity key, most significant part first (a suite's environment, mesh,
        configuration): local processes keep a worker on items that share what it has loaded (AffinityQueue).
        `lost(item, why)`: the result of an item whose worker process died under it (a library that exits the
        process, a crash); the worker is replaced and the run goes on. Without it such an item is an error naming
        it."""
        items = list(items)
        names = list(names) if names is not None else [str(i) for i in range(len(items))]
        progress = progress or Progress(len(items), "", enabled=False)
        if self.scheduler is not None:
            return self._map_dask(fn, items, names, progress, lost)
        if self.jobs == 1 or len(items) <= 1:
            out = []
            for item, name in zip(items, names):
                out.append(fn(item))
                progress.step(name)
            return out
        keys = [tuple(k) for k in keys] if keys is not None else [()] * len(items)
        return self._map_processes(fn, items, names, progress, keys, lost)

    def _map_processes(self, fn, items, names, progress, keys, lost=None) -> list:
        """One single-process pool per worker, started once for the run and fed one item at a time: a worker
        that finishes is handed the next item by affinity (AffinityQueue), so the work stays balanced while each
        worker loads few environments and meshes. Workers share each environment's prefiltered chain through a
        folder that lives as long as the run (lookdev/io/run_cache.py), so a worker that takes over another
        worker's environment reads its chain (or waits for it) instead of building it again."""
        import multiprocessing
        import tempfile
        from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
        from concurrent.futures.process import BrokenProcessPool

        results = [None] * len(items)
        # spawn, not fork: a forked child would inherit the parent's GL state; each process makes its own context
        context = multiprocessing.get_context("spawn")
        count = min(self.jobs, len(items))
        queue = AffinityQueue(keys, count)
        with tempfile.TemporaryDirectory(prefix="lookdev-run-") as run_cache:
            env = worker_environment(self.jobs, run_cache)
            def pool():
                return ProcessPoolExecutor(max_workers=1, mp_context=context, initializer=start_worker,
                                           initargs=(env,))

            pools = [pool() for _ in range(count)]
            running = {}

            def feed(worker: int) -> None:
                i = queue.next_for(worker)
                if i is not None:
                    running[pools[worker].submit(fn, items[i])] = (worker, i)

            try:
                for worker in range(count):
                    feed(worker)
                while running:
                    done, _ = wait(running, return_when=FIRST_COMPLETED)
                    for future in done:
                        worker, i = running.pop(future)
                        try:
                            results[i] = future.result()
                        except BrokenProcessPool:
                            why = f"the worker process died while running '{names[i]}' (exit status " \
                                  f"{_exit_status(pools[worker])})"
                            if lost is None:
                                raise LookdevError(why) from None
                            results[i] = lost(items[i], why)
                            pools[worker].shutdown(cancel_futures=True)
                            pools[worker] = pool()
                        progress.step(names[i])
                        feed(worker)
            finally:
                for pool in pools:
                    pool.shutdown(cancel_futures=True)
        return results

    def _map_dask(self, fn, items, names, progress, lost=None) -> list:
        import tempfile

        _import_distributed()
        if self.scheduler == "local":                  # workers on this machine share the run's folder
            with tempfile.TemporaryDirectory(prefix="lookdev-run-") as run_cache:
                return self._run_dask(fn, items, names, progress, worker_environment(self.jobs, run_cache), lost)
        return self._run_dask(fn, items, names, progress, None, lost)

    def _run_dask(self, fn, items, names, progress, local_env, lost=None) -> list:
        """As `_map_processes`, on Dask: a worker that dies under an item is restarted by its nanny and the item
        tried again; once it has killed `distributed.scheduler.allowed-failures` + 1 workers the scheduler gives
        it up (KilledWorker), and the item gets `lost(item, why)` (else an error naming it) while the run goes on."""
        from distributed import Client, KilledWorker, LocalCluster, as_completed

        cluster = None
        if local_env is not None:
            # no more workers than items, as local processes (--jobs 100000 starts as many as there is work)
            cluster = _start_local_cluster(LocalCluster, max(1, min(self.jobs, len(items))), local_env)
            client = Client(cluster)
        else:
            client = self._connect(Client)
        try:
            futures = client.map(fn, items, pure=False)
            index = {f.key: i for i, f in enumerate(futures)}
            results = [None] * len(items)
            for future in as_completed(futures):
                i = index[future.key]
                try:
                    results[i] = future.result()
                except KilledWorker as exc:
                    why = (f"the Dask worker process died while running '{names[i]}', on every worker it was "
                           f"tried on ({exc})")
                    if lost is None:
                        raise LookdevError(why) from None
                    results[i] = lost(items[i], why)
                progress.step(names[i])
            return results
        finally:
            client.close()
            if cluster is not None:
                cluster.close()


def _start_local_cluster(cluster_class, workers: int, env: dict, tries: int = 2):
    """A LocalCluster of `workers` single-threaded processes. Dask starts its IO loop in a thread and gives it 10 s;
    on a loaded machine it can miss that (an AssertionError from inside Dask), so it is tried again once, and a
    second miss is an error naming what failed, not Dask's traceback.

    Its scheduler hands a worker one item at a time (worker-saturation 1.0; Dask's default of 1.1 gives a
    single-threaded worker a second item to hold): a worker that dies then takes only the item it was running
    with it, and an item queued behind it is not counted among the suspects (KilledWorker)."""
    import dask

    for attempt in range(tries):
        try:
            with dask.config.set({"distributed.scheduler.worker-saturation": 1.0}):
                return cluster_class(n_workers=workers, threads_per_worker=1, processes=True,
                                     dashboard_address=None, env=env)
        except (AssertionError, TimeoutError, OSError) as exc:
            why = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__
    raise LookdevError(f"could not start a Dask LocalCluster of {workers} workers after {tries} tries ({why}); "
                       "run without --scheduler, or with --jobs N for local processes")


def _exit_status(pool) -> str:
    """The exit code of a broken single-process pool's process, as text ('unknown' where it is gone)."""
    codes = [p.exitcode for p in (getattr(pool, "_processes", None) or {}).values()]
    return ", ".join(str(c) for c in codes if c is not None) or "unknown"


def _import_distributed() -> None:
    try:
        import distributed  # noqa: F401
    except ImportError:
        raise LookdevError("--scheduler needs Dask distributed: pip install 'lookdev[distributed]'") from None


def add_executor_arguments(parser) -> None:
    """--jobs and --scheduler, the same on every batch command."""
    parser.add_argument("--jobs", "-j", type=int, default=1, metavar="N",
                        help="render in N processes, each with its own headless context and cores/N threads "
                             "(default 1: in-process)")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="run the renders on Dask distributed: tcp://HOST:PORT of a running scheduler, or "
                             "'local' for a LocalCluster of --jobs workers (pip install 'lookdev[distributed]')")


def executor_from_args(args) -> Executor:
    return Executor(args.jobs, args.scheduler)
