"""Designs, requirements and their evaluation: the one visible orchestration.

Owns: the frozen design and requirements files (:mod:`.schema`), resolving a design against the
catalogues and evaluating it over the stroke (:mod:`.evaluate`), and the YAML export
(:mod:`.export`), the paper's designs (:mod:`.paper`: each mechanism's template), the checks
(:mod:`.checks`) and the duty cycle (:mod:`.duty`). Identified effects reach a design through the
calibration contract (:mod:`designspace.calibration`). May import: :mod:`designspace.models`,
:mod:`designspace.catalogs`, :mod:`designspace.files`, :mod:`designspace.errors`,
:mod:`designspace.constants`.
"""
