"""``python -m pinchgrasp``: the command-line interface."""

from pinchgrasp.cli import main

if __name__ == "__main__":
    raise SystemExit(main())
