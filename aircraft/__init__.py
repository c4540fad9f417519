"""Shipped aircraft installation files (installed as ``dropsim.aircraft``)."""
