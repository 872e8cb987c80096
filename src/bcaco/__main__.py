"""``python -m bcaco``: the same command line as the ``bcaco`` script."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
