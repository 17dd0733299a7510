//! ROS map_server maps (YAML + PGM/PNG) with Nav2's Jazzy-and-later rules
//! (docs/design.md §6): thresholds compared with >= and <=, modes trinary/scale/raw, negate.
//!
//! Mapping to the simulator's three cell states:
//! - trinary: occupied if occ >= occupied_thresh, free if occ <= free_thresh, else unknown;
//! - scale: as trinary, but an in-between value (a Nav2 cost 1..99) is a known partial
//!   occupancy and becomes OCCUPIED (the simulator is binary and treats it as an obstacle);
//! - raw: the cell is the pixel value itself; 0 free, 1..=100 occupied, > 100 unknown (Nav2 -1);
//! - trinary and scale: a pixel with alpha below full opacity is unknown.
//!
//! Unknown cells are reported as such and count as obstacles for every consumer. The original's
//! maps hold only 0 and 255, which both its own binarisation and these rules read identically.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::grid::{Cell, GridGeometry, OccupancyGrid, occ};
use crate::math::Vec2;

/// Nav2's interpretation modes of pixel values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MapMode {
    #[default]
    Trinary,
    Scale,
    Raw,
}

/// A loaded ROS map: the grid plus the YAML's interpretation settings.
#[derive(Debug, Clone, PartialEq)]
pub struct RosMap {
    pub grid: OccupancyGrid,
    pub yaml_path: PathBuf,
    pub image_path: PathBuf,
    pub negate: bool,
    pub occupied_thresh: f64,
    pub free_thresh: f64,
    pub mode: MapMode,
}

/// Everything that can be wrong with a map; each message is one line naming the file and field.
#[derive(Debug, thiserror::Error)]
pub enum MapError {
    #[error("{}: cannot read: {source}", file.display())]
    Io {
        file: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: cannot write: {source}", file.display())]
    Write {
        file: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: not a YAML mapping of map_server keys: {msg}", file.display())]
    NotYaml { file: PathBuf, msg: String },
    #[error("{}: missing key `{key}`", file.display())]
    MissingKey { file: PathBuf, key: &'static str },
    #[error("{}: key `{key}`: expected {expected}", file.display())]
    BadValue {
        file: PathBuf,
        key: &'static str,
        expected: &'static str,
    },
    #[error("{}: key `origin`: {msg}", file.display())]
    BadOrigin { file: PathBuf, msg: String },
    #[error("{}: key `mode`: unknown mode `{mode}` (expected trinary, scale or raw)", file.display())]
    UnknownMode { file: PathBuf, mode: String },
    #[error("{}: key `image`: image file {} not found", file.display(), image.display())]
    ImageNotFound { file: PathBuf, image: PathBuf },
    #[error("{}: {msg}", file.display())]
    BadImage { file: PathBuf, msg: String },
    #[error("{}: key `resolution`: {value} is not a positive finite number of metres per cell", file.display())]
    BadResolution { file: PathBuf, value: f64 },
    #[error("{}: keys `free_thresh`/`occupied_thresh`: {msg}", file.display())]
    BadThresholds { file: PathBuf, msg: String },
    #[error("{}: bad map name `{stem}` (expected a plain file stem)", dir.display())]
    BadName { dir: PathBuf, stem: String },
}

#[derive(Debug, serde::Deserialize)]
#[serde(untagged)]
enum Val {
    Bool(bool),
    Int(i64),
    Float(f64),
    Str(String),
    Seq(Vec<Val>),
    /// Accepted so that unknown keys with nested values do not fail the load.
    #[allow(dead_code)]
    Map(BTreeMap<String, Val>),
}

impl Val {
    fn num(&self) -> Option<f64> {
        match *self {
            Val::Int(i) => Some(i as f64),
            Val::Float(f) => Some(f),
            _ => None,
        }
    }
}

struct Keys<'a> {
    file: &'a Path,
    map: BTreeMap<String, Option<Val>>,
}

impl Keys<'_> {
    fn get(&self, key: &'static str) -> Result<&Val, MapError> {
        match self.map.get(key) {
            Some(Some(v)) => Ok(v),
            _ => Err(MapError::MissingKey {
                file: self.file.into(),
                key,
            }),
        }
    }

    fn num(&self, key: &'static str) -> Result<f64, MapError> {
        self.get(key)?
            .num()
            .filter(|x| x.is_finite())
            .ok_or(MapError::BadValue {
                file: self.file.into(),
                key,
                expected: "a finite number",
            })
    }
}

/// Loads a map_server YAML and its image (PGM P2/P5 8/16-bit, PNG grey/RGB/RGBA).
///
/// # Errors
/// A `MapError` naming the file and the key or problem; never panics on any input.
pub fn load_ros_map(yaml: &Path) -> Result<RosMap, MapError> {
    let text = std::fs::read_to_string(yaml).map_err(|source| MapError::Io {
        file: yaml.into(),
        source,
    })?;
    let map: BTreeMap<String, Option<Val>> =
        serde_saphyr::from_str(&text).map_err(|e| MapError::NotYaml {
            file: yaml.into(),
            msg: first_line(&e.to_string()),
        })?;
    let keys = Keys { file: yaml, map };
    let bad = |key, expected| MapError::BadValue {
        file: yaml.into(),
        key,
        expected,
    };

    let image = match keys.get("image")? {
        Val::Str(s) if !s.trim().is_empty() => s.trim().to_string(),
        _ => return Err(bad("image", "a non-empty file name")),
    };
    let resolution = keys.num("resolution")?;
    if resolution <= 0.0 || !(resolution as f32).is_finite() || resolution as f32 <= 0.0 {
        return Err(MapError::BadResolution {
            file: yaml.into(),
            value: resolution,
        });
    }
    let origin = match keys.get("origin")? {
        Val::Seq(v) => v,
        _ => {
            return Err(MapError::BadOrigin {
                file: yaml.into(),
                msg: "expected [x, y, yaw]".into(),
            });
        }
    };
    if origin.len() != 3 {
        let msg = format!(
            "expected exactly 3 elements [x, y, yaw], found {}",
            origin.len()
        );
        return Err(MapError::BadOrigin {
            file: yaml.into(),
            msg,
        });
    }
    let o: Vec<f64> = origin
        .iter()
        .filter_map(Val::num)
        .filter(|x| x.is_finite())
        .collect();
    if o.len() != 3 {
        return Err(MapError::BadOrigin {
            file: yaml.into(),
            msg: "elements must be finite numbers".into(),
        });
    }
    if o[2] != 0.0 {
        let msg = format!(
            "yaw {} is not supported (the simulator has no map rotation; use 0)",
            o[2]
        );
        return Err(MapError::BadOrigin {
            file: yaml.into(),
            msg,
        });
    }
    let negate = match keys.get("negate")? {
        Val::Int(0) => false,
        Val::Int(1) => true,
        Val::Bool(b) => *b,
        _ => return Err(bad("negate", "0, 1, true or false")),
    };
    let occupied_thresh = keys.num("occupied_thresh")?;
    let free_thresh = keys.num("free_thresh")?;
    let thr_err = |msg: String| MapError::BadThresholds {
        file: yaml.into(),
        msg,
    };
    if !(0.0..=1.0).contains(&occupied_thresh) || !(0.0..=1.0).contains(&free_thresh) {
        return Err(thr_err(format!(
            "free {free_thresh} and occupied {occupied_thresh} must lie in [0, 1]"
        )));
    }
    if free_thresh >= occupied_thresh {
        return Err(thr_err(format!(
            "free {free_thresh} must be below occupied {occupied_thresh}"
        )));
    }
    let mode = match keys.map.get("mode") {
        None | Some(None) => MapMode::Trinary,
        Some(Some(Val::Str(s))) => match s.trim().to_ascii_lowercase().as_str() {
            "trinary" => MapMode::Trinary,
            "scale" => MapMode::Scale,
            "raw" => MapMode::Raw,
            _ => {
                return Err(MapError::UnknownMode {
                    file: yaml.into(),
                    mode: s.clone(),
                });
            }
        },
        Some(Some(_)) => return Err(bad("mode", "trinary, scale or raw")),
    };

    let image_path = {
        let p = Path::new(&image);
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            yaml.parent().unwrap_or(Path::new("")).join(p)
        }
    };
    if !image_path.is_file() {
        return Err(MapError::ImageNotFound {
            file: yaml.into(),
            image: image_path,
        });
    }
    let bytes = std::fs::read(&image_path).map_err(|source| MapError::Io {
        file: image_path.clone(),
        source,
    })?;
    let img = decode_image(&bytes).map_err(|msg| MapError::BadImage {
        file: image_path.clone(),
        msg,
    })?;

    let geom = GridGeometry {
        width: img.width,
        height: img.height,
        resolution: resolution as f32,
        origin: Vec2::new(o[0], o[1]),
    };
    let mut grid = OccupancyGrid::new_free(geom);
    for row in 0..img.height {
        // Image row 0 is the top of the map: the largest j.
        let j = img.height - 1 - row;
        for i in 0..img.width {
            let k = row * img.width + i;
            let p = img.num[k] as f64 / img.denom;
            let v = classify(p, img.opaque(k), mode, negate, occupied_thresh, free_thresh);
            grid.set(Cell::new(i, j), v);
        }
    }
    Ok(RosMap {
        grid,
        yaml_path: yaml.into(),
        image_path,
        negate,
        occupied_thresh,
        free_thresh,
        mode,
    })
}

/// The cell state of a pixel of shade `p` in [0, 1] (Nav2 Jazzy rules, see the module doc).
fn classify(p: f64, opaque: bool, mode: MapMode, negate: bool, occ_t: f64, free_t: f64) -> u8 {
    if mode == MapMode::Raw {
        let v = libm::round(p * 255.0);
        return if v == 0.0 {
            occ::FREE
        } else if v <= 100.0 {
            occ::OCCUPIED
        } else {
            occ::UNKNOWN
        };
    }
    if !opaque {
        return occ::UNKNOWN;
    }
    let o = if negate { p } else { 1.0 - p };
    if o >= occ_t {
        occ::OCCUPIED
    } else if o <= free_t {
        occ::FREE
    } else if mode == MapMode::Scale {
        occ::OCCUPIED
    } else {
        occ::UNKNOWN
    }
}

/// A grey image as shade numerators over one denominator (exact for 8- and 16-bit sources).
struct Grey {
    width: usize,
    height: usize,
    num: Vec<u32>,
    denom: f64,
    /// Per-pixel full opacity, when the image has alpha.
    alpha_ok: Option<Vec<bool>>,
}

impl Grey {
    fn opaque(&self, k: usize) -> bool {
        self.alpha_ok.as_ref().is_none_or(|a| a[k])
    }
}

/// Whether `bytes` start like a PGM (P2 plain or P5 binary).
fn is_pgm(bytes: &[u8]) -> bool {
    bytes.starts_with(b"P2") || bytes.starts_with(b"P5")
}

fn decode_image(bytes: &[u8]) -> Result<Grey, String> {
    if is_pgm(bytes) {
        // `image` reads P2 and P5, 8- and 16-bit, with comments. A maxval other than 255 or
        // 65535 is rescaled to the full 8/16-bit range (rounded), as image viewers show it.
        let img = image::load_from_memory_with_format(bytes, image::ImageFormat::Pnm)
            .map_err(|e| format!("bad PGM: {}", first_line(&e.to_string())))?;
        let (width, height) = (img.width() as usize, img.height() as usize);
        let (num, denom): (Vec<u32>, f64) = match img {
            image::DynamicImage::ImageLuma8(g) => {
                (g.into_raw().into_iter().map(u32::from).collect(), 255.0)
            }
            image::DynamicImage::ImageLuma16(g) => {
                (g.into_raw().into_iter().map(u32::from).collect(), 65_535.0)
            }
            _ => return Err("bad PGM: not a grey image".into()),
        };
        return Ok(Grey {
            width,
            height,
            num,
            denom,
            alpha_ok: None,
        });
    }
    if !bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        return Err("not an image: expected PGM (P2/P5) or PNG".into());
    }
    let img = image::load_from_memory_with_format(bytes, image::ImageFormat::Png)
        .map_err(|e| format!("bad PNG: {}", first_line(&e.to_string())))?;
    let (width, height) = (img.width() as usize, img.height() as usize);
    if width == 0 || height == 0 {
        return Err("bad PNG: empty image".into());
    }
    // Colour is averaged to grey (Nav2: mean of the colour channels), 16-bit precision.
    let has_alpha = img.color().has_alpha();
    let rgba = img.into_rgba16();
    let mut num = Vec::with_capacity(width * height);
    let mut alpha = Vec::with_capacity(if has_alpha { width * height } else { 0 });
    for px in rgba.pixels() {
        let [r, g, b, a] = px.0;
        num.push(r as u32 + g as u32 + b as u32);
        if has_alpha {
            alpha.push(a == u16::MAX);
        }
    }
    Ok(Grey {
        width,
        height,
        num,
        denom: 3.0 * 65_535.0,
        alpha_ok: has_alpha.then_some(alpha),
    })
}

fn first_line(s: &str) -> String {
    s.lines().next().unwrap_or("").trim().to_string()
}

/// An 8-bit P5 PGM, rows top first.
fn encode_p5(width: usize, height: usize, samples: &[u8]) -> image::ImageResult<Vec<u8>> {
    use image::ImageEncoder as _;
    use image::codecs::pnm::{PnmEncoder, PnmSubtype, SampleEncoding};
    let mut out = Vec::with_capacity(samples.len() + 20);
    PnmEncoder::new(&mut out)
        .with_subtype(PnmSubtype::Graymap(SampleEncoding::Binary))
        .write_image(
            samples,
            width as u32,
            height as u32,
            image::ExtendedColorType::L8,
        )?;
    Ok(out)
}

/// Writes `dir/<stem>.pgm` (P5; free 254, occupied 0, unknown 205) and `dir/<stem>.yaml`
/// (trinary, negate 0, thresholds 0.65 / 0.196) like Nav2's map saver, each atomically
/// (temp file + rename, the image first). Loading the YAML gives back an equal grid.
///
/// # Errors
/// `BadName` for a stem with path separators, `BadOrigin` for a non-finite origin, `Write`.
pub fn save_ros_map(grid: &OccupancyGrid, dir: &Path, stem: &str) -> Result<(), MapError> {
    if stem.is_empty() || stem.contains(['/', '\\']) || stem == "." || stem == ".." {
        return Err(MapError::BadName {
            dir: dir.into(),
            stem: stem.into(),
        });
    }
    let g = grid.geom;
    let yaml_path = dir.join(format!("{stem}.yaml"));
    if !g.origin.x.is_finite() || !g.origin.y.is_finite() {
        return Err(MapError::BadOrigin {
            file: yaml_path,
            msg: "origin must be finite".into(),
        });
    }
    let mut px = Vec::with_capacity(g.len());
    for row in 0..g.height {
        let j = g.height - 1 - row;
        px.extend((0..g.width).map(|i| match grid.get(Cell::new(i, j)) {
            occ::FREE => 254u8,
            occ::OCCUPIED => 0,
            _ => 205,
        }));
    }
    let pgm_name = format!("{stem}.pgm");
    let pgm_path = dir.join(&pgm_name);
    let pgm = encode_p5(g.width, g.height, &px).map_err(|e| MapError::Write {
        file: pgm_path.clone(),
        source: std::io::Error::other(e),
    })?;
    write_atomic(&pgm_path, &pgm)?;
    let yaml = format!(
        "image: {pgm_name}\nmode: trinary\nresolution: {}\norigin: [{:?}, {:?}, 0.0]\nnegate: 0\n\
         occupied_thresh: 0.65\nfree_thresh: 0.196\n",
        g.resolution, g.origin.x, g.origin.y
    );
    write_atomic(&yaml_path, yaml.as_bytes())
}

fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), MapError> {
    crate::atomic::write_atomic(path, bytes).map_err(|source| MapError::Write {
        file: path.into(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fs;

    const YAML: &str = "image: m.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n\
                        occupied_thresh: 0.65\nfree_thresh: 0.196\n";

    fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
        let p = dir.join(name);
        fs::write(&p, bytes).unwrap();
        p
    }

    /// A 1-row PGM with the given 8-bit values.
    fn row_pgm(v: &[u8]) -> Vec<u8> {
        encode_p5(v.len(), 1, v).unwrap()
    }

    fn states(m: &RosMap) -> Vec<u8> {
        m.grid.cells.clone()
    }

    #[test]
    fn original_style_map_and_row_flip() {
        let d = tempfile::tempdir().unwrap();
        // 2 x 2: top row (largest j) black | white, bottom row white | white.
        write(
            d.path(),
            "m.pgm",
            &encode_p5(2, 2, &[0, 255, 255, 255]).unwrap(),
        );
        let y = write(d.path(), "map.yaml", YAML.as_bytes());
        let m = load_ros_map(&y).unwrap();
        assert_eq!(m.grid.get(Cell::new(0, 1)), occ::OCCUPIED);
        assert_eq!(m.grid.count(occ::OCCUPIED), 1);
        assert_eq!(m.grid.geom.resolution, 0.1f32);
        assert_eq!((m.mode, m.negate), (MapMode::Trinary, false));
        assert_eq!(m.image_path, d.path().join("m.pgm"));
    }

    #[test]
    fn trinary_threshold_pixels_use_jazzy_comparisons() {
        let d = tempfile::tempdir().unwrap();
        write(d.path(), "m.pgm", &row_pgm(&[89, 90, 205, 206, 100, 200]));
        let y = write(d.path(), "map.yaml", YAML.as_bytes());
        let (o, f, u) = (occ::OCCUPIED, occ::FREE, occ::UNKNOWN);
        assert_eq!(states(&load_ros_map(&y).unwrap()), vec![o, u, u, f, u, u]);
        // Thresholds exactly at the occupancy of pixels 100 and 200: >= and <= include them.
        let (ot, ft) = (1.0 - 100.0 / 255.0, 1.0 - 200.0 / 255.0);
        let yaml = YAML
            .replace("0.65", &format!("{ot:?}"))
            .replace("0.196", &format!("{ft:?}"));
        let y = write(d.path(), "map.yaml", yaml.as_bytes());
        assert_eq!(states(&load_ros_map(&y).unwrap()), vec![o, o, f, f, o, f]);
        // negate: occ = p, so white is occupied.
        let y = write(
            d.path(),
            "map.yaml",
            YAML.replace("negate: 0", "negate: true").as_bytes(),
        );
        assert_eq!(states(&load_ros_map(&y).unwrap()), vec![u, u, o, o, u, o]);
    }

    #[test]
    fn scale_and_raw_modes() {
        let d = tempfile::tempdir().unwrap();
        write(
            d.path(),
            "m.pgm",
            &row_pgm(&[0, 89, 90, 206, 255, 100, 101]),
        );
        let (o, f, u) = (occ::OCCUPIED, occ::FREE, occ::UNKNOWN);
        let y = write(
            d.path(),
            "map.yaml",
            format!("{YAML}mode: Scale\n").as_bytes(),
        );
        assert_eq!(load_ros_map(&y).unwrap().mode, MapMode::Scale);
        assert_eq!(
            states(&load_ros_map(&y).unwrap()),
            vec![o, o, o, f, f, o, o]
        );
        let y = write(
            d.path(),
            "map.yaml",
            format!("{YAML}mode: RAW\n").as_bytes(),
        );
        assert_eq!(
            states(&load_ros_map(&y).unwrap()),
            vec![f, o, o, u, u, o, u]
        );
    }

    #[test]
    fn plain_sixteen_bit_and_png_variants() {
        use image::{ImageBuffer, Luma, LumaA, Rgb, Rgba};
        let d = tempfile::tempdir().unwrap();
        let y = write(d.path(), "map.yaml", YAML.as_bytes());
        let (o, f, u) = (occ::OCCUPIED, occ::FREE, occ::UNKNOWN);
        let load = |img: &[u8], name: &str| {
            write(d.path(), name, img);
            let yaml = YAML.replace("m.pgm", name);
            fs::write(&y, yaml).unwrap();
            states(&load_ros_map(&y).unwrap())
        };
        assert_eq!(
            load(b"P2\n# c\n3 1\n255\n0 128 255\n", "a.pgm"),
            vec![o, u, f]
        );
        let mut p16 = b"P5\n3 1\n65535\n".to_vec();
        for v in [0u16, 40_000, 65_535] {
            p16.extend_from_slice(&v.to_be_bytes());
        }
        assert_eq!(load(&p16, "b.pgm"), vec![o, u, f]);
        let png = |img: image::DynamicImage| {
            let mut v = Vec::new();
            img.write_to(&mut std::io::Cursor::new(&mut v), image::ImageFormat::Png)
                .unwrap();
            v
        };
        let grey = ImageBuffer::from_fn(3, 1, |x, _| Luma([[0u8, 128, 255][x as usize]]));
        assert_eq!(load(&png(grey.into()), "c.png"), vec![o, u, f]);
        let rgb = ImageBuffer::from_fn(3, 1, |x, _| {
            Rgb([[0u8, 0, 0], [255, 255, 0], [255, 255, 255]][x as usize])
        });
        assert_eq!(load(&png(rgb.into()), "d.png"), vec![o, u, f]); // (255+255+0)/3 = 170 -> unknown
        let rgba = ImageBuffer::from_fn(3, 1, |x, _| {
            Rgba([[0u8, 0, 0, 255], [255, 255, 255, 254], [255; 4]][x as usize])
        });
        assert_eq!(load(&png(rgba.into()), "e.png"), vec![o, u, f]);
        let la = ImageBuffer::from_fn(2, 1, |x, _| LumaA([[0u8, 0], [255, 255]][x as usize]));
        assert_eq!(load(&png(la.into()), "f.png"), vec![u, f]);
        let g16 = ImageBuffer::from_fn(2, 1, |x, _| Luma([[0u16, 65_535][x as usize]]));
        assert_eq!(load(&png(g16.into()), "g.png"), vec![o, f]);
    }

    type Check = fn(&MapError) -> bool;

    #[test]
    fn malformed_inputs_are_typed_errors() {
        let d = tempfile::tempdir().unwrap();
        write(d.path(), "m.pgm", &row_pgm(&[0, 255]));
        write(d.path(), "t.pgm", b"P5\n4 4\n255\n\x00\x00");
        write(d.path(), "n.pgm", b"hello");
        let cases: &[(&str, Check)] = &[
            ("image: [m.pgm", |e| matches!(e, MapError::NotYaml { .. })),
            ("- a\n- b\n", |e| matches!(e, MapError::NotYaml { .. })),
            ("", |e| {
                matches!(e, MapError::NotYaml { .. } | MapError::MissingKey { .. })
            }),
            ("resolution: 0.1", |e| {
                matches!(e, MapError::MissingKey { key: "image", .. })
            }),
            ("image: m.pgm", |e| {
                matches!(
                    e,
                    MapError::MissingKey {
                        key: "resolution",
                        ..
                    }
                )
            }),
        ];
        for (yaml, ok) in cases {
            let y = write(d.path(), "x.yaml", yaml.as_bytes());
            let e = load_ros_map(&y).unwrap_err();
            assert!(ok(&e), "{yaml:?}: {e}");
            assert!(
                e.to_string().contains("x.yaml") && !e.to_string().contains('\n'),
                "{e}"
            );
        }
        let edits: &[(&str, &str, Check)] = &[
            ("resolution: 0.1", "resolution: 0", |e| {
                matches!(e, MapError::BadResolution { .. })
            }),
            ("resolution: 0.1", "resolution: -1", |e| {
                matches!(e, MapError::BadResolution { .. })
            }),
            ("resolution: 0.1", "resolution: fast", |e| {
                matches!(
                    e,
                    MapError::BadValue {
                        key: "resolution",
                        ..
                    }
                )
            }),
            ("[0.0, 0.0, 0.0]", "[0.0, 0.0]", |e| {
                matches!(e, MapError::BadOrigin { .. })
            }),
            ("[0.0, 0.0, 0.0]", "[0.0, 0.0, 0.5]", |e| {
                matches!(e, MapError::BadOrigin { .. })
            }),
            ("[0.0, 0.0, 0.0]", "[a, 0.0, 0.0]", |e| {
                matches!(e, MapError::BadOrigin { .. })
            }),
            ("[0.0, 0.0, 0.0]", "3", |e| {
                matches!(e, MapError::BadOrigin { .. })
            }),
            ("negate: 0", "negate: 2", |e| {
                matches!(e, MapError::BadValue { key: "negate", .. })
            }),
            ("negate: 0", "", |e| {
                matches!(e, MapError::MissingKey { key: "negate", .. })
            }),
            ("free_thresh: 0.196", "free_thresh: 0.7", |e| {
                matches!(e, MapError::BadThresholds { .. })
            }),
            ("free_thresh: 0.196", "free_thresh: -0.1", |e| {
                matches!(e, MapError::BadThresholds { .. })
            }),
            ("occupied_thresh: 0.65", "", |e| {
                matches!(
                    e,
                    MapError::MissingKey {
                        key: "occupied_thresh",
                        ..
                    }
                )
            }),
            ("negate: 0", "negate: 0\nmode: fancy", |e| {
                matches!(e, MapError::UnknownMode { .. })
            }),
            ("image: m.pgm", "image: missing.pgm", |e| {
                matches!(e, MapError::ImageNotFound { .. })
            }),
            ("image: m.pgm", "image: \"\"", |e| {
                matches!(e, MapError::BadValue { key: "image", .. })
            }),
            ("image: m.pgm", "image: t.pgm", |e| {
                matches!(e, MapError::BadImage { .. })
            }),
            ("image: m.pgm", "image: n.pgm", |e| {
                matches!(e, MapError::BadImage { .. })
            }),
        ];
        for (from, to, ok) in edits {
            let y = write(d.path(), "x.yaml", YAML.replace(from, to).as_bytes());
            let e = load_ros_map(&y).unwrap_err();
            assert!(ok(&e), "{to:?}: {e}");
            assert!(!e.to_string().contains('\n'), "{e}");
        }
        let e = load_ros_map(&d.path().join("nope.yaml")).unwrap_err();
        assert!(matches!(e, MapError::Io { .. }), "{e}");
    }

    /// The original's map files, byte for byte in their layout: binary P5, maxval 255, only 0
    /// and 255, header lines "P5", "W H", "255", and the original's YAML. Decoding them through
    /// `image` gives exactly the built-in pillar maps.
    #[test]
    fn original_style_pgms_read_as_the_built_in_maps() {
        let d = tempfile::tempdir().unwrap();
        for n in crate::pillars::PILLAR_COUNTS {
            let g = crate::pillars::pillar_map(n).unwrap();
            let mut pgm = format!("P5\n{} {}\n255\n", g.geom.width, g.geom.height).into_bytes();
            for row in 0..g.geom.height {
                let j = g.geom.height - 1 - row;
                pgm.extend((0..g.geom.width).map(|i| match g.get(Cell::new(i, j)) {
                    occ::OCCUPIED => 0u8,
                    _ => 255,
                }));
            }
            write(d.path(), "m.pgm", &pgm);
            let y = write(d.path(), "map.yaml", YAML.as_bytes());
            let m = load_ros_map(&y).unwrap();
            assert_eq!(m.grid, g, "{n} pillars");
        }
    }

    #[test]
    fn save_and_reload_round_trip() {
        let d = tempfile::tempdir().unwrap();
        let mut g = crate::pillars::pillar_map(25).unwrap();
        g.set(Cell::new(3, 200), occ::UNKNOWN);
        g.geom.origin = Vec2::new(-12.8, 3.25);
        save_ros_map(&g, d.path(), "floor").unwrap();
        let m = load_ros_map(&d.path().join("floor.yaml")).unwrap();
        assert_eq!(m.grid, g);
        let bytes = fs::read(d.path().join("floor.pgm")).unwrap();
        assert!(
            bytes.starts_with(b"P5\n250 250 255\n"),
            "{:?}",
            &bytes[..16]
        );
        assert!(
            fs::read_dir(d.path()).unwrap().all(|e| !e
                .unwrap()
                .file_name()
                .to_string_lossy()
                .contains("tmp"))
        );
        assert!(matches!(
            save_ros_map(&g, d.path(), "a/b"),
            Err(MapError::BadName { .. })
        ));
    }
}
