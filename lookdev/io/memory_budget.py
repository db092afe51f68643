"""Memory budgets: a job whose peak memory would pass what it may use is refused before it starts, with a message
naming the estimate, the limit and what to change, instead of growing until the kernel kills it.

The limit is LIMIT_VARIABLE where it is set ("2G", "1500M", or bytes), else the memory the system reports
available (MemAvailable of /proc/meminfo); where neither is known, nothing is refused.

The estimates are linear in the pixels a job holds, with coefficients from the peaks benchmarks/bench_memory.py
measured (each job in its own process, docs/performance.md) and a margin: a render grew by about 73 bytes a pixel
(2048x2048 to 4096x4096), --reference by about 100 in all (480x270 to 1920x1080), compare by about 8:
  * a render: the GPU's targets of the frame (HDR colour, depth, the float32 G-buffer; with texture maps the
    G-buffer's texture coordinates and derivatives), the read-back and the written image;
  * `--reference`: a render's, plus the per-pixel state of the tiled Monte Carlo integration (the estimate and
    its spread, the control variates, the plan's weights; lookdev/reference/mc_tiles.py);
  * `compare`: the FLIP map (float32), an HDR reference's luminance and the heat map; the images themselves are
    streamed in bands (lookdev/testing/compare.py);
each plus BASE_BYTES, the process itself (Python, numpy, the GL driver, the bundled assets).
"""

from __future__ import annotations

import os

from ..errors import LookdevError

LIMIT_VARIABLE = "LOOKDEV_MEMORY_LIMIT"
BASE_BYTES = 450 << 20
RENDER_BYTES_PER_PIXEL = 80
MAPS_BYTES_PER_PIXEL = 50            # ... added where the frame reads texture maps
REFERENCE_BYTES_PER_PIXEL = 120      # ... added to a render's for --reference
COMPARE_BYTES_PER_PIXEL = 16
_UNITS = {"": 1, "K": 1 << 10, "M": 1 << 20, "G": 1 << 30, "T": 1 << 40}


def parse_size(text: str) -> int:
    """'2G', '1500M', '512k', '1073741824' -> bytes."""
    t = text.strip().upper().removesuffix("B").removesuffix("I")
    unit = t[-1:] if t[-1:] in _UNITS and not t[-1:].isdigit() else ""
    number = t[:-1] if unit else t
    try:
        value = float(number)
    except ValueError:
        value = -1.0
    if not value > 0 or value != value or value == float("inf"):
        raise LookdevError(f"{LIMIT_VARIABLE}={text!r}: give a size such as 2G, 1500M or a number of bytes")
    return int(value * _UNITS[unit])


def limit() -> tuple[int, str] | None:
    """(bytes, where the limit comes from), or None where no limit is known."""
    text = os.environ.get(LIMIT_VARIABLE, "")
    if text.strip():
        return parse_size(text), f"{LIMIT_VARIABLE}={text.strip()}"
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024, "the memory available (MemAvailable)"
    except (OSError, ValueError, IndexError):
        pass
    return None


def gigabytes(n: int) -> str:
    return f"{n / (1 << 30):.2f} GB"


def check(job: str, estimate: int, advice: str) -> None:
    """Refuse `job` (a short description) when its estimated peak passes the limit (module docstring)."""
    known = limit()
    if known is None:
        return
    most, where = known
    if estimate > most:
        raise LookdevError(f"{job} would need about {gigabytes(estimate)} of memory, more than {gigabytes(most)} "
                           f"({where}); nothing was started. {advice}")


def render_estimate(width: int, height: int, maps: bool = False, reference: bool = False) -> int:
    per_pixel = RENDER_BYTES_PER_PIXEL + (MAPS_BYTES_PER_PIXEL if maps else 0) \
        + (REFERENCE_BYTES_PER_PIXEL if reference else 0)
    return BASE_BYTES + per_pixel * width * height


def compare_estimate(width: int, height: int) -> int:
    return BASE_BYTES + COMPARE_BYTES_PER_PIXEL * width * height


def check_render(width: int, height: int, maps: bool = False, reference: bool = False) -> None:
    what = "--reference" if reference else "the render"
    check(f"{what} at {width}x{height}", render_estimate(width, height, maps, reference),
          "Render at a smaller --size (memory grows with the pixels).")


def check_compare(width: int, height: int) -> None:
    check(f"comparing two {width}x{height} images", compare_estimate(width, height),
          "Compare smaller images (crops or downscaled copies).")
