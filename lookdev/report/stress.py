"""`lookdev stress`: the stiff and extreme cases of equations.md section 7, over every configuration, on the GPU
and in numpy; counts of NaN, Inf, negative and energy-gaining outputs with the worst parameters of each; white-
furnace images of every configuration. A shipped configuration (lookdev.registry.config.CONFIGS) with any count above zero
makes the command exit with status 1.

Configurations: the shipped ones, and (unless --quick) every value of every structural choice varied one at a
time around each shipped one (debug views and layer solos excepted).

Direct light (`material_direct`, Eq 1, Eq 10-25, FON, EON, Eq 2-5): GPU through `eval_glsl` (so N can be given
unnormalised), numpy through `lookdev.shading.model.direct`, for
  * directions: polar cosines 1 .. 1e-6, exactly 0, and back-facing (-1e-6, -0.3, -1) for both L and E, eight
    azimuths including the mirror and the retro-reflection planes (so L = -E and L = E occur), with N of length
    1, 1e-3 and 1e3 and E of length 1e3;
  * parameters: the defaults, each extreme of shininess (0, 1e-3, 1e5), sigma (0, 1e-3, 10), F0 (0, 1), albedo
    (0, 1), specular scale 0, coat IOR (0.5, 1, 3), base IOR (1, 3), coat shininess (0, 1e5), absorption (0,
    10), two corners with everything extreme at once, and (unless --quick) log-uniform random sets.
Image-based light (`material_ibl`): numpy `lookdev.shading.model.ibl` with a constant environment of radiance v
(SH of the constant, prefiltered lookups = v), and the GPU renderer drawing the shader ball under
`Environment.constant(v)` (SH projection, RGBA16F prefiltered chain: v above 65504 is clamped by the half-float
chain), v in {1e-6, 1, 6e4, 1e5}.

Isolated dark pixels (lookdev/report/darkpixels.py) of the shader ball at 640x360 under Environment.constant(1)
with the default parameters are counted as problems too: the grazing-view case of the layered model.

Normal maps facing away from the viewer: lookdev/report/stress_normal_map.py (a problem there fails the command).

Counted problems: NaN; +-Inf; negative (< 0); energy gain: an IBL output above v (1 + 1e-3) under the constant
environment v, for albedos <= ALBEDO_MAX (on the GPU v is the half float the chain stores, plus two half-float
spacings of the RGBA16F target). A direct-light value cannot gain energy by itself (only its integral
over directions can), so energy is judged on the furnace. With albedo 1 the models of the paper do exceed 1 at
grazing view (Eq 1's (1 - F0) diffuse weight ignores the Schlick term's rise; full Oren-Nayar +5%, equations.md
section 6-7): that model property is reported per configuration as `furnace_max_albedo_1`, not counted.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from ..registry.config import CONFIGS, USER_CHOICES, ShaderConfig, used_param_decls
from ..registry.parameters import BY_NAME as PARAMS
from ..registry.parameters import COAT, MATERIAL

ALBEDO_MAX = 0.9
ENERGY_TOL = 1e-3
ENV_VALUES = (1e-6, 1.0, 6.0e4, 1.0e5)
_SKIP_AXES = ("debug_view", "layer_solo")
SWEPT = MATERIAL + COAT          # the parameters swept one at a time, at the stiff values of their declarations
PROBLEMS = ("nan", "inf", "negative", "energy")


def _values(choice) -> tuple:
    """Every value a declared choice can take."""
    if choice.kind == "enum":
        return choice.names
    return (False, True) if choice.kind == "bool" else tuple(range(choice.lo, choice.hi + 1))


def _canonical(cfg: ShaderConfig) -> tuple:
    """Two configurations with the same canonical key compile the same shading code (`ShaderConfig.canonical`)."""
    return cfg.canonical().key()


def configurations(quick: bool) -> list[tuple[str, ShaderConfig, bool]]:
    """(name, configuration, shipped) for every configuration swept (module docstring)."""
    out, seen = [], set()
    for name, (cfg, _) in CONFIGS.items():
        out.append((name, cfg, True))
        seen.add(_canonical(cfg))
    if quick:
        return out
    for name, (cfg, _) in CONFIGS.items():
        variants = [(c.name, v) for c in USER_CHOICES if c.name not in _SKIP_AXES for v in _values(c)]
        for axis, value in variants:
            v = replace(cfg, **{axis: value})
            if _canonical(v) in seen:
                continue
            seen.add(_canonical(v))
            out.append((f"{name}:{axis}={str(value).lower()}", v, False))
    return out


def stress_values(p) -> tuple:
    """A declared parameter's stiff values: the ends of its range, 1e-3 above a zero lower end (the first step off
    the value that compiles a term out) and the values its declaration marks (`Param.stress`)."""
    values = [p.lo, p.hi] + ([1e-3] if p.lo == 0.0 else []) + list(p.stress)
    return tuple(sorted(set(values)))


def _random_value(p, rng) -> float:
    """Log-uniform over a range spanning decades (from 1e-3 where it starts at 0), else uniform."""
    if p.log or p.hi / max(p.lo, 1e-3) >= 1e3:
        return float(10 ** rng.uniform(np.log10(max(p.lo, 1e-3)), np.log10(p.hi)))
    return float(rng.uniform(p.lo, p.hi))


def param_sets(quick: bool, seed: int = 5) -> list[dict]:
    """The defaults; each material and coat parameter alone at its stiff values (from its declaration); two joint
    extremes; and (full sweep) random sets over the declared ranges, albedo below ALBEDO_MAX."""
    sets = [{}]
    for p in SWEPT:
        sets += [{p.name: v} for v in stress_values(p)]
    sets.append({"shininess": 1e5, "coat_shininess": 1e5, "f0": 1.0, "base_color": 0.9, "coat_ior": 3.0,
                 "base_ior": 1.0, "coat_absorption": 10.0, "sigma": 10.0})
    sets.append({"shininess": 0.0, "coat_shininess": 0.0, "sigma": 0.0, "coat_ior": 0.5, "base_ior": 3.0,
                 "coat_absorption": 0.0, "f0": 0.0, "base_color": 0.9})
    if not quick:
        rng = np.random.default_rng(seed)
        for _ in range(8):
            s = {p.name: _random_value(p, rng) for p in SWEPT if p.name != "specular_scale"}
            s["base_color"] = float(rng.uniform(0, ALBEDO_MAX))
            sets.append(s)
    return sets


def _full(params: dict) -> dict:
    p = {name: decl.default for name, decl in PARAMS.items()}
    for k, v in params.items():
        p[k] = (float(v),) * 3 if PARAMS[k].kind == "color" else float(v)
    return p


def directions() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(N, L, E) rows of the direct-light sweep (module docstring)."""
    from ..shading.directions import direction

    cosines = np.array([1.0, 0.7, 0.3, 0.05, 1e-3, 1e-6, 0.0, -1e-6, -0.3, -1.0])
    phis = np.arange(8) * (np.pi / 4)
    cl, ce, ph = (a.ravel() for a in np.meshgrid(cosines, cosines, phis, indexing="ij"))
    L = direction(cl, np.zeros_like(ph))
    E = direction(ce, ph)
    Ns, Ls, Es = [], [], []
    for n_len, e_len in ((1.0, 1.0), (1e-3, 1.0), (1e3, 1.0), (1.0, 1e3)):
        Ns.append(np.tile([0.0, 0.0, n_len], (len(L), 1)))
        Ls.append(L)
        Es.append(E * e_len)
    return np.concatenate(Ns), np.concatenate(Ls), np.concatenate(Es)


class Tally:
    """Counts and worst cases of each problem for one configuration and one side (gpu / numpy)."""

    def __init__(self):
        self.counts = {k: 0 for k in PROBLEMS}
        self.worst = {}
        self.samples = 0

    def add(self, values: np.ndarray, where: str, params: dict, limit: float | None = None, describe=None,
            abs_tol: float = 0.0):
        v = np.asarray(values, np.float64).reshape(len(values), -1)
        self.samples += v.size
        checks = {"nan": np.isnan(v), "inf": np.isinf(v), "negative": v < 0.0}
        if limit is not None:
            checks["energy"] = np.isfinite(v) & (v > limit * (1.0 + ENERGY_TOL) + abs_tol)
        for kind, bad in checks.items():
            n = int(bad.sum())
            if not n:
                continue
            self.counts[kind] += n
            rows = np.flatnonzero(bad.any(axis=1))
            if kind == "negative":
                i = rows[np.argmin(v[rows].min(axis=1))]
                score = float(v[i].min())
            elif kind == "energy":
                i = rows[np.argmax(v[rows].max(axis=1))]
                score = float(v[i].max() / limit)
            else:
                i, score = rows[0], None
            prev = self.worst.get(kind)
            better = prev is None or (score is not None and (
                (kind == "negative" and score < prev["value"]) or (kind == "energy" and score > prev["value"])))
            if better:
                self.worst[kind] = {"value": score, "where": where, "params": params,
                                    "sample": describe(i) if describe else int(i)}

    def to_dict(self):
        return {"counts": self.counts, "worst": self.worst, "samples": self.samples}


def _gpu_direct(cfg: ShaderConfig, p: dict, N, L, E, ctx) -> np.ndarray:
    from ..render.gpu_eval import eval_glsl
    from ..render.shaderlib import uniform_declarations

    cfg = replace(cfg, has_env=False, light_count=1)
    decls = used_param_decls(cfg)
    uniforms = {d.uniform: (tuple(float(x) for x in p[d.name]) if d.kind == "color" else float(p[d.name]))
                for d in decls}
    return eval_glsl(["material/material.glsl"], "material_direct(N, L, E)", {"N": N, "L": L, "E": E},
                     defines=cfg.defines(), prelude=uniform_declarations(decls), uniforms=uniforms, ctx=ctx)


def _numpy_ibl(cfg: ShaderConfig, p: dict, N, E, value: float) -> np.ndarray:
    from ..environment import sh
    from ..shading.model import ibl

    coeffs = sh.project(np.full((8, 16, 3), value, np.float64), cfg.sh_bands)
    arrays = {k: np.asarray(v, np.float64) for k, v in p.items()}
    return ibl(cfg, arrays, N, E, lambda n: sh.irradiance_bands(coeffs, n),
               lambda R, s: np.full(np.shape(R), value))


def _albedo_ok(p: dict) -> bool:
    return max(p["base_color"]) <= ALBEDO_MAX


def run(quick: bool = False, out_dir: Path | None = None, progress_factory=None, ctx=None,
        furnace_size=(160, 90), only: list[str] | None = None) -> dict:
    from ..render.context import headless_context, renderer_string
    from ..environment.image import Environment
    from ..io.images import write_png_atomic
    from ..shading.model import direct
    from .darkpixels import DARK_SIZE, count_dark
    from .furnace import furnace_deviation
    from .scenes import Renderers, make_scene, mesh_mask, render_image

    ctx = ctx or headless_context()
    configs = configurations(quick and not only)      # a named variant is found among all, quick or not
    if only:
        configs = [c for c in configs if c[0] in only]
    psets = param_sets(quick)
    N, L, E = directions()
    n_ibl = np.tile([0.0, 0.0, 1.0], (len(N) // 4, 1))
    e_ibl = E[: len(N) // 4]
    env_values = (1.0, 1e5) if quick else ENV_VALUES
    envs = {v: Environment.constant(v, 32, 64) for v in env_values}
    renderers = Renderers(ctx)
    for v, env in envs.items():
        renderers._envs[f"constant_{v:g}"] = env
    ibl_psets = psets if not quick else psets[:1] + [s for s in psets if "base_color" in s or "shininess" in s]
    progress = progress_factory(len(configs), "stress") if progress_factory else None
    if out_dir is not None:
        (Path(out_dir) / "furnace").mkdir(parents=True, exist_ok=True)
    rows = []
    for name, cfg, shipped in configs:
        gpu, npy = Tally(), Tally()
        excess = {"value": 0.0, "params": {}}
        gpu_albedo_1 = None
        for params in psets:
            p = _full(params)
            spec = cfg.specialise(has_env=False, light_count=1, params=p)

            def describe(i, N=N, L=L, E=E):
                return {"N": N[i].tolist(), "L": L[i].tolist(), "E": E[i].tolist()}

            gpu.add(_gpu_direct(spec, p, N, L, E, ctx), "direct", params, describe=describe)
            arrays = {k: np.asarray(v, np.float64) for k, v in p.items()}
            with np.errstate(all="ignore"):
                npy.add(direct(spec, arrays, N, L, E), "direct", params, describe=describe)
        for params in ibl_psets:
            p = _full(params)
            spec = cfg.specialise(has_env=True, light_count=0, params=p)
            for v in env_values:
                with np.errstate(all="ignore"):
                    out = _numpy_ibl(spec, p, n_ibl, e_ibl, v)
                limit = v if _albedo_ok(p) else None
                npy.add(out, f"ibl, constant environment {v:g}", params, limit,
                        describe=lambda i: {"N": [0, 0, 1], "E": e_ibl[i].tolist()})
                if v == 1.0:
                    # the model's own energy excess at albedo 1 (reported, not counted)
                    p1 = dict(p, base_color=(1.0, 1.0, 1.0))
                    spec1 = cfg.specialise(has_env=True, light_count=0, params=p1)
                    with np.errstate(all="ignore"):
                        peak = float(np.nanmax(_numpy_ibl(spec1, p1, n_ibl, e_ibl, 1.0)))
                    if peak > excess["value"]:
                        excess = {"value": peak, "params": {**params, "base_color": 1.0}}
                scene = make_scene(_config_text(name), f"constant_{v:g}", 0, _scene_params(params))
                r = renderers.get(f"constant_{v:g}")
                img = render_image(r, scene, furnace_size, cfg)
                mask = mesh_mask(r, furnace_size, img)
                pix = img[mask]
                gpu_limit = float(np.float16(min(v, 65504.0))) if _albedo_ok(p) else None
                gpu.add(pix, f"ibl render, constant environment {v:g}", params, gpu_limit,
                        abs_tol=2.0 * half_ulp(gpu_limit or 0.0))
                if v == 1.0 and params.get("base_color") == 1.0 and len(params) == 1:
                    gpu_albedo_1 = float(np.max(pix)) if pix.size else 0.0
        furnace = None
        if out_dir is not None:
            scene = make_scene(_config_text(name), "constant_1", 0, {"base_color": ALBEDO_MAX})
            r = renderers.get("constant_1")
            img = render_image(r, scene, furnace_size, cfg)
            furnace = Path(out_dir) / "furnace" / f"{_slug(name)}.png"
            write_png_atomic(furnace, _furnace_png(img, mesh_mask(r, furnace_size, img)))
        r = renderers.get("constant_1")
        img = render_image(r, make_scene(_config_text(name), "constant_1", 0, {}), DARK_SIZE, cfg)
        dark = {**count_dark(img, mesh_mask(r, DARK_SIZE, img)), "size": list(DARK_SIZE)}
        problems = sum(gpu.counts.values()) + sum(npy.counts.values()) + dark["count"]
        rows.append({"config": name, "label": cfg.label(), "shipped": shipped, "problems": problems,
                     "gpu": gpu.to_dict(), "numpy": npy.to_dict(), "isolated_dark": dark,
                     "furnace_max_albedo_1": {**excess, "side": "numpy, every IBL parameter set with albedo 1",
                                              "gpu_default_params": gpu_albedo_1},
                     "furnace_png": str(furnace) if furnace else None,
                     "furnace_deviation": furnace_deviation(name, ctx) if shipped else None})
        if progress is not None:
            progress(note=name)
    failed = [r["config"] for r in rows if r["shipped"] and r["problems"]]
    from . import stress_normal_map

    normal_maps = stress_normal_map.run(ctx, [r["config"] for r in rows if r["shipped"]])
    if normal_maps["problems"]:
        failed.append("normal maps")
    return {"renderer": renderer_string(ctx), "quick": quick, "normal_maps": normal_maps,
            "settings": {"configurations": len(rows), "parameter_sets": len(psets), "ibl_parameter_sets": len(ibl_psets),
                         "directions": len(N), "environment_values": list(env_values), "albedo_max_energy": ALBEDO_MAX,
                         "energy_tolerance": ENERGY_TOL, "furnace_size": list(furnace_size),
                         "furnace_png": f"constant environment 1, albedo {ALBEDO_MAX}, linear; red where > 1"},
            "rows": rows, "shipped_failed": failed, "ok": not failed}


def half_ulp(x: float) -> float:
    """Spacing of IEEE half floats at |x| (the renderer's prefiltered chain and HDR target are RGBA16F)."""
    x = abs(float(x))
    return 2.0 ** -24 if x < 2.0 ** -14 else 2.0 ** (np.floor(np.log2(x)) - 10)


def _config_text(name: str) -> str:
    return name.split(":", 1)[0]


def _scene_params(params: dict) -> dict:
    return {k: ((float(v),) * 3 if PARAMS[k].kind == "color" else float(v)) for k, v in params.items()}


def _furnace_png(img: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Linear radiance of the furnace as 8-bit sRGB grey, energy-gaining mesh pixels (> 1 + tol) red."""
    lin = np.clip(img, 0.0, 1.0)
    srgb = np.where(lin <= 0.0031308, 12.92 * lin, 1.055 * np.power(lin, 1 / 2.4) - 0.055)
    out = (srgb * 255.0 + 0.5).astype(np.uint8)
    hot = mask & np.any(img > 1.0 + ENERGY_TOL, axis=-1)
    out[hot] = (255, 0, 0)
    return np.ascontiguousarray(out)


def _slug(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name)


def summary_lines(result: dict) -> list[str]:
    lines = [f"lookdev stress{' --quick' if result['quick'] else ''} on {result['renderer']}",
             "settings: " + ", ".join(f"{k}={v}" for k, v in result["settings"].items())]
    width = max(len(r["config"]) for r in result["rows"])
    lines.append(f"{'configuration':<{width}}  shipped  {'gpu nan/inf/neg/energy':<24} {'numpy nan/inf/neg/energy':<24}"
                 " model furnace max at albedo 1 (not counted)")
    for r in result["rows"]:
        g = "/".join(str(r["gpu"]["counts"][k]) for k in PROBLEMS)
        n = "/".join(str(r["numpy"]["counts"][k]) for k in PROBLEMS)
        lines.append(f"{r['config']:<{width}}  {'yes' if r['shipped'] else 'no ':<7}  {g:<24} {n:<24} "
                     f"{r['furnace_max_albedo_1']['value']:.4f} {r['furnace_max_albedo_1']['params']}")
        for side in ("gpu", "numpy"):
            for kind, w in r[side]["worst"].items():
                lines.append(f"    worst {side} {kind}: value {w['value']} at {w['where']}, params {w['params']}, "
                             f"sample {w['sample']}")
    lines.append("white furnace (sphere, albedo 1, constant environment 1; GPU IBL against the exact albedo of the "
                 "configuration's BRDF at each pixel's N.E):")
    for r in result["rows"]:
        f = r.get("furnace_deviation")
        if f:
            lines.append(f"  {r['config']:<{width}}  mean {f['mean_deviation']:+.4f}  rms {f['rms_deviation']:.4f}  "
                         f"max |dev| {f['max_abs_deviation']:.4f} at N.E = {f['worst_n_dot_e']:.2f}  "
                         f"(exact albedo {f['expected_range'][0]:.3f}..{f['expected_range'][1]:.3f})")
    dark = [f"{r['config']} {r['isolated_dark']['count']}" for r in result["rows"] if "isolated_dark" in r]
    lines.append("isolated dark pixels (shader ball, constant environment 1, lookdev/report/darkpixels.py): "
                 + ", ".join(dark))
    if "normal_maps" in result:
        from . import stress_normal_map

        lines += stress_normal_map.summary_lines(result["normal_maps"])
    lines.append("shipped configurations with problems: " + (", ".join(result["shipped_failed"]) or "none"))
    return lines
