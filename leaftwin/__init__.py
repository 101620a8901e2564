"""leaftwin: a MuJoCo digital twin of a robotic avocado-leaf sampler; this package is its CLI."""

__version__ = "0.1.0"
