"""`python -m fastgym` runs the command line."""

import sys

from fastgym.cli import main

sys.exit(main())
