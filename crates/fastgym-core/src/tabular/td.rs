//! Temporal-difference learning (Sutton & Barto, chapter 6): TD(0) prediction, SARSA,
//! Q-learning and Expected SARSA, one step at a time on any [`DiscreteEnv`].
//!
//! As the Monte Carlo algorithms, each is a resumable object: [`TdControl::run`] plays `n`
//! more episodes, and a run cut into pieces (even in the middle of an episode, with
//! [`TdControl::run_for`]) gives the same numbers as one call. The env draws from its own
//! NumPy-identical generator exactly what it draws in Python; the agent draws its
//! epsilon-greedy choices (the lecture's `rng.choice(n, p=...)`) and a prediction policy's
//! actions from another. A Python loop making the same draws in the same order, with the
//! same floating-point operations in the same order, reproduces every value bit for bit.
//!
//! The update of each step, with `Q(S', .)` read *before* the update:
//!
//! | method         | target                                                      |
//! |----------------|-------------------------------------------------------------|
//! | TD(0)          | `R + gamma V(S')`                                           |
//! | SARSA          | `R + gamma Q(S', A')`, `A'` drawn epsilon-greedily first    |
//! | Q-learning     | `R + gamma max_a Q(S', a)` (`Q(S', argmax)`)                |
//! | Expected SARSA | `R + gamma sum_a pi(a\|S') Q(S', a)`, summed `a = 0, 1, ...` |
//!
//! then `X(S) <- X(S) + alpha (target - X(S))`. A terminal step's target is `R` alone (the
//! value of a terminal state is 0, whatever the initial values). A step cut off by the
//! time limit (truncated, not terminated) still bootstraps from `S'`, as the episode did
//! not end there; SARSA draws `A'` for it (then the episode stops), the others draw nothing.
//! The next action of Q-learning and Expected SARSA is chosen after the update.

use super::argmax;
use super::mc::EpsilonGreedy;
use crate::envs::DiscreteEnv;
use crate::rng::Generator;

/// Which action values a control method bootstraps from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// On-policy TD control: the next action actually taken.
    Sarsa,
    /// Off-policy TD control: the greedy action.
    QLearning,
    /// The expectation under the epsilon-greedy policy.
    ExpectedSarsa,
}

impl Method {
    pub const ALL: [Method; 3] = [Method::Sarsa, Method::QLearning, Method::ExpectedSarsa];

    /// The name the Python API uses.
    pub fn name(self) -> &'static str {
        match self {
            Method::Sarsa => "sarsa",
            Method::QLearning => "q_learning",
            Method::ExpectedSarsa => "expected_sarsa",
        }
    }

    pub fn from_name(name: &str) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// Why an algorithm refused its settings.
#[derive(Clone, Debug, PartialEq)]
pub enum TdError {
    Alpha(f64),
    Gamma(f64),
    Epsilon(f64),
    InitialValue(f64),
    /// A time limit of zero steps.
    MaxSteps,
    /// The env has no actions or no observations.
    EmptyEnv,
    /// A prediction policy that does not fit the env or is not a policy.
    Policy(String),
}

impl std::fmt::Display for TdError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TdError::Alpha(a) => write!(f, "the step size alpha must be a number in (0, 1], got {a}"),
            TdError::Gamma(g) => write!(f, "gamma must be a number in [0, 1], got {g}"),
            TdError::Epsilon(e) => write!(f, "epsilon must be a number in [0, 1], got {e}"),
            TdError::InitialValue(v) => write!(f, "initial_value must be a finite number, got {v}"),
            TdError::MaxSteps => write!(f, "a time limit must allow at least one step"),
            TdError::EmptyEnv => write!(f, "the env needs at least one observation and one action"),
            TdError::Policy(why) => write!(f, "{why}"),
        }
    }
}

impl std::error::Error for TdError {}

/// What every algorithm here is given.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// The step size, in (0, 1].
    pub alpha: f64,
    /// The discount, in [0, 1].
    pub gamma: f64,
    /// Every estimate before its first update (terminal states still count as 0).
    pub initial_value: f64,
    /// Truncate an episode after this many steps (the env's time limit).
    pub max_steps: Option<u64>,
}

impl Settings {
    pub fn check(&self) -> Result<(), TdError> {
        if !(self.alpha > 0.0 && self.alpha <= 1.0) {
            return Err(TdError::Alpha(self.alpha));
        }
        if !(0.0..=1.0).contains(&self.gamma) {
            return Err(TdError::Gamma(self.gamma));
        }
        if !self.initial_value.is_finite() {
            return Err(TdError::InitialValue(self.initial_value));
        }
        if self.max_steps == Some(0) {
            return Err(TdError::MaxSteps);
        }
        Ok(())
    }
}

fn check_env<E: DiscreteEnv>(env: &E) -> Result<(), TdError> {
    if env.n_obs() == 0 || env.n_actions() == 0 {
        return Err(TdError::EmptyEnv);
    }
    Ok(())
}

/// The sum of the rewards and the number of steps of every finished episode, in order:
/// the learning curves.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Curves {
    pub returns: Vec<f64>,
    pub lengths: Vec<u64>,
}

/// An episode under way: where it is, the action to take there, and its tally so far.
#[derive(Clone, Copy, Debug)]
struct Ongoing<S> {
    state: S,
    obs: usize,
    action: usize,
    ret: f64,
    len: u64,
}

/// How one step ended.
#[derive(Clone, Copy, Debug)]
struct StepEnd {
    reward: f64,
    next_obs: usize,
    terminated: bool,
    /// Cut off by the time limit (or the env), and not terminated.
    truncated: bool,
}

/// Takes the ongoing episode's action.
#[inline(always)]
fn take_step<E: DiscreteEnv>(
    env: &E,
    cur: &mut Ongoing<E::State>,
    rng: &mut Generator,
    max_steps: Option<u64>,
) -> StepEnd {
    let o = env.step_in_place(&mut cur.state, cur.action, rng);
    cur.ret += o.reward;
    cur.len += 1;
    let truncated = !o.terminated && (o.truncated || max_steps.is_some_and(|m| cur.len >= m));
    StepEnd { reward: o.reward, next_obs: env.obs_index(&cur.state), terminated: o.terminated, truncated }
}

/// `sum_a pi(a|s) Q(s, a)` for the epsilon-greedy `pi` of `q`, added in action order:
/// `pi` is `1 - epsilon + epsilon / n` on `argmax(q)` and `epsilon / n` elsewhere.
#[inline(always)]
pub fn expected_value(epsilon: f64, q: &[f64]) -> f64 {
    let base = epsilon / q.len() as f64;
    let greedy = 1.0 - epsilon + base;
    let best = argmax(q);
    let mut total = 0.0;
    for (a, &v) in q.iter().enumerate() {
        total += if a == best { greedy } else { base } * v;
    }
    total
}

/// SARSA, Q-learning or Expected SARSA with an epsilon-greedy policy of fixed epsilon.
#[derive(Clone, Debug)]
pub struct TdControl<E: DiscreteEnv> {
    pub env: E,
    pub method: Method,
    pub settings: Settings,
    pub epsilon: f64,
    pub env_rng: Generator,
    pub agent_rng: Generator,
    /// `q[obs * n_actions + a]`.
    pub q: Vec<f64>,
    /// How many updates each pair has had.
    pub counts: Vec<f64>,
    pub curves: Curves,
    /// Finished episodes.
    pub episodes: u64,
    /// Steps taken, the unfinished episode's included.
    pub steps: u64,
    policy: EpsilonGreedy,
    current: Option<Ongoing<E::State>>,
}

impl<E: DiscreteEnv> TdControl<E> {
    pub fn new(
        env: E,
        method: Method,
        settings: Settings,
        epsilon: f64,
        env_rng: Generator,
        agent_rng: Generator,
    ) -> Result<Self, TdError> {
        settings.check()?;
        check_env(&env)?;
        if !(0.0..=1.0).contains(&epsilon) {
            return Err(TdError::Epsilon(epsilon));
        }
        let size = env.n_obs() * env.n_actions();
        let policy = EpsilonGreedy::new(epsilon, env.n_actions());
        Ok(TdControl {
            env,
            method,
            settings,
            epsilon,
            env_rng,
            agent_rng,
            q: vec![settings.initial_value; size],
            counts: vec![0.0; size],
            curves: Curves::default(),
            episodes: 0,
            steps: 0,
            policy,
            current: None,
        })
    }

    /// Plays `n` more episodes (an unfinished one is finished first and counts).
    pub fn run(&mut self, n: u64) {
        let mut ended = 0;
        while ended < n {
            ended += self.run_for(n - ended, u64::MAX);
        }
    }

    /// Plays until `n` more episodes have ended or `max_steps` steps have been taken,
    /// whichever comes first, and returns how many episodes ended. An episode cut short
    /// carries on at the next call, with the same numbers as if it had not been cut.
    pub fn run_for(&mut self, n: u64, max_steps: u64) -> u64 {
        let n_actions = self.env.n_actions();
        let Settings { alpha, gamma, max_steps: limit, .. } = self.settings;
        let mut ended = 0;
        let mut steps = 0;
        while ended < n && steps < max_steps {
            let mut cur = match self.current.take() {
                Some(cur) => cur,
                None => {
                    let state = self.env.reset(&mut self.env_rng);
                    let obs = self.env.obs_index(&state);
                    let action =
                        self.policy.act(&self.q[obs * n_actions..(obs + 1) * n_actions], &mut self.agent_rng).0;
                    Ongoing { state, obs, action, ret: 0.0, len: 0 }
                }
            };
            loop {
                if steps >= max_steps {
                    self.current = Some(cur);
                    self.steps += steps;
                    return ended;
                }
                let end = take_step(&self.env, &mut cur, &mut self.env_rng, limit);
                steps += 1;
                let k = cur.obs * n_actions + cur.action;
                let next = end.next_obs * n_actions;
                let done = end.terminated || end.truncated;
                let mut next_action = None;
                let target = match self.method {
                    Method::Sarsa => {
                        if end.terminated {
                            end.reward
                        } else {
                            let a = self.policy.act(&self.q[next..next + n_actions], &mut self.agent_rng).0;
                            next_action = Some(a);
                            end.reward + gamma * self.q[next + a]
                        }
                    }
                    Method::QLearning => {
                        if end.terminated {
                            end.reward
                        } else {
                            let row = &self.q[next..next + n_actions];
                            end.reward + gamma * row[argmax(row)]
                        }
                    }
                    Method::ExpectedSarsa => {
                        if end.terminated {
                            end.reward
                        } else {
                            end.reward + gamma * expected_value(self.epsilon, &self.q[next..next + n_actions])
                        }
                    }
                };
                self.q[k] += alpha * (target - self.q[k]);
                self.counts[k] += 1.0;
                if done {
                    self.curves.returns.push(cur.ret);
                    self.curves.lengths.push(cur.len);
                    self.episodes += 1;
                    ended += 1;
                    break;
                }
                cur.obs = end.next_obs;
                cur.action = match next_action {
                    Some(a) => a,
                    None => self.policy.act(&self.q[next..next + n_actions], &mut self.agent_rng).0,
                };
            }
        }
        self.steps += steps;
        ended
    }

    /// The greedy action of each observation (ties to the lowest).
    pub fn greedy_policy(&self) -> Vec<usize> {
        self.q.chunks(self.env.n_actions()).map(argmax).collect()
    }
}

/// One observation's row of a prediction policy.
#[derive(Clone, Debug, PartialEq)]
pub enum Row {
    /// Always this action; draws nothing.
    Action(usize),
    /// `agent_rng.choice(n, p=row)`.
    Probs(Vec<f64>),
}

/// The policy TD(0) evaluates.
#[derive(Clone, Debug, PartialEq)]
pub enum Policy {
    /// `agent_rng.integers(0, n_actions)` at every step.
    Uniform,
    /// A row for every observation index.
    Rows(Vec<Row>),
}

/// The tolerance on a row of probabilities' sum (as `fastgym.dp` and `fastgym.mc` check).
pub const PROB_TOLERANCE: f64 = 1e-9;

impl Policy {
    pub fn check(&self, n_obs: usize, n_actions: usize) -> Result<(), TdError> {
        let Policy::Rows(rows) = self else { return Ok(()) };
        if rows.len() != n_obs {
            return Err(TdError::Policy(format!(
                "the policy needs a row for each of the {n_obs} observations, got {}",
                rows.len()
            )));
        }
        for (obs, row) in rows.iter().enumerate() {
            match row {
                Row::Action(a) if *a >= n_actions => {
                    return Err(TdError::Policy(format!(
                        "the policy's action {a} at observation {obs} is not an action: expected 0 to {}",
                        n_actions - 1
                    )))
                }
                Row::Action(_) => {}
                Row::Probs(p) => {
                    if p.len() != n_actions {
                        return Err(TdError::Policy(format!(
                            "the policy at observation {obs} gives {} probabilities for {n_actions} actions",
                            p.len()
                        )));
                    }
                    if let Some(bad) = p.iter().find(|x| !x.is_finite() || **x < 0.0) {
                        return Err(TdError::Policy(format!(
                            "the policy at observation {obs}: {bad} is not a probability"
                        )));
                    }
                    let total: f64 = p.iter().sum();
                    if (total - 1.0).abs() > PROB_TOLERANCE {
                        return Err(TdError::Policy(format!(
                            "the policy's probabilities at observation {obs} sum to {total}, not 1"
                        )));
                    }
                }
            }
        }
        Ok(())
    }

    #[inline(always)]
    fn act(&self, obs: usize, n_actions: usize, rng: &mut Generator) -> usize {
        match self {
            Policy::Uniform => rng.integers(0, n_actions as i64) as usize,
            Policy::Rows(rows) => match &rows[obs] {
                Row::Action(a) => *a,
                Row::Probs(p) => rng.choice_index_weighted_unchecked(p),
            },
        }
    }
}

/// TD(0) prediction of the state values of a fixed policy (the book's section 6.1 box).
#[derive(Clone, Debug)]
pub struct TdPrediction<E: DiscreteEnv> {
    pub env: E,
    pub policy: Policy,
    pub settings: Settings,
    pub env_rng: Generator,
    pub agent_rng: Generator,
    /// `v[obs]`.
    pub v: Vec<f64>,
    /// How many updates each observation has had.
    pub counts: Vec<f64>,
    pub curves: Curves,
    pub episodes: u64,
    pub steps: u64,
    current: Option<Ongoing<E::State>>,
}

impl<E: DiscreteEnv> TdPrediction<E> {
    pub fn new(
        env: E,
        policy: Policy,
        settings: Settings,
        env_rng: Generator,
        agent_rng: Generator,
    ) -> Result<Self, TdError> {
        settings.check()?;
        check_env(&env)?;
        policy.check(env.n_obs(), env.n_actions())?;
        let n = env.n_obs();
        Ok(TdPrediction {
            env,
            policy,
            settings,
            env_rng,
            agent_rng,
            v: vec![settings.initial_value; n],
            counts: vec![0.0; n],
            curves: Curves::default(),
            episodes: 0,
            steps: 0,
            current: None,
        })
    }

    pub fn run(&mut self, n: u64) {
        let mut ended = 0;
        while ended < n {
            ended += self.run_for(n - ended, u64::MAX);
        }
    }

    /// As [`TdControl::run_for`].
    pub fn run_for(&mut self, n: u64, max_steps: u64) -> u64 {
        let n_actions = self.env.n_actions();
        let Settings { alpha, gamma, max_steps: limit, .. } = self.settings;
        let mut ended = 0;
        let mut steps = 0;
        while ended < n && steps < max_steps {
            let mut cur = match self.current.take() {
                Some(cur) => cur,
                None => {
                    let state = self.env.reset(&mut self.env_rng);
                    let obs = self.env.obs_index(&state);
                    let action = self.policy.act(obs, n_actions, &mut self.agent_rng);
                    Ongoing { state, obs, action, ret: 0.0, len: 0 }
                }
            };
            loop {
                if steps >= max_steps {
                    self.current = Some(cur);
                    self.steps += steps;
                    return ended;
                }
                let end = take_step(&self.env, &mut cur, &mut self.env_rng, limit);
                steps += 1;
                let target = if end.terminated { end.reward } else { end.reward + gamma * self.v[end.next_obs] };
                let s = cur.obs;
                self.v[s] += alpha * (target - self.v[s]);
                self.counts[s] += 1.0;
                if end.terminated || end.truncated {
                    self.curves.returns.push(cur.ret);
                    self.curves.lengths.push(cur.len);
                    self.episodes += 1;
                    ended += 1;
                    break;
                }
                cur.obs = end.next_obs;
                cur.action = self.policy.act(cur.obs, n_actions, &mut self.agent_rng);
            }
        }
        self.steps += steps;
        ended
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envs::cliff_walking::{self, CliffWalking, CliffWalkingEnv};
    use crate::envs::frozen_lake::{Config, FrozenLake, FrozenLakeEnv, Map};
    use crate::envs::taxi::{Params, Taxi, TaxiEnv};
    use crate::envs::Task;
    use crate::tabular::dp::{self, Entry, TabularModel};
    use std::sync::Arc;

    fn lake(slippery: bool) -> Task<FrozenLakeEnv> {
        let lake = FrozenLake::new(Map::named("4x4").unwrap(), Config { slippery, ..Config::default() }).unwrap();
        Task::new(Arc::new(lake))
    }

    fn cliff() -> Task<CliffWalkingEnv> {
        Task::new(Arc::new(CliffWalking::new(false)))
    }

    fn lake_model(env: &Task<FrozenLakeEnv>) -> TabularModel {
        let m = env.params.model();
        TabularModel::from_fn(m.n_states(), m.n_actions(), |s, a| {
            m.branches(s, a)
                .iter()
                .map(|b| Entry { prob: b.prob, next: b.next as usize, reward: b.reward, terminated: b.terminated })
                .collect()
        })
        .unwrap()
    }

    fn optimum(model: &TabularModel, gamma: f64) -> dp::Solution {
        dp::value_iteration(model, &dp::Settings { gamma, theta: 1e-12, max_sweeps: 100_000 }).unwrap()
    }

    fn settings(alpha: f64, gamma: f64, max_steps: Option<u64>) -> Settings {
        Settings { alpha, gamma, initial_value: 0.0, max_steps }
    }

    fn control<E: DiscreteEnv>(env: E, method: Method, s: Settings, epsilon: f64, seed: u128) -> TdControl<E> {
        TdControl::new(env, method, s, epsilon, Generator::from_seed(seed), Generator::from_seed(seed + 1_000)).unwrap()
    }

    /// The states the greedy policy visits from the start of the cliff walk.
    fn greedy_path(algo: &TdControl<Task<CliffWalkingEnv>>) -> Vec<usize> {
        let policy = algo.greedy_policy();
        let model = algo.env.params.model();
        let mut s = cliff_walking::START;
        let mut path = vec![s];
        while s != cliff_walking::GOAL && path.len() < 100 {
            s = model.branches(s, policy[s])[0].next as usize;
            path.push(s);
        }
        path
    }

    #[test]
    fn runs_cut_anywhere_equal_one_run() {
        for method in Method::ALL {
            let mut one = control(lake(true), method, settings(0.1, 0.95, Some(100)), 0.2, 1);
            one.run(700);
            let mut cut = control(lake(true), method, settings(0.1, 0.95, Some(100)), 0.2, 1);
            let mut ended = 0;
            // Budgets of 7 steps end episodes at every point of their course.
            while ended < 700 {
                ended += cut.run_for(700 - ended, 7);
            }
            assert_eq!(one.q, cut.q, "{method:?}");
            assert_eq!(one.curves, cut.curves);
            assert_eq!((one.env_rng, one.agent_rng), (cut.env_rng, cut.agent_rng));
            assert_eq!((one.episodes, one.steps), (cut.episodes, cut.steps));
            assert_eq!(one.curves.lengths.iter().sum::<u64>(), one.steps);
        }
        let mut one = TdPrediction::new(
            lake(true),
            Policy::Uniform,
            settings(0.05, 1.0, Some(100)),
            Generator::from_seed(2),
            Generator::from_seed(3),
        )
        .unwrap();
        let mut cut = one.clone();
        one.run(500);
        cut.run(123);
        let mut ended = 0;
        while ended < 377 {
            ended += cut.run_for(377 - ended, 5);
        }
        assert_eq!(one.v, cut.v);
        assert_eq!(one.curves, cut.curves);
    }

    #[test]
    fn q_learning_finds_the_optimal_value_on_the_deterministic_lake() {
        let gamma = 0.9;
        let env = lake(false);
        let best = optimum(&lake_model(&env), gamma);
        assert!((best.v[0] - gamma.powi(5)).abs() < 1e-12, "{}", best.v[0]);
        // Off-policy: a uniformly random behaviour (epsilon 1) still learns q*.
        let mut algo = control(env, Method::QLearning, settings(0.5, gamma, Some(100)), 1.0, 4);
        algo.run(5_000);
        let policy = algo.greedy_policy();
        // Every state on the greedy path from the start has its optimal value.
        let model = algo.env.params.model().clone();
        let (mut s, mut steps) = (0usize, 0);
        loop {
            assert!(
                (algo.q[s * 4 + policy[s]] - best.v[s]).abs() < 1e-9,
                "state {s}: {} vs {}",
                algo.q[s * 4 + policy[s]],
                best.v[s]
            );
            let b = model.branches(s, policy[s])[0];
            if b.terminated {
                assert_eq!((b.reward, steps), (1.0, 5));
                break;
            }
            s = b.next as usize;
            steps += 1;
            assert!(steps < 16, "the greedy policy loops");
        }
    }

    #[test]
    fn every_method_learns_an_optimal_policy_on_the_deterministic_lake() {
        let env = lake(false);
        let best = optimum(&lake_model(&env), 0.9);
        for method in Method::ALL {
            // Optimistic initial values explore the lake systematically.
            let s = Settings { initial_value: 1.0, ..settings(0.2, 0.9, Some(100)) };
            let mut algo = control(lake(false), method, s, 0.1, 5);
            algo.run(3_000);
            let policy = algo.greedy_policy();
            // From the start, the greedy policy walks to the goal in the fewest steps.
            let (mut s, mut steps) = (0usize, 0);
            while !env.params.model().branches(s, policy[s])[0].terminated && steps < 20 {
                s = env.params.model().branches(s, policy[s])[0].next as usize;
                steps += 1;
            }
            assert_eq!((env.params.model().branches(s, policy[s])[0].reward, steps), (1.0, 5), "{method:?}");
            assert!((algo.q[policy[0]] - best.v[0]).abs() < 0.1, "{method:?}: {}", algo.q[policy[0]]);
        }
    }

    #[test]
    fn on_the_cliff_q_learning_walks_the_edge_and_sarsa_keeps_away() {
        let edge: Vec<usize> = std::iter::once(cliff_walking::START)
            .chain((0..cliff_walking::N_COLS).map(|c| 2 * cliff_walking::N_COLS + c))
            .chain(std::iter::once(cliff_walking::GOAL))
            .collect();
        let mut q = control(cliff(), Method::QLearning, settings(0.5, 1.0, None), 0.1, 6);
        q.run(500);
        assert_eq!(greedy_path(&q), edge);
        for method in [Method::Sarsa, Method::ExpectedSarsa] {
            let mut s = control(cliff(), method, settings(0.2, 1.0, None), 0.1, 6);
            s.run(1_000);
            let path = greedy_path(&s);
            assert_eq!(path.last(), Some(&cliff_walking::GOAL), "{method:?}: {path:?}");
            // It keeps a row between itself and the cliff until the last column.
            let edge_row = cliff_walking::CLIFF_ROW - 1;
            let beside = |p: usize| {
                p / cliff_walking::N_COLS == edge_row
                    && cliff_walking::CLIFF_COLS.contains(&(p % cliff_walking::N_COLS))
            };
            assert!(!path.iter().any(|&p| beside(p)), "{method:?}: {path:?}");
        }
        // Example 6.6: with epsilon 0.1 and alpha 0.5, SARSA's online rewards beat Q-learning's.
        let mean_return = |method| {
            let mut total = 0.0;
            for seed in 0..10 {
                let mut a = control(cliff(), method, settings(0.5, 1.0, None), 0.1, 100 + seed);
                a.run(500);
                total += a.curves.returns[100..].iter().sum::<f64>() / 400.0;
            }
            total / 10.0
        };
        let (sarsa, q_learning) = (mean_return(Method::Sarsa), mean_return(Method::QLearning));
        assert!(sarsa > q_learning + 10.0, "{sarsa} vs {q_learning}");
        assert!((-35.0..-15.0).contains(&sarsa) && (-70.0..-35.0).contains(&q_learning), "{sarsa} vs {q_learning}");
    }

    #[test]
    fn q_learning_solves_taxi() {
        let taxi = Taxi::new(Params::default()).unwrap();
        let best = optimum(&taxi.model().unwrap(), 1.0);
        let mut algo =
            control(Task::<TaxiEnv>::new(Arc::new(taxi)), Method::QLearning, settings(0.5, 1.0, Some(200)), 0.3, 7);
        algo.run(50_000);
        // Dry Taxi is deterministic: from every start state the greedy policy delivers the
        // passenger with the optimal return.
        let policy = algo.greedy_policy();
        let starts: Vec<usize> = (0..500).filter(|&s| algo.env.params.initial_state_distrib()[s] > 0.0).collect();
        assert_eq!(starts.len(), 300);
        let mut worse = Vec::new();
        for &start in &starts {
            let (mut s, mut total, mut steps) = (start, 0.0, 0);
            loop {
                let b = algo.env.params.transitions(s, policy[s]).as_slice()[0];
                total += f64::from(b.reward);
                steps += 1;
                s = b.next as usize;
                if b.terminated || steps == 200 {
                    break;
                }
            }
            if total < best.v[start] - 1e-9 {
                worse.push((start, total, best.v[start]));
            }
        }
        assert!(worse.is_empty(), "{worse:?}");
    }

    #[test]
    fn td0_approaches_the_values_of_the_random_policy() {
        let env = lake(false);
        let model = lake_model(&env);
        let uniform = vec![0.25; 16 * 4];
        let exact =
            dp::policy_evaluation(&model, &uniform, &dp::Settings { gamma: 0.9, theta: 1e-12, max_sweeps: 100_000 })
                .unwrap();
        let mut algo = TdPrediction::new(
            env,
            Policy::Uniform,
            settings(0.001, 0.9, None),
            Generator::from_seed(8),
            Generator::from_seed(9),
        )
        .unwrap();
        algo.run(500_000);
        for s in 0..16 {
            assert!((algo.v[s] - exact.v[s]).abs() < 0.01, "state {s}: {} vs {}", algo.v[s], exact.v[s]);
        }
        // A fixed policy given as rows (down, down, right, right, down, right) draws
        // nothing from the agent.
        let path = [(0, 1), (4, 1), (8, 2), (9, 2), (10, 1), (14, 2)];
        let rows = (0..16).map(|s| Row::Action(path.iter().find(|p| p.0 == s).map_or(0, |p| p.1))).collect();
        let mut fixed = TdPrediction::new(
            lake(false),
            Policy::Rows(rows),
            settings(0.5, 1.0, None),
            Generator::from_seed(8),
            Generator::from_seed(9),
        )
        .unwrap();
        fixed.run(200);
        assert_eq!(fixed.agent_rng, Generator::from_seed(9));
        assert!((fixed.v[0] - 1.0).abs() < 1e-9);
        assert!(fixed.curves.lengths.iter().all(|&l| l == 6));
    }

    #[test]
    fn truncated_steps_bootstrap_and_terminal_ones_do_not() {
        // Q-learning on the cliff with a one-step limit: each episode is one step from the
        // start; the step up bootstraps from the untouched row above, Q = -5 everywhere.
        let s = Settings { alpha: 1.0, gamma: 1.0, initial_value: -5.0, max_steps: Some(1) };
        let mut algo = control(cliff(), Method::QLearning, s, 1.0, 10);
        algo.run(50);
        assert!(algo.curves.lengths.iter().all(|&l| l == 1));
        let start = cliff_walking::START * 4;
        assert_eq!(algo.q[start + cliff_walking::UP], -1.0 + -5.0);
        // Next to the goal, stepping in is terminal: the target is the reward alone.
        let mut algo = control(cliff(), Method::Sarsa, Settings { max_steps: None, ..s }, 0.1, 11);
        algo.run(300);
        let beside = (cliff_walking::GOAL - cliff_walking::N_COLS) * 4 + cliff_walking::DOWN;
        assert_eq!(algo.q[beside], -1.0);
    }

    #[test]
    fn expected_value_weighs_the_greedy_action() {
        assert_eq!(expected_value(0.0, &[1.0, 3.0, 2.0]), 3.0);
        assert_eq!(expected_value(1.0, &[1.0, 3.0, 2.0]), 2.0);
        let v = expected_value(0.1, &[0.0, 10.0]);
        assert!((v - (0.95 * 10.0)).abs() < 1e-12);
    }

    #[test]
    fn bad_settings_are_refused_with_their_values() {
        let mk = |s: Settings, e: f64| {
            TdControl::new(lake(false), Method::Sarsa, s, e, Generator::from_seed(0), Generator::from_seed(1)).err()
        };
        let ok = settings(0.5, 1.0, None);
        assert_eq!(mk(Settings { alpha: 0.0, ..ok }, 0.1), Some(TdError::Alpha(0.0)));
        assert_eq!(mk(Settings { alpha: 1.5, ..ok }, 0.1), Some(TdError::Alpha(1.5)));
        assert!(matches!(mk(Settings { alpha: f64::NAN, ..ok }, 0.1), Some(TdError::Alpha(_))));
        assert_eq!(mk(Settings { gamma: -0.1, ..ok }, 0.1), Some(TdError::Gamma(-0.1)));
        assert_eq!(mk(ok, 1.1), Some(TdError::Epsilon(1.1)));
        assert!(matches!(mk(Settings { initial_value: f64::INFINITY, ..ok }, 0.1), Some(TdError::InitialValue(_))));
        assert_eq!(mk(Settings { max_steps: Some(0), ..ok }, 0.1), Some(TdError::MaxSteps));
        let bad = Policy::Rows(vec![Row::Probs(vec![0.5, 0.6, 0.0, 0.0]); 16]);
        let err = TdPrediction::new(lake(false), bad, ok, Generator::from_seed(0), Generator::from_seed(1)).err();
        assert!(matches!(err, Some(TdError::Policy(ref m)) if m.contains("sum to")), "{err:?}");
        let short = Policy::Rows(vec![Row::Action(0); 3]);
        assert!(TdPrediction::new(lake(false), short, ok, Generator::from_seed(0), Generator::from_seed(1)).is_err());
        let wide = Policy::Rows(vec![Row::Action(4); 16]);
        assert!(TdPrediction::new(lake(false), wide, ok, Generator::from_seed(0), Generator::from_seed(1)).is_err());
        assert_eq!(Method::from_name("q_learning"), Some(Method::QLearning));
        assert_eq!(Method::from_name("qlearning"), None);
    }
}
