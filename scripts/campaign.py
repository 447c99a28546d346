#!/usr/bin/env python3
"""The command line of `bicopter_tools.campaign` (installed into .venv by scripts/setup.sh);
`--help` tells what it does."""
from bicopter_tools.campaign import cli

if __name__ == "__main__":
    cli()
