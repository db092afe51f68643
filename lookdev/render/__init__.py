"""The GL renderer: context, program assembly and cache, uniforms, resources, passes, headless images."""
