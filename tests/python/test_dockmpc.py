"""The Python module against the C++ library and the CLI (ctest: Python.*; docs/python.md)."""
import copy
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import dockmpc

SOURCE = os.environ["DOCKMPC_SOURCE_DIR"]
CLI = os.environ["DOCKMPC_CLI"]
REFERENCE = os.path.join(SOURCE, "data", "reference.json")


@pytest.fixture(scope="module")
def reference():
    return dockmpc.load_scenario(REFERENCE)


@pytest.fixture(scope="module")
def reference_solution(reference):
    solver = dockmpc.DockingSolver(reference)
    return solver, solver.solve(reference.initial_state)


def test_the_reference_optimum_is_the_clis(reference_solution):
    _, result = reference_solution
    cli = json.loads(subprocess.run([CLI, "solve", REFERENCE, "--json"], check=True, capture_output=True, text=True).stdout)
    assert cli["status"] == "Solve_Succeeded"
    assert result.status == dockmpc.SolveStatus.SOLVED
    assert result.detail == cli["detail"]
    assert result.iterations == cli["iterations"]
    # The same code on the same input: measured equal to the last digit; 1e-9 as the issue asks.
    assert abs(result.objective - cli["objective"]) <= 1e-9 * abs(cli["objective"])


def test_enums_and_statistics(reference, reference_solution):
    solver, result = reference_solution
    assert solver.backend == dockmpc.SolverBackend.RICCATI and result.backend == dockmpc.SolverBackend.RICCATI
    assert result.succeeded() and not result.handed_over
    assert result.iterations > 0 and result.solve_time_s > 0.0 and 0.0 <= result.callback_time_s <= result.solve_time_s
    nodes = 30 * (3 + 1) + 1  # the reference's N = 30 intervals of d = 3 points, and the final node
    assert result.states.shape == (nodes, solver.state_size)
    assert result.controls.shape == (nodes, solver.control_size)
    assert result.time.shape == (nodes,) and result.time[-1] == pytest.approx(300.0)
    np.testing.assert_allclose(result.states[0], reference.initial_state, atol=1e-6)
    gain = solver.sensitivity(result)
    assert gain.shape == (solver.control_size, solver.state_size) and np.abs(gain).max() > 0.0


def test_the_plan_is_a_view_of_the_result_not_a_copy(reference_solution):
    _, result = reference_solution
    first, second = result.states, result.states
    assert first.base is not None and not first.flags.writeable
    assert np.shares_memory(first, second)  # two reads, one storage: the SolveResult's
    assert np.shares_memory(result.primal, result.primal)


def test_a_closed_loop_from_python_is_the_cpp_one_step_for_step():
    # A generous per-step budget, so that no solve is cut short by the machine's load in one run
    # and not the other (the reference solves take milliseconds).
    reference = dockmpc.load_scenario(REFERENCE, {"closed_loop": {"max_solve_time_s": 60.0}})
    log, summary = dockmpc.run_closed_loop(reference)
    assert summary["success"] and summary["docked"]
    steps = 30
    assert len(log["time"]) > steps
    period = reference.sample_period_s
    controller = dockmpc.Controller(reference)
    plant = dockmpc.PlantSimulator(reference)
    plant.reset(reference.initial_state)
    for k in range(steps):
        assert plant.time == log["time"][k]
        np.testing.assert_array_equal(plant.state, log["state"][k])
        output = controller.step(plant.time, plant.measure())
        assert output.status == dockmpc.ControllerStatus(int(log["status"][k]))
        np.testing.assert_array_equal(output.command.forces, log["forces"][k])
        np.testing.assert_array_equal(output.command.azimuth_rates, log["azimuth_rates"][k])
        now = plant.time
        plant.advance(output.command, (now + period) - now)  # run_closed_loop's step, rounding and all


def test_a_bad_measurement_gets_a_status_and_a_safe_command_and_a_wrong_size_raises(reference):
    controller = dockmpc.Controller(reference)
    bad = reference.initial_state.copy()
    bad[2] = np.nan
    output = controller.step(0.0, bad)
    assert output.status == dockmpc.ControllerStatus.INVALID_MEASUREMENT
    assert np.all(output.command.forces == 0.0)
    with pytest.raises(ValueError, match="a measurement of 8 states, got 3"):
        controller.step(0.0, np.zeros(3))


def test_bad_files_and_dicts_name_the_source_and_the_field(tmp_path):
    with pytest.raises(ValueError, match="nonexistent.json"):
        dockmpc.load_scenario(str(tmp_path / "nonexistent.json"))
    with open(REFERENCE) as f:
        document = json.load(f)
    assert dockmpc.scenario_from_dict(document).name == "reference"
    wide = copy.deepcopy(document)
    wide["transcription"]["intervals"] = 0
    with pytest.raises(ValueError, match=r"<dict>: transcription\.intervals: .*got 0"):
        dockmpc.scenario_from_dict(wide)
    ipopt = copy.deepcopy(document)
    ipopt["solver"] = {"ipopt": {"no_such_option": "yes"}}
    with pytest.raises(ValueError, match=r'<dict>: solver\.ipopt\.no_such_option: .*"yes"'):
        dockmpc.scenario_from_dict(ipopt)
    broken = tmp_path / "broken.json"
    broken.write_text("{\"name\": ")
    with pytest.raises(ValueError, match="broken.json"):
        dockmpc.load_scenario(str(broken))


def test_the_trondheim_example_docks_and_plots(tmp_path):
    example = os.path.join(SOURCE, "examples", "python", "dock_trondheim.py")
    env = dict(os.environ, MPLBACKEND="Agg")
    done = subprocess.run([sys.executable, example, str(tmp_path)], env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "docked" in done.stdout
    assert (tmp_path / "trondheim_python.png").stat().st_size > 10000


def test_the_stub_names_every_binding():
    import ast

    with open(os.path.join(SOURCE, "python", "dockmpc.pyi")) as f:
        tree = ast.parse(f.read())
    stubbed = {node.name: node for node in tree.body if isinstance(node, (ast.ClassDef, ast.FunctionDef))}
    bound = {name for name in dir(dockmpc) if not name.startswith("_")}
    assert bound == set(stubbed)
    for name, node in stubbed.items():
        if isinstance(node, ast.ClassDef):
            members = {m.name for m in node.body if isinstance(m, ast.FunctionDef)}
            members |= {m.target.id for m in node.body if isinstance(m, ast.AnnAssign)}
            public = {m for m in dir(getattr(dockmpc, name)) if not m.startswith("_")}
            if issubclass(type(getattr(dockmpc, name)), type) and hasattr(getattr(dockmpc, name), "__members__"):
                public = set(getattr(dockmpc, name).__members__)  # an enum: its values
            assert public == members - {"__init__"}, name


def test_a_file_with_overrides_is_read_as_the_patched_file(tmp_path):
    longer = dockmpc.load_scenario(REFERENCE, {"closed_loop": {"sample_period_s": 2.0}})
    assert longer.sample_period_s == 2.0 and longer.name == "reference"
    with pytest.raises(ValueError, match=r"reference\.json: transcription\.intervals: .*got 0"):
        dockmpc.load_scenario(REFERENCE, {"transcription": {"intervals": 0}})
    # The same optimum as the file written with the patch.
    with open(REFERENCE) as f:
        document = json.load(f)
    document["weights"]["berth_weight"] = 3.0
    patched = tmp_path / "patched.json"
    patched.write_text(json.dumps(document))
    from_file = dockmpc.load_scenario(str(patched))
    from_overrides = dockmpc.load_scenario(REFERENCE, {"weights": {"berth_weight": 3.0}})
    a = dockmpc.DockingSolver(from_file).solve(from_file.initial_state)
    b = dockmpc.DockingSolver(from_overrides).solve(from_overrides.initial_state)
    assert a.succeeded() and a.objective == b.objective and a.iterations == b.iterations


def test_a_campaign_run_drawn_in_python_is_the_clis(tmp_path):
    spec_path = os.path.join(SOURCE, "tests", "data", "small_campaign.json")
    spec = dockmpc.load_campaign_spec(spec_path)
    assert spec.name == "small" and spec.runs == 4 and spec.document["seed"] == 4
    out = tmp_path / "campaign"
    subprocess.run([CLI, "campaign", spec_path, "--out", str(out), "--runs", "1", "--quiet"], check=True)
    with open(next((out / "results").glob("*.jsonl"))) as f:
        cli_run = json.loads(f.readline())
    scenario, inputs = spec.draw(0)
    assert inputs == cli_run["inputs"]
    _, summary = dockmpc.run_closed_loop(scenario)
    assert summary["docked"] == cli_run["docked"]
    assert summary["min_boundary_distance_m"] == cli_run["boundary_clearance_m"]
    assert summary["min_hull_distance_m"] == cli_run["hull_clearance_m"]
    report = dockmpc.campaign_report(str(out))
    assert report["runs"] == 1 and report["docked"] == int(cli_run["docked"]) and report["name"] == "small"
    with pytest.raises(RuntimeError, match="campaign.json"):
        dockmpc.campaign_report(str(tmp_path / "nothing"))
    with pytest.raises(ValueError, match="nonexistent_spec.json"):
        dockmpc.load_campaign_spec(str(tmp_path / "nonexistent_spec.json"))


def test_the_advanced_step_from_python(reference):
    controller = dockmpc.Controller(dockmpc.load_scenario(REFERENCE, {"closed_loop": {"feedback": "advanced_step"}}))
    plant = dockmpc.PlantSimulator(reference)
    plant.reset(reference.initial_state)
    output = controller.feedback(0.0, plant.measure())  # no plan yet: solved at the measurement
    assert output.status == dockmpc.ControllerStatus.SOLVED
    plant.advance(output.command, reference.sample_period_s)
    assert controller.prepare().status == dockmpc.ControllerStatus.SOLVED
    output = controller.feedback(plant.time, plant.measure())
    assert output.status == dockmpc.ControllerStatus.SOLVED and output.solver_status == ""


def test_the_sweep_and_campaign_examples_run(tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg")
    examples = os.path.join(SOURCE, "examples", "python")
    sweep = subprocess.run([sys.executable, os.path.join(examples, "sweep_berth_weight.py"), str(tmp_path), "1", "10"],
                           env=env, capture_output=True, text=True)
    assert sweep.returncode == 0, sweep.stderr
    assert sweep.stdout.count("docked True") == 2
    assert (tmp_path / "berth_weight_sweep.png").stat().st_size > 10000
    spec = os.path.join(SOURCE, "tests", "data", "small_campaign.json")
    out = tmp_path / "campaign"
    subprocess.run([CLI, "campaign", spec, "--out", str(out), "--runs", "1", "--quiet"], check=True)
    campaign = subprocess.run([sys.executable, os.path.join(examples, "small_campaign.py"), spec, "1", str(out)],
                              env=env, capture_output=True, text=True)
    assert campaign.returncode == 0, campaign.stderr
    assert "small: 1 of 1 docked" in campaign.stdout and "1 of 1 succeeded" in campaign.stdout and "0 hull violations" in campaign.stdout
