//! Batches: N copies of an environment stepped in one call, over buffers the batch owns.
//!
//! Every env that implements [`Env`] (a pure reset and step, and how to write its
//! observation) gets the whole of [`Batch`]: per-sub-env parameters and generators,
//! Gymnasium's `TimeLimit` per sub-env, the three autoreset modes of Gymnasium's vector API,
//! and the split of large batches across threads ([`Pool`]). Each sub-env draws only from
//! its own [`Generator`], so the results do not depend on the number of threads or on the
//! order the sub-envs are stepped in. The parameters are a column like the states: sub-envs
//! with parameters of their own (Gymnasium's `set_attr("gravity", [...])`) are stepped in
//! the same batch, row by row where they differ.
//!
//! The semantics are those of Gymnasium 1.4's `SyncVectorEnv` over envs made with
//! `gymnasium.make` (so each with a `TimeLimit`):
//! - `NextStep`: a sub-env that ended on the previous step is reset instead of stepped
//!   (its action ignored), with reward 0 and both flags false.
//! - `SameStep`: a sub-env that ends is reset straight away; the observation and info of
//!   the ending step are kept as its final observation and info.
//! - `Disabled`: nothing is reset; stepping a sub-env that has ended is refused.

mod pool;

pub use pool::Pool;

use crate::envs::{Env, Outcome};
use crate::error::{Error, Result};
use crate::rng::Generator;
use std::mem::MaybeUninit;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;

/// The smallest share of sub-envs a part of a parallel step is given by default
/// ([`Env::PARALLEL_CHUNK`]); batches smaller than twice an env's share are stepped by one
/// thread, which is faster for them.
pub const MIN_CHUNK: usize = 256;
/// How many sub-envs [`Env::step_block`] is given at a time.
pub const BLOCK: usize = 8;
/// How many sub-envs a step or reset goes through between two calls of its stop check
/// ([`Batch::step_until`], [`Batch::reset_until`]): far apart enough to cost nothing, close
/// enough that a check comes well within 0.2 s for any env.
pub const ROWS_PER_STOP_CHECK: usize = 1 << 13;

/// A stop check: called between runs of [`ROWS_PER_STOP_CHECK`] sub-envs by the thread that
/// started the step, true to stop (Ctrl-C). What stepped or reset before it stays so.
pub type Stop<'a> = &'a (dyn Fn() -> bool + Sync);

/// Gymnasium's `AutoresetMode`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AutoresetMode {
    NextStep,
    SameStep,
    Disabled,
}

/// Why a batch refused to step: the sub-env was never reset.
fn not_reset(index: usize) -> Error {
    Error::ResetNeeded(format!("sub-env {index} has not been reset: call reset() before step()"))
}

/// Why a batch refused to step: the sub-env has ended and autoreset is disabled.
fn ended(index: usize) -> Error {
    Error::ResetNeeded(format!(
        "sub-env {index} has terminated or truncated and autoreset is disabled: \
         reset it with reset(options={{'reset_mask': mask}}) before stepping it"
    ))
}

/// One sub-env's bookkeeping: whether it has been reset, the steps since reset, and
/// whether it ended on its last step. Its generator and episode state are the matching
/// rows of [`Batch::rngs`] and [`Batch::states`]: a step reads the slots and states of
/// every sub-env, the generators only of those that reset or draw.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Slot {
    pub started: bool,
    pub ended: bool,
    pub elapsed: u64,
    /// A state is held (from a reset, or given before the first one).
    pub has_state: bool,
}

/// N copies of `E`, with the buffers of the last step or reset.
pub struct Batch<E: Env> {
    /// Each sub-env's parameters (see [`Batch::set_params`]).
    params: Vec<E::Params>,
    /// Whether every row of `params` is the same (then a block is stepped as one), and
    /// whether `params` changed since that was last found out.
    uniform: bool,
    params_changed: bool,
    pub mode: AutoresetMode,
    /// The `TimeLimit` of every sub-env (None: no limit).
    pub max_episode_steps: Option<u64>,
    pub slots: Vec<Slot>,
    /// Each sub-env's generator (None until seeded; a reset seeds it with 0 if unseeded).
    pub rngs: Vec<Option<Generator>>,
    /// Each sub-env's episode state (meaningful once its slot has `started`).
    pub states: Vec<E::State>,
    /// How many sub-envs have never been reset, and (autoreset disabled) how many have
    /// ended and not been reset since: what `step` must refuse, counted as it goes.
    unstarted: usize,
    ended: usize,
    /// `n * OBS_LEN` observation elements, row-major.
    pub obs: Vec<E::Obs>,
    pub rewards: Vec<f64>,
    pub terminated: Vec<bool>,
    pub truncated: Vec<bool>,
    pub infos: Vec<E::Info>,
    /// Whether the info of each sub-env came from a reset (an autoreset of `NextStep`, or
    /// the reset that follows an end in `SameStep`) rather than a step.
    pub info_from_reset: Vec<bool>,
    /// `SameStep`: the observation and info of the step that ended, where `terminated` or
    /// `truncated` is set (other rows are stale).
    pub final_obs: Vec<E::Obs>,
    pub final_infos: Vec<E::Info>,
}

/// Where a step also writes its results, row for row: the caller's own fresh arrays (the
/// Python arrays a step returns), which may be uninitialised until the step succeeds. Each
/// part of a parallel step writes its own rows, so the results of a part stepped on another
/// core need not cross to the caller's core to be copied.
pub struct Outputs<'a, E: Env> {
    pub obs: &'a mut [MaybeUninit<E::Obs>],
    pub rewards: &'a mut [MaybeUninit<f64>],
    pub terminated: &'a mut [MaybeUninit<bool>],
    pub truncated: &'a mut [MaybeUninit<bool>],
}

/// Writes `src` into `dst`, of the same length.
fn write_rows<T: Copy>(dst: &mut [MaybeUninit<T>], src: &[T]) {
    for (d, &v) in dst.iter_mut().zip(src) {
        d.write(v);
    }
}

impl<'a, E: Env> Outputs<'a, E> {
    /// The first `k` rows, and the rest.
    fn split_at(self, k: usize) -> (Outputs<'a, E>, Outputs<'a, E>) {
        let (obs, obs_rest) = self.obs.split_at_mut(k * E::OBS_LEN);
        let (rewards, rewards_rest) = self.rewards.split_at_mut(k);
        let (terminated, terminated_rest) = self.terminated.split_at_mut(k);
        let (truncated, truncated_rest) = self.truncated.split_at_mut(k);
        (
            Outputs { obs, rewards, terminated, truncated },
            Outputs { obs: obs_rest, rewards: rewards_rest, terminated: terminated_rest, truncated: truncated_rest },
        )
    }

    /// Writes every row from the batch's buffers.
    fn write(self, obs: &[E::Obs], rewards: &[f64], terminated: &[bool], truncated: &[bool]) {
        write_rows(self.obs, obs);
        write_rows(self.rewards, rewards);
        write_rows(self.terminated, terminated);
        write_rows(self.truncated, truncated);
    }

    fn len_ok(&self, n: usize) -> bool {
        self.obs.len() == n * E::OBS_LEN
            && self.rewards.len() == n
            && self.terminated.len() == n
            && self.truncated.len() == n
    }
}

/// The per-sub-env pieces of one step, borrowed from the batch.
struct Rows<'a, E: Env> {
    slots: &'a mut [Slot],
    rngs: &'a mut [Option<Generator>],
    states: &'a mut [E::State],
    obs: &'a mut [E::Obs],
    rewards: &'a mut [f64],
    terminated: &'a mut [bool],
    truncated: &'a mut [bool],
    infos: &'a mut [E::Info],
    info_from_reset: &'a mut [bool],
    final_obs: &'a mut [E::Obs],
    final_infos: &'a mut [E::Info],
    actions: &'a [E::Action],
    params: &'a [E::Params],
    uniform: bool,
    out: Option<Outputs<'a, E>>,
}

impl<E: Env> Batch<E> {
    /// `n` sub-envs with the parameters `params`, none reset yet.
    pub fn new(params: E::Params, n: usize, mode: AutoresetMode, max_episode_steps: Option<u64>) -> Self {
        let l = E::OBS_LEN;
        Batch {
            params: vec![params; n],
            uniform: true,
            params_changed: false,
            mode,
            max_episode_steps,
            slots: vec![Slot::default(); n],
            rngs: vec![None; n],
            states: vec![E::State::default(); n],
            unstarted: n,
            ended: 0,
            obs: vec![E::Obs::default(); n * l],
            rewards: vec![0.0; n],
            terminated: vec![false; n],
            truncated: vec![false; n],
            infos: vec![E::Info::default(); n],
            info_from_reset: vec![false; n],
            final_obs: if mode == AutoresetMode::SameStep { vec![E::Obs::default(); n * l] } else { vec![] },
            final_infos: if mode == AutoresetMode::SameStep { vec![E::Info::default(); n] } else { vec![] },
        }
    }

    /// The tests' start: [`Batch::new`]'s sub-envs, sub-env `i` seeded with
    /// `Generator::from_seed(i)`, all reset with the default options.
    #[cfg(test)]
    pub(crate) fn seeded(params: E::Params, n: usize, mode: AutoresetMode, max_episode_steps: Option<u64>) -> Self {
        let mut b = Batch::new(params, n, mode, max_episode_steps);
        for (i, r) in b.rngs.iter_mut().enumerate() {
            *r = Some(Generator::from_seed(i as u128));
        }
        b.reset(None, &E::Options::default()).expect("the default reset");
        b
    }

    pub fn len(&self) -> usize {
        self.slots.len()
    }

    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    /// The state of sub-env `i`, None before its first reset.
    pub fn state(&self, i: usize) -> Option<&E::State> {
        self.slots.get(i).filter(|s| s.started).map(|_| &self.states[i])
    }

    /// Sub-env `i`'s parameters.
    pub fn params(&self, i: usize) -> &E::Params {
        &self.params[i]
    }

    /// Every sub-env's parameters.
    pub fn all_params(&self) -> &[E::Params] {
        &self.params
    }

    /// How many distinct sets of parameters the sub-envs have.
    pub fn distinct_params(&self) -> usize {
        if self.uniform && !self.params_changed {
            return usize::from(!self.params.is_empty());
        }
        let mut seen: Vec<&E::Params> = Vec::new();
        for p in &self.params {
            if !seen.contains(&p) {
                seen.push(p);
            }
        }
        seen.len()
    }

    /// Gives sub-env `i` the parameters `p` (its state is kept).
    pub fn set_params(&mut self, i: usize, p: E::Params) {
        self.params[i] = p;
        self.params_changed = true;
    }

    /// Finds out whether the parameters are uniform again, if they changed.
    fn settle(&mut self) {
        if self.params_changed {
            self.uniform = self.params.iter().all(|q| *q == self.params[0]);
            self.params_changed = false;
        }
    }

    /// Puts a sub-env's bookkeeping, generator and (if given) state into row `i`, as a
    /// single env moved into the batch had them; the counts `step` refuses by are kept.
    /// A sub-env never reset has not ended.
    pub fn put(&mut self, i: usize, mut slot: Slot, rng: Option<Generator>, state: Option<E::State>) {
        slot.ended &= slot.started;
        let old = self.slots[i];
        let disabled = self.mode == AutoresetMode::Disabled;
        self.unstarted = self.unstarted + usize::from(!slot.started) - usize::from(!old.started);
        self.ended = self.ended + usize::from(slot.ended && disabled) - usize::from(old.ended && disabled);
        self.slots[i] = slot;
        self.rngs[i] = rng;
        if let Some(s) = state {
            self.states[i] = s;
        }
    }

    /// Rewrites sub-env `i`'s observation from its state (after [`Batch::put`]).
    pub fn refresh_obs(&mut self, i: usize) {
        let l = E::OBS_LEN;
        E::write_obs(&self.params[i], &self.states[i], &mut self.obs[i * l..(i + 1) * l]);
    }

    /// Resets the sub-envs where `mask` is true (all when None), each with the generator
    /// already in its row of [`Batch::rngs`] (one never seeded gets seed 0). Clears their
    /// flags as `SyncVectorEnv` does (a full reset clears every sub-env's flags). Options
    /// any selected sub-env refuses reset none.
    pub fn reset(&mut self, mask: Option<&[bool]>, options: &E::Options) -> Result<()> {
        self.reset_until(mask, options, &|| false)
    }

    /// [`Batch::reset`] that calls `stop` every [`ROWS_PER_STOP_CHECK`] sub-envs and
    /// returns [`Error::Interrupted`] if it says so: the sub-envs before are reset, the
    /// others untouched.
    pub fn reset_until(&mut self, mask: Option<&[bool]>, options: &E::Options, stop: Stop<'_>) -> Result<()> {
        let n = self.len();
        if let Some(m) = mask {
            if m.len() != n {
                return Err(Error::Length { what: "reset_mask", expected: n, got: m.len() });
            }
        }
        self.settle();
        for i in 0..n {
            if mask.is_none_or(|m| m[i]) {
                E::check_options(&self.params[i], options)?;
                if self.uniform {
                    break;
                }
            }
        }
        let l = E::OBS_LEN;
        for i in 0..n {
            if i % ROWS_PER_STOP_CHECK == ROWS_PER_STOP_CHECK - 1 && stop() {
                return Err(Error::Interrupted);
            }
            let selected = mask.is_none_or(|m| m[i]);
            if !selected {
                continue;
            }
            let slot = &mut self.slots[i];
            let rng = self.rngs[i].get_or_insert_with(|| Generator::from_seed(0));
            let previous = slot.has_state.then_some(&self.states[i]);
            let (state, info) = E::reset_after(&self.params[i], previous, rng, options)?;
            E::write_obs(&self.params[i], &state, &mut self.obs[i * l..(i + 1) * l]);
            self.states[i] = state;
            self.unstarted -= usize::from(!slot.started);
            self.ended -= usize::from(slot.ended && self.mode == AutoresetMode::Disabled);
            slot.started = true;
            slot.has_state = true;
            slot.elapsed = 0;
            slot.ended = false;
            self.infos[i] = info;
            self.info_from_reset[i] = true;
            self.terminated[i] = false;
            self.truncated[i] = false;
        }
        Ok(())
    }

    /// Steps every sub-env with its action, in parallel when the batch is large.
    pub fn step(&mut self, actions: &[E::Action]) -> Result<()> {
        self.step_in(actions, Pool::global())
    }

    /// [`Batch::step`] with the threads of `pool`.
    pub fn step_in(&mut self, actions: &[E::Action], pool: &Pool) -> Result<()> {
        self.step_into(actions, pool, None)
    }

    /// [`Batch::step_in`] that also writes the observations, rewards and flags into `out`
    /// (every row of it, once the step succeeds).
    pub fn step_into(&mut self, actions: &[E::Action], pool: &Pool, out: Option<Outputs<'_, E>>) -> Result<()> {
        self.step_until(actions, pool, out, &|| false)
    }

    /// [`Batch::step_into`] that calls `stop` every [`ROWS_PER_STOP_CHECK`] sub-envs (on
    /// the calling thread) and returns [`Error::Interrupted`] if it says so: each sub-env
    /// is then either stepped (its state, flags and outputs those of the step) or untouched,
    /// as if not yet reached (`out` is then not all written).
    pub fn step_until(
        &mut self,
        actions: &[E::Action],
        pool: &Pool,
        out: Option<Outputs<'_, E>>,
        stop: Stop<'_>,
    ) -> Result<()> {
        let n = self.len();
        if actions.len() != n {
            return Err(Error::Length { what: "actions", expected: n, got: actions.len() });
        }
        if out.as_ref().is_some_and(|o| !o.len_ok(n)) {
            return Err(Error::Length {
                what: "outputs",
                expected: n,
                got: out.as_ref().map_or(0, |o| o.rewards.len()),
            });
        }
        if self.unstarted > 0 || self.ended > 0 {
            for (index, s) in self.slots.iter().enumerate() {
                if !s.started {
                    return Err(not_reset(index));
                }
                if self.mode == AutoresetMode::Disabled && s.ended {
                    return Err(ended(index));
                }
            }
        }
        self.settle();
        let mode = self.mode;
        let limit = self.max_episode_steps;
        let rows = self.rows(actions, out);
        let threads = pool.threads();
        let stopped = AtomicBool::new(false);
        let caller = std::thread::current().id();
        // Steps a run of rows in pieces of ROWS_PER_STOP_CHECK, the caller checking `stop`
        // between them and every thread stopping once it has said so.
        let stepped = |rows: Rows<'_, E>| -> usize {
            if rows.slots.len() <= ROWS_PER_STOP_CHECK {
                return step_rows(mode, limit, rows);
            }
            let mut ended = 0;
            for part in rows.split(ROWS_PER_STOP_CHECK) {
                if stopped.load(Ordering::Relaxed) {
                    break;
                }
                ended += step_rows(mode, limit, part);
                if std::thread::current().id() == caller && stop() {
                    stopped.store(true, Ordering::Relaxed);
                }
            }
            ended
        };
        let min_chunk = E::PARALLEL_CHUNK.max(1);
        if n < 2 * min_chunk || threads == 1 {
            self.ended += stepped(rows);
            return if stopped.into_inner() { Err(Error::Interrupted) } else { Ok(()) };
        }
        // By default one part of whole blocks per thread: the caller claims the first and
        // each helper the next, so that a sub-env is stepped by the same thread (and its data
        // stays in that core's cache) from one step to the next. An env with slow steps asks
        // for small parts, claimed in turn by whichever thread is free.
        let chunk = match E::PARALLEL_PART {
            Some(k) => k.max(1).max(n.div_ceil(pool::MAX_PARTS)),
            None => {
                let parts = threads.min(n / min_chunk).clamp(1, pool::MAX_PARTS);
                n.div_ceil(parts).next_multiple_of(BLOCK)
            }
        };
        let pieces: Vec<Mutex<Option<Rows<'_, E>>>> =
            rows.split(chunk).into_iter().map(|r| Mutex::new(Some(r))).collect();
        let ended = AtomicUsize::new(0);
        let piece = |i: usize| {
            let rows = pieces[i].lock().unwrap_or_else(|e| e.into_inner()).take();
            if let Some(rows) = rows {
                ended.fetch_add(stepped(rows), Ordering::Relaxed);
            }
        };
        // Small parts are asked for by envs whose sub-env steps take milliseconds.
        if E::PARALLEL_PART.is_some() {
            pool.run_long(pieces.len(), &piece);
        } else {
            pool.run(pieces.len(), &piece);
        }
        drop(pieces);
        self.ended += ended.into_inner();
        if stopped.into_inner() {
            return Err(Error::Interrupted);
        }
        Ok(())
    }

    /// Every sub-env's rows for a step, borrowed apart.
    fn rows<'a>(&'a mut self, actions: &'a [E::Action], out: Option<Outputs<'a, E>>) -> Rows<'a, E> {
        Rows::<E> {
            slots: &mut self.slots,
            rngs: &mut self.rngs,
            states: &mut self.states,
            obs: &mut self.obs,
            rewards: &mut self.rewards,
            terminated: &mut self.terminated,
            truncated: &mut self.truncated,
            infos: &mut self.infos,
            info_from_reset: &mut self.info_from_reset,
            final_obs: &mut self.final_obs,
            final_infos: &mut self.final_infos,
            actions,
            params: &self.params,
            uniform: self.uniform,
            out,
        }
    }
}

impl<'a, E: Env> Rows<'a, E> {
    /// Splits the rows into runs of `chunk` sub-envs. The final buffers (allocated in
    /// `SameStep` only) are split alike when they have rows; otherwise every run gets an
    /// empty one.
    fn split(self, chunk: usize) -> Vec<Rows<'a, E>> {
        /// The first `k` elements of `rest`, which keeps the others.
        fn front<'a, T>(rest: &mut &'a mut [T], k: usize) -> &'a mut [T] {
            let (head, tail) = std::mem::take(rest).split_at_mut(k);
            *rest = tail;
            head
        }
        let l = E::OBS_LEN;
        let mut out = Vec::new();
        let mut rest = self;
        while !rest.slots.is_empty() {
            let k = chunk.min(rest.slots.len());
            let fk = k.min(rest.final_infos.len());
            let (actions, actions_rest) = rest.actions.split_at(k);
            rest.actions = actions_rest;
            let (params, params_rest) = rest.params.split_at(k);
            rest.params = params_rest;
            let part_out = match rest.out.take() {
                Some(o) => {
                    let (a, b) = o.split_at(k);
                    rest.out = Some(b);
                    Some(a)
                }
                None => None,
            };
            out.push(Rows {
                slots: front(&mut rest.slots, k),
                rngs: front(&mut rest.rngs, k),
                states: front(&mut rest.states, k),
                obs: front(&mut rest.obs, k * l),
                rewards: front(&mut rest.rewards, k),
                terminated: front(&mut rest.terminated, k),
                truncated: front(&mut rest.truncated, k),
                infos: front(&mut rest.infos, k),
                info_from_reset: front(&mut rest.info_from_reset, k),
                final_obs: front(&mut rest.final_obs, fk * l),
                final_infos: front(&mut rest.final_infos, fk),
                actions,
                params,
                uniform: rest.uniform,
                out: part_out,
            });
        }
        out
    }
}

/// Steps a run of sub-envs, a block at a time (the body of both the serial and the
/// parallel step): the env steps the live sub-envs of the block, then each sub-env's
/// time limit, flags, observation and autoreset are settled. Returns how many sub-envs
/// ended with autoreset disabled.
///
/// On x86-64 with AVX2 and FMA it runs a copy compiled for them, whose arithmetic runs
/// four doubles at a time. The results are the same bits: Rust never fuses a multiply and
/// an add of its own accord, so the wider instructions change only the speed.
fn step_rows<E: Env>(mode: AutoresetMode, limit: Option<u64>, r: Rows<'_, E>) -> usize {
    #[cfg(target_arch = "x86_64")]
    if crate::has_avx2_fma() {
        // SAFETY: the CPU has the features the copy is compiled for.
        return unsafe { step_rows_avx2(mode, limit, r) };
    }
    step_rows_body(mode, limit, r)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn step_rows_avx2<E: Env>(mode: AutoresetMode, limit: Option<u64>, r: Rows<'_, E>) -> usize {
    step_rows_body(mode, limit, r)
}

#[inline(always)]
fn step_rows_body<E: Env>(mode: AutoresetMode, limit: Option<u64>, r: Rows<'_, E>) -> usize {
    let l = E::OBS_LEN;
    let default_options = E::Options::default();
    let n = r.slots.len();
    // The buffers' lengths, stated once so that the indexing below needs no checks.
    assert!(
        r.rngs.len() == n
            && r.states.len() == n
            && r.obs.len() == n * l
            && r.rewards.len() == n
            && r.terminated.len() == n
            && r.truncated.len() == n
            && r.infos.len() == n
            && r.info_from_reset.len() == n
            && r.actions.len() == n
            && r.params.len() == n,
        "a batch's buffers have one row per sub-env"
    );
    let next_step = mode == AutoresetMode::NextStep;
    let disabled = mode == AutoresetMode::Disabled;
    let mut ended_disabled = 0;
    let mut start = 0;
    while start < n {
        let end = (start + BLOCK).min(n);
        let k = end - start;
        // The block's rows, sliced once so that indexing them by lane needs no checks.
        let slots = &mut r.slots[start..end];
        let states = &mut r.states[start..end];
        let rngs = &mut r.rngs[start..end];
        let obs_rows = &mut r.obs[start * l..end * l];
        let rewards = &mut r.rewards[start..end];
        let terminated = &mut r.terminated[start..end];
        let truncated_rows = &mut r.truncated[start..end];
        let infos = &mut r.infos[start..end];
        let info_from_reset = &mut r.info_from_reset[start..end];
        let params = &r.params[start..end];
        let mut live = [false; BLOCK];
        for j in 0..k {
            live[j] = slots[j].started && !(next_step && slots[j].ended);
        }
        let mut out = [(Outcome { reward: 0.0, terminated: false, truncated: false }, E::Info::default()); BLOCK];
        E::step_block(params, r.uniform, states, &r.actions[start..end], &live[..k], rngs, &mut out[..k]);
        for j in 0..k {
            let slot = &mut slots[j];
            if !slot.started {
                continue;
            }
            let state = &mut states[j];
            let obs = &mut obs_rows[j * l..(j + 1) * l];
            if !live[j] {
                // NextStep: the sub-env ended last step and is reset instead of stepped.
                let Some(rng) = rngs[j].as_mut() else {
                    continue;
                };
                // The default options always pass (the contract of `Env::reset`).
                let Ok((s, info)) = E::reset_after(&params[j], Some(&*state), rng, &default_options) else {
                    continue;
                };
                *state = s;
                slot.elapsed = 0;
                slot.ended = false;
                E::write_obs(&params[j], state, obs);
                rewards[j] = 0.0;
                terminated[j] = false;
                truncated_rows[j] = false;
                infos[j] = info;
                info_from_reset[j] = true;
                continue;
            }
            let (out, info) = out[j];
            slot.elapsed += 1;
            let truncated = out.truncated || limit.is_some_and(|m| slot.elapsed >= m);
            E::write_obs(&params[j], state, obs);
            rewards[j] = out.reward;
            terminated[j] = out.terminated;
            truncated_rows[j] = truncated;
            infos[j] = info;
            info_from_reset[j] = false;
            let ended = out.terminated || truncated;
            if mode == AutoresetMode::SameStep {
                if ended {
                    let i = start + j;
                    r.final_obs[i * l..(i + 1) * l].copy_from_slice(obs);
                    r.final_infos[i] = info;
                    let Some(rng) = rngs[j].as_mut() else {
                        continue;
                    };
                    let Ok((s, info)) = E::reset_after(&params[j], Some(&*state), rng, &default_options) else {
                        continue;
                    };
                    *state = s;
                    slot.elapsed = 0;
                    E::write_obs(&params[j], state, obs);
                    infos[j] = info;
                    info_from_reset[j] = true;
                }
            } else {
                slot.ended = ended;
                ended_disabled += usize::from(ended && disabled);
            }
        }
        start = end;
    }
    if let Some(o) = r.out {
        o.write(r.obs, r.rewards, r.terminated, r.truncated);
    }
    ended_disabled
}

#[cfg(test)]
mod tests;
