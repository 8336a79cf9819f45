"""``python -m dsfem ...``: the same command line as ``dsfem ...``."""

import sys

from dsfem.cli import main

if __name__ == "__main__":
    sys.exit(main())
