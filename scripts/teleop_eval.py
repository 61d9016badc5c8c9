#!/usr/bin/env python3
"""Thin wrapper: the same as the `teleop-eval` console script."""

import sys

from teleop_env.apps.eval import main

if __name__ == "__main__":
    sys.exit(main())
