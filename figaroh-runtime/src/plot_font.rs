//! The plots' one font, embedded: DejaVu Sans (a subset, `assets/README.md`),
//! registered with plotters' pure-Rust `ab_glyph` text backend as `sans-serif`, so that
//! drawing text needs no fontconfig, freetype or installed font.

use plotters::coord::Shift;
use plotters::prelude::{BitMapBackend, DrawingArea, IntoDrawingArea};
use plotters::style::{register_font, FontStyle};
use std::path::Path;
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

/// Draws with `draw` on an RGB canvas of `size` pixels and writes it to `path` as PNG.
pub(crate) fn write_png(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), String>,
) -> Result<(), String> {
    let mut rgb = vec![255u8; size.0 as usize * size.1 as usize * 3];
    {
        let area = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        draw(&area)?;
        area.present().map_err(|e| e.to_string())?;
    }
    let file = std::fs::File::create(path).map_err(|e| format!("cannot create: {e}"))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), size.0, size.1);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut w = enc.write_header().map_err(|e| e.to_string())?;
    w.write_image_data(&rgb).map_err(|e| e.to_string())?;
    w.finish().map_err(|e| e.to_string())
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

    #[test]
    fn a_png_is_written() {
        use plotters::prelude::*;
        let p = std::env::temp_dir().join(format!("figaroh-png-{}.png", std::process::id()));
        super::write_png(&p, (40, 30), |a| {
            a.fill(&RED).map_err(|e| e.to_string())?;
            Ok(())
        })
        .unwrap();
        let bytes = std::fs::read(&p).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        let dec = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut r = dec.read_info().unwrap();
        let mut buf = vec![0; r.output_buffer_size()];
        let info = r.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (40, 30));
        assert_eq!(&buf[..3], &[255, 0, 0], "the drawing is in the file");
        std::fs::remove_file(&p).ok();
    }
}
