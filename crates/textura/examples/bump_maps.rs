//! Writes the gallery's brick height map and the tangent-space normal map made from it
//! (`scenes/bricks_height.png`, `scenes/bricks_normal.png`), as `textura bump` would:
//!
//! ```text
//! cargo run --release -p textura --example bump_maps -- scenes
//! ```

use std::path::PathBuf;

use textura::glam::Vec4;
use textura::texture::{bump, procedural::Procedural, save_png, Encoding};

fn main() -> textura::Result<()> {
    let dir = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "scenes".into()));
    // The bricks of scenes/bump_bricks_*.toml's colour texture, white bricks on black mortar.
    let height = Procedural::Bricks {
        rows: 8,
        columns: 4,
        mortar: 0.08,
        brick: Vec4::ONE,
        mortar_color: Vec4::new(0.0, 0.0, 0.0, 1.0),
        seed: 1,
    }
    .generate(256, 256)?;
    save_png(&dir.join("bricks_height.png"), &height, Encoding::Unorm8)?;
    // The wall is 2 units wide: a bump of 0.02 object units is 0.01 texture widths.
    save_png(
        &dir.join("bricks_normal.png"),
        &bump::normal_map(&height, 0.01)?,
        Encoding::Unorm8,
    )?;
    println!(
        "{0}/bricks_height.png\n{0}/bricks_normal.png",
        dir.display()
    );
    Ok(())
}
