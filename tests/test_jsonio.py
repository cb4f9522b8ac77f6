import json

import numpy as np

from auvsim.jsonio import dumps


def test_undefined_numbers_become_null_and_numpy_scalars_plain_numbers():
    text = dumps({"a": float("nan"), "b": [np.float64(1.5), np.inf], "c": (np.int64(3), "x")})
    assert json.loads(text) == {"a": None, "b": [1.5, None], "c": [3, "x"]}
    assert "NaN" not in text and "Infinity" not in text



def test_a_negative_zero_is_written_as_zero_in_json_and_in_a_run_csv_but_kept_in_the_npz(
    tmp_path, sailfish
):
    import csv

    from auvsim.sim.simulation import Simulation
    from auvsim.sim.trajectory import load_npz

    assert dumps({"overshoot_deg": -0.0, "x": [np.float64(-0.0)]}) == (
        '{"overshoot_deg": 0.0, "x": [0.0]}'
    )
    traj = Simulation(sailfish).run(0.3)
    traj.columns["rudder_deg"][:] = [-0.0, -1.5, 2.0, -0.0]
    traj.write_files(tmp_path, "run")
    with open(tmp_path / "run.csv") as f:
        rows = list(csv.DictReader(f))
    assert [r["rudder_deg"] for r in rows] == ["0", "-1.5", "2", "0"]
    assert np.signbit(load_npz(tmp_path / "run.npz")["rudder_deg"][0])
