//! Checks a glTF document before anything reads it: the `gltf` crate's readers assume a
//! valid document and panic (or index out of bounds) on a file that names a missing
//! accessor, gives an attribute the wrong type, or lets an accessor run past its buffer.
//! Every check here names the JSON path of what is wrong and what glTF 2.0 allows
//! (section 3.7.2 of the glTF specification: meshes and their attribute types).

use gltf::json::accessor::{ComponentType, Type};
use gltf::json::mesh::Semantic;
use gltf::json::validation::Checked;
use gltf::json::Root;

/// Most nodes a scene graph may nest (deeper is certainly a malformed file).
pub(crate) const MAX_NODE_DEPTH: usize = 256;

/// What an attribute may be: its allowed element types and component types (with whether
/// an integer type must be `normalized`).
struct Allowed {
    types: &'static [Type],
    components: &'static [(ComponentType, bool)],
}

const FLOAT: &[(ComponentType, bool)] = &[(ComponentType::F32, false)];
const FLOAT_OR_UNORM: &[(ComponentType, bool)] = &[
    (ComponentType::F32, false),
    (ComponentType::U8, true),
    (ComponentType::U16, true),
];
const INDEX: &[(ComponentType, bool)] = &[
    (ComponentType::U8, false),
    (ComponentType::U16, false),
    (ComponentType::U32, false),
];

/// What glTF 2.0 allows for the attributes textura reads (others are not read, so not
/// checked beyond their bounds).
fn allowed(s: &Semantic) -> Option<Allowed> {
    Some(match s {
        Semantic::Positions | Semantic::Normals => Allowed {
            types: &[Type::Vec3],
            components: FLOAT,
        },
        Semantic::Tangents => Allowed {
            types: &[Type::Vec4],
            components: FLOAT,
        },
        Semantic::TexCoords(_) => Allowed {
            types: &[Type::Vec2],
            components: FLOAT_OR_UNORM,
        },
        Semantic::Colors(_) => Allowed {
            types: &[Type::Vec3, Type::Vec4],
            components: FLOAT_OR_UNORM,
        },
        _ => return None,
    })
}

fn type_name(t: Type) -> &'static str {
    match t {
        Type::Scalar => "SCALAR",
        Type::Vec2 => "VEC2",
        Type::Vec3 => "VEC3",
        Type::Vec4 => "VEC4",
        Type::Mat2 => "MAT2",
        Type::Mat3 => "MAT3",
        Type::Mat4 => "MAT4",
    }
}

fn components(t: Type) -> u64 {
    match t {
        Type::Scalar => 1,
        Type::Vec2 => 2,
        Type::Vec3 => 3,
        Type::Vec4 | Type::Mat2 => 4,
        Type::Mat3 => 9,
        Type::Mat4 => 16,
    }
}

fn component_size(c: ComponentType) -> u64 {
    match c {
        ComponentType::I8 | ComponentType::U8 => 1,
        ComponentType::I16 | ComponentType::U16 => 2,
        ComponentType::U32 | ComponentType::F32 => 4,
    }
}

fn component_name(c: ComponentType) -> &'static str {
    match c {
        ComponentType::I8 => "BYTE",
        ComponentType::U8 => "UNSIGNED_BYTE",
        ComponentType::I16 => "SHORT",
        ComponentType::U16 => "UNSIGNED_SHORT",
        ComponentType::U32 => "UNSIGNED_INT",
        ComponentType::F32 => "FLOAT",
    }
}

/// Accessor `index` (named `what` in messages at `at`): it exists, its view and buffer exist,
/// its elements lie inside them, and it has one of `allow`'s types. Returns its count.
fn accessor(
    root: &Root,
    buffer_lens: &[u64],
    index: usize,
    at: &str,
    allow: Option<&Allowed>,
) -> Result<u64, String> {
    let a = root.accessors.get(index).ok_or_else(|| {
        format!(
            "{at}: accessor {index} does not exist ({} accessors)",
            root.accessors.len()
        )
    })?;
    let here = format!("{at} (accessors[{index}])");
    let (Checked::Valid(ty), Checked::Valid(ct)) = (&a.type_, &a.component_type) else {
        return Err(format!("{here}: invalid type or componentType"));
    };
    let (ty, ct) = (*ty, ct.0);
    if let Some(allow) = allow {
        if !allow.types.contains(&ty) {
            let want: Vec<&str> = allow.types.iter().map(|&t| type_name(t)).collect();
            return Err(format!(
                "{here}: type {} is not allowed here (glTF allows {})",
                type_name(ty),
                want.join(" or ")
            ));
        }
        if !allow
            .components
            .iter()
            .any(|&(c, norm)| c == ct && (!norm || a.normalized))
        {
            let want: Vec<String> = allow
                .components
                .iter()
                .map(|&(c, norm)| {
                    format!(
                        "{}{}",
                        component_name(c),
                        if norm { " (normalized)" } else { "" }
                    )
                })
                .collect();
            return Err(format!(
                "{here}: componentType {}{} is not allowed here (glTF allows {})",
                component_name(ct),
                if a.normalized { " (normalized)" } else { "" },
                want.join(", ")
            ));
        }
    }
    if a.sparse.is_some() {
        return Err(format!("{here}: sparse accessors are not supported"));
    }
    let count = a.count.0;
    let Some(view_index) = &a.buffer_view else {
        // No view: every element is zero (glTF 3.6.2.3); nothing to read out of bounds.
        return Ok(count);
    };
    let vi = view_index.value();
    let vlen = view_in_buffer(root, buffer_lens, vi, &here)?;
    let view = &root.buffer_views[vi];
    let elem = components(ty) * component_size(ct);
    let stride = view.byte_stride.map_or(elem, |s| s.0 as u64);
    if stride < elem {
        return Err(format!(
            "{here}: byteStride {stride} is smaller than an element ({elem} bytes)"
        ));
    }
    let aoff = a.byte_offset.map_or(0, |o| o.0);
    if count > 0 {
        let end = (count - 1)
            .checked_mul(stride)
            .and_then(|x| x.checked_add(aoff))
            .and_then(|x| x.checked_add(elem));
        if end.is_none_or(|end| end > vlen) {
            return Err(format!(
                "{here}: {count} elements of {elem} bytes every {stride} from byte {aoff} run past bufferViews[{vi}] ({vlen} bytes)"
            ));
        }
    }
    Ok(count)
}

/// Buffer view `vi` (named at `at`) exists, names a buffer that exists, and lies inside it;
/// returns its length.
fn view_in_buffer(root: &Root, buffer_lens: &[u64], vi: usize, at: &str) -> Result<u64, String> {
    let view = root
        .buffer_views
        .get(vi)
        .ok_or_else(|| format!("{at}: bufferView {vi} does not exist"))?;
    let bi = view.buffer.value();
    let blen = *buffer_lens.get(bi).ok_or_else(|| {
        format!("{at}: bufferViews[{vi}] names buffer {bi}, which does not exist")
    })?;
    let (voff, vlen) = (view.byte_offset.map_or(0, |o| o.0), view.byte_length.0);
    if voff.checked_add(vlen).is_none_or(|end| end > blen) {
        return Err(format!(
            "{at}: bufferViews[{vi}] (bytes {voff}..{}) runs past buffer {bi} ({blen} bytes)",
            voff.saturating_add(vlen)
        ));
    }
    Ok(vlen)
}

/// Checks every mesh primitive's attributes and indices, every image's source, and that the
/// node graph is a forest (no node its own ancestor, no node with two parents, every index
/// valid). `buffer_lens` are the loaded buffers' sizes.
pub(crate) fn check(root: &Root, buffer_lens: &[u64]) -> Result<(), String> {
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            let at = format!("meshes[{m}].primitives[{p}]");
            let mut position_count = None;
            let mut counts = Vec::new();
            for (semantic, index) in &prim.attributes {
                let Checked::Valid(semantic) = semantic else {
                    continue;
                };
                let name = format!("{at}.attributes.{}", semantic.to_string());
                let n = accessor(
                    root,
                    buffer_lens,
                    index.value(),
                    &name,
                    allowed(semantic).as_ref(),
                )?;
                if *semantic == Semantic::Positions {
                    position_count = Some(n);
                }
                counts.push((name, n));
            }
            if let Some(n) = position_count {
                if let Some((name, k)) = counts.iter().find(|(_, k)| *k != n) {
                    return Err(format!(
                        "{name}: {k} elements, but POSITION has {n} (every attribute of a primitive has the same count)"
                    ));
                }
            }
            if let Some(i) = &prim.indices {
                let allow = Allowed {
                    types: &[Type::Scalar],
                    components: INDEX,
                };
                accessor(
                    root,
                    buffer_lens,
                    i.value(),
                    &format!("{at}.indices"),
                    Some(&allow),
                )?;
            }
        }
    }
    for (i, img) in root.images.iter().enumerate() {
        match (&img.uri, &img.buffer_view) {
            (Some(_), None) => {}
            (None, Some(v)) => {
                if img.mime_type.is_none() {
                    return Err(format!(
                        "images[{i}]: an image in a bufferView needs a mimeType (image/png or image/jpeg)"
                    ));
                }
                view_in_buffer(root, buffer_lens, v.value(), &format!("images[{i}]"))?;
            }
            _ => {
                return Err(format!(
                    "images[{i}]: needs exactly one of uri and bufferView"
                ))
            }
        }
    }
    check_nodes(root)
}

/// The node graph is a forest: each index valid, no node reached twice (which also rules
/// out cycles), at most [`MAX_NODE_DEPTH`] deep.
fn check_nodes(root: &Root) -> Result<(), String> {
    let n = root.nodes.len();
    let mut parent: Vec<Option<usize>> = vec![None; n];
    for (i, node) in root.nodes.iter().enumerate() {
        for c in node.children.iter().flatten() {
            let c = c.value();
            if c >= n {
                return Err(format!(
                    "nodes[{i}].children: node {c} does not exist ({n} nodes)"
                ));
            }
            if c == i {
                return Err(format!("nodes[{i}].children: the node lists itself"));
            }
            if let Some(p) = parent[c] {
                return Err(format!(
                    "nodes[{i}].children: node {c} already has parent {p} (a node has at most one)"
                ));
            }
            parent[c] = Some(i);
        }
        if let Some(m) = &node.mesh {
            if m.value() >= root.meshes.len() {
                return Err(format!(
                    "nodes[{i}].mesh: mesh {} does not exist",
                    m.value()
                ));
            }
        }
    }
    // With one parent each, walking up from a node either reaches a root or comes back to a
    // node of the same walk (a cycle). Depths found are kept, so each node is walked once.
    let mut depth: Vec<Option<usize>> = vec![None; n];
    let mut walk_of = vec![usize::MAX; n];
    for start in 0..n {
        let (mut chain, mut k) = (Vec::new(), start);
        // The depth of the last node of `chain`.
        let top = loop {
            if let Some(d) = depth[k] {
                break d + 1; // the chain's last node is a child of `k`
            }
            if walk_of[k] == start {
                return Err(format!(
                    "nodes[{k}]: the node is its own ancestor (a cycle)"
                ));
            }
            walk_of[k] = start;
            chain.push(k);
            match parent[k] {
                Some(p) => k = p,
                None => break 0, // the chain's last node is a root
            }
        };
        for (i, &c) in chain.iter().rev().enumerate() {
            let d = top + i;
            if d > MAX_NODE_DEPTH {
                return Err(format!(
                    "nodes[{c}]: nested more than {MAX_NODE_DEPTH} deep"
                ));
            }
            depth[c] = Some(d);
        }
    }
    for (s, scene) in root.scenes.iter().enumerate() {
        for r in &scene.nodes {
            let r = r.value();
            if r >= n {
                return Err(format!("scenes[{s}].nodes: node {r} does not exist"));
            }
            if parent[r].is_some() {
                return Err(format!(
                    "scenes[{s}].nodes: node {r} is a child of node {}, not a root",
                    parent[r].unwrap_or(0)
                ));
            }
        }
    }
    Ok(())
}
