//! Blackjack-v1's picture: the dealer's face-up card and face-down card, the dealer's card
//! value, the player's sum and whether the player holds a usable ace, on green felt,
//! pixel for pixel as Gymnasium 1.4's `draw_table` draws it with Gymnasium's own pictures
//! (`gymnasium/envs/toy_text/img/blackjack/`: the cards, their back, the labels and the
//! digits; no text is rendered with a font), each blitted where Gymnasium blits it.

use super::canvas::{Canvas, Rgb};
use super::sprite::{asset, blit, missing_picture_frame, SpriteError};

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
/// The art's pixel, in screen pixels: centred things sit on multiples of it.
const ART_PIXEL: i64 = 4;
/// Gaps after the dealer label, between small digits and between big digits.
const LABEL_DIGIT_GAP: i64 = 12;
const SMALL_DIGIT_GAP: i64 = 4;
const BIG_DIGIT_GAP: i64 = 12;
const IMG: &str = "envs/toy_text/img/blackjack/";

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
/// name with [`Card::parse`] and use [`blackjack_frame_for_card`]. If Gymnasium's
/// pictures cannot be read the frame is plain magenta; see [`try_blackjack_frame`].
pub fn blackjack_frame(player_sum: u8, dealer_value: u8, usable_ace: bool, dealer_card: &str) -> Canvas {
    draw_table(player_sum, dealer_value, usable_ace, Card::parse(dealer_card).ok())
        .unwrap_or_else(|_| missing_picture_frame(SCREEN_WIDTH, SCREEN_HEIGHT))
}

/// [`blackjack_frame`] for a card already read.
pub fn blackjack_frame_for_card(player_sum: u8, dealer_value: u8, usable_ace: bool, dealer_card: Card) -> Canvas {
    try_blackjack_frame(player_sum, dealer_value, usable_ace, dealer_card)
        .unwrap_or_else(|_| missing_picture_frame(SCREEN_WIDTH, SCREEN_HEIGHT))
}

/// [`blackjack_frame_for_card`], or why Gymnasium's pictures could not be had.
pub fn try_blackjack_frame(
    player_sum: u8,
    dealer_value: u8,
    usable_ace: bool,
    dealer_card: Card,
) -> Result<Canvas, SpriteError> {
    draw_table(player_sum, dealer_value, usable_ace, Some(dealer_card))
}

/// `(SCREEN_SIZE[0] - width) // 2 // ART_PIXEL * ART_PIXEL`.
fn centred_x(width: i64) -> i64 {
    (SCREEN_WIDTH as i64 - width).div_euclid(2).div_euclid(ART_PIXEL) * ART_PIXEL
}

fn draw_table(
    player_sum: u8,
    dealer_value: u8,
    usable_ace: bool,
    face_up: Option<Card>,
) -> Result<Canvas, SpriteError> {
    let load = |name: &str| asset(&format!("{IMG}{name}.png"));
    let mut canvas = Canvas::filled(SCREEN_WIDTH, SCREEN_HEIGHT, FELT_COLOR);
    let digits = |canvas: &mut Canvas, number: u8, size: &str, gap: i64, (mut x, y): (i64, i64)| {
        for d in number.to_string().chars() {
            let img = load(&format!("digit_{size}_{d}"))?;
            blit(canvas, &img, x, y);
            x += img.width as i64 + gap;
        }
        Ok::<(), SpriteError>(())
    };

    let dealer_label = load("label_dealer")?;
    blit(&mut canvas, &dealer_label, DEALER_LABEL_POS.0, DEALER_LABEL_POS.1);
    let at = (DEALER_LABEL_POS.0 + dealer_label.width as i64 + LABEL_DIGIT_GAP, DEALER_LABEL_POS.1);
    digits(&mut canvas, dealer_value, "small", SMALL_DIGIT_GAP, at)?;
    let card = match face_up {
        Some(card) => load(&format!("card_{}", card.name()))?,
        None => load("card_back")?,
    };
    blit(&mut canvas, &card, DEALER_CARD_POS.0, DEALER_CARD_POS.1);
    blit(&mut canvas, &*load("card_back")?, HIDDEN_CARD_POS.0, HIDDEN_CARD_POS.1);

    blit(&mut canvas, &*load("label_player")?, PLAYER_LABEL_POS.0, PLAYER_LABEL_POS.1);
    let n = player_sum.to_string().len() as i64;
    let digit_width = load("digit_big_0")?.width as i64;
    let sum_width = n * digit_width + (n - 1) * BIG_DIGIT_GAP;
    digits(&mut canvas, player_sum, "big", BIG_DIGIT_GAP, (centred_x(sum_width), PLAYER_SUM_TOP))?;

    if usable_ace {
        let ace = load("label_usable_ace")?;
        blit(&mut canvas, &ace, centred_x(ace.width as i64), USABLE_ACE_TOP);
    }
    Ok(canvas)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::sprite::use_installed_gymnasium;

    const SUITS: [char; 4] = ['C', 'D', 'H', 'S'];
    const RANKS: [char; 12] = ['A', '2', '3', '4', '5', '6', '7', '8', '9', 'J', 'Q', 'K'];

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
    fn frame_is_the_screen_size_felt_round_the_edges_and_state_dependent() {
        if !use_installed_gymnasium() {
            return;
        }
        let c = blackjack_frame(15, 10, true, "KS");
        assert_eq!((c.width, c.height, c.pixels.len()), (384, 376, 384 * 376 * 3));
        for (x, y) in [(0, 0), (383, 0), (0, 375), (383, 375)] {
            assert_eq!(c.pixel(x, y), Some(FELT_COLOR));
        }
        let a = blackjack_frame(14, 4, false, "4C");
        assert_eq!(a, blackjack_frame(14, 4, false, "4C"));
        for other in [(15, 4, false, "4C"), (14, 5, false, "4C"), (14, 4, true, "4C"), (14, 4, false, "4S")] {
            assert_ne!(a, blackjack_frame(other.0, other.1, other.2, other.3), "{other:?}");
        }
    }

    #[test]
    fn any_input_draws_without_panicking() {
        for sum in [0u8, 1, 99, 100, 255] {
            for value in [0u8, 1, 10, 255] {
                let c = blackjack_frame(sum, value, sum % 2 == 0, "AS");
                assert_eq!(c.pixels.len(), SCREEN_WIDTH * SCREEN_HEIGHT * 3);
            }
        }
        let c = blackjack_frame(12, 3, false, "??");
        assert_eq!(c.pixels.len(), SCREEN_WIDTH * SCREEN_HEIGHT * 3);
    }
}
