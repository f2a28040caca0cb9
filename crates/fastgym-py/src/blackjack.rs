//! `BlackjackCore`: one game of Blackjack for `fastgym.envs.blackjack.BlackjackEnv`.

use crate::action;
use crate::errors::ResetNeeded;
use crate::rng::{from_state, to_state, RngState};
use crate::slot::RngSlot;
use fastgym_core::envs::blackjack::{start_hand, Blackjack, Hand, StartError, State, FACES, N_ACTIONS, SUITS};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

#[pyclass(module = "fastgym._core", name = "BlackjackCore")]
pub struct PyBlackjack {
    pub game: Blackjack,
    state: Option<State>,
    done: bool,
    pub slot: RngSlot,
}

/// The pickled form: rules, both hands, picture, episode flag, generator state.
type Saved = (bool, bool, Option<(Vec<u8>, Vec<u8>, u8, u8)>, bool, Option<RngState>);

fn obs<'py>(py: Python<'py>, s: &State) -> PyResult<Bound<'py, PyTuple>> {
    let (sum, dealer, usable) = s.obs();
    PyTuple::new(py, [sum as i64, dealer as i64, i64::from(usable)])
}

impl PyBlackjack {
    pub fn rng_state_now(&mut self, py: Python<'_>) -> PyResult<Option<RngState>> {
        Ok(self.slot.current(py)?.as_ref().map(to_state))
    }
}

#[pymethods]
impl PyBlackjack {
    #[new]
    #[pyo3(signature = (natural=false, sab=false))]
    fn new(natural: bool, sab: bool) -> Self {
        PyBlackjack { game: Blackjack::new(natural, sab), state: None, done: false, slot: RngSlot::default() }
    }

    fn __getnewargs__(&self) -> (bool, bool) {
        (self.game.rules.natural, self.game.rules.sab)
    }

    fn __getstate__(&mut self, py: Python<'_>) -> PyResult<Saved> {
        let hands = self.state.map(|s| (s.player.cards().to_vec(), s.dealer.cards().to_vec(), s.suit, s.face));
        Ok((self.game.rules.natural, self.game.rules.sab, hands, self.done, self.rng_state_now(py)?))
    }

    fn __setstate__(&mut self, saved: Saved) -> PyResult<()> {
        let (natural, sab, hands, done, rng) = saved;
        self.game = Blackjack::new(natural, sab);
        self.state = match hands {
            Some((p, d, suit, face)) => {
                if d.is_empty() || p.is_empty() || suit as usize >= SUITS.len() || face as usize >= FACES.len() {
                    return Err(PyValueError::new_err("corrupt Blackjack state"));
                }
                Some(State { player: Hand::from_cards(&p), dealer: Hand::from_cards(&d), suit, face })
            }
            None => None,
        };
        self.done = done;
        self.slot = RngSlot { rng: rng.map(from_state), linked: None };
        Ok(())
    }

    #[getter]
    fn natural(&self) -> bool {
        self.game.rules.natural
    }

    #[getter]
    fn sab(&self) -> bool {
        self.game.rules.sab
    }

    /// Deals a new game and returns its observation. Seeds from OS entropy if never seeded.
    fn reset<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        if self.slot.rng.is_none() {
            self.slot.seed_from_entropy()?;
        }
        let s = self.slot.draw(py, |rng| self.game.reset(rng))?;
        self.state = Some(s);
        self.done = false;
        obs(py, &s)
    }

    /// Deals a game that starts at `(player_sum, dealer_card, usable_ace)`, as
    /// `BlackjackEnv.reset(options={"state": ...})` documents: the player's cards from
    /// `start_hand`, the dealer's face-up card as given; draws the hidden card, the suit and
    /// (for a ten) the picture. `ValueError`, drawing nothing, for a state no game starts at.
    fn reset_to<'py>(
        &mut self,
        py: Python<'py>,
        player_sum: i64,
        dealer_card: i64,
        usable_ace: bool,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let state = (player_sum, dealer_card, i64::from(usable_ace));
        let refuse = |e: StartError| PyValueError::new_err(format!("cannot start Blackjack at {state:?}: {e}"));
        // A value beyond a byte is refused as the byte nearest it (0 or 255) would be.
        let byte = |v: i64| u8::try_from(v).unwrap_or(if v < 0 { 0 } else { u8::MAX });
        let (sum, dealer) = (byte(player_sum), byte(dealer_card));
        if !(1..=10).contains(&dealer) {
            return Err(refuse(StartError::DealerCard(dealer)));
        }
        let player = start_hand(sum, usable_ace).map_err(refuse)?;
        if self.slot.rng.is_none() {
            self.slot.seed_from_entropy()?;
        }
        let s = self.slot.draw(py, |rng| self.game.deal_from(player, dealer, rng))?;
        self.state = Some(s);
        self.done = false;
        obs(py, &s)
    }

    /// `(obs, reward, terminated, truncated, info)` after `action` (0 stick, 1 hit).
    pub(crate) fn step<'py>(&mut self, py: Python<'py>, action: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyTuple>> {
        let a = action::discrete(action, N_ACTIONS)?;
        let Some(s) = self.state else {
            return Err(ResetNeeded::new_err("cannot call step() before reset()"));
        };
        if self.done {
            return Err(ResetNeeded::new_err("the episode has ended (terminated is True); call reset() before step()"));
        }
        let t = self.slot.draw(py, |rng| self.game.step(&s, a, rng))?;
        self.state = Some(t.state);
        self.done = t.terminated;
        (obs(py, &t.state)?, t.reward, t.terminated, false, PyDict::new(py)).into_pyobject(py)
    }

    /// The current observation, or None before the first reset.
    fn obs<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyTuple>>> {
        self.state.map(|s| obs(py, &s)).transpose()
    }

    /// `(player cards, dealer cards, face-up card name)`, e.g. `([10, 6], [13, 7], "KS")`
    /// with cards as values 1..=10; None before the first reset.
    fn hands(&self) -> Option<(Vec<i64>, Vec<i64>, String)> {
        let ints = |h: &Hand| h.cards().iter().map(|&c| i64::from(c)).collect();
        self.state.map(|s| (ints(&s.player), ints(&s.dealer), s.dealer_card_name()))
    }

    #[getter]
    fn done(&self) -> bool {
        self.done
    }
}

crate::rng_slot_methods!(PyBlackjack);
