"""lookdev: a real-time material look-development viewer for the Gotanda 2012 shading models."""

from pathlib import Path

__version__ = "0.1.0"

ROOT = Path(__file__).resolve().parent.parent
SHADER_DIR = ROOT / "shaders"
HDRI_DIR = ROOT / "hdri"
ASSET_DIR = ROOT / "lookdev" / "assets"
