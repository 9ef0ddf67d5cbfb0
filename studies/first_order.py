"""Our symmetric first-order passive design, geometry searched and refined.

    python -m studies.first_order --out DIR [--quick] [--deck NAME|FILE] [--speed-margin M] [-v]

Y(s) = (x1 s + x0)/(s + d0) on both flaps, positive real by certificate; see
studies.passive_design for what is searched, evaluated and written. With --speed-margin M
every design is also kept stable up to (1 + M) max U_i (an error if springs to ground
would be needed for that: see python -m studies.frontier).
"""

import sys

from .common import cli
from .passive_design import main as _main


@cli
def main(argv=None) -> int:
    return _main(argv, order=1)


if __name__ == "__main__":
    sys.exit(main())
