"""Parameters of the manipulation campaign (every number the pick/place uses lives here).

Profiles:
* ``thesis`` -- the thesis's method: outermost-point perception (its PCL numbers), the
  fixed grasp orientation (no correction for the tray's yaw), the left arm always the
  mirror of the right (joint rule, never checked), MoveIt-like Cartesian steps (eef 0.01),
  place -0.060 m (the tray is released 15 mm above the table), tilt tolerance 5 deg.
* ``default`` -- this project's best: the robust perception (with the tray-model handle
  fit), the grasp turned with the perceived tray yaw, the mirror method used only when
  ``mirror_valid`` says it holds (else the left arm gets its own IK), finer Cartesian
  steps, the place a guarded lowering that stops when the table takes the tray's weight
  (released resting, not dropped), tilt tolerance 3 deg, the mirror method only when it is
  essentially exact (1 mm, 0.5 deg), free-space plans padded 1 cm from the perceived tray;
  before the pick a stance search and a drive to it (``align``), and a grasp search over a
  small family of orientations per handle (``grasps``).
* ``thesis`` keeps the robot where it stands (no alignment) and the one fixed grasp, and
  plans in a scene holding only the table ("No extra obstacle has been added in the
  planning scene except the table", thesis section 5.3): ``planning_scene: table``.
"""

from __future__ import annotations

import copy
from typing import Any, Literal

from pydantic import Field

from waiter_cli.config.base import Strict
from waiter_cli.manipulation.planner import PLANNERS
from waiter_cli.manipulation.servo import ServoParams


class PlannerParams(Strict):
    name: Literal["RRTConnect", "PRMstar", "RRTstar", "BITstar"] = "RRTConnect"
    time_limit: float = Field(3.0, gt=0)
    attempts: int = Field(2, ge=1)
    simplify: bool = True
    resolution: float = Field(0.01, gt=0, lt=1, description="rad between motion checks")
    tray_padding_m: float = Field(0.01, ge=0, description=(
        "free-space plans keep this from the perceived tray on top of the scene margin (as far as start and goal allow)"))
    table_padding_m: float = Field(0.02, ge=0, description=(
        "free-space plans keep this from the table (its pose comes from the map and the believed base pose)"))


class MotionParams(Strict):
    qd_max: float = Field(1.0, gt=0, description="joint speed limit rad/s")
    v_lin: float = Field(0.45, gt=0, description="end-effector linear limit m/s")
    free_speed_scale: float = Field(0.8, gt=0, le=1)
    cartesian_speed: float = Field(0.06, gt=0, description="m/s for approach/lift/place/retreat")
    cartesian_qd_share: float = Field(0.5, gt=0, le=1, description=(
        "approach/lift/place/retreat keep every joint below this share of qd_max: the arms' position motors "
        "(velocity limit = qd_max) track a path planned at their limit with lag (measured: 0.05 rad on the "
        "shoulder yaw at 0.96 rad/s, the gripper 13 mm below its approach line, into the tray's tab)"))
    eef_step: float = Field(0.005, gt=0)
    jump_threshold: float = Field(0.2, gt=0)
    subdivide_jumps: bool = Field(True, description=(
        "Cartesian IK: a step whose joints jump more than jump_threshold is retried in 4 sub-steps and kept if none "
        "of them jumps (a fast joint, not a change of branch; false: the line fails there, like MoveIt)"))
    saturate: bool = Field(True, description=(
        "Cartesian IK: a joint reaching its limit stops there and the other joints take up its share "
        "(false: clipped DLS, which stalls at the limit, like seeded KDL)"))


class SequenceParams(Strict):
    approach_m: float = 0.054
    lift_m: float = 0.075
    place_m: float = Field(0.075, description="lowering from the hold (checked by the grasp search; = lift_m: back to the table)")
    place_overtravel_m: float = Field(0.008, ge=0, description=(
        "place_until_contact: how much further the guarded lowering may go to find the table (grasp sag)"))
    place_below_m: float = Field(0.0, ge=0, description=(
        "the place's table this much lower than the pick's: the grasp search checks the lowering that much "
        "deeper (integration sets it from the map's heights)"))
    place_until_contact: bool = Field(True, description="stop the lowering when the table takes the tray's weight")
    place_contact_frac: float = Field(0.5, gt=0, le=1, description="share of the tray's weight on the table that ends the lowering")
    retreat_m: float = 0.054
    hold_s: float = Field(2.0, ge=0)
    gripper_force: float = Field(20.0, gt=0, description=(
        "N per finger: the closing motors' force limit, then (closed) the squeeze each pad presses on the handle, "
        "an explicit joint force (sim.arm_exec; a force-limited motor squeezed ~10 N of 20 at 50 solver iterations)"))
    close_s: float = Field(0.6, gt=0)
    open_s: float = Field(0.5, gt=0)
    spinning_friction: float = Field(0.0045, ge=0, description="finger pad torsional friction (m): mu x patch radius")
    couple_fingers: bool = Field(True, description="finger2 = -finger1 (the gripper's single servo)")


class Tolerances(Strict):
    tilt_deg: float = Field(3.0, gt=0, description="max tray tilt during lift/hold/place (unequal_arms)")
    hit_force_n: float = Field(1.0, gt=0, description="robot-tray contact force during the approach = a hit")
    hit_shift_m: float = Field(0.004, gt=0, description="tray pushed this far during the approach = a hit")
    drop_m: float = Field(0.025, gt=0, description="tray lower than the commanded lift by this = dropped")
    level_deg: float = Field(2.0, gt=0, description="max tilt of the tray resting on the table at the end")
    on_table_m: float = Field(0.005, gt=0, description="tray frame within this of the table surface at the end")
    place_force_n: float = Field(15.0, gt=0, description="robot pressing on the table harder than this = place collision")
    mirror_pos_m: float = Field(0.001, gt=0, description=(
        "the mirror method only when it is essentially exact (left goal within this of the mirror pose), else own IK"))
    mirror_rot_deg: float = Field(0.5, gt=0)


class GraspParams(Strict):
    """The family of grasps tried per handle (``manipulation.grasps``): the style's nominal
    orientation turned by every combination of these offsets (deg) about the approach
    frame's axes, and the grasp point slid along the handle by ``slide_m``, each within
    what the handle allows; ``search: false`` tries the nominal one only (the thesis)."""

    search: bool = True
    yaw_deg: list[float] = Field(default_factory=lambda: [0.0],
                                 description="approach direction turned about the vertical (no style allows it today)")
    pitch_deg: list[float] = Field(default_factory=lambda: [0.0, 6.0],
                                   description="approach tilted down (+) about the horizontal across it")
    roll_deg: list[float] = Field(default_factory=lambda: [0.0, 4.0],
                                  description="gripper turned about its approach axis")
    slide_m: list[float] = Field(default_factory=lambda: [0.0, 0.02], description=(
        "grasp point moved outward (+) along the tray's long axis at both handles, within the tray's grasp_slide"))
    slide_clearance_m: float = Field(0.01, ge=0, description=(
        "a slide keeps this of the tray's grasp_slide to spare (perception and alignment error)"))
    ik_tries: int = Field(4, ge=1, description="IK solutions (random restarts) evaluated per grasp")
    ik_select: Literal["margin", "first"] = Field("margin", description=(
        "margin: the distinct solutions from ik_seeds seeds, moved along the arm's self-motion away from the "
        "joint limits, widest margin first; first: the solution nearest the zero seed per try (KDL/MoveIt-like)"))
    pick_margin_share: float = Field(0.5, gt=0, le=1, description=(
        "after aligning, the pick's re-check accepts this share of the joint-limit margin and of the table "
        "clearance the stance search demanded (hysteresis: the re-perceived scene has moved by a few mm)"))
    least_motion_share: float = Field(0.5, gt=0, le=1, description=(
        "among the feasible IK branches of a grasp, the one nearest the arms' current joints whose score is at least "
        "this share of the best (ik_select: margin; less arm motion: shorter plans and executions)"))
    swivel_steps: int = Field(2, ge=0, description=(
        "ik_select margin: an IK branch whose sequence collides is also tried with the elbows swung along the "
        "arms' self-motion, up to this many steps each way (0: never)"))
    swivel_rad: float = Field(0.2, gt=0, description="joint motion (rad) of one swivel step")
    ik_seeds: int = Field(16, ge=1, description="random IK seeds per pre-grasp pose (ik_select: margin)")
    min_joint_margin: float = Field(0.03, ge=0, description="rad every joint keeps from its limits along the sequence")
    joint_margin_ref: float = Field(0.30, gt=0, description="rad of joint-limit margin that counts as full margin")
    manipulability_ref: float = Field(0.02, gt=0, description="Yoshikawa index (m^3) that counts as full margin")
    clearance_ref: float = Field(0.03, gt=0, description="m of arm-table clearance that counts as full margin")


class StanceParams(Strict):
    """The online stance search (``manipulation.stance``): candidate base poses that face the
    perceived tray squarely, at these distances (tray centre from base_footprint) and
    lateral offsets."""

    distance_m: tuple[float, float] = Field((0.40, 0.66), description="range of tray-centre distances searched")
    distance_step_m: float = Field(0.02, gt=0)
    lateral_m: list[float] = Field(default_factory=lambda: [0.0, -0.03, 0.03],
                                   description="tray-centre offsets across the base tried (after every distance at 0)")
    base_clearance_m: float = Field(0.02, ge=0, description="the base (arms down) keeps this from every world object")
    cartesian_step_m: float = Field(0.01, gt=0, description="eef step of the search's Cartesian checks (coarser than the pick's)")
    ik_tries: int = Field(2, ge=1, description="IK solutions evaluated per candidate (the pick then tries grasps.ik_tries)")
    good_enough: float = Field(0.8, gt=0, description="stop early at a stance scoring this (0..1 scale)")
    enough_feasible: int = Field(3, ge=1, description=(
        "stop the distance scan after this many feasible stances (nearest the current distance first)"))
    robust: bool = Field(True, description=(
        "a stance must keep the sequence feasible at every corner of the alignment residual (else: reach)"))
    robust_candidates: int = Field(4, ge=1, description="feasible stances (best first) tried for robustness")


class AlignParams(Strict):
    """Driving to the stance on the wheels (``sim.base_motion``): turn, drive, turn on
    odometry, then a re-look and at most ``corrections`` more drives."""

    v_max: float = Field(0.08, gt=0, description="m/s")
    w_max: float = Field(0.35, gt=0, description="rad/s")
    k_lin: float = Field(1.5, gt=0, description="1/s: forward speed per m of remaining distance")
    k_ang: float = Field(2.0, gt=0, description="1/s: turn rate per rad of remaining heading")
    pos_tol_m: float = Field(0.002, gt=0, description="odometry goal tolerance of a drive segment")
    yaw_tol_deg: float = Field(0.3, gt=0)
    min_move_m: float = Field(0.004, ge=0, description="stances closer than this (and min_turn_deg) are not driven to")
    min_turn_deg: float = Field(0.5, ge=0)
    residual_m: float = Field(0.006, gt=0, description="re-looked stance error that triggers one more correction")
    residual_deg: float = Field(1.0, gt=0)
    corrections: int = Field(1, ge=0)
    relook_agree_m: float = Field(0.010, gt=0, description=(
        "a re-looked handle further than this from the last estimate carried over by odometry gets one more look; "
        "each handle is then the one of the three that agrees best with the other two"))
    relook_shift_m: float = Field(0.06, ge=0, description=(
        "that extra look aims this far further towards the doubtful handle (another viewpoint)"))
    relook_aim: bool = Field(True, description=(
        "re-look with the PTU aimed at where the tray centre should be after the drive (false: the first look's "
        "PTU, which after a drive towards a low table cuts the near handle off at the image border)"))
    segment_timeout_s: float = Field(20.0, gt=0, description="simulated s per segment before it is an align failure")
    backoff_m: list[float] = Field(default_factory=lambda: [0.0, 0.08, 0.15, 0.25, 0.35], description=(
        "turn this far before the stance and drive the rest straight, first collision-free wins (a stance well "
        "to the side of the start, close to the table: the base's corner sweeps into the table when it turns there)"))
    path_step_m: float = Field(0.02, gt=0, description="spacing of the base collision checks along the motion")


class ThesisMethodParams(Strict):
    """The thesis's own pick-and-place sequence (``method: thesis``, ``manipulation.thesis_method``),
    every number from its published code (docs thesis_method.md, file and line at 4d88b50)."""

    pregrasp_point: tuple[float, float, float] = Field((0.515, -0.2505, 0.713), description=(
        "the fixed right pre-grasp (base frame): ManipulaitonServers.py / demo.py get_translations, ideal_x/y/z"))
    grasp_euler: tuple[float, float, float] = Field((-1.57, 1.57, -1.57), description=(
        "right ee orientation, tf quaternion_from_euler (sxyz): 'Gripper Vertical to x-axis' (the code's, both trays; "
        "the commented alternative (-1.57, 0, -1.57) is swept in sweep_thesis_unknowns)"))
    handles: Literal["perceived", "hardcoded"] = Field("perceived", description=(
        "what sets the approach depth: the perceived right handle (demo.py, Table 6) or waiter.cpp's hard-coded "
        "handles (lines 69-75, Table 9: the pick ignores perception)"))
    hardcoded_right: tuple[float, float, float] = Field((0.515, -0.24, 0.69), description="waiter.cpp _rightHandle")
    depth_range: tuple[float, float] = Field((0.0505, 0.0535), description=(
        "perceived right handle x - 0.515 inside this is the approach depth (grasp_tray; commit 204fed8: no upper bound)"))
    depth_fixed_right: float = Field(0.0525, description="else the right depth: demo.py 0.0525 (ManipulaitonServers 0.0535)")
    depth_fixed_left: float = Field(0.054, description="else the left depth (both files)")
    left_extra: tuple[float, float] = Field((0.002, 0.001), description=(
        "the left approach's extra x (only with the perceived depth) and z (always): grasp_tray"))
    retreat_m: float = Field(0.05, description="each arm backs off this in x: demo.py 0.05 (ManipulaitonServers 0.054)")
    ik_attempts: int = Field(40, ge=1, description=(
        "random-seeded IK tries of the goal sampler before giving up (kinematics.yaml attempts 40; its 0.5 s timeout "
        "is wall-clock, counted here in tries so a seed gives the same row)"))
    settle_s: float = Field(0.0, ge=0, description=(
        "wait after each trajectory: none, the next starts once the controller reports the goal reached "
        "(goal tolerance 0.2 rad, phoebe_sim controllers; the next plan starts from the measured joints)"))
    control_exact_perception: bool = Field(False, description=(
        "NEGATIVE CONTROL ONLY (campaigns/manipulation_thesis_control.yaml): the approach depth from the true "
        "right handle instead of the perceived one (scoring-side ground truth; never in a shipped profile)"))
    pick_reports_success: bool = Field(False, description=(
        "the integration tree's Pick answers success even where the pick failed (ManipulaitonServers.py; Table 9)"))
    octomap: bool = Field(False, description=(
        "plan in a scene holding an octomap of the depth camera's cloud, updated before every goal sampling and "
        "joint-space plan (sim/octomap.py; the thesis's MoveIt: sensors_3d.yaml, thesis_method.md 'Planning scene')"))
    octomap_resolution: float = Field(0.025, gt=0, description="cell size (m): sensor_manager.launch.xml octomap_resolution")
    octomap_padding: float = Field(0.1, ge=0, description="self filter (m): sensors_3d.yaml padding_offset 0.1, scale 1.0")
    octomap_range: float = Field(3.5, gt=0, description="points farther from the camera are left out: sensors_3d.yaml max_range")
    scene_margin_m: float | None = Field(None, ge=0, description=(
        "the planning scene's collision margin during the thesis method (none: the scene's own, 4 mm); the thesis "
        "profile: 0, MoveIt's default robot padding (phoebe_moveit_config sets none)"))


class ManipulationParams(Strict):
    """What the dual-arm pick and place use (the campaign adds its configurations and perception)."""

    method: Literal["waiter", "thesis"] = Field("waiter", description=(
        "waiter: the grasp search and checked sequence (pick.py); thesis: the thesis's code step by step "
        "(thesis_method.py)"))
    thesis: ThesisMethodParams = ThesisMethodParams()
    robot_model: str | None = Field(None, description=(
        "robot_models/<name>.urdf for the trial instead of the scenario's robot.model (the thesis profile: "
        "phoebe_thesis, the thesis's unreflected left chain, kinematics/thesis_robot.py); none: the scenario's"))

    align: bool = Field(True, description="search a stance from the perceived handles and drive there before the pick")
    grasps: GraspParams = GraspParams()
    stance: StanceParams = StanceParams()
    drive: AlignParams = AlignParams()
    planning_scene: Literal["table_and_tray", "table"] = Field("table_and_tray", description=(
        "what the planning scene holds besides the robot: the table and the perceived tray, or the table only (the thesis)"))
    mirror: Literal["strict", "checked"] = "checked"
    follow_tray_yaw: bool = True
    ik_restarts: int = Field(12, ge=0)
    planner: PlannerParams = PlannerParams()
    motion: MotionParams = MotionParams()
    sequence: SequenceParams = SequenceParams()
    tolerances: Tolerances = Tolerances()
    servo: ServoParams = Field(default_factory=ServoParams, description="the pre-grasp look (manipulation/servo.py)")
    record_every: int = Field(6, ge=1, description="physics steps between tilt samples")


PROFILES: dict[str, dict[str, Any]] = {
    "default": {},
    "thesis": {
        "method": "thesis",  # the thesis's sequence step by step (thesis_method.md)
        "robot_model": "phoebe_thesis",  # its left arm an unreflected copy of the right (thesis_method.md "The robot model")
        "align": False,  # the robot where it was put, 0.57 m from the tray (thesis.txt ~850, ~884)
        "planning_scene": "table",  # "No extra obstacle ... except the table" (thesis 5.3), plus the octomap below
        "grasps": {"search": False, "min_joint_margin": 0.0, "ik_select": "first"},  # MoveIt checks the joint limits, no margin
        "mirror": "strict",  # the left arm always the joint mirror (get_dual_trajectory)
        "follow_tray_yaw": False,  # the fixed orientation (goto_pre_grasp)
        # MoveIt: OMPL's default RRTConnect, set_planning_time(10), one attempt (thesis_method.md "Motion planning")
        "planner": {"name": "RRTConnect", "time_limit": 10.0, "attempts": 1, "tray_padding_m": 0.0, "table_padding_m": 0.0},
        # compute_cartesian_path(eef_step 0.01, jump_threshold 0.0): no jump check; execution by the
        # time parameterisation at the joints' 1.0 rad/s (URDF limits), no Cartesian speed limit
        "motion": {"eef_step": 0.01, "jump_threshold": 1e9, "saturate": False, "subdivide_jumps": False,
                   "cartesian_qd_share": 1.0, "free_speed_scale": 1.0, "cartesian_speed": 10.0, "v_lin": 10.0},
        # lift +0.075, place -0.060 (released ~15 mm above the table); grip ~3 N: each finger a PID
        # position joint p 1000 (pid_gains.yaml), thesis_method.md "Controllers"
        "sequence": {"place_m": 0.060, "place_until_contact": False, "gripper_force": 3.0},
        # unequal arm motion was judged by eye in the thesis; 5 deg of tray tilt: waiter's documented
        # choice for the thesis profile (docs/fidelity.md, Table 6), the hit and drop tolerances waiter's
        "tolerances": {"tilt_deg": 5.0},
        # MoveIt's octomap of the Xtion cloud in the planning scene (thesis_method.md "Planning scene")
        "thesis": {"octomap": True, "scene_margin_m": 0.0},
    },
}

def profile_dict(profile: str) -> dict[str, Any]:
    if profile not in PROFILES:
        raise ValueError(f"unknown manipulation profile {profile!r} (known: {', '.join(PROFILES)})")
    return copy.deepcopy(PROFILES[profile])


assert set(PLANNERS) >= {"RRTConnect", "PRMstar", "RRTstar", "BITstar"}
