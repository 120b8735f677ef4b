"""Ride comfort and running safety from carbody and wheelset accelerations."""
