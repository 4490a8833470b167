"""Converters of public flight data sets into bags."""
