"""Rerun recordings of evaluation episodes: one policy's episode, or two policies side by side.

Entity paths of one episode (all on the `sim_time` timeline, seconds), below a prefix (`""` for a single
episode, `"teacher/"` and `"student/"` side by side):
- `world/terrain`: the level's heightfield mesh (static);
- `world/robot/<body>`: one transform per body and control step; its primitive shapes are static children
  (`.../boxes`, `.../cylinders`, `.../spheres`) in the body frame;
- `world/feet/<foot>/force`: ground reaction force on each foot as an arrow (`FORCE_ARROW_SCALE` m per N);
- `world/feet/<foot>/trajectory`: the foot's path over the whole episode (static line strip);
- `plots/forward_velocity`, `plots/reward_terms/<term>`, `plots/joint_torque/<joint>`,
  `plots/joint_position/<joint>`: time series;
- `plots/gait/<foot>`: the gait diagram (footfall pattern), one lane per foot (`gait_lanes`);
- `description`: what the episode was and each foot's share of time on the ground (Markdown, static).
Side by side, `plots/forward_velocity/<policy>` holds both velocities for one plot.

Every recording has a name and a default blueprint whose 3-D views follow the robot's base (the eye
controls track `FOLLOWED_BODY`).
"""

from pathlib import Path

import mujoco
import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from pipeline import robot
from pipeline.evaluation.trace import EpisodeTrace
from pipeline.terrain.heightfield import Heightfield
from pipeline.viz.meshes import heightfield_mesh
from pipeline.viz.recording import write_recording

TIMELINE = "sim_time"
FORCE_ARROW_SCALE = 0.003
"""Arrow length per newton of foot force, m/N (the robot's weight, ~150 N, is 0.45 m)."""
FOOT_NAMES = ("FL", "FR", "RL", "RR")
GAIT_STANCE_HEIGHT = 0.8
"""Rise of a foot's lane in the gait diagram while the foot is on the ground (lanes are 1 apart)."""


FOLLOWED_BODY = robot.BASE_BODY


def follow_robot(prefix: str = "") -> rrb.EyeControls3D:
    """Eye controls that keep the robot's base at the centre of the view, at every time.

    Only the tracked entity is set: in the 0.41 web viewer an explicit eye `position` stays fixed while
    the view turns towards the robot (measured with `quadrl screenshot` at t = 20 s on the 50 m
    terrain: the robot was a dot in the distance); without one the eye moves with the robot.
    """
    return rrb.EyeControls3D(tracking_entity=f"/{prefix}world/robot/{FOLLOWED_BODY}")


GAIT_VIEW_NAME = "gait: a lane is high while its foot is on the ground (" + ", ".join(FOOT_NAMES) + " from the top)"


def gait_lanes(foot_contact: np.ndarray) -> np.ndarray:
    """(T, 4) values of the gait diagram for (T, 4) contacts in `FOOT_NAMES` order.

    Foot k's lane sits at 3 - k (FL on top, RR at the bottom) and rises by `GAIT_STANCE_HEIGHT` while the
    foot touches the ground, so the four lanes never overlap and a trot shows as diagonal pairs in step.
    """
    contact = np.asarray(foot_contact, dtype=bool)
    if contact.ndim != 2 or contact.shape[1] != len(FOOT_NAMES):
        raise ValueError(f"foot contacts must be (T, {len(FOOT_NAMES)}) in {FOOT_NAMES} order, got {contact.shape}")
    return (len(FOOT_NAMES) - 1 - np.arange(len(FOOT_NAMES))) + GAIT_STANCE_HEIGHT * contact


def episode_blueprint() -> rrb.Blueprint:
    """3-D scene (following the robot) on the left, velocity, reward terms and joint plots on the right."""
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial3DView(name="robot and terrain (follows the robot)", origin="/world",
                                  eye_controls=follow_robot()),
                rrb.TextDocumentView(name="episode", origin="/description"),
                row_shares=[5, 1],
            ),
            rrb.Vertical(
                rrb.TimeSeriesView(name="forward velocity (m/s)", origin="/plots/forward_velocity"),
                rrb.TimeSeriesView(name=GAIT_VIEW_NAME, origin="/plots/gait"),
                rrb.TimeSeriesView(name="reward terms (weighted)", origin="/plots/reward_terms"),
                rrb.Tabs(
                    rrb.TimeSeriesView(name="joint torque (N m)", origin="/plots/joint_torque"),
                    rrb.TimeSeriesView(name="joint position (rad)", origin="/plots/joint_position"),
                ),
            ),
            column_shares=[3, 2],
        ),
        collapse_panels=True,
    )


def comparison_blueprint(traces: dict[str, EpisodeTrace]) -> rrb.Blueprint:
    """One 3-D view per policy side by side (each following its robot), both velocities on one plot below."""
    return rrb.Blueprint(
        rrb.Vertical(
            rrb.Horizontal(*(
                rrb.Spatial3DView(name=f"{name} (follows the robot)", origin=f"/{name}/world",
                                  eye_controls=follow_robot(f"{name}/"))
                for name in traces
            )),
            rrb.Horizontal(
                rrb.TimeSeriesView(name="forward velocity (m/s), " + " and ".join(traces),
                                   origin="/plots/forward_velocity"),
                rrb.Tabs(*(rrb.TimeSeriesView(name=f"{name}: {GAIT_VIEW_NAME}", origin=f"/{name}/plots/gait")
                           for name in traces),
                         *(rrb.TimeSeriesView(name=f"{name}: reward terms", origin=f"/{name}/plots/reward_terms")
                           for name in traces)),
                rrb.TextDocumentView(name="episodes", origin="/description"),
                column_shares=[2, 2, 1],
            ),
            row_shares=[3, 2],
        ),
        collapse_panels=True,
    )


def _robot_body_ids(model: mujoco.MjModel) -> list[int]:
    """Bodies that carry at least one robot geom (the terrain belongs to the world body)."""
    return sorted({int(b) for b in model.geom_bodyid if b != 0})


def _wxyz_to_xyzw(quat: np.ndarray) -> np.ndarray:
    return np.concatenate([quat[..., 1:], quat[..., :1]], axis=-1)


def log_robot_shapes(recording: rr.RecordingStream, model: mujoco.MjModel, root: str = "world/robot") -> list[str]:
    """Static primitive shapes of every robot body, in body frames; returns the body entity paths."""
    paths = []
    for body in _robot_body_ids(model):
        path = f"{root}/{mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, body)}"
        geoms = np.flatnonzero(model.geom_bodyid == body)
        colors = (np.clip(model.geom_rgba[geoms], 0, 1) * 255).astype(np.uint8)
        kinds = model.geom_type[geoms]
        pos, quat, size = model.geom_pos[geoms], _wxyz_to_xyzw(model.geom_quat[geoms]), model.geom_size[geoms]
        for kind, entity, make in (
            (mujoco.mjtGeom.mjGEOM_BOX, "boxes", lambda k: rr.Boxes3D(
                half_sizes=size[k], centers=pos[k], quaternions=quat[k], colors=colors[k], fill_mode="solid")),
            (mujoco.mjtGeom.mjGEOM_CYLINDER, "cylinders", lambda k: rr.Cylinders3D(
                lengths=2 * size[k, 1], radii=size[k, 0], centers=pos[k], quaternions=quat[k], colors=colors[k],
                fill_mode="solid")),
            (mujoco.mjtGeom.mjGEOM_CAPSULE, "capsules", lambda k: rr.Capsules3D(
                lengths=2 * size[k, 1], radii=size[k, 0],
                translations=pos[k] - _axis_z(quat[k]) * size[k, 1:2], quaternions=quat[k], colors=colors[k])),
            (mujoco.mjtGeom.mjGEOM_SPHERE, "spheres", lambda k: rr.Ellipsoids3D(
                half_sizes=np.repeat(size[k, :1], 3, axis=1), centers=pos[k], colors=colors[k], fill_mode="solid")),
        ):
            selected = kinds == kind
            if selected.any():
                recording.log(f"{path}/{entity}", make(selected), static=True)
        paths.append(path)
    return paths


def _axis_z(quat_xyzw: np.ndarray) -> np.ndarray:
    """(K, 3) the z axis of each rotation (capsules extend along +z from their first cap)."""
    x, y, z, w = quat_xyzw.T
    return np.stack([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)], axis=1)


def body_poses(model: mujoco.MjModel, qpos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World positions (T, B, 3) and xyzw quaternions (T, B, 4) of the robot bodies at each qpos (T, nq)."""
    data = mujoco.MjData(model)
    bodies = _robot_body_ids(model)
    positions = np.empty((len(qpos), len(bodies), 3))
    quaternions = np.empty((len(qpos), len(bodies), 4))
    for t, q in enumerate(qpos):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        positions[t], quaternions[t] = data.xpos[bodies], _wxyz_to_xyzw(data.xquat[bodies])
    return positions, quaternions


def _series(recording: rr.RecordingStream, entity: str, times: rr.TimeColumn, values: np.ndarray) -> None:
    recording.send_columns(entity, indexes=[times], columns=rr.Scalars.columns(scalars=np.asarray(values, float)))


def record_episode(
    path: Path, trace: EpisodeTrace, field: Heightfield, model: mujoco.MjModel, title: str, mesh_vertices: int
) -> Path:
    """Write `trace` (an episode on `field`, simulated with `model`) to the Rerun file `path`, named `title`."""

    def log(recording: rr.RecordingStream) -> None:
        _log_episode(recording, trace, field, model, mesh_vertices)
        recording.log("description", rr.TextDocument(_describe(trace, title), media_type="text/markdown"),
                      static=True)

    return write_recording(path, recording_id=title, name=title, blueprint=episode_blueprint(), log=log)


def record_comparison(
    path: Path, traces: dict[str, EpisodeTrace], field: Heightfield, model: mujoco.MjModel, title: str,
    mesh_vertices: int,
) -> Path:
    """Write episodes of several policies on the same level and seed (`{policy: trace}`) side by side."""
    levels = {trace.level for trace in traces.values()}
    if len(levels) != 1:
        raise ValueError(f"side-by-side episodes must share one level, got {sorted(levels)}")

    def log(recording: rr.RecordingStream) -> None:
        for name, trace in traces.items():
            _log_episode(recording, trace, field, model, mesh_vertices, prefix=f"{name}/")
            _series(recording, f"plots/forward_velocity/{name}", rr.TimeColumn(TIMELINE, duration=trace.sim_time),
                    trace.forward_velocity)
        text = f"# {title}\n\n" + "\n\n".join(f"**{name}**: {_outcome(trace)}" for name, trace in traces.items())
        recording.log("description", rr.TextDocument(text, media_type="text/markdown"), static=True)

    return write_recording(path, recording_id=title, name=title, blueprint=comparison_blueprint(traces), log=log)


def _log_episode(
    recording: rr.RecordingStream, trace: EpisodeTrace, field: Heightfield, model: mujoco.MjModel,
    mesh_vertices: int, prefix: str = "",
) -> None:
    recording.log(f"{prefix}world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    recording.log(f"{prefix}world/terrain", rr.Mesh3D(**heightfield_mesh(field, mesh_vertices)), static=True)
    times = rr.TimeColumn(TIMELINE, duration=trace.sim_time)
    positions, quaternions = body_poses(model, trace.qpos)
    for k, body_path in enumerate(log_robot_shapes(recording, model, root=f"{prefix}world/robot")):
        recording.send_columns(
            body_path, indexes=[times],
            columns=rr.Transform3D.columns(translation=positions[:, k], quaternion=quaternions[:, k]),
        )
    for k, foot in enumerate(FOOT_NAMES):
        recording.send_columns(
            f"{prefix}world/feet/{foot}/force", indexes=[times],
            columns=rr.Arrows3D.columns(
                origins=trace.foot_position[:, k], vectors=trace.foot_force[:, k] * FORCE_ARROW_SCALE
            ),
        )
        recording.log(f"{prefix}world/feet/{foot}/trajectory",
                      rr.LineStrips3D([trace.foot_position[:, k]], radii=0.004), static=True)
    if not prefix:
        _series(recording, "plots/forward_velocity", times, trace.forward_velocity)
    lanes = gait_lanes(trace.foot_contact)
    for k, foot in enumerate(FOOT_NAMES):
        _series(recording, f"{prefix}plots/gait/{foot}", times, lanes[:, k])
    for k, name in enumerate(trace.term_names):
        _series(recording, f"{prefix}plots/reward_terms/{name}", times, trace.terms[:, k])
    for k, joint in enumerate(robot.ACTUATOR_NAMES):
        _series(recording, f"{prefix}plots/joint_torque/{joint}", times, trace.joint_torque[:, k])
        _series(recording, f"{prefix}plots/joint_position/{joint}", times, trace.joint_position[:, k])


def _outcome(trace: EpisodeTrace) -> str:
    outcome = "fell" if trace.fell else "walked the whole episode"
    return (f"level `{trace.level}`: {outcome} after {trace.steps * trace.control_dt:.1f} s, "
            f"{trace.summary['distance']:.1f} m forward at {trace.forward_velocity.mean():.2f} m/s on average. "
            f"{_stance_shares(trace)}")


def _stance_shares(trace: EpisodeTrace) -> str:
    """Each foot's share of the episode on the ground, and their spread (max - min)."""
    shares = np.asarray(trace.summary["contact_fraction"], dtype=float)
    listed = ", ".join(f"{foot} {share:.2f}" for foot, share in zip(FOOT_NAMES, shares, strict=True))
    return f"On the ground: {listed} of the time (spread {shares.max() - shares.min():.2f})."


def _describe(trace: EpisodeTrace, title: str) -> str:
    return (
        f"# {title}\n\n{_outcome(trace)[0].upper()}{_outcome(trace)[1:]}\n\n"
        f"Arrows: ground reaction force on each foot ({FORCE_ARROW_SCALE * 1000:.0f} mm per N). "
        f"The 3-D view follows the robot's `{FOLLOWED_BODY}`."
    )
