//! The plots' one font, embedded: DejaVu Sans (a subset, `assets/README.md`),
//! registered with plotters' pure-Rust `ab_glyph` text backend as `sans-serif`, so that
//! drawing text needs no fontconfig, freetype or installed font.

use plotters::style::{register_font, FontStyle};
use std::sync::Once;

/// The font file (60 KB).
const DEJAVU_SANS: &[u8] = include_bytes!("../assets/DejaVuSans-subset.ttf");

/// Registers the font once per process (before the first plot).
pub(crate) fn register() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The embedded file is a valid font: `the_embedded_font_loads` checks it.
        if register_font("sans-serif", FontStyle::Normal, DEJAVU_SANS).is_err() {
            unreachable!("the embedded font is a valid OpenType file");
        }
    });
}

#[cfg(test)]
mod tests {
    use plotters::style::{FontDesc, FontFamily, FontStyle};

    #[test]
    fn the_embedded_font_loads_and_measures_text() {
        super::register();
        let f = FontDesc::new(FontFamily::SansSerif, 20.0, FontStyle::Normal);
        let (w, h) = f.box_size("N·m σ%").expect("text is measured");
        assert!(w > 40 && h > 10, "{w} x {h}");
    }
}
