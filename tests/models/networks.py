"""Rack networks for the models tests (a helper module, not a test file).

models.NetworkAdmittance takes K0(s) as a python-control LTI object and the springs to ground
apart; these build it from per-channel coefficients with python-control alone (no synth), so
the tests say in numbers which network they close the loop with.
"""

import control
import numpy as np

from models import NetworkAdmittance


def diagonal_network(num, den, springs=()) -> NetworkAdmittance:
    """K(s) = diag(K_j) / s + diag(num_j / den_j), coefficients in descending powers of s."""
    channels = [control.ss(control.tf(list(n), list(d))) for n, d in zip(num, den)]
    return NetworkAdmittance(control.append(*channels), springs=springs)


def static_network(dampers, springs=()) -> NetworkAdmittance:
    """K(s) = diag(K_j) / s + diag(c_j): a damper c_j [N s/m] (0: none) and a spring K_j
    [N/m] on each rack, no network state."""
    m = len(dampers)
    gain = control.ss(np.zeros((0, 0)), np.zeros((0, m)), np.zeros((m, 0)),
                      np.diag(np.asarray(dampers, dtype=float)))
    return NetworkAdmittance(gain, springs=springs)
