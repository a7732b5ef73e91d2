#version 450
// Every particle to the impostor lists (see include/particle_splat.glsl): devices without
// 64-bit buffer atomics, and the splat turned off (RenderSettings::particle_splat).
#define SPLAT 0
#include "particle_splat.glsl"
