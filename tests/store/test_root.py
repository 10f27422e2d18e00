"""The root metadata and its copy (rotorrub.store.root): found, fallen back on, restored; a store's kind."""

import json

from rotorrub.store.root import ROOT_COPY, copy_intact, find_root, restore_root, root_lost, store_kind, write_root_copy


def _store(path, attrs):
    path.mkdir()
    (path / "zarr.json").write_text(json.dumps({"zarr_format": 3, "node_type": "group", "attributes": attrs}))
    write_root_copy(path)
    return path


def test_each_kind_is_told_from_its_root(tmp_path):
    kinds = {"s": {"study_fingerprint": "x"}, "b": {"kind": "basin"}, "c": {"rotorrub_kind": "rotorrub-branches"},
             "r": {"kind": "ramp"}, "n": {"kind": "other"}}
    found = {name: store_kind(_store(tmp_path / name, attrs)) for name, attrs in kinds.items()}
    assert found == {"s": "study", "b": "basin", "c": "branches", "r": "ramp", "n": None}
    assert store_kind(tmp_path / "missing") is None


def test_a_lost_root_is_read_from_its_copy_and_restored(tmp_path):
    path = _store(tmp_path / "a", {"kind": "ramp", "n": 1})
    original = (path / "zarr.json").read_bytes()
    (path / "zarr.json").write_text("{garbage")
    assert root_lost(path) and copy_intact(path)
    root, lost = find_root(path, lambda a: a.get("kind") == "ramp")
    assert lost and root["attributes"]["n"] == 1
    restore_root(path)
    assert (path / "zarr.json").read_bytes() == original and not root_lost(path)


def test_with_both_lost_the_store_is_not_identified(tmp_path):
    path = _store(tmp_path / "a", {"kind": "ramp"})
    (path / "zarr.json").unlink()
    (path / ROOT_COPY).write_text("")
    assert find_root(path) is None and store_kind(path) is None and not copy_intact(path)
