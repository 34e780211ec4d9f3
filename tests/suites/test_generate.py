"""Writing and reading a suite folder, and the suite registry."""

from __future__ import annotations

import json

import pytest

from skyhaul_opt.errors import InputError
from skyhaul_opt.suites import SUITES, generate, generate_suite, read_suite, write_suite
from skyhaul_opt.suites.paradise import make_zones, paradise_document


@pytest.fixture(scope="module")
def documents():
    """Three small paradise documents (5 applications) in a fixed order."""
    zones = make_zones(1)
    return [paradise_document(1, zones, zone, 0, 5) for zone in (4, 0, 9)]


def test_write_then_read_round_trips(tmp_path, documents):
    """read_suite returns the manifest and the files in order; each file is its document."""
    folder = tmp_path / "suite"
    manifest_path = write_suite("tiny", documents, folder, 5)
    assert manifest_path == folder / "suite.json"
    manifest, paths = read_suite(folder)
    names = [f"{d['name']}.json" for d in documents]
    assert manifest == {
        "format": "skyhaul-suite",
        "version": 1,
        "suite": "tiny",
        "seed": 5,
        "command": f"skyhaul generate tiny --out {folder.as_posix()} --seed 5",
        "instances": names,
    }
    assert paths == [folder / name for name in names]
    for path, document in zip(paths, documents, strict=True):
        assert json.loads(path.read_text()) == document
    assert sorted(p.name for p in folder.iterdir()) == sorted([*names, "suite.json"])


def test_the_manifest_is_written_last(tmp_path, documents, monkeypatch):
    """Every instance file is written before suite.json, in the suite's order."""
    written = []
    real = generate.atomic_write_text

    def recording(target, text):
        written.append(target.name)
        real(target, text)

    monkeypatch.setattr(generate, "atomic_write_text", recording)
    write_suite("tiny", documents, tmp_path, 1)
    assert written == [*(f"{d['name']}.json" for d in documents), "suite.json"]


def test_a_failed_write_leaves_no_manifest(tmp_path, documents):
    """If an instance file cannot be written, suite.json is not written (folder incomplete)."""
    broken = [documents[0], {**documents[1], "name": "missing-dir/x"}]
    with pytest.raises(InputError):
        write_suite("tiny", broken, tmp_path, 1)
    assert not (tmp_path / "suite.json").exists()
    with pytest.raises(InputError, match=r"suite\.json"):
        read_suite(tmp_path)


def test_read_suite_without_a_manifest_is_an_input_error(tmp_path):
    """A folder without suite.json: InputError on the folder, field suite.json."""
    with pytest.raises(InputError) as caught:
        read_suite(tmp_path)
    assert caught.value.source == str(tmp_path) and caught.value.path == "suite.json"
    assert "skyhaul generate" in caught.value.problem


@pytest.mark.parametrize(
    ("manifest", "field"),
    [
        ({"format": "skyhaul-instance", "instances": []}, "format"),
        ({"instances": []}, "format"),
        (["skyhaul-suite"], "format"),
        ({"format": "skyhaul-suite", "instances": "a.json"}, "instances"),
        ({"format": "skyhaul-suite", "instances": [1, 2]}, "instances"),
        ({"format": "skyhaul-suite"}, "instances"),
    ],
)
def test_read_suite_rejects_a_malformed_manifest(tmp_path, manifest, field):
    """A wrong format or a bad instance list is an InputError naming suite.json and the field."""
    (tmp_path / "suite.json").write_text(json.dumps(manifest))
    with pytest.raises(InputError) as caught:
        read_suite(tmp_path)
    assert caught.value.source == str(tmp_path / "suite.json") and caught.value.path == field


def test_read_suite_rejects_invalid_json(tmp_path):
    """A manifest that is not JSON is an InputError naming suite.json."""
    (tmp_path / "suite.json").write_text("{not json")
    with pytest.raises(InputError, match=r"suite\.json.*invalid JSON"):
        read_suite(tmp_path)


def test_read_suite_names_a_missing_instance_file(tmp_path, documents):
    """A manifest listing a deleted file: InputError naming that file."""
    write_suite("tiny", documents, tmp_path, 1)
    missing = f"{documents[1]['name']}.json"
    (tmp_path / missing).unlink()
    with pytest.raises(InputError) as caught:
        read_suite(tmp_path)
    assert caught.value.path == "instances"
    assert f"missing file {missing}" in caught.value.problem


def test_generate_suite_rejects_an_unknown_name():
    """An unknown suite is an InputError listing the known ones."""
    known = (
        "small, small-multi, medium, paradise, paradise-enough, paradise-enough1,"
        " paradise-enough2, paradise-multi"
    )
    with pytest.raises(InputError, match=rf"unknown suite 'nope' \(known: {known}\)"):
        generate_suite("nope")
    assert set(SUITES) == {
        "small",
        "small-multi",
        "medium",
        "paradise",
        "paradise-enough",
        "paradise-enough1",
        "paradise-enough2",
        "paradise-multi",
    }


def test_generate_suite_validates_every_document(monkeypatch, documents):
    """A registered generator's documents are validated as instances (errors name them)."""
    bad = json.loads(json.dumps(documents[0]))
    bad["applications"][0]["demand_mbps"] = -1
    monkeypatch.setitem(SUITES, "stub", lambda seed: [documents[1], bad])
    with pytest.raises(InputError, match=rf"{bad['name']}.*demand_mbps"):
        generate_suite("stub")
    monkeypatch.setitem(SUITES, "stub", lambda seed: documents[:seed])
    assert generate_suite("stub", 2) == documents[:2]


def test_write_suite_into_an_existing_file_is_an_input_error(tmp_path, documents):
    """--out naming an existing file is reported as an InputError, not an OSError."""
    target = tmp_path / "taken"
    target.write_text("")
    with pytest.raises(InputError):
        write_suite("tiny", documents, target, 1)


def test_rewriting_the_same_suite_leaves_every_file_untouched(tmp_path, documents):
    """write_suite twice with the same documents: no file's bytes or mtime change."""
    write_suite("tiny", documents, tmp_path, 1)
    before = {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in tmp_path.iterdir()}
    write_suite("tiny", documents, tmp_path, 1)
    after = {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in tmp_path.iterdir()}
    assert after == before


def test_a_changed_document_is_rewritten(tmp_path, documents):
    """Another seed in the manifest, another document: those files are rewritten."""
    write_suite("tiny", documents, tmp_path, 1)
    changed = [{**documents[0], "name": documents[0]["name"]}, *documents[1:]]
    changed[0]["applications"] = documents[0]["applications"][:1]
    write_suite("tiny", changed, tmp_path, 2)
    assert json.loads((tmp_path / "suite.json").read_text())["seed"] == 2
    written = json.loads((tmp_path / f"{documents[0]['name']}.json").read_text())
    assert written == changed[0]
