//! # textura
//!
//! A deterministic, exact software renderer of textured scenes that follows the OpenGL 4.6
//! compatibility profile's texturing rules (chapter 8 textures, chapter 16 texture
//! environments, section 12.1 texgen).
//!
//! The data flows one way, and so do the module dependencies:
//!
//! 1. [`texture`]: images, texels, formats, mipmap chains, cube maps, files, procedural patterns.
//! 2. [`sampler`]: wrap, texel selection, level of detail, mipmap and anisotropic filtering.
//! 3. [`pipeline`]: vertex -> clip -> setup -> raster (2x2 quads) -> interpolate -> shade
//!    (lighting, texture units, combine) -> output (depth, blend, write) into a framebuffer.
//! 4. [`scene`]: TOML scene files, meshes (OBJ, glTF, built-in primitives), rendering them.
//!
//! The texture side never sees a triangle: the sampler takes a [`sampler::Footprint`]
//! (coordinates and their screen derivatives) and nothing else.
//!
//! One texel-centre convention holds everywhere: texel `i` of a level `w` texels wide covers
//! `[i, i+1)` in `u = s*w`, so its centre is `s = (i + 1/2)/w`. LINEAR filtering uses
//! `floor(u - 1/2)` and `frac(u - 1/2)`.

#![warn(missing_docs)]
// Lane-parallel loops index several arrays by the lane number on purpose (they vectorise);
// the kernels take (level, coordinates, border, trace) and a few more by value for speed.
#![allow(clippy::needless_range_loop, clippy::too_many_arguments)]

pub mod error;
pub mod pipeline;
pub mod sampler;
pub mod scene;
pub mod texture;

pub use error::{Error, Result};
pub use glam;
