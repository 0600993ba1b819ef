"""Design-space search over the catalogues and the mechanisms the registry offers.

Owns: the design space (:mod:`.space`: the choices and bounds, each mechanism's from its
``Mechanism``), the problem (:mod:`.problem`: normalised constraints and objectives built on
:mod:`designspace.design.evaluate`), apart from the algorithm adapters (Optuna in
:mod:`.optuna_search`, CasADi/IPOPT in :mod:`.geometry_nlp`, cvxpy in :mod:`.springs`,
exhaustive enumeration in :mod:`.exhaustive`), the Pareto analysis (:mod:`.pareto`) and the
headless jobs and their storage (:mod:`.jobs`).
May import: :mod:`designspace.design`, :mod:`designspace.ride`, :mod:`designspace.models`,
:mod:`designspace.catalogs`, the base modules.
"""
