"""Figures and the reproduction of the paper."""
