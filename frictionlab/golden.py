"""`python -m frictionlab.golden`, the name the golden-results check had before the layers
(docs/architecture.md): scripts and CI jobs that call it keep working. The check lives in
frictionlab.verify.golden."""

import sys

from frictionlab.verify.golden import main

if __name__ == "__main__":
    sys.exit(main())
