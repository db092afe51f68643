"""HDR environments: reading and reduction, lat-long maps, SH projection and windowing, irradiance, the prefiltered chain and the lights split off it."""
