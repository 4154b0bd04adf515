"""The pure core (numpy and scipy only, no I/O): the decision engine (``ahp``: crisp and
fuzzy AHP, eqs. 1-20), the cooperative game and its exact solver (``game``, eqs. 21-24),
and 2-D geometry (``geometry``, ``spatial``)."""
