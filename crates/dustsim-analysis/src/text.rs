//! Text in pictures, from the font bundled with the crate (DejaVu Sans, `fonts/`, with its
//! licence), so that labels need no system fonts. The same font is registered with plotters for
//! the plots.

use std::sync::{Once, OnceLock};

use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};

use crate::raster::Image;

/// DejaVu Sans, the one typeface of every picture.
static FONT_BYTES: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");

/// The family name plotters knows the bundled font by.
pub(crate) const FAMILY: &str = "sans-serif";

fn font() -> &'static FontRef<'static> {
    static FONT: OnceLock<FontRef<'static>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(FONT_BYTES).expect("the bundled font parses"))
}

/// Registers the bundled font with plotters (once), under [`FAMILY`].
pub(crate) fn register_with_plotters() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let registered =
            plotters::style::register_font(FAMILY, plotters::style::FontStyle::Normal, FONT_BYTES);
        assert!(registered.is_ok(), "the bundled font parses");
    });
}

/// Width and height (ascent to descent) of `text` at `size` pixels per em, pixels.
pub(crate) fn text_size(text: &str, size: f32) -> (f32, f32) {
    let f = font().as_scaled(PxScale::from(size));
    let mut width = 0.0;
    let mut prev = None;
    for c in text.chars() {
        let id = f.glyph_id(c);
        if let Some(p) = prev {
            width += f.kern(p, id);
        }
        width += f.h_advance(id);
        prev = Some(id);
    }
    (width, f.ascent() - f.descent())
}

/// Where the anchor point is on the text's box: fractions of its width (0 left, 1 right) and of
/// its height (0 top, 1 bottom), before any rotation.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Anchor(pub f32, pub f32);

impl Anchor {
    pub const LEFT_TOP: Anchor = Anchor(0.0, 0.0);
    pub const LEFT_MIDDLE: Anchor = Anchor(0.0, 0.5);
    pub const CENTRE_BOTTOM: Anchor = Anchor(0.5, 1.0);
    pub const RIGHT_MIDDLE: Anchor = Anchor(1.0, 0.5);
}

/// Draws `text` at `size` pixels per em in `colour` with its `anchor` at (`x`, `y`); `upright`
/// turns it a quarter counter-clockwise (reading upwards; the anchor is then taken on the turned
/// box, fractions of its width and height as seen).
pub(crate) fn draw_text(
    image: &mut Image,
    text: &str,
    size: f32,
    (x, y): (f32, f32),
    anchor: Anchor,
    colour: [u8; 3],
    upright: bool,
) {
    let f = font().as_scaled(PxScale::from(size));
    let (w, h) = text_size(text, size);
    let (mw, mh) = (w.ceil() as usize + 2, h.ceil() as usize + 2);
    let mut mask = vec![0f32; mw * mh];
    let mut caret = 1.0;
    let mut prev = None;
    for c in text.chars() {
        let id = f.glyph_id(c);
        if let Some(p) = prev {
            caret += f.kern(p, id);
        }
        let glyph = id.with_scale_and_position(PxScale::from(size), point(caret, 1.0 + f.ascent()));
        if let Some(outline) = font().outline_glyph(glyph) {
            let b = outline.px_bounds();
            outline.draw(|gx, gy, coverage| {
                let mx = b.min.x as i64 + gx as i64;
                let my = b.min.y as i64 + gy as i64;
                if mx >= 0 && my >= 0 && (mx as usize) < mw && (my as usize) < mh {
                    let m = &mut mask[my as usize * mw + mx as usize];
                    *m = (*m + coverage).min(1.0);
                }
            });
        }
        caret += f.h_advance(id);
        prev = Some(id);
    }
    // The box as seen, and where its top left corner goes.
    let (bw, bh) = if upright { (mh, mw) } else { (mw, mh) };
    let left = (x - anchor.0 * bw as f32).round() as i64;
    let top = (y - anchor.1 * bh as f32).round() as i64;
    for my in 0..mh {
        for mx in 0..mw {
            let a = mask[my * mw + mx];
            if a > 0.0 {
                let (px, py) = if upright {
                    (my as i64, (mw - 1 - mx) as i64)
                } else {
                    (mx as i64, my as i64)
                };
                image.blend_pixel(left + px, top + py, colour, a);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::raster::WHITE;

    #[test]
    fn the_bundled_font_draws_text_where_asked() {
        let mut image = Image::new(200, 60, WHITE);
        draw_text(
            &mut image,
            "t = 1.25 s",
            20.0,
            (10.0, 10.0),
            Anchor::LEFT_TOP,
            [0, 0, 0],
            false,
        );
        let (w, h) = text_size("t = 1.25 s", 20.0);
        assert!(w > 60.0 && w < 140.0 && h > 18.0 && h < 30.0, "{w} x {h}");
        let mut inked = 0;
        for y in 0..60 {
            for x in 0..200 {
                if image.pixel(x, y) != WHITE {
                    inked += 1;
                    assert!((9..=13 + w as u32).contains(&x) && (9..=12 + h as u32).contains(&y));
                }
            }
        }
        assert!(inked > 100, "{inked} pixels of text");
    }
}
