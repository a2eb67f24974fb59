"""`python -m frictionlab` is the `frictionlab` command."""

import sys

from frictionlab.entry import main

sys.exit(main())
