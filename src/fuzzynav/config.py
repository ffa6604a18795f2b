"""Every parameter of the navigator and the simulated robot, in one frozen object.

The values here are the defaults of ``SPEC.md``; a named configuration
(``default``, ``paper-literal``, ``noisy``, ...) is a YAML file under
``fuzzynav/data/configs`` that overrides some of them. Units are given per
field: lengths in the paper's *units*, times in seconds, angles in degrees
unless a name says otherwise.
"""

from __future__ import annotations

import math
import os
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationInfo, field_validator
from pydantic_core import PydanticCustomError

#: The largest magnitude of any number in a configuration (``robot.accel_max`` may also
#: be ``.inf``): far beyond any real robot, and small enough that no product of two
#: parameters overflows.
MAGNITUDE_MAX = 1e6

#: The shortest control period ``dt`` [s]; a run has ``time_limit / dt`` ticks.
DT_MIN = 1e-3

#: The fields of ``navigator`` that name a fuzzy system (a built-in name or a YAML path):
#: the paper's navigator (``fuzzy``) reads the first two, ``fuzzy-plus`` the other three.
SYSTEM_FIELDS: tuple[str, ...] = ("oa_flc", "to_flc", "plus_heading", "plus_risk", "plus_speed")

#: The fields of ``navigator`` that a configuration's canonical YAML
#: (:func:`fuzzynav.io.dump_config`, hence ``config_hash``) leaves out while they are at
#: their defaults: they came after results databases were made, which must still resume.
QUIET_DEFAULTS: tuple[str, ...] = ("plus_heading", "plus_risk", "plus_speed")


def names_a_file(value: str) -> bool:
    """Whether a system field's value is a YAML path rather than a built-in name.

    A value with a path separator or a ``.yaml`` / ``.yml`` suffix is a path (the rule of
    :func:`fuzzynav.fuzzy.yaml_io.load_system`); anything else is a built-in name.

    Examples
    --------
    >>> names_a_file("oa_flc"), names_a_file("oa_flc.yaml"), names_a_file("tuned/oa")
    (False, True, True)
    """
    return "/" in value or os.sep in value or value.endswith((".yaml", ".yml"))


class _Frozen(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    @field_validator("*", mode="after")
    @classmethod
    def _within_range(cls, value: Any) -> Any:
        if isinstance(value, float) and math.isfinite(value) and abs(value) > MAGNITUDE_MAX:
            raise PydanticCustomError(
                "out_of_range",
                "must be between -{limit} and {limit} (the valid range of configuration "
                "numbers, docs/scenarios.md), got {value}",
                {"limit": "1e6", "value": f"{value:.6g}"},
            )
        return value

    @field_validator("*", mode="before")
    @classmethod
    def _no_bool_numbers(cls, value: Any, info: ValidationInfo) -> Any:
        # pydantic's lax mode reads true/false as 1/0; in YAML (`dt: yes`) that is a mistake.
        if isinstance(value, bool) and info.field_name is not None:
            if cls.model_fields[info.field_name].annotation in (float, int):
                raise PydanticCustomError("float_type", "Input should be a valid number")
        return value


class RobotParams(_Frozen):
    """The simulated differential-drive robot (SPEC §2)."""

    v_max: float = Field(4.0, gt=0, description="wheel speed limit [units/s]")
    wheel_base: float = Field(8.0, gt=0, description="wheel separation L [units]")
    axle_offset: float = Field(
        0.0, ge=0, description="d: body centre P_R lies d ahead of the axle centre P_W [units]"
    )
    accel_max: float = Field(
        8.0,
        gt=0,
        allow_inf_nan=True,
        description="wheel acceleration limit [units/s^2]; .inf gives the unlimited model",
    )
    encoder_noise: float = Field(
        0.0,
        ge=0,
        description="encoder error: std of the relative wheel-speed error per tick "
        "(0.02 = 2 %); 0 makes odometry exact",
    )

    @field_validator("accel_max")
    @classmethod
    def _not_nan(cls, v: float) -> float:
        if math.isnan(v):
            raise ValueError("must be a number, not NaN")
        return v


class PositionFixParams(_Frozen):
    """An optional absolute position sensor (a GPS- or beacon-like fix); off by default.

    When ``enabled``, every ``period`` the simulator measures each robot's true axle centre
    P_W (the point odometry estimates) in the world frame, with independent Gaussian noise
    of std ``noise`` on each axis, and passes it to the controller as
    :attr:`fuzzynav.controllers.base.Observation.fix`. A fix arrives on ticks 0, k, 2k, ...
    with ``k = max(1, round(period / dt))``; the other ticks carry NaN. Its noise is drawn
    from streams of its own (one per robot), so turning it on changes no other draw.
    """

    enabled: bool = Field(False, description="pass a position fix to the controller")
    period: float = Field(
        1.0,
        gt=0,
        description="time between two fixes, rounded to whole ticks (at least one); the "
        "first is at tick 0 [s]",
    )
    noise: float = Field(
        0.5, ge=0, description="std of the fix's Gaussian error on each world axis [units]"
    )

    def every(self, dt: float) -> int:
        """Ticks between two fixes at control period ``dt`` [s]: ``max(1, round(period / dt))``.

        Examples
        --------
        >>> PositionFixParams(period=1.0).every(0.1), PositionFixParams(period=0.01).every(0.1)
        (10, 1)
        """
        return max(1, math.floor(self.period / dt + 0.5))


class SensorParams(_Frozen):
    """The 16 proximity sensors (SPEC §3), and the optional position fix."""

    range: float = Field(30.0, gt=0, description="rho: sensing range [units]; no echo reads rho")
    beam_half_angle: float = Field(
        11.25, ge=0, le=90, description="beta: half-angle of each beam [deg]; 0 is a thin ray"
    )
    noise: float = Field(0.0, ge=0, description="std of additive Gaussian reading noise [units]")
    dropout: float = Field(
        0.0, ge=0, lt=1, description="probability that a reading returns no echo"
    )
    position_fix: PositionFixParams = PositionFixParams()


class Remedies(_Frozen):
    """Additions beyond the paper (SPEC §11). Each is off in ``paper-literal``.

    The defaults turn on ``output_gain`` (1.2), ``closing_speed_cap`` (8 units/s =
    2 v_max, the fastest two bodies of the paper's scenarios can close) and
    ``stop_distance`` (0.5 units) with its escape (``stop_patience`` ... ``stop_speed``:
    a robot held by the stop for 1 s turns away and drives on); ``oa_hold`` and
    ``closing_window`` are off.

    Each remedy is documented in ``docs/deviations.md`` with measurements of the
    three paper scenarios with and without it.
    """

    oa_hold: float = Field(
        0.0,
        ge=0,
        description="hysteresis: once OA has fired, keep using OA-FLC with the last danger "
        "input for this long after the danger condition clears [s]; 0 = off",
    )
    closing_window: float = Field(
        0.0,
        ge=0,
        description="filter on eq. 4: the closing speed is the change of a reading over this "
        "many seconds instead of one tick, (d(t - w) - d(t)) / w, which divides reading "
        "noise by w / dt [s]; 0 = one tick (the paper)",
    )
    output_gain: float = Field(
        1.2,
        ge=1.0,
        description="multiply both controllers' defuzzified wheel commands by this, then clip "
        "to [-1, 1]; 1 = off. The centroid of PB is 0.833, so with gain 1 no robot ever "
        "exceeds 0.833 v_max (slower than M1); 1.2 makes PB full speed",
    )
    closing_speed_cap: float = Field(
        8.0,
        ge=0,
        description="cap on the closing speed of eq. 4 [units/s]; a reading that drops "
        "faster is a body entering the beam or a nearer body taking over, not motion. "
        "0 = off",
    )
    full_sectors: bool = Field(
        False,
        description="special situations (§4) cover the whole circle: ahead |phi| < 45, "
        "left/right 45..135, astern > 135 [deg], closing the gaps SPEC §6's sensor "
        "sectors leave (33.75..56.25 and 123.75..146.25 on each side); false = SPEC §6",
    )
    stop_distance: float = Field(
        0.5,
        ge=0,
        description="last resort: if a body is closer than this in the front half "
        "(|bearing| <= 67.5 deg) and the command would drive forward, stop the "
        "forward motion [units]; 0 = off (and with it the escape below)",
    )
    # The escape from a stop that lasts (stop_distance > 0). Per robot, a state machine:
    # FREE (the controllers drive; the stop above cuts forward motion) -> after
    # stop_patience of uninterrupted cuts -> TURN (rotate in place towards the freer
    # side of the front half, until it is clear) -> GO (straight ahead for stop_go
    # units) -> FREE. A body within stop_distance ahead during GO starts a new TURN.
    # The stop applies to every command. docs/deviations.md §4 has the measurements.
    stop_patience: float = Field(
        1.0,
        ge=0,
        description="escape: after the stop has cut the forward motion on every tick for "
        "this long (rounded to whole ticks, at least one), the robot turns away (state "
        "TURN) [s]; 0 = never: the stop holds the robot for as long as the body stays "
        "ahead (the remedy before the escape)",
    )
    stop_clear: float = Field(
        2.0,
        ge=0,
        description="escape: TURN ends when every front-half sensor (|bearing| <= 67.5 "
        "deg) reads at least stop_distance + stop_clear [units]",
    )
    stop_turn_max: float = Field(
        3.0,
        gt=0,
        description="escape: TURN ends after this long (whole ticks, at least one) even if "
        "the front half is not clear [s]; if a body is still within stop_distance "
        "ahead, the GO leg is cut at once and a new TURN begins",
    )
    stop_go: float = Field(
        4.0,
        ge=0,
        description="escape: after TURN, drive straight ahead for this distance by "
        "odometry before the controllers take over again (state GO) [units]; 0 = "
        "back to FREE at once",
    )
    stop_speed: float = Field(
        0.5,
        gt=0,
        le=1,
        description="escape: wheel speed of the TURN (+-) and the GO leg (both wheels) "
        "[fraction of v_max]",
    )


class NavigatorParams(_Frozen):
    """The paper's navigation loop (SPEC §4, §6, §7)."""

    D_safe: float = Field(15.0, gt=0, description="distance threshold for danger [units]")
    T_safe: float = Field(6.0, gt=0, description="time-to-collision threshold for danger [s]")
    R_medium: float = Field(
        1.0, gt=0, description='the "medium" danger coefficient below which §4 applies [s]'
    )
    closing_speed_eps: float = Field(
        1e-6, ge=0, description="epsilon: closing speeds at or below this give R = inf [units/s]"
    )
    static_speed: float = Field(
        0.5,
        ge=0,
        description="below this estimated body speed the body counts as static and phi = Phi "
        "(SPEC §6) [units/s]",
    )
    goal_tolerance: float = Field(1.0, gt=0, description="arrival radius [units]")
    oa_flc: str = Field("oa_flc", description="built-in name or YAML path of the OA-FLC")
    to_flc: str = Field("to_flc", description="built-in name or YAML path of the TO-FLC")
    plus_heading: str = Field(
        "plus_heading", description="built-in name or YAML path of fuzzy-plus's Heading-FLC"
    )
    plus_risk: str = Field(
        "plus_risk", description="built-in name or YAML path of fuzzy-plus's Risk-FLC"
    )
    plus_speed: str = Field(
        "plus_speed", description="built-in name or YAML path of fuzzy-plus's Speed-FLC"
    )
    remedies: Remedies = Remedies()


class CollisionParams(_Frozen):
    """How collisions are detected (docs/scenarios.md, "Collisions")."""

    continuous: bool = Field(
        False,
        description="true: also check every robot over the tick's swept motion "
        "(fuzzynav.sim.sweep), so that a body crossing a robot between two ticks collides; "
        "false: only at the ticks",
    )


class Config(_Frozen):
    """Everything a run needs besides the scenario.

    Examples
    --------
    >>> cfg = Config()
    >>> cfg.dt, cfg.robot.v_max, cfg.navigator.D_safe
    (0.1, 4.0, 15.0)
    """

    name: str = "default"
    description: str = ""
    dt: float = Field(0.1, ge=DT_MIN, description="control period = sensor period [s]")
    robot: RobotParams = RobotParams()
    sensors: SensorParams = SensorParams()
    navigator: NavigatorParams = NavigatorParams()
    collisions: CollisionParams = CollisionParams()
