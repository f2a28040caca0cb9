//! Pictures as NumPy arrays: `(height, width, 3)` uint8, as Gymnasium's `rgb_array` renders.

use fastgym_core::render::cartpole::cartpole_frame;
use fastgym_core::render::{blackjack_frame_for_card, Canvas, Card};
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray3};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(render_blackjack, m)?)?;
    m.add_function(wrap_pyfunction!(render_cartpole, m)?)?;
    Ok(())
}

/// A canvas as a `(height, width, 3)` uint8 array, handing its buffer over without a copy.
fn to_array<'py>(py: Python<'py>, canvas: Canvas) -> PyResult<Bound<'py, PyArray3<u8>>> {
    let shape = (canvas.height, canvas.width, 3);
    let array = Array3::from_shape_vec(shape, canvas.pixels)
        .map_err(|e| PyRuntimeError::new_err(format!("canvas buffer does not match its size {shape:?}: {e}")))?;
    Ok(array.into_pyarray(py))
}

/// Blackjack-v1's ``rgb_array`` picture for an observation ``(player_sum, dealer_value,
/// usable_ace)`` and the dealer's face-up card ``dealer_card``, named as Gymnasium names it
/// (``env.unwrapped.dealer_top_card_value_str + env.unwrapped.dealer_top_card_suit``): a
/// rank ``A``, ``2``-``9``, ``J``, ``Q`` or ``K`` followed by a suit ``C``, ``D``, ``H`` or
/// ``S``, e.g. ``"KS"``.
///
/// Returns a ``numpy.uint8`` array of shape ``(376, 384, 3)``. Raises ``ValueError`` when
/// ``dealer_card`` does not name a card.
#[pyfunction]
fn render_blackjack<'py>(
    py: Python<'py>,
    player_sum: u8,
    dealer_value: u8,
    usable_ace: bool,
    dealer_card: &str,
) -> PyResult<Bound<'py, PyArray3<u8>>> {
    let card = Card::parse(dealer_card).map_err(|e| PyValueError::new_err(format!("dealer_card: {e}")))?;
    let canvas = py.detach(|| blackjack_frame_for_card(player_sum, dealer_value, usable_ace, card));
    to_array(py, canvas)
}

/// CartPole's ``rgb_array`` picture for cart position ``x`` and pole angle ``theta``
/// (radians), with Gymnasium's ``x_threshold`` (half the width shown, in metres) and
/// ``length`` (half the pole's length). Returns a ``numpy.uint8`` array of shape
/// ``(400, 600, 3)``.
#[pyfunction]
#[pyo3(signature = (x, theta, x_threshold=2.4, length=0.5))]
fn render_cartpole<'py>(
    py: Python<'py>,
    x: f64,
    theta: f64,
    x_threshold: f64,
    length: f64,
) -> PyResult<Bound<'py, PyArray3<u8>>> {
    let canvas = py.detach(|| cartpole_frame(x, theta, x_threshold, length));
    to_array(py, canvas)
}
