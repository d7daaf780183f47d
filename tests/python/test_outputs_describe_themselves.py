"""A run's outputs say what they hold: results.json beside results.csv gives each column's unit
and description (from the FMUs' descriptions), and indices.json starts with the resolved
settings of the run."""
import csv
import json
import subprocess


def test_results_json_names_every_column_with_its_unit(marths, tmp_path):
    out = tmp_path / "run"
    r = subprocess.run([marths, "run", "--record", "kobe", "--scale", "0.5", "--trials", "2", "--save-trials",
                        "--duration", "2", "--jacobi", "--no-plots", "--quiet", "--out", str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    with open(out / "results.csv") as f:
        header = next(csv.reader(f))
        rows = sum(1 for _ in f)
    side = json.loads((out / "results.json").read_text())
    assert [c["name"] for c in side["columns"]] == header and side["rows"] == rows == 2049
    unit = {c["name"]: c["unit"] for c in side["columns"]}
    assert (unit["time"], unit["structure.x27"], unit["structure.theta21"], unit["plant.stroke1_meas"],
            unit["plant.load1"], unit["controller.V1"]) == ("s", "m", "rad", "mm", "N", "V")
    desc = {c["name"]: c["description"] for c in side["columns"]}
    assert "command voltage of actuator 1" in desc["controller.V1"]
    # the other trials' files have their own sidecar
    assert json.loads((out / "results_trial1.json").read_text())["csv"] == "results_trial1.csv"
    rep = json.loads((out / "indices.json").read_text())
    assert next(iter(rep)) == "settings"
    s = rep["settings"]
    assert (s["record"], s["scale"], s["trials"], s["duration_s"], s["coupling"], s["step_s"]) == \
        ("kobe", 0.5, 2, 2.0, "jacobi", 1 / 1024)
    assert (s["plant_mode"], s["controller_mode"], s["feedback"]) == ("state-space", "seed-pi", "actuators")
    assert s["system"].endswith("vmarths_state_space.ssd")
