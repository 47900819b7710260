"""The truth side of the paper check: every true quantity, from Pinocchio and the core.

Nothing here uses a formula of the paper, and nothing imports
:mod:`wip_pin.paper.printed`. :class:`~wip_pin.paper.truth.pinocchio.Truth`
holds Pinocchio's quantities at the sampled states;
:class:`~wip_pin.paper.truth.context.Context` gives them (and the paper's
symbols under a reading) to the entries, each as a quantity that declares the
reading fields it depends on.
"""
