"""``python -m helidyn``: the command line."""

import sys

from helidyn.cli.main import main

if __name__ == "__main__":
    sys.exit(main())
