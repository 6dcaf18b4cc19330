//! Embeds the repository's `scenes/` folder in the binary, so `textura gallery` needs no
//! arguments and no checkout; the gallery writes the files back out beside its images.
use std::fmt::Write;
use std::path::Path;

/// The names of the files in `dir` ending in one of `ends`, sorted.
fn files(dir: &Path, ends: &[&str]) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| ends.iter().any(|e| n.ends_with(e)))
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// A failure stops the build with its message (cargo prints a build script's error).
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    println!("cargo:rerun-if-changed={}", dir.display());
    let names = files(&dir, &[".toml"]);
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
    let images = files(&dir, &[".png", ".jpg"]);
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
