"""Control: the controller registry, the control laws, and simulators of them on a scenario.

May import :mod:`reports.files` and :mod:`reports.config`.

- :mod:`reports.control.laws`: the shared 9-gain vector, the sign convention and the blocks
  every law is built of;
- :mod:`reports.control.registry`: every controller of the pipeline, each entry beside its law;
- :mod:`reports.control.simulators`: ``make_simulator``, a compiled closed loop of a registered
  controller on a scenario and a plant condition.
"""
