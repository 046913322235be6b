"""``python -m taichi_driftwood.demo bend|forest|bare_bar [--quick|--paper]``: see demo/driftwood.py."""

import sys

from .driftwood import main

if __name__ == "__main__":
    sys.exit(main())
