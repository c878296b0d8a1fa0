//! The wgpu real-time renderer.

pub mod context;
