"""Ground truth: the brute force over every texel, the Monte Carlo integrator and render --reference."""
