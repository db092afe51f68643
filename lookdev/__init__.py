"""lookdev: a real-time material look-development viewer for the Gotanda 2012 shading models."""

from importlib.resources import files
from pathlib import Path

__version__ = "0.1.0"

PACKAGE_DIR = Path(str(files(__name__)))
ROOT = PACKAGE_DIR.parent


def _data_dir(name: str) -> Path:
    """A bundled data folder: inside the package in an installed wheel (the build maps the repository's top-level
    `shaders/` and `hdri/` there, see pyproject.toml), at the repository's top level in a checkout."""
    inside = PACKAGE_DIR / name
    return inside if inside.is_dir() else ROOT / name


SHADER_DIR = _data_dir("shaders")
HDRI_DIR = _data_dir("hdri")
ASSET_DIR = PACKAGE_DIR / "assets"
