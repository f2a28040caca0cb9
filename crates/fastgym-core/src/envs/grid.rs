//! What the grid worlds share: a tabular transition model ([`Model`], Gymnasium's `P`), the
//! state of an episode (`s`, `lastaction`), the `{"prob": p}` info, and their fields as the
//! bindings read them.

use super::describe::{Field, Value};
use super::num::{Num, Ty};
use super::Outcome;
use crate::error::{Error, Result};
use crate::rng::Generator;

/// Where a branch's probability comes from ([`Branch::prob_tag`]): the certain 1.0, a
/// `success_rate`, or the fail rate `(1 - success_rate) / 2`.
pub const PROB_CERTAIN: u8 = 0;
pub const PROB_SUCCESS: u8 = 1;
pub const PROB_FAIL: u8 = 2;

/// One possible outcome of an action: Gymnasium's `(prob, next_state, reward, terminated)`,
/// with two tags the bindings use to hand Python the very objects Gymnasium's `P` holds
/// (what they mean is the env's: constants of its own file).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Branch {
    pub prob: f64,
    pub next: u32,
    pub reward: f64,
    pub terminated: bool,
    pub reward_tag: u8,
    pub prob_tag: u8,
}

/// A tabular transition model `P[s][a]`: for every state and action the branches, in the
/// order Gymnasium lists them.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    n_states: usize,
    n_actions: usize,
    /// Branches of `(s, a)` are `branches[offsets[s * n_actions + a]..offsets[.. + 1]]`.
    offsets: Vec<u32>,
    branches: Vec<Branch>,
    /// The float type a draw sums the probabilities in ([`Model::summed_in`]).
    sums: Ty,
}

impl Model {
    /// Builds the model, asking `fill(s, a, out)` to push the branches of each `(s, a)` in
    /// turn (at least one each, probabilities as Gymnasium writes them).
    pub fn build(n_states: usize, n_actions: usize, mut fill: impl FnMut(usize, usize, &mut Vec<Branch>)) -> Model {
        let mut offsets = Vec::with_capacity(n_states * n_actions + 1);
        let mut branches = Vec::with_capacity(n_states * n_actions);
        offsets.push(0);
        for s in 0..n_states {
            for a in 0..n_actions {
                let before = branches.len();
                fill(s, a, &mut branches);
                assert!(branches.len() > before, "every action has an outcome (state {s}, action {a})");
                offsets.push(branches.len() as u32);
            }
        }
        Model { n_states, n_actions, offsets, branches, sums: Ty::F64 }
    }

    /// The model with its draws summing the probabilities in `ty` (`Ty::F32` or `Ty::F16`;
    /// anything else is float64, the default): the dtype of Gymnasium's
    /// `np.asarray(probs)` when the probabilities are NumPy floats of that type, in which
    /// `np.cumsum` adds them and NumPy compares the running totals with the draw (the
    /// Python float drawn is rounded to that type first, as NEP 50 has it). The branches'
    /// probabilities must already be values of that type.
    pub fn summed_in(mut self, ty: Ty) -> Model {
        self.sums = match ty {
            Ty::F32 | Ty::F16 => ty,
            _ => Ty::F64,
        };
        self
    }

    /// The float type draws sum the probabilities in.
    pub fn sums(&self) -> Ty {
        self.sums
    }

    pub fn n_states(&self) -> usize {
        self.n_states
    }

    pub fn n_actions(&self) -> usize {
        self.n_actions
    }

    /// The branches of `(s, a)`: Gymnasium's `P[s][a]`.
    #[inline(always)]
    pub fn branches(&self, s: usize, a: usize) -> &[Branch] {
        let k = s * self.n_actions + a;
        &self.branches[self.offsets[k] as usize..self.offsets[k + 1] as usize]
    }

    /// Every branch of the model, state by state and action by action.
    pub fn all_branches(&self) -> &[Branch] {
        &self.branches
    }

    /// Draws a branch of `(s, a)` as Gymnasium's `categorical_sample` does:
    /// `np.argmax(np.cumsum(probs) > np_random.random())`, the first branch whose running
    /// total exceeds one `random()` draw, or the first branch when none does (the sums and
    /// the comparison in float64, or in the type of [`Model::summed_in`]).
    #[inline(always)]
    pub fn sample(&self, s: usize, a: usize, rng: &mut Generator) -> &Branch {
        let branches = self.branches(s, a);
        let u = rng.random();
        if self.sums != Ty::F64 {
            return first_above_narrow(branches, u, self.sums);
        }
        let mut acc = 0.0;
        for b in branches {
            acc += b.prob;
            if acc > u {
                return b;
            }
        }
        &branches[0]
    }

    /// A step on the model: draws a branch of `P[state][action]` ([`Model::sample`]), moves
    /// `state` to its next state and returns it.
    #[inline(always)]
    pub fn step(&self, state: &mut u32, action: usize, rng: &mut Generator) -> Branch {
        let b = *self.sample(*state as usize, action, rng);
        *state = b.next;
        b
    }
}

/// [`Model::sample`]'s choice when NumPy sums the probabilities in float32 or float16
/// (`ty`): each running total rounded to `ty` (a half's sum is computed in float32 and
/// rounded, as NumPy adds halves), compared with the draw `u` rounded to `ty`.
#[cold]
fn first_above_narrow(branches: &[Branch], u: f64, ty: Ty) -> &Branch {
    let (u, mut acc) = (Num::new(u, Ty::PyFloat), Num::new(0.0, ty));
    for b in branches {
        acc = acc + Num::new(b.prob, ty);
        if acc.gt(u) {
            return b;
        }
    }
    &branches[0]
}

/// The state of a grid world's episode: Gymnasium's `s` and `lastaction`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct GridState {
    pub s: u32,
    pub lastaction: Option<u8>,
}

/// A grid world's info, `{"prob": p}`, with what the reward is besides: `prob` in the type
/// Gymnasium's has (a reset's int 1, a Python float, or the type of a `success_rate` and
/// what it computes: an int, a NumPy float32, ...), and the branch's reward tag (an env
/// whose rewards are objects of its own says which by it).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ProbInfo {
    pub prob: f64,
    pub prob_ty: Ty,
    pub reward_tag: u8,
}

/// The types of the probabilities of an env whose probabilities are all Python floats, by
/// [`Branch::prob_tag`] ([`GridState::step`]'s `prob_types`).
pub const PYTHON_FLOAT_PROBS: [Ty; 3] = [Ty::PyFloat; 3];

impl ProbInfo {
    /// A reset's info: the int 1.
    pub const RESET: ProbInfo = ProbInfo { prob: 1.0, prob_ty: Ty::PyInt, reward_tag: 0 };

    /// Gymnasium's `prob` as a value.
    pub fn prob_value(&self) -> Value {
        Num::new(self.prob, self.prob_ty).to_value()
    }

    /// The info's one field, `prob`.
    pub const FIELDS: &'static [Field<ProbInfo>] =
        &[Field { name: "prob", get: ProbInfo::prob_value, set: super::describe::read_only }];
}

impl GridState {
    /// The state of a new episode that starts at `s`.
    #[inline(always)]
    pub fn start(s: u32) -> GridState {
        GridState { s, lastaction: None }
    }

    /// The step of a grid world on `model`: a branch of
    /// `P[s][action]` drawn and taken, the action kept as the last. The info's `prob` has
    /// the type `prob_types` gives the branch's [`Branch::prob_tag`] ([`PROB_CERTAIN`],
    /// [`PROB_SUCCESS`], [`PROB_FAIL`]).
    #[inline(always)]
    pub fn step(
        &mut self,
        model: &Model,
        action: u8,
        rng: &mut Generator,
        prob_types: &[Ty; 3],
    ) -> (Outcome, ProbInfo) {
        let b = model.step(&mut self.s, usize::from(action), rng);
        self.lastaction = Some(action);
        let info =
            ProbInfo { prob: b.prob, prob_ty: prob_types[usize::from(b.prob_tag).min(2)], reward_tag: b.reward_tag };
        (Outcome { reward: b.reward, terminated: b.terminated, truncated: false }, info)
    }
}

/// The state fields of a grid world with `n_actions` actions: `s` (checked against the grid
/// by [`check_grid_state`]), then `lastaction`.
macro_rules! grid_state_fields {
    ($n_actions:expr) => {
        &[
            $crate::envs::Field {
                name: "s",
                get: |s| $crate::envs::Value::Int(i64::from(s.s)),
                set: |s, v| {
                    s.s = v.to_index("s", u32::MAX as usize)? as u32;
                    Ok(())
                },
            },
            $crate::lastaction_field!($n_actions),
        ]
    };
}
pub(crate) use grid_state_fields;

/// `s` must be a state of a grid of `n` states.
pub fn check_grid_state(s: &GridState, n: usize) -> Result<()> {
    if s.s as usize >= n {
        return Err(Error::Value(format!("s={} is not a state: expected an integer in 0..{n}", s.s)));
    }
    Ok(())
}

/// `P` of a [`Model`] as a value, `prob` and `reward` of each branch as `value` gives them.
pub fn model_value(model: &Model, value: impl Fn(&Branch) -> (Value, Value)) -> Value {
    Value::List(
        (0..model.n_states())
            .map(|s| {
                Value::List(
                    (0..model.n_actions())
                        .map(|a| {
                            Value::List(
                                model
                                    .branches(s, a)
                                    .iter()
                                    .map(|b| {
                                        let (prob, reward) = value(b);
                                        Value::List(vec![
                                            prob,
                                            Value::Int(i64::from(b.next)),
                                            reward,
                                            Value::Bool(b.terminated),
                                        ])
                                    })
                                    .collect(),
                            )
                        })
                        .collect(),
                )
            })
            .collect(),
    )
}
