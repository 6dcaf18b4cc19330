//! GL's names for textura's enumerations, in lower snake case (`clamp_to_border`,
//! `linear_mipmap_linear`, `one_minus_src_alpha`): what scene files, `--set`, the command's
//! flags and every message use. Each enumeration has one table, written once with the
//! crate's `named!` macro, from which its name, its parsing and its list of values all come.

/// An enumeration whose values have GL's names.
pub trait Named: Copy + PartialEq + Sized + 'static {
    /// What one value is, for messages ("wrap mode").
    const WHAT: &'static str;
    /// Every value, in the table's order.
    const ALL: &'static [Self];
    /// The value's name.
    fn name(self) -> &'static str;

    /// The value named `s`, if any.
    #[must_use]
    fn from_name(s: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|v| v.name() == s)
    }

    /// The names of every value, comma-separated, for messages.
    #[must_use]
    fn choices() -> String {
        Self::ALL
            .iter()
            .map(|v| v.name())
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// Implements [`Named`] for a field-less enumeration from its one table of names:
/// `named!(Wrap, "wrap mode", { Repeat => "repeat", ... })`. The generated `name` is an
/// exhaustive `match`, so a value missing from the table does not compile, and `ALL` is the
/// same list.
macro_rules! named {
    ($ty:ident, $what:literal, { $($v:ident => $n:literal),+ $(,)? }) => {
        impl $crate::names::Named for $ty {
            const WHAT: &'static str = $what;
            const ALL: &'static [Self] = &[$($ty::$v),+];
            fn name(self) -> &'static str {
                match self {
                    $($ty::$v => $n),+
                }
            }
        }
    };
}
pub(crate) use named;

#[cfg(test)]
mod tests {
    use super::Named;
    use crate::pipeline::{BlendFactor, CombineFn, CompareFunc, Cull, Operand, Shading};
    use crate::sampler::{MagFilter, MinFilter, Wrap};
    use crate::scene::config::{
        BlendCfg, EnvName, GenMode, Mipmaps, PrimitiveKind, ProceduralKind, Projection,
    };
    use crate::texture::BaseFormat;

    /// Every value's name reads back as the value, no two values share a name, and names are
    /// lower snake case.
    fn round_trip<T: Named + std::fmt::Debug>() {
        for (i, &v) in T::ALL.iter().enumerate() {
            let n = v.name();
            assert_eq!(T::from_name(n), Some(v), "{} {n}", T::WHAT);
            assert!(
                n.chars()
                    .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_'),
                "{n}"
            );
            assert!(T::ALL[..i].iter().all(|w| w.name() != n), "{n} twice");
        }
        assert_eq!(T::from_name("no_such_value"), None);
        assert_eq!(T::choices().split(", ").count(), T::ALL.len());
    }

    #[test]
    fn every_table_reads_back() {
        round_trip::<Wrap>();
        round_trip::<MinFilter>();
        round_trip::<MagFilter>();
        round_trip::<BaseFormat>();
        round_trip::<Shading>();
        round_trip::<Cull>();
        round_trip::<CompareFunc>();
        round_trip::<BlendFactor>();
        round_trip::<CombineFn>();
        round_trip::<Operand>();
        round_trip::<Projection>();
        round_trip::<Mipmaps>();
        round_trip::<ProceduralKind>();
        round_trip::<PrimitiveKind>();
        round_trip::<GenMode>();
        round_trip::<EnvName>();
        round_trip::<BlendCfg>();
        round_trip::<crate::scene::config::HintCfg>();
        round_trip::<crate::scene::config::TargetCfg>();
        round_trip::<crate::mapping::Surface>();
        round_trip::<crate::mapping::Via>();
        round_trip::<crate::mapping::Per>();
        round_trip::<crate::mapping::Space>();
        round_trip::<crate::mapping::Convention>();
        round_trip::<crate::texture::TilingMode>();
        round_trip::<crate::texture::tiling::TileMethod>();
        // GL's own names for a few, as the lecture writes them.
        assert_eq!(Wrap::ClampToBorder.name(), "clamp_to_border");
        assert_eq!(MinFilter::LinearMipmapLinear.name(), "linear_mipmap_linear");
        assert_eq!(BlendFactor::OneMinusSrcAlpha.name(), "one_minus_src_alpha");
    }
}
