//! The program: command line, headless capture and the interactive viewer.

pub mod capture;
pub mod cli;
pub mod controls;
pub mod devices;
pub mod input;
pub mod rig;
pub mod scene_arg;
pub mod state;
pub mod viewer;
