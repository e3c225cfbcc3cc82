"""it2rrr model package: the planar 3-RRR robot built symbolically in CasADi.

Public API::

    from model import Robot3RRR, RobotParameters, WorkspaceError, rk4_step

    robot = Robot3RRR()                      # or Robot3RRR(end_effector_mass=0.1)
    a = robot.forward_dynamics(p, v, tau)    # casadi.Function, numpy in, DM out
"""

from model.integrator import rk4_step
from model.parameters import ALL_BRANCHES, RobotParameters
from model.robot import Robot3RRR, WorkspaceError

__all__ = ["ALL_BRANCHES", "Robot3RRR", "RobotParameters", "WorkspaceError", "rk4_step"]
