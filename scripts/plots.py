#!/usr/bin/env python3
"""The command line of `bicopter_tools.plots` (installed into .venv by scripts/setup.sh);
`--help` tells what it does."""
from bicopter_tools.plots import main

if __name__ == "__main__":
    main()
