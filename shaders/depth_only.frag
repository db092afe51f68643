#version 450 core
// Depth pre-pass: writes depth only, so the shading pass runs its material once per visible pixel.
void main() {}
