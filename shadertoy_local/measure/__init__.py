"""Measurements: bench, accuracy sweeps, error metrics, march probes and plots."""
