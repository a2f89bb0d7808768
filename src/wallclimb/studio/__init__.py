"""Live front-ends of a :class:`~wallclimb.simulation.live.LiveSession`: the browser studio and the desktop viewer."""
