"""Walking pattern generation: the gait schedule and swing polynomials, the LIPM, the LIPM-MPC
(its problem and its solver), and the cross-check against Drake's ZmpPlanner."""
