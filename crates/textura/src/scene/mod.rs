//! Scenes: a TOML file states the whole render (output, camera, lights, textures, objects).
//!
//! 1. [`parse`] reads the file strictly: unknown keys, wrong types and bad values are errors
//!    naming `file:line:column` and the field.
//! 2. [`build`] loads images and meshes once ([`Prepared`]), resolving paths relative to the
//!    scene file.
//! 3. [`Prepared::render`] draws it with the [`crate::pipeline`].

pub mod build;
pub mod config;
pub mod export_gl;
mod gltf_check;
pub mod mesh_view;
pub mod meshes;
pub mod parse;
pub mod primitives;
pub mod tangents;
pub mod unwrap;
pub mod uv;

pub use build::{load, load_mesh, load_str, load_with, Budget, DrawItem, Prepared};
pub use parse::{parse_file, parse_str, Parsed};
