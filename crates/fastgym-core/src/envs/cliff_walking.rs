//! CliffWalking-v1 and CliffWalkingSlippery-v1, as Gymnasium 1.4 builds and plays them
//! (Sutton & Barto, Example 6.6).
//!
//! A 4 x 12 grid: the agent starts at the bottom-left corner and walks to the bottom-right
//! one; the tiles between them are a cliff, and stepping onto it costs [`CLIFF_REWARD`]
//! and sends the agent back to the start. Every other step costs [`STEP_REWARD`]. On the
//! slippery grid a move goes the intended way or to either side of it, a third each.
//!
//! As the other grid worlds, the env is its transition model ([`Model`], Gymnasium's `P`), and a step
//! draws a branch of it with Gymnasium's `categorical_sample`: one `random()` per step.

use super::describe::{Described, Field, Value};
use super::grid::{
    check_grid_state, grid_state_fields, model_value, Branch, GridState, Model, ProbInfo, PYTHON_FLOAT_PROBS,
};
use super::{Env, Outcome};
use crate::error::Result;
use crate::render::cliff_walking::cliff_walking_frame;
use crate::render::Canvas;
use crate::rng::Generator;
use std::sync::Arc;

/// The actions, numbered as Gymnasium numbers them.
pub const UP: usize = 0;
pub const RIGHT: usize = 1;
pub const DOWN: usize = 2;
pub const LEFT: usize = 3;
pub const N_ACTIONS: usize = 4;
/// The `(row, column)` step each action takes.
pub const MOVES: [(i64, i64); N_ACTIONS] = [(-1, 0), (0, 1), (1, 0), (0, -1)];

/// The grid's shape.
pub const N_ROWS: usize = 4;
pub const N_COLS: usize = 12;
pub const N_STATES: usize = N_ROWS * N_COLS;
/// The start, bottom-left, and the goal, bottom-right.
pub const START_ROW: usize = N_ROWS - 1;
pub const START_COL: usize = 0;
pub const START: usize = START_ROW * N_COLS + START_COL;
pub const GOAL_ROW: usize = N_ROWS - 1;
pub const GOAL_COL: usize = N_COLS - 1;
pub const GOAL: usize = GOAL_ROW * N_COLS + GOAL_COL;
/// The cliff: the bottom row between the start and the goal.
pub const CLIFF_ROW: usize = N_ROWS - 1;
pub const CLIFF_COLS: std::ops::RangeInclusive<usize> = 1..=N_COLS - 2;

/// What a step costs, and what stepping onto the cliff costs instead.
pub const STEP_REWARD: i64 = -1;
pub const CLIFF_REWARD: i64 = -100;
/// Branch reward tags: an ordinary step, or a fall.
pub const REWARD_STEP: u8 = 0;
pub const REWARD_CLIFF: u8 = 1;

/// Whether `(row, col)` is on the cliff.
#[inline(always)]
pub fn is_cliff(row: usize, col: usize) -> bool {
    row == CLIFF_ROW && CLIFF_COLS.contains(&col)
}

/// The grid and its transition model.
#[derive(Clone, Debug, PartialEq)]
pub struct CliffWalking {
    slippery: bool,
    model: Model,
}

impl Default for CliffWalking {
    fn default() -> Self {
        CliffWalking::new(false)
    }
}

impl CliffWalking {
    /// Builds the model as Gymnasium builds `P`: for each move (or, slippery, for the moves
    /// to its left, itself and to its right, each `1 / 3`) the tile it leads to, kept in the
    /// grid; a cliff tile sends the agent to the start.
    pub fn new(slippery: bool) -> CliffWalking {
        let model = Model::build(N_STATES, N_ACTIONS, |s, a, out| {
            let (row, col) = ((s / N_COLS) as i64, (s % N_COLS) as i64);
            let moves: &[usize] = if slippery {
                &[(a + N_ACTIONS - 1) % N_ACTIONS, a, (a + 1) % N_ACTIONS]
            } else {
                std::slice::from_ref(&a)
            };
            let prob = 1.0 / moves.len() as f64;
            for &m in moves {
                let (dr, dc) = MOVES[m];
                let r = (row + dr).clamp(0, N_ROWS as i64 - 1) as usize;
                let c = (col + dc).clamp(0, N_COLS as i64 - 1) as usize;
                out.push(if is_cliff(r, c) {
                    Branch {
                        prob,
                        next: START as u32,
                        reward: CLIFF_REWARD as f64,
                        terminated: false,
                        reward_tag: REWARD_CLIFF,
                        prob_tag: 0,
                    }
                } else {
                    Branch {
                        prob,
                        next: (r * N_COLS + c) as u32,
                        reward: STEP_REWARD as f64,
                        terminated: (r, c) == (GOAL_ROW, GOAL_COL),
                        reward_tag: REWARD_STEP,
                        prob_tag: 0,
                    }
                });
            }
        });
        CliffWalking { slippery, model }
    }

    pub fn slippery(&self) -> bool {
        self.slippery
    }

    /// The transition model, Gymnasium's `P`.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The start state. Gymnasium draws it from a distribution that puts everything on
    /// [`START`], which costs one `random()`: drawn here too.
    #[inline(always)]
    pub fn reset(&self, rng: &mut Generator) -> u32 {
        rng.random();
        START as u32
    }

    /// The pure step: draws a branch of `P[state][action]`, moves `state` to its next state
    /// and returns it. `action` must be below [`N_ACTIONS`] and `state` below [`N_STATES`].
    #[inline(always)]
    pub fn step(&self, state: &mut u32, action: usize, rng: &mut Generator) -> Branch {
        self.model.step(state, action, rng)
    }

    /// Gymnasium's `ansi` render: `x` the agent, `T` the goal, `C` the cliff, `o` the rest,
    /// three characters a tile with the row's outer spaces trimmed, and a blank line after.
    pub fn ansi(&self, state: u32) -> String {
        let mut out = String::with_capacity(N_STATES * 3 + N_ROWS + 1);
        for s in 0..N_STATES {
            let (row, col) = (s / N_COLS, s % N_COLS);
            let mark = if s == state as usize {
                'x'
            } else if s == GOAL {
                'T'
            } else if is_cliff(row, col) {
                'C'
            } else {
                'o'
            };
            if col > 0 {
                out.push(' ');
            }
            out.push(mark);
            if col + 1 < N_COLS {
                out.push(' ');
            } else {
                out.push('\n');
            }
        }
        out.push('\n');
        out
    }
}

/// CliffWalking as an [`Env`]: the parameters are the grid (shared between a batch's rows),
/// the state the agent's tile and the last action.
pub struct CliffWalkingEnv;

impl Env for CliffWalkingEnv {
    type Params = Arc<CliffWalking>;
    type State = GridState;
    type Info = ProbInfo;
    crate::toy_text_env_items!();

    #[inline(always)]
    fn reset(p: &Arc<CliffWalking>, rng: &mut Generator, _: &()) -> Result<(GridState, ProbInfo)> {
        Ok((GridState::start(p.reset(rng)), ProbInfo::RESET))
    }

    #[inline(always)]
    fn step(p: &Arc<CliffWalking>, state: &mut GridState, action: u8, rng: &mut Generator) -> (Outcome, ProbInfo) {
        // CliffWalking's probabilities are floats (1.0, or a third).
        state.step(&p.model, action, rng, &PYTHON_FLOAT_PROBS)
    }
}

impl Described for CliffWalkingEnv {
    crate::toy_text_described!("CliffWalking", N_ACTIONS);
    const PARAMS: &'static [Field<Arc<CliffWalking>>] = &[Field {
        name: "is_slippery",
        get: |p| Value::Bool(p.slippery),
        set: |p, v| {
            *p = Arc::new(CliffWalking::new(v.to_bool("is_slippery")?));
            Ok(())
        },
    }];
    const STATE: &'static [Field<GridState>] = grid_state_fields!(N_ACTIONS);
    const INFO: &'static [Field<ProbInfo>] = ProbInfo::FIELDS;

    fn render(_p: &Arc<CliffWalking>, s: &GridState) -> Canvas {
        cliff_walking_frame(s.s as usize)
    }

    /// Gymnasium's rewards are ints.
    #[inline(always)]
    fn reward_value(_p: &Arc<CliffWalking>, _info: &ProbInfo, reward: f64) -> Value {
        Value::Int(reward as i64)
    }

    fn check_state(_p: &Arc<CliffWalking>, s: &GridState) -> Result<()> {
        check_grid_state(s, N_STATES)
    }

    fn ansi(p: &Arc<CliffWalking>, s: &GridState) -> Option<String> {
        Some(p.ansi(s.s))
    }

    fn model(p: &Arc<CliffWalking>) -> Option<Value> {
        Some(model_value(&p.model, |b| (Value::Float(b.prob), Value::Int(b.reward as i64))))
    }
}

crate::toy_text_tabular!(
    CliffWalkingEnv,
    n_obs = |_p| N_STATES,
    n_actions = N_ACTIONS,
    reset = |p, rng| GridState::start(p.reset(rng))
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cliff_sends_the_agent_home() {
        let env = CliffWalking::new(false);
        let b = env.model().branches(START, RIGHT)[0];
        assert_eq!((b.prob, b.next, b.reward, b.terminated), (1.0, START as u32, -100.0, false));
        let b = env.model().branches(GOAL - N_COLS, DOWN)[0];
        assert_eq!((b.next, b.reward, b.terminated), (GOAL as u32, -1.0, true));
        let b = env.model().branches(0, UP)[0];
        assert_eq!((b.next, b.reward), (0, -1.0));
    }

    #[test]
    fn slippery_moves_are_a_third_each_in_gymnasiums_order() {
        let env = CliffWalking::new(true);
        let b = env.model().branches(START, RIGHT);
        // up, right (the cliff), down (the edge: stays)
        let got: Vec<_> = b.iter().map(|b| (b.prob, b.next, b.reward as i64)).collect();
        assert_eq!(got, vec![(1.0 / 3.0, 24, -1), (1.0 / 3.0, 36, -100), (1.0 / 3.0, 36, -1)]);
    }

    #[test]
    fn optimal_path_costs_thirteen() {
        let env = CliffWalking::new(false);
        let mut rng = Generator::from_seed(0);
        let mut s = env.reset(&mut rng);
        let mut total = 0.0;
        for a in std::iter::once(UP).chain(std::iter::repeat_n(RIGHT, 11)).chain(std::iter::once(DOWN)) {
            let o = env.step(&mut s, a, &mut rng);
            total += o.reward;
            assert_eq!(o.terminated, a == DOWN);
        }
        assert_eq!((s as usize, total), (GOAL, -13.0));
    }

    #[test]
    fn ansi_is_gymnasiums() {
        let env = CliffWalking::new(false);
        let row = "o  o  o  o  o  o  o  o  o  o  o  o\n";
        let expected = format!("{row}{row}{row}x  C  C  C  C  C  C  C  C  C  C  T\n\n");
        assert_eq!(env.ansi(START as u32), expected);
    }
}
