//! The random source an env core owns, kept in step with the NumPy `Generator` that
//! Python sees as `env.np_random`.
//!
//! Gymnasium's env holds one `Generator` object that its steps draw from; code that reads
//! `env.np_random` gets that object and may draw from it too. Here the core draws from its
//! own NumPy-identical generator, and the Python object is only created when someone asks
//! for it. From then until the next seeded reset (which, in Gymnasium too, replaces the
//! object) the two are linked: before each core operation the core takes the object's
//! state, after it the object takes the core's. Unlinked, a step costs no Python calls.

use crate::rng::{pull_from_numpy, push_to_numpy, seed_sequence};
use fastgym_core::rng::{Generator, SeedSequence};
use pyo3::prelude::*;

#[derive(Default)]
pub struct RngSlot {
    pub rng: Option<Generator>,
    pub linked: Option<Py<PyAny>>,
}

impl RngSlot {
    /// Seeds from an integer seed given as little-endian bytes, dropping any link.
    pub fn seed(&mut self, seed: &[u8]) {
        self.linked = None;
        self.rng = Some(Generator::from_seed_sequence(&seed_sequence(seed, &[])));
    }

    /// Seeds from fresh OS entropy, returning the entropy (Gymnasium's `np_random_seed`).
    pub fn seed_from_entropy(&mut self) -> PyResult<u128> {
        let (seq, entropy) = SeedSequence::from_os_entropy()
            .map_err(|e| pyo3::exceptions::PyOSError::new_err(format!("no OS entropy: {e}")))?;
        self.linked = None;
        self.rng = Some(Generator::from_seed_sequence(&seq));
        Ok(entropy)
    }

    /// The generator to draw from; a clear `ResetNeeded` if it was never seeded (a state
    /// set by hand before the first reset, or a corrupt pickle), never a panic.
    #[inline(always)]
    pub fn generator(&mut self) -> PyResult<&mut Generator> {
        self.rng.as_mut().ok_or_else(|| {
            crate::errors::ResetNeeded::new_err("the env has no random generator yet: call reset() first")
        })
    }

    /// Runs `f` with the generator, in step with the linked NumPy object: its state is taken
    /// first and given back after. A `ResetNeeded` if the generator was never seeded.
    #[inline(always)]
    pub fn draw<T>(&mut self, py: Python<'_>, f: impl FnOnce(&mut Generator) -> T) -> PyResult<T> {
        self.before(py)?;
        let out = f(self.generator()?);
        self.after(py)?;
        Ok(out)
    }

    /// Takes the linked object's state, if linked. Call before drawing.
    #[inline(always)]
    pub fn before(&mut self, py: Python<'_>) -> PyResult<()> {
        if let Some(gen) = &self.linked {
            self.rng = Some(pull_from_numpy(gen.bind(py))?);
        }
        Ok(())
    }

    /// Gives the linked object the core's state, if linked. Call after drawing.
    #[inline(always)]
    pub fn after(&mut self, py: Python<'_>) -> PyResult<()> {
        if let (Some(gen), Some(rng)) = (&self.linked, &self.rng) {
            push_to_numpy(py, rng, gen.bind(py))?;
        }
        Ok(())
    }

    /// Links `generator` (a NumPy `Generator(PCG64)`) and gives it the core's state.
    pub fn link_pushing(&mut self, py: Python<'_>, generator: Bound<'_, PyAny>) -> PyResult<()> {
        if let Some(rng) = &self.rng {
            push_to_numpy(py, rng, &generator)?;
        }
        self.linked = Some(generator.unbind());
        Ok(())
    }

    /// Links `generator` and takes its state (`env.np_random = generator`).
    pub fn link_pulling(&mut self, generator: Bound<'_, PyAny>) -> PyResult<()> {
        self.rng = Some(pull_from_numpy(&generator)?);
        self.linked = Some(generator.unbind());
        Ok(())
    }

    pub fn linked_object(&self, py: Python<'_>) -> Option<Py<PyAny>> {
        self.linked.as_ref().map(|g| g.clone_ref(py))
    }

    /// The current state, taking the linked object's first.
    pub fn current(&mut self, py: Python<'_>) -> PyResult<Option<Generator>> {
        self.before(py)?;
        Ok(self.rng)
    }
}

/// The Python methods every env core shares, for a pyclass with an `RngSlot` field `slot`
/// (or `$inner.slot`): seeding, the generator's state, and linking it with `env.np_random`.
#[macro_export]
macro_rules! rng_slot_methods {
    ($ty:ty) => {
        $crate::rng_slot_methods!(@impl $ty, self => self);
    };
    ($ty:ty, $inner:tt) => {
        $crate::rng_slot_methods!(@impl $ty, self => self.$inner);
    };
    (@impl $ty:ty, $self:ident => $owner:expr) => {
        #[pyo3::pymethods]
        impl $ty {
            /// Whether the generator has been seeded (by a seed or by OS entropy).
            #[getter]
            fn seeded(&$self) -> bool {
                $owner.slot.rng.is_some()
            }

            /// Seeds with `SeedSequence(seed)`, the seed given as little-endian bytes.
            fn seed(&mut $self, seed: &[u8]) {
                $owner.slot.seed(seed);
            }

            /// Seeds from OS entropy and returns it.
            fn seed_from_entropy(&mut $self) -> pyo3::PyResult<u128> {
                $owner.slot.seed_from_entropy()
            }

            /// The generator state `(state, inc, has_uint32, uinteger)`, or None if never seeded.
            fn rng_state(&mut $self, py: pyo3::Python<'_>) -> pyo3::PyResult<Option<$crate::rng::RngState>> {
                Ok($owner.slot.current(py)?.as_ref().map($crate::rng::to_state))
            }

            fn set_rng_state(&mut $self, py: pyo3::Python<'_>, state: $crate::rng::RngState) -> pyo3::PyResult<()> {
                $owner.slot.rng = Some($crate::rng::from_state(state));
                $owner.slot.after(py)
            }

            /// Links a NumPy Generator as `np_random`, giving it the core's state.
            fn link_generator(
                &mut $self,
                py: pyo3::Python<'_>,
                generator: pyo3::Bound<'_, pyo3::PyAny>,
            ) -> pyo3::PyResult<()> {
                $owner.slot.link_pushing(py, generator)
            }

            /// Adopts a NumPy Generator as `np_random`, taking its state.
            fn adopt_generator(&mut $self, generator: pyo3::Bound<'_, pyo3::PyAny>) -> pyo3::PyResult<()> {
                $owner.slot.link_pulling(generator)
            }

            fn linked_generator(&$self, py: pyo3::Python<'_>) -> Option<pyo3::Py<pyo3::PyAny>> {
                $owner.slot.linked_object(py)
            }
        }
    };
}
