//! `textura gallery`: every idea of the lecture, rendered, on one page.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{anyhow, Context, Result};
use clap::Args;
use rayon::prelude::*;
use serde::Deserialize;

include!(concat!(env!("OUT_DIR"), "/scenes.rs"));

/// `textura gallery`.
#[derive(Args, Debug)]
pub struct GalleryArgs {
    /// Output folder (default `gallery`).
    #[arg(short, long, default_value = "gallery")]
    out: PathBuf,
    /// Also write a contact sheet of every image, section by section, from the rendered
    /// gallery itself (what docs/gallery_sheet.png is made with).
    #[arg(long, value_name = "PNG")]
    sheet: Option<PathBuf>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Manifest {
    section: Vec<Section>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Section {
    title: String,
    caption: String,
    image: Vec<Entry>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Entry {
    scene: String,
    label: String,
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The manifest and scene texts, checked against each other.
fn manifest() -> Result<Manifest> {
    let text = SCENES
        .iter()
        .find(|(n, _)| *n == "gallery.toml")
        .map(|(_, t)| *t)
        .ok_or_else(|| anyhow!("scenes/gallery.toml is missing from the build"))?;
    let m: Manifest = toml::from_str(text).context("scenes/gallery.toml")?;
    for s in &m.section {
        for e in &s.image {
            if !SCENES.iter().any(|(n, _)| *n == e.scene) {
                return Err(anyhow!(
                    "scenes/gallery.toml: section \"{}\" lists {}, which is not in scenes/",
                    s.title,
                    e.scene
                ));
            }
        }
    }
    Ok(m)
}

/// `textura gallery`.
pub fn run(a: &GalleryArgs) -> Result<()> {
    let m = manifest()?;
    let scenes_dir = a.out.join("scenes");
    std::fs::create_dir_all(&scenes_dir)
        .with_context(|| format!("{}: cannot create the folder", scenes_dir.display()))?;
    for (name, bytes) in IMAGES {
        textura::texture::io::write_atomically(&scenes_dir.join(name), |w| w.write_all(bytes))?;
    }
    for (name, text) in SCENES {
        textura::texture::io::write_atomically(&scenes_dir.join(name), |w| {
            w.write_all(text.as_bytes())
        })?;
    }
    let jobs: Vec<&Entry> = m.section.iter().flat_map(|s| s.image.iter()).collect();
    let bar = crate::progress(jobs.len() as u64, "rendering the gallery");
    let t0 = Instant::now();
    let results: Vec<Result<Vec<textura::Warning>>> = jobs
        .par_iter()
        .map(|e| {
            let png = a.out.join(e.scene.replace(".toml", ".png"));
            let r = crate::render::render_to(
                &scenes_dir.join(&e.scene),
                &png,
                &[],
                &textura::scene::Budget::default(),
            )
            .with_context(|| format!("gallery image {}", e.scene));
            bar.inc(1);
            r
        })
        .collect();
    bar.finish_and_clear();
    for r in results {
        for w in r? {
            eprintln!("warning: {w}");
        }
    }
    let mut html = String::from(
        "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>textura: the lecture, rendered</title>\n<style>body{font-family:system-ui,sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;background:#fafafa;color:#222}figure{display:inline-block;margin:.5em;text-align:center}figure img{display:block;image-rendering:pixelated;border:1px solid #ccc}figcaption{font-size:.85em;max-width:260px}section{margin-bottom:2.5em}p.caption{max-width:900px}code{background:#eee;padding:0 .2em}</style></head><body>\n<h1>textura: texture mapping, rendered</h1>\n<p>Every image below was rendered by <code>textura render</code> from the scene file under it (in <code>scenes/</code>), following the OpenGL 4.6 compatibility rules. The sections follow the lecture <em>Cap. 9 Texturas</em>.</p>\n",
    );
    for s in &m.section {
        html.push_str(&format!(
            "<section><h2>{}</h2>\n<p class=\"caption\">{}</p>\n",
            html_escape(&s.title),
            html_escape(&s.caption)
        ));
        for e in &s.image {
            let png = e.scene.replace(".toml", ".png");
            html.push_str(&format!(
                "<figure><img src=\"{png}\" alt=\"{label}\"><figcaption>{label}<br><a href=\"scenes/{scene}\"><code>{scene}</code></a></figcaption></figure>\n",
                label = html_escape(&e.label),
                scene = html_escape(&e.scene)
            ));
        }
        html.push_str("</section>\n");
    }
    html.push_str("</body></html>\n");
    let index = a.out.join("index.html");
    textura::texture::io::write_atomically(&index, |w| w.write_all(html.as_bytes()))?;
    if let Some(sheet) = &a.sheet {
        contact_sheet(&m, &a.out, sheet)?;
    }
    eprintln!(
        "{} images in {:.1} s",
        jobs.len(),
        t0.elapsed().as_secs_f64()
    );
    println!("{}", index.display());
    Ok(())
}

/// A contact sheet of the rendered gallery: one row per section, each image fitted into a
/// cell of `CELL` pixels (aspect kept), on the page's grey.
fn contact_sheet(m: &Manifest, dir: &std::path::Path, out: &std::path::Path) -> Result<()> {
    const CELL: u32 = 128;
    const GAP: u32 = 4;
    let cols = m.section.iter().map(|s| s.image.len()).max().unwrap_or(1) as u32;
    let rows = m.section.len() as u32;
    let (w, h) = (cols * (CELL + GAP) + GAP, rows * (CELL + GAP) + GAP);
    let mut sheet = image::RgbaImage::from_pixel(w, h, image::Rgba([250, 250, 250, 255]));
    for (r, s) in m.section.iter().enumerate() {
        for (c, e) in s.image.iter().enumerate() {
            let png = dir.join(e.scene.replace(".toml", ".png"));
            let img = image::open(&png)
                .with_context(|| format!("{}: cannot read it back", png.display()))?
                .to_rgba8();
            let scale = (CELL as f32 / img.width() as f32).min(CELL as f32 / img.height() as f32);
            let (iw, ih) = (
                ((img.width() as f32 * scale).round() as u32).max(1),
                ((img.height() as f32 * scale).round() as u32).max(1),
            );
            let small =
                image::imageops::resize(&img, iw, ih, image::imageops::FilterType::Triangle);
            let x = GAP + c as u32 * (CELL + GAP) + (CELL - iw) / 2;
            let y = GAP + r as u32 * (CELL + GAP) + (CELL - ih) / 2;
            image::imageops::overlay(&mut sheet, &small, x as i64, y as i64);
        }
    }
    let bytes = sheet.into_raw();
    textura::texture::io::write_atomically(out, |wr| {
        textura::texture::io::encode_png(wr, w, h, &bytes)
    })?;
    eprintln!("{}: the contact sheet", out.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_scene_is_in_the_gallery_or_a_benchmark() {
        let m = manifest().unwrap();
        let listed: Vec<&str> = m
            .section
            .iter()
            .flat_map(|s| s.image.iter().map(|e| e.scene.as_str()))
            .collect();
        for (n, _) in SCENES {
            if *n != "gallery.toml" && !n.starts_with("bench_") {
                assert!(
                    listed.contains(n),
                    "scenes/{n} is not shown in scenes/gallery.toml"
                );
            }
        }
    }
}
