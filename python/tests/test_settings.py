import pickle

import pytest

import pdr


def test_defaults_overrides_and_attribute_access():
    s = pdr.Settings(filter={"particles": 700, "seed": 3})
    assert s.filter.particles == 700 and s.filter.seed == 3
    assert s.steps.walk_std == pdr.Settings().steps.walk_std
    s.filter.seed = 9
    assert s.filter.seed == 9 and s.overrides() == {"filter": {"particles": 700, "seed": 9}}
    assert pdr.Settings("thesis").steps.to_dict() != pdr.Settings().steps.to_dict()


def test_repr_round_trips_and_pickles():
    s = pdr.Settings("thesis", filter={"particles": 500}, length={"k": 0.3})
    assert repr(s) == "pdr.Settings(preset='thesis', length={'k': 0.3}, filter={'particles': 500})"
    assert eval(repr(s), {"pdr": pdr}) == s
    t = pickle.loads(pickle.dumps(s))
    assert t == s and t.to_dict() == s.to_dict() and t.preset == "thesis"
    assert s != pdr.Settings()


def test_bad_values_raise_and_leave_the_settings_as_they_were():
    with pytest.raises(pdr.SettingsError, match="filter.particles"):
        pdr.Settings(filter={"particles": 10**14})
    with pytest.raises(pdr.SettingsError, match="nonsense"):
        pdr.Settings(filter={"nonsense": 1})
    with pytest.raises(pdr.SettingsError, match="tables"):
        pdr.Settings(filters={"particles": 1})
    s = pdr.Settings()
    with pytest.raises(pdr.SettingsError):
        s.filter.particles = -1
    assert s.filter.particles == pdr.Settings().filter.particles


def test_from_toml_file_and_its_errors(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text("[steps]\nwalk_std = 0.5\n[filter]\nparticles = 800\n")
    s = pdr.Settings.from_toml(p)
    assert s.steps.walk_std == 0.5 and s.filter.particles == 800
    assert s == pdr.Settings(steps={"walk_std": 0.5}, filter={"particles": 800})
    p.write_text("[filter]\nparticles = 800\nbogus = 1\n")
    with pytest.raises(pdr.BadInput) as e:
        pdr.Settings.from_toml(p)
    assert e.value.line == 3 and "bogus" in str(e.value)
    with pytest.raises(pdr.ReadError):
        pdr.Settings.from_toml(tmp_path / "none.toml")


def test_exceptions_pickle():
    e = pdr.BadInput("f.csv:3: bad", "f.csv", 3)
    f = pickle.loads(pickle.dumps(e))
    assert type(f) is pdr.BadInput and f.line == 3 and str(f) == "f.csv:3: bad"
