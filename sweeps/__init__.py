"""Example sweep specs (installed as ``dropsim.sweeps``): drop-sim sweep NAME."""
