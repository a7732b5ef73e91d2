//! The program: command line, headless capture and the interactive viewer.
//!
//! - `cli`: the command line; `scene_arg`: which scene a command renders; `capture`,
//!   `devices`: those commands.
//! - `viewer`: the window and event loop; `window_gpu`: Vulkan for the window; `window_state`:
//!   its size and the mouse; `presenter`: swapchain and screenshots; `controls`, `input`,
//!   `rig`: what keys and the mouse do; `script`: scripted runs; `frame_stats`: bounded frame
//!   times; `state`: the view state saved between sessions, `scene_key` which scene a saved
//!   view is; `particle_clock`: the particles' steps, pause and restart; `hot_reload`: watching
//!   the scene's files; `overlay`, `panel`: the F1 panel (egui) and what it shows and edits;
//!   `selection`: the node a click picked.

pub mod capture;
pub mod cli;
pub mod controls;
pub mod devices;
pub mod frame_stats;
pub mod hot_reload;
pub mod input;
pub mod overlay;
pub mod panel;
mod panel_timing;
pub mod particle_clock;
pub mod presenter;
pub mod rig;
pub mod scene_key;
pub mod script;
pub mod selection;
pub mod state;
pub mod view_labels;
pub mod viewer;
pub mod window_gpu;
pub mod window_state;
