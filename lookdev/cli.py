"""The `lookdev` command line. Every user error prints `lookdev: error: ...` and exits with status 2."""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

from . import __version__
from .registry.config import CONFIGS, parse_config, used_param_decls
from .errors import LookdevError
from .registry.named_config import NamedConfig

T_START = time.perf_counter()


def _scene_from_args(args):
    from .scene.scene import Scene, load_scene, parse_size

    scene = load_scene(args.scene) if args.scene else Scene()
    if args.preset:
        from .scene.presets import load_preset

        load_preset(args.preset, scene)
    if getattr(args, "material", None):
        from .interchange.readback import apply_material

        apply_material(scene, Path(args.material))
    if args.mesh:
        scene.mesh, scene.base_dir = args.mesh, Path.cwd()
        scene.mesh_path()
    if args.env:
        scene.environment = None if args.env.lower() == "none" else args.env
        if scene.environment:
            scene.base_dir = Path.cwd()
            scene.environment_path()
    if args.config:
        scene.config = NamedConfig.parse(args.config)
    for assignment in args.set or []:
        scene.params.set_text(assignment)
    if getattr(args, "map", None):
        from .maps.spec import parse_map_arg

        scene.maps.update((spec.param, spec) for spec in (parse_map_arg(t, Path.cwd()) for t in args.map))
    size = args.size or getattr(args, "size_default", None)
    if size:
        scene.width, scene.height = parse_size(size)
    if args.tonemap:
        scene.tonemap = args.tonemap
    if getattr(args, "samples", None) is not None:
        from .scene.supersample import SAMPLES

        scene.samples = SAMPLES.parse(args.samples, "--samples")
    if args.no_background:
        scene.background = False
    if args.two_sided:
        scene.two_sided = True
    if args.up:
        scene.up = args.up
    if getattr(args, "no_mesh_materials", False):
        scene.mesh_materials = False
    if args.light:
        scene.set_lights([parse_light(text) for text in args.light])
    return scene


def parse_light(text: str):
    """`X,Y,Z` or `X,Y,Z,WEIGHT` -> a directional light (validated like a scene file's [[lights]] entry)."""
    from .scene.scene import light_from_table

    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise LookdevError(f"--light expects X,Y,Z[,WEIGHT] numbers, got '{text}'") from None
    if len(values) not in (3, 4):
        raise LookdevError(f"--light expects X,Y,Z[,WEIGHT], got {len(values)} numbers in '{text}'")
    table = {"direction": values[:3]}
    if len(values) == 4:
        table["weight"] = values[3]
    return light_from_table(table, f"--light {text}")


def cmd_render(args) -> int:
    from .render.headless import render_to_file

    from .io.paths import check_path_text, refuse_overwriting_inputs

    from .scene.inputs import scene_inputs

    out = check_path_text(args.out, "--out")
    timings = check_path_text(args.timings, "--timings") if args.timings and args.timings != "-" else None
    scene = _scene_from_args(args)
    if timings is not None:
        folder = timings.parent
        if not (folder if str(folder) else Path(".")).is_dir():
            raise LookdevError(f"--timings '{args.timings}': folder '{folder}' does not exist")
    refuse_overwriting_inputs([("--out", out), ("--timings", timings)], scene_inputs(scene, args))
    if args.reference or args.spp is not None or args.noise is not None:
        from .reference.render import cmd_reference

        if args.samples is not None:
            raise LookdevError("--samples supersamples the rasterised render; --reference integrates its own "
                               "samples per pixel (--spp, --noise): give one of them")
        return cmd_reference(args, scene, out)
    result = render_to_file(scene, out, measure=bool(args.timings))
    total = (time.perf_counter() - T_START) * 1e3
    # with --timings - stdout carries the JSON alone (a pipe to a JSON reader); every message goes to stderr
    print(f"wrote {result.path} ({result.size[0]}x{result.size[1]}, {result.config}) on {result.renderer}; "
          f"{total:.0f} ms from process start", file=sys.stderr if args.timings == "-" else sys.stdout)
    if args.timings:
        report = {"renderer": result.renderer, "method": "finish-fenced wall clock (glFinish around each pass)",
                  "frame_ms": result.timings_ms, "load_ms": result.load_ms, "process_ms": total}
        report["gpu_timer_query"] = _query_trust()
        _write_text_atomic(Path(args.timings), json.dumps(report, indent=2)) if args.timings != "-" else \
            print(json.dumps(report, indent=2))
    return 0


def _query_trust() -> dict:
    """Whether GL timer queries can be trusted on this renderer (the viewer's timers say the same)."""
    from .render.context import headless_context, is_software
    from .viewer.timers import QUERY_WARNING

    software = is_software(headless_context())
    return {"trusted": not software, "note": QUERY_WARNING if software else
            "hardware renderer: the viewer's timer panel shows GL timestamp queries read frames late"}


def cmd_view(args) -> int:
    from .viewer.app import run_viewer

    scene = _scene_from_args(args)
    if args.frames is not None and args.frames < 1:
        raise LookdevError(f"--frames must be >= 1, got {args.frames}")
    if args.shader_root is not None:
        from .io.paths import check_path_text

        check_path_text(args.shader_root, "--shader-root")
    if args.shader_root is not None and not args.shader_root.is_dir():
        raise LookdevError(f"--shader-root '{args.shader_root}' is not a folder")
    layout = None
    if args.preset:                     # the saved lanes, validated before the window opens
        from .viewer.layout_preset import preset_layout

        layout = preset_layout(args.preset, scene)
    return run_viewer(scene, shader_root=args.shader_root, max_frames=args.frames, layout=layout)


def cmd_sheet(args) -> int:
    from .batch.sheet import config_axis, param_axis, render_sheet, sweep_axis

    from .io.paths import check_path_text, refuse_overwriting_inputs

    from .scene.inputs import scene_inputs

    out = check_path_text(args.out, "--out")
    scene = _scene_from_args(args)
    refuse_overwriting_inputs([("--out", out)], scene_inputs(scene, args))
    axes = [param_axis(scene, v) for v in args.vary or []]
    if args.configs:
        axes.append(config_axis(args.configs))
    if args.turntable:
        axes.append(sweep_axis("turntable", args.turntable))
    if args.env_sweep:
        axes.append(sweep_axis("env_sweep", args.env_sweep))
    if not 1 <= len(axes) <= 2:
        raise LookdevError("a sheet needs one or two axes: --vary (repeatable), --configs, --turntable, --env-sweep")
    from .batch.executor import executor_from_args

    rows, cols = render_sheet(scene, axes[0], axes[1] if len(axes) > 1 else None, Path(args.out),
                              executor_from_args(args), labels=not args.no_labels)
    print(f"wrote {args.out}: {rows} x {cols} tiles of {scene.width}x{scene.height}")
    return 0


def cmd_configs(args) -> int:
    if args.json:
        from .registry.config import USER_CHOICES

        def options(cfg):   # every declared value of each choice that applies (lookdev/registry/models.py)
            return {c.name: [{"name": v.name, "doc": v.doc, "cite": v.cite, "family": v.family} for v in c.values]
                    for c in USER_CHOICES if c.kind == "enum" and c.applies(cfg)}

        print(json.dumps({name: {"doc": doc, "choices": cfg.to_dict(), "options": options(cfg)}
                          for name, (cfg, doc) in CONFIGS.items()}, indent=2))
    else:
        width = max(map(len, CONFIGS))
        for name, (_, doc) in CONFIGS.items():
            print(f"{name:<{width}}  {doc}")
    return 0


def cmd_params(args) -> int:
    cfg = parse_config(args.config)
    decls = used_param_decls(cfg.specialise(has_env=True, light_count=1, params={}))
    if args.json:
        print(json.dumps([p.to_json() for p in decls], indent=2))
    else:
        for p in decls:
            default = ",".join(f"{v:g}" for v in p.default) if p.kind == "color" else f"{p.default:g}"
            scale = " log" if p.log else ""
            print(f"{p.name:<16} {p.kind:<6} default {default:<16} range {p.range_text()}{scale}  {p.doc}")
    return 0


def cmd_sh(args) -> int:
    from .environment.image import load_environment
    from .scene.scene import HDRI_DIR, resolve_asset

    if not 1 <= args.bands <= 5:
        raise LookdevError(f"--bands must be in [1, 5], got {args.bands}")
    env = load_environment(resolve_asset(args.env, HDRI_DIR, ".exr", Path.cwd(), "environment"))
    if env.reduction_note():
        print(env.reduction_note() + "; the SH are of the full resolution", file=sys.stderr)
    coeffs = env.sh_coefficients(args.bands)
    convention = ("real orthonormal SH of the world direction (x, y, z), +Y up (docs/conventions.md); radiance "
                  "coefficients L_lm = integral of L(w) Y_lm(w) dw; ordered by l, then m from -l to l")
    from .environment.sh_quality import quality

    q = quality(env.radiance, coeffs)
    summary = (f"irradiance: minimum luminance {q.min_luminance:.4g} at normal "
               f"({q.min_direction[0]:.3f}, {q.min_direction[1]:.3f}, {q.min_direction[2]:.3f}) (exact minimum "
               f"{q.exact_min_luminance:.4g}); relative RMS against the exact irradiance {100 * q.rms_rel:.2f}%")
    window = None
    if args.window is not None:
        from .environment.sh_window import describe_window

        window, windowed_summary = describe_window(env.radiance, coeffs, args.window)
    if args.json:
        print(json.dumps({"environment": str(env.path), "bands": args.bands, "convention": convention,
                          "fixed_texels": env.fixed, "coefficients": coeffs.tolist(),
                          "irradiance": {"min_luminance": q.min_luminance, "min_direction": q.min_direction,
                                         "exact_min_luminance": q.exact_min_luminance, "rms_rel": q.rms_rel},
                          **({"window": window} if window is not None else {})},
                         indent=2))
    else:
        print(f"# {env.path}: {convention}")
        print(f"# {summary}")
        if window is not None:
            print(f"# {windowed_summary}")
        i = 0
        for l in range(args.bands):
            for m in range(-l, l + 1):
                r, g, b = coeffs[i]
                print(f"L{l}{m:+d}  {r: .6f} {g: .6f} {b: .6f}")
                i += 1
    return 0


def load_dirs(path: str) -> np.ndarray:
    from .render.gpu_eval import check_dirs

    p = Path(path)
    if not p.is_file():
        raise LookdevError(f"--dirs '{path}': no such file")
    try:
        data = np.load(p, allow_pickle=False)
    except (ValueError, OSError, EOFError) as exc:
        raise LookdevError(f"--dirs '{path}': not a readable .npy array ({exc})") from None
    if isinstance(data, np.lib.npyio.NpzFile):
        data.close()
        raise LookdevError(f"--dirs '{path}': an .npz archive; give one .npy array of shape (n, 2, 3)")
    if not isinstance(data, np.ndarray) or not np.issubdtype(data.dtype, np.floating):
        raise LookdevError(f"--dirs '{path}': must hold a float array of shape (n, 2, 3), got dtype {data.dtype}")
    return check_dirs(data)


def cmd_eval(args) -> int:
    from .registry.param import ParamValues
    from .registry.parameters import ALL

    from .io.paths import refuse_overwriting_inputs

    cfg = parse_config(args.config)
    out = Path(args.out)
    refuse_overwriting_inputs({"--out": out}, {"--dirs file": Path(args.dirs)})
    dirs = load_dirs(args.dirs)
    if out.suffix != ".npy":
        raise LookdevError(f"--out '{out}' must end in .npy")
    if not (out.parent if str(out.parent) else Path(".")).is_dir():
        raise LookdevError(f"--out folder '{out.parent}' does not exist")
    values = ParamValues.defaults(ALL)
    for assignment in args.set or []:
        values.set_text(assignment)
    if args.reference:
        from .shading.model import direct

        n = np.tile([0.0, 0.0, 1.0], (len(dirs), 1))
        result = direct(cfg, values.as_arrays(), n, dirs[:, 0], dirs[:, 1])
    else:
        from .render.gpu_eval import eval_direct

        result = eval_direct(cfg, values.values, dirs)
    _save_npy_atomic(out, np.asarray(result, np.float64))
    print(f"wrote {out}: {len(dirs)} values from the {'numpy reference' if args.reference else 'GPU'}")
    return 0


def cmd_info(args) -> int:
    import moderngl
    import OpenImageIO
    import trimesh

    from .render.context import headless_context, renderer_string

    print(f"lookdev {__version__}")
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}, moderngl {moderngl.__version__}, "
          f"OpenImageIO {OpenImageIO.__version__}, trimesh {trimesh.__version__}")
    print(f"GL renderer: {renderer_string(headless_context())}")
    return 0


def cmd_shader(args) -> int:
    from .render.shader_source import assembled_source

    sys.stdout.write(assembled_source(parse_config(args.config), args.stage, args.entry))
    return 0


def cmd_report(args) -> int:
    from .report import report_command

    return report_command(args)


def cmd_stress(args) -> int:
    from .report import stress_command

    return stress_command(args)


def cmd_export(args) -> int:
    """`lookdev export`: the scene's material in the target format (lookdev/interchange/export.py), checked
    against every input first; --measure renders the file read back beside the original."""
    from .interchange.export import MODELS, plan, write
    from .scene.inputs import scene_inputs

    if args.scene and not Path(args.scene).exists() and "/" not in args.scene and not args.preset:
        args.preset, args.scene = args.scene, None       # a bundled or saved preset's name
    scene = _scene_from_args(args)
    out = Path(args.out)
    model = args.model or ("usd_preview_surface" if args.to == "usda" else "openpbr")
    export = plan(scene, args.to, out, model)
    write(export, scene_inputs(scene, args))
    for note in export.notes:
        print(f"note: {note}", file=sys.stderr)
    beside = [p.path.name for p in export.files[:-1]]
    kind = {"gltf": "glTF 2.0", "mtlx": f"MaterialX {MODELS[model]}", "usda": "USD UsdPreviewSurface"}[args.to]
    print(f"wrote {out} ({kind})" + (f" and {', '.join(beside)}" if beside else ""))
    if args.measure:
        from .report.export_error import measure_file, metrics_text

        comparison, notes = measure_file(scene, out)
        for note in notes:
            print(f"note: read back: {note}", file=sys.stderr)
        print(f"export error (the file read back and rendered by lookdev beside the original, "
              f"{scene.width}x{scene.height}): {metrics_text(comparison)}")
    return 0


def _save_npy_atomic(path: Path, array: np.ndarray) -> None:
    from .io.atomic import atomic_target

    with atomic_target(path, ".npy") as tmp:
        np.save(tmp, array)


def _write_text_atomic(path: Path, text: str) -> None:
    from .io.atomic import write_text_atomic

    write_text_atomic(path, text)


def build_parser() -> argparse.ArgumentParser:
    from .shading.tonemap import TONEMAPPERS

    parser = argparse.ArgumentParser(prog="lookdev", description=__doc__)
    parser.add_argument("--version", action="version", version=f"lookdev {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    def scene_options(p):
        p.add_argument("scene_file", nargs="?", help="scene TOML file (the same as --scene)")
        p.add_argument("--scene", help="scene TOML file; without it, the bundled default scene")
        p.add_argument("--preset", help="material preset: a bundled name or a TOML file")
        p.add_argument("--mesh", help="mesh file (OBJ, PLY, STL, glTF/GLB) or a bundled name")
        p.add_argument("--material", metavar="FILE",
                       help="the material of a MaterialX (.mtlx), USD (.usda/.usd) or glTF file (docs/export.md)")
        p.add_argument("--env", help="environment (.exr, .hdr, LDR image), a bundled name, or 'none'")
        p.add_argument("--config", help=f"shader configuration: {', '.join(CONFIGS)} "
                                        "(NAME:choice=value,... overrides structural choices)")
        p.add_argument("--set", action="append", metavar="KEY=VALUE", help="set a parameter (repeatable)")
        p.add_argument("--map", action="append", metavar="NAME=FILE[;range=LO,HI;log=true;...]",
                       help="drive a parameter with a texture map (repeatable; options: lookdev/maps/spec.py)")
        p.add_argument("--no-mesh-materials", action="store_true",
                       help="shade every part with the scene's material, not the mesh file's (glTF, OBJ/MTL)")
        p.add_argument("--size", metavar="WxH", help="image size, for example 1280x720")
        p.add_argument("--tonemap", choices=TONEMAPPERS)
        p.add_argument("--samples", metavar="N", help="jittered samples per pixel averaged in linear HDR (box "
                                                       "filter, one pixel wide; docs/antialiasing.md); default 1")
        p.add_argument("--no-background", action="store_true", help="hide the environment behind the mesh")
        p.add_argument("--light", action="append", metavar="X,Y,Z[,WEIGHT]",
                       help="a directional light towards X,Y,Z (world, +Y up), repeatable, replacing the scene's; "
                            "write --light=-1,1,0 when the first number is negative")
        p.add_argument("--two-sided", action="store_true",
                       help="shade back faces too (open meshes) instead of culling them")
        p.add_argument("--up", choices=("y", "z"),
                       help="the mesh's up axis (default y; z for Blender / 3ds Max exports; glTF is y)")
        from .environment.cache import add_no_cache_argument

        add_no_cache_argument(p)

    p = sub.add_parser("render", help="render a scene headlessly to PNG (sRGB) or EXR (linear)")
    scene_options(p)
    p.add_argument("--out", default="lookdev.png", help="output .png or .exr (default lookdev.png)")
    p.add_argument("--timings", metavar="FILE", nargs="?", const="-",
                   help="write per-pass frame times as JSON to FILE (or stdout)")
    from .reference.render import add_reference_arguments

    add_reference_arguments(p)
    p.set_defaults(func=cmd_render)

    p = sub.add_parser("view", help="open the interactive viewer (--size is the 3D view's size: the window adds the docked panel and timers and fits the screen; needs a display: xvfb-run where there is none)")
    scene_options(p)
    p.add_argument("--shader-root", type=Path, help="shader folder to load and watch (default: shaders/)")
    p.add_argument("--frames", type=int, metavar="N", help="quit after N frames (scripted runs)")
    p.set_defaults(func=cmd_view)

    p = sub.add_parser("sheet", help="a contact sheet: parameter wedges, configuration rows, turntables, "
                                     "environment-rotation sweeps")
    scene_options(p)
    p.add_argument("--vary", action="append", metavar="KEY=V1,V2,...",
                   help="a parameter wedge axis (colours as r:g:b); give it once or twice")
    p.add_argument("--configs", help="a row of configurations, separated by spaces or ';'")
    p.add_argument("--turntable", type=int, metavar="N", help="N camera positions around the mesh")
    p.add_argument("--env-sweep", type=int, metavar="N", help="N environment rotations")
    p.add_argument("--out", default="sheet.png")
    p.add_argument("--no-labels", action="store_true",
                   help="a bare grid of tiles: no title, row or column labels")
    from .batch.executor import add_executor_arguments

    add_executor_arguments(p)
    p.set_defaults(func=cmd_sheet, size_default="320x240")

    p = sub.add_parser("configs", help="list the shader configurations")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_configs)

    p = sub.add_parser("params", help="print the parameter declarations a configuration uses")
    p.add_argument("config")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_params)

    p = sub.add_parser("sh", help="print the SH coefficients of an environment")
    p.add_argument("env")
    p.add_argument("--bands", type=int, default=3)
    p.add_argument("--window", metavar="auto|none|W",
                   help="also the deringing window's result (Sloan 2017 sinc^4 of width W bands; auto: the widest "
                        "with no negative irradiance; lookdev/environment/sh_window.py); the printed coefficients stay unwindowed")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_sh)

    p = sub.add_parser("eval", help="evaluate a configuration's direct lighting for direction pairs")
    p.add_argument("config")
    p.add_argument("--dirs", required=True, help="float .npy of shape (n, 2, 3): L and E with N = +z")
    p.add_argument("--out", required=True, help="output .npy of shape (n, 3)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE")
    p.add_argument("--reference", action="store_true", help="evaluate the numpy twin instead of the GPU")
    p.set_defaults(func=cmd_eval)

    p = sub.add_parser("shader", help="print the GLSL a configuration assembles, each generated define commented "
                       "with its declaration (choice, value, citation)")
    p.add_argument("config")
    p.add_argument("--stage", choices=("vert", "frag"), default="frag")
    p.add_argument("--entry", metavar="FILE", help="fragment entry under shaders/ (default: the surface program)")
    p.set_defaults(func=cmd_shader)

    p = sub.add_parser("info", help="print versions and the GL renderer")
    p.set_defaults(func=cmd_info)

    from .report import add_report_arguments, add_stress_arguments

    p = sub.add_parser("report", help="error against run time of every approximation, the paper's cost targets, "
                                      "and the saving of leaving out unused features (JSON, Markdown, PNG plot)")
    add_report_arguments(p)
    p.set_defaults(func=cmd_report)

    p = sub.add_parser("stress", help="stiff and extreme cases over every configuration, GPU and numpy, and "
                                      "white furnaces; exits 1 if a shipped configuration has a problem")
    add_stress_arguments(p)
    p.set_defaults(func=cmd_stress)

    from .interchange.export import add_export_arguments

    p = sub.add_parser("export", help="write the material to glTF, MaterialX (OpenPBR, Standard Surface) or USD; "
                                      "notes on stderr say what is not carried (docs/export.md)")
    scene_options(p)
    add_export_arguments(p)
    p.set_defaults(func=cmd_export)

    from .testing.cli import add_compare_arguments, add_test_arguments, cmd_compare, cmd_test

    p = sub.add_parser("compare", help="compare two images: FLIP, RMSE, PSNR, max error; --threshold sets the "
                                       "exit code (0 within, 1 over)")
    add_compare_arguments(p)
    p.set_defaults(func=cmd_compare)

    p = sub.add_parser("test", help="run a screenshot-test suite (TOML) against its goldens; --update writes them")
    add_test_arguments(p)
    p.set_defaults(func=cmd_test)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "scene_file", None):
        if args.scene:
            parser.error("give the scene either as a positional argument or with --scene, not both")
        args.scene = args.scene_file
    if getattr(args, "no_cache", False):
        from .environment.cache import NO_CACHE_VARIABLE

        os.environ[NO_CACHE_VARIABLE] = "1"          # this process and the workers it starts
    try:
        return args.func(args)
    except LookdevError as exc:
        print(f"lookdev: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("lookdev: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # the reader of stdout went away (`lookdev sh studio | head`): stop quietly, as a Unix filter does
        # (the Python documentation's recipe: point stdout at devnull so the flush at exit does not fail again)
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141


if __name__ == "__main__":
    sys.exit(main())
