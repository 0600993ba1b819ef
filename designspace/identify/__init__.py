"""Measured-data loop: rig logs in, missing effects found, calibrations out.

Owns: the rig-log contract reader and writer (:mod:`.logs`), the nominal prediction from the
measured motion (:mod:`.nominal`), the effect library (:mod:`.effects`), the cross-validated
selection (:mod:`.selection`), the contract JSON and the design calibration (:mod:`.results`), and
an independent forward simulation that writes contract logs (:mod:`.virtual_rig`). May import:
:mod:`designspace.models` (mechanisms), :mod:`designspace.design` (a log may declare a design file),
:mod:`designspace.catalogs`, the base modules.
"""
