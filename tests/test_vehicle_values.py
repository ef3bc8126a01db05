"""A vehicle file's numbers replaced by dotted key (ridesim.vehicle.values; RunSpec.vehicle_values)."""

import dataclasses

import numpy as np
import pytest

from ridesim.errors import ParameterError
from ridesim.parameters import load_parameters
from ridesim.run import RunSpec, frequency_domain_ride_index, evaluation_positions, system_for
from ridesim.track import get_spectrum
from ridesim.vehicle import load_vehicle
from ridesim.vehicle.values import get_value, with_values


def test_dotted_keys_read_the_files_numbers():
    data, _ = load_parameters("lhb-tare")
    assert get_value(data, "primary.stiffness") == 0.42375e6
    assert get_value(data, "lateral.contact.f11") == 1.02e7
    assert get_value(data, "equipment.Transformer.frequency_ratio") == 0.82


@pytest.mark.parametrize("key, words", [
    ("primary.stiffnes", "gives no value 'stiffnes'"),
    ("lateral.nowhere.k", "no table [lateral.nowhere]"),
    ("equipment.Boiler.mass", "no equipment item named 'Boiler'"),
    ("equipment.mass", "equipment.NAME.KEY"),
    ("lateral.contact.wheel", "not a number"),
    ("primary..stiffness", "dotted key"),
])
def test_a_key_the_file_does_not_hold_is_named(key, words):
    data, _ = load_parameters("lhb-tare")
    with pytest.raises(ParameterError, match="vehicle key") as err:
        get_value(data, key)
    assert words in str(err.value)


def test_with_values_copies_and_leaves_the_file_as_it_is():
    data, _ = load_parameters("lhb-tare")
    out = with_values(data, {"equipment.Battery box.mass": 300.0, "lateral.contact.f22": 8e6})
    assert get_value(out, "equipment.Battery box.mass") == 300.0
    assert get_value(out, "lateral.contact.f22") == 8e6
    assert get_value(data, "equipment.Battery box.mass") == 238.8


def test_a_run_with_vehicle_values_is_the_run_of_a_file_holding_them(tmp_path):
    """The sampled vehicle is the file with the value written in it: the same system and the same
    exact FD ride index (the vehicle written as TOML by hand below is the independent route)."""
    path = tmp_path / "stiff.toml"
    path.write_text('base = "lhb-tare"\n[primary]\nstiffness = 0.6e6\n')
    a = RunSpec(vehicle=str(path), speed_kmh=150.0)
    b = RunSpec(vehicle=str(path), speed_kmh=150.0, vehicle_values=(("primary.stiffness", 0.6e6),))
    base = RunSpec(speed_kmh=150.0)
    c = dataclasses.replace(base, vehicle_values=(("primary.stiffness", 0.6e6),))
    out = []
    for s in (a, b, c, base):
        vehicle, system = system_for(s, {})
        x = evaluation_positions(s.points, vehicle, system)
        out.append(frequency_domain_ride_index(system, system.output_matrix(x), s.points,
                                               get_spectrum(s.track), s.band, 150 / 3.6))
    assert out[0] == out[1] == out[2]
    assert out[2] != out[3]          # the value reached the system
    assert c.key() != base.key() and base.key() == RunSpec(speed_kmh=150.0).key()


def test_a_value_outside_the_schema_is_refused_like_in_a_file():
    with pytest.raises(ParameterError, match="primary.stiffness"):
        load_vehicle("lhb-tare", {"primary.stiffness": -1.0})
    assert np.isclose(load_vehicle("lhb-tare", {"primary.stiffness": 5e5}).primary.stiffness, 5e5)
