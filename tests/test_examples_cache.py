"""The virtual-rig examples' disk cache (designspace.reporting.examples): a log is simulated once,
read back identical, replaced when its file is damaged, and kept under a digest of the code that
makes it."""

import numpy as np

from designspace.reporting import examples


def test_a_case_is_simulated_once_and_read_back(tmp_path, monkeypatch):
    monkeypatch.setattr(examples, "CACHE", tmp_path / "cache")
    calls = []

    def simulate(case):
        calls.append(case)
        return {"case": case, "x": np.arange(5.0)}

    first = examples.cached_example("(none)", simulate)
    again = examples.cached_example("(none)", simulate)
    assert calls == ["(none)"] and again["case"] == "(none)"
    np.testing.assert_array_equal(again["x"], first["x"])
    path = examples.example_path("(none)")
    assert path.parent.name == examples.code_digest() and path.name == "none.pkl"
    path.write_bytes(b"not a pickle")  # a damaged file: simulated again and replaced
    assert examples.cached_example("(none)", simulate)["case"] == "(none)"
    assert calls == ["(none)", "(none)"]
    assert examples.cached_example("(none)", simulate)["case"] == "(none)" and len(calls) == 2
    assert not [p for p in path.parent.iterdir() if p.name.endswith(".tmp")]


def test_the_cached_example_log_is_the_simulated_one(tmp_path, monkeypatch):
    from designspace.reporting.precompute import simulate_example

    monkeypatch.setattr(examples, "CACHE", tmp_path / "cache")
    fresh = simulate_example("(none)")
    examples.cached_example("(none)", lambda case: fresh)
    kept = examples.cached_example("(none)", lambda case: None)
    assert sorted(kept.data) == sorted(fresh.data)
    for k in fresh.data:
        np.testing.assert_array_equal(kept.data[k], fresh.data[k])
    assert kept.declared == fresh.declared and kept.experiment == fresh.experiment
    assert "(none)" not in examples.missing_examples()


def test_the_digest_follows_the_simulations_source(tmp_path, monkeypatch):
    digest = examples.code_digest()
    assert len(digest) == 16
    assert any((examples.PACKAGE / f).is_dir() for f in examples.SOURCES)
    examples.code_digest.cache_clear()
    assert examples.code_digest() == digest  # the same code, the same folder
    # a changed source file makes a new folder (a copy of the package, one file edited)
    source = tmp_path / "designspace"
    for folder in examples.SOURCES:
        for path in (examples.PACKAGE / folder).rglob("*.py"):
            (source / path.relative_to(examples.PACKAGE)).parent.mkdir(parents=True, exist_ok=True)
            (source / path.relative_to(examples.PACKAGE)).write_bytes(path.read_bytes())
    monkeypatch.setattr(examples, "PACKAGE", source)
    try:
        examples.code_digest.cache_clear()
        assert examples.code_digest() == digest
        edited = source / "models" / "road.py"
        edited.write_text(edited.read_text() + "\n# edited\n")
        examples.code_digest.cache_clear()
        assert examples.code_digest() != digest
    finally:
        examples.code_digest.cache_clear()
