"""Our symmetric second-order (biquadratic) passive design, geometry searched and refined.

    python -m studies.second_order --out DIR [--quick] [--deck NAME|FILE]
        [--seed-from FIRST_ORDER_DIR/result.json] [--speed-margin M] [-v]

Y(s) = (x2 s^2 + x1 s + x0)/(s^2 + d1 s + d0) on both flaps, positive real by certificate; see
studies.passive_design for what is searched, evaluated and written. With --speed-margin M
every design is also kept stable up to (1 + M) max U_i (an error if springs to ground
would be needed for that: see python -m studies.frontier). With --seed-from, the
first-order designs (embedded in second order) seed the search, so it ends no worse than them.
"""

import sys

from .common import cli
from .passive_design import main as _main


@cli
def main(argv=None) -> int:
    return _main(argv, order=2)


if __name__ == "__main__":
    sys.exit(main())
