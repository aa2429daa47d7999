"""``python -m fuzzy_agent``: see :mod:`fuzzy_agent.cli`."""

import sys

from fuzzy_agent.cli import main

if __name__ == "__main__":
    sys.exit(main())
