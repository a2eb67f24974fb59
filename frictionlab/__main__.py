"""`python -m frictionlab` is the `frictionlab` command."""

import sys

from frictionlab.cli import main

sys.exit(main())
