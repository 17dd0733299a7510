//! The one font of the training curves, read at run time from a standard system location (no
//! font is compiled in). Without one the curves are drawn without text.

use std::sync::OnceLock;

/// Where common systems keep a plain sans-serif TrueType font, tried in order.
pub const FONT_CANDIDATES: [&str; 6] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/System/Library/Fonts/Supplemental/Arial.ttf",
    "C:\\Windows\\Fonts\\arial.ttf",
];

/// The family name the charts ask plotters for.
pub(crate) const FAMILY: &str = "sans-serif";

/// Registers the first readable font of [`FONT_CANDIDATES`] with plotters (once per process)
/// and returns its path, or `None` when there is none (figures then carry no text).
pub fn chart_font() -> Option<&'static str> {
    static FONT: OnceLock<Option<&'static str>> = OnceLock::new();
    *FONT.get_or_init(|| {
        FONT_CANDIDATES.iter().copied().find(|path| {
            let Ok(bytes) = std::fs::read(path) else {
                return false;
            };
            // plotters keeps fonts for the life of the process; one small leak per process.
            let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
            plotters::style::register_font(FAMILY, plotters::style::FontStyle::Normal, bytes)
                .is_ok()
        })
    })
}
