"""The report states the sample count its shader-ball images were rendered with, as the run used it."""

import pytest

MC = {"per_batch": 32, "min_batches": 2, "max_batches": 2, "target_noise": 0.5, "bright_texels": 16}


@pytest.mark.gpu
@pytest.mark.parametrize("samples", [1, 2])
def test_the_image_errors_record_the_count_they_rendered_with(gl_ctx, monkeypatch, samples):
    from lookdev.render.renderer import Renderer
    from lookdev.report import catalogue, errors, run, scenes

    seen = []
    real = Renderer.render_samples

    def spy(self, scene, size, cfg=None, samples=1, *args, **kw):
        seen.append(samples)
        return real(self, scene, size, cfg, samples, *args, **kw)

    monkeypatch.setattr(Renderer, "render_samples", spy)
    monkeypatch.setattr(scenes, "IMAGE_SAMPLES", samples)
    result = errors.image_errors([catalogue.BY_KEY["dibl_sh_b3_w0"]], ["studio"], (24, 14),
                                 scenes.Renderers(gl_ctx), MC)
    assert seen and set(seen) == {samples}
    assert result["settings"]["samples_per_pixel"] == samples
    text = run.image_samples_text({"errors": {"images": result}})
    assert text == ("1 sample per pixel (the pixel centres)" if samples == 1 else
                    f"{samples} samples per pixel (R2 jitter, box)")


def test_the_report_uses_the_pixel_centres_the_reference_integrates():
    from lookdev.report import scenes

    assert scenes.IMAGE_SAMPLES == 1
