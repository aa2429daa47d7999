"""The robot's head: its camera, its ball tracker and its pan/tilt servos, behind one object.

Like dm_control's walkers, which own their egocentric camera, the head owns everything
that looks: the ray-cast ``BallCamera``, the ``HeadTracker`` that keeps the ball centred
and the two head joints. The env only calls :meth:`Head.look` (a full camera frame,
after each command) and :meth:`Head.reaim` (a cheap projection between frames), and reads
the pan target, the angle the head is turning to (the observation's ``theta``).
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from aibo_common.spec import PAN_LIMIT
from envs import constants as C
from envs.camera import BallCamera, BallView, HeadTracker


class Head:
    """Camera, tracker and head joints of the robot in a compiled scene.

    Args:
        model: The compiled scene (``assets/scene.xml``).
        tracker_gain: Fraction of the ball's angular offset corrected per update (0, 1].
    """

    def __init__(self, model: mujoco.MjModel, tracker_gain: float = 1.0) -> None:
        self.model = model
        self.camera = BallCamera(model)
        """The ray-cast ball detector (its image size comes from the model)."""
        self.tracker = HeadTracker(tracker_gain)
        self.pan_qpos_adr = int(model.joint(C.HEAD_PAN).qposadr[0])
        self.tilt_qpos_adr = int(model.joint(C.HEAD_TILT).qposadr[0])
        self.pan_actuator = int(model.actuator(C.HEAD_PAN).id)
        self.tilt_actuator = int(model.actuator(C.HEAD_TILT).id)
        self._locked = False

    @property
    def locked(self) -> bool:
        """Whether the last full look saw the ball (then :meth:`reaim` follows it)."""
        return self._locked

    def look(self, data: mujoco.MjData, mask: NDArray[np.uint8] | None = None) -> BallView:
        """Take a camera frame; if it shows the ball, aim the head at it.

        Args:
            data: Simulation state (positions are brought up to date here).
            mask: Optional ``(height, width)`` uint8 array that receives the frame's ball
                mask (see :meth:`envs.camera.BallCamera.observe`).

        Returns:
            The ball's pixel count and image offset in this frame.
        """
        self._update_camera(data)
        view = self.camera.observe(data, mask=mask)
        self._locked = view.visible
        if view.visible:
            self._aim(data, view.offset_x, view.offset_y)
        return view

    def reaim(self, data: mujoco.MjData) -> None:
        """Between frames, follow the ball the last look locked on, by projection alone.

        Does nothing if the last look did not see the ball (the head then holds its angles,
        so the pan angle keeps saying where the ball was last seen).
        """
        if not self._locked:
            return
        self._update_camera(data)
        offset = self.camera.locate(data)
        if offset is not None:
            self._aim(data, *offset)

    def pan(self, data: mujoco.MjData) -> float:
        """Head pan angle (rad), positive to the robot's left."""
        return float(data.qpos[self.pan_qpos_adr])

    def pan_target(self, data: mujoco.MjData) -> float:
        """Pan angle (rad) the head is turning to: where the tracker last saw the ball.

        After a full look that saw the ball, it is where the ball is, though the joint
        lags behind it (on the command where the ball comes into view the joint still
        points where the head looked before); while the ball is out of sight it holds.
        """
        return float(data.ctrl[self.pan_actuator])

    def tilt(self, data: mujoco.MjData) -> float:
        """Head tilt angle (rad), positive nose down."""
        return float(data.qpos[self.tilt_qpos_adr])

    def set_targets(self, data: mujoco.MjData, pan: float, tilt: float) -> None:
        """Command the head servos, clipped to the joint ranges."""
        data.ctrl[self.pan_actuator] = max(-PAN_LIMIT, min(PAN_LIMIT, pan))
        data.ctrl[self.tilt_actuator] = max(C.TILT_RANGE[0], min(C.TILT_RANGE[1], tilt))

    def _update_camera(self, data: mujoco.MjData) -> None:
        mujoco.mj_kinematics(self.model, data)
        mujoco.mj_camlight(self.model, data)

    def _aim(self, data: mujoco.MjData, offset_x: float, offset_y: float) -> None:
        pan, tilt = self.tracker.targets(offset_x, offset_y, self.pan(data), self.tilt(data))
        self.set_targets(data, pan, tilt)
