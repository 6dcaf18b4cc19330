//! Scene files end to end: typed keys, located errors that keep their class.

use std::path::Path;

use textura::pipeline::CompareFunc;
use textura::sampler::Wrap;
use textura::scene;
use textura::Error;

/// Loads scene text as `s.toml` within the default budget.
fn load(text: &str) -> textura::Result<scene::Prepared> {
    scene::load_str(text, Path::new("s.toml"), &[], &scene::Budget::default())
}

/// The message of the error loading `text` gives.
fn err(text: &str) -> String {
    load(text).map(|_| ()).unwrap_err().to_string()
}

#[test]
fn a_missing_image_stays_an_io_error_with_its_path_under_the_scene_location() {
    let dir = tempfile::tempdir().unwrap();
    let s = dir.path().join("s.toml");
    std::fs::write(
        &s,
        "[[texture]]\nname = \"t\"\nimage = \"nowhere.png\"\n\n[[object]]\nprimitive = { kind = \"quad\" }\n",
    )
    .unwrap();
    let e = scene::load(&s, &[]).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.starts_with(&format!("{}:3:1: texture[0].image: ", s.display())),
        "{msg}"
    );
    assert!(matches!(e, Error::InScene { .. }), "{e:?}");
    match e.root() {
        Error::Io { path, .. } => assert_eq!(path, &dir.path().join("nowhere.png")),
        other => panic!("expected an I/O error underneath, got {other:?}"),
    }
}

#[test]
fn enumerated_keys_are_typed_and_bad_names_list_the_choices() {
    let p = scene::parse_str(
        "[[texture]]\nname = \"t\"\nprocedural = {}\nwrap_s = \"clamp_to_border\"\n\n[[object]]\ndepth_test = \"none\"\nprimitive = { kind = \"quad\" }\n[object.alpha_test]\nfunc = \"gequal\"\nref = 0.5\n",
        Path::new("s.toml"),
        &[],
    )
    .unwrap();
    assert_eq!(p.scene.texture[0].wrap_s, Wrap::ClampToBorder);
    assert_eq!(p.scene.object[0].depth_test.0, None);
    assert_eq!(
        p.scene.object[0].alpha_test.as_ref().unwrap().func,
        CompareFunc::GEqual
    );
    let e = scene::parse_str(
        "[[texture]]\nname = \"t\"\nwrap_s = \"clamp_to_egde\"\n",
        Path::new("s.toml"),
        &[],
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with("s.toml:3:10: texture[0].wrap_s: unknown value \"clamp_to_egde\" (use one of: repeat, mirrored_repeat, clamp_to_edge, clamp_to_border, mirror_clamp_to_edge, clamp)"),
        "{e}"
    );
    let e = scene::parse_str(
        "[[object]]\ndepth_test = \"sometimes\"\n",
        Path::new("s.toml"),
        &[],
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains(
            "object[0].depth_test: unknown value \"sometimes\" (use one of: none, never, less,"
        ),
        "{e}"
    );
}

#[test]
fn every_procedural_kind_rejects_keys_it_does_not_read() {
    // A key with no effect is an error naming it and what the kind reads.
    let keys = [
        ("checks", "4"),
        ("count", "4"),
        ("cells", "4"),
        ("rows", "4"),
        ("columns", "4"),
        ("mortar", "0.2"),
        ("frequency", "4"),
        ("octaves", "2"),
        ("seed", "3"),
        ("color_a", "[1.0, 0.0, 0.0, 1.0]"),
        ("color_b", "[1.0, 0.0, 0.0, 1.0]"),
        ("vertical", "true"),
        ("radius", "0.3"),
        ("center", "[0.5, 0.5]"),
    ];
    let reads = |kind: &str| -> &[&str] {
        match kind {
            "random" | "bench" => &["seed"],
            "checker" => &["checks", "color_a", "color_b"],
            "stripes" => &["count", "color_a", "color_b"],
            "gradient" => &["color_a", "color_b", "vertical"],
            "uv_grid" => &["cells"],
            "bricks" => &["rows", "columns", "mortar", "color_a", "color_b", "seed"],
            "value_noise" | "perlin" => &["frequency", "octaves", "seed"],
            _ => &["color_a", "color_b", "radius", "center"],
        }
    };
    for kind in [
        "random",
        "checker",
        "stripes",
        "gradient",
        "uv_grid",
        "bricks",
        "value_noise",
        "perlin",
        "spot",
        "bench",
    ] {
        for (k, v) in keys {
            let text = format!(
                "[[texture]]\nname = \"t\"\nprocedural = {{ kind = \"{kind}\", size = 8, {k} = {v} }}\n[[object]]\nprimitive = {{ kind = \"quad\" }}\n"
            );
            let r = load(&text);
            if reads(kind).contains(&k) {
                assert!(r.is_ok(), "{kind} reads {k}: {:?}", r.err());
            } else {
                let e = r.map(|_| ()).unwrap_err().to_string();
                assert!(
                    e.contains(&format!(
                        "texture[0].procedural.{k}: has no effect on kind \"{kind}\""
                    )),
                    "{kind} {k}: {e}"
                );
            }
        }
    }
}

#[test]
fn a_1d_texture_is_one_row_read_by_s_alone() {
    let ok = "[[texture]]\nname = \"t\"\ntarget = \"1d\"\nprocedural = { kind = \"stripes\", width = 8, height = 1, count = 1 }\n[[object]]\nprimitive = { kind = \"quad\" }\n";
    assert!(load(ok).unwrap().render().is_ok());
    let e = err(&ok.replace("height = 1", "height = 4"));
    assert!(
        e.contains("texture[0].target: a 1D texture is one row of texels; this image is 4 tall"),
        "{e}"
    );
}

#[test]
fn inline_vertices_make_the_faces_their_mode_says() {
    let v =
        |x: f32, y: f32| format!("{{ position = [{x:?}, {y:?}, 0.0], texcoord = [{x:?}, {y:?}] }}");
    let quad = [v(0.0, 0.0), v(1.0, 0.0), v(1.0, 1.0), v(0.0, 1.0)].join(", ");
    let scene = |faces: &str, vs: &str| {
        format!("[[object]]\nlighting = false\nfaces = \"{faces}\"\nvertices = [{vs}]\n")
    };
    let p = load(&scene("quads", &quad));
    assert!(p.is_ok(), "{:?}", p.err());
    let five = format!("{quad}, {}", v(0.5, 2.0));
    let e = err(&scene("quads", &five));
    assert!(
        e.contains("object[0].vertices: 5 vertices do not make whole quads faces"),
        "{e}"
    );
    // One convex polygon of five.
    assert!(load(&scene("polygon", &five)).is_ok());
    let bad = quad.replace(
        "texcoord = [1.0, 1.0]",
        "texcoord = [1.0, 1.0, 0.0, 1.0, 7.0]",
    );
    let e = err(&scene("quads", &bad));
    assert!(
        e.contains("object[0].vertices[2].texcoord: needs 1 to 4 finite numbers"),
        "{e}"
    );
}

#[test]
fn the_light_map_by_two_passes_equals_the_light_map_by_two_units() {
    // The lecture's second pass, blended multiplicatively over the first, and the two-unit
    // MODULATE give the same pixels (RGBA8 blending of the destination by DST_COLOR is the
    // same product, rounded the same way).
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let two_pass = scene::load(&dir.join("lightmap_two_pass.toml"), &[]).unwrap();
    let two_units = scene::load(&dir.join("light_map.toml"), &[]).unwrap();
    let (a, _) = two_pass.render().unwrap();
    let (b, _) = two_units.render().unwrap();
    let mut worst = 0;
    for y in 0..a.height() {
        for x in 0..a.width() {
            let (p, q) = (a.pixel(x, y), b.pixel(x, y));
            for c in 0..3 {
                worst = worst.max((p[c] as i32 - q[c] as i32).abs());
            }
        }
    }
    assert!(worst <= 1, "the passes and the units differ by {worst}");
}
