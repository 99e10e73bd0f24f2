"""Contracts every other package builds on: the episode schema, the seed streams, the error type
users see, the worker pool. Nothing here imports from simulation, data or learning."""
