"""``python -m helidyn``: the command line."""

import sys

from helidyn.cli.main import program

if __name__ == "__main__":
    sys.exit(program())
