//! Blackjack-v1's picture: the dealer's face-up card and face-down card, the dealer's card
//! value, the player's sum and whether the player holds a usable ace, on green felt.
//!
//! The layout follows Gymnasium 1.4's `draw_table` (screen size, felt colour and where each
//! element sits); the drawing itself (font, cards, suits, card back) is fastgym's own.

use super::canvas::{circle_outline, Canvas, Edges, Point, Rgb};
use super::font::{bold_text_width, draw_text, draw_text_bold, draw_text_turned, text_height, text_width};

/// Width of the picture, in pixels.
pub const SCREEN_WIDTH: usize = 384;
/// Height of the picture, in pixels.
pub const SCREEN_HEIGHT: usize = 376;
/// The table's felt.
pub const FELT_COLOR: Rgb = Rgb(196, 216, 158);
/// Top-left corner of the "DEALER:" label.
pub const DEALER_LABEL_POS: (i64, i64) = (40, 32);
/// Top-left corner of the dealer's face-up card.
pub const DEALER_CARD_POS: (i64, i64) = (96, 72);
/// Top-left corner of the dealer's face-down card.
pub const HIDDEN_CARD_POS: (i64, i64) = (208, 72);
/// Top-left corner of the "PLAYER" label.
pub const PLAYER_LABEL_POS: (i64, i64) = (40, 208);
/// Top of the player's sum, drawn in big digits centred across the table.
pub const PLAYER_SUM_TOP: i64 = 248;
/// Top of the "USABLE ACE" label, centred across the table.
pub const USABLE_ACE_TOP: i64 = 328;
/// Size of a card, in pixels (Gymnasium's card pictures are this size).
pub const CARD_WIDTH: f64 = 80.0;
pub const CARD_HEIGHT: f64 = 112.0;

/// Font scale of the labels and of the dealer's card value (21 pixels tall), and how many
/// pixels bolder than one font pixel their strokes are.
const LABEL_SCALE: usize = 3;
const LABEL_WEIGHT: usize = 1;
/// Font scale and boldness of the player's sum (56 pixels tall).
const SUM_SCALE: usize = 8;
const SUM_WEIGHT: usize = 4;
/// Gap between the dealer label and the dealer's card value.
const LABEL_VALUE_GAP: i64 = 12;
/// Font scale of a card's corner rank (14 pixels tall).
const CORNER_SCALE: usize = 2;
/// Inset of a card's corner rank from the card's edges.
const CORNER_INSET: f64 = 6.0;
/// Width of a card's corner suit symbol, and its gap below the rank.
const CORNER_SUIT_SIZE: f64 = 10.0;
const CORNER_SUIT_GAP: f64 = 4.0;
/// Width of the suit symbol in the middle of a card: an ace's is bigger.
const PIP_SIZE: f64 = 34.0;
const ACE_PIP_SIZE: f64 = 46.0;
/// Corner radius of a card, and the width of its border.
const CARD_RADIUS: f64 = 7.0;
const CARD_BORDER: f64 = 2.0;
/// How far a card's shadow falls to the right and down.
const SHADOW_OFFSET: f64 = 3.0;
/// Inset of the patterned panel on the back of a card, its corner radius, and the
/// spacing and width of the diagonal lattice on it.
const BACK_INSET: f64 = 6.0;
const BACK_RADIUS: f64 = 4.0;
const LATTICE_SPACING: i64 = 10;
const LATTICE_WIDTH: i64 = 2;
/// Inset of the frame drawn inside a picture card (J, Q, K), from the card's edges.
const FACE_FRAME_INSET: (f64, f64) = (20.0, 22.0);

const INK: Rgb = Rgb(40, 44, 56);
const CARD_FACE: Rgb = Rgb::WHITE;
const CARD_EDGE: Rgb = Rgb(118, 124, 136);
const SHADOW: Rgb = Rgb(160, 180, 126);
const RED_SUIT: Rgb = Rgb(204, 36, 48);
const BLACK_SUIT: Rgb = Rgb(32, 34, 44);
const BACK_BASE: Rgb = Rgb(192, 74, 76);
const BACK_LATTICE: Rgb = Rgb(236, 156, 150);

/// A card's suit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Suit {
    Clubs,
    Diamonds,
    Hearts,
    Spades,
}

impl Suit {
    /// The suit Gymnasium names with `letter` (C, D, H or S).
    pub fn from_letter(letter: char) -> Option<Suit> {
        match letter {
            'C' => Some(Suit::Clubs),
            'D' => Some(Suit::Diamonds),
            'H' => Some(Suit::Hearts),
            'S' => Some(Suit::Spades),
            _ => None,
        }
    }

    pub fn letter(self) -> char {
        match self {
            Suit::Clubs => 'C',
            Suit::Diamonds => 'D',
            Suit::Hearts => 'H',
            Suit::Spades => 'S',
        }
    }

    /// Hearts and diamonds are red, clubs and spades black.
    pub fn is_red(self) -> bool {
        matches!(self, Suit::Diamonds | Suit::Hearts)
    }

    fn color(self) -> Rgb {
        if self.is_red() {
            RED_SUIT
        } else {
            BLACK_SUIT
        }
    }
}

/// A card's rank, as Gymnasium names the dealer's face-up card: a card worth ten is always
/// shown as a picture card, never as a 10.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Rank {
    Ace,
    /// 2 to 9.
    Number(u8),
    Jack,
    Queen,
    King,
}

impl Rank {
    /// The rank Gymnasium names with `letter` (A, 2 to 9, J, Q or K).
    pub fn from_letter(letter: char) -> Option<Rank> {
        match letter {
            'A' => Some(Rank::Ace),
            '2'..='9' => Some(Rank::Number(letter as u8 - b'0')),
            'J' => Some(Rank::Jack),
            'Q' => Some(Rank::Queen),
            'K' => Some(Rank::King),
            _ => None,
        }
    }

    pub fn letter(self) -> char {
        match self {
            Rank::Ace => 'A',
            Rank::Number(n) => (b'0' + n.clamp(2, 9)) as char,
            Rank::Jack => 'J',
            Rank::Queen => 'Q',
            Rank::King => 'K',
        }
    }

    fn is_picture(self) -> bool {
        matches!(self, Rank::Jack | Rank::Queen | Rank::King)
    }
}

/// A playing card.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Card {
    pub rank: Rank,
    pub suit: Suit,
}

/// A card name that is not a rank (A, 2-9, J, Q, K) followed by a suit (C, D, H, S).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CardNameError {
    /// The name that was given.
    pub name: String,
}

impl std::fmt::Display for CardNameError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "expected a card name: a rank (A, 2-9, J, Q or K) followed by a suit (C, D, H or S), e.g. \"KS\"; got {:?}",
            self.name
        )
    }
}

impl std::error::Error for CardNameError {}

impl Card {
    /// Reads a card named as Gymnasium names the dealer's face-up card
    /// (`dealer_top_card_value_str + dealer_top_card_suit`): "KS", "7H", "AD".
    pub fn parse(name: &str) -> Result<Card, CardNameError> {
        let mut chars = name.chars();
        let card = match (chars.next(), chars.next(), chars.next()) {
            (Some(r), Some(s), None) => Rank::from_letter(r).zip(Suit::from_letter(s)),
            _ => None,
        };
        card.map(|(rank, suit)| Card { rank, suit }).ok_or_else(|| CardNameError { name: name.to_string() })
    }

    /// The card's name, e.g. "KS".
    pub fn name(self) -> String {
        format!("{}{}", self.rank.letter(), self.suit.letter())
    }
}

impl std::str::FromStr for Card {
    type Err = CardNameError;
    fn from_str(s: &str) -> Result<Card, CardNameError> {
        Card::parse(s)
    }
}

/// Blackjack's picture for an observation (`player_sum`, `dealer_value`, `usable_ace`) and
/// the dealer's face-up card named as Gymnasium names it ("KS", "7H", "AD"): a
/// [`SCREEN_WIDTH`] x [`SCREEN_HEIGHT`] canvas. A name that is not a card (see
/// [`Card::parse`]) shows that card face down; callers that want an error check the
/// name with [`Card::parse`] and use [`blackjack_frame_for_card`].
pub fn blackjack_frame(player_sum: u8, dealer_value: u8, usable_ace: bool, dealer_card: &str) -> Canvas {
    draw_table(player_sum, dealer_value, usable_ace, Card::parse(dealer_card).ok())
}

/// [`blackjack_frame`] for a card already read.
pub fn blackjack_frame_for_card(player_sum: u8, dealer_value: u8, usable_ace: bool, dealer_card: Card) -> Canvas {
    draw_table(player_sum, dealer_value, usable_ace, Some(dealer_card))
}

fn draw_table(player_sum: u8, dealer_value: u8, usable_ace: bool, face_up: Option<Card>) -> Canvas {
    let mut canvas = Canvas::filled(SCREEN_WIDTH, SCREEN_HEIGHT, FELT_COLOR);

    let (x, y) = DEALER_LABEL_POS;
    let label_width = label(&mut canvas, x, y, "DEALER:") as i64;
    label(&mut canvas, x + label_width + LABEL_VALUE_GAP, y, &dealer_value.to_string());

    let (cx, cy) = (DEALER_CARD_POS.0 as f64, DEALER_CARD_POS.1 as f64);
    match face_up {
        Some(card) => draw_card_face(&mut canvas, cx, cy, card),
        None => draw_card_back(&mut canvas, cx, cy),
    }
    draw_card_back(&mut canvas, HIDDEN_CARD_POS.0 as f64, HIDDEN_CARD_POS.1 as f64);

    let (x, y) = PLAYER_LABEL_POS;
    label(&mut canvas, x, y, "PLAYER");
    let sum = player_sum.to_string();
    let sum_x = centred_x(bold_text_width(&sum, SUM_SCALE, SUM_WEIGHT));
    draw_text_bold(&mut canvas, sum_x, PLAYER_SUM_TOP, &sum, SUM_SCALE, SUM_WEIGHT, INK);

    if usable_ace {
        let text = "USABLE ACE";
        label(&mut canvas, centred_x(bold_text_width(text, LABEL_SCALE, LABEL_WEIGHT)), USABLE_ACE_TOP, text);
    }
    canvas
}

fn label(canvas: &mut Canvas, x: i64, y: i64, text: &str) -> usize {
    draw_text_bold(canvas, x, y, text, LABEL_SCALE, LABEL_WEIGHT, INK)
}

/// The `x` that centres something `width` pixels wide across the table.
fn centred_x(width: usize) -> i64 {
    (SCREEN_WIDTH as i64 - width as i64) / 2
}

/// A card's shadow, its border and its white face, with the top-left corner at `(x, y)`.
fn draw_blank_card(canvas: &mut Canvas, x: f64, y: f64) {
    let (w, h) = (CARD_WIDTH, CARD_HEIGHT);
    canvas.fill_rounded_rect(x + SHADOW_OFFSET, y + SHADOW_OFFSET, w, h, CARD_RADIUS, SHADOW, Edges::Smooth);
    canvas.fill_rounded_rect(x, y, w, h, CARD_RADIUS, CARD_EDGE, Edges::Smooth);
    let b = CARD_BORDER;
    canvas.fill_rounded_rect(x + b, y + b, w - 2.0 * b, h - 2.0 * b, CARD_RADIUS - b, CARD_FACE, Edges::Smooth);
}

fn draw_card_face(canvas: &mut Canvas, x: f64, y: f64, card: Card) {
    draw_blank_card(canvas, x, y);
    let color = card.suit.color();
    let rank = card.rank.letter().to_string();
    let (rank_w, rank_h) = (text_width(&rank, CORNER_SCALE) as f64, text_height(CORNER_SCALE) as f64);

    // The top-left index: rank, and a small suit below it; the bottom-right one turned.
    let (ix, iy) = (x + CORNER_INSET, y + CORNER_INSET);
    draw_text(canvas, ix as i64, iy as i64, &rank, CORNER_SCALE, color);
    let suit_cx = ix + rank_w / 2.0;
    let suit_cy = iy + rank_h + CORNER_SUIT_GAP + CORNER_SUIT_SIZE / 2.0;
    draw_suit(canvas, card.suit, suit_cx, suit_cy, CORNER_SUIT_SIZE, color, false);
    let (jx, jy) = (x + CARD_WIDTH - CORNER_INSET - rank_w, y + CARD_HEIGHT - CORNER_INSET - rank_h);
    draw_text_turned(canvas, jx as i64, jy as i64, &rank, CORNER_SCALE, color);
    draw_suit(
        canvas,
        card.suit,
        2.0 * x + CARD_WIDTH - suit_cx,
        2.0 * y + CARD_HEIGHT - suit_cy,
        CORNER_SUIT_SIZE,
        color,
        true,
    );

    let (mx, my) = (x + CARD_WIDTH / 2.0, y + CARD_HEIGHT / 2.0);
    if card.rank.is_picture() {
        // A picture card: a frame round the middle, with the letter above and below the pip.
        let (fx, fy) = FACE_FRAME_INSET;
        let frame = [(fx, fy), (CARD_WIDTH - fx, fy), (CARD_WIDTH - fx, CARD_HEIGHT - fy), (fx, CARD_HEIGHT - fy)];
        let frame: Vec<Point> = frame.iter().map(|&(px, py)| (x + px, y + py)).collect();
        let mut closed = frame.clone();
        closed.push(frame[0]);
        closed.push(frame[1]);
        canvas.polyline(&closed, 2.0, color, Edges::Smooth);
    }
    let size = if card.rank == Rank::Ace { ACE_PIP_SIZE } else { PIP_SIZE };
    draw_suit(canvas, card.suit, mx, my, size, color, false);
}

fn draw_card_back(canvas: &mut Canvas, x: f64, y: f64) {
    draw_blank_card(canvas, x, y);
    let i = BACK_INSET;
    let (pw, ph) = (CARD_WIDTH - 2.0 * i, CARD_HEIGHT - 2.0 * i);
    canvas.fill_rounded_rect(x + i, y + i, pw, ph, BACK_RADIUS, BACK_BASE, Edges::Smooth);
    // A diagonal lattice over the panel, kept clear of its rounded corners by a margin.
    let m = 3.0;
    let (x0, y0) = ((x + i + m) as i64, (y + i + m) as i64);
    let (x1, y1) = ((x + i + pw - m) as i64, (y + i + ph - m) as i64);
    for py in y0..y1 {
        for px in x0..x1 {
            let (u, v) = (px - x0, py - y0);
            let on = (u + v).rem_euclid(LATTICE_SPACING) < LATTICE_WIDTH
                || (u - v).rem_euclid(LATTICE_SPACING) < LATTICE_WIDTH;
            if on {
                canvas.set_pixel(px, py, BACK_LATTICE);
            }
        }
    }
    // A thin light frame round the lattice.
    let f = |px: f64, py: f64| (x + px, y + py);
    let (a, b) = (i + m - 0.5, i + m - 0.5);
    let frame = [
        f(a, b),
        f(CARD_WIDTH - a, b),
        f(CARD_WIDTH - a, CARD_HEIGHT - b),
        f(a, CARD_HEIGHT - b),
        f(a, b),
        f(CARD_WIDTH - a, b),
    ];
    canvas.polyline(&frame, 1.0, BACK_LATTICE, Edges::Smooth);
}

/// Draws a suit symbol about `(cx, cy)`, `size` pixels wide (and about as tall), upside down
/// when `turned`.
fn draw_suit(canvas: &mut Canvas, suit: Suit, cx: f64, cy: f64, size: f64, color: Rgb, turned: bool) {
    let parts = suit_outline(suit);
    let flip = if turned { -1.0 } else { 1.0 };
    let placed: Vec<Vec<Point>> =
        parts.iter().map(|p| p.iter().map(|&(u, v)| (cx + flip * u * size, cy + flip * v * size)).collect()).collect();
    let refs: Vec<&[Point]> = placed.iter().map(|p| p.as_slice()).collect();
    canvas.fill_union(&refs, color, Edges::Smooth);
}

/// The outline of a suit symbol as contours to fill together, in units of the symbol's
/// width, centred on the origin, y down.
fn suit_outline(suit: Suit) -> Vec<Vec<Point>> {
    match suit {
        Suit::Hearts => vec![heart(0.0, 0.0, 1.0, false)],
        Suit::Spades => {
            let body = heart(0.0, -0.08, 0.94, true);
            let stem = vec![(-0.05, 0.1), (0.05, 0.1), (0.12, 0.44), (0.2, 0.5), (-0.2, 0.5), (-0.12, 0.44)];
            vec![body, stem]
        }
        Suit::Clubs => {
            let r = 0.235;
            let stem = vec![(-0.05, 0.0), (0.05, 0.0), (0.12, 0.44), (0.2, 0.5), (-0.2, 0.5), (-0.12, 0.44)];
            vec![
                circle_outline(0.0, -0.25, r),
                circle_outline(-0.265, 0.12, r),
                circle_outline(0.265, 0.12, r),
                circle_outline(0.0, 0.05, 0.14),
                stem,
            ]
        }
        Suit::Diamonds => vec![diamond(0.4, 0.55)],
    }
}

/// A heart `width` wide with its middle at `(cx, cy)`; pointing up when `inverted`
/// (the body of a spade). Traced from the curve x = 16 sin^3 t,
/// y = 13 cos t - 5 cos 2t - 2 cos 3t - cos 4t.
fn heart(cx: f64, cy: f64, width: f64, inverted: bool) -> Vec<Point> {
    const STEPS: usize = 96;
    // The curve spans x in [-16, 16] and y in [-17, 12]: its middle is at y = -2.5.
    let k = width / 32.0;
    let flip = if inverted { -1.0 } else { 1.0 };
    (0..STEPS)
        .map(|i| {
            let t = std::f64::consts::TAU * i as f64 / STEPS as f64;
            let x = 16.0 * t.sin().powi(3);
            let y = 13.0 * t.cos() - 5.0 * (2.0 * t).cos() - 2.0 * (3.0 * t).cos() - (4.0 * t).cos();
            (cx + k * x, cy + flip * k * (-y - 2.5))
        })
        .collect()
}

/// A diamond with half-width `hw` and half-height `hh`, its sides curving slightly inwards.
fn diamond(hw: f64, hh: f64) -> Vec<Point> {
    const STEPS: usize = 12;
    const PULL: f64 = 0.82;
    let corners = [(0.0, -hh), (hw, 0.0), (0.0, hh), (-hw, 0.0)];
    let mut out = Vec::with_capacity(4 * STEPS);
    for k in 0..4 {
        let (a, b) = (corners[k], corners[(k + 1) % 4]);
        // A quadratic Bezier from a to b pulled towards the centre.
        let c = ((a.0 + b.0) / 2.0 * PULL, (a.1 + b.1) / 2.0 * PULL);
        for s in 0..STEPS {
            let t = s as f64 / STEPS as f64;
            let (p, q, r) = ((1.0 - t) * (1.0 - t), 2.0 * t * (1.0 - t), t * t);
            out.push((p * a.0 + q * c.0 + r * b.0, p * a.1 + q * c.1 + r * b.1));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const SUITS: [char; 4] = ['C', 'D', 'H', 'S'];
    const RANKS: [char; 12] = ['A', '2', '3', '4', '5', '6', '7', '8', '9', 'J', 'Q', 'K'];

    fn share(c: &Canvas, x0: usize, y0: usize, w: usize, h: usize, pred: impl Fn(Rgb) -> bool) -> f64 {
        let mut hits = 0;
        for y in y0..y0 + h {
            for x in x0..x0 + w {
                hits += pred(c.pixel(x, y).unwrap()) as usize;
            }
        }
        hits as f64 / (w * h) as f64
    }

    fn whole(c: &Canvas, pred: impl Fn(Rgb) -> bool) -> f64 {
        share(c, 0, 0, c.width, c.height, pred)
    }

    fn is_red(p: Rgb) -> bool {
        p.0 > 150 && p.1 < 90 && p.2 < 100
    }

    fn is_white(p: Rgb) -> bool {
        p.0 >= 235 && p.1 >= 235 && p.2 >= 235
    }

    fn face_card_region(c: &Canvas, pred: impl Fn(Rgb) -> bool) -> f64 {
        let (x, y) = DEALER_CARD_POS;
        share(c, x as usize, y as usize, CARD_WIDTH as usize, CARD_HEIGHT as usize, pred)
    }

    fn diff_box(a: &Canvas, b: &Canvas) -> Option<(usize, usize, usize, usize)> {
        let mut out: Option<(usize, usize, usize, usize)> = None;
        for y in 0..a.height {
            for x in 0..a.width {
                if a.pixel(x, y) != b.pixel(x, y) {
                    out = Some(match out {
                        None => (x, y, x, y),
                        Some((x0, y0, x1, y1)) => (x0.min(x), y0.min(y), x1.max(x), y1.max(y)),
                    });
                }
            }
        }
        out
    }

    #[test]
    fn card_names_parse_as_gymnasium_writes_them() {
        for r in RANKS {
            for s in SUITS {
                let name = format!("{r}{s}");
                let card = Card::parse(&name).unwrap();
                assert_eq!(card.name(), name);
                assert_eq!(card.suit.is_red(), s == 'D' || s == 'H');
            }
        }
        for bad in ["", "K", "KSS", "10H", "TH", "1S", "0C", "KX", "ks", "SK", "K ", "\u{212a}S"] {
            let err = Card::parse(bad).unwrap_err();
            assert_eq!(err.name, bad);
            assert!(err.to_string().contains(&format!("{bad:?}")));
        }
        assert_eq!("7H".parse::<Card>().unwrap(), Card { rank: Rank::Number(7), suit: Suit::Hearts });
    }

    #[test]
    fn frame_is_the_screen_size_and_mostly_felt() {
        let c = blackjack_frame(15, 10, true, "KS");
        assert_eq!((c.width, c.height, c.pixels.len()), (384, 376, 384 * 376 * 3));
        let felt = whole(&c, |p| p == FELT_COLOR);
        assert!(felt > 0.7, "{felt}");
        // The corners of the table are felt.
        for (x, y) in [(0, 0), (383, 0), (0, 375), (383, 375)] {
            assert_eq!(c.pixel(x, y), Some(FELT_COLOR));
        }
    }

    #[test]
    fn card_face_is_mostly_white_and_the_back_is_not() {
        for name in ["KS", "7H", "AD", "2C"] {
            let c = blackjack_frame(12, 3, false, name);
            let white = face_card_region(&c, is_white);
            assert!(white > 0.7, "{name}: {white}");
            let (x, y) = HIDDEN_CARD_POS;
            let back = share(&c, x as usize, y as usize, CARD_WIDTH as usize, CARD_HEIGHT as usize, is_white);
            assert!(back < 0.3, "{name}: {back}");
        }
    }

    #[test]
    fn red_suits_are_red_and_black_suits_are_not() {
        for r in RANKS {
            for s in SUITS {
                let c = blackjack_frame(20, 10, false, &format!("{r}{s}"));
                let red = face_card_region(&c, is_red);
                if s == 'H' || s == 'D' {
                    assert!(red > 0.05, "{r}{s}: {red}");
                } else {
                    assert_eq!(red, 0.0, "{r}{s}");
                }
            }
        }
    }

    #[test]
    fn suits_are_different_shapes() {
        let frames: Vec<Canvas> = SUITS.iter().map(|s| blackjack_frame(20, 10, false, &format!("A{s}"))).collect();
        let ink = |c: &Canvas| face_card_region(c, |p| !is_white(p));
        for i in 0..4 {
            for j in i + 1..4 {
                assert_ne!(frames[i], frames[j]);
            }
            // Each big symbol takes a fair part of the card.
            assert!(ink(&frames[i]) > 0.12, "{}: {}", SUITS[i], ink(&frames[i]));
        }
    }

    #[test]
    fn usable_ace_label_changes_only_its_line() {
        let without = blackjack_frame(17, 6, false, "6D");
        let with = blackjack_frame(17, 6, true, "6D");
        let (x0, y0, x1, y1) = diff_box(&without, &with).expect("the label shows");
        assert!(y0 >= USABLE_ACE_TOP as usize && y1 < USABLE_ACE_TOP as usize + text_height(LABEL_SCALE), "{y0}..{y1}");
        // Centred.
        assert!((x0 as i64 + x1 as i64 + 1 - SCREEN_WIDTH as i64).abs() <= 1, "{x0}..{x1}");
        assert_eq!(blackjack_frame(17, 6, false, "6D"), without);
    }

    #[test]
    fn sums_and_dealer_values_change_their_own_regions() {
        let base = blackjack_frame(14, 4, false, "4C");
        for sum in [4u8, 9, 13, 21, 31] {
            let other = blackjack_frame(sum, 4, false, "4C");
            let (_, y0, _, y1) = diff_box(&base, &other).expect("different sums differ");
            assert!(y0 >= PLAYER_SUM_TOP as usize && y1 < PLAYER_SUM_TOP as usize + text_height(SUM_SCALE));
        }
        let other = blackjack_frame(14, 10, false, "4C");
        let (x0, y0, _, y1) = diff_box(&base, &other).expect("different dealer values differ");
        assert!(x0 > DEALER_LABEL_POS.0 as usize + bold_text_width("DEALER:", LABEL_SCALE, LABEL_WEIGHT));
        assert!(y0 >= DEALER_LABEL_POS.1 as usize && y1 < DEALER_CARD_POS.1 as usize);
    }

    #[test]
    fn the_face_up_card_is_drawn_where_gymnasium_puts_it() {
        let c = blackjack_frame(14, 4, false, "QH");
        let (x, y) = DEALER_CARD_POS;
        // The border starts on the card's first row and column, and the felt just outside it.
        assert_eq!(c.pixel(x as usize + 40, y as usize), Some(CARD_EDGE));
        assert_eq!(c.pixel(x as usize, y as usize + 56), Some(CARD_EDGE));
        assert_eq!(c.pixel(x as usize + 40, y as usize - 1), Some(FELT_COLOR));
        assert_eq!(c.pixel(x as usize - 1, y as usize + 56), Some(FELT_COLOR));
    }

    #[test]
    fn any_input_draws_without_panicking() {
        for sum in [0u8, 1, 99, 100, 255] {
            for value in [0u8, 1, 10, 255] {
                let c = blackjack_frame(sum, value, sum % 2 == 0, "AS");
                assert_eq!(c.pixels.len(), SCREEN_WIDTH * SCREEN_HEIGHT * 3);
            }
        }
        // A name that is not a card shows the card face down.
        let bad = blackjack_frame(12, 3, false, "??");
        assert!(face_card_region(&bad, is_white) < 0.3);
    }
}
