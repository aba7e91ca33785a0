"""Studies on top of the planner: the paper's presets (``paper``), seed studies (``study``), loop drift (``drift``)."""
