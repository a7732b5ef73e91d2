//! SPIR-V compiled by build.rs from shaders-glsl/, embedded in the binary.

include!(concat!(env!("OUT_DIR"), "/shaders.rs"));
