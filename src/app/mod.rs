//! The program: command line, headless capture and the interactive viewer.

pub mod capture;
pub mod cli;
pub mod devices;
pub mod scene_arg;
pub mod viewer;
