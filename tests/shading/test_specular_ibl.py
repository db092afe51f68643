"""Specular IBL choices (specular_ibl = split_sum_classic | split_sum_dominant | split_sum_fitted | split_sum |
importance): the GLSL against its numpy twin on a real prefiltered chain, the constant-environment identity, the
tapped split sum against the brute force at grazing, and bad sample counts."""

from dataclasses import replace

import numpy as np
import pytest

from lookdev.environment import latlong
from lookdev.registry.config import ShaderConfig, used_param_decls
from lookdev.render.gpu_eval import eval_glsl
from lookdev.errors import LookdevError
from lookdev.registry.param import ParamValues
from lookdev.render.env_maps import PrefilteredEnvironment
from lookdev.render.shaderlib import ProgramCache
from lookdev.shading import ambient_brdf as ab
from lookdev.shading.ambient_brdf import table_lookup
from lookdev.registry.parameters import ALL as ALL_PARAMS
from lookdev.shading.ggx import ggx_ambient, ggx_radiance
from lookdev.shading.lobe_fit import bp_fit_table, ggx_fit_table
from lookdev.shading.lobe_taps import TAPS, bp_taps, ggx_taps
from lookdev.shading.lobe_ibl import lobe_ibl
from lookdev.shading.specular_ibl import hammersley

CFG = ShaderConfig(specular_ibl="importance", has_env=True, light_count=0)


def environment(h=64, w=128):
    d = latlong.texel_directions(h, w)
    sky = 0.5 + 0.4 * d[..., 1:2] + 0.2 * np.array([1.0, 0.7, 0.3]) * d[..., 0:1]
    spot = 40.0 * np.exp(-np.sum((d - latlong.dir_from_uv(0.6, 0.3)) ** 2, axis=-1) / 0.01)[..., None]
    return (sky + spot * np.array([1.0, 0.9, 0.6])).astype(np.float32)


def directions(n=300, seed=2):
    rng = np.random.default_rng(seed)
    N = rng.normal(size=(n, 3))
    N /= np.linalg.norm(N, axis=1, keepdims=True)
    E = N + rng.normal(size=(n, 3)) * 0.8
    E /= np.linalg.norm(E, axis=1, keepdims=True)
    return N, E


def gpu_specular_ibl(ctx, cfg, radiance, N, E, values):
    """The GLSL specular IBL of cfg at each (N, E) on radiance's prefiltered chain (gpu_eval.eval_glsl, the declared
    tables bound from the registry); also the chain read back and its p0, for the numpy twins."""
    call = "specular_ibl(N, E, u_f0)"      # one ladder for every lobe (its LOBE_* operations)
    pre = PrefilteredEnvironment(ctx, ProgramCache(ctx), radiance)
    try:
        pre.chain.use(0)
        pre.env_samples.use(1)
        out = eval_glsl(["material/material.glsl"], call, {"N": N, "E": E}, cfg.defines(),
                        uniforms={"t_env_prefiltered": 0, "u_env_p0": pre.layout.p0,
                                  "u_env_max_lod": pre.layout.max_lod, "t_env_samples": 1},
                        params=(used_param_decls(cfg), values), ctx=ctx, tables=True)
        chain = [np.frombuffer(pre.chain.read(level=k), np.float16)
                 .reshape(pre.layout.height >> k, pre.layout.width >> k, 4)[..., :3].astype(np.float64)
                 for k in range(pre.layout.levels)]
        return out, chain, pre.layout.p0
    finally:
        pre.release()


def twin(cfg, values, N, E, chain, p0, **changes):
    """The numpy twin (lookdev/shading/lobe_ibl.py) of cfg's specular IBL, its lobe chosen by name in cfg, at the
    parameter values `values` (f0 among them) with `changes` on top."""
    values = dict(values, **changes)
    return lobe_ibl(cfg, values, N, E, np.asarray(values["f0"], np.float64), chain, p0)


def test_hammersley_points():
    pts = hammersley(8)
    np.testing.assert_allclose(pts[:, 0], np.arange(8) / 8)
    np.testing.assert_allclose(pts[:, 1], [0, 0.5, 0.25, 0.75, 0.125, 0.625, 0.375, 0.875])


@pytest.mark.parametrize("s,samples,f0", [(16.0, 8, 0.04), (200.0, 32, 1.0)])
def test_importance_matches_numpy(gl_ctx, s, samples, f0):
    N, E = directions()
    values = ParamValues.defaults(ALL_PARAMS)
    values.update({"shininess": s, "ibl_samples": samples, "f0": (f0, f0, f0)})
    gpu, chain, p0 = gpu_specular_ibl(gl_ctx, CFG, environment(), N, E, values.values)
    ref = twin(CFG, values.values, N, E, chain, p0)
    assert np.all(np.isfinite(gpu)) and np.all(gpu >= 0.0)
    err = np.sqrt(np.mean((gpu - ref) ** 2) / np.mean(ref ** 2))
    assert err < 2e-3, err
    # the test sees a wrong constant: twice the samples is a different estimate
    other = twin(CFG, values.values, N, E, chain, p0, ibl_samples=2 * samples)
    assert np.sqrt(np.mean((other - gpu) ** 2) / np.mean(ref ** 2)) > 5 * err


@pytest.mark.parametrize("lobe", ["blinn_phong", "ggx"])
def test_importance_reads_the_same_chain_with_and_without_env_lights(gl_ctx, lobe):
    """The importance read does not depend on env_lights (it once read half a level sharper with it, so the tier
    changed where nothing was split off): the same chain gives the same values, and the twin agrees."""
    N, E = directions()
    values = ParamValues.defaults(ALL_PARAMS)
    values.update({"shininess": 200.0, "roughness": 0.3, "ibl_samples": 256, "f0": (1.0, 1.0, 1.0)})
    cfg = replace(CFG, specular=lobe)
    off, chain, p0 = gpu_specular_ibl(gl_ctx, cfg, environment(), N, E, values.values)
    on, _, _ = gpu_specular_ibl(gl_ctx, replace(cfg, env_lights=True), environment(), N, E, values.values)
    np.testing.assert_array_equal(on, off)
    ref = twin(cfg, values.values, N, E, chain, p0)
    err = np.sqrt(np.mean((on - ref) ** 2) / np.mean(ref ** 2))
    assert err < 2e-3, err


def test_importance_under_a_rotated_environment(gl_ctx):
    """The environment's samples are drawn in its own frame and turned to the world by env_rotation, as the lobe's
    texel reads are: the GLSL at rotation 40 degrees is the twin at the shading frame turned back (and differs
    from the unrotated image)."""
    N, E = directions()
    values = ParamValues.defaults(ALL_PARAMS)
    values.update({"shininess": 64.0, "ibl_samples": 32, "f0": (0.04, 0.5, 1.0), "env_rotation": 40.0})
    gpu, chain, p0 = gpu_specular_ibl(gl_ctx, CFG, environment(), N, E, values.values)
    to_env = latlong.rotation_y(40.0).T
    ref = twin(CFG, values.values, N @ to_env.T, E @ to_env.T, chain, p0, env_rotation=0.0)
    err = np.sqrt(np.mean((gpu - ref) ** 2) / np.mean(ref ** 2))
    assert err < 2e-3, err
    still = twin(CFG, values.values, N, E, chain, p0, env_rotation=0.0)
    assert np.sqrt(np.mean((still - gpu) ** 2) / np.mean(ref ** 2)) > 20 * err


@pytest.mark.parametrize("mode", ["split_sum_classic", "split_sum_dominant"])
def test_split_sum_matches_numpy(gl_ctx, mode):
    N, E = directions()
    values = ParamValues.defaults(ALL_PARAMS)
    values.update({"shininess": 40.0, "f0": (0.04, 0.5, 1.0)})
    cfg = replace(CFG, specular_ibl=mode)
    gpu, chain, p0 = gpu_specular_ibl(gl_ctx, cfg, environment(), N, E, values.values)
    ref = twin(cfg, values.values, N, E, chain, p0)
    err = np.sqrt(np.mean((gpu - ref) ** 2) / np.mean(ref ** 2))
    assert err < 2e-3, err
    other = twin(replace(cfg, specular_ibl=({"split_sum_classic", "split_sum_dominant"} - {mode}).pop()),
                 values.values, N, E, chain, p0)
    assert np.sqrt(np.mean((other - gpu) ** 2) / np.mean(ref ** 2)) > 5 * err


GGX = replace(CFG, specular="ggx")


@pytest.mark.parametrize("r,samples,f0", [(0.5, 8, 0.04), (0.15, 32, 1.0)])
def test_ggx_importance_matches_numpy(gl_ctx, r, samples, f0):
    N, E = directions()
    values = ParamValues.defaults(ALL_PARAMS)
    values.update({"roughness": r, "ibl_samples": samples, "f0": (f0, f0, f0)})
    gpu, chain, p0 = gpu_specular_ibl(gl_ctx, GGX, environment(), N, E, values.values)
    ref = twin(GGX, values.values, N, E, chain, p0)
    assert np.all(np.isfinite(gpu)) and np.all(gpu >= 0.0)
    err = np.sqrt(np.mean((gpu - ref) ** 2) / np.mean(ref ** 2))
    assert err < 2e-3, err
    other = twin(GGX, values.values, N, E, chain, p0, ibl_samples=2 * samples)
    assert np.sqrt(np.mean((other - gpu) ** 2) / np.mean(ref ** 2)) > 5 * err


@pytest.mark.parametrize("mode", ["split_sum_classic", "split_sum_dominant"])
def test_ggx_split_sum_matches_numpy(gl_ctx, mode):
    N, E = directions()
    values = ParamValues.defaults(ALL_PARAMS)
    values.update({"roughness": 0.3, "f0": (0.04, 0.5, 1.0)})
    cfg = replace(GGX, specular_ibl=mode)
    gpu, chain, p0 = gpu_specular_ibl(gl_ctx, cfg, environment(), N, E, values.values)
    ref = twin(cfg, values.values, N, E, chain, p0)
    err = np.sqrt(np.mean((gpu - ref) ** 2) / np.mean(ref ** 2))
    assert err < 2e-3, err
    other = twin(replace(cfg, specular_ibl=({"split_sum_classic", "split_sum_dominant"} - {mode}).pop()),
                 values.values, N, E, chain, p0)
    assert np.sqrt(np.mean((other - gpu) ** 2) / np.mean(ref ** 2)) > 5 * err


def brute_force_ggx(radiance, N, E, r, f0, chunk=4096):
    """sum_t L_t f_ggx(N, w_t, E) N.w_t Omega_t over every texel (ggx_radiance is f N.L per unit irradiance)."""
    h, w, _ = radiance.shape
    dirs = latlong.texel_directions(h, w).reshape(-1, 3)
    flux = radiance.reshape(-1, 3).astype(np.float64) * np.repeat(latlong.texel_solid_angles(h, w), w)[:, None]
    out = np.zeros((len(N), 3))
    n = len(N)
    for i in range(0, len(dirs), chunk):
        d, f = dirs[i:i + chunk], flux[i:i + chunk]
        pairs = ggx_radiance(np.repeat(N, len(d), axis=0), np.tile(d, (n, 1)), np.repeat(E, len(d), axis=0), f0, r)
        out += np.einsum("ptc,tc->pc", pairs.reshape(n, len(d), 3), f)
    return out


def test_ggx_importance_meets_the_brute_force(gl_ctx):
    """64 GGX half vectors per point against the sum over every texel of a 512-wide environment: the sampler, its
    pdf, its weights and the level choice together; the split sum is several times further off."""
    N, E = directions(60, seed=5)
    front = np.sum(N * E, axis=1) > 0.1          # the shading normals of visible pixels (lookdev/shading/visible_normal.py)
    N, E = N[front], E[front]
    values = ParamValues.defaults(ALL_PARAMS)
    values.update({"roughness": 0.4, "ibl_samples": 64, "f0": (1.0, 1.0, 1.0)})
    rad = environment(256, 512)
    gpu, chain, p0 = gpu_specular_ibl(gl_ctx, GGX, rad, N, E, values.values)
    want = brute_force_ggx(rad, N, E, 0.4, np.ones(3))
    err = np.sqrt(np.mean((gpu - want) ** 2) / np.mean(want ** 2))
    assert err < 0.04, err
    split, _, _ = gpu_specular_ibl(gl_ctx, replace(GGX, specular_ibl="split_sum_classic"), rad, N, E,
                                   values.values)
    assert np.sqrt(np.mean((split - want) ** 2) / np.mean(want ** 2)) > 3 * err


@pytest.mark.parametrize("lobe,params", [("blinn_phong", {"shininess": 40.0}), ("ggx", {"roughness": 0.35})])
def test_split_sum_fitted_matches_numpy(gl_ctx, lobe, params):
    N, E = directions()
    values = ParamValues.defaults(ALL_PARAMS)
    values.update(dict(params, f0=(0.04, 0.5, 1.0)))
    cfg = replace(CFG, specular=lobe, specular_ibl="split_sum_fitted")
    gpu, chain, p0 = gpu_specular_ibl(gl_ctx, cfg, environment(), N, E, values.values)
    ref = twin(cfg, values.values, N, E, chain, p0)
    plain = twin(replace(cfg, specular_ibl="split_sum_classic"), values.values, N, E, chain, p0)
    assert np.all(np.isfinite(gpu))
    err = np.sqrt(np.mean((gpu - ref) ** 2) / np.mean(ref ** 2))
    assert err < 2e-3, err
    assert np.sqrt(np.mean((plain - gpu) ** 2) / np.mean(ref ** 2)) > 5 * err


@pytest.mark.parametrize("lobe,params", [("blinn_phong", {"shininess": 40.0}), ("ggx", {"roughness": 0.35})])
def test_split_sum_taps_match_numpy(gl_ctx, lobe, params):
    N, E = directions()
    values = ParamValues.defaults(ALL_PARAMS)
    values.update(dict(params, f0=(0.04, 0.5, 1.0)))
    cfg = replace(CFG, specular=lobe, specular_ibl="split_sum")
    gpu, chain, p0 = gpu_specular_ibl(gl_ctx, cfg, environment(), N, E, values.values)
    ref = twin(cfg, values.values, N, E, chain, p0)
    fitted = twin(replace(cfg, specular_ibl="split_sum_fitted"), values.values, N, E, chain, p0)
    assert np.all(np.isfinite(gpu)) and np.all(gpu >= 0.0)
    err = np.sqrt(np.mean((gpu - ref) ** 2) / np.mean(ref ** 2))
    assert err < 2e-3, err
    assert np.sqrt(np.mean((fitted - gpu) ** 2) / np.mean(ref ** 2)) > 5 * err


def test_the_taps_coincide_head_on_and_spread_along_the_plane_at_grazing():
    """Head-on the lobe is round: the taps coincide on R at about the Phong power s/4 of env_specular; at grazing
    they spread along the plane of incidence (towards N and the horizon) and read a sharper level than the
    round lobe's, the lobe's width across the plane."""
    from lookdev.shading.ambient_brdf import s_to_t

    a, b = bp_taps()
    assert a.shape == b.shape == (32, 32, TAPS + 1) and np.all(np.isfinite(bp_taps())) and \
        np.all(np.isfinite(ggx_taps()))
    for s in (64.0, 512.0):
        head_on = table_lookup(a, 1.0, s_to_t(s))
        np.testing.assert_allclose(head_on[:TAPS], 0.0, atol=1e-6)
        assert 2.0 ** (2.0 * head_on[TAPS]) == pytest.approx(s / 4.0, rel=0.1)
        grazing = table_lookup(a, 0.2, s_to_t(s))
        assert grazing[0] > grazing[1] > grazing[2]          # ordered from N towards the horizon
        assert grazing[0] - grazing[2] > 2.0 / np.sqrt(s)    # wider than the round lobe's width
        assert grazing[TAPS] > head_on[TAPS] + 0.5           # across the plane: more than a level sharper



@pytest.mark.parametrize("table", [bp_taps, ggx_taps], ids=["blinn_phong", "ggx"])
def test_the_taps_tile_the_lobe_along_the_plane(table):
    """No gap between neighbouring taps wider than TILE of the taps' own width 1/sqrt(p + 3): past the taps'
    anisotropy each read widens (a sun between two sharp taps was missed, or caught by one tap at 3x the weight the
    lobe gives it: 14x the true specular on the shader ball under sunset at s = 512). Without the bound the gaps
    reach 180 (Blinn-Phong at grazing) and 120 (GGX at low roughness) widths."""
    from lookdev.shading.lobe_taps import TILE

    t = table()
    gap = np.abs(np.diff(t[..., :TAPS], axis=-1)).max(-1)
    width = 1.0 / np.sqrt(2.0 ** (2.0 * t[..., TAPS]) + 3.0)
    assert np.max(gap / width) <= TILE * 1.001


def brute_force_bp(radiance, N, E, s, f0):
    from lookdev.reference import brute_force as ibl_reference

    a, b = ibl_reference.blinn_phong(radiance, N, E, s)
    return np.asarray(f0) * a + b


@pytest.mark.parametrize("s", [64.0, 512.0])
def test_split_sum_follows_the_stretched_lobe_at_grazing(gl_ctx, s):
    """Points at grazing (0.15 < N.E < 0.5) under a sky with a sharp bright spot, against the brute force that sums
    every texel (lookdev/reference/brute_force.py): the taps are several times closer than the classic split sum and
    closer than the single fitted read."""
    N, E = directions(2000, seed=7)
    ne = np.sum(N * E, axis=1)
    keep = (ne > 0.15) & (ne < 0.5)
    N, E = N[keep][:150], E[keep][:150]
    values = ParamValues.defaults(ALL_PARAMS)
    values.update({"shininess": s, "f0": (0.04, 0.04, 0.04)})
    rad = environment(256, 512)
    want = brute_force_bp(rad, N, E, s, np.full(3, 0.04))
    errs = {}
    for mode in ("split_sum", "split_sum_fitted", "split_sum_classic"):
        got, _, _ = gpu_specular_ibl(gl_ctx, replace(CFG, specular_ibl=mode), rad, N, E, values.values)
        errs[mode] = np.sqrt(np.mean((got - want) ** 2) / np.mean(want ** 2))
    print(errs)
    assert errs["split_sum"] < 0.1 and errs["split_sum_classic"] > 2.0 * errs["split_sum"]
    assert errs["split_sum_fitted"] > 1.2 * errs["split_sum"], errs


def test_the_fitted_lobe_is_the_split_sum_head_on():
    """Head-on the fitted lobe is centred on N with the power s/4 the chain's Phong levels assume for Eq 1
    (env_specular), and at grazing it bends towards N and narrows (squashed by E.h across the plane)."""
    from lookdev.shading.ambient_brdf import s_to_t

    tab = bp_fit_table()
    for s in (64.0, 512.0):
        head_on = table_lookup(tab, 1.0, s_to_t(s))
        assert abs(head_on[0]) < 1e-6 and abs(head_on[2]) < 1e-6
        assert 2.0 ** (2.0 * head_on[1]) == pytest.approx(s / 4.0, rel=0.03)
        grazing = table_lookup(tab, 0.2, s_to_t(s))
        assert grazing[0] > 0.0 and 2.0 ** (2.0 * grazing[1]) > s / 4.0
    assert np.all(np.isfinite(ggx_fit_table()))


def test_constant_environment_is_exact_at_any_sample_count(gl_ctx):
    N, E = directions(100)
    values = ParamValues.defaults(ALL_PARAMS)
    values.update({"shininess": 64.0, "ibl_samples": 3})
    gpu, _, _ = gpu_specular_ibl(gl_ctx, CFG, np.full((32, 64, 3), 0.5, np.float32), N, E, values.values)
    split, _, _ = gpu_specular_ibl(gl_ctx, replace(CFG, specular_ibl="split_sum_classic"),
                                   np.full((32, 64, 3), 0.5, np.float32), N, E, values.values)
    ne = np.sum(N * E, axis=1)
    want = 0.5 * ab.ambient_specular(CFG, ne, np.full(len(ne), 64.0), np.full(3, 0.04))
    np.testing.assert_allclose(gpu, want, rtol=2e-3, atol=1e-6)
    np.testing.assert_allclose(split, want, rtol=2e-3, atol=1e-6)
    fitted, _, _ = gpu_specular_ibl(gl_ctx, replace(CFG, specular_ibl="split_sum_fitted"),
                                    np.full((32, 64, 3), 0.5, np.float32), N, E, values.values)
    np.testing.assert_allclose(fitted, want, rtol=2e-3, atol=1e-6)
    for lobe in ("blinn_phong", "ggx"):
        cfg = replace(CFG, specular=lobe, specular_ibl="split_sum")
        taps, _, _ = gpu_specular_ibl(gl_ctx, cfg, np.full((32, 64, 3), 0.5, np.float32), N, E, values.values)
        exact = want if lobe == "blinn_phong" else \
            0.5 * ggx_ambient(ne, np.full(len(ne), values.values["roughness"]), np.full(3, 0.04))
        np.testing.assert_allclose(taps, exact, rtol=2e-3, atol=1e-6)


@pytest.mark.parametrize("bad", [0, 257, -3, 2.5])
def test_sample_count_out_of_range_is_an_error(bad):
    values = ParamValues.defaults(ALL_PARAMS)
    with pytest.raises(LookdevError, match="ibl_samples"):
        values.set("ibl_samples", bad)


def test_importance_applies_where_a_lobe_meets_an_environment():
    assert "ibl_samples" in CFG.used_params()
    assert "ibl_samples" in replace(CFG, layered=True).used_params()      # the coat's and the bottom's lobes
    assert "ibl_samples" not in replace(CFG, has_env=False).used_params()
    assert "ibl_samples" in replace(CFG, specular="ggx").used_params()      # the GGX lobe samples too
    assert replace(CFG, has_env=False).canonical().specular_ibl == "split_sum_classic"


@pytest.mark.parametrize("args,message", [
    (["--config", "bp-lambert:specular_ibl=importance", "--set", "ibl_samples=0"], "ibl_samples"),
    (["--config", "layered-bp-lambert:specular_ibl=importance", "--env", "none"], "needs an environment"),
    (["--config", "bp-lambert:diffuse_ibl=table"], "diffuse_ibl"),
])
def test_bad_ibl_choices_on_the_command_line(tmp_path, args, message):
    import subprocess
    import sys

    out = tmp_path / "x.png"
    proc = subprocess.run([sys.executable, "-m", "lookdev", "render", *args, "--out", str(out)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and "lookdev: error:" in proc.stderr and message in proc.stderr
    assert "Traceback" not in proc.stderr and not out.exists()
