"""OBJ materials: the MTL library and its textures found as Blender finds them, and every texture lookdev cannot
honour reported as a note.

trimesh parses the OBJ and its MTL; `BlenderResolver` is the resolver it reads the MTL and the textures through.
A name is tried as written, then with `\\` read as `/` (an MTL written on Windows: `map_Kd .\\tex.jpg`,
`map_Kd textures\\tex.png`), each relative to the MTL's folder and then to the OBJ's, and last the bare file name
in those folders (Blender's importer: `bpy_extras.image_utils.load_image`, which tries the path, then the file
name beside the MTL). Options before a map's file name (`map_Kd -s 1 1 1 tex.png`) are skipped.

The resolver parses the MTL itself as well, so the loader knows which materials the file really defines: an OBJ
without an MTL (trimesh then makes a placeholder material, grey at 0.4 with a 2x2 image) and a `usemtl` naming a
material the MTL does not define get the scene's material, not trimesh's placeholder. A material's `map_Kd` is
read by lookdev through OpenImageIO (16-bit files keep their precision, alpha is dropped); when it cannot be (not
found, empty, undecodable) the note names the OBJ, the MTL, the texture and says its Kd colour is used instead.
The other map statements (bump, normal, specular...) are not read and say so.
"""

from __future__ import annotations

import re
from pathlib import Path, PureWindowsPath

from ..errors import AssetError

# OBJ/MTL texture options and their maximum argument counts (Wavefront MTL specification, "Texture map options")
_OPTIONS = {"-blendu": 1, "-blendv": 1, "-bm": 1, "-boost": 1, "-cc": 1, "-clamp": 1, "-imfchan": 1, "-mm": 2,
            "-o": 3, "-s": 3, "-t": 3, "-texres": 1, "-type": 1}
_MAPS = ("map_kd", "map_ka", "map_ks", "map_ns", "map_d", "map_bump", "bump", "norm", "disp", "decal", "refl",
         "map_pr", "map_pm", "map_ke")
_NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


def strip_options(text: str) -> str:
    """The file name of a map statement's arguments, its leading `-option value...` pairs skipped."""
    tokens = text.split()
    i = 0
    while i < len(tokens) and tokens[i].lower() in _OPTIONS:
        count = _OPTIONS[tokens[i].lower()]
        i += 1
        taken = 0
        while taken < count and i < len(tokens) - 1 and (_NUMBER.match(tokens[i]) or tokens[i] in ("on", "off")
                                                         or count == 1):
            i += 1
            taken += 1
    return " ".join(tokens[i:]) if i < len(tokens) else text.strip()


def candidates(name: str, folders: list[Path]) -> list[Path]:
    """The paths a referenced file name is tried at, in order (module docstring)."""
    name = name.strip().strip('"')
    forms = [name]
    if "\\" in name:
        forms.append(name.replace("\\", "/"))
    base = PureWindowsPath(name).name
    out: list[Path] = []
    for folder in folders:
        for form in forms:
            p = Path(form)
            out.append(p if p.is_absolute() else folder / p)
    out.extend(folder / base for folder in folders if base)
    return list(dict.fromkeys(out))


def parse_mtl(text: str) -> dict[str, dict[str, str]]:
    """material name -> {map statement (lower case): its file name} of an MTL library."""
    materials: dict[str, dict[str, str]] = {}
    current = None
    for line in text.splitlines():
        split = line.strip().split(None, 1)
        if len(split) < 2:
            continue
        key = split[0].lower()
        if key == "newmtl":
            current = materials.setdefault(" ".join(split[1].split()), {})
        elif current is not None and key in _MAPS:
            current[key] = strip_options(split[1])
    return materials


class BlenderResolver:
    """The trimesh resolver of an OBJ (module docstring); it records the MTL libraries it served."""

    def __init__(self, obj_path: Path):
        self.obj = Path(obj_path)
        self.folders = [self.obj.resolve().parent]
        self.libraries: dict[str, tuple[Path | None, dict]] = {}     # mtllib name -> (file or None, materials)
        self.tried: dict[str, list[Path]] = {}
        self.notes: list[str] = []                                   # notes on the file (not a material's)
        self.sources: list[Path] = [self.obj]                        # the files read: OBJ, MTL, textures
        self.file_name = self.obj.name

    def find(self, name: str) -> Path | None:
        tried = candidates(strip_options(name), self.folders)
        self.tried[name] = tried
        found = next((p for p in tried if p.is_file()), None)
        if found is not None and found not in self.sources:
            self.sources.append(found)
        return found

    def get(self, name: str) -> bytes:
        path = self.find(name)
        is_mtl = name.strip().lower().endswith(".mtl")
        if path is None:
            if is_mtl:
                self.libraries[name] = (None, {})
            raise FileNotFoundError(name)
        data = path.read_bytes()
        if is_mtl:
            self.libraries[name] = (path, parse_mtl(data.decode("utf-8", "replace")))
            if path.parent not in self.folders:
                self.folders.insert(0, path.parent)        # textures are relative to the MTL's folder first
        return data

    __getitem__ = get

    def keys(self):
        return iter(())

    def namespaced(self, namespace: str) -> "BlenderResolver":
        return self

    def write(self, name, data):
        raise OSError("lookdev does not write beside a mesh")

    # -- after trimesh has loaded the OBJ ---------------------------------------------------------------------
    def file_notes(self) -> list[str]:
        """The notes on the file: libraries not found, materials they do not define."""
        notes = []
        for name, (path, _) in self.libraries.items():
            if path is None:
                tried = ", ".join(str(p) for p in self.tried.get(name, [])[:4])
                notes.append(f"{self.obj}: its material library '{name}' was not found (tried {tried}): the "
                             "scene's material is used")
        return notes + self.notes

    def defined(self, material_name: str) -> tuple[Path, dict] | None:
        """(MTL file, its map statements) of a material a served MTL defines, or None."""
        for path, materials in self.libraries.values():
            if path is not None and material_name in materials:
                return path, materials[material_name]
        return None


def obj_part_material(material, resolver: BlenderResolver, key: str):
    """The PartMaterial of an OBJ part's trimesh material, or None where the file defines none (trimesh's
    placeholder): the scene's material."""
    from .gltf_material import convert
    from ..maps.textures import load_texture

    name = getattr(material, "name", None)
    found = resolver.defined(name) if name is not None else None
    if found is None:
        if material is not None and any(p is not None for p, _ in resolver.libraries.values()):
            resolver.notes.append(f"{resolver.obj}: material '{name}' is not defined by its MTL library: the "
                                  "scene's material is used")
        return None
    mtl, maps = found
    notes, base = [], None
    if "map_kd" in maps:
        texture_name = maps["map_kd"]
        path = resolver.find(texture_name)
        where = f"{resolver.obj}: material '{name}' ({mtl.name}): map_Kd '{texture_name}'"
        if path is None:
            tried = ", ".join(str(p) for p in resolver.tried[texture_name][:4])
            notes.append(f"{where}: not found (tried {tried}); its Kd colour is used instead")
        else:
            try:
                base = load_texture(path, "color", where)
            except AssetError as exc:
                notes.append(f"{exc}; its Kd colour is used instead")
    for statement in sorted(set(maps) - {"map_kd"}):
        notes.append(f"{resolver.obj}: material '{name}' ({mtl.name}): {statement} '{maps[statement]}' is not read "
                     "(lookdev reads an MTL's map_Kd only)")
    out = convert(material, key, base_texture=base, use_trimesh_image=False)
    out.notes[:0] = notes
    return out
