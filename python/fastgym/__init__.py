"""fastgym: Gymnasium's environments, exact and fast, with the tabular algorithms and the
pictures a course on them needs.

>>> import fastgym
>>> env = fastgym.make("Blackjack-v1")
>>> obs, info = env.reset(seed=0)
"""

from fastgym import _core, error, spaces
from fastgym.registration import make, pprint_registry, register, registry, spec

__version__ = _core.__version__

register(
    id="Blackjack-v1",
    entry_point="fastgym.envs.toy_text.blackjack:BlackjackEnv",
    kwargs={"sab": True, "natural": False},
)

__all__ = ["make", "register", "spec", "pprint_registry", "registry", "spaces", "error", "__version__"]
