"""Shipped maneuvers: JSBSim scripts (*.xml) and idealised profiles (*.toml)."""
