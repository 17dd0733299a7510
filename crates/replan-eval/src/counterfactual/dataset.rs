//! Writing the oracle's labelled decisions: CSV (one row per decision) or NumPy's `.npz` (a zip
//! of `.npy` arrays, format 1.0, read by `numpy.load`), for imitation learning.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

use replan_pomdp::OBS_DIM;

use super::oracle::LabelledDecision;
use crate::error::Error;
use crate::results_dir::write_atomic;

/// The file format of a dataset, told by the extension of its path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DatasetFormat {
    /// `seed,decision,obs_0..obs_61,label,continuation,keep_value,replan_value`, then
    /// `trk_0..trk_31` where the rows carry track features.
    Csv,
    /// Arrays `seed` (u64), `decision` (u32), `obs` (f32, N x 62), `label` and `continuation`
    /// (u8: 0 keep, 1 replan), `keep_value` and `replan_value` (f64), and `tracks` (f32, N x 32)
    /// where the rows carry track features.
    Npz,
}

impl DatasetFormat {
    /// The format of `path`.
    ///
    /// # Errors
    /// [`Error::UnknownFormat`] for any extension but `.csv` and `.npz`.
    pub fn of(path: &Path) -> Result<DatasetFormat, Error> {
        match path.extension().and_then(|e| e.to_str()) {
            Some("csv") => Ok(DatasetFormat::Csv),
            Some("npz") => Ok(DatasetFormat::Npz),
            _ => Err(Error::UnknownFormat {
                path: path.to_path_buf(),
                expected: "a .csv or .npz file",
            }),
        }
    }
}

/// Writes `rows` to `path` atomically in `format`.
///
/// # Errors
/// I/O errors naming the file.
pub fn write_dataset(
    path: &Path,
    format: DatasetFormat,
    rows: &[LabelledDecision],
) -> Result<(), Error> {
    let bytes = match format {
        DatasetFormat::Csv => csv_bytes(rows),
        DatasetFormat::Npz => npz_bytes(rows).map_err(|e| Error::Io {
            action: "write",
            path: path.to_path_buf(),
            source: e,
        })?,
    };
    write_atomic(path, &bytes)?;
    Ok(())
}

fn csv_bytes(rows: &[LabelledDecision]) -> Vec<u8> {
    let mut text = String::from("seed,decision");
    for k in 0..OBS_DIM {
        let _ = write!(text, ",obs_{k}");
    }
    text.push_str(",label,continuation,keep_value,replan_value");
    let n_tracks = rows.first().map_or(0, |r| r.tracks.len());
    for k in 0..n_tracks {
        let _ = write!(text, ",trk_{k}");
    }
    text.push('\n');
    for r in rows {
        let _ = write!(text, "{},{}", r.seed, r.decision);
        for x in &r.obs {
            // Shortest round-trip form: the f32 reads back exactly.
            let _ = write!(text, ",{x}");
        }
        let d = &r.decision_info;
        // The values too in shortest round-trip form (docs/metrics.md §2a): they read back
        // bit for bit, as the .npz's float64 arrays do.
        let _ = write!(
            text,
            ",{},{},{},{}",
            d.action.index(),
            d.continuation_action.index(),
            d.values[0].value,
            d.values[1].value
        );
        for x in &r.tracks {
            let _ = write!(text, ",{x}");
        }
        text.push('\n');
    }
    text.into_bytes()
}

/// One `.npy` file (format 1.0): magic, header length, the header dict padded with spaces to a
/// multiple of 64 bytes and ending in a newline, then the little-endian data.
pub(crate) fn npy(descr: &str, shape: &[usize], data: &[u8]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(usize::to_string).collect();
    let shape = match dims.as_slice() {
        [one] => format!("({one},)"),
        _ => format!("({})", dims.join(", ")),
    };
    let mut header = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    // 6 magic + 2 version + 2 length bytes precede the header.
    let unpadded = 10 + header.len() + 1;
    header.push_str(&" ".repeat(unpadded.next_multiple_of(64) - unpadded));
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + data.len());
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    // The header is far below 64 KiB.
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(data);
    out
}

fn npz_bytes(rows: &[LabelledDecision]) -> std::io::Result<Vec<u8>> {
    let n = rows.len();
    let le = |f: &dyn Fn(&LabelledDecision, &mut Vec<u8>)| {
        let mut v = Vec::new();
        for r in rows {
            f(r, &mut v);
        }
        v
    };
    let mut arrays: Vec<(&str, &str, Vec<usize>, Vec<u8>)> = vec![
        (
            "seed",
            "<u8",
            vec![n],
            le(&|r, v| v.extend(r.seed.to_le_bytes())),
        ),
        (
            "decision",
            "<u4",
            vec![n],
            le(&|r, v| v.extend(r.decision.to_le_bytes())),
        ),
        (
            "obs",
            "<f4",
            vec![n, OBS_DIM],
            le(&|r, v| r.obs.iter().for_each(|x| v.extend(x.to_le_bytes()))),
        ),
        (
            "label",
            "|u1",
            vec![n],
            le(&|r, v| v.push(r.decision_info.action.index() as u8)),
        ),
        (
            "continuation",
            "|u1",
            vec![n],
            le(&|r, v| v.push(r.decision_info.continuation_action.index() as u8)),
        ),
        (
            "keep_value",
            "<f8",
            vec![n],
            le(&|r, v| v.extend(r.decision_info.values[0].value.to_le_bytes())),
        ),
        (
            "replan_value",
            "<f8",
            vec![n],
            le(&|r, v| v.extend(r.decision_info.values[1].value.to_le_bytes())),
        ),
    ];
    let n_tracks = rows.first().map_or(0, |r| r.tracks.len());
    if n_tracks > 0 {
        arrays.push((
            "tracks",
            "<f4",
            vec![n, n_tracks],
            le(&|r, v| r.tracks.iter().for_each(|x| v.extend(x.to_le_bytes()))),
        ));
    }
    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    // Stored, with a fixed timestamp: the same rows give the same bytes.
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Stored)
        .last_modified_time(zip::DateTime::default());
    for (name, descr, shape, data) in &arrays {
        zip.start_file(format!("{name}.npy"), options)
            .map_err(std::io::Error::other)?;
        zip.write_all(&npy(descr, shape, data))?;
    }
    Ok(zip.finish().map_err(std::io::Error::other)?.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn npy_header_is_numpy_format_one() {
        let bytes = npy("<f4", &[2, 3], &[0u8; 24]);
        assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00");
        let len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        assert_eq!((10 + len) % 64, 0, "data starts on a 64-byte boundary");
        let header = std::str::from_utf8(&bytes[10..10 + len]).unwrap();
        assert!(header.starts_with("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }"));
        assert!(header.ends_with('\n'));
        assert_eq!(bytes.len(), 10 + len + 24);
        let one = npy("|u1", &[5], &[0u8; 5]);
        let len = u16::from_le_bytes([one[8], one[9]]) as usize;
        assert!(
            std::str::from_utf8(&one[10..10 + len])
                .unwrap()
                .contains("'shape': (5,)")
        );
    }

    fn value(v: f64) -> replan_pomdp::BranchValue {
        replan_pomdp::BranchValue {
            end: replan_pomdp::BranchEnd::Horizon,
            value: v,
            togo_m: 0.0,
            end_control_step: 0,
            end_decision: 0,
        }
    }

    /// A decision of seed 7 on a constant observation, labelled replan over keep.
    fn labelled(obs: f32, values: [f64; 2], tracks: Vec<f32>) -> LabelledDecision {
        use replan_pomdp::Action;
        LabelledDecision {
            seed: 7,
            decision: 2,
            obs: [obs; OBS_DIM],
            decision_info: super::super::oracle::OracleDecision {
                action: Action::Replan,
                continuation_action: Action::Keep,
                values: values.map(value),
            },
            tracks,
        }
    }

    #[test]
    fn csv_values_read_back_bit_for_bit() {
        let (keep, replan) = (0.1 + 0.2, 1.0 / 3.0 * 1e-7);
        let row = labelled(0.1, [keep, replan], Vec::new());
        let text = String::from_utf8(csv_bytes(&[row])).unwrap();
        let fields: Vec<&str> = text.lines().nth(1).unwrap().split(',').collect();
        let back: Vec<f64> = fields[fields.len() - 2..]
            .iter()
            .map(|f| f.parse().unwrap())
            .collect();
        assert_eq!(
            back[0].to_bits(),
            keep.to_bits(),
            "{}",
            fields[fields.len() - 2]
        );
        assert_eq!(
            back[1].to_bits(),
            replan.to_bits(),
            "{}",
            fields[fields.len() - 1]
        );
        assert_eq!(fields[2].parse::<f32>().unwrap(), 0.1f32);
    }

    #[test]
    fn track_features_become_columns_and_an_array() {
        let row = |tracks: Vec<f32>| labelled(0.5, [f64::NAN; 2], tracks);
        let with = [row(vec![1.0, -2.5, 0.125]), row(vec![0.0, 0.0, 3.0])];
        let text = String::from_utf8(csv_bytes(&with)).unwrap();
        let mut lines = text.lines();
        assert!(
            lines
                .next()
                .unwrap()
                .ends_with(",replan_value,trk_0,trk_1,trk_2")
        );
        assert!(
            lines.next().unwrap().ends_with(",NaN,NaN,1,-2.5,0.125"),
            "{text}"
        );
        let plain = String::from_utf8(csv_bytes(&[row(Vec::new())])).unwrap();
        assert!(!plain.contains("trk_"));
        let zip_names = |rows: &[LabelledDecision]| {
            let bytes = npz_bytes(rows).unwrap();
            let z = zip::ZipArchive::new(std::io::Cursor::new(bytes)).unwrap();
            z.file_names()
                .map(|n| n.unwrap().into_owned())
                .collect::<Vec<_>>()
        };
        assert!(zip_names(&with).contains(&"tracks.npy".to_owned()));
        assert!(!zip_names(&[row(Vec::new())]).contains(&"tracks.npy".to_owned()));
    }

    #[test]
    fn formats_are_told_by_extension() {
        assert_eq!(
            DatasetFormat::of(Path::new("d.csv")).unwrap(),
            DatasetFormat::Csv
        );
        assert_eq!(
            DatasetFormat::of(Path::new("a/d.npz")).unwrap(),
            DatasetFormat::Npz
        );
        let e = DatasetFormat::of(Path::new("d.parquet")).unwrap_err();
        assert!(
            e.to_string().contains("expected a .csv or .npz file"),
            "{e}"
        );
    }
}
