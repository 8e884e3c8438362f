"""Type stubs for sph._core, the compiled part of the sph package."""

import os
from typing import Any, List, Mapping, Optional, Sequence, Tuple, TypedDict, Union

__version__: str

_Path = Union[str, "os.PathLike[str]"]
_Overrides = Union[Mapping[str, Any], Sequence[str], None]

class CaseError(ValueError):
    """A problem with a case file or an override (bad TOML, unknown key, invalid value)."""

class Summary(TypedDict):
    """summary.json of a run."""

    status: str  # "completed", "unstable" or "interrupted"
    message: str
    steps: int
    time: float
    particles: int
    fluid_particles: int
    wall_particles: int
    body_particles: int
    air_particles: int
    frames: int
    wall_seconds: float
    particle_steps_per_second: float
    threads: int
    version: str
    warnings: List[str]
    resumed_from_step: Optional[int]
class DtLimits(TypedDict):
    acoustic: float
    force: float
    viscous: float

class CheckResult(TypedDict):
    """What check() reports about a case."""

    case: str
    name: str
    description: str
    warnings: List[str]
    particles: int
    fluid_particles: int
    wall_particles: int
    body_particles: int
    air_particles: int
    air_c0: Optional[float]
    dx: float
    h: float
    h_over_dx: float
    c0: float
    max_speed: float
    scheme: str
    dt: float
    dt_limits: DtLimits
    end: float
    frame_interval: float
    frames: int
    steps_estimate: float
    memory_bytes: int

def run(
    case_path: _Path,
    out: _Path,
    overrides: _Overrides = None,
    threads: Optional[int] = None,
    overwrite: bool = False,
    resume: bool = False,
    checkpoint_steps: Optional[int] = None,
) -> Summary:
    """Run a case, writing results.h5, results.xdmf and summary.json into `out`;
    returns the summary. The case's warnings are issued as UserWarnings first.
    Releases the GIL; KeyboardInterrupt stops the run."""

def check(case_path: _Path, overrides: _Overrides = None) -> CheckResult:
    """Validate a case (with overrides) and describe it without running it."""

def version() -> str:
    """The version of the solver."""

def wedge_cp(model: str, beta_deg: float, z_over_vt: float) -> float:
    """Reference Cp on a wedge face at z/(V t): model "wagner", "outer_quadratic"
    or "mlm"; NaN off the wetted face."""

class WedgeReference(TypedDict, total=False):
    kappa: float
    cp_max_jet_root: float
    mlm_peak: Tuple[float, float]
    force_wagner: float
    force_mlm: float
    similarity_peak: Tuple[float, float]

def wedge_reference(beta_deg: float) -> WedgeReference:
    """Reference numbers for a wedge of this deadrise (degrees)."""

class Zhao1996Drop(TypedDict):
    mass: float
    speed: float
    t_v: Any
    v: Any
    v_2d: Any
    t_f: Any
    f: Any
    f_2d: Any

def zhao1996_drop() -> Zhao1996Drop:
    """The Zhao, Faltinsen & Aarsnes (1996) drop test as digitised: measured
    velocity, force per metre (measured and nonlinear 2D), and the velocity of a
    2D body under the measured force."""

def interpolate(position: Any, volume: Any, values: Any, points: Any, h: float,
                kernel: str = "wendland", method: str = "shepard") -> Tuple[Any, Any]:
    """Kernel interpolation of particle values at points: (values, filling)."""

def free_surface(position: Any, volume: Any, h: float, kernel: str = "wendland",
                 threshold: float = 1.5) -> Any:
    """Boolean mask of free-surface particles (divergence of position)."""

def wedge_cp_rows(time: float, keel_y: float, surface_y: Any, face: Any, pressure: Any, valid: Any,
                  y_free: float, speed: float, t_contact: float, rho0: float) -> Any:
    """Cp rows (t, z/(V t), Cp) of one probe sample, as in cp.csv."""

def probe_force(normal: Any, ds: Any, pressure: Any, valid: Any) -> Tuple[float, float]:
    """F = - sum p n ds over valid probes (N/m)."""

class CavityResult(TypedDict):
    sealed: bool
    closure_y: float
    air_pressure: float
    air_particles: int
    lining_pressure: float

def cavity(
    position: Any,
    kind: Any,
    pressure: Any,
    volume: Any,
    x0: float,
    lid_y: float,
    half_width: float,
    water_top: float,
    dx: float,
    h: float,
    kernel: str = "wendland",
) -> CavityResult: ...
