"""Benchmarks a user can run: ``scarapid bench --quick`` (:mod:`scarapid.bench.quick`).

The full benchmarks with their peers (Pinocchio, JAX, diffrax, CVODES) are ``make bench`` in the
source tree; its modules call the baselines defined here, so the two cannot drift apart.
"""
