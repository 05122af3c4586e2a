"""Robot models: named legs, foot kinematics and torque-based foot forces over pinocchio.

``load_robot("aliengo")`` gives the built-in Unitree Aliengo; a URDF path or (with the
``robots`` extra) an example_robot_data name works too. See :class:`RobotModel`.
"""

from muse_graph.robot.joint_map import JointMap
from muse_graph.robot.loader import BUILTIN, from_urdf, load_robot
from muse_graph.robot.model import RobotModel

__all__ = ["BUILTIN", "JointMap", "RobotModel", "from_urdf", "load_robot"]
