//! The footer under an episode figure: the caption, a legend of every element drawn, and a
//! scale bar in metres. The layout is computed once here, in pixels on a grid of character
//! cells, and both the SVG writer and the raster renderer draw from it, so the two formats
//! show the same caption, legend and scale.

use super::glyphs::{GLYPH_CAP, GLYPH_W};
use super::scene::{Rgb, palette};

/// How a legend swatch is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Swatch {
    /// A filled square.
    Square(Rgb),
    /// A filled disk.
    Disk(Rgb),
    /// A circle outline.
    Ring(Rgb),
    /// A horizontal line; `thick` like the trajectory and the final path.
    Line { colour: Rgb, thick: bool },
}

/// One legend entry: `data-kind` in the SVG, the swatch and the label.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Entry {
    pub(crate) kind: &'static str,
    pub(crate) swatch: Swatch,
    pub(crate) label: &'static str,
}

/// Every element class of the figure, in drawing order.
pub(crate) fn entries(show_band: bool) -> Vec<Entry> {
    let e = |kind, swatch, label| Entry {
        kind,
        swatch,
        label,
    };
    let mut v = vec![e("pillar", Swatch::Square(palette::PILLAR), "pillar")];
    if show_band {
        v.push(e(
            "inflation-band",
            Swatch::Square(palette::BAND),
            "inflation band",
        ));
    }
    v.extend([
        e(
            "static-obstacle",
            Swatch::Disk(palette::STATIC_OBSTACLE),
            "static obstacle",
        ),
        e(
            "moving-obstacle",
            Swatch::Ring(palette::MOVING_OBSTACLE),
            "moving obstacle (end) + track",
        ),
        e(
            "reference-path",
            Swatch::Line {
                colour: palette::PATH,
                thick: false,
            },
            "earlier reference paths",
        ),
        e(
            "final-path",
            Swatch::Line {
                colour: palette::PATH_CURRENT,
                thick: true,
            },
            "final reference path",
        ),
        e(
            "robot-trajectory",
            Swatch::Line {
                colour: palette::ROBOT,
                thick: true,
            },
            "robot",
        ),
        e("replan", Swatch::Disk(palette::REPLAN), "replan"),
        e(
            "failed-replan",
            Swatch::Ring(palette::REPLAN),
            "failed replan",
        ),
        e("start", Swatch::Square(palette::START), "start"),
        e("goal", Swatch::Disk(palette::GOAL), "goal"),
    ]);
    v
}

/// Text colour of the footer.
pub(crate) const TEXT: Rgb = (0, 0, 0);

/// Character-cell metrics: glyphs are 5 x 7 font pixels of `k` x `k` image pixels; a cell is
/// 6 font pixels wide and a line 12 high.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Metrics {
    pub(crate) k: usize,
}

impl Metrics {
    /// One font pixel per 300 image pixels of figure width, at least 1.
    pub(crate) fn for_width(width_px: f64) -> Self {
        Self {
            k: ((width_px / 300.0).floor() as usize).max(1),
        }
    }
    pub(crate) fn advance(&self) -> f64 {
        ((GLYPH_W + 1) * self.k) as f64
    }
    pub(crate) fn line(&self) -> f64 {
        (12 * self.k) as f64
    }
    /// Height of a capital letter, in pixels.
    pub(crate) fn cap(&self) -> f64 {
        (GLYPH_CAP * self.k) as f64
    }
    pub(crate) fn text_width(&self, s: &str) -> f64 {
        s.chars().count() as f64 * self.advance()
    }
}

/// A legend entry placed: the swatch box's top-left corner and size, the label's top-left.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Placed {
    pub(crate) entry: Entry,
    pub(crate) swatch_xy: (f64, f64),
    pub(crate) swatch_wh: (f64, f64),
    pub(crate) label_xy: (f64, f64),
}

/// The scale bar: a horizontal bar from `x0` to `x1` at `y` (its centre line), and its label.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ScaleBar {
    pub(crate) metres: f64,
    pub(crate) x0: f64,
    pub(crate) x1: f64,
    pub(crate) y: f64,
    pub(crate) thickness: f64,
    pub(crate) tick: f64,
    pub(crate) label: String,
    pub(crate) label_xy: (f64, f64),
}

/// The whole footer, in image pixels; its top edge is `top` (the map's height).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Footer {
    pub(crate) metrics: Metrics,
    pub(crate) height: f64,
    /// Caption lines with the top-left corner of each.
    pub(crate) caption: Vec<(String, (f64, f64))>,
    pub(crate) legend: Vec<Placed>,
    pub(crate) scale: ScaleBar,
}

/// The longest "nice" length (1, 2 or 5 times a power of ten metres) not above a quarter of
/// the map's width.
pub(crate) fn scale_bar_metres(map_width_m: f64) -> f64 {
    let target = (map_width_m / 4.0).max(1e-9);
    let mut best = 1e-3;
    let mut p = 1e-3;
    while p <= target {
        for m in [1.0, 2.0, 5.0] {
            if m * p <= target + 1e-12 {
                best = m * p;
            }
        }
        p *= 10.0;
    }
    best
}

/// Greedy word wrap of `text` into lines of at most `max_chars` characters (a longer word is
/// split).
fn wrap(text: &str, max_chars: usize) -> Vec<String> {
    let max_chars = max_chars.max(1);
    let mut lines = Vec::new();
    let mut cur = String::new();
    for word in text.split_whitespace() {
        let mut word: Vec<char> = word.chars().collect();
        while word.len() > max_chars {
            if !cur.is_empty() {
                lines.push(std::mem::take(&mut cur));
            }
            lines.push(word.drain(..max_chars).collect());
        }
        let word: String = word.into_iter().collect();
        let need = cur.chars().count() + usize::from(!cur.is_empty()) + word.chars().count();
        if need > max_chars && !cur.is_empty() {
            lines.push(std::mem::take(&mut cur));
        }
        if !cur.is_empty() {
            cur.push(' ');
        }
        cur.push_str(&word);
    }
    if !cur.is_empty() {
        lines.push(cur);
    }
    lines
}

/// Lays out the footer of a figure `width_px` wide whose map part is `top` pixels high, at
/// `px_per_m` pixels per metre.
pub(crate) fn footer(
    width_px: f64,
    top: f64,
    px_per_m: f64,
    caption: &str,
    show_band: bool,
) -> Footer {
    let m = Metrics::for_width(width_px);
    let (adv, line, cap) = (m.advance(), m.line(), m.cap());
    let pad = adv;
    let usable = (width_px - 2.0 * pad).max(adv);
    let mut y = top + pad;

    let mut caption_lines = Vec::new();
    for l in wrap(caption, (usable / adv).floor() as usize) {
        caption_lines.push((l, (pad, y)));
        y += line;
    }

    let swatch_w = 2.0 * adv;
    let gap = adv;
    let mut legend = Vec::new();
    let mut x = pad;
    for entry in entries(show_band) {
        let w = swatch_w + 0.5 * adv + m.text_width(entry.label);
        if x > pad && x + w > pad + usable {
            x = pad;
            y += line;
        }
        legend.push(Placed {
            entry,
            swatch_xy: (x, y),
            swatch_wh: (swatch_w, cap),
            label_xy: (x + swatch_w + 0.5 * adv, y),
        });
        x += w + gap;
    }
    y += line;

    let metres = scale_bar_metres(width_px / px_per_m);
    let thickness = m.k as f64 * 2.0;
    let bar_y = y + cap / 2.0;
    let x1 = pad + metres * px_per_m;
    let label = if metres >= 1.0 {
        format!("{metres:.0} m")
    } else {
        format!("{metres} m")
    };
    let scale = ScaleBar {
        metres,
        x0: pad,
        x1,
        y: bar_y,
        thickness,
        tick: cap,
        label_xy: (x1 + adv, y),
        label,
    };
    Footer {
        metrics: m,
        height: (y + cap + pad - top).ceil(),
        caption: caption_lines,
        legend,
        scale,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scale_bars_are_nice_lengths() {
        assert_eq!(scale_bar_metres(25.0), 5.0);
        assert_eq!(scale_bar_metres(18.0), 2.0);
        assert_eq!(scale_bar_metres(100.0), 20.0);
        assert_eq!(scale_bar_metres(4.0), 1.0);
        assert_eq!(scale_bar_metres(2.0), 0.5);
    }

    #[test]
    fn wrapping_keeps_words_and_splits_long_ones() {
        assert_eq!(wrap("a bb ccc", 4), vec!["a bb", "ccc"]);
        assert_eq!(wrap("abcdefgh", 3), vec!["abc", "def", "gh"]);
        assert!(wrap("", 10).is_empty());
    }

    #[test]
    fn footer_fits_the_width_and_lists_every_element() {
        let f = footer(800.0, 800.0, 32.0, "map 16, seed 8", true);
        assert_eq!(f.legend.len(), 11);
        assert_eq!(footer(800.0, 800.0, 32.0, "", false).legend.len(), 10);
        for p in &f.legend {
            let right = p.label_xy.0 + f.metrics.text_width(p.entry.label);
            assert!(right <= 800.0 - f.metrics.advance() + 1e-9, "{p:?}");
            assert!(p.swatch_xy.1 >= 800.0);
            assert!(p.swatch_xy.1 + f.metrics.cap() <= 800.0 + f.height);
        }
        assert_eq!(f.caption.len(), 1);
        assert_eq!(f.scale.metres, 5.0);
        assert_eq!(f.scale.x1 - f.scale.x0, 160.0);
        assert!(f.scale.y + f.scale.tick / 2.0 <= 800.0 + f.height);
        assert_eq!(f.scale.label, "5 m");
    }
}
