"""Type hints of the dockmpc module (python/dockmpc_module.cpp; docs/python.md)."""
from enum import Enum
from typing import Any, Optional

import numpy as np
import numpy.typing as npt

Vector = npt.NDArray[np.float64]

class SolveStatus(Enum):
    NOT_SOLVED: int
    SOLVED: int
    SOLVED_ACCEPTABLY: int
    MAXIMUM_ITERATIONS: int
    MAXIMUM_TIME: int
    INFEASIBLE: int
    NO_PROGRESS: int
    INVALID_INPUT: int
    FAILED: int

class SolverBackend(Enum):
    RICCATI: int
    IPOPT: int

class ControllerStatus(Enum):
    SOLVED: int
    SOLVED_ACCEPTABLY: int
    FALLBACK: int
    SAFE_STOP: int
    INVALID_MEASUREMENT: int
    REAL_TIME_ITERATE: int

class ThrusterStatus(Enum):
    WORKING: int
    LOST: int
    STUCK: int

class Scenario:
    """A docking scenario (docs/scenarios.md), as read from JSON."""
    name: str
    description: str
    @property
    def initial_state(self) -> Vector: ...
    @property
    def sample_period_s(self) -> float: ...
    @property
    def time_limit_s(self) -> float: ...

def load_scenario(path: str, overrides: Optional[dict[str, Any]] = None) -> Scenario:
    """Reads a scenario file, with fields replaced by `overrides` (a dict merged into the file, RFC 7386);
    ValueError names the file, the field and the value."""

def scenario_from_dict(document: dict[str, Any]) -> Scenario:
    """A scenario from a dict with the file's fields; ValueError names "<dict>", the field and the value."""

class CampaignSpec:
    """A campaign spec (docs/campaigns.md) and its runs."""
    @property
    def name(self) -> str: ...
    @property
    def runs(self) -> int: ...
    @property
    def document(self) -> dict[str, Any]: ...
    def draw(self, index: int) -> tuple[Scenario, dict[str, Any]]:
        """Run `index` (a pure function of the spec and the index): its Scenario, and what was drawn."""

def load_campaign_spec(path: str) -> CampaignSpec:
    """Reads a campaign spec; ValueError names the file, the field and the value."""

def campaign_report(folder: str) -> dict[str, Any]:
    """The summary `dockmpc report FOLDER --json` prints, as a dict (no figures drawn)."""

class RangeScan:
    """One sweep of the range sensor: origin (NED), bearings [rad], ranges [m]."""
    origin: Vector
    bearings: list[float]
    ranges: list[float]
    max_range: float
    def __init__(self) -> None: ...

class SolveResult:
    """One solve: status, statistics, and the plan as arrays that view this result (read-only)."""
    status: SolveStatus
    detail: str
    backend: SolverBackend
    handed_over: bool
    iterations: int
    objective: float
    spatial_slack_m: float
    solve_time_s: float
    callback_time_s: float
    barrier: float
    def succeeded(self) -> bool: ...
    @property
    def primal(self) -> Vector: ...
    @property
    def time(self) -> Vector: ...
    @property
    def states(self) -> Vector: ...
    @property
    def controls(self) -> Vector: ...

class DockingSolver:
    """The docking NLP of a scenario and its solver (the scenario's backend)."""
    def __init__(self, scenario: Scenario) -> None: ...
    def solve(self, initial_state: Vector) -> SolveResult:
        """From the trivial guess; never raises for a numerical failure (see status)."""
    def sensitivity(self, solution: SolveResult) -> Optional[Vector]:
        """The gain K = dU(0)/dx0 at a solution of this solver, or None."""
    @property
    def backend(self) -> SolverBackend: ...
    @property
    def state_size(self) -> int: ...
    @property
    def control_size(self) -> int: ...

class Command:
    forces: Vector
    azimuth_rates: Vector
    def __init__(self) -> None: ...

class ControllerOutput:
    command: Command
    status: ControllerStatus
    solver_status: str
    iterations: int
    own_solve_iterations: int
    solve_time_s: float
    feedback_latency_s: float
    plan_slack_m: float

class Controller:
    """The receding-horizon controller of a scenario; step() never raises for a numerical failure."""
    def __init__(self, scenario: Scenario) -> None: ...
    def step(self, time: float, measurement: Vector) -> ControllerOutput: ...
    def feedback(self, time: float, measurement: Vector) -> ControllerOutput:
        """Advanced step: the command for a measurement from the prepared plan (microseconds)."""
    def prepare(self) -> ControllerOutput:
        """Advanced step: solves for the state predicted one sample ahead."""
    def set_thruster_status(self, thruster: int, status: ThrusterStatus) -> bool: ...
    def set_range_scan(self, scan: RangeScan) -> None: ...

class PlantSimulator:
    """The simulated vessel (RK4 sub-steps) with the scenario's disturbances."""
    def __init__(self, scenario: Scenario) -> None: ...
    def reset(self, state: Vector, time: float = 0.0) -> None: ...
    def advance(self, command: Command, duration: float) -> None: ...
    def measure(self) -> Vector: ...
    def scan(self, scenario: Scenario) -> RangeScan:
        """The range sensor's sweep of the scenario's land from where the plant is."""
    def set_thruster_status(self, thruster: int, status: ThrusterStatus) -> None: ...
    @property
    def time(self) -> float: ...
    @property
    def state(self) -> Vector: ...

def run_closed_loop(scenario: Scenario) -> tuple[dict[str, Vector], dict[str, Any]]:
    """The scenario's docking, controller and plant: (log, summary), the log a dict of numpy columns."""
