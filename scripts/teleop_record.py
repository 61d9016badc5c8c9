#!/usr/bin/env python3
"""Thin wrapper: the same as the `teleop-record` console script."""

import sys

from teleop_env.apps.record import main

if __name__ == "__main__":
    sys.exit(main())
