"""Model files (rotorrub.model.files): the dispatcher by kind and its refusals, each naming the dotted key."""

import pytest

from rotorrub.model import OverhungRotor, ParameterError, load_model


def write(tmp_path, text, name="m.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize("text, key", [
    ('[model]\nkind = "lumped"\n', "model.kind"),
    ('[model]\nkind = "python"\n', "model.file"),
    ('[model]\nkind = "python"\nfile = "missing.py"\n', "model.file"),
    ('[model]\nkind = "python"\nfile = "f.py"\nfactory = "nothing"\n', "model.factory"),
    ('[model]\nkind = "python"\nfile = "f.py"\nfactory = "make"\nspeed = "fast"\n', "model.speed"),
    ('[model]\nkind = "python"\nfile = "f.py"\nfactory = "not_a_model"\n', "model.factory"),
    ('[model]\nkind = "overhung"\nspeed = -1\n', "model.speed"),
    ('[model]\nkind = "overhung"\nspeed = 2\nfoo = 1\n', "model.foo"),
    ('[other]\n', "model"),
    ('not toml = = \n', "model"),
])
def test_bad_model_files_are_refused_naming_the_key(tmp_path, text, key):
    (tmp_path / "f.py").write_text("def make(**v):\n    raise RuntimeError\n\ndef not_a_model():\n    return 3\n")
    with pytest.raises(ParameterError) as info:
        load_model(write(tmp_path, text))
    assert info.value.field == key


def test_overhung_kind_is_the_built_in(tmp_path):
    model = load_model(write(tmp_path, '[model]\nkind = "overhung"\nspeed = 6.9\ne = 0.353\n'))
    assert isinstance(model, OverhungRotor) and model.params.e == 0.353


def test_matrices_kind_goes_to_the_ndof_module(tmp_path):
    try:
        import rotorrub.model.ndof  # noqa: F401
    except ImportError:
        with pytest.raises(ParameterError, match="^model.kind: got 'matrices'"):
            load_model(write(tmp_path, '[model]\nkind = "matrices"\nfile = "r.npz"\n'))
    else:
        with pytest.raises(ParameterError):  # the N-DOF loader refuses a missing .npz, naming it
            load_model(write(tmp_path, '[model]\nkind = "matrices"\nfile = "r.npz"\n'))
