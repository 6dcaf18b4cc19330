//! Writes the procedural room ([`textura::environment::room`]) in the four environment
//! layouts, as the gallery's scenes ship them: `scenes/room_cube.png` (a horizontal cross),
//! `room_sphere_map.png`, `room_latlong.png` and `room_paraboloid.png`.
//!
//! ```text
//! cargo run --release -p textura --example room_maps -- scenes
//! ```

use std::path::PathBuf;

use textura::environment::{io, room::room, EnvMap, Layout};
use textura::texture::Encoding;

fn main() -> textura::Result<()> {
    let dir = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "scenes".into()));
    for (layout, size) in [
        (Layout::Cube, 128),
        (Layout::SphereMap, 256),
        (Layout::LatLong, 512),
        (Layout::Paraboloid, 256),
    ] {
        // Each texel the solid-angle average of 4 x 4 directions of the analytic room.
        let map = EnvMap::from_fn(layout, size, Encoding::Unorm8, 4, |d| room(d, 1.0))?;
        let path = dir.join(format!("room_{}.png", textura::Named::name(layout)));
        io::save(&path, &map)?;
        println!("{}", path.display());
    }
    Ok(())
}
