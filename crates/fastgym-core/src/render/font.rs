//! A small bitmap font, drawn by hand for fastgym: 5 x 7 pixel glyphs for the digits,
//! the capital letters (lower case is drawn as upper case) and `space - : . / ( ) + ?`.
//! Any other character is drawn as `?`. As in many small fonts, `0` and `O` look alike.
//!
//! Text is drawn at an integer scale (each font pixel becomes a `scale` x `scale` block),
//! with one blank font column between glyphs.

use super::canvas::{Canvas, Rgb};

/// Width of a glyph, in font pixels.
pub const GLYPH_WIDTH: usize = 5;
/// Height of a glyph, in font pixels.
pub const GLYPH_HEIGHT: usize = 7;
/// Blank font columns between two glyphs.
pub const GLYPH_GAP: usize = 1;

/// One glyph: seven rows, top first; in each row bit 4 is the leftmost pixel.
type Glyph = [u8; GLYPH_HEIGHT];

const DIGITS: [Glyph; 10] = [
    [0b01110, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110], // 0
    [0b00100, 0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110], // 1
    [0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0b01000, 0b11111], // 2
    [0b11110, 0b00001, 0b00001, 0b01110, 0b00001, 0b00001, 0b11110], // 3
    [0b00010, 0b00110, 0b01010, 0b10010, 0b11111, 0b00010, 0b00010], // 4
    [0b11111, 0b10000, 0b11110, 0b00001, 0b00001, 0b10001, 0b01110], // 5
    [0b00110, 0b01000, 0b10000, 0b11110, 0b10001, 0b10001, 0b01110], // 6
    [0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b01000, 0b01000], // 7
    [0b01110, 0b10001, 0b10001, 0b01110, 0b10001, 0b10001, 0b01110], // 8
    [0b01110, 0b10001, 0b10001, 0b01111, 0b00001, 0b00010, 0b01100], // 9
];

const LETTERS: [Glyph; 26] = [
    [0b01110, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001], // A
    [0b11110, 0b10001, 0b10001, 0b11110, 0b10001, 0b10001, 0b11110], // B
    [0b01110, 0b10001, 0b10000, 0b10000, 0b10000, 0b10001, 0b01110], // C
    [0b11110, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b11110], // D
    [0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b11111], // E
    [0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b10000], // F
    [0b01110, 0b10001, 0b10000, 0b10111, 0b10001, 0b10001, 0b01111], // G
    [0b10001, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001], // H
    [0b01110, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110], // I
    [0b00111, 0b00010, 0b00010, 0b00010, 0b00010, 0b10010, 0b01100], // J
    [0b10001, 0b10010, 0b10100, 0b11000, 0b10100, 0b10010, 0b10001], // K
    [0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b11111], // L
    [0b10001, 0b11011, 0b10101, 0b10101, 0b10001, 0b10001, 0b10001], // M
    [0b10001, 0b10001, 0b11001, 0b10101, 0b10011, 0b10001, 0b10001], // N
    [0b01110, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110], // O
    [0b11110, 0b10001, 0b10001, 0b11110, 0b10000, 0b10000, 0b10000], // P
    [0b01110, 0b10001, 0b10001, 0b10001, 0b10101, 0b10010, 0b01101], // Q
    [0b11110, 0b10001, 0b10001, 0b11110, 0b10100, 0b10010, 0b10001], // R
    [0b01111, 0b10000, 0b10000, 0b01110, 0b00001, 0b00001, 0b11110], // S
    [0b11111, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100], // T
    [0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110], // U
    [0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01010, 0b00100], // V
    [0b10001, 0b10001, 0b10001, 0b10101, 0b10101, 0b10101, 0b01010], // W
    [0b10001, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001, 0b10001], // X
    [0b10001, 0b10001, 0b01010, 0b00100, 0b00100, 0b00100, 0b00100], // Y
    [0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b11111], // Z
];

const SPACE: Glyph = [0; GLYPH_HEIGHT];
const MINUS: Glyph = [0, 0, 0, 0b01110, 0, 0, 0];
const PLUS: Glyph = [0, 0b00100, 0b00100, 0b11111, 0b00100, 0b00100, 0];
const COLON: Glyph = [0, 0b01100, 0b01100, 0, 0b01100, 0b01100, 0];
const PERIOD: Glyph = [0, 0, 0, 0, 0, 0b01100, 0b01100];
const SLASH: Glyph = [0b00001, 0b00010, 0b00010, 0b00100, 0b01000, 0b01000, 0b10000];
const LEFT_PAREN: Glyph = [0b00010, 0b00100, 0b01000, 0b01000, 0b01000, 0b00100, 0b00010];
const RIGHT_PAREN: Glyph = [0b01000, 0b00100, 0b00010, 0b00010, 0b00010, 0b00100, 0b01000];
const QUESTION: Glyph = [0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0, 0b00100];

/// The glyph drawn for `c`.
fn glyph(c: char) -> &'static Glyph {
    match c.to_ascii_uppercase() {
        d @ '0'..='9' => &DIGITS[d as usize - '0' as usize],
        l @ 'A'..='Z' => &LETTERS[l as usize - 'A' as usize],
        ' ' => &SPACE,
        '-' => &MINUS,
        '+' => &PLUS,
        ':' => &COLON,
        '.' => &PERIOD,
        '/' => &SLASH,
        '(' => &LEFT_PAREN,
        ')' => &RIGHT_PAREN,
        _ => &QUESTION,
    }
}

/// Whether the font has a glyph of its own for `c` (rather than drawing it as `?`).
pub fn has_glyph(c: char) -> bool {
    c == '?' || !std::ptr::eq(glyph(c), &QUESTION)
}

/// Width in pixels of `text` drawn at `scale`: glyphs and the gaps between them, none after
/// the last.
pub fn text_width(text: &str, scale: usize) -> usize {
    let n = text.chars().count();
    if n == 0 {
        return 0;
    }
    (n * GLYPH_WIDTH + (n - 1) * GLYPH_GAP).saturating_mul(scale)
}

/// Height in pixels of a line of text drawn at `scale`.
pub fn text_height(scale: usize) -> usize {
    GLYPH_HEIGHT.saturating_mul(scale)
}

/// The `x` at which `text` drawn at `scale` is centred in a span of `width` pixels starting
/// at 0 (negative when the text is wider than the span).
pub fn centred_x(text: &str, scale: usize, width: usize) -> i64 {
    (width as i64 - text_width(text, scale) as i64) / 2
}

/// Width in pixels of `text` drawn bold (see [`draw_text_bold`]).
pub fn bold_text_width(text: &str, scale: usize, weight: usize) -> usize {
    match text_width(text, scale) {
        0 => 0,
        w => w.saturating_add(weight),
    }
}

/// Draws `text` with its top-left corner at `(x, y)`, each font pixel a `scale` x `scale`
/// block of `color`. Returns the width drawn, as [`text_width`].
pub fn draw_text(canvas: &mut Canvas, x: i64, y: i64, text: &str, scale: usize, color: Rgb) -> usize {
    draw(canvas, x, y, text, scale, 0, color, false)
}

/// [`draw_text`] with every stroke made `weight` pixels wider to the right (keep it below
/// `scale` so the gaps between glyphs stay open). Returns the width drawn, as
/// [`bold_text_width`].
pub fn draw_text_bold(
    canvas: &mut Canvas,
    x: i64,
    y: i64,
    text: &str,
    scale: usize,
    weight: usize,
    color: Rgb,
) -> usize {
    draw(canvas, x, y, text, scale, weight, color, false)
}

/// Draws `text` turned half a turn (upside down and right to left), filling the same box as
/// [`draw_text`] at `(x, y)` would: how a card's bottom corner repeats its top one.
pub fn draw_text_turned(canvas: &mut Canvas, x: i64, y: i64, text: &str, scale: usize, color: Rgb) -> usize {
    draw(canvas, x, y, text, scale, 0, color, true)
}

#[allow(clippy::too_many_arguments)]
fn draw(
    canvas: &mut Canvas,
    x: i64,
    y: i64,
    text: &str,
    scale: usize,
    weight: usize,
    color: Rgb,
    turned: bool,
) -> usize {
    let width = bold_text_width(text, scale, weight);
    let s = scale.min(i32::MAX as usize) as i64;
    let block_width = s.saturating_add(weight.min(i32::MAX as usize) as i64);
    let advance = ((GLYPH_WIDTH + GLYPH_GAP) as i64).saturating_mul(s);
    let n = text.chars().count() as i64;
    for (k, c) in text.chars().enumerate() {
        let g = glyph(c);
        // A turned string runs right to left, each glyph rotated about its own centre.
        let slot = if turned { n - 1 - k as i64 } else { k as i64 };
        let gx = x.saturating_add(slot.saturating_mul(advance));
        for (row, bits) in g.iter().enumerate() {
            for col in 0..GLYPH_WIDTH {
                if bits >> (GLYPH_WIDTH - 1 - col) & 1 == 0 {
                    continue;
                }
                let (cx, cy) = if turned { (GLYPH_WIDTH - 1 - col, GLYPH_HEIGHT - 1 - row) } else { (col, row) };
                let px = gx.saturating_add((cx as i64).saturating_mul(s));
                let py = y.saturating_add((cy as i64).saturating_mul(s));
                canvas.fill_rect(px, py, block_width, s, color);
            }
        }
    }
    width
}

#[cfg(test)]
mod tests {
    use super::*;

    const INK: Rgb = Rgb(1, 2, 3);

    fn ink_box(c: &Canvas) -> Option<(usize, usize, usize, usize)> {
        let mut b: Option<(usize, usize, usize, usize)> = None;
        for y in 0..c.height {
            for x in 0..c.width {
                if c.pixel(x, y) == Some(INK) {
                    b = Some(match b {
                        None => (x, y, x, y),
                        Some((x0, y0, x1, y1)) => (x0.min(x), y0.min(y), x1.max(x), y1.max(y)),
                    });
                }
            }
        }
        b
    }

    #[test]
    fn every_promised_character_has_its_own_glyph() {
        let chars = ('0'..='9').chain('A'..='Z').chain(" -:./()+?".chars());
        let mut seen = std::collections::HashSet::new();
        for c in chars {
            assert!(has_glyph(c), "{c:?}");
            assert!(c == 'O' || seen.insert(*glyph(c)), "{c:?} looks like another character");
            assert!(glyph(c).iter().all(|row| row >> GLYPH_WIDTH == 0));
        }
        assert!(!has_glyph('#'));
        assert_eq!(glyph('k'), glyph('K'));
    }

    #[test]
    fn width_counts_glyphs_and_gaps() {
        assert_eq!(text_width("", 3), 0);
        assert_eq!(text_width("A", 1), 5);
        assert_eq!(text_width("AB", 1), 11);
        assert_eq!(text_width("DEALER", 3), 3 * (6 * 5 + 5));
        assert_eq!(text_height(4), 28);
        assert_eq!(centred_x("AB", 1, 21), 5);
    }

    #[test]
    fn drawn_text_fills_its_measured_box() {
        for (text, scale) in [("HELLO", 1), ("H7", 3), ("USABLE ACE", 2)] {
            let mut c = Canvas::new(200, 40);
            let w = draw_text(&mut c, 4, 6, text, scale, INK);
            assert_eq!(w, text_width(text, scale));
            let (x0, y0, x1, y1) = ink_box(&c).unwrap();
            assert_eq!((x0, y0), (4, 6), "{text}");
            assert_eq!(x1 + 1 - x0, w, "{text}");
            assert_eq!(y1 + 1 - y0, text_height(scale), "{text}");
        }
    }

    #[test]
    fn bold_text_widens_strokes_to_the_right() {
        let mut plain = Canvas::new(40, 20);
        draw_text(&mut plain, 2, 2, "HM", 2, INK);
        let mut bold = Canvas::new(40, 20);
        let w = draw_text_bold(&mut bold, 2, 2, "HM", 2, 1, INK);
        assert_eq!(w, bold_text_width("HM", 2, 1));
        assert_eq!(w, text_width("HM", 2) + 1);
        let (x0, _, x1, _) = ink_box(&bold).unwrap();
        assert_eq!((x0, x1 + 1 - x0), (2, w));
        for y in 0..20 {
            for x in 0..39 {
                if plain.pixel(x, y) == Some(INK) {
                    assert_eq!(bold.pixel(x, y), Some(INK));
                    assert_eq!(bold.pixel(x + 1, y), Some(INK));
                }
            }
        }
    }

    #[test]
    fn scale_turns_pixels_into_blocks() {
        let mut one = Canvas::new(5, 7);
        draw_text(&mut one, 0, 0, "7", 1, INK);
        let mut three = Canvas::new(15, 21);
        draw_text(&mut three, 0, 0, "7", 3, INK);
        for y in 0..21 {
            for x in 0..15 {
                assert_eq!(three.pixel(x, y), one.pixel(x / 3, y / 3));
            }
        }
    }

    #[test]
    fn turned_text_is_rotated_half_a_turn() {
        let (text, scale) = ("A7Q", 2);
        let (w, h) = (text_width(text, scale), text_height(scale));
        let mut up = Canvas::new(w, h);
        draw_text(&mut up, 0, 0, text, scale, INK);
        let mut turned = Canvas::new(w, h);
        draw_text_turned(&mut turned, 0, 0, text, scale, INK);
        for y in 0..h {
            for x in 0..w {
                assert_eq!(turned.pixel(x, y), up.pixel(w - 1 - x, h - 1 - y));
            }
        }
    }

    #[test]
    fn text_off_canvas_is_clipped() {
        let mut c = Canvas::new(10, 10);
        draw_text(&mut c, -7, -3, "WW", 2, INK);
        draw_text(&mut c, i64::MAX - 3, i64::MIN, "WW", usize::MAX, INK);
        draw_text_bold(&mut c, i64::MIN, i64::MAX, "WW", usize::MAX, usize::MAX, INK);
        draw_text_turned(&mut c, i64::MIN, 5, "?", usize::MAX, INK);
        assert!(ink_box(&c).is_some());
    }
}
