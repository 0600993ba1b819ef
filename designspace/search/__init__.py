"""Design-space search (home of the search capability).

Will own: the problem definition (variables, normalised constraints, objectives) built on
:mod:`designspace.design.evaluate`, apart from the algorithm adapters (Optuna, CasADi/IPOPT,
cvxpy, exhaustive enumeration), and the Pareto analysis.
May import: :mod:`designspace.design`, :mod:`designspace.ride`, :mod:`designspace.models`,
:mod:`designspace.catalogs`, the base modules.
"""
