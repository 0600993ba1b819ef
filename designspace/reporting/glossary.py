"""Short definitions of the terms a reader meets on the dashboard (tooltips), one place for all
pages; ``docs/glossary.md`` has the full table of names and units."""

TERMS = {
    "PAS": "passive seat: spring and damper only (the sweep varies the seat damping)",
    "FAS": (
        "full-state active seat: a discrete LQR on all ten states of the half car and seat that "
        "minimises seat acceleration squared plus q times stroke squared"
    ),
    "FASr": (
        "reduced-state active seat: two gains on the stroke and the seat velocity only (what a "
        "seat can measure), tuned for the same cost as FAS"
    ),
    "q": (
        "q [1/s^4]: the LQR weight on the suspension stroke against the seat acceleration; a "
        "larger q buys less stroke with less comfort. The paper prints q = 1e4 (FAS) and 5e4 "
        "(FASr), read here either as printed (SI) or per g squared"
    ),
    "torque_constant": (
        "torque_constant (K_m): the drive's torque constant as the rig sees it, delivered "
        "torque / torque reference (nominally 1)"
    ),
}


def tip(*names: str) -> str:
    """The definitions of ``names``, one per line, for a widget's ``help``."""
    return "\n\n".join(TERMS[n] for n in names)
