"""Control: the controller registry, the control laws, and simulators of them on a scenario.

May import :mod:`reports.files` and :mod:`reports.config`.

- :mod:`reports.control.laws`: the shared gain vector (9 gains on the paper's robot, 3 per
  actuated joint), the sign convention and the blocks every law is built of;
- :mod:`reports.control.registry`: every controller of the pipeline, each entry beside its law;
- :mod:`reports.control.simulators`: ``make_simulator``, a compiled closed loop of a registered
  controller on a scenario and a plant condition;
- :mod:`reports.control.robots`: the robot a stage runs on (``--robot``), the paper's or any
  described robot, with its trajectory, search box and drive bounds.
"""
