"""The exceptions fastgym raises. Each is also the ordinary Python or Gymnasium exception a
caller would catch for the same mistake, so existing ``except`` clauses keep working."""

from __future__ import annotations

import difflib

import gymnasium.error


class FastgymError(Exception):
    """Base class of fastgym's own exceptions."""


class InvalidAction(FastgymError, ValueError, AssertionError):
    """An action outside the action space, or of the wrong type, dtype or shape (also an
    ``AssertionError``, which Gymnasium's envs raise for an action their space refuses)."""


class InvalidActionType(InvalidAction, TypeError):
    """An action of a type the env cannot take where Gymnasium's env raises ``TypeError``
    for it (a NumPy array given to a toy-text env, which looks the action up in ``P[s]``)."""


class InvalidActionKey(InvalidAction, KeyError):
    """An action outside a toy-text env's ``Discrete`` space: also the ``KeyError`` that
    Gymnasium's env raises when it looks the action up in ``P[s]``."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


class ResetNeeded(FastgymError, gymnasium.error.ResetNeeded):
    """``step`` before ``reset``, or after the episode ended."""


class UnknownEnv(FastgymError, gymnasium.error.NameNotFound):
    """An env id that is not registered."""


class BadKeyword(FastgymError, TypeError):
    """A keyword argument the env does not take."""


class NoDisplay(FastgymError, RuntimeError):
    """``render_mode="human"`` with no display to show the window on."""


class ConcurrentUse(FastgymError, RuntimeError):
    """An env called from a second thread while another thread is inside it: an env is
    not to be used from two threads at once."""


def nearest(word: str, choices, n: int = 3) -> list[str]:
    """The registered names closest to ``word``, best first."""
    choices = list(choices)
    close = difflib.get_close_matches(word, choices, n=n, cutoff=0.5)
    if not close:
        lowered = {c.lower(): c for c in choices}
        close = [lowered[c] for c in difflib.get_close_matches(word.lower(), list(lowered), n=n, cutoff=0.4)]
    return close


def suggestion(word: str, choices) -> str:
    """`` Did you mean 'x'?`` or the empty string."""
    close = nearest(word, choices)
    if not close:
        return ""
    return " Did you mean " + " or ".join(repr(c) for c in close) + "?"


class InvalidArgument(FastgymError, ValueError):
    """An argument of a tabular algorithm (``fastgym.mc``, ``td``, ``dp``) out of its range
    or ill-formed: the message names it, its value and what was expected."""


class ArgumentTypeError(InvalidArgument, TypeError):
    """An argument of the wrong type (also a ``TypeError``), e.g. an env without a
    ``Discrete`` action space, or a flag that is not True or False."""


class InvalidPolicy(InvalidArgument, TypeError):
    """A policy that cannot be read (``fastgym.policy``): of no accepted form, or giving at
    some observation something that is neither an action nor a row of action probabilities.
    Both a ``ValueError`` and a ``TypeError``, as the mistakes it stands for were before."""


class InvalidPolicyAction(InvalidPolicy, InvalidAction):
    """A policy that gives, at some observation (the message names it), an action outside
    the env's action space."""


class NotConverged(FastgymError, RuntimeError):
    """Dynamic programming ran out of sweeps without converging: usually returns that are
    unbounded (``gamma=1`` with states that never end an episode)."""
