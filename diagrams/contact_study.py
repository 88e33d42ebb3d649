"""`drake-a1 contact`: each of Drake's discrete contact approximations and time steps, side by side.

For every setting (`plant_config.discrete_contact_approximation` × `plant_config.time_step`) it
measures what the setting costs and what it does to the physics, on the same scenarios:

- the closed loop's real-time factor and tracking figures on `CONTACT_SCENARIOS` (the protocol under
  a push with the baseline and the adaptive estimator, standing, fast and backwards trots, a
  payload, sensor noise, and the hardest contact of the random sweep, where a solver that is not
  convex can fail to converge), with the stance feet's slip and penetration and the trunk's height and
  attitude (`drake_a1.contact_metrics`);
- a drop test (`drop_test`): the robot let fall from 10 cm onto the ground, its joints held by a
  stiff PD about the standing pose, with the energy it gains (none is physical) and loses, how deep
  it sinks and how high it bounces.

The runs take turns, setting after setting within each scenario, so that a drift of the machine's
speed reaches every setting alike; they run one at a time (a second process on the other core would
slow the first by an unknown amount).
"""

from __future__ import annotations

import copy
import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import Simulator
from pydrake.systems.controllers import PidController
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Adder, ConstantVectorSource, LogVectorOutput, MatrixGain
from threadpoolctl import threadpool_limits

from drake_a1.config import CommandSegment, ForceTerm, Scenario, load_scenario
from drake_a1.contact_metrics import contact_figures
from drake_a1.estimator_config import with_controller
from drake_a1.model import nominal_positions, standing_torques
from drake_a1.validation import validate_scenario
from drake_a1.diagrams.outputs import write_atomically
from drake_a1.diagrams.report import stamp
from drake_a1.diagrams.cases import beyond_scenario, protocol_case, with_sensor_noise
from drake_a1.diagrams.station import add_robot_plant

APPROXIMATIONS = ("lagged", "similar", "sap", "tamsi")
TIME_STEPS = (0.001, 0.002)
# Drake's own default of `sap_near_rigid_threshold`, with which every approximation × step is run;
# the package's default settings are run as well when they differ.
DRAKE_NEAR_RIGID_THRESHOLD = 1.0
_SCENARIO_DIRECTORY = Path(__file__).resolve().parents[1] / "examples" / "scenarios"


def _protocol(terms: list[ForceTerm], controller: str) -> Scenario:
    return with_controller(protocol_case(terms), controller)


def _trot(duration: float, vx: float) -> Scenario:
    scenario = Scenario(duration=duration)
    scenario.command.segments = [CommandSegment(duration=duration, vx=vx)]
    return scenario


def contact_scenarios() -> dict[str, Scenario]:
    """The scenarios each setting is run on, by name (the default plant settings; set per run)."""
    push = [ForceTerm(offset=-10.0, amplitude=15.0, frequency=0.5)]
    noisy = with_sensor_noise(_protocol([ForceTerm(offset=-10.0, amplitude=15.0, frequency=0.33)], "adaptive"))
    payload = with_controller(beyond_scenario("payload"), "adaptive")
    return {
        "protocol, -10 + 15 sin 0.5 Hz, baseline": _protocol(push, "baseline"),
        "protocol, -10 + 15 sin 0.5 Hz, adaptive": _protocol(push, "adaptive"),
        "stand, 10 s": load_scenario(_SCENARIO_DIRECTORY / "stand.yaml"),
        "trot 1.2 m/s, 15 s": _trot(15.0, 1.2),
        "trot backwards -0.5 m/s, 15 s": _trot(15.0, -0.5),
        "payload 4 kg + 10 sin 0.5 Hz, adaptive": payload,
        "sensor noise, -10 + 15 sin 0.33 Hz, adaptive": noisy,
        # The sweep's scenario 36 (`drake-a1 sweep`, seed 0): 16.4 N at 1.16 Hz on -12.4 N, 49° from
        # x, trotting in place, 15 s; the hardest contact of the sweep.
        HARD_SCENARIO: _sweep_case(36, "baseline"),
    }


HARD_SCENARIO = "sweep scenario 36, baseline"


def _sweep_case(index: int, controller: str) -> Scenario:
    from drake_a1.diagrams.sweep import sweep_run_scenario, sweep_scenario

    return sweep_run_scenario(sweep_scenario(0, index), controller)


def with_plant_settings(scenario: Scenario, settings: dict) -> Scenario:
    """A copy of `scenario` with these `plant_config` fields (the rest of its plant settings kept)."""
    changed = copy.deepcopy(scenario)
    for name, value in settings.items():
        setattr(changed.plant_config, name, value)
    return changed


def with_plant(scenario: Scenario, approximation: str, time_step: float,
               near_rigid_threshold: float | None = None) -> Scenario:
    """A copy of `scenario` on the given contact approximation, time step and (if given) SAP
    near-rigid threshold."""
    settings = {"discrete_contact_approximation": approximation, "time_step": time_step}
    if near_rigid_threshold is not None:
        settings["sap_near_rigid_threshold"] = near_rigid_threshold
    return with_plant_settings(scenario, settings)


def run_setting(scenario: Scenario) -> dict:
    """One closed-loop run of `scenario`: its real-time factor, tracking and contact figures."""
    from drake_a1.diagrams.simulation import run_scenario

    result = run_scenario(scenario, progress_interval=0)
    s = result.summary
    plant, _, model_instance = add_robot_plant(DiagramBuilder(), scenario)  # the run's plant, for its kinematics
    physics = contact_figures(plant, model_instance, result.times, result.plant_states, result.contact)
    return {"realtime_factor": s.realtime_factor, "fell": s.fell, "fell_at": s.fell_at,
            "diverged_at": s.diverged_at, "diverged_because": s.diverged_because,
            "mse_vx_x1000": s.mse_vx_x1000, "mse_planar_x1000": s.mse_planar_x1000,
            "mse_yaw_rate_x1000": s.mse_yaw_rate_x1000, "mean_com_height": s.mean_com_height,
            **physics.as_dict()}


@dataclass(frozen=True)
class DropFigures:
    """The drop test of one setting."""

    # The most the energy rose above its value at the release, J: the drop is passive, so never
    # above 0 (the contact's own elastic energy is not counted, which only lowers the rest).
    gained_J: float
    lost_J: float  # energy lost from the release to the end, J
    deepest_mm: float  # lowest trunk height below the standing one, mm
    rebound_mm: float  # rise of the trunk after its first low point, mm
    rest_mm: float  # trunk height at the end above the standing one, mm
    wall_s: float  # wall time of the drop, s


# The drop: height above the standing pose, duration, and the joints' PD gains (N·m/rad, N·m·s/rad).
DROP_HEIGHT, DROP_DURATION, DROP_KP, DROP_KD = 0.10, 1.5, 60.0, 2.0


def drop_test(plant_config: MultibodyPlantConfig) -> DropFigures:
    """Drops the A1 from `DROP_HEIGHT` above its standing pose, at rest, with each joint held by a
    PD about the standing angles plus the torques that hold it standing (Drake's PidController, in
    C++). The energy is the kinetic and gravitational energy plus the PD springs' and minus the
    constant torques' work, so that only the PD's damping and the contact can take it away."""
    scenario = Scenario(plant_config=copy.deepcopy(plant_config))
    builder = DiagramBuilder()
    plant, _, model_instance = add_robot_plant(builder, scenario)
    q0 = nominal_positions(plant, model_instance)
    context = plant.CreateDefaultContext()
    standing = standing_torques(plant, model_instance)
    actuators = [plant.get_joint_actuator(a) for a in plant.GetJointActuatorIndices(model_instance)]
    selector = plant.MakeStateSelectorMatrix([a.joint().index() for a in actuators])
    n = len(actuators)
    q_joints = selector[:n] @ np.concatenate([q0, np.zeros(plant.num_velocities())])
    select = builder.AddSystem(MatrixGain(selector))
    pd = builder.AddSystem(PidController(DROP_KP * np.ones(n), np.zeros(n), DROP_KD * np.ones(n)))
    desired = builder.AddSystem(ConstantVectorSource(np.concatenate([q_joints, np.zeros(n)])))
    feedforward = builder.AddSystem(ConstantVectorSource(standing))
    total = builder.AddSystem(Adder(2, n))
    builder.Connect(plant.get_state_output_port(model_instance), select.get_input_port())
    builder.Connect(select.get_output_port(), pd.get_input_port_estimated_state())
    builder.Connect(desired.get_output_port(), pd.get_input_port_desired_state())
    builder.Connect(pd.get_output_port_control(), total.get_input_port(0))
    builder.Connect(feedforward.get_output_port(), total.get_input_port(1))
    builder.Connect(total.get_output_port(), plant.get_actuation_input_port(model_instance))
    logger = LogVectorOutput(plant.get_state_output_port(model_instance), builder,
                             publish_period=plant_config.time_step)
    simulator = Simulator(builder.Build())
    q = q0.copy()
    q[6] += DROP_HEIGHT
    plant.SetPositions(plant.GetMyMutableContextFromRoot(simulator.get_mutable_context()), q)
    simulator.Initialize()
    start = time.perf_counter()
    with threadpool_limits(limits=1, user_api="blas"):
        simulator.AdvanceTo(DROP_DURATION)
    wall = time.perf_counter() - start
    states = logger.FindLog(simulator.get_context()).data()
    energy = np.empty(states.shape[1])
    for k in range(states.shape[1]):
        plant.SetPositionsAndVelocities(context, states[:, k])
        energy[k] = plant.CalcKineticEnergy(context) + plant.CalcPotentialEnergy(context)
    joints = selector[:n] @ states
    energy += 0.5 * DROP_KP * np.sum((joints - q_joints[:, None]) ** 2, axis=0) - standing @ joints
    height = states[6] - q0[6]
    lowest = int(np.argmin(height))
    return DropFigures(gained_J=float(np.max(energy - energy[0])), lost_J=float(energy[0] - energy[-1]),
                       deepest_mm=float(-1e3 * height[lowest]),
                       rebound_mm=float(1e3 * (np.max(height[lowest:]) - height[lowest])),
                       rest_mm=float(1e3 * height[-1]), wall_s=wall)


def run_contact_study(approximations=APPROXIMATIONS, time_steps=TIME_STEPS, scenarios: list[str] | None = None,
                      progress=print) -> dict:
    """Every setting on every scenario (one run each, taking turns) and its drop test.

    Returns {"settings": [{"approximation", "time_step", "drop": DropFigures as a dict,
    "runs": {scenario: figures}}]}."""
    chosen = contact_scenarios()
    if scenarios is not None:
        unknown = [name for name in scenarios if name not in chosen]
        if unknown:
            raise ValueError(f"unknown scenario(s) {unknown}; the scenarios are: {', '.join(chosen)}")
        chosen = {name: chosen[name] for name in scenarios}
    settings = [(a, h, DRAKE_NEAR_RIGID_THRESHOLD) for h in time_steps for a in approximations]
    default = Scenario().plant_config
    ours = (default.discrete_contact_approximation, default.time_step, default.sap_near_rigid_threshold)
    if ours not in settings:
        settings.append(ours)
    for setting in settings:
        for scenario in chosen.values():
            validate_scenario(with_plant(scenario, *setting))
    records = [{"approximation": a, "time_step": h, "sap_near_rigid_threshold": nr, "default": (a, h, nr) == ours,
                "runs": {}} for a, h, nr in settings]
    for record in records:
        record["drop"] = asdict(drop_test(with_plant(Scenario(), *_key(record)).plant_config))
    for name, scenario in chosen.items():
        for record in records:
            progress(f"{name}: {_setting(record)} ...")
            record["runs"][name] = run_setting(with_plant(scenario, *_key(record)))
    return {"settings": records}


def _key(record: dict) -> tuple[str, float, float]:
    return record["approximation"], record["time_step"], record["sap_near_rigid_threshold"]


# What "the physics holds" means (docs/method.md, "The plant", gives each bound's reason): per scenario, mm and degrees; the reference is the finest setting that slides
# least, `similar` at 1 ms.
SLIP_MEDIAN_MM, SLIP_P95_MM, PENETRATION_MEDIAN_MM = 2.0, 5.0, 1.0
HEIGHT_MM, ATTITUDE_DEG, DROP_ENERGY_FRACTION, DROP_DEPTH_MM = 2.0, 0.5, 0.02, 1.0
REFERENCE = ("similar", 0.001, DRAKE_NEAR_RIGID_THRESHOLD)


def verdicts(study: dict) -> list[tuple[str, list[str]]]:
    """Per setting, the bounds it misses (empty: its physics holds), judged against `REFERENCE`
    where the study has it (else the trunk and drop bounds are not judged)."""
    reference = next((r for r in study["settings"] if _key(r) == REFERENCE), None)
    out = []
    for record in study["settings"]:
        missed = []
        for name, r in record["runs"].items():
            if r["fell"]:
                missed.append(f"falls ({name})")
            elif r.get("diverged_at") is not None:
                missed.append(f"solver fails at {r['diverged_at']:.2f} s ({name})")
            if r["slip_median_mm"] > SLIP_MEDIAN_MM or r["slip_p95_mm"] > SLIP_P95_MM:
                missed.append(f"slides {r['slip_median_mm']:.2f} / {r['slip_p95_mm']:.2f} mm ({name})")
            if r["penetration_median_mm"] > PENETRATION_MEDIAN_MM:
                missed.append(f"sinks {r['penetration_median_mm']:.2f} mm ({name})")
            base = reference["runs"].get(name) if reference is not None else None
            if base is not None and not (r["fell"] or base["fell"]):
                height_mm = abs(r["height_mean_m"] - base["height_mean_m"]) * 1e3
                if height_mm > HEIGHT_MM:
                    missed.append(f"trunk height off by {height_mm:.1f} mm ({name})")
                tilt = max(abs(r[key] - base[key]) for key in ("roll_rms_deg", "pitch_rms_deg"))
                if tilt > ATTITUDE_DEG:
                    missed.append(f"attitude off by {tilt:.2f}° ({name})")
        d = record["drop"]
        if d["gained_J"] > 1e-9:
            missed.append(f"the drop gains {d['gained_J']:.3f} J")
        if reference is not None:
            r0 = reference["drop"]
            if abs(d["lost_J"] - r0["lost_J"]) > DROP_ENERGY_FRACTION * r0["lost_J"] or \
                    abs(d["deepest_mm"] - r0["deepest_mm"]) > DROP_DEPTH_MM:
                missed.append("the drop differs from the reference's")
        out.append((_setting(record), missed))
    return out


def contact_markdown(study: dict) -> str:
    """The study as two tables: the runs (one row per scenario and setting) and the drop tests."""
    lines = ["| scenario | setting | real-time factor | 1000 × MSE vx / planar | slip per stance, median / p95 (mm) "
             "| slip speed (mm/s) | penetration, median / max (mm) | trunk height (m), std (mm) "
             "| roll / pitch RMS (°) |", "| --- |" * 1 + " --- |" * 8]
    names = list(study["settings"][0]["runs"]) if study["settings"] else []
    for name in names:
        for record in study["settings"]:
            r = record["runs"][name]
            tracking = (f"fell at {r['fell_at']:.1f} s" if r["fell"] else
                        f"solver failed at {r['diverged_at']:.2f} s" if r.get("diverged_at") is not None else
                        f"{r['mse_vx_x1000']:.3f} / {r['mse_planar_x1000']:.3f}")
            lines.append(f"| {name} | {_setting(record)} | {r['realtime_factor']:.2f} | {tracking} "
                         f"| {r['slip_median_mm']:.2f} / {r['slip_p95_mm']:.2f} | {r['slip_speed_mm_s']:.1f} "
                         f"| {r['penetration_median_mm']:.3f} / {r['penetration_max_mm']:.3f} "
                         f"| {r['height_mean_m']:.4f}, {r['height_std_mm']:.2f} "
                         f"| {r['roll_rms_deg']:.2f} / {r['pitch_rms_deg']:.2f} |")
    reference = dict(zip(("approximation", "time_step", "sap_near_rigid_threshold"), REFERENCE))
    lines += ["", "Whether the physics holds (the bounds of `diagrams/contact_study.py`; the trunk and the drop "
              f"against {_setting(reference)}):",
              "", "| setting | holds | what it misses |", "| --- | --- | --- |"]
    for setting, missed in verdicts(study):
        shown = "; ".join(missed[:4]) + (f"; and {len(missed) - 4} more" if len(missed) > 4 else "")
        lines.append(f"| {setting} | {'no' if missed else 'yes'} | {shown} |")
    lines += ["", f"Drop from {100 * DROP_HEIGHT:g} cm, joints on a PD ({DROP_KP:g} N·m/rad, {DROP_KD:g} N·m·s/rad) "
              "about the standing pose:", "",
              "| setting | energy gained (J) | energy lost (J) | deepest (mm) | rebound (mm) | at rest (mm) "
              "| wall (s) |", "| --- |" + " --- |" * 6]
    for record in study["settings"]:
        d = record["drop"]
        lines.append(f"| {_setting(record)} | {d['gained_J']:.4f} | {d['lost_J']:.2f} | {d['deepest_mm']:.2f} "
                     f"| {d['rebound_mm']:.2f} | {d['rest_mm']:+.2f} | {d['wall_s']:.3f} |")
    return "\n".join(lines)


def _setting(record: dict) -> str:
    text = f"{record['approximation']}, {1e3 * record['time_step']:g} ms"
    if record["sap_near_rigid_threshold"] != DRAKE_NEAR_RIGID_THRESHOLD:
        text += f", near-rigid {record['sap_near_rigid_threshold']:g}"
    return text + (" (the default)" if record.get("default") else "")


def write_contact_study(study: dict, directory: str | Path) -> list[Path]:
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    md, js = directory / "contact.md", directory / "contact.json"
    line = stamp()
    write_atomically(md, f"{line}\n\n{contact_markdown(study)}\n")
    write_atomically(js, json.dumps({"stamp": line, **study}, indent=2))
    return [md, js]
