//! Which map a scenario runs on: a built-in pillar count or a ROS map YAML file.

use std::path::{Path, PathBuf};

/// The `map` field of a scenario: `map = 16` (a built-in pillar floor, one of 4, 9, 16, 25, 32)
/// or `map = "maps/floor.yaml"` (a ROS map_server YAML; a relative path is relative to the
/// scenario file's folder, see [`MapRef::resolve`]).
///
/// Serialised untagged (an integer or a string). Deserialisation is hand-written only so that a
/// wrong value gets a message saying what was expected instead of serde's "did not match any
/// variant".
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
#[serde(untagged)]
pub enum MapRef {
    /// A built-in pillar map with this many pillars.
    Pillars(u32),
    /// A path to a ROS map YAML.
    Path(String),
}

impl MapRef {
    /// The YAML path for [`MapRef::Path`], joined to `base_dir` when relative; `None` for a
    /// built-in map.
    pub fn resolve(&self, base_dir: &Path) -> Option<PathBuf> {
        match self {
            MapRef::Pillars(_) => None,
            MapRef::Path(p) => {
                let p = Path::new(p);
                Some(if p.is_absolute() {
                    p.to_path_buf()
                } else {
                    base_dir.join(p)
                })
            }
        }
    }
}

impl<'de> serde::Deserialize<'de> for MapRef {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = MapRef;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a pillar count (4, 9, 16, 25, 32) or a path to a ROS map YAML")
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<MapRef, E> {
                u32::try_from(v)
                    .map(MapRef::Pillars)
                    .map_err(|_| E::invalid_value(serde::de::Unexpected::Unsigned(v), &self))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<MapRef, E> {
                u32::try_from(v)
                    .map(MapRef::Pillars)
                    .map_err(|_| E::invalid_value(serde::de::Unexpected::Signed(v), &self))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<MapRef, E> {
                Ok(MapRef::Path(v.to_owned()))
            }
        }
        d.deserialize_any(V)
    }
}
