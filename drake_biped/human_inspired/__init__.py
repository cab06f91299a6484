"""The human-inspired half of the chapter (eqs. 47-52): canonical walking functions, the
human-inspired outputs, the human data fit, the plastic impact map and the PHZD gait
optimization. Pure math on the project's plant: no Simulator, no LeafSystem."""
