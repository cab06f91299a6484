"""Benchmarks behind apps/bench.py: the controllers in the loop, the LIPM-MPC alone."""
