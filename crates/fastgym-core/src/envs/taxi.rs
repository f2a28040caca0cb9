//! Taxi-v4, as Gymnasium 1.4 plays it (Dietterich, 2000): drive to the passenger, pick them
//! up, drive to their destination, drop them off.
//!
//! The 5x5 grid has four pads, Red, Green, Yellow and Blue, and walls that block moves east
//! or west. A state numbers the taxi's row and column, where the passenger is (a pad, or in
//! the taxi) and their destination: `((row * 5 + col) * 5 + passenger) * 4 + destination`,
//! 500 states in all.
//!
//! The dynamics are Gymnasium's transition table `P` (built here by [`Taxi::transitions`]):
//! every step draws one `random()` to pick an entry of `P[s][a]` with Gymnasium's
//! `categorical_sample`, and a fickle passenger may then draw a new destination with
//! `choice` of the three others. A reset draws the start state from the initial
//! distribution (one `random()`) and, with a fickle passenger, one more `random()` to decide
//! whether this passenger will change their mind.

use super::describe::{Described, Field, Value};
use super::{Env, Outcome, Transition};
use crate::error::{Error, Result};
use crate::render::taxi::{taxi_ansi, taxi_frame, Heading};
use crate::render::Canvas;
use crate::rng::Generator;
use crate::tabular::dp::{Entry, ModelError, TabularModel};
use std::sync::Arc;

/// The map Gymnasium draws and reads the walls from: `|` is a wall, `:` an opening.
pub const MAP: [&str; 7] =
    ["+---------+", "|R: | : :G|", "| : | : : |", "| : : : : |", "| | : | : |", "|Y| : |B: |", "+---------+"];
pub const N_ROWS: usize = 5;
pub const N_COLS: usize = 5;
pub const MAX_ROW: usize = N_ROWS - 1;
pub const MAX_COL: usize = N_COLS - 1;
/// The pads, `(row, col)`, in Gymnasium's order: Red, Green, Yellow, Blue.
pub const LOCS: [(usize, usize); 4] = [(0, 0), (0, 4), (4, 0), (4, 3)];
pub const N_LOCS: usize = LOCS.len();
/// The pads' letters on the map, in the order of [`LOCS`].
pub const LOC_LETTERS: [char; N_LOCS] = ['R', 'G', 'Y', 'B'];
/// The passenger index meaning "in the taxi".
pub const IN_TAXI: usize = N_LOCS;
/// Passenger locations: the four pads and the taxi.
pub const N_PASSENGER: usize = N_LOCS + 1;
/// Destinations: the four pads.
pub const N_DESTINATIONS: usize = N_LOCS;
pub const N_STATES: usize = N_ROWS * N_COLS * N_PASSENGER * N_DESTINATIONS;
/// The start states: 25 taxi squares, 4 pads for the passenger, 3 other pads as destination.
pub const N_START_STATES: usize = N_ROWS * N_COLS * N_LOCS * (N_DESTINATIONS - 1);

pub const SOUTH: usize = 0;
pub const NORTH: usize = 1;
pub const EAST: usize = 2;
pub const WEST: usize = 3;
pub const PICKUP: usize = 4;
pub const DROPOFF: usize = 5;
pub const N_ACTIONS: usize = 6;
/// The actions' names, as Gymnasium's text render prints the last one.
pub const ACTION_NAMES: [&str; N_ACTIONS] = ["South", "North", "East", "West", "Pickup", "Dropoff"];

/// Every step that earns nothing else.
pub const STEP_REWARD: i32 = -1;
/// Dropping the passenger off at their destination (which ends the episode).
pub const DELIVERY_REWARD: i32 = 20;
/// A pickup with no passenger there, or a drop-off that is not at a pad with the passenger aboard.
pub const ILLEGAL_REWARD: i32 = -10;

/// `rainy_probability`'s default: how often a rainy move goes where it was meant to.
pub const DEFAULT_RAINY_PROBABILITY: f64 = 0.8;
/// `fickle_probability`'s default: how often a fickle passenger changes destination.
pub const DEFAULT_FICKLE_PROBABILITY: f64 = 0.3;
/// The most entries a `P[s][a]` list has (a rainy move: intended, left, right).
pub const MAX_BRANCHES: usize = 3;

/// Gymnasium's `encode(taxi_row, taxi_col, pass_loc, dest_idx)`.
#[inline(always)]
pub const fn encode(row: usize, col: usize, passenger: usize, destination: usize) -> usize {
    ((row * N_COLS + col) * N_PASSENGER + passenger) * N_DESTINATIONS + destination
}

/// Gymnasium's `decode(i)`: `(taxi_row, taxi_col, pass_loc, dest_idx)`.
#[inline(always)]
pub const fn decode(state: usize) -> (usize, usize, usize, usize) {
    let destination = state % N_DESTINATIONS;
    let rest = state / N_DESTINATIONS;
    let passenger = rest % N_PASSENGER;
    let rest = rest / N_PASSENGER;
    (rest / N_COLS, rest % N_COLS, passenger, destination)
}

/// The map character at `(line, column)` of [`MAP`] (Gymnasium's `desc[line, column]`).
#[inline(always)]
pub fn desc(line: usize, column: usize) -> u8 {
    MAP[line].as_bytes()[column]
}

/// No wall on the east side of square `(row, col)` (`desc[1 + row, 2 * col + 2] == ":"`).
#[inline(always)]
pub fn open_east(row: usize, col: usize) -> bool {
    desc(1 + row, 2 * col + 2) == b':'
}

/// No wall on the west side of square `(row, col)` (`desc[1 + row, 2 * col] == ":"`).
#[inline(always)]
pub fn open_west(row: usize, col: usize) -> bool {
    desc(1 + row, 2 * col) == b':'
}

/// The pad at `(row, col)`, if any.
#[inline(always)]
pub fn pad_at(row: usize, col: usize) -> Option<usize> {
    LOCS.iter().position(|&l| l == (row, col))
}

/// Gymnasium's `action_mask(state)`: 1 for each action that changes the state.
pub fn action_mask(state: usize) -> [i8; N_ACTIONS] {
    let (row, col, passenger, destination) = decode(state);
    let mut mask = [0i8; N_ACTIONS];
    mask[SOUTH] = i8::from(row < MAX_ROW);
    mask[NORTH] = i8::from(row > 0);
    mask[EAST] = i8::from(col < MAX_COL && open_east(row, col));
    mask[WEST] = i8::from(col > 0 && open_west(row, col));
    mask[PICKUP] = i8::from(passenger < N_LOCS && LOCS[passenger] == (row, col));
    mask[DROPOFF] = i8::from(passenger == IN_TAXI && (LOCS[destination] == (row, col) || pad_at(row, col).is_some()));
    mask
}

/// The keywords of Gymnasium's `TaxiEnv`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    /// Moves go sideways with probability `1 - rainy_probability` (half each way).
    pub is_rainy: bool,
    /// A passenger may change destination on the first move after being picked up.
    pub fickle_passenger: bool,
    pub rainy_probability: f64,
    pub fickle_probability: f64,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            is_rainy: false,
            fickle_passenger: false,
            rainy_probability: DEFAULT_RAINY_PROBABILITY,
            fickle_probability: DEFAULT_FICKLE_PROBABILITY,
        }
    }
}

/// Why [`Taxi::new`] refused its parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ParamError {
    RainyProbability(f64),
    FickleProbability(f64),
}

impl std::fmt::Display for ParamError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            ParamError::RainyProbability(p) => {
                write!(f, "rainy_probability={p} is not a probability: expected a number in [0, 1]")
            }
            ParamError::FickleProbability(p) => {
                write!(f, "fickle_probability={p} is not a probability: expected a number in [0, 1]")
            }
        }
    }
}

impl std::error::Error for ParamError {}

/// One entry of `P[s][a]`: `(prob, next_state, reward, terminated)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Branch {
    pub prob: f64,
    pub next: u16,
    pub reward: i32,
    pub terminated: bool,
}

/// `P[s][a]`: up to [`MAX_BRANCHES`] entries, in Gymnasium's order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Branches {
    pub len: u8,
    /// The probabilities apart, as `categorical_sample` reads them.
    pub probs: [f64; MAX_BRANCHES],
    pub entries: [Branch; MAX_BRANCHES],
}

impl Branches {
    const EMPTY: Branches = Branches {
        len: 0,
        probs: [0.0; MAX_BRANCHES],
        entries: [Branch { prob: 0.0, next: 0, reward: 0, terminated: false }; MAX_BRANCHES],
    };

    fn push(&mut self, prob: f64, next: usize, reward: i32, terminated: bool) {
        let i = self.len as usize;
        self.probs[i] = prob;
        self.entries[i] = Branch { prob, next: next as u16, reward, terminated };
        self.len += 1;
    }

    pub fn as_slice(&self) -> &[Branch] {
        &self.entries[..self.len as usize]
    }
}

/// An episode's state: Gymnasium's `s`, `fickle_step` and `lastaction`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct State {
    /// The encoded state, `0..500`.
    pub s: u16,
    /// The passenger will change destination on the next move with them aboard.
    pub fickle_step: bool,
    pub lastaction: Option<u8>,
    /// Gymnasium's `taxi_orientation`, the way the taxi is drawn facing (0 south, 1 north,
    /// 2 east, 3 west): set to the last move when a frame is drawn.
    pub heading: u8,
}

/// What a step gives besides the next state: `info["prob"]` too.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaxiStep {
    pub reward: i32,
    pub terminated: bool,
    /// The probability of the entry of `P[s][a]` taken.
    pub prob: f64,
    /// Which entry of `P[s][a]` was taken (0 is the intended move).
    pub branch: u8,
}

/// Taxi under one set of [`Params`], with its transition table built.
#[derive(Clone, Debug, PartialEq)]
pub struct Taxi {
    pub params: Params,
    table: Vec<Branches>,
    initial_state_distrib: Vec<f64>,
    /// `np.cumsum(initial_state_distrib)`, the sums `categorical_sample` compares.
    initial_cumsum: Vec<f64>,
}

/// `_pickup`: the new passenger index and reward.
fn pickup(row: usize, col: usize, passenger: usize) -> (usize, i32) {
    if passenger < N_LOCS && LOCS[passenger] == (row, col) {
        (IN_TAXI, STEP_REWARD)
    } else {
        (passenger, ILLEGAL_REWARD)
    }
}

/// `_dropoff`: the new passenger index, reward and whether the episode ends.
fn dropoff(row: usize, col: usize, passenger: usize, destination: usize) -> (usize, i32, bool) {
    if LOCS[destination] == (row, col) && passenger == IN_TAXI {
        (destination, DELIVERY_REWARD, true)
    } else if let (Some(pad), IN_TAXI) = (pad_at(row, col), passenger) {
        (pad, STEP_REWARD, false)
    } else {
        (passenger, ILLEGAL_REWARD, false)
    }
}

/// `_calc_new_position`: a sideways drift `(dr, dc)` from `(row, col)`, clamped to the grid;
/// an east or west drift is checked against the map as Gymnasium checks it (at the square
/// reached), and blocked ones stay put.
fn drift(row: usize, col: usize, (dr, dc): (i64, i64)) -> (usize, usize) {
    let new_row = (row as i64 + dr).clamp(0, MAX_ROW as i64) as usize;
    let new_col = (col as i64 + dc).clamp(0, MAX_COL as i64) as usize;
    if dc == 1 && desc(1 + new_row, 2 * new_col) != b':' {
        return (row, col);
    }
    if dc == -1 && desc(1 + new_row, 2 * new_col + 2) != b':' {
        return (row, col);
    }
    (new_row, new_col)
}

/// For each move: (forward, left, right) as `(dr, dc)`, Gymnasium's `moves`.
const MOVES: [[(i64, i64); 3]; 4] = [
    [(1, 0), (0, 1), (0, -1)],  // south: left is east, right is west
    [(-1, 0), (0, -1), (0, 1)], // north: left is west, right is east
    [(0, 1), (-1, 0), (1, 0)],  // east: left is north, right is south
    [(0, -1), (1, 0), (-1, 0)], // west: left is south, right is north
];

impl Taxi {
    /// Builds the transition table and the initial distribution, as `TaxiEnv.__init__` does.
    pub fn new(params: Params) -> std::result::Result<Taxi, ParamError> {
        let prob_ok = |p: f64| p.is_finite() && (0.0..=1.0).contains(&p);
        if !prob_ok(params.rainy_probability) {
            return Err(ParamError::RainyProbability(params.rainy_probability));
        }
        if !prob_ok(params.fickle_probability) {
            return Err(ParamError::FickleProbability(params.fickle_probability));
        }
        let mut table = vec![Branches::EMPTY; N_STATES * N_ACTIONS];
        let mut initial = vec![0.0f64; N_STATES];
        for row in 0..N_ROWS {
            for col in 0..N_COLS {
                for passenger in 0..N_PASSENGER {
                    for destination in 0..N_DESTINATIONS {
                        let s = encode(row, col, passenger, destination);
                        if passenger < N_LOCS && passenger != destination {
                            initial[s] += 1.0;
                        }
                        for a in 0..N_ACTIONS {
                            let b = &mut table[s * N_ACTIONS + a];
                            if params.is_rainy {
                                rainy_transitions(&params, row, col, passenger, destination, a, b);
                            } else {
                                dry_transitions(row, col, passenger, destination, a, b);
                            }
                        }
                    }
                }
            }
        }
        // initial_state_distrib /= initial_state_distrib.sum() (a sum of ones: exact).
        let total: f64 = initial.iter().sum();
        let initial_state_distrib: Vec<f64> = initial.iter().map(|&w| w / total).collect();
        let mut acc = 0.0;
        let initial_cumsum = initial_state_distrib
            .iter()
            .map(|&w| {
                acc += w;
                acc
            })
            .collect();
        Ok(Taxi { params, table, initial_state_distrib, initial_cumsum })
    }

    /// `P[s][a]`.
    #[inline(always)]
    pub fn transitions(&self, s: usize, a: usize) -> &Branches {
        &self.table[s * N_ACTIONS + a]
    }

    /// Gymnasium's `initial_state_distrib`: 1/300 on each start state, 0 elsewhere.
    pub fn initial_state_distrib(&self) -> &[f64] {
        &self.initial_state_distrib
    }

    /// A new episode: the start state by `categorical_sample(initial_state_distrib)`, then,
    /// with a fickle passenger, whether they will change their mind.
    #[inline(always)]
    pub fn reset(&self, rng: &mut Generator) -> State {
        let u = rng.random();
        // np.argmax(cumsum > u): the first sum above u, or 0 if none is.
        let i = self.initial_cumsum.partition_point(|&c| c <= u);
        let s = if i == N_STATES { 0 } else { i };
        let fickle_step = self.params.fickle_passenger && rng.random() < self.params.fickle_probability;
        State { s: s as u16, fickle_step, lastaction: None, heading: 0 }
    }

    /// The pure step: `action` in `0..6` (any other value is the caller's error).
    #[inline(always)]
    pub fn step_taxi(&self, state: &mut State, action: usize, rng: &mut Generator) -> TaxiStep {
        let branches = self.transitions(state.s as usize, action);
        let i = rng.categorical_sample(&branches.probs[..branches.len as usize]);
        let b = branches.entries[i];
        state.lastaction = Some(action as u8);
        let (row0, col0, passenger0, destination0) = decode(state.s as usize);
        let (row, col, passenger, _) = decode(b.next as usize);
        let mut next = b.next as usize;
        if self.params.fickle_passenger && state.fickle_step && passenger0 == IN_TAXI && (row != row0 || col != col0) {
            state.fickle_step = false;
            // np_random.choice([d for d in range(4) if d != old destination])
            let k = rng.choice_index(N_DESTINATIONS - 1);
            let destination = if k < destination0 { k } else { k + 1 };
            next = encode(row, col, passenger, destination);
        }
        state.s = next as u16;
        TaxiStep { reward: b.reward, terminated: b.terminated, prob: b.prob, branch: i as u8 }
    }

    /// [`Taxi::step_taxi`] from a state kept by the caller.
    pub fn step(&self, state: &State, action: usize, rng: &mut Generator) -> Transition<State> {
        let mut next = *state;
        let t = self.step_taxi(&mut next, action, rng);
        Transition { state: next, reward: f64::from(t.reward), terminated: t.terminated, truncated: false }
    }

    /// The transition table as a [`TabularModel`] for `fastgym`'s dynamic programming. The
    /// fickle passenger is not part of `P` (as in Gymnasium), so neither is it part of this.
    pub fn model(&self) -> std::result::Result<TabularModel, ModelError> {
        TabularModel::from_fn(N_STATES, N_ACTIONS, |s, a| {
            self.transitions(s, a)
                .as_slice()
                .iter()
                .map(|b| Entry {
                    prob: b.prob,
                    next: b.next as usize,
                    reward: f64::from(b.reward),
                    terminated: b.terminated,
                })
                .collect()
        })
    }
}

/// `_build_dry_transitions`.
fn dry_transitions(row: usize, col: usize, passenger: usize, destination: usize, a: usize, out: &mut Branches) {
    let (mut new_row, mut new_col, mut new_passenger) = (row, col, passenger);
    let mut reward = STEP_REWARD;
    let mut terminated = false;
    match a {
        SOUTH => new_row = (row + 1).min(MAX_ROW),
        NORTH => new_row = row.saturating_sub(1),
        EAST if open_east(row, col) => new_col = (col + 1).min(MAX_COL),
        WEST if open_west(row, col) => new_col = col.saturating_sub(1),
        PICKUP => (new_passenger, reward) = pickup(row, col, passenger),
        DROPOFF => (new_passenger, reward, terminated) = dropoff(row, col, passenger, destination),
        _ => {}
    }
    out.push(1.0, encode(new_row, new_col, new_passenger, destination), reward, terminated);
}

/// `_build_rainy_transitions`.
fn rainy_transitions(
    p: &Params,
    row: usize,
    col: usize,
    passenger: usize,
    destination: usize,
    a: usize,
    out: &mut Branches,
) {
    let (mut new_row, mut new_col, mut new_passenger) = (row, col, passenger);
    let (mut left, mut right) = ((row, col), (row, col));
    let mut reward = STEP_REWARD;
    let mut terminated = false;
    let can_move = match a {
        SOUTH => row < MAX_ROW,
        NORTH => row > 0,
        EAST => open_east(row, col),
        WEST => open_west(row, col),
        _ => false,
    };
    if can_move {
        let (dr, dc) = MOVES[a][0];
        new_row = (row as i64 + dr).clamp(0, MAX_ROW as i64) as usize;
        new_col = (col as i64 + dc).clamp(0, MAX_COL as i64) as usize;
        left = drift(row, col, MOVES[a][1]);
        right = drift(row, col, MOVES[a][2]);
    } else if a == PICKUP {
        (new_passenger, reward) = pickup(row, col, passenger);
    } else if a == DROPOFF {
        (new_passenger, reward, terminated) = dropoff(row, col, passenger, destination);
    }
    let intended = encode(new_row, new_col, new_passenger, destination);
    if a <= WEST {
        let lateral = (1.0 - p.rainy_probability) / 2.0;
        out.push(p.rainy_probability, intended, STEP_REWARD, terminated);
        out.push(lateral, encode(left.0, left.1, new_passenger, destination), STEP_REWARD, terminated);
        out.push(lateral, encode(right.0, right.1, new_passenger, destination), STEP_REWARD, terminated);
    } else {
        out.push(1.0, intended, reward, terminated);
    }
}

/// Taxi's info: `{"prob": p, "action_mask": mask}` (a reset's prob is 1.0).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Info {
    pub prob: f64,
    pub action_mask: [i8; N_ACTIONS],
}

/// Taxi as an [`Env`]: the parameters are the env with its table (shared between a batch's
/// rows), the state Gymnasium's `s`, `fickle_step`, `lastaction` and `taxi_orientation`.
pub struct TaxiEnv;

/// A parameter of [`Params`]: the table is built again, refusing a bad probability.
fn rebuilt(p: &mut Arc<Taxi>, change: impl FnOnce(&mut Params)) -> Result<()> {
    let mut params = p.params;
    change(&mut params);
    *p = Arc::new(Taxi::new(params).map_err(|e| Error::Value(e.to_string()))?);
    Ok(())
}

impl Default for Taxi {
    fn default() -> Self {
        Taxi::new(Params::default()).expect("the default probabilities")
    }
}

impl Env for TaxiEnv {
    type Params = Arc<Taxi>;
    type State = State;
    type Info = Info;
    crate::toy_text_env_items!();

    #[inline(always)]
    fn reset(p: &Arc<Taxi>, rng: &mut Generator, _: &()) -> Result<(State, Info)> {
        let s = p.reset(rng);
        Ok((s, Info { prob: 1.0, action_mask: action_mask(s.s as usize) }))
    }

    #[inline(always)]
    fn step(p: &Arc<Taxi>, state: &mut State, action: u8, rng: &mut Generator) -> (Outcome, Info) {
        let t = p.step_taxi(state, usize::from(action), rng);
        let out = Outcome { reward: f64::from(t.reward), terminated: t.terminated, truncated: false };
        (out, Info { prob: t.prob, action_mask: action_mask(state.s as usize) })
    }
}

/// A parameter of [`Params`] named `$name`, a `$variant` read with `Value::$read`: setting
/// it builds the table again.
macro_rules! taxi_param {
    ($name:literal, $variant:ident, $read:ident, $field:ident) => {
        Field {
            name: $name,
            get: |p| Value::$variant(p.params.$field),
            set: |p, v| {
                let x = v.$read($name)?;
                rebuilt(p, |q| q.$field = x)
            },
        }
    };
}

impl Described for TaxiEnv {
    crate::toy_text_described!("Taxi", N_ACTIONS);
    const PARAMS: &'static [Field<Arc<Taxi>>] = &[
        taxi_param!("is_rainy", Bool, to_bool, is_rainy),
        taxi_param!("fickle_passenger", Bool, to_bool, fickle_passenger),
        taxi_param!("rainy_probability", Float, to_f64, rainy_probability),
        taxi_param!("fickle_probability", Float, to_f64, fickle_probability),
    ];
    const STATE: &'static [Field<State>] = &[
        Field {
            name: "s",
            get: |s| Value::Int(i64::from(s.s)),
            set: |s, v| {
                let Ok(state) = v.to_index("s", N_STATES) else {
                    return Err(Error::Value(format!(
                        "s={v} is not a Taxi state: expected an integer in 0..{N_STATES}"
                    )));
                };
                s.s = state as u16;
                Ok(())
            },
        },
        crate::bool_field!(State, "fickle_step", fickle_step),
        crate::lastaction_field!(N_ACTIONS),
        Field {
            name: "taxi_orientation",
            get: |s| Value::Int(i64::from(s.heading)),
            set: |s, v| {
                s.heading = v.to_index("taxi_orientation", 4)? as u8;
                Ok(())
            },
        },
    ];
    const INFO: &'static [Field<Info>] = &[
        Field { name: "prob", get: |i| Value::Float(i.prob), set: super::describe::read_only },
        Field { name: "action_mask", get: |i| Value::int8s(&i.action_mask), set: super::describe::read_only },
    ];

    fn render(_p: &Arc<Taxi>, s: &State) -> Canvas {
        let heading = Heading::from_action(usize::from(s.heading)).unwrap_or_default();
        taxi_frame(s.s as usize, heading)
    }

    /// Gymnasium's rewards are ints.
    #[inline(always)]
    fn reward_value(_p: &Arc<Taxi>, _info: &Info, reward: f64) -> Value {
        Value::Int(reward as i64)
    }

    /// Gymnasium turns the taxi to face the last action, if it was a move, when it draws it.
    fn rendered(_p: &Arc<Taxi>, s: &mut State) {
        if let Some(a) = s.lastaction.filter(|&a| usize::from(a) <= WEST) {
            s.heading = a;
        }
    }

    fn ansi(_p: &Arc<Taxi>, s: &State) -> Option<String> {
        Some(taxi_ansi(s.s as usize, s.lastaction.map(usize::from)))
    }

    fn model(p: &Arc<Taxi>) -> Option<Value> {
        let entry = |b: &Branch| {
            Value::List(vec![
                Value::Float(b.prob),
                Value::Int(i64::from(b.next)),
                Value::Int(i64::from(b.reward)),
                Value::Bool(b.terminated),
            ])
        };
        let actions = |s| {
            Value::List(
                (0..N_ACTIONS)
                    .map(|a| Value::List(p.transitions(s, a).as_slice().iter().map(entry).collect()))
                    .collect(),
            )
        };
        Some(Value::List((0..N_STATES).map(actions).collect()))
    }
}

crate::toy_text_tabular!(TaxiEnv, n_obs = |_p| N_STATES, n_actions = N_ACTIONS, reset = |p, rng| p.reset(rng));

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encode_and_decode_round_trip() {
        for s in 0..N_STATES {
            let (r, c, p, d) = decode(s);
            assert_eq!(encode(r, c, p, d), s);
        }
        assert_eq!(encode(4, 4, 4, 3), N_STATES - 1);
    }

    #[test]
    fn walls_block_east_and_west_only() {
        let taxi = Taxi::new(Params::default()).unwrap();
        // (0, 1) has a wall to the east; (4, 0) one to the east; north/south never blocked.
        let s = encode(0, 1, 0, 1);
        assert_eq!(taxi.transitions(s, EAST).as_slice()[0].next as usize, s);
        assert_eq!(taxi.transitions(s, WEST).as_slice()[0].next as usize, encode(0, 0, 0, 1));
        assert_eq!(taxi.transitions(s, SOUTH).as_slice()[0].next as usize, encode(1, 1, 0, 1));
        assert_eq!(action_mask(s), [1, 0, 0, 1, 0, 0]);
    }

    #[test]
    fn delivery_pays_and_terminates() {
        let taxi = Taxi::new(Params::default()).unwrap();
        let (r, c) = LOCS[3];
        let b = taxi.transitions(encode(r, c, IN_TAXI, 3), DROPOFF).as_slice()[0];
        assert_eq!((b.next as usize, b.reward, b.terminated), (encode(r, c, 3, 3), DELIVERY_REWARD, true));
        let wrong = taxi.transitions(encode(r, c, IN_TAXI, 0), DROPOFF).as_slice()[0];
        assert_eq!((wrong.next as usize, wrong.reward, wrong.terminated), (encode(r, c, 3, 0), STEP_REWARD, false));
        let illegal = taxi.transitions(encode(2, 2, IN_TAXI, 0), DROPOFF).as_slice()[0];
        assert_eq!(illegal.reward, ILLEGAL_REWARD);
    }

    #[test]
    fn rainy_moves_have_three_branches_summing_to_one() {
        let taxi = Taxi::new(Params { is_rainy: true, ..Params::default() }).unwrap();
        for s in 0..N_STATES {
            for a in 0..N_ACTIONS {
                let b = taxi.transitions(s, a);
                assert_eq!(b.len as usize, if a <= WEST { 3 } else { 1 });
                let total: f64 = b.as_slice().iter().map(|e| e.prob).sum();
                assert!((total - 1.0).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn rainy_moves_drift_sideways_unless_blocked() {
        let taxi = Taxi::new(Params { is_rainy: true, ..Params::default() }).unwrap();
        // East from (0, 0): meant for (0, 1); north is the edge (stays), south is (1, 0).
        let b = taxi.transitions(encode(0, 0, 1, 2), EAST).as_slice().to_vec();
        let nexts: Vec<usize> = b.iter().map(|e| e.next as usize).collect();
        assert_eq!(nexts, vec![encode(0, 1, 1, 2), encode(0, 0, 1, 2), encode(1, 0, 1, 2)]);
        assert_eq!((b[0].prob, b[1].prob, b[2].prob), (0.8, (1.0 - 0.8) / 2.0, (1.0 - 0.8) / 2.0));
        assert!(b.iter().all(|e| e.reward == STEP_REWARD && !e.terminated));
        // East from (0, 1) is walled: no move and no drift either.
        let s = encode(0, 1, 1, 2);
        assert!(taxi.transitions(s, EAST).as_slice().iter().all(|e| e.next as usize == s));
        // South from (1, 1): west drift reaches (1, 0), east drift is walled off at (1, 2).
        let b = taxi.transitions(encode(1, 1, 0, 1), SOUTH).as_slice().to_vec();
        let nexts: Vec<usize> = b.iter().map(|e| e.next as usize).collect();
        assert_eq!(nexts, vec![encode(2, 1, 0, 1), encode(1, 1, 0, 1), encode(1, 0, 0, 1)]);
    }

    #[test]
    fn a_fickle_passenger_changes_destination_once_on_the_first_move_aboard() {
        let taxi = Taxi::new(Params { fickle_passenger: true, fickle_probability: 1.0, ..Params::default() }).unwrap();
        let mut rng = Generator::from_seed(9);
        let mut state = taxi.reset(&mut rng);
        assert!(state.fickle_step);
        state.s = encode(0, 0, 0, 3) as u16; // at Red with the passenger, who wants Blue
        taxi.step_taxi(&mut state, PICKUP, &mut rng);
        assert_eq!(decode(state.s as usize), (0, 0, IN_TAXI, 3));
        let mut twin = rng;
        taxi.step_taxi(&mut state, SOUTH, &mut rng);
        // One random() for the transition, then choice of the three other destinations.
        twin.random();
        let k = twin.choice_index(3);
        assert_eq!(decode(state.s as usize), (1, 0, IN_TAXI, [0, 1, 2][k]));
        assert_eq!(rng, twin);
        assert!(!state.fickle_step);
        let before = decode(state.s as usize).3;
        taxi.step_taxi(&mut state, SOUTH, &mut rng);
        assert_eq!(decode(state.s as usize).3, before);
    }

    #[test]
    fn resets_start_where_the_passenger_waits_for_another_pad() {
        let taxi = Taxi::new(Params::default()).unwrap();
        let mut rng = Generator::from_seed(3);
        for _ in 0..2000 {
            let (_, _, p, d) = decode(taxi.reset(&mut rng).s as usize);
            assert!(p < N_LOCS && p != d);
        }
        let total: f64 = taxi.initial_state_distrib().iter().sum();
        assert!((total - 1.0).abs() < 1e-12);
    }

    #[test]
    fn bad_probabilities_are_refused() {
        let bad = Params { rainy_probability: 1.5, ..Params::default() };
        assert_eq!(Taxi::new(bad), Err(ParamError::RainyProbability(1.5)));
        let bad = Params { fickle_probability: f64::NAN, ..Params::default() };
        assert!(matches!(Taxi::new(bad), Err(ParamError::FickleProbability(_))));
    }
}
