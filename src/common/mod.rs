//! The vocabulary the renderer and the reference share, free of Vulkan: what the user chooses
//! about a frame (`settings`), the frame's views (`view`), the noise table, sRGB encoding
//! (`color`), which lights cast shadows (`shadows`), the light from an environment
//! (`environment`) and the particles' counter-based random numbers (`random`).

pub mod color;
pub mod environment;
pub mod noise_table;
pub mod random;
pub mod settings;
pub mod shadows;
pub mod view;
