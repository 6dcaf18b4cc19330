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

/// Appends `decl = &[(name, include!(path)), ...];` for `names` in `dir`, each a rerun trigger.
fn embed(
    out: &mut String,
    dir: &Path,
    names: &[String],
    decl: &str,
    include: &str,
) -> Result<(), Box<dyn std::error::Error>> {
    writeln!(out, "{decl} = &[")?;
    for n in names {
        let p = dir.join(n).canonicalize()?;
        println!("cargo:rerun-if-changed={}", p.display());
        writeln!(
            out,
            "    ({n:?}, {include}!({:?})),",
            p.display().to_string()
        )?;
    }
    out.push_str("];\n");
    Ok(())
}

/// A failure stops the build with its message (cargo prints a build script's error).
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    println!("cargo:rerun-if-changed={}", dir.display());
    let mut out = String::new();
    embed(
        &mut out,
        &dir,
        &files(&dir, &[".toml"]),
        "/// Every file of `scenes/`: (name, text).\npub const SCENES: &[(&str, &str)]",
        "include_str",
    )?;
    // The images the scenes read (a photograph, a map), written out beside them.
    embed(
        &mut out,
        &dir,
        &files(&dir, &[".png", ".jpg"]),
        "/// Every image of `scenes/`: (name, bytes).\npub const IMAGES: &[(&str, &[u8])]",
        "include_bytes",
    )?;
    let dest = Path::new(&std::env::var("OUT_DIR")?).join("scenes.rs");
    std::fs::write(dest, out)?;
    Ok(())
}
