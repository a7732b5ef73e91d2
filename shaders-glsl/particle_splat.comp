#version 450
// The particle splat (see include/particle_splat.glsl), for devices with 64-bit buffer atomics.
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#define SPLAT 1
#include "particle_splat.glsl"
