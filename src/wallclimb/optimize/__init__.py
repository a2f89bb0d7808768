"""Automatic strategy search: CMA-ES over a strategy's numbers (:mod:`.params`, :mod:`.objective`, :mod:`.cmaes`)."""
