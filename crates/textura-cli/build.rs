//! Embeds the repository's `scenes/` folder in the binary, so `textura gallery` needs no
//! arguments and no checkout; the gallery writes the files back out beside its images.
use std::fmt::Write;
use std::path::Path;

/// A failure stops the build with its message (cargo prints a build script's error).
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    println!("cargo:rerun-if-changed={}", dir.display());
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.ends_with(".toml"))
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    let mut out = String::from(
        "/// Every file of `scenes/`: (name, text).\npub const SCENES: &[(&str, &str)] = &[\n",
    );
    for n in &names {
        let p = dir.join(n).canonicalize()?;
        println!("cargo:rerun-if-changed={}", p.display());
        writeln!(
            out,
            "    ({n:?}, include_str!({:?})),",
            p.display().to_string()
        )?;
    }
    out.push_str("];\n");
    // The images the scenes read (a photograph, a map), written out beside them.
    let mut images: Vec<String> = std::fs::read_dir(&dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.ends_with(".png") || n.ends_with(".jpg"))
                .collect()
        })
        .unwrap_or_default();
    images.sort();
    out.push_str(
        "/// Every image of `scenes/`: (name, bytes).\npub const IMAGES: &[(&str, &[u8])] = &[\n",
    );
    for n in &images {
        let p = dir.join(n).canonicalize()?;
        println!("cargo:rerun-if-changed={}", p.display());
        writeln!(
            out,
            "    ({n:?}, include_bytes!({:?})),",
            p.display().to_string()
        )?;
    }
    out.push_str("];\n");
    let dest = Path::new(&std::env::var("OUT_DIR")?).join("scenes.rs");
    std::fs::write(dest, out)?;
    Ok(())
}
