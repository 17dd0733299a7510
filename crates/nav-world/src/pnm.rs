//! A small PGM reader (P2 plain and P5 binary, 8- and 16-bit, comments) and a P5 writer.
//!
//! Written here rather than taken from `image` so that plain P2 files, 16-bit samples and every
//! malformed input come back as one precise message instead of a panic or a lossy conversion.

/// A decoded grey image, rows top first.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Pgm {
    pub width: usize,
    pub height: usize,
    pub maxval: u16,
    /// Row-major samples, row 0 = the top of the image.
    pub samples: Vec<u16>,
}

struct Header<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl Header<'_> {
    /// Skips whitespace and `#` comments (to the end of the line).
    fn skip_space(&mut self) {
        while let Some(&b) = self.bytes.get(self.pos) {
            if b == b'#' {
                while self
                    .bytes
                    .get(self.pos)
                    .is_some_and(|&b| b != b'\n' && b != b'\r')
                {
                    self.pos += 1;
                }
            } else if b.is_ascii_whitespace() {
                self.pos += 1;
            } else {
                break;
            }
        }
    }

    fn number(&mut self, what: &str) -> Result<u64, String> {
        self.skip_space();
        let start = self.pos;
        while self.bytes.get(self.pos).is_some_and(u8::is_ascii_digit) {
            self.pos += 1;
        }
        if start == self.pos {
            return Err(if self.pos >= self.bytes.len() {
                format!("truncated PGM: missing {what}")
            } else {
                format!("bad PGM: expected a number for {what}")
            });
        }
        std::str::from_utf8(&self.bytes[start..self.pos])
            .ok()
            .and_then(|s| s.parse::<u64>().ok())
            .ok_or_else(|| format!("bad PGM: {what} too large"))
    }
}

/// Whether `bytes` start like a PGM (P2 or P5).
pub(crate) fn is_pgm(bytes: &[u8]) -> bool {
    bytes.starts_with(b"P2") || bytes.starts_with(b"P5")
}

/// Decodes a P2 or P5 PGM. Errors are one line without the file name.
pub(crate) fn decode_pgm(bytes: &[u8]) -> Result<Pgm, String> {
    if !is_pgm(bytes) {
        return Err("not a PGM (P2 or P5)".into());
    }
    let plain = bytes[1] == b'2';
    let mut h = Header { bytes, pos: 2 };
    if !h
        .bytes
        .get(2)
        .is_some_and(|b| b.is_ascii_whitespace() || *b == b'#')
    {
        return Err("bad PGM: no separator after the magic number".into());
    }
    let width = h.number("width")?;
    let height = h.number("height")?;
    let maxval = h.number("maxval")?;
    if width == 0 || height == 0 {
        return Err(format!("bad PGM: empty image {width} x {height}"));
    }
    if maxval == 0 || maxval > 65_535 {
        return Err(format!("bad PGM: maxval {maxval} outside 1..=65535"));
    }
    let n = width
        .checked_mul(height)
        .filter(|&n| n <= (1 << 31))
        .ok_or("bad PGM: image too large")? as usize;
    let mut samples = Vec::new();
    if plain {
        samples.reserve(n.min(bytes.len()));
        for _ in 0..n {
            let v = h.number("a pixel value")?;
            if v > maxval {
                return Err(format!("bad PGM: pixel value {v} above maxval {maxval}"));
            }
            samples.push(v as u16);
        }
    } else {
        // Exactly one whitespace byte separates the header from the raster.
        if !h.bytes.get(h.pos).is_some_and(u8::is_ascii_whitespace) {
            return Err("truncated PGM: no raster after the header".into());
        }
        let raster = &bytes[h.pos + 1..];
        let wide = maxval > 255;
        let need = if wide { 2 * n } else { n };
        if raster.len() < need {
            return Err(format!(
                "truncated PGM: {} raster bytes, {need} expected",
                raster.len()
            ));
        }
        samples = if wide {
            raster[..need]
                .chunks_exact(2)
                .map(|b| u16::from_be_bytes([b[0], b[1]]))
                .collect()
        } else {
            raster[..n].iter().map(|&b| b as u16).collect()
        };
        if let Some(v) = samples.iter().find(|&&v| v as u64 > maxval) {
            return Err(format!("bad PGM: pixel value {v} above maxval {maxval}"));
        }
    }
    Ok(Pgm {
        width: width as usize,
        height: height as usize,
        maxval: maxval as u16,
        samples,
    })
}

/// Encodes an 8-bit P5 PGM (rows top first).
pub(crate) fn encode_p5(width: usize, height: usize, samples: &[u8]) -> Vec<u8> {
    let mut out = format!("P5\n{width} {height}\n255\n").into_bytes();
    out.extend_from_slice(samples);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_and_binary_with_comments() {
        let p2 = b"P2\n# made by hand\n3 2 # size\n255\n0 128 255\n# mid\n1 2 3\n";
        let img = decode_pgm(p2).unwrap();
        assert_eq!((img.width, img.height, img.maxval), (3, 2, 255));
        assert_eq!(img.samples, vec![0, 128, 255, 1, 2, 3]);
        let mut p5 = b"P5 #c\n2 1\n65535\n".to_vec();
        p5.extend_from_slice(&[0x12, 0x34, 0xff, 0xff]);
        assert_eq!(decode_pgm(&p5).unwrap().samples, vec![0x1234, 0xffff]);
        let enc = encode_p5(2, 2, &[0, 205, 254, 7]);
        assert_eq!(decode_pgm(&enc).unwrap().samples, vec![0, 205, 254, 7]);
    }

    #[test]
    fn malformed_inputs_are_errors() {
        for bad in [
            &b"P5\n2 2\n255\n\x00\x00\x00"[..],
            b"P5\n2 2\n255",
            b"P5\n2\n",
            b"P2\n2 2\n255\n1 2 3",
            b"P2\n2 1\n10\n1 11\n",
            b"P2\n0 1\n10\n",
            b"P5\n1 1\n70000\n\x00",
            b"P5\n99999999999 99999999999\n255\n",
            b"P2\n2 1\n255\n1 x\n",
            b"P6\n1 1\n255\n\x00\x00\x00",
            b"P",
            b"",
        ] {
            assert!(
                decode_pgm(bad).is_err(),
                "{:?}",
                String::from_utf8_lossy(bad)
            );
        }
    }
}
