"""The controller (brain) of a body: a fully connected network from body state to hinge targets.

SPEC §3: ``[9 + h, 32, 16, 32, h]``, tanh hidden layers, output ``tanh · π/2``; one flat
parameter vector of ``P = 1392 + 65·h`` numbers in a documented layout (:mod:`.layout`), evaluated
for a whole batch of parameter vectors at once (:mod:`.network`). Pure numpy, no I/O.
"""

from lamarckctl.brain.layout import HIDDEN, N_BODY_INPUTS, BrainLayout, n_params
from lamarckctl.brain.network import OUTPUT_SCALE, Brain, forward, layout_for

__all__ = [
    "HIDDEN",
    "N_BODY_INPUTS",
    "OUTPUT_SCALE",
    "Brain",
    "BrainLayout",
    "forward",
    "layout_for",
    "n_params",
]
