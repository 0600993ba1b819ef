"""Design and requirements files: frozen, validated values (pydantic), read from YAML.

A design names catalogue parts by id and gives geometry, spring, masses, efficiencies and the
stiffness assumptions; an optimiser writes the same structure. Requirements are Table 1 of the
paper plus the extra checks, with the paper's values as defaults; the ride model writes them.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from ..constants import GRAVITY_M_S2 as G
from ..errors import DesignError, ParameterError
from ..files import read_yaml
from ..models.mechanisms import get_mechanism


class _Frozen(BaseModel):
    # every number of a design or requirements file is finite (NaN and infinity are refused)
    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    @field_validator("*", mode="before")
    @classmethod
    def _no_bool_for_number(cls, value, info):
        # YAML's true/false is no quantity: pydantic would read `true` as 1 (1 m/s)
        if isinstance(value, bool) and not _takes_bool(
            cls.model_fields[info.field_name].annotation
        ):
            raise ValueError(f"a number is expected, not the boolean {str(value).lower()}")
        return value


def _takes_bool(annotation) -> bool:
    import typing

    if annotation is bool or annotation is Any:
        return True
    return any(_takes_bool(a) for a in typing.get_args(annotation))


class Parts(_Frozen):
    motor: str = Field(description="servomotors id")
    motor_brake: bool = Field(True, description="motor with holding brake (its inertia is used)")
    ball_screw: str = Field(description="ball_screws id")
    coupling: str = Field(description="couplings id")
    spring_material: str = Field(description="materials id (use: spring)")
    lever_material: str | None = Field(None, description="materials id (use: structure)")
    linear_guide: str | None = Field(None, description="linear_guides id (Scott-Russell)")


class Geometry(_Frozen):
    lever_length_m: float = Field(gt=0, le=2.0, description="Scott-Russell L_sr or Kempe L_k [m]")
    seat_height_low_m: float = Field(
        gt=0, le=1.0, description="seat joint height at the lowest position [m]"
    )
    seat_height_high_m: float = Field(
        gt=0, le=1.0, description="seat joint height at the highest position [m]"
    )
    screw_threaded_length_m: float = Field(
        gt=0, le=3.0, description="threaded length of the spindle [m]"
    )
    screw_length_m: float = Field(
        gt=0, le=3.0, description="total spindle length (inertia, critical speed) [m]"
    )

    @model_validator(mode="after")
    def _order(self):
        if self.seat_height_high_m <= self.seat_height_low_m:
            raise ValueError(
                f"seat_height_high_m ({self.seat_height_high_m:g}) must exceed seat_height_low_m "
                f"({self.seat_height_low_m:g})"
            )
        if self.screw_length_m < self.screw_threaded_length_m:
            raise ValueError("screw_length_m must be at least screw_threaded_length_m")
        return self


class SpringSet(_Frozen):
    wire_diameter_m: float = Field(gt=0, le=0.05, description="wire diameter d_sp [m]")
    coil_diameter_m: float = Field(gt=0, le=0.5, description="mean coil diameter D_sp [m]")
    active_coils: float = Field(gt=0, le=500, description="number of coils N_sp [1]")
    arm_length_m: float = Field(gt=0, le=1.0, description="spring lever length L_sp [m]")
    count: int = Field(ge=1, le=32, strict=True, description="springs in parallel [1]")
    coil_gap_m: float = Field(0.002, ge=0, le=0.05, description="gap added between coils [m]")

    @model_validator(mode="after")
    def _index(self):
        if self.coil_diameter_m <= self.wire_diameter_m:
            raise ValueError("coil_diameter_m must exceed wire_diameter_m")
        return self


class Masses(_Frozen):
    seat_mass_kg: float = Field(
        gt=0, le=1000, description="m_sd: seat, occupant and parts moving with the seat [kg]"
    )
    carrier_mass_kg: float = Field(
        ge=0, le=500, description="m_mech: parts moving with the nut [kg]"
    )


class Efficiency(_Frozen):
    overall: float = Field(gt=0, le=1, description="drive efficiency used in Eq. 8-9 [1]")
    guide: float = Field(0.94, gt=0, le=1, description="linear guide efficiency in Eq. 13 [1]")
    bearing: float = Field(0.94, gt=0, le=1, description="joint-bearing efficiency in Eq. 13 [1]")
    bearings_in_path: int = Field(
        3, ge=0, le=20, strict=True, description="joint bearings in the power path (Eq. 13) [1]"
    )


class Stiffness(_Frozen):
    extra_series_N_m: tuple[float, ...] = Field(
        (), description="per-path stiffnesses in series after the nut [N/m]"
    )
    parallel_paths: int = Field(
        1,
        ge=1,
        le=8,
        strict=True,
        description="identical load paths sharing the extra elements [1]",
    )
    support_bearing_width_m: float = Field(
        0.012, gt=0, le=0.2, description="axial support bearing width [m]"
    )
    bearing_to_thread_m: float = Field(
        0.010, ge=0, le=0.5, description="journal from bearing to thread start [m]"
    )
    thread_runout_m: float = Field(
        0.0025, ge=0, le=0.1, description="non-functional tapered thread end [m]"
    )
    nut_near_bearing_at: Literal["low", "high"] = Field(
        "low", description="seat end at which the nut is nearest the bearing"
    )
    screw_mounting: Literal[
        "fixed_fixed", "fixed_supported", "supported_supported", "fixed_free"
    ] = "fixed_supported"
    screw_youngs_modulus_Pa: float = Field(210e9, gt=1e9, le=5e11)

    @model_validator(mode="after")
    def _pos(self):
        if any(k <= 0 for k in self.extra_series_N_m):
            raise ValueError("extra_series_N_m values must be positive")
        return self


class Lever(_Frozen):
    """One lever of the mechanism (a member :meth:`Mechanism.lever_members` names): a solid
    rectangular bar of its material."""

    name: str = Field(min_length=1, description="the mechanism's member name (e.g. long, short)")
    material: str = Field(description="materials id")
    width_m: float = Field(gt=0, le=1.0, description="in-plane depth (bending height) [m]")
    thickness_m: float = Field(gt=0, le=0.2, description="out-of-plane thickness [m]")


class Joint(_Frozen):
    bearing: str = Field(description="bearings id")
    count: int = Field(ge=1, le=100, strict=True)


class Design(_Frozen):
    schema_version: Literal[1] = 1
    name: str = Field(min_length=1)
    description: str = ""
    mechanism: str = Field(description="a registered mechanism (designspace.models.mechanisms)")
    parts: Parts
    geometry: Geometry
    spring: SpringSet
    masses: Masses
    efficiency: Efficiency
    stiffness: Stiffness = Stiffness()
    joints: tuple[Joint, ...] = ()
    levers: tuple[Lever, ...] = Field(
        (), description="the mechanism's levers as sized bars (design.levers)"
    )
    calibration: dict[str, Any] = Field(
        default_factory=dict, description="identified effects (designspace identify --update)"
    )
    provenance: dict[str, Any] = Field(default_factory=dict)

    @field_validator("mechanism")
    @classmethod
    def _known_mechanism(cls, v: str) -> str:
        try:
            get_mechanism(v)
        except ParameterError as exc:
            raise ValueError(str(exc)) from None
        return v

    @model_validator(mode="after")
    def _buildable(self):
        """The mechanism's own geometric validity (the lever reaches above the highest seat)."""
        g = self.geometry
        problem = get_mechanism(self.mechanism).geometry_problem(
            g.seat_height_high_m, g.lever_length_m
        )
        if problem:
            raise ValueError(f"geometry: {problem}")
        return self

    def __hash__(
        self,
    ) -> int:  # calibration/provenance dicts are not hashable; hash the canonical JSON
        return hash(self.model_dump_json())


class DutyCycleSpec(_Frozen):
    """How to regenerate the duty cycle from the ride model (deterministic and seeded)."""

    source: Literal["ride"] = "ride"
    controller: Literal["PAS", "FAS", "FASr"] = "FAS"
    q: float = Field(1e4, gt=0, description="the paper's q as printed [1/s^4 or per g^2]")
    q_scaling: Literal["si", "per_g2"] = "per_g2"
    road_class: str = Field("C", pattern="^[A-Ha-h]$")
    speed_m_s: float = Field(15.0, gt=0, le=100)
    duration_s: float = Field(20.0, gt=0, le=3600)
    seed: int = 0
    bump_height_m: float = Field(0.10, gt=0, le=1)
    bump_frequencies_Hz: tuple[float, ...] = (10.0,)


class Requirements(_Frozen):
    """Table 1 (paper §2.2-2.3) and the extra checks; the defaults are the paper's values."""

    schema_version: Literal[1] = 1
    source: str = "paper Table 1 (Machines 2026, 14, 288) and §3.1"
    stroke_m: float = Field(0.080, gt=0, le=1.0, description="total suspension stroke (±40 mm) [m]")
    seat_speed_m_s: float = Field(0.5, gt=0, le=10, description="seat speed [m/s]")
    seat_accel_m_s2: float = Field(
        1.0 * G, gt=0, le=200, description="relative seat acceleration (1 g) [m/s^2]"
    )
    seat_force_N: float = Field(1000.0, gt=0, le=1e5, description="peak seat force [N]")
    seat_force_rms_N: float | None = Field(
        None, gt=0, le=1e5, description="RMS seat force for the thermal check [N]"
    )
    spring_static_load_N: float = Field(
        2000.0, gt=0, le=1e5, description="static load on the springs [N]"
    )
    spring_stiffness_N_m: float = Field(
        10000.0, gt=0, le=1e7, description="total spring stiffness [N/m]"
    )
    spring_stiffness_tolerance: float = Field(
        0.10, ge=0, le=1, description="allowed relative deviation [1]"
    )
    bandwidth_Hz: float = Field(
        30.0, gt=0, le=1e4, description="lowest allowed drivetrain mode [Hz]"
    )
    backlash_max_m: float = Field(
        0.11e-3, ge=0, le=0.01, description="allowed backlash (prototype about 0.1 mm) [m]"
    )
    installation_height_m: float = Field(0.180, gt=0, le=2, description="installation height [m]")
    joint_allowance_m: float = Field(
        0.020, ge=0, le=0.5, description="height taken by the seat-side joints (§3.1.2) [m]"
    )
    installation_length_m: float = Field(
        0.500, gt=0, le=5, description="seat length for both mechanisms [m]"
    )
    spindle_speed_fraction: float = Field(
        0.8, gt=0, le=1, description="allowed fraction of the spindle's max speed [1]"
    )
    spindle_load_factor_min: float = Field(
        3.0, gt=0, le=100, description="C_dyn over the largest axial force [1]"
    )
    nut_accel_max_m_s2: float = Field(
        1.0 * G, gt=0, le=1000, description="preferred nut acceleration limit (advisory) [m/s^2]"
    )
    spring_arm_clearance_m: float = Field(
        0.005, ge=0, le=0.1, description="the arm's load point beyond the coil's outer radius [m]"
    )
    spring_arm_swing_max_rad: float = Field(
        0.5236,
        gt=0,
        lt=1.5708,
        description="the arm's swing each way over the stroke [rad]; assumed 30 deg: beyond it "
        "the load point moves sideways by more than 13 % of the arm and Eq. 10's linear rate "
        "no longer holds",
    )
    spring_stress_fraction: float = Field(
        1.0, gt=0, le=2, description="allowed spring stress as a fraction of yield [1]"
    )
    critical_speed_fraction: float = Field(
        0.8, gt=0, le=1, description="allowed fraction of the critical speed [1]"
    )
    # drive sizing the way servo vendors' tools do it (catalog-facts.md §8) and the spindle life
    torque_speed_margin: float = Field(
        0.10, ge=0, lt=1, description="margin under the motor's torque-speed limit [1]"
    )
    inertia_ratio_max: float = Field(
        10.0,
        gt=0,
        le=1000,
        description="load-to-rotor inertia ratio limit, a required check [1]; 10:1 is servo "
        "vendors' usual inertia-matching figure for a directly coupled axis (KEB, '4 key factors "
        "to consider when sizing servo motors', kebamerica.com 2023; flextech-industrial.com "
        "'Servo motor sizing')",
    )
    screw_dn_max_mm_rpm: float = Field(
        90000.0, gt=0, le=1e6, description="DN limit, ground screws (HIWIN §3.7.6) [mm rpm]"
    )
    buckling_fraction: float = Field(
        0.5, gt=0, le=1, description="allowed fraction of the buckling load (HIWIN §3.7.4) [1]"
    )
    lever_safety_factor: float = Field(
        2.0,
        ge=1,
        le=10,
        description="on yield and on the Euler load of the levers [1]; assumed 2: the static "
        "design loads leave out the dynamic and asymmetric cases the paper's FEA also leaves out",
    )
    lever_min_thickness_m: float = Field(
        0.003, gt=0, le=0.05, description="thinnest lever bar the search may choose [m]"
    )
    joint_static_safety_min: float = Field(
        1.0,
        gt=0,
        le=10,
        description="static safety s0 = C0 / P0 of the joint bearings [1] (ISO 76 defines s0); "
        "1, the usual figure for normal demands, because the design load is already the largest "
        "the motor can deliver (max torque), not a nominal one",
    )
    screw_life_min_h: float = Field(
        6000.0,
        gt=0,
        le=1e6,
        description="spindle L10 life in operating hours (assumed: 300 000 km at 50 km/h) [h]",
    )
    joint_life_min_h: float = Field(
        6000.0,
        gt=0,
        le=1e6,
        description="the lever joint bearings' L10 life in operating hours (assumed, as the "
        "spindle's: 300 000 km at 50 km/h) [h]",
    )
    duty_cycle: DutyCycleSpec | None = Field(
        None, description="ride simulation that gives the duty cycle (requirements --from-ride)"
    )


def _fields_at(model: type[BaseModel], loc) -> list[str] | None:
    """The field names of the model found at ``loc`` (its parent path) inside ``model``."""
    import typing

    for part in loc:
        field_info = model.model_fields.get(str(part)) if isinstance(part, str) else None
        if field_info is None:
            return None
        ann = field_info.annotation
        inner = [a for a in (typing.get_args(ann) or (ann,)) if isinstance(a, type)]
        models = [a for a in inner if issubclass(a, BaseModel)]
        if not models:
            return None
        model = models[0]
    return list(model.model_fields)


def _unknown_field(model: type[BaseModel], loc) -> str:
    """``unknown field`` with the nearest valid name and every valid one."""
    import difflib

    valid = _fields_at(model, loc[:-1]) or []
    near = difflib.get_close_matches(str(loc[-1]), valid, n=1)
    hint = f"did you mean {near[0]}? " if near else ""
    return f"unknown field ({hint}valid: {', '.join(valid)})" if valid else "unknown field"


def _format_validation(
    path: str, exc: ValidationError, model: type[BaseModel] | None = None
) -> str:
    # an unknown name explains the missing one it was meant to be: it is said first
    errors = sorted(exc.errors(), key=lambda e: e["type"] != "extra_forbidden")
    err = errors[0]
    loc = ".".join(str(p) for p in err["loc"]) or "(top level)"
    msg = err["msg"].removeprefix("Value error, ")
    if err["type"] == "extra_forbidden" and model is not None:
        return f"{path}: {loc}: {_unknown_field(model, err['loc'])}" + (
            f"; {len(errors) - 1} more error(s)" if len(errors) > 1 else ""
        )
    got = err.get("input")
    shown = (
        ""
        if isinstance(got, dict) or err["type"] in ("missing", "value_error")
        else f" (got {got!r})"
    )
    more = f"; {len(exc.errors()) - 1} more error(s)" if len(exc.errors()) > 1 else ""
    return f"{path}: {loc}: {msg}{shown}{more}"


def design_from_dict(data: Any, source: str = "<design>") -> Design:
    if not isinstance(data, dict):
        raise DesignError(f"{source}: expected a mapping at the top level")
    try:
        design = Design.model_validate(data)
    except ValidationError as exc:
        raise DesignError(_format_validation(source, exc, Design)) from None
    if design.calibration:  # its mechanism, units and ranges, named with the file
        import warnings

        from ..calibration import calibrated_values

        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", DeprecationWarning)  # said when it is applied
                calibrated_values(design.calibration, design.mechanism)
        except DesignError as exc:
            raise DesignError(f"{source}: {exc}") from None
    return design


def load_design(path: str | Path) -> Design:
    return design_from_dict(read_yaml(path), str(path))


def requirements_from_dict(data: Any, source: str = "<requirements>") -> Requirements:
    if data is None:
        raise DesignError(f"{source}: empty (a requirements file is a mapping of quantities)")
    if not isinstance(data, dict):
        raise DesignError(f"{source}: expected a mapping at the top level")
    try:
        return Requirements.model_validate(data)
    except ValidationError as exc:
        raise DesignError(_format_validation(source, exc, Requirements)) from None


def load_requirements(path: str | Path | None = None) -> Requirements:
    if path is None:
        return Requirements()
    return requirements_from_dict(read_yaml(path), str(path))
