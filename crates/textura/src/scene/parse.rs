//! Reading scene files: strict TOML with every error located at `file:line:column` and named
//! by its field path (`object[1].unit[0].env`), unknown keys answered with the nearest valid
//! one, and `--set key=value` overrides applied before parsing.

use std::ops::Range;
use std::path::{Path, PathBuf};

use super::config::SceneFile;
use crate::error::{Error, Location, Result};

/// A parsed scene file with what is needed to point at its text.
#[derive(Clone, Debug)]
pub struct Parsed {
    /// The scene.
    pub scene: SceneFile,
    /// The file it came from (for messages and relative paths).
    pub path: PathBuf,
    /// Field paths and the byte ranges of their keys and values, in the file's own text
    /// (before `--set`), so that locations are lines of the file the user has.
    spans: Vec<(String, Range<usize>)>,
    source: String,
    /// The fields `--set` gave, as field paths (`object[0].shading`), with the override.
    overridden: Vec<(String, String)>,
}

impl Parsed {
    /// Where field `field` (a path such as `object[0].unit[1].texture`) is: its line and
    /// column, or the nearest enclosing field's present in the file.
    #[must_use]
    pub fn location(&self, field: &str) -> Location {
        // A value that --set gave is located at the --set, not at a line of the file.
        if let Some((_, o)) = self.overridden.iter().find(|(f, _)| {
            field == f || field.starts_with(&format!("{f}.")) || field.starts_with(&format!("{f}["))
        }) {
            return Location {
                file: self.path.clone(),
                line_column: None,
                field: Some(format!("{field} (from --set {o})")),
            };
        }
        let mut probe = field.to_string();
        let at = loop {
            if let Some((_, r)) = self.spans.iter().find(|(p, _)| *p == probe) {
                break Some(r.start);
            }
            match probe.rfind(['.', '[']) {
                Some(k) => probe.truncate(k),
                None => break None,
            }
        };
        Location {
            file: self.path.clone(),
            line_column: at.map(|o| line_col(&self.source, o)),
            field: Some(field.to_string()),
        }
    }

    /// Whether the file (or a `--set`) gives field `field` itself, rather than its default.
    #[must_use]
    pub fn present(&self, field: &str) -> bool {
        self.spans.iter().any(|(p, _)| p == field)
            || self.overridden.iter().any(|(f, _)| f == field)
    }

    /// A scene error at field `field`: what is wrong with its value.
    #[must_use]
    pub fn error(&self, field: &str, msg: impl std::fmt::Display) -> Error {
        Error::Scene {
            at: Box::new(self.location(field)),
            reason: msg.to_string(),
        }
    }

    /// `e`, met while building what field `field` asks for, located there; `e` keeps its
    /// class ([`Error::root`]).
    #[must_use]
    pub fn at(&self, field: &str, e: Error) -> Error {
        Error::InScene {
            at: Box::new(self.location(field)),
            inner: Box::new(e),
        }
    }

    /// The folder relative paths in the scene are resolved against.
    #[must_use]
    pub fn dir(&self) -> PathBuf {
        self.path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default()
    }
}

fn line_col(src: &str, offset: usize) -> (usize, usize) {
    let before = &src[..offset.min(src.len())];
    let line = before.matches('\n').count() + 1;
    let col = before
        .rfind('\n')
        .map_or(before.len(), |k| before.len() - k - 1)
        + 1;
    (line, col)
}

fn collect(
    item: &toml_edit::Item,
    path: &str,
    key_span: Option<Range<usize>>,
    out: &mut Vec<(String, Range<usize>)>,
) {
    use toml_edit::Item;
    let own = match item {
        Item::Value(v) => v.span(),
        Item::Table(t) => t.span(),
        _ => None,
    };
    if let Some(r) = key_span.clone().or(own.clone()) {
        let end = own.map_or(r.end, |o| o.end.max(r.end));
        out.push((path.to_string(), r.start..end));
    }
    let join = |k: &str| {
        if path.is_empty() {
            k.to_string()
        } else {
            format!("{path}.{k}")
        }
    };
    match item {
        Item::Table(t) => {
            for (k, v) in t.iter() {
                collect(v, &join(k), t.key(k).and_then(|k| k.span()), out);
            }
        }
        Item::ArrayOfTables(a) => {
            for (i, t) in a.iter().enumerate() {
                let p = format!("{path}[{i}]");
                if let Some(r) = t.span() {
                    out.push((p.clone(), r));
                }
                for (k, v) in t.iter() {
                    collect(v, &format!("{p}.{k}"), t.key(k).and_then(|k| k.span()), out);
                }
            }
        }
        Item::Value(toml_edit::Value::InlineTable(t)) => {
            for (k, v) in t.iter() {
                collect(
                    &Item::Value(v.clone()),
                    &join(k),
                    t.key(k).and_then(|k| k.span()),
                    out,
                );
            }
        }
        Item::Value(toml_edit::Value::Array(a)) => {
            for (i, v) in a.iter().enumerate() {
                collect(&Item::Value(v.clone()), &format!("{path}[{i}]"), None, out);
            }
        }
        _ => {}
    }
}

/// Levenshtein distance, for "did you mean".
fn distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// Rewrites serde's "unknown field `x`, expected one of `a`, `b`" into a suggestion.
fn explain_unknown(msg: &str) -> String {
    let Some(rest) = msg.strip_prefix("unknown field `") else {
        return msg.trim().to_string();
    };
    let Some((field, tail)) = rest.split_once('`') else {
        return msg.trim().to_string();
    };
    let expected: Vec<&str> = tail.split('`').skip(1).step_by(2).collect();
    match expected.iter().min_by_key(|e| distance(field, e)) {
        Some(best) if distance(field, best) <= 3.max(field.len() / 2) => format!(
            "unknown key `{field}`; did you mean `{best}`? (valid keys: {})",
            expected.join(", ")
        ),
        _ => format!(
            "unknown key `{field}` (valid keys: {})",
            expected.join(", ")
        ),
    }
}

/// Applies `key=value` overrides (dotted paths, array indices as numbers: `object.0.shading`).
fn apply_overrides(src: &str, path: &Path, overrides: &[String]) -> Result<String> {
    if overrides.is_empty() {
        return Ok(src.to_string());
    }
    let bad = |m: String| Error::Scene {
        at: Box::new(Location {
            file: path.to_path_buf(),
            line_column: None,
            field: None,
        }),
        reason: m,
    };
    let mut doc: toml_edit::DocumentMut = src
        .parse()
        .map_err(|e: toml_edit::TomlError| bad(e.to_string()))?;
    for o in overrides {
        let (key, value) = o
            .split_once('=')
            .ok_or_else(|| bad(format!("--set {o}: expected key=value")))?;
        let value: toml_edit::Value = value
            .trim()
            .parse()
            .unwrap_or_else(|_| toml_edit::Value::from(value.trim()));
        let key = dotted(key);
        let parts: Vec<&str> = key.split('.').collect();
        set(doc.as_item_mut(), &parts, value).map_err(|m| bad(format!("--set {key}: {m}")))?;
    }
    Ok(doc.to_string())
}

/// Sets the scalar at `parts` below `item`, creating tables on the way.
fn set(
    item: &mut toml_edit::Item,
    parts: &[&str],
    value: toml_edit::Value,
) -> std::result::Result<(), String> {
    let (first, rest) = parts.split_first().ok_or("empty key")?;
    if let Ok(i) = first.parse::<usize>() {
        let arr = item
            .as_array_of_tables_mut()
            .ok_or("an index needs an array of tables ([[...]])")?;
        let len = arr.len();
        let t = arr
            .get_mut(i)
            .ok_or(format!("index {i} is out of range ({len} entries)"))?;
        if rest.is_empty() {
            return Err("cannot replace a whole table".into());
        }
        let (k, more) = rest.split_first().ok_or("empty key")?;
        if more.is_empty() {
            t[*k] = toml_edit::value(value);
            return Ok(());
        }
        return set(&mut t[*k], more, value);
    }
    if !(item.is_table() || item.is_inline_table() || item.is_none()) {
        return Err(format!("`{first}` is inside a value that is not a table"));
    }
    if rest.is_empty() {
        item[*first] = toml_edit::value(value);
        return Ok(());
    }
    if item.get(first).is_none() {
        item[*first] = toml_edit::table();
    }
    set(&mut item[*first], rest, value)
}

/// Parses scene text (as if read from `path`) with overrides.
pub fn parse_str(src: &str, path: &Path, overrides: &[String]) -> Result<Parsed> {
    let rewritten = apply_overrides(src, path, overrides)?;
    let mut spans = Vec::new();
    if let Ok(doc) = toml_edit::ImDocument::parse(src.to_string()) {
        collect(doc.as_item(), "", None, &mut spans);
    }
    let overridden = overrides
        .iter()
        .filter_map(|o| {
            let key = dotted(o.split_once('=')?.0);
            Some((field_path(&key), o.clone()))
        })
        .collect();
    let parsed = Parsed {
        scene: SceneFile::default(),
        path: path.to_path_buf(),
        spans,
        source: src.to_string(),
        overridden,
    };
    let scene: SceneFile = toml::from_str(&rewritten).map_err(|e| {
        let field = e.span().and_then(|r| field_at(&rewritten, r.start));
        let reason = explain_unknown(e.message());
        match (&field, overrides.is_empty()) {
            // The rewritten text's lines are the file's when nothing was overridden.
            (_, true) | (None, _) => Error::Scene {
                at: Box::new(Location {
                    file: path.to_path_buf(),
                    line_column: e.span().map(|r| line_col(&rewritten, r.start)),
                    field,
                }),
                reason,
            },
            (Some(f), false) => parsed.error(f, reason),
        }
    })?;
    Ok(Parsed { scene, ..parsed })
}

/// A `--set` key in dotted form: the field paths that messages print (`object[0].unit[1].env`)
/// are accepted as they are, and mean `object.0.unit.1.env`.
fn dotted(key: &str) -> String {
    key.trim().replace('[', ".").replace(']', "")
}

/// The field path of a `--set` key: `object.0.unit.1.env` is `object[0].unit[1].env`.
fn field_path(key: &str) -> String {
    let mut out = String::new();
    for part in key.split('.') {
        if part.parse::<usize>().is_ok() {
            out += &format!("[{part}]");
        } else {
            if !out.is_empty() {
                out.push('.');
            }
            out += part;
        }
    }
    out
}

/// The innermost field whose text contains `offset`.
fn field_at(src: &str, offset: usize) -> Option<String> {
    let doc = toml_edit::ImDocument::parse(src.to_string()).ok()?;
    let mut spans = Vec::new();
    collect(doc.as_item(), "", None, &mut spans);
    spans
        .into_iter()
        .filter(|(_, r)| r.start <= offset && offset < r.end.max(r.start + 1))
        .min_by_key(|(_, r)| r.end - r.start)
        .map(|(p, _)| p)
}

/// Reads and parses a scene file.
pub fn parse_file(path: &Path, overrides: &[String]) -> Result<Parsed> {
    let src = std::fs::read_to_string(path).map_err(|reason| Error::Io {
        path: path.to_path_buf(),
        reason,
    })?;
    parse_str(&src, path, overrides)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(src: &str) -> String {
        parse_str(src, Path::new("s.toml"), &[])
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn unknown_keys_suggest_the_nearest() {
        let e = err("[output]\nwidht = 3\n");
        assert!(
            e.starts_with("s.toml:2:1: output.widht: unknown key `widht`; did you mean `width`?"),
            "{e}"
        );
    }

    #[test]
    fn wrong_types_are_located() {
        let e = err("[output]\nwidth = 3\n\n[[object]]\nlighting = \"yes\"\n");
        assert!(
            e.contains("s.toml:5:") && e.contains("object[0].lighting") && e.contains("bool"),
            "{e}"
        );
    }

    #[test]
    fn defaults_keep_a_small_scene_small() {
        let p = parse_str(
            "[[object]]\nprimitive = { kind = \"sphere\" }\n",
            Path::new("s.toml"),
            &[],
        )
        .unwrap();
        assert_eq!(p.scene.output.width, 512);
        assert_eq!(p.scene.camera.fovy, 60.0);
        assert_eq!(p.scene.camera.eye, [0.0, 0.0, 3.0]);
        assert_eq!(p.scene.object[0].primitive.as_ref().unwrap().slices, 48);
        assert!(p.scene.object[0].lighting);
    }

    #[test]
    fn overrides_and_located_validation_errors() {
        let src = "[output]\nwidth = 64\n\n[[object]]\nshading = \"flat\"\n";
        let p = parse_str(
            src,
            Path::new("s.toml"),
            &[
                "output.width=128".into(),
                "object.0.shading=\"phong\"".into(),
                "camera.fovy=45".into(),
            ],
        )
        .unwrap();
        assert_eq!(p.scene.output.width, 128);
        assert_eq!(p.scene.object[0].shading, crate::pipeline::Shading::Phong);
        assert_eq!(p.scene.camera.fovy, 45.0);
        // A value --set gave is located at the --set; the others at the file's own lines.
        let e = p.error("object[0].shading", "bad").to_string();
        assert!(
            e.starts_with("s.toml: object[0].shading (from --set object.0.shading=\"phong\"): bad"),
            "{e}"
        );
        let e = p.error("output.height", "bad").to_string();
        assert!(
            e.starts_with("s.toml:1:") && e.contains(": output.height: bad"),
            "{e}"
        );
        let e = p.error("object[0].unit[3].env", "nope").to_string();
        assert!(e.starts_with("s.toml:4:"), "{e}");
        assert!(parse_str(src, Path::new("s.toml"), &["object.5.shading=1".into()]).is_err());
        // The field paths that messages print work as keys too.
        let p = parse_str(
            src,
            Path::new("s.toml"),
            &["object[0].shading=\"flat\"".into()],
        )
        .unwrap();
        assert_eq!(p.scene.object[0].shading, crate::pipeline::Shading::Flat);
    }
}
