#!/usr/bin/env python3
"""Thin wrapper: the same as the `teleop-train` console script."""

import sys

from teleop_env.apps.train import main

if __name__ == "__main__":
    sys.exit(main())
