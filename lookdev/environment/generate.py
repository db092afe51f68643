"""Generated latlong environments with the features that break image-based lighting tiers (test and benchmark data).

Each generator takes a numpy Generator and a size and returns radiance (h, w, 3) float32 in the latlong frame of
docs/conventions.md (lookdev/environment/latlong.py). The features, each drawn at random within the stated ranges:

  sun       a sky brighter above and a dark ground, plus a disc of angular radius 0.3-3 degrees anywhere above the
            horizon, 1e3-3e4 times the sky (a real sun is 0.27 degrees; 3e4 stays below the chain's half-float
            range, lookdev/environment/prefilter.py);
  lamps     a dim room (0.02-0.3) with 3-8 small lamps of 0.5-2.5 degrees, 30-3000 each;
  window    a dim room with a bright band at the horizon (a window wall): 5-25 degrees tall, 40-180 degrees wide,
            20-300 times the room;
  overcast  a smooth sky, 1-3 at the zenith falling towards the horizon, a darker ground: nothing sharp;
  hot_spot  a nearly black interior (1e-3-1e-2) with one hot spot of 1-6 degrees, 1e2-5e3;
  checker   a checker of squares 2-8 texels wide alternating 0.1 and 1-10 (high frequency at every lobe width).

A disc is a cap w.c > cos(r) of constant radiance; its texels are those whose centre lies in the cap.
`KINDS` names them; `generate(kind, seed, size)` draws one reproducibly.
"""

from __future__ import annotations

import numpy as np

from . import latlong


def _dirs(h: int, w: int) -> np.ndarray:
    return latlong.texel_directions(h, w)


def _random_direction(rng: np.random.Generator, min_y: float = -1.0, max_y: float = 1.0) -> np.ndarray:
    """A uniform direction on the sphere with min_y <= y <= max_y (uniform in y is uniform on the sphere)."""
    y = rng.uniform(min_y, max_y)
    phi = rng.uniform(0.0, 2.0 * np.pi)
    r = np.sqrt(max(0.0, 1.0 - y * y))
    return np.array([r * np.sin(phi), y, -r * np.cos(phi)])


def _colour(rng: np.random.Generator, spread: float = 0.3) -> np.ndarray:
    """A colour of luminance near 1: each channel 1 +- spread."""
    c = rng.uniform(1.0 - spread, 1.0 + spread, 3)
    return c / (c @ np.array([0.2126, 0.7152, 0.0722]))


def _disc(d: np.ndarray, centre: np.ndarray, radius_deg: float) -> np.ndarray:
    """(h, w, 1) mask of the texel centres within radius_deg of centre."""
    return (d @ centre > np.cos(np.radians(radius_deg)))[..., None]


def _sky(d: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A sky brighter towards the zenith over a darker ground."""
    y = d[..., 1:2]
    zenith = rng.uniform(0.5, 2.0)
    sky = zenith * (0.3 + 0.7 * np.maximum(y, 0.0)) * _colour(rng, 0.2)
    ground = rng.uniform(0.05, 0.3) * _colour(rng, 0.2)
    return np.where(y > 0.0, sky, ground * (1.0 + 0.5 * y))


def sun(rng: np.random.Generator, h: int, w: int) -> np.ndarray:
    d = _dirs(h, w)
    sky = _sky(d, rng)
    radius = rng.uniform(0.3, 3.0)
    centre = _random_direction(rng, 0.05, 0.95)
    disc = _disc(d, centre, radius)
    if not disc.any():                     # smaller than a texel: the nearest texel holds it
        disc = (d @ centre >= (d @ centre).max())[..., None]
    return sky + disc * rng.uniform(1e3, 3e4) * _colour(rng, 0.15)


def lamps(rng: np.random.Generator, h: int, w: int) -> np.ndarray:
    d = _dirs(h, w)
    out = rng.uniform(0.02, 0.3) * (1.0 + 0.3 * d[..., 1:2]) * _colour(rng, 0.2)
    for _ in range(int(rng.integers(3, 9))):
        centre = _random_direction(rng, -0.3, 0.98)
        disc = _disc(d, centre, rng.uniform(0.5, 2.5))
        if not disc.any():
            disc = (d @ centre >= (d @ centre).max())[..., None]
        out = out + disc * rng.uniform(30.0, 3000.0) * _colour(rng, 0.3)
    return out


def window(rng: np.random.Generator, h: int, w: int) -> np.ndarray:
    d = _dirs(h, w)
    room = rng.uniform(0.02, 0.3) * (1.0 + 0.3 * d[..., 1:2]) * _colour(rng, 0.2)
    elevation = np.degrees(np.arcsin(np.clip(d[..., 1:2], -1.0, 1.0)))
    azimuth = np.degrees(np.arctan2(d[..., 0:1], -d[..., 2:3]))
    tall, wide = rng.uniform(5.0, 25.0), rng.uniform(40.0, 180.0)
    centre = rng.uniform(-180.0, 180.0)
    off = np.abs((azimuth - centre + 180.0) % 360.0 - 180.0)
    band = (np.abs(elevation - rng.uniform(-2.0, 8.0)) < 0.5 * tall) & (off < 0.5 * wide)
    return room + band * rng.uniform(20.0, 300.0) * float(room.mean()) * _colour(rng, 0.15)


def overcast(rng: np.random.Generator, h: int, w: int) -> np.ndarray:
    d = _dirs(h, w)
    y = d[..., 1:2]
    zenith = rng.uniform(1.0, 3.0)
    sky = zenith * (1.0 + 2.0 * np.maximum(y, 0.0)) / 3.0 * _colour(rng, 0.1)
    lean = _random_direction(rng)                   # a brighter side, smooth
    sky = sky * (1.0 + 0.3 * np.maximum(d @ lean, 0.0))[..., None]
    ground = rng.uniform(0.05, 0.3) * _colour(rng, 0.2) * (1.0 + 0.5 * y)
    return np.where(y > 0.0, sky, ground)


def hot_spot(rng: np.random.Generator, h: int, w: int) -> np.ndarray:
    d = _dirs(h, w)
    out = np.full((h, w, 3), rng.uniform(1e-3, 1e-2)) * _colour(rng, 0.2)
    centre = _random_direction(rng)
    disc = _disc(d, centre, rng.uniform(1.0, 6.0))
    if not disc.any():
        disc = (d @ centre >= (d @ centre).max())[..., None]
    return out + disc * rng.uniform(1e2, 5e3) * _colour(rng, 0.2)


def checker(rng: np.random.Generator, h: int, w: int) -> np.ndarray:
    square = int(rng.integers(2, 9))
    j, i = np.mgrid[0:h, 0:w]
    on = (((i // square) + (j // square)) % 2 == 1)[..., None]
    return np.where(on, rng.uniform(1.0, 10.0) * _colour(rng, 0.3), 0.1 * _colour(rng, 0.1))


KINDS = {"sun": sun, "lamps": lamps, "window": window, "overcast": overcast, "hot_spot": hot_spot,
         "checker": checker}


def generate(kind: str, seed: int, size: tuple[int, int] = (128, 64)) -> np.ndarray:
    """The environment of `kind` drawn from seed, size (w, h) with w = 2 h -> radiance (h, w, 3) float32."""
    if kind not in KINDS:
        raise ValueError(f"unknown generated environment {kind!r}: one of {', '.join(KINDS)}")
    w, h = size
    if w != 2 * h or h < 4:
        raise ValueError(f"a generated environment is w x h with w = 2 h >= 8, not {w}x{h}")
    out = KINDS[kind](np.random.default_rng(seed), h, w)
    return np.ascontiguousarray(np.broadcast_to(out, (h, w, 3)), np.float32)


def name(kind: str, seed: int) -> str:
    """The environment's name in tables: KIND-SEED."""
    return f"{kind}-{seed}"
