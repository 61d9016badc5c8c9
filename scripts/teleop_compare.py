#!/usr/bin/env python3
"""Thin wrapper: the same as the `teleop-compare` console script."""

import sys

from teleop_env.apps.compare import main

if __name__ == "__main__":
    sys.exit(main())
