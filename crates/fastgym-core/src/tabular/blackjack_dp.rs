//! Exact dynamic programming for Blackjack (filled in below).
