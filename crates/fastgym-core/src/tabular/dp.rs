//! Dynamic programming on a finite MDP given as Gymnasium's tabular model
//! `P[s][a] = [(prob, next_state, reward, terminated), ...]` (Sutton & Barto, chapter 4):
//! iterative policy evaluation, policy iteration and value iteration.
//!
//! A backup of action `a` in state `s` is `sum(prob * (reward + gamma * V[next]))` over the
//! entries of `P[s][a]`, with no future value after an entry that terminates: the episode
//! ends there, whatever `V[next]` is. Sweeps update `V` in place, state by state, as the
//! boxed algorithms of Sutton & Barto do, and stop once the largest change in a sweep is
//! below `theta`. Greedy policies take the lowest action among equal values (`np.argmax`).
//!
//! With `gamma = 1` (undiscounted, the return the env's reward threshold measures) a value
//! is finite only when the episode ends with probability one, or earns nothing once it can
//! no longer end. Policy iteration therefore starts from a policy that reaches a terminal
//! transition from every state that can reach one, so that its first evaluation is finite,
//! and only changes an action for one that is better by more than `theta`, so it cannot
//! cycle among equally good policies.

use super::argmax;

/// How far the probabilities of one `P[s][a]` may sum from 1. Float32 probabilities (those
/// of a FrozenLake with a NumPy float32 `success_rate`, in Gymnasium's `P` as in fastgym's)
/// sum to 1 only within float32's rounding, a few 1e-8, which this takes.
pub const PROB_SUM_TOLERANCE: f64 = 1e-6;

/// One entry of `P[s][a]`: `(prob, next_state, reward, terminated)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Entry {
    pub prob: f64,
    pub next: usize,
    pub reward: f64,
    pub terminated: bool,
}

/// What is wrong with a model, naming the entry as `P[state][action][index]`.
#[derive(Clone, Debug, PartialEq)]
pub enum ModelError {
    NoStates,
    NoActions,
    /// `offsets` does not describe `n_states * n_actions` lists of `entries`.
    Layout {
        expected_offsets: usize,
        offsets: usize,
    },
    Empty {
        state: usize,
        action: usize,
    },
    Probability {
        state: usize,
        action: usize,
        index: usize,
        prob: f64,
    },
    Sum {
        state: usize,
        action: usize,
        sum: f64,
    },
    NextState {
        state: usize,
        action: usize,
        index: usize,
        next: usize,
        n_states: usize,
    },
    Reward {
        state: usize,
        action: usize,
        index: usize,
        reward: f64,
    },
}

impl std::fmt::Display for ModelError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            ModelError::NoStates => write!(f, "the model has no states"),
            ModelError::NoActions => write!(f, "the model has no actions"),
            ModelError::Layout { expected_offsets, offsets } => {
                write!(
                    f,
                    "the model's offsets have {offsets} entries, expected {expected_offsets} (states * actions + 1)"
                )
            }
            ModelError::Empty { state, action } => {
                write!(f, "P[{state}][{action}] is empty: each action needs at least one (prob, next_state, reward, terminated)")
            }
            ModelError::Probability { state, action, index, prob } => write!(
                f,
                "P[{state}][{action}][{index}]: probability {prob} is not a probability (expected a finite number >= 0)"
            ),
            ModelError::Sum { state, action, sum } => {
                write!(f, "P[{state}][{action}]: probabilities sum to {sum}, not 1 (within {PROB_SUM_TOLERANCE:e})")
            }
            ModelError::NextState { state, action, index, next, n_states } => write!(
                f,
                "P[{state}][{action}][{index}]: next state {next} is not a state (expected 0 to {})",
                n_states - 1
            ),
            ModelError::Reward { state, action, index, reward } => {
                write!(f, "P[{state}][{action}][{index}]: reward {reward} is not a finite number")
            }
        }
    }
}

impl std::error::Error for ModelError {}

/// A finite MDP: for each state and action, the entries of `P[s][a]`.
#[derive(Clone, Debug, PartialEq)]
pub struct TabularModel {
    n_states: usize,
    n_actions: usize,
    /// `P[s][a]` is `entries[offsets[s * n_actions + a]..offsets[s * n_actions + a + 1]]`.
    offsets: Vec<usize>,
    entries: Vec<Entry>,
}

impl TabularModel {
    /// A model from its lists laid end to end, checked: every list non-empty, every
    /// probability finite and non-negative, each list's summing to 1 within
    /// [`PROB_SUM_TOLERANCE`], every next state a state, every reward finite.
    pub fn new(
        n_states: usize,
        n_actions: usize,
        offsets: Vec<usize>,
        entries: Vec<Entry>,
    ) -> Result<Self, ModelError> {
        if n_states == 0 {
            return Err(ModelError::NoStates);
        }
        if n_actions == 0 {
            return Err(ModelError::NoActions);
        }
        let pairs = n_states * n_actions;
        let bad_layout = offsets.len() != pairs + 1
            || offsets[0] != 0
            || offsets[pairs] != entries.len()
            || offsets.windows(2).any(|w| w[0] > w[1]);
        if bad_layout {
            return Err(ModelError::Layout { expected_offsets: pairs + 1, offsets: offsets.len() });
        }
        for state in 0..n_states {
            for action in 0..n_actions {
                let k = state * n_actions + action;
                let list = &entries[offsets[k]..offsets[k + 1]];
                if list.is_empty() {
                    return Err(ModelError::Empty { state, action });
                }
                let mut sum = 0.0;
                for (index, e) in list.iter().enumerate() {
                    if !(e.prob.is_finite() && e.prob >= 0.0) {
                        return Err(ModelError::Probability { state, action, index, prob: e.prob });
                    }
                    if e.next >= n_states {
                        return Err(ModelError::NextState { state, action, index, next: e.next, n_states });
                    }
                    if !e.reward.is_finite() {
                        return Err(ModelError::Reward { state, action, index, reward: e.reward });
                    }
                    sum += e.prob;
                }
                if (sum - 1.0).abs() > PROB_SUM_TOLERANCE {
                    return Err(ModelError::Sum { state, action, sum });
                }
            }
        }
        Ok(TabularModel { n_states, n_actions, offsets, entries })
    }

    /// A model from `entries(s, a)`, the list `P[s][a]`, checked as [`TabularModel::new`].
    pub fn from_fn(
        n_states: usize,
        n_actions: usize,
        mut entries: impl FnMut(usize, usize) -> Vec<Entry>,
    ) -> Result<Self, ModelError> {
        let mut offsets = Vec::with_capacity(n_states * n_actions + 1);
        let mut all = Vec::new();
        offsets.push(0);
        for s in 0..n_states {
            for a in 0..n_actions {
                all.extend(entries(s, a));
                offsets.push(all.len());
            }
        }
        TabularModel::new(n_states, n_actions, offsets, all)
    }

    pub fn n_states(&self) -> usize {
        self.n_states
    }

    pub fn n_actions(&self) -> usize {
        self.n_actions
    }

    /// `P[s][a]`.
    #[inline(always)]
    pub fn entries(&self, s: usize, a: usize) -> &[Entry] {
        let k = s * self.n_actions + a;
        &self.entries[self.offsets[k]..self.offsets[k + 1]]
    }

    /// The backup `sum(prob * (reward + gamma * V[next]))`, with no `V[next]` after an
    /// entry that terminates.
    #[inline(always)]
    pub fn backup(&self, s: usize, a: usize, v: &[f64], gamma: f64) -> f64 {
        let mut total = 0.0;
        for e in self.entries(s, a) {
            let future = if e.terminated { 0.0 } else { gamma * v[e.next] };
            total += e.prob * (e.reward + future);
        }
        total
    }

    /// `Q[s, a]` for every state and action, flat (`s * n_actions + a`), from `V`.
    pub fn q_from_v(&self, v: &[f64], gamma: f64) -> Vec<f64> {
        let mut q = Vec::with_capacity(self.n_states * self.n_actions);
        for s in 0..self.n_states {
            for a in 0..self.n_actions {
                q.push(self.backup(s, a, v, gamma));
            }
        }
        q
    }
}

/// The discount, the stopping tolerance and the most sweeps one run may take.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    pub gamma: f64,
    /// Stop once a sweep changes no value by `theta` or more.
    pub theta: f64,
    pub max_sweeps: u64,
}

/// Why a run was refused, or stopped.
#[derive(Clone, Debug, PartialEq)]
pub enum SolveError {
    Gamma(f64),
    Theta(f64),
    /// A policy table that is not `n_states * n_actions` long.
    PolicyShape {
        expected: usize,
        got: usize,
    },
    /// A row of a policy table that is not a probability distribution.
    PolicyRow {
        state: usize,
        detail: String,
    },
    /// The values stopped being finite numbers.
    Diverged {
        sweeps: u64,
    },
    /// The caller's stop check said to stop (Ctrl-C), after this many sweeps.
    Interrupted {
        sweeps: u64,
    },
}

impl std::fmt::Display for SolveError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SolveError::Gamma(g) => write!(f, "gamma={g} is not a discount: expected a number in [0, 1]"),
            SolveError::Theta(t) => write!(f, "theta={t} is not a tolerance: expected a finite number >= 0"),
            SolveError::PolicyShape { expected, got } => {
                write!(f, "the policy table has {got} entries, expected {expected} (states * actions)")
            }
            SolveError::PolicyRow { state, detail } => write!(f, "policy at state {state}: {detail}"),
            SolveError::Diverged { sweeps } => write!(
                f,
                "the values overflowed after {sweeps} sweeps: the returns are unbounded (with gamma=1, some \
                 states never end an episode); use gamma < 1"
            ),
            SolveError::Interrupted { sweeps } => write!(f, "interrupted after {sweeps} sweeps"),
        }
    }
}

impl std::error::Error for SolveError {}

impl Settings {
    fn check(&self) -> Result<(), SolveError> {
        if !(self.gamma.is_finite() && (0.0..=1.0).contains(&self.gamma)) {
            return Err(SolveError::Gamma(self.gamma));
        }
        if !(self.theta.is_finite() && self.theta >= 0.0) {
            return Err(SolveError::Theta(self.theta));
        }
        Ok(())
    }
}

/// What a run gives: values, action values, the greedy policy and how it went.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    pub v: Vec<f64>,
    /// `q[s * n_actions + a]`.
    pub q: Vec<f64>,
    /// The greedy action of `q` in each state, ties to the lowest.
    pub policy: Vec<usize>,
    /// Sweeps for value iteration and policy evaluation; evaluations (each followed by an
    /// improvement) for policy iteration.
    pub iterations: u64,
    /// Sweeps over the states, in all.
    pub sweeps: u64,
    /// Whether the last sweep (of the last evaluation) changed no value by `theta` or more,
    /// and, for policy iteration, the last improvement changed no action.
    pub converged: bool,
    /// The largest change in the last sweep.
    pub delta: f64,
}

/// The greedy action of each row of `q` (`np.argmax`, ties to the lowest).
pub fn greedy(q: &[f64], n_actions: usize) -> Vec<usize> {
    q.chunks(n_actions).map(argmax).collect()
}

fn finish(
    model: &TabularModel,
    v: Vec<f64>,
    gamma: f64,
    iterations: u64,
    sweeps: u64,
    converged: bool,
    delta: f64,
) -> Solution {
    let q = model.q_from_v(&v, gamma);
    let policy = greedy(&q, model.n_actions);
    Solution { v, q, policy, iterations, sweeps, converged, delta }
}

/// A stop check for a long run: called between sweeps and every [`STATES_PER_STOP_CHECK`]
/// states within one, true to stop (Ctrl-C).
pub type Stop<'a> = &'a mut dyn FnMut() -> bool;

/// How many states a sweep goes through between two calls of its stop check.
pub const STATES_PER_STOP_CHECK: usize = 1 << 12;

/// Whether to stop inside a sweep, at state `s` (the check asked every
/// [`STATES_PER_STOP_CHECK`] states).
#[inline(always)]
fn stop_at(s: usize, stop: &mut Stop<'_>) -> bool {
    s % STATES_PER_STOP_CHECK == STATES_PER_STOP_CHECK - 1 && (*stop)()
}

fn sweep_done(delta: f64, theta: f64, sweeps: u64) -> Result<bool, SolveError> {
    if !delta.is_finite() {
        return Err(SolveError::Diverged { sweeps });
    }
    Ok(delta < theta || delta == 0.0)
}

/// Value iteration (Sutton & Barto, section 4.4): sweeps of
/// `V[s] = max_a backup(s, a)` from `V = 0` until the largest change is below `theta`.
pub fn value_iteration(model: &TabularModel, settings: &Settings) -> Result<Solution, SolveError> {
    value_iteration_until(model, settings, &mut || false)
}

/// [`value_iteration`] with a stop check (see [`Stop`]): [`SolveError::Interrupted`] if it
/// says to stop.
pub fn value_iteration_until(
    model: &TabularModel,
    settings: &Settings,
    mut stop: Stop<'_>,
) -> Result<Solution, SolveError> {
    settings.check()?;
    let (n, gamma) = (model.n_states, settings.gamma);
    let mut v = vec![0.0; n];
    let (mut sweeps, mut delta, mut converged) = (0, f64::INFINITY, false);
    while sweeps < settings.max_sweeps {
        delta = 0.0;
        for s in 0..n {
            if stop_at(s, &mut stop) {
                return Err(SolveError::Interrupted { sweeps });
            }
            let mut best = f64::NEG_INFINITY;
            for a in 0..model.n_actions {
                best = best.max(model.backup(s, a, &v, gamma));
            }
            delta = delta.max((best - v[s]).abs());
            v[s] = best;
        }
        sweeps += 1;
        if sweep_done(delta, settings.theta, sweeps)? {
            converged = true;
            break;
        }
        if stop() {
            return Err(SolveError::Interrupted { sweeps });
        }
    }
    Ok(finish(model, v, gamma, sweeps, sweeps, converged, delta))
}

/// Checks a policy table: `n_states * n_actions` probabilities, each row finite,
/// non-negative and summing to 1 within [`PROB_SUM_TOLERANCE`].
pub fn check_policy(model: &TabularModel, policy: &[f64]) -> Result<(), SolveError> {
    let na = model.n_actions;
    if policy.len() != model.n_states * na {
        return Err(SolveError::PolicyShape { expected: model.n_states * na, got: policy.len() });
    }
    for (state, row) in policy.chunks(na).enumerate() {
        if let Some(p) = row.iter().find(|p| !(p.is_finite() && **p >= 0.0)) {
            return Err(SolveError::PolicyRow {
                state,
                detail: format!("probability {p} is not a finite number >= 0"),
            });
        }
        let sum: f64 = row.iter().sum();
        if (sum - 1.0).abs() > PROB_SUM_TOLERANCE {
            return Err(SolveError::PolicyRow { state, detail: format!("action probabilities sum to {sum}, not 1") });
        }
    }
    Ok(())
}

/// Sweeps of `V[s] = sum_a pi(a|s) backup(s, a)` (zero-probability actions skipped) from
/// `v` until the largest change is below `theta` or `max_sweeps` sweeps are done. Returns
/// `(sweeps, converged, delta)`.
fn evaluate_in_place(
    model: &TabularModel,
    policy: &[f64],
    settings: &Settings,
    v: &mut [f64],
    stop: &mut Stop<'_>,
) -> Result<(u64, bool, f64), SolveError> {
    let na = model.n_actions;
    let (mut sweeps, mut delta) = (0, f64::INFINITY);
    while sweeps < settings.max_sweeps {
        delta = 0.0;
        for s in 0..model.n_states {
            if stop_at(s, stop) {
                return Err(SolveError::Interrupted { sweeps });
            }
            let mut value = 0.0;
            for (a, &p) in policy[s * na..(s + 1) * na].iter().enumerate() {
                if p > 0.0 {
                    value += p * model.backup(s, a, v, settings.gamma);
                }
            }
            delta = delta.max((value - v[s]).abs());
            v[s] = value;
        }
        sweeps += 1;
        if sweep_done(delta, settings.theta, sweeps)? {
            return Ok((sweeps, true, delta));
        }
        if (*stop)() {
            return Err(SolveError::Interrupted { sweeps });
        }
    }
    Ok((sweeps, false, delta))
}

/// Iterative policy evaluation (Sutton & Barto, section 4.1) of `policy`, a table of
/// action probabilities `policy[s * n_actions + a]`, from `V = 0`.
pub fn policy_evaluation(model: &TabularModel, policy: &[f64], settings: &Settings) -> Result<Solution, SolveError> {
    policy_evaluation_until(model, policy, settings, &mut || false)
}

/// [`policy_evaluation`] with a stop check (see [`Stop`]).
pub fn policy_evaluation_until(
    model: &TabularModel,
    policy: &[f64],
    settings: &Settings,
    mut stop: Stop<'_>,
) -> Result<Solution, SolveError> {
    settings.check()?;
    check_policy(model, policy)?;
    let mut v = vec![0.0; model.n_states];
    let (sweeps, converged, delta) = evaluate_in_place(model, policy, settings, &mut v, &mut stop)?;
    Ok(finish(model, v, settings.gamma, sweeps, sweeps, converged, delta))
}

/// A deterministic policy as a table of probabilities.
fn one_hot(actions: &[usize], n_actions: usize) -> Vec<f64> {
    let mut table = vec![0.0; actions.len() * n_actions];
    for (s, &a) in actions.iter().enumerate() {
        table[s * n_actions + a] = 1.0;
    }
    table
}

/// A policy that ends the episode with probability one from every state that some policy
/// can end it from: states are taken in order of how few steps they need to reach a
/// terminal entry (with positive probability), each given an action that leads, with
/// positive probability, to a state taken before it. Other states get action 0.
// The state index `s` names the model's rows as well as the vector's.
#[allow(clippy::needless_range_loop)]
pub fn ending_policy(model: &TabularModel) -> Vec<usize> {
    let (n, na) = (model.n_states, model.n_actions);
    let mut action: Vec<Option<usize>> = vec![None; n];
    let mut queue = Vec::new();
    // Who reaches each state, and with which action.
    let mut preds: Vec<Vec<(usize, usize)>> = vec![Vec::new(); n];
    for s in 0..n {
        for a in 0..na {
            for e in model.entries(s, a) {
                if e.prob > 0.0 {
                    if e.terminated {
                        if action[s].is_none() {
                            action[s] = Some(a);
                            queue.push(s);
                        }
                    } else {
                        preds[e.next].push((s, a));
                    }
                }
            }
        }
    }
    let mut head = 0;
    while head < queue.len() {
        let t = queue[head];
        head += 1;
        for &(s, a) in &preds[t] {
            if action[s].is_none() {
                action[s] = Some(a);
                queue.push(s);
            }
        }
    }
    action.into_iter().map(|a| a.unwrap_or(0)).collect()
}

/// The states from which `policy` (a probability table) never reaches a terminal entry:
/// with `gamma = 1`, their returns do not converge unless they earn nothing.
// The state index `s` names the model's rows as well as the vector's.
#[allow(clippy::needless_range_loop)]
pub fn never_ending_states(model: &TabularModel, policy: &[f64]) -> Vec<usize> {
    let (n, na) = (model.n_states, model.n_actions);
    let mut ends = vec![false; n];
    let mut queue = Vec::new();
    let mut preds: Vec<Vec<usize>> = vec![Vec::new(); n];
    for s in 0..n {
        for a in 0..na {
            if policy.get(s * na + a).copied().unwrap_or(0.0) <= 0.0 {
                continue;
            }
            for e in model.entries(s, a) {
                if e.prob > 0.0 {
                    if e.terminated {
                        if !ends[s] {
                            ends[s] = true;
                            queue.push(s);
                        }
                    } else {
                        preds[e.next].push(s);
                    }
                }
            }
        }
    }
    let mut head = 0;
    while head < queue.len() {
        let t = queue[head];
        head += 1;
        for &s in &preds[t] {
            if !ends[s] {
                ends[s] = true;
                queue.push(s);
            }
        }
    }
    (0..n).filter(|&s| !ends[s]).collect()
}

/// Policy iteration (Sutton & Barto, section 4.3): evaluate the policy (in place, warm
/// from the last values), make it greedy, and repeat until no action changes, at most
/// `max_rounds` times. It starts from [`ending_policy`] and changes an action only for one
/// whose value is higher by more than `theta`. The returned `policy` is the greedy policy
/// of the final `q` (ties to the lowest action), `v` the values of the last policy evaluated.
pub fn policy_iteration(model: &TabularModel, settings: &Settings, max_rounds: u64) -> Result<Solution, SolveError> {
    policy_iteration_until(model, settings, max_rounds, &mut || false)
}

/// [`policy_iteration`] with a stop check (see [`Stop`]).
pub fn policy_iteration_until(
    model: &TabularModel,
    settings: &Settings,
    max_rounds: u64,
    mut stop: Stop<'_>,
) -> Result<Solution, SolveError> {
    settings.check()?;
    let (n, na, gamma) = (model.n_states, model.n_actions, settings.gamma);
    let mut actions = ending_policy(model);
    let mut v = vec![0.0; n];
    let (mut rounds, mut sweeps, mut delta) = (0, 0, f64::INFINITY);
    let mut q_row = vec![0.0; na];
    let mut converged = false;
    while rounds < max_rounds {
        let (k, evaluated, d) = match evaluate_in_place(model, &one_hot(&actions, na), settings, &mut v, &mut stop) {
            Err(SolveError::Interrupted { sweeps: k }) => return Err(SolveError::Interrupted { sweeps: sweeps + k }),
            r => r?,
        };
        rounds += 1;
        sweeps += k;
        delta = d;
        if !evaluated {
            break;
        }
        let mut stable = true;
        for s in 0..n {
            if stop_at(s, &mut stop) {
                return Err(SolveError::Interrupted { sweeps });
            }
            for (a, q) in q_row.iter_mut().enumerate() {
                *q = model.backup(s, a, &v, gamma);
            }
            let best = argmax(&q_row);
            if q_row[best] > q_row[actions[s]] + settings.theta {
                actions[s] = best;
                stable = false;
            }
        }
        if stable {
            converged = true;
            break;
        }
    }
    Ok(finish(model, v, gamma, rounds, sweeps, converged, delta))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envs::taxi::{self, Params, Taxi};
    use crate::rng::Generator;

    /// A corridor 0 - 1 - 2 - goal: action 1 moves right (terminating from 2, reward 1),
    /// action 0 stays put; every step costs `cost`.
    fn corridor(cost: f64) -> TabularModel {
        TabularModel::from_fn(3, 2, |s, a| {
            let e = if a == 1 {
                Entry { prob: 1.0, next: (s + 1).min(2), reward: if s == 2 { 1.0 } else { -cost }, terminated: s == 2 }
            } else {
                Entry { prob: 1.0, next: s, reward: -cost, terminated: false }
            };
            vec![e]
        })
        .unwrap()
    }

    fn settings(gamma: f64) -> Settings {
        Settings { gamma, theta: 1e-12, max_sweeps: 100_000 }
    }

    #[test]
    fn value_iteration_solves_the_corridor() {
        let sol = value_iteration(&corridor(0.5), &settings(1.0)).unwrap();
        assert!(sol.converged);
        assert_eq!(sol.policy, vec![1, 1, 1]);
        assert_eq!(sol.v, vec![0.0, 0.5, 1.0]);
        let discounted = value_iteration(&corridor(0.0), &settings(0.5)).unwrap();
        assert!((discounted.v[0] - 0.25).abs() < 1e-12);
    }

    #[test]
    fn policy_iteration_agrees_with_value_iteration() {
        let taxi = Taxi::new(Params::default()).unwrap().model().unwrap();
        let vi = value_iteration(&taxi, &settings(1.0)).unwrap();
        let pi = policy_iteration(&taxi, &settings(1.0), 1000).unwrap();
        assert!(vi.converged && pi.converged);
        let worst = vi.v.iter().zip(&pi.v).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-9, "{worst}");
        assert_eq!(vi.policy, pi.policy);
    }

    #[test]
    fn taxis_optimal_expected_return_is_7_93() {
        // Gymnasium's registration comments "optimum = 8.46", a figure from older versions
        // of Taxi: with today's 300 start states, the best expected return is 7.93.
        let env = Taxi::new(Params::default()).unwrap();
        let sol = value_iteration(&env.model().unwrap(), &settings(1.0)).unwrap();
        let start: f64 = env.initial_state_distrib().iter().zip(&sol.v).map(|(p, v)| p * v).sum();
        assert!((start - 7.93).abs() < 1e-9, "{start}");
        // Playing the greedy policy gets about that much.
        let mut rng = Generator::from_seed(0);
        let mut total = 0.0;
        let episodes = 3000;
        for _ in 0..episodes {
            let mut s = env.reset(&mut rng);
            loop {
                let a = sol.policy[s.s as usize];
                let t = env.step_taxi(&mut s, a, &mut rng);
                total += f64::from(t.reward);
                if t.terminated {
                    break;
                }
            }
        }
        assert!((total / episodes as f64 - start).abs() < 0.2);
        assert_eq!(taxi::N_STATES, sol.v.len());
    }

    #[test]
    fn evaluation_of_a_stochastic_policy() {
        let m = corridor(0.0);
        // Right with probability 1/2 from every state: each state takes 2 steps on average
        // to move on, and the goal pays 1, so every value is 1.
        let sol = policy_evaluation(&m, &[0.5; 6], &settings(1.0)).unwrap();
        assert!(sol.v.iter().all(|v| (v - 1.0).abs() < 1e-9));
    }

    #[test]
    fn never_ending_policies_are_found_and_do_not_converge() {
        let m = corridor(1.0);
        let stay = [1.0, 0.0, 1.0, 0.0, 1.0, 0.0];
        assert_eq!(never_ending_states(&m, &stay), vec![0, 1, 2]);
        let sol = policy_evaluation(&m, &stay, &Settings { max_sweeps: 50, ..settings(1.0) }).unwrap();
        assert!(!sol.converged);
        assert_eq!(sol.v[0], -50.0);
        assert_eq!(ending_policy(&m), vec![1, 1, 1]);
    }

    #[test]
    fn bad_models_are_refused_with_the_entry_named() {
        let e = |prob, next| Entry { prob, next, reward: 0.0, terminated: false };
        let one = |entries: Vec<Entry>| TabularModel::new(1, 1, vec![0, entries.len()], entries);
        assert_eq!(one(vec![e(0.5, 0)]), Err(ModelError::Sum { state: 0, action: 0, sum: 0.5 }));
        assert!(matches!(one(vec![e(f64::NAN, 0)]), Err(ModelError::Probability { .. })));
        assert!(matches!(one(vec![e(1.0, 3)]), Err(ModelError::NextState { next: 3, .. })));
        assert!(matches!(one(vec![]), Err(ModelError::Empty { .. })));
        let bad_reward = Entry { reward: f64::INFINITY, ..e(1.0, 0) };
        assert!(matches!(one(vec![bad_reward]), Err(ModelError::Reward { .. })));
        assert!(ModelError::Sum { state: 2, action: 1, sum: 0.5 }.to_string().starts_with("P[2][1]"));
        let m = corridor(0.0);
        assert_eq!(value_iteration(&m, &Settings { gamma: 1.5, ..settings(1.0) }), Err(SolveError::Gamma(1.5)));
        assert!(matches!(policy_evaluation(&m, &[0.5; 5], &settings(1.0)), Err(SolveError::PolicyShape { .. })));
    }

    #[test]
    fn diverging_values_are_an_error() {
        let m =
            TabularModel::from_fn(1, 1, |_, _| vec![Entry { prob: 1.0, next: 0, reward: 1e308, terminated: false }])
                .unwrap();
        assert!(matches!(value_iteration(&m, &settings(1.0)), Err(SolveError::Diverged { .. })));
    }
}
