//! FrozenLake-v1 and FrozenLake8x8-v1, as Gymnasium 1.4 builds and plays them.
//!
//! The agent walks a grid of tiles, `S` start, `F` frozen, `H` hole and `G` goal, from a start
//! tile to a goal without falling into a hole. On a slippery lake a move goes the intended
//! way with probability `success_rate` and to either side of it with half of the rest.
//!
//! The env is its transition model: [`Model`] holds Gymnasium's `P[s][a]`, the branches
//! `(prob, next, reward, terminated)` in Gymnasium's order with Gymnasium's probabilities,
//! and a step draws one branch with Gymnasium's `categorical_sample` (one `random()` per
//! step, also on a hole or the goal, where the only branch loops back). [`Model`] and the
//! grid's state and info are the grid worlds' shared pieces (`grid.rs`).
//!
//! The numbers keep the types they are given in, as in Gymnasium's Python ([`Num`]): a
//! `success_rate` given as a NumPy float32 makes float32 probabilities, which Gymnasium's
//! `categorical_sample` sums in float32 (`np.cumsum` of a float32 array, compared with the
//! draw rounded to float32), and so does the model here ([`Model::summed_in`]); `P`, the
//! rewards and the info's `prob` hand back numbers of those types.
//!
//! [`generate_random_map`] draws the maps Gymnasium's `generate_random_map` draws for the
//! same seed: `size * size` tiles from `np_random.choice(["F", "H"], p=[p, 1 - p])`, the
//! corners made `S` and `G`, again until a path joins them.

use super::describe::{Described, Field, Value};
use super::grid::{check_grid_state, grid_state_fields, model_value, Branch, GridState, Model, ProbInfo};
use super::num::{Num, Ty};
use super::{Env, Outcome};
use crate::error::{Error, Result};
use crate::render::frozen_lake::frozen_lake_frame;
use crate::render::Canvas;
use crate::rng::Generator;
use std::sync::Arc;

/// The actions, numbered as Gymnasium numbers them.
pub const LEFT: usize = 0;
pub const DOWN: usize = 1;
pub const RIGHT: usize = 2;
pub const UP: usize = 3;
pub const N_ACTIONS: usize = 4;
/// How Gymnasium's `ansi` render names the last action.
pub const ACTION_NAMES: [&str; N_ACTIONS] = ["Left", "Down", "Right", "Up"];

/// Gymnasium's predefined maps, `map_name="4x4"` and `map_name="8x8"`.
pub const MAP_4X4: [&str; 4] = ["SFFF", "FHFH", "FFFH", "HFFG"];
pub const MAP_8X8: [&str; 8] =
    ["SFFFFFFF", "FFFFFFFF", "FFFHFFFF", "FFFFFHFF", "FFFHFFFF", "FHHFFFHF", "FHFFHFHF", "FFFHFFFG"];
/// The map names, in the order Gymnasium lists them.
pub const MAP_NAMES: [&str; 2] = ["4x4", "8x8"];

/// The defaults of Gymnasium's keywords.
pub const DEFAULT_SUCCESS_RATE: f64 = 1.0 / 3.0;
/// Rewards for reaching the goal, a hole, and a frozen (or start) tile.
pub const DEFAULT_REWARD_SCHEDULE: [f64; 3] = [1.0, 0.0, 0.0];
/// `generate_random_map`'s defaults: the side of the map and the chance a tile is frozen.
pub const RANDOM_MAP_SIZE: usize = 8;
pub const RANDOM_MAP_FROZEN: f64 = 0.8;
/// The most states a map may have (a larger transition model would not fit in memory).
pub const MAX_STATES: usize = 1 << 20;

/// Where a branch's reward comes from: index into the reward schedule, or
/// [`REWARD_TERMINAL`] for the 0 Gymnasium writes on the loop of a hole or the goal.
pub const REWARD_GOAL: u8 = 0;
pub const REWARD_HOLE: u8 = 1;
pub const REWARD_FROZEN: u8 = 2;
pub const REWARD_TERMINAL: u8 = 3;
/// Where a branch's probability comes from (the grid worlds' tags, [`Branch::prob_tag`]).
pub use super::grid::{PROB_CERTAIN, PROB_FAIL, PROB_SUCCESS};

/// A tile of the lake.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Tile {
    Start,
    Frozen,
    Hole,
    Goal,
}

impl Tile {
    /// The tile a map letter stands for (`S`, `F`, `H`, `G`).
    pub fn from_letter(c: char) -> Option<Tile> {
        match c {
            'S' => Some(Tile::Start),
            'F' => Some(Tile::Frozen),
            'H' => Some(Tile::Hole),
            'G' => Some(Tile::Goal),
            _ => None,
        }
    }

    pub fn letter(self) -> char {
        match self {
            Tile::Start => 'S',
            Tile::Frozen => 'F',
            Tile::Hole => 'H',
            Tile::Goal => 'G',
        }
    }

    /// Holes and goals end the episode.
    #[inline(always)]
    pub fn is_terminal(self) -> bool {
        matches!(self, Tile::Hole | Tile::Goal)
    }

    /// Which reward of the schedule stepping onto this tile pays (start pays as frozen).
    #[inline(always)]
    pub fn reward_index(self) -> u8 {
        match self {
            Tile::Goal => REWARD_GOAL,
            Tile::Hole => REWARD_HOLE,
            Tile::Start | Tile::Frozen => REWARD_FROZEN,
        }
    }
}

/// Why a map was refused.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum MapError {
    Empty,
    EmptyRow,
    Ragged { row: usize, len: usize, expected: usize },
    BadTile { row: usize, col: usize, found: char },
    NoStart,
    NoGoal,
    TooLarge { states: usize },
    UnknownName(String),
}

impl std::fmt::Display for MapError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MapError::Empty => write!(f, "the map has no rows: expected rows of S, F, H and G"),
            MapError::EmptyRow => write!(f, "the map's rows are empty: expected rows of S, F, H and G"),
            MapError::Ragged { row, len, expected } => write!(
                f,
                "row {row} of the map has {len} tiles but row 0 has {expected}: every row must be as long"
            ),
            MapError::BadTile { row, col, found } => write!(
                f,
                "tile {found:?} at row {row}, column {col} is not a tile: expected S (start), F (frozen), H (hole) or G (goal)"
            ),
            MapError::NoStart => write!(f, "the map has no start tile: it needs at least one S"),
            MapError::NoGoal => write!(f, "the map has no goal tile: it needs at least one G"),
            MapError::TooLarge { states } => {
                write!(f, "the map has {states} tiles, more than the {MAX_STATES} fastgym allows")
            }
            MapError::UnknownName(name) => {
                write!(f, "unknown map_name {name:?}: expected one of {MAP_NAMES:?}, or None for a random 8x8 map")
            }
        }
    }
}

impl std::error::Error for MapError {}

/// A lake: `nrow` rows of `ncol` tiles, row 0 at the top. State `s` is the tile at row
/// `s / ncol`, column `s % ncol`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Map {
    nrow: usize,
    ncol: usize,
    tiles: Vec<Tile>,
}

impl Map {
    /// Reads a map from its rows of letters, checking that it is a lake one can play: rows
    /// of one length, only `S`, `F`, `H` and `G`, at least one start and one goal.
    pub fn parse<S: AsRef<str>>(rows: &[S]) -> std::result::Result<Map, MapError> {
        let nrow = rows.len();
        if nrow == 0 {
            return Err(MapError::Empty);
        }
        let ncol = rows[0].as_ref().chars().count();
        if ncol == 0 {
            return Err(MapError::EmptyRow);
        }
        if nrow.saturating_mul(ncol) > MAX_STATES {
            return Err(MapError::TooLarge { states: nrow.saturating_mul(ncol) });
        }
        let mut tiles = Vec::with_capacity(nrow * ncol);
        for (r, row) in rows.iter().enumerate() {
            let row = row.as_ref();
            let len = row.chars().count();
            if len != ncol {
                return Err(MapError::Ragged { row: r, len, expected: ncol });
            }
            for (c, ch) in row.chars().enumerate() {
                tiles.push(Tile::from_letter(ch).ok_or(MapError::BadTile { row: r, col: c, found: ch })?);
            }
        }
        Map::from_tiles(nrow, ncol, tiles)
    }

    /// A map from its tiles, row by row.
    pub fn from_tiles(nrow: usize, ncol: usize, tiles: Vec<Tile>) -> std::result::Result<Map, MapError> {
        if nrow == 0 {
            return Err(MapError::Empty);
        }
        if ncol == 0 {
            return Err(MapError::EmptyRow);
        }
        assert_eq!(tiles.len(), nrow * ncol, "a map of {nrow} x {ncol} tiles");
        if !tiles.contains(&Tile::Start) {
            return Err(MapError::NoStart);
        }
        if !tiles.contains(&Tile::Goal) {
            return Err(MapError::NoGoal);
        }
        Ok(Map { nrow, ncol, tiles })
    }

    /// Gymnasium's predefined map called `name` (`"4x4"` or `"8x8"`).
    pub fn named(name: &str) -> std::result::Result<Map, MapError> {
        match name {
            "4x4" => Map::parse(&MAP_4X4),
            "8x8" => Map::parse(&MAP_8X8),
            _ => Err(MapError::UnknownName(name.to_string())),
        }
    }

    pub fn nrow(&self) -> usize {
        self.nrow
    }

    pub fn ncol(&self) -> usize {
        self.ncol
    }

    pub fn n_states(&self) -> usize {
        self.tiles.len()
    }

    pub fn tiles(&self) -> &[Tile] {
        &self.tiles
    }

    #[inline(always)]
    pub fn tile(&self, row: usize, col: usize) -> Tile {
        self.tiles[row * self.ncol + col]
    }

    #[inline(always)]
    pub fn to_state(&self, row: usize, col: usize) -> usize {
        row * self.ncol + col
    }

    /// The map's rows of letters.
    pub fn rows(&self) -> Vec<String> {
        self.tiles.chunks(self.ncol).map(|r| r.iter().map(|t| t.letter()).collect()).collect()
    }

    /// Where action `a` leads from `(row, col)`: one tile that way, or nowhere at an edge.
    #[inline(always)]
    pub fn neighbour(&self, row: usize, col: usize, a: usize) -> (usize, usize) {
        match a {
            LEFT => (row, col.saturating_sub(1)),
            DOWN => ((row + 1).min(self.nrow - 1), col),
            RIGHT => (row, (col + 1).min(self.ncol - 1)),
            _ => (row.saturating_sub(1), col),
        }
    }
}

/// Draws a start state as Gymnasium's `categorical_sample(initial_state_distrib)` does,
/// from `starts` (ascending) each weighing `weight`: the first start whose running total
/// exceeds one `random()` draw, or state 0 when none does (states between starts weigh 0
/// and leave the running total as it is).
#[inline(always)]
pub fn sample_start(starts: &[u32], weight: f64, rng: &mut Generator) -> u32 {
    let u = rng.random();
    let mut acc = 0.0;
    for &s in starts {
        acc += weight;
        if acc > u {
            return s;
        }
    }
    0
}

/// Why a success rate was refused.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SuccessRateError(pub f64);

impl std::fmt::Display for SuccessRateError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "success_rate={} is not a probability: expected a number from 0 to 1", self.0)
    }
}

impl std::error::Error for SuccessRateError {}

/// The keywords besides the map, each number with the type Python gave it in (Gymnasium
/// computes with, and hands back in `P`, the rewards and the info's `prob`, the very
/// objects it was given).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    pub slippery: bool,
    /// The chance a slippery move goes the intended way.
    pub success_rate: Num,
    /// Rewards for reaching the goal, a hole, and a frozen (or start) tile.
    pub reward_schedule: [Num; 3],
}

impl Default for Config {
    fn default() -> Self {
        Config {
            slippery: true,
            success_rate: Num::py(DEFAULT_SUCCESS_RATE),
            reward_schedule: DEFAULT_REWARD_SCHEDULE.map(|r| Num::new(r, Ty::PyInt)),
        }
    }
}

impl Config {
    /// Gymnasium's `(1.0 - success_rate) / 2.0`: the chance a slippery move goes to one
    /// given side, in the type that arithmetic gives (a Python float for a Python number,
    /// a float32 for a float32, a float64 for a NumPy int).
    #[inline(always)]
    pub fn fail_rate(&self) -> Num {
        (Num::py(1.0) - self.success_rate) / Num::py(2.0)
    }

    /// The dtype of `np.asarray([fail, success, fail])`, in which Gymnasium sums a slippery
    /// move's probabilities: float32 or float16 for NumPy floats of those types, else
    /// float64.
    pub fn sums(&self) -> Ty {
        match self.success_rate.ty {
            Ty::F32 | Ty::F16 => self.success_rate.ty,
            _ => Ty::F64,
        }
    }
}

/// A frozen lake and its transition model.
#[derive(Clone, Debug, PartialEq)]
pub struct FrozenLake {
    map: Map,
    config: Config,
    model: Model,
    /// The start tiles, ascending, and the weight `1 / count` of each.
    starts: Vec<u32>,
    start_weight: f64,
    /// The type of each kind of probability, by [`Branch::prob_tag`].
    prob_types: [Ty; 3],
}

impl FrozenLake {
    /// Builds the lake's model as Gymnasium builds `P`. The success rate must lie in
    /// `[0, 1]` (also when the lake is not slippery and it goes unused).
    pub fn new(map: Map, config: Config) -> std::result::Result<FrozenLake, SuccessRateError> {
        if !(0.0..=1.0).contains(&config.success_rate.value) {
            return Err(SuccessRateError(config.success_rate.value));
        }
        let fail = config.fail_rate();
        let rewards = config.reward_schedule.map(|r| r.value);
        let outcome = |row: usize, col: usize, a: usize, prob: f64, prob_tag: u8| {
            let (r, c) = map.neighbour(row, col, a);
            let tile = map.tile(r, c);
            let reward_tag = tile.reward_index();
            Branch {
                prob,
                next: map.to_state(r, c) as u32,
                reward: rewards[reward_tag as usize],
                terminated: tile.is_terminal(),
                reward_tag,
                prob_tag,
            }
        };
        let ncol = map.ncol;
        let model = Model::build(map.n_states(), N_ACTIONS, |s, a, out| {
            let (row, col) = (s / ncol, s % ncol);
            if map.tile(row, col).is_terminal() {
                out.push(Branch {
                    prob: 1.0,
                    next: s as u32,
                    reward: 0.0,
                    terminated: true,
                    reward_tag: REWARD_TERMINAL,
                    prob_tag: PROB_CERTAIN,
                });
            } else if config.slippery {
                for b in [(a + N_ACTIONS - 1) % N_ACTIONS, a, (a + 1) % N_ACTIONS] {
                    let (p, tag) = if b == a { (config.success_rate, PROB_SUCCESS) } else { (fail, PROB_FAIL) };
                    out.push(outcome(row, col, b, p.value, tag));
                }
            } else {
                out.push(outcome(row, col, a, 1.0, PROB_CERTAIN));
            }
        })
        .summed_in(if config.slippery { config.sums() } else { Ty::F64 });
        let mut prob_types = [Ty::PyFloat; 3];
        prob_types[usize::from(PROB_SUCCESS)] = config.success_rate.ty;
        prob_types[usize::from(PROB_FAIL)] = fail.ty;
        let starts: Vec<u32> = (0..map.n_states()).filter(|&s| map.tiles[s] == Tile::Start).map(|s| s as u32).collect();
        let start_weight = 1.0 / starts.len() as f64;
        Ok(FrozenLake { map, config, model, starts, start_weight, prob_types })
    }

    pub fn map(&self) -> &Map {
        &self.map
    }

    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The transition model, Gymnasium's `P`.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The start tiles, ascending.
    pub fn starts(&self) -> &[u32] {
        &self.starts
    }

    /// Gymnasium's `initial_state_distrib`: `1 / count` on each start tile, 0 elsewhere.
    pub fn initial_state_distribution(&self) -> Vec<f64> {
        let mut d = vec![0.0; self.map.n_states()];
        for &s in &self.starts {
            d[s as usize] = self.start_weight;
        }
        d
    }

    /// A start state, drawn with one `random()` as Gymnasium draws it.
    #[inline(always)]
    pub fn reset(&self, rng: &mut Generator) -> u32 {
        sample_start(&self.starts, self.start_weight, rng)
    }

    /// The pure step: draws a branch of `P[state][action]`, moves `state` to its next state
    /// and returns it. `action` must be below [`N_ACTIONS`] and `state` a state of the map.
    #[inline(always)]
    pub fn step(&self, state: &mut u32, action: usize, rng: &mut Generator) -> Branch {
        self.model.step(state, action, rng)
    }

    /// Gymnasium's `ansi` render: the last action in brackets (or an empty line before any),
    /// then the map with the agent's tile on a red background.
    pub fn ansi(&self, state: u32, last_action: Option<usize>) -> String {
        let mut out = String::new();
        match last_action {
            Some(a) if a < N_ACTIONS => {
                out.push_str("  (");
                out.push_str(ACTION_NAMES[a]);
                out.push_str(")\n");
            }
            _ => out.push('\n'),
        }
        for (s, tile) in self.map.tiles.iter().enumerate() {
            if s == state as usize {
                out.push_str(ANSI_RED_BACKGROUND);
                out.push(tile.letter());
                out.push_str(ANSI_RESET);
            } else {
                out.push(tile.letter());
            }
            if (s + 1) % self.map.ncol == 0 {
                out.push('\n');
            }
        }
        out
    }
}

/// The escape codes of Gymnasium's `colorize(..., "red", highlight=True)`.
pub const ANSI_RED_BACKGROUND: &str = "\x1b[41m";
pub const ANSI_RESET: &str = "\x1b[0m";

// ---------------------------------------------------------------------------------------
// The env shape

/// FrozenLake as an [`Env`]: the parameters are the lake (shared, so the rows of a batch
/// hold one model between them), the state the agent's tile and the last action.
pub struct FrozenLakeEnv;

impl FrozenLake {
    /// The lake with `config` changed by `change`, its model built again.
    fn rebuilt(&self, map: Map, change: impl FnOnce(&mut Config)) -> Result<FrozenLake> {
        let mut config = self.config;
        change(&mut config);
        FrozenLake::new(map, config).map_err(|e| Error::Value(e.to_string()))
    }

    /// A reward of the schedule (by tag) as Gymnasium's object: the int 0 on a hole's or
    /// the goal's loop, else the schedule's number as it was given.
    fn reward_value(&self, tag: u8) -> Value {
        match tag {
            REWARD_TERMINAL => Value::Int(0),
            t => self.config.reward_schedule[usize::from(t).min(2)].to_value(),
        }
    }

    /// A branch's probability as Gymnasium's object (`success_rate` as given, the fail
    /// rate of the type Gymnasium's arithmetic gives it).
    fn prob_value(&self, b: &Branch) -> Value {
        Num::new(b.prob, self.prob_types[usize::from(b.prob_tag).min(2)]).to_value()
    }
}

impl Default for FrozenLake {
    /// Gymnasium's defaults: the 4x4 map, slippery.
    fn default() -> Self {
        FrozenLake::new(Map::named("4x4").expect("a predefined map"), Config::default()).expect("the default rate")
    }
}

/// A number Python gave (for `what`), with its type.
fn given_number(v: &Value, what: &str) -> Result<Num> {
    match *v {
        Value::Int(_) | Value::Float(_) | Value::Typed(_) => Num::from_value(v, what),
        Value::Bool(b) => Ok(Num::py(f64::from(u8::from(b)))),
        _ => Err(Error::Value(format!("{what} must be a number, got {v}"))),
    }
}

impl Env for FrozenLakeEnv {
    type Params = Arc<FrozenLake>;
    type State = GridState;
    type Info = ProbInfo;
    crate::toy_text_env_items!();

    #[inline(always)]
    fn reset(p: &Arc<FrozenLake>, rng: &mut Generator, _: &()) -> Result<(GridState, ProbInfo)> {
        Ok((GridState::start(p.reset(rng)), ProbInfo::RESET))
    }

    #[inline(always)]
    fn step(p: &Arc<FrozenLake>, state: &mut GridState, action: u8, rng: &mut Generator) -> (Outcome, ProbInfo) {
        state.step(&p.model, action, rng, &p.prob_types)
    }
}

impl Described for FrozenLakeEnv {
    crate::toy_text_described!("FrozenLake", N_ACTIONS);
    // A NumPy `success_rate` or reward keeps its type (and so its arithmetic).
    const TYPED: bool = true;
    const PARAMS: &'static [Field<Arc<FrozenLake>>] = &[
        Field {
            name: "desc",
            get: |p| Value::List(p.map.rows().into_iter().map(Value::Str).collect()),
            set: |p, v| {
                let rows: Vec<String> = match v {
                    Value::List(rows) => rows
                        .iter()
                        .map(|r| match r {
                            Value::Str(r) => Ok(r.clone()),
                            _ => Err(Error::Value(format!("desc must be rows of S, F, H and G, got {v}"))),
                        })
                        .collect::<Result<_>>()?,
                    _ => return Err(Error::Value(format!("desc must be rows of S, F, H and G, got {v}"))),
                };
                let map = Map::parse(&rows).map_err(|e| Error::Value(e.to_string()))?;
                *p = Arc::new(p.rebuilt(map, |_| ())?);
                Ok(())
            },
        },
        Field {
            name: "is_slippery",
            get: |p| Value::Bool(p.config.slippery),
            set: |p, v| {
                let slippery = v.to_bool("is_slippery")?;
                *p = Arc::new(p.rebuilt(p.map.clone(), |c| c.slippery = slippery)?);
                Ok(())
            },
        },
        Field {
            name: "success_rate",
            get: |p| p.config.success_rate.to_value(),
            set: |p, v| {
                let rate = given_number(v, "success_rate")?;
                *p = Arc::new(p.rebuilt(p.map.clone(), |c| c.success_rate = rate)?);
                Ok(())
            },
        },
        Field {
            name: "reward_schedule",
            get: |p| Value::List(p.config.reward_schedule.iter().map(|r| r.to_value()).collect()),
            set: |p, v| {
                let items = match v {
                    Value::List(items) if items.len() == 3 => items,
                    _ => {
                        return Err(Error::Value(format!(
                            "reward_schedule must be three numbers (goal, hole, frozen), got {v}"
                        )))
                    }
                };
                let mut rewards = [Num::default(); 3];
                for (r, item) in rewards.iter_mut().zip(items) {
                    *r = given_number(item, "each reward in reward_schedule")?;
                }
                *p = Arc::new(p.rebuilt(p.map.clone(), |c| c.reward_schedule = rewards)?);
                Ok(())
            },
        },
    ];
    const STATE: &'static [Field<GridState>] = grid_state_fields!(N_ACTIONS);
    const INFO: &'static [Field<ProbInfo>] = ProbInfo::FIELDS;

    fn render(p: &Arc<FrozenLake>, s: &GridState) -> Canvas {
        frozen_lake_frame(&p.map, s.s as usize)
    }

    #[inline(always)]
    fn reward_value(p: &Arc<FrozenLake>, info: &ProbInfo, _reward: f64) -> Value {
        p.reward_value(info.reward_tag)
    }

    fn check_state(p: &Arc<FrozenLake>, s: &GridState) -> Result<()> {
        check_grid_state(s, p.map.n_states())
    }

    fn ansi(p: &Arc<FrozenLake>, s: &GridState) -> Option<String> {
        Some(p.ansi(s.s, s.lastaction.map(usize::from)))
    }

    fn model(p: &Arc<FrozenLake>) -> Option<Value> {
        Some(model_value(&p.model, |b| (p.prob_value(b), p.reward_value(b.reward_tag))))
    }
}

crate::toy_text_tabular!(
    FrozenLakeEnv,
    n_obs = |p| p.map.n_states(),
    n_actions = N_ACTIONS,
    reset = |p, rng| GridState::start(p.reset(rng))
);

/// Why [`generate_random_map`] was refused.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RandomMapError {
    /// Below 2 a side, no map has a path (the start and goal share the one tile).
    Size(usize),
    /// Not a probability.
    Frozen(f64),
    /// With no frozen tiles the start is walled in by holes: no map would ever do.
    NeverValid,
    /// More tiles than [`MAX_STATES`].
    TooLarge(usize),
}

impl std::fmt::Display for RandomMapError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            RandomMapError::Size(n) => {
                write!(f, "size={n} is too small: a random map needs at least 2 x 2 tiles for a path from S to G")
            }
            RandomMapError::Frozen(p) => {
                write!(f, "p={p} is not a probability: expected the chance a tile is frozen, from 0 to 1")
            }
            RandomMapError::NeverValid => {
                write!(f, "p=0 makes every tile but S and G a hole, so no map has a path: expected p > 0")
            }
            RandomMapError::TooLarge(n) => {
                write!(f, "size={n} gives more than the {MAX_STATES} tiles fastgym allows")
            }
        }
    }
}

impl std::error::Error for RandomMapError {}

/// Checks the arguments of [`generate_random_map`] (after Gymnasium's `p = min(1, p)`).
pub fn check_random_map_args(size: usize, p: f64) -> std::result::Result<(), RandomMapError> {
    if size < 2 {
        return Err(RandomMapError::Size(size));
    }
    if size.saturating_mul(size) > MAX_STATES {
        return Err(RandomMapError::TooLarge(size));
    }
    if !(0.0..=1.0).contains(&p) {
        return Err(RandomMapError::Frozen(p));
    }
    if p == 0.0 {
        return Err(RandomMapError::NeverValid);
    }
    Ok(())
}

/// One board as Gymnasium draws it: `np_random.choice(["F", "H"], (size, size), p=[p, 1 - p])`
/// (NumPy normalises the cumulative weights and picks `F` when the first exceeds a
/// `random()` draw, one draw per tile, row by row), then the top-left tile made `S` and
/// the bottom-right `G`. Arguments as [`check_random_map_args`] accepts them.
pub fn random_board(size: usize, p: f64, rng: &mut Generator) -> Vec<Tile> {
    let total = p + (1.0 - p);
    let frozen_below = p / total;
    let mut tiles: Vec<Tile> =
        (0..size * size).map(|_| if frozen_below > rng.random() { Tile::Frozen } else { Tile::Hole }).collect();
    tiles[0] = Tile::Start;
    tiles[size * size - 1] = Tile::Goal;
    tiles
}

/// Whether a goal can be reached from the top-left tile by steps between side-by-side
/// tiles that are not holes (Gymnasium's `is_valid`).
pub fn has_path(tiles: &[Tile], size: usize) -> bool {
    let mut seen = vec![false; tiles.len()];
    let mut stack = vec![0usize];
    seen[0] = true;
    while let Some(k) = stack.pop() {
        let (r, c) = (k / size, k % size);
        let mut visit = |r: usize, c: usize| -> bool {
            let n = r * size + c;
            match tiles[n] {
                Tile::Goal => return true,
                Tile::Hole => {}
                _ if !seen[n] => {
                    seen[n] = true;
                    stack.push(n);
                }
                _ => {}
            }
            false
        };
        if (r + 1 < size && visit(r + 1, c))
            || (c + 1 < size && visit(r, c + 1))
            || (r > 0 && visit(r - 1, c))
            || (c > 0 && visit(r, c - 1))
        {
            return true;
        }
    }
    false
}

/// Gymnasium's `generate_random_map(size, p)` with its `np_random` as `rng`: boards drawn
/// by [`random_board`] until one [`has_path`]. `keep_going` is asked between attempts
/// (with how many were made) and stops the search, returning `None`, when it says no.
pub fn generate_random_map_with(
    size: usize,
    p: f64,
    rng: &mut Generator,
    mut keep_going: impl FnMut(u64) -> bool,
) -> std::result::Result<Option<Map>, RandomMapError> {
    check_random_map_args(size, p)?;
    let mut attempts = 0u64;
    loop {
        let tiles = random_board(size, p, rng);
        if has_path(&tiles, size) {
            let map = Map::from_tiles(size, size, tiles).expect("a board has S and G");
            return Ok(Some(map));
        }
        attempts += 1;
        if !keep_going(attempts) {
            return Ok(None);
        }
    }
}

/// [`generate_random_map_with`] searching until it finds a map.
pub fn generate_random_map(size: usize, p: f64, rng: &mut Generator) -> std::result::Result<Map, RandomMapError> {
    generate_random_map_with(size, p, rng, |_| true).map(|m| m.expect("searched until found"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Pcg64;

    /// PCG64's LCG multiplier (NumPy's `PCG_DEFAULT_MULTIPLIER_128`).
    const MULTIPLIER: u128 = 0x2360_ED05_1FC6_5DA4_4385_DF64_9FCC_F645;

    fn lake(rows: &[&str], slippery: bool) -> FrozenLake {
        FrozenLake::new(Map::parse(rows).unwrap(), Config { slippery, ..Config::default() }).unwrap()
    }

    #[test]
    fn maps_are_checked() {
        assert_eq!(Map::parse::<&str>(&[]), Err(MapError::Empty));
        assert_eq!(Map::parse(&[""]), Err(MapError::EmptyRow));
        assert_eq!(Map::parse(&["SF", "G"]), Err(MapError::Ragged { row: 1, len: 1, expected: 2 }));
        assert_eq!(Map::parse(&["SX", "FG"]), Err(MapError::BadTile { row: 0, col: 1, found: 'X' }));
        assert_eq!(Map::parse(&["FF", "FG"]), Err(MapError::NoStart));
        assert_eq!(Map::parse(&["SF", "FH"]), Err(MapError::NoGoal));
        assert!(Map::named("5x5").unwrap_err().to_string().contains("\"4x4\""));
        assert_eq!(Map::named("8x8").unwrap().rows(), MAP_8X8);
    }

    #[test]
    fn model_is_gymnasiums_for_the_4x4_map() {
        let env = lake(&MAP_4X4, true);
        let m = env.model();
        // P[0][LEFT]: slips up and down, or goes left, all bumping into the edge but down.
        let b = m.branches(0, LEFT);
        assert_eq!(b.len(), 3);
        assert_eq!((b[0].next, b[1].next, b[2].next), (0, 0, 4));
        assert_eq!(b[0].prob, (1.0 - 1.0 / 3.0) / 2.0);
        assert_eq!(b[1].prob, 1.0 / 3.0);
        // Holes and the goal loop back with reward 0.
        for s in [5, 7, 11, 12, 15] {
            for a in 0..4 {
                let b = m.branches(s, a);
                assert_eq!(b.len(), 1);
                assert_eq!((b[0].prob, b[0].next, b[0].reward, b[0].terminated), (1.0, s as u32, 0.0, true));
            }
        }
        // Reaching the goal from 14 by going right pays 1 and ends the episode.
        let b = lake(&MAP_4X4, false).model().branches(14, RIGHT)[0];
        assert_eq!((b.prob, b.next, b.reward, b.terminated), (1.0, 15, 1.0, true));
    }

    #[test]
    fn steps_draw_once_each_even_on_terminal_tiles() {
        let env = lake(&MAP_4X4, true);
        let mut rng = Generator::from_seed(3);
        let mut twin = rng;
        let mut s = env.reset(&mut rng);
        twin.random();
        assert_eq!(s, 0);
        for k in 0..500 {
            env.step(&mut s, k % 4, &mut rng);
            twin.random();
            assert_eq!(rng, twin);
        }
    }

    #[test]
    fn several_starts_are_equally_likely() {
        let env = lake(&["SFS", "FFS", "HFG"], false);
        assert_eq!(env.starts(), &[0, 2, 5]);
        let mut rng = Generator::from_seed(9);
        let mut counts = [0usize; 9];
        for _ in 0..3000 {
            counts[env.reset(&mut rng) as usize] += 1;
        }
        for s in [0, 2, 5] {
            assert!((800..1200).contains(&counts[s]), "{counts:?}");
        }
    }

    #[test]
    fn bad_success_rates_are_refused() {
        for bad in [-0.1, 1.5, f64::NAN] {
            let c = Config { success_rate: Num::py(bad), ..Config::default() };
            assert!(FrozenLake::new(Map::named("4x4").unwrap(), c).is_err());
        }
    }

    #[test]
    fn a_float32_success_rate_makes_float32_probabilities_summed_in_float32() {
        let rate = Num::new(f64::from(1.0f32 / 3.0), Ty::F32);
        let c = Config { success_rate: rate, ..Config::default() };
        assert_eq!(c.fail_rate(), Num::new(f64::from((1.0 - 1.0f32 / 3.0) / 2.0), Ty::F32));
        let env = FrozenLake::new(Map::named("4x4").unwrap(), c).unwrap();
        assert_eq!(env.model().sums(), Ty::F32);
        // float32 sums of P[0][0]: 0.3333333, 0.6666666, 0.99999994 (NumPy's cumsum).
        let fail = (1.0 - 1.0f32 / 3.0) / 2.0;
        let totals = [fail, fail + 1.0 / 3.0, fail + 1.0 / 3.0 + fail];
        assert_eq!(totals[2], 1.0 - f32::EPSILON / 2.0);
        let b = env.model().branches(0, LEFT);
        // A draw just below the first total in float64 that rounds up to it in float32 is
        // not below it: the second branch, where float64 sums would take the first.
        let u = f64::from(totals[0]) - 1e-9;
        assert_eq!(u as f32, totals[0]);
        assert_eq!(first_branch_for(&env, 0, LEFT, u), b[1]);
        // A draw that rounds to the last total exceeds no total: the first branch.
        assert_eq!(first_branch_for(&env, 0, LEFT, f64::from(totals[2]) + 1e-9), b[0]);
        // The same lake in float64 takes the first, then the third.
        let wide = FrozenLake::new(Map::named("4x4").unwrap(), Config { success_rate: Num::py(rate.value), ..c });
        let wide = wide.unwrap();
        assert_eq!(first_branch_for(&wide, 0, LEFT, u), wide.model().branches(0, LEFT)[0]);
        assert_eq!(first_branch_for(&wide, 0, LEFT, f64::from(totals[2]) + 1e-9), wide.model().branches(0, LEFT)[2]);
    }

    /// The branch [`FrozenLake::step`] takes from `s` with action `a` when the draw is `u`
    /// (rounded down to a multiple of 2^-53, the values `random()` gives).
    fn first_branch_for(env: &FrozenLake, s: u32, a: usize, u: f64) -> Branch {
        let mut rng = generator_drawing(u);
        let mut state = s;
        let b = env.step(&mut state, a, &mut rng);
        assert_eq!(state, b.next);
        b
    }

    /// A generator whose next `random()` is `u` rounded down to a multiple of 2^-53 (a
    /// seed that draws a given float32's neighbourhood takes some 10^8 tries to find): the
    /// PCG64 state whose next output is that draw's bits, one LCG step back.
    fn generator_drawing(u: f64) -> Generator {
        let bits = (u * 9_007_199_254_740_992.0) as u64;
        // A state with its top six bits 0 (no rotation) and its high half 0 outputs its low half.
        let next = u128::from(bits << 11);
        let mut inverse = MULTIPLIER;
        for _ in 0..7 {
            inverse = inverse.wrapping_mul(2u128.wrapping_sub(MULTIPLIER.wrapping_mul(inverse)));
        }
        let inc = 1;
        let state = next.wrapping_sub(inc).wrapping_mul(inverse);
        let mut rng = Generator::new(Pcg64 { state, inc, has_uint32: false, uinteger: 0 });
        let mut probe = rng;
        assert_eq!(probe.random(), bits as f64 / 9_007_199_254_740_992.0);
        rng.bit_generator.has_uint32 = false;
        rng
    }

    #[test]
    fn random_maps_have_paths_and_are_checked() {
        let mut rng = Generator::from_seed(0);
        for size in 2..12 {
            let m = generate_random_map(size, 0.6, &mut rng).unwrap();
            assert_eq!((m.nrow(), m.ncol()), (size, size));
            assert!(has_path(m.tiles(), size));
            assert_eq!(m.tile(0, 0), Tile::Start);
            assert_eq!(m.tile(size - 1, size - 1), Tile::Goal);
        }
        assert_eq!(generate_random_map(1, 0.8, &mut rng), Err(RandomMapError::Size(1)));
        assert_eq!(generate_random_map(4, 0.0, &mut rng), Err(RandomMapError::NeverValid));
        assert!(matches!(generate_random_map(4, -0.5, &mut rng), Err(RandomMapError::Frozen(_))));
        let stopped = generate_random_map_with(30, 0.3, &mut rng, |n| n < 5).unwrap();
        assert!(stopped.is_none());
    }

    #[test]
    fn has_path_needs_side_by_side_steps() {
        use Tile::*;
        assert!(!has_path(&[Start, Hole, Hole, Goal], 2));
        assert!(has_path(&[Start, Frozen, Hole, Goal], 2));
        assert!(!has_path(&[Start, Frozen, Hole, Hole, Hole, Frozen, Frozen, Frozen, Goal], 3));
    }

    #[test]
    fn ansi_marks_the_agent() {
        let env = lake(&MAP_4X4, true);
        assert_eq!(env.ansi(0, None), "\n\x1b[41mS\x1b[0mFFF\nFHFH\nFFFH\nHFFG\n");
        assert!(env.ansi(5, Some(DOWN)).starts_with("  (Down)\nSFFF\nF\x1b[41mH\x1b[0mFH\n"));
    }
}
