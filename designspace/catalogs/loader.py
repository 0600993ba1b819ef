"""Component catalogues: CSV files with a units/range schema and provenance on every row.

``load_catalogs()`` reads ``catalogs/schema.yaml`` and every family it declares, validates each
row (units are declared per column in the schema, values must parse and lie in range, ids are
unique, provenance is present) and returns a :class:`Catalogs` mapping of families to parts.
"""

from __future__ import annotations

import csv
import functools
import hashlib
import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

import yaml

from ..errors import CatalogError
from ..files import load_yaml_text, parse_finite

PROVENANCE_COLUMNS = ("source", "location", "kind", "estimated_fields", "note")
PROVENANCE_KINDS = ("datasheet", "paper", "measured", "estimated", "derived")
TEXT_COLUMNS = ("id", "maker", "model")
DEFAULT_DIR = Path(__file__).resolve().parents[2] / "catalogs"


@dataclass(frozen=True)
class Part:
    """One catalogue row: numeric values in SI, text fields, and its provenance."""

    family: str
    id: str
    values: Mapping[str, Any]
    provenance: Mapping[str, str]

    def __getitem__(self, key: str) -> Any:
        try:
            return self.values[key]
        except KeyError:
            raise CatalogError(
                f"catalogue {self.family}: part {self.id!r} has no column {key!r}"
            ) from None

    def get(self, key: str, default: Any = None) -> Any:
        v = self.values.get(key, default)
        return default if (isinstance(v, float) and math.isnan(v)) else v

    @property
    def estimated_fields(self) -> tuple[str, ...]:
        raw = self.provenance.get("estimated_fields", "")
        return tuple(s for s in raw.split(";") if s)

    def is_estimated(self, column: str) -> bool:
        return self.provenance.get("kind") == "estimated" or column in self.estimated_fields


@dataclass(frozen=True)
class Family:
    name: str
    path: Path
    units: Mapping[str, str]
    parts: Mapping[str, Part]
    sha256: str

    def __getitem__(self, part_id: str) -> Part:
        try:
            return self.parts[part_id]
        except KeyError:
            valid = ", ".join(sorted(self.parts))
            raise CatalogError(f"unknown {self.name} id {part_id!r} (valid: {valid})") from None

    def __iter__(self) -> Iterator[Part]:
        return iter(self.parts.values())

    def __len__(self) -> int:
        return len(self.parts)

    def to_dataframe(self):
        import pandas as pd

        rows = [{"id": p.id, **p.values, **p.provenance} for p in self]
        return pd.DataFrame(rows)


@dataclass(frozen=True)
class Catalogs:
    directory: Path
    families: Mapping[str, Family] = field(default_factory=dict)

    def __getitem__(self, name: str) -> Family:
        try:
            return self.families[name]
        except KeyError:
            raise CatalogError(
                f"no catalogue family {name!r} (have: {', '.join(self.families)})"
            ) from None

    def hashes(self) -> dict[str, str]:
        return {name: fam.sha256 for name, fam in self.families.items()}


def _parse_number(text: str, where: str) -> float:
    return parse_finite(text, where, CatalogError)


def load_family(name: str, spec: Mapping[str, Any], directory: Path) -> Family:
    """Load and validate one family CSV against its schema entry."""
    path = directory / spec["file"]
    label = f"{path.parent.name}/{path.name}"
    if not path.is_file():
        raise CatalogError(f"{label}: file not found")
    raw = path.read_bytes()
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise CatalogError(f"{label}: not UTF-8 ({exc.reason} at byte {exc.start})") from None
    reader = csv.reader(text.splitlines())
    try:
        header = next(reader)
    except StopIteration:
        raise CatalogError(f"{label}: empty file (no header row)") from None
    columns: Mapping[str, Mapping[str, Any]] = spec["columns"]
    needed = ["id", *columns, *PROVENANCE_COLUMNS]
    missing = [c for c in needed if c not in header]
    if missing:
        raise CatalogError(f"{label}: header lacks column(s) {', '.join(missing)}")
    if len(set(header)) != len(header):
        dup = sorted({c for c in header if header.count(c) > 1})
        raise CatalogError(f"{label}: duplicate header column(s) {', '.join(dup)}")
    parts: dict[str, Part] = {}
    for rownum, cells in enumerate(reader, start=2):
        if not cells or all(not c.strip() for c in cells):
            continue
        if len(cells) != len(header):
            raise CatalogError(
                f"{label} row {rownum}: {len(cells)} cells, header has {len(header)}"
            )
        row = dict(zip(header, (c.strip() for c in cells)))
        pid = row["id"]
        if not pid:
            raise CatalogError(f"{label} row {rownum} column id: empty")
        if pid in parts:
            raise CatalogError(f"{label} row {rownum} column id: duplicate id {pid!r}")
        values: dict[str, Any] = {c: row[c] for c in TEXT_COLUMNS if c in row and c != "id"}
        for col, decl in columns.items():
            cell = row[col]
            where = f"{label} row {rownum} column {col}"
            if cell == "":
                if decl.get("required", True):
                    raise CatalogError(f"{where}: required value is empty")
                values[col] = math.nan
                continue
            if "choices" in decl:
                if cell not in decl["choices"]:
                    raise CatalogError(f"{where}: {cell!r} not one of {', '.join(decl['choices'])}")
                values[col] = cell
                continue
            if "min" not in decl and "max" not in decl:
                values[col] = cell
                continue
            v = _parse_number(cell, where)
            lo, hi = float(decl.get("min", -math.inf)), float(decl.get("max", math.inf))
            if not lo <= v <= hi:
                unit = decl.get("unit", "")
                raise CatalogError(
                    f"{where}: {v:g} outside [{lo:g}, {hi:g}] {unit}".rstrip() + _unit_hint(v, unit)
                )
            values[col] = v
        prov = {c: row[c] for c in PROVENANCE_COLUMNS}
        for c in ("source", "location", "kind"):
            if not prov[c]:
                raise CatalogError(f"{label} row {rownum} column {c}: provenance is missing")
        if prov["kind"] not in PROVENANCE_KINDS:
            raise CatalogError(
                f"{label} row {rownum} column kind: {prov['kind']!r} not one of "
                f"{', '.join(PROVENANCE_KINDS)}"
            )
        for est in filter(None, prov["estimated_fields"].split(";")):
            if est not in columns:
                raise CatalogError(
                    f"{label} row {rownum} column estimated_fields: {est!r} is not a column"
                )
        for a, op, b in spec.get("checks", []):
            va, vb = values.get(a), values.get(b)
            if (
                isinstance(va, float)
                and isinstance(vb, float)
                and not (math.isnan(va) or math.isnan(vb))
            ):
                ok = va >= vb if op == ">=" else va > vb
                if not ok:
                    raise CatalogError(
                        f"{label} row {rownum} column {a}: {va:g} must be {op} {b} ({vb:g})"
                    )
        parts[pid] = Part(name, pid, MappingProxyType(values), MappingProxyType(prov))
    if not parts:
        raise CatalogError(f"{label}: no data rows")
    units = MappingProxyType({c: str(d.get("unit", "")) for c, d in columns.items()})
    return Family(name, path, units, MappingProxyType(parts), hashlib.sha256(raw).hexdigest())


CHECK_OPS = (">=", ">")  # what the row checks evaluate


def _unit_hint(value: float, unit: str) -> str:
    """What a value out of its range may have been written in: rpm for rad/s, mm for m."""
    if unit == "rad/s":
        return f" (in rpm? {value:g} rpm is {value * math.pi / 30:.4g} rad/s)"
    if unit == "m" and value > 1:
        return f" (in mm? {value:g} mm is {value / 1e3:g} m)"
    return ""


def _check_schema(schema: Any, label: str) -> None:
    """The schema's own shape: a mapping of families, each a file and a mapping of columns, each
    column a unit, a finite range and whether it is required; a one-line :class:`CatalogError`
    naming the field otherwise."""

    def fail(where: str, what: str):
        raise CatalogError(f"{label}: {where}: {what}")

    if not isinstance(schema, Mapping):
        fail("(top level)", "expected a mapping with families")
    fams = schema.get("families")
    if not isinstance(fams, Mapping) or not fams:
        fail("families", "missing or not a mapping of family -> file and columns")
    for name, spec in fams.items():
        if not isinstance(spec, Mapping):
            fail(f"families.{name}", "expected a mapping with file and columns")
        if not isinstance(spec.get("file"), str) or not spec["file"]:
            fail(f"families.{name}.file", "missing or not a file name")
        cols = spec.get("columns")
        if not isinstance(cols, Mapping) or not cols:
            fail(f"families.{name}.columns", "missing or not a mapping of column -> declaration")
        for col, decl in cols.items():
            where = f"families.{name}.columns.{col}"
            if not isinstance(decl, Mapping):
                fail(where, "expected a mapping (unit, min, max, required)")
            bounds = {}
            for key in ("min", "max"):
                if key not in decl:
                    continue
                v = decl[key]
                try:  # YAML reads 1.0e6 (no sign in the exponent) as text
                    bounds[key] = float(v) if not isinstance(v, bool) else math.nan
                except (TypeError, ValueError):
                    bounds[key] = math.nan
                if not math.isfinite(bounds[key]):
                    fail(f"{where}.{key}", f"{v!r} is not a finite number")
            if len(bounds) == 2 and not bounds["min"] < bounds["max"]:
                fail(where, f"min {decl['min']!r} is not below max {decl['max']!r}")
            choices = decl.get("choices", [""])
            if not (
                isinstance(choices, list) and choices and all(isinstance(c, str) for c in choices)
            ):
                fail(f"{where}.choices", f"{choices!r} is not a list of names")
            if "unit" in decl and not isinstance(decl["unit"], str):
                fail(f"{where}.unit", f"{decl['unit']!r} is not a unit name")
            if "required" in decl and not isinstance(decl["required"], bool):
                fail(f"{where}.required", f"{decl['required']!r} is not true or false")
        checks = spec.get("checks", [])
        if not isinstance(checks, list):
            fail(f"families.{name}.checks", "expected a list of [column, operator, column]")
        for i, chk in enumerate(checks):
            ok = isinstance(chk, list) and len(chk) == 3 and chk[1] in CHECK_OPS
            if not ok or chk[0] not in cols or chk[2] not in cols:
                fail(f"families.{name}.checks[{i}]", f"{chk!r} is not [column, operator, column]")


def load_catalogs(directory: str | Path | None = None) -> Catalogs:
    """Load every family declared in ``<directory>/schema.yaml`` (default: the bundled
    catalogues); read once per process while no file of the folder changes (the catalogues are
    read-only, so every caller may share them)."""
    directory = Path(directory) if directory is not None else DEFAULT_DIR
    try:
        files = sorted(p for p in directory.iterdir() if p.is_file())
        signature = tuple((p.name, p.stat().st_mtime_ns, p.stat().st_size) for p in files)
    except OSError:
        return _load_catalogs(directory)  # the error names what is missing
    return _cached_catalogs(directory, signature)


@functools.lru_cache(maxsize=8)
def _cached_catalogs(directory: Path, signature: tuple) -> Catalogs:
    return _load_catalogs(directory)


def _load_catalogs(directory: Path) -> Catalogs:
    schema_path = directory / "schema.yaml"
    if not schema_path.is_file():
        raise CatalogError(f"{schema_path}: catalogue schema not found")
    try:
        schema = load_yaml_text(schema_path.read_text())
    except yaml.YAMLError as exc:
        raise CatalogError(f"{schema_path}: invalid YAML ({str(exc).splitlines()[0]})") from None
    _check_schema(schema, str(schema_path))
    fams = {name: load_family(name, spec, directory) for name, spec in schema["families"].items()}
    return Catalogs(directory, MappingProxyType(fams))
