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
//!
//! A textured quad, the GL way:
//!
//! ```
//! use textura::glam::{Vec2, Vec3, Vec4};
//! use textura::pipeline::{self, transform, DrawState, EnvMode, Framebuffer, Mesh, TextureUnit, Vertex};
//! use textura::sampler::{MinFilter, SamplerState};
//! use textura::texture::{procedural::Procedural, BaseFormat, Encoding, Texture};
//!
//! // glTexImage2D of a checkerboard, then glGenerateMipmap.
//! let img = Procedural::Checker { checks: 4, a: Vec4::ONE, b: Vec4::new(0.0, 0.0, 0.0, 1.0) }.generate(64, 64)?;
//! let tex = Texture::with_mipmaps(img, BaseFormat::Rgb, Encoding::Unorm8)?;
//! let sampler = SamplerState { min_filter: MinFilter::LinearMipmapLinear, ..SamplerState::default() };
//!
//! let mut state = DrawState::new(32, 32);
//! state.clip_from_eye = transform::ortho(-1.0, 1.0, -1.0, 1.0, -1.0, 1.0);
//! let mut unit = TextureUnit::new(sampler.bind(&tex)?);
//! unit.env = EnvMode::Replace; // glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_REPLACE)
//! state.units.push(unit);
//!
//! // t = 0 at the top of the quad, so the picture is upright.
//! let v = |x: f32, y: f32| Vertex::new(Vec3::new(x, y, 0.0), Vec3::Z, Vec2::new((x + 1.0) / 2.0, (1.0 - y) / 2.0));
//! let quad = Mesh::quad([v(-1.0, -1.0), v(1.0, -1.0), v(1.0, 1.0), v(-1.0, 1.0)]);
//! let mut fb = Framebuffer::new(32, 32)?;
//! pipeline::draw(&mut fb, &quad, &state)?;
//! // Window row 31 is the top (GL's rows go up): s = 0, t = 0 is the first, white square.
//! assert_eq!(fb.pixel(0, 31), [255, 255, 255, 255]);
//! assert_eq!(fb.pixel(8, 31), [0, 0, 0, 255]);
//! # Ok::<(), textura::Error>(())
//! ```

#![warn(missing_docs)]
#![warn(unsafe_op_in_unsafe_fn)]
// Lane-parallel loops index several arrays by the lane number on purpose (they vectorise);
// the kernels take (level, coordinates, border, trace) and a few more by value for speed.
#![allow(clippy::needless_range_loop, clippy::too_many_arguments)]

pub mod bake;
pub mod cpu;
pub mod environment;
pub mod error;
pub mod mapping;
pub mod names;
pub mod pipeline;
pub mod sampler;
pub mod scene;
pub mod texture;

pub use error::{Error, Location, Result, Warning};
pub use glam;
pub use names::Named;
