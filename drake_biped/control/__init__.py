"""The controller's math, without a Simulator: the robot's view of one state, outputs in error
coordinates, the RES-CLF, the QPs (the CLF-QP with its CLF terms and layout, the unified QP of
eq. 37), contact switching and the controller's report layout."""
