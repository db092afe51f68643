"""SH irradiance quality (lookdev/environment/sh_quality.py): the minimum and the error against the exact table."""

import numpy as np

from lookdev.environment import latlong, sh
from lookdev.environment.sh_quality import quality


def sun_sky(h=32, w=64):
    d = latlong.texel_directions(h, w)
    sun = 2000.0 * (np.sum((d - latlong.dir_from_uv(0.3, 0.25)) ** 2, axis=-1) < 0.004)[..., None]
    return (0.05 + sun * np.ones(3)).astype(np.float32)


def test_a_constant_environment_is_exact():
    rad = np.full((32, 64, 3), 0.5, np.float32)
    q = quality(rad, sh.project(rad, 3))
    assert abs(q.min_luminance - 0.5 * np.pi) < 2e-2 and q.rms_rel < 1e-2


def test_a_sun_rings_negative_and_more_bands_are_closer():
    rad = sun_sky()
    coeffs = sh.project(rad, 3)
    plain = quality(rad, coeffs)
    assert plain.min_luminance < 0.0 <= plain.exact_min_luminance
    assert np.dot(plain.min_direction, latlong.dir_from_uv(0.3, 0.25)) < -0.5   # opposite the sun
    more = quality(rad, sh.project(rad, 5))
    assert more.rms_rel < plain.rms_rel


def test_lookdev_sh_prints_the_minimum_and_the_error():
    import json
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, "-m", "lookdev", "sh", "studio", "--bands", "3", "--json"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    irr = json.loads(proc.stdout)["irradiance"]
    assert 0.0 < irr["rms_rel"] < 0.5 and irr["exact_min_luminance"] > 0.0 and len(irr["min_direction"]) == 3
    text = subprocess.run([sys.executable, "-m", "lookdev", "sh", "studio"], capture_output=True, text=True,
                          timeout=120).stdout
    assert "minimum luminance" in text and "relative RMS against the exact irradiance" in text
