"""The nonlinear lateral coach (docs/nonlinear-model.md).

The linear coach's suspension stepped on the wheel-rail contact geometry, in stages:

- :mod:`~ridesim.nonlinear.wheelrail`: the wheel-rail table against the lateral shift (from
  profiles, or the equivalent cone of a linear contact);
- :mod:`~ridesim.nonlinear.coach`: the coach put together (suspension, table, wheel-load probes,
  bump stops, yaw dampers, linear twin): :func:`~ridesim.nonlinear.coach.build_coach`,
  :func:`~ridesim.nonlinear.coach.nonlinear_contact`;
- :mod:`~ridesim.nonlinear.kernel`: the compiled Newmark-Newton step, the creep law and the
  wheel-rail forces;
- :mod:`~ridesim.nonlinear.step`: :func:`~ridesim.nonlinear.step.step_coach`, the kernel with its
  checks and histories by name;
- :mod:`~ridesim.nonlinear.safety`: Y/Q, sum of Y, wheel unloading and EN 14363's running
  stability from the histories;
- :mod:`~ridesim.nonlinear.hunting` and :mod:`~ridesim.nonlinear.bifurcation`: one run of the
  bifurcation diagram (a pulse or a state, classified), and the diagram by continuation with the
  nonlinear critical speed.

A run of the pipeline reaches it through the model contract
(:class:`ridesim.run.model.NonlinearLateralModel`, ``RunSpec(contact_model="nonlinear")``).
"""
