"""fastgym: Gymnasium's environments, exact and fast."""

from fastgym import _core

__version__ = _core.__version__
