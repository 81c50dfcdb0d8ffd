"""lamarckctl: Darwinian and Lamarckian evolution of modular robots that learn their controllers.

Bodies are tree genotypes of core, brick and hinge modules (:mod:`lamarckctl.body`), simulated in
MuJoCo (:mod:`lamarckctl.sim`); every body learns its controller with CMA-ES
(:mod:`lamarckctl.learn`); bodies evolve in a (mu + lambda) loop (:mod:`lamarckctl.evolve`) whose
every individual is kept in a SQLite store (:mod:`lamarckctl.store`).

Importing lamarckctl first fixes the process's floating-point kernels, before numpy loads
(:mod:`lamarckctl.arithmetic`: portable arithmetic, so results do not depend on the machine).
"""

from lamarckctl.arithmetic.pin import current_pin as _current_pin

_current_pin()

__version__ = "0.1.0"

__all__ = ["__version__"]
