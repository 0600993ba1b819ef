"""Component catalogues: CSV families with a units/range schema and provenance on every row.

Owns: reading and validating ``catalogs/*.csv`` against ``catalogs/schema.yaml``.
May import: :mod:`designspace.errors`, :mod:`designspace.files`.
"""

from .loader import DEFAULT_DIR, Catalogs, Family, Part, load_catalogs, load_family

__all__ = ["DEFAULT_DIR", "Catalogs", "Family", "Part", "load_catalogs", "load_family"]
